import assert from "node:assert/strict";
import { test } from "node:test";
import { PRESETS } from "./boot.mjs";

const { applyView, createState, fromQuery, setParam, simBody, toQuery, viewOf } = await import("../../static/js/state.js");
const PLOTS = ["locus", "nyquist", "traces"];
const ids = PRESETS.map((p) => p.id);

/** A state as the page builds it from an address. */
function opened(search) {
  const s = createState();
  fromQuery(s, search, ids, PLOTS);
  s.presetParams = PRESETS.find((p) => p.id === s.preset).params;
  return s;
}

test("the defaults write only the preset", () => {
  assert.equal(toQuery(opened("")), "preset=one");
});

test("every view survives the address bar: what is written is read back the same", () => {
  const s = opened("?preset=two");
  setParam(s, "t_h", 650);
  setParam(s, "a", 0.0025);
  Object.assign(s, { freq_unit: "rad_s", locus: "load.load_resistance_ohm", nyquist: "full", map_x: "b_p", map_y: "a", map_color: "frequency", sensitivity: "growth" });
  s.lin_y = 0.004;
  s.sim = { duration_s: 20 };
  s.load = { kind: "alternator", motor_constant_n_per_a: 2, load_resistance_ohm: 3, inductance_h: 0.001, coil_resistance_ohm: 0.5, capacitance_f: 0.02 };
  s.ctl = { y_amplitude_m: 0.003, acts_on: "load.motor_constant_n_per_a", kp: -0.3 };
  s.steps = [{ at_s: 8, t_h: 700 }];
  s.fit = { unknowns: ["b_p"], targets: { frequency_hz: 12.8 }, uncertainties: { frequency_hz: 0.1 } };
  s.mc = { tolerances: { t_h: 0.05 }, samples: 500 };
  s.compare = { preset: "one", params: { t_h: 600, b_p: 0.1, a: 0.002 }, load: { kind: "damper", b_load: 2 } };
  s.present = ["locus", "traces"];
  const back = opened(`?${toQuery(s)}`);
  assert.deepEqual(viewOf(back), viewOf(s));
  assert.deepEqual(back.overrides, s.overrides);
  assert.equal(back.preset, "two");
  assert.deepEqual(simBody(back), simBody(s));
});

test("a value setting a parameter back to the preset's is no override", () => {
  const s = opened("?t_h=650");
  setParam(s, "t_h", 600);
  assert.deepEqual(s.overrides, {});
});

test("what the page does not know is left out: keys, choices, presets, plots, numbers", () => {
  const s = opened("?preset=nope&locus=zzz&t_h=abc&b_p=&mc_n=0&present=locus,pv,nyquist,traces&x=1");
  assert.equal(s.preset, "one");
  assert.equal(s.locus, "t_h");
  assert.deepEqual(s.overrides, {});
  assert.equal(s.mc.samples, 10000);
  assert.deepEqual(s.present, ["locus", "nyquist"], "a plot the registry does not offer is dropped; two at most");
});

test("a saved record's variant writes only what differs from the record, and never the preset", () => {
  const base = createState();
  applyView(base, { locus: "b_p", load: { kind: "damper", b_load: 1 } });
  base.preset = false;
  const s = createState();
  applyView(s, { locus: "b_p", load: { kind: "damper", b_load: 1 } });
  s.presetParams = PRESETS[0].params;
  assert.equal(toQuery(s, base), "");
  s.nyquist = "full";
  assert.equal(toQuery(s, base), "nyquist=full");
});

test("every request of the machine carries its load; none carries none", () => {
  const s = opened("?load_kind=damper&load_b_load=2&lin_y=0.004");
  assert.deepEqual(s.load, { kind: "damper", b_load: 2 });
  const body = simBody(s);
  assert.deepEqual(body.load, { kind: "damper", b_load: 2 });
  assert.deepEqual(body.linear, { y_amplitude_m: 0.004 });
  const bare = opened("");
  assert.equal("load" in simBody(bare), false);
  // A load the page does not know, or one missing a field, is none.
  assert.equal(opened("?load_kind=pump").load, null);
  assert.equal(opened("?load_kind=alternator&load_motor_constant_n_per_a=2").load, null);
  // A locus over a field of a load the view does not have falls back to the default.
  assert.equal(opened("?locus=load.load_resistance_ohm").locus, "t_h");
  assert.equal(opened("?load_kind=damper&load_b_load=2&locus=load.b_load").locus, "load.b_load");
});

test("links and views made before the load was shared open as the same machine", () => {
  // sim_b_load: a damper.
  assert.deepEqual(opened("?sim_b_load=1.5").load, { kind: "damper", b_load: 1.5 });
  // The old alternator: all its resistance is load.
  const alt = opened("?alt_motor_constant_n_per_a=2&alt_resistance_ohm=3&alt_inductance_h=0.001");
  assert.deepEqual(alt.load, { kind: "alternator", motor_constant_n_per_a: 2, coil_resistance_ohm: 0, inductance_h: 0.001, load_resistance_ohm: 3 });
  // Both: the alternator is the load and the damper joins b_p (the preset's 0.1 here).
  const both = opened("?sim_b_load=1.5&alt_motor_constant_n_per_a=2&alt_resistance_ohm=3");
  assert.equal(both.load.kind, "alternator");
  assert.equal(both.overrides.b_p, 0.1 + 1.5);
  // A saved view the same way, over the parameters it was saved with.
  const s = createState();
  s.presetParams = PRESETS[0].params;
  setParam(s, "b_p", 0.5);
  applyView(s, { sim: { b_load: 2, duration_s: 3, alternator: { motor_constant_n_per_a: 2, resistance_ohm: 4 } } });
  assert.deepEqual(s.sim, { duration_s: 3 });
  assert.equal(s.load.load_resistance_ohm, 4);
  assert.equal(s.overrides.b_p, 2.5);
  // A view with the shared load keeps it and folds nothing.
  const t = createState();
  t.presetParams = PRESETS[0].params;
  applyView(t, { load: { kind: "damper", b_load: 3 }, sim: { controller: { kind: "stroke", y_amplitude_m: 0.002 }, t_h_steps: [{ at_s: 4, t_h: 650 }] } });
  assert.deepEqual(t.load, { kind: "damper", b_load: 3 });
  assert.deepEqual(t.ctl, { y_amplitude_m: 0.002 });
  assert.deepEqual(t.steps, [{ at_s: 4, t_h: 650 }]);
  assert.deepEqual(t.overrides, {});
  assert.deepEqual(viewOf(t).sim, { controller: { kind: "stroke", y_amplitude_m: 0.002 }, t_h_steps: [{ at_s: 4, t_h: 650 }] });
});

test("a saved record's load, controller and step stay unless the variant's address changes them", () => {
  const view = { load: { kind: "damper", b_load: 1 }, sim: { controller: { kind: "stroke", y_amplitude_m: 0.003 }, t_h_steps: [{ at_s: 8, t_h: 700 }] } };
  const base = createState();
  applyView(base, view);
  base.preset = false;
  const opened = (search) => {
    const s = createState();
    applyView(s, view);
    fromQuery(s, search, [], PLOTS);
    s.presetParams = PRESETS[0].params;
    return s;
  };
  const same = opened("");
  assert.deepEqual(same.load, { kind: "damper", b_load: 1 });
  assert.equal(toQuery(same, base), "");
  // A variant without them writes so, and reads back without them.
  same.load = null;
  same.ctl = null;
  same.steps = [];
  const back = opened(`?${toQuery(same, base)}`);
  assert.deepEqual([back.load, back.ctl, back.steps], [null, null, []]);
});
