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
  Object.assign(s, { freq_unit: "rad_s", locus: "b_p", nyquist: "full", map_x: "b_p", map_y: "a", map_color: "frequency", sensitivity: "growth" });
  s.lin_y = 0.004;
  s.sim = { b_load: 1.5 };
  s.alt = { motor_constant_n_per_a: 2, resistance_ohm: 3, inductance_h: 0.001 };
  s.fit = { unknowns: ["b_p"], targets: { frequency_hz: 12.8 }, uncertainties: { frequency_hz: 0.1 } };
  s.mc = { tolerances: { t_h: 0.05 }, samples: 500 };
  s.compare = { preset: "one", params: { t_h: 600, b_p: 0.1, a: 0.002 } };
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
  applyView(base, { locus: "b_p", sim: { b_load: 1 } });
  base.preset = false;
  const s = createState();
  applyView(s, { locus: "b_p", sim: { b_load: 1 } });
  s.presetParams = PRESETS[0].params;
  assert.equal(toQuery(s, base), "");
  s.nyquist = "full";
  assert.equal(toQuery(s, base), "nyquist=full");
});
