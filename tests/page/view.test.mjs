// A saved view and an address, field by field at their bounds: what the page keeps, what it
// drops, and the exact query it writes (the page's own model of boot.mjs: t_h, b_p, a; presets
// one and two; Monte Carlo samples 1..20000, tolerances [0, 1)).
import assert from "node:assert/strict";
import { test } from "node:test";
import { PRESETS } from "./boot.mjs";

const { DEFAULT_VIEW, applyView, createState, fromQuery, setField, simOptions, toQuery, viewOf, checkedLoad, loadFieldNames, analysisBody, sweepBody, machineOf, changedFromPreset, currentParams } = await import("../../static/js/state.js");
const PLOTS = ["locus", "nyquist", "traces"];
const ids = PRESETS.map((p) => p.id);

const viewed = (view, presetParams = PRESETS[0].params) => {
  const s = createState();
  s.presetParams = presetParams;
  applyView(s, view);
  return s;
};
const opened = (search) => {
  const s = createState();
  fromQuery(s, search, ids, PLOTS);
  s.presetParams = PRESETS.find((p) => p.id === s.preset).params;
  return s;
};

test("a saved view's numbers are kept only where finite and in range", () => {
  assert.equal(viewed({ lin_y_m: 0.004 }).lin_y, 0.004);
  for (const bad of [0, -0.001, "0.004", null, Infinity]) assert.equal(viewed({ lin_y_m: bad }).lin_y, null, `lin_y_m ${bad}`);
  assert.deepEqual(viewed({ sim: { duration_s: 3, zz: 4 } }).sim, { duration_s: 3 });
  assert.deepEqual(viewed({ sim: { duration_s: "3" } }).sim, {});
  // A tolerance is at least 0 and below the core's limit (1 here); samples 1..max, whole.
  const mc = (tolerances, samples) => viewed({ monte_carlo: { tolerances, samples } }).mc;
  assert.deepEqual(mc({ t_h: 0, b_p: 0.999, a: 1, zz: 0.1 }, 1), { tolerances: { t_h: 0, b_p: 0.999 }, samples: 1 });
  assert.deepEqual(mc({ t_h: -0.01, b_p: NaN }, 20000), { tolerances: {}, samples: 20000 });
  for (const n of [0, 20001, 2.5, "5"]) assert.equal(mc({}, n).samples, 10000, `samples ${n}`);
  // No Monte Carlo object at all: the core's form.
  assert.deepEqual(viewed({ monte_carlo: 3 }).mc, { tolerances: { t_h: 0.02, b_p: 0.1 }, samples: 10000 });
  assert.deepEqual(viewed({}).mc, { tolerances: { t_h: 0.02, b_p: 0.1 }, samples: 10000 });
  // A tolerance on a field of the load counts only with that load.
  assert.deepEqual(viewed({ load: { kind: "damper", b_load: 1 }, monte_carlo: { tolerances: { "load.b_load": 0.1 }, samples: 5 } }).mc.tolerances, { "load.b_load": 0.1 });
  assert.deepEqual(viewed({ monte_carlo: { tolerances: { "load.b_load": 0.1 }, samples: 5 } }).mc.tolerances, {});
});

test("a saved view's fit keeps known unknowns, finite targets and positive uncertainties", () => {
  const f = viewed({ fit: { unknowns: ["b_p", "zz", "a"], targets: { frequency_hz: 12, zz: 1, }, uncertainties: { frequency_hz: 0.1 } } }).fit;
  assert.deepEqual(f, { unknowns: ["b_p", "a"], targets: { frequency_hz: 12 }, uncertainties: { frequency_hz: 0.1 } });
  const g = viewed({ fit: { targets: { frequency_hz: "12" }, uncertainties: { frequency_hz: 0 } } }).fit;
  assert.deepEqual(g, { unknowns: [], targets: {}, uncertainties: {} });
  assert.deepEqual(viewed({ fit: { uncertainties: { frequency_hz: -1, zz: 2 } } }).fit.uncertainties, {});
  // Only a fit with uncertainties writes them.
  assert.equal("uncertainties" in viewOf(viewed({ fit: { unknowns: ["b_p"] } })).fit, false);
  assert.deepEqual(viewOf(viewed({ fit: { uncertainties: { frequency_hz: 0.2 } } })).fit.uncertainties, { frequency_hz: 0.2 });
});

test("a saved view's choices are the core's, each checked against its own list", () => {
  const s = viewed({ freq_unit: "rad_s", locus: "a", nyquist: "full", map_x: "b_p", map_y: "t_h", map_color: "frequency", sensitivity: "growth" });
  assert.deepEqual([s.freq_unit, s.locus, s.nyquist, s.map_x, s.map_y, s.map_color, s.sensitivity], ["rad_s", "a", "full", "b_p", "t_h", "frequency", "growth"]);
  // A choice of one list is not taken by another.
  const t = viewed({ freq_unit: "full", nyquist: "hz", map_color: "growth_rate", locus: "hz", sensitivity: "frequency" });
  assert.deepEqual([t.freq_unit, t.nyquist, t.map_color, t.locus, t.sensitivity], ["hz", "near", "growth", "t_h", "onset_t_h_k"]);
  // A field of the load is a machine field only with that load.
  assert.equal(viewed({ map_x: "load.b_load", load: { kind: "damper", b_load: 1 } }).map_x, "load.b_load");
  assert.equal(viewed({ map_y: "load.b_load" }).map_y, "b_p");
  assert.equal(viewed({ map_y: "load.b_load", load: { kind: "alternator", motor_constant_n_per_a: 2, load_resistance_ohm: 3, inductance_h: 0, coil_resistance_ohm: 0 } }).map_y, "b_p");
});

test("a load is one the core knows, every field it needs finite, an optional one left out", () => {
  const alt = { kind: "alternator", motor_constant_n_per_a: 2, load_resistance_ohm: 3, inductance_h: 0.001, coil_resistance_ohm: 0.5 };
  assert.deepEqual(checkedLoad(alt), alt);
  assert.deepEqual(checkedLoad({ ...alt, capacitance_f: 0.02, zz: 1 }), { ...alt, capacitance_f: 0.02 });
  assert.deepEqual(checkedLoad({ ...alt, capacitance_f: "0.02" }), alt);
  assert.equal(checkedLoad({ ...alt, inductance_h: null }), null);
  assert.equal(checkedLoad({ kind: "none" }), null, "none has no fields: no load");
  for (const bad of [null, undefined, 3, "damper", { kind: "pump" }]) assert.equal(checkedLoad(bad), null);
  assert.deepEqual(loadFieldNames(null), []);
  assert.deepEqual(loadFieldNames({ kind: "damper" }), ["load.b_load"]);
  assert.deepEqual(loadFieldNames({ kind: "pump" }), []);
});

test("a pinned configuration keeps its preset, its known finite parameters and its load", () => {
  const c = viewed({ compare: { preset: "two", params: { t_h: 550, zz: 3, a: "1", b_p: NaN }, load: { kind: "damper", b_load: 2 } } }).compare;
  assert.deepEqual(c, { preset: "two", params: { t_h: 550 }, load: { kind: "damper", b_load: 2 } });
  assert.deepEqual(viewed({ compare: { params: { t_h: 550 } } }).compare, { preset: "one", params: { t_h: 550 } }, "no preset: the first");
  assert.deepEqual(viewed({ compare: {} }).compare, { preset: "one", params: {} });
  assert.equal(viewed({ compare: { preset: "nope", params: {} } }).compare, null);
  assert.equal(viewed({ compare: 5 }).compare, null);
  assert.equal(viewed({}).compare, null);
  // It is saved as it was pinned.
  assert.deepEqual(viewOf(viewed({ compare: { preset: "two", params: { t_h: 550 } } })).compare, { preset: "two", params: { t_h: 550 } });
});

test("the stroke controller and the steps of T_h: only what is whole and finite", () => {
  const ctl = (c) => viewed({ sim: { controller: c } }).ctl;
  assert.deepEqual(ctl({ y_amplitude_m: 0.003, acts_on: "b_p", kp: -1, ki: 0, zz: 1 }), { y_amplitude_m: 0.003, acts_on: "b_p", kp: -1, ki: 0 });
  assert.deepEqual(ctl({ y_amplitude_m: 0.003, acts_on: 7, kp: "1", ki: null }), { y_amplitude_m: 0.003 });
  for (const bad of [{ y_amplitude_m: 0 }, { y_amplitude_m: -1 }, { y_amplitude_m: "0.003" }, {}, 3, null]) assert.equal(ctl(bad), null);
  const steps = (list) => viewed({ sim: { t_h_steps: list } }).steps;
  assert.deepEqual(steps([{ at_s: 1, t_h: 650, zz: 2 }, { at_s: "2", t_h: 700 }, null, { at_s: 3 }, { at_s: 4, t_h: 720 }]), [{ at_s: 1, t_h: 650 }, { at_s: 4, t_h: 720 }]);
  assert.deepEqual(steps({ at_s: 1, t_h: 650 }), []);
  // The simulation options as the API takes them, and as a view saves them.
  const s = viewed({ sim: { duration_s: 5, controller: { y_amplitude_m: 0.003, kp: 2 }, t_h_steps: [{ at_s: 1, t_h: 650 }] } });
  assert.deepEqual(viewOf(s).sim, { duration_s: 5, controller: { kind: "stroke", y_amplitude_m: 0.003, kp: 2 }, t_h_steps: [{ at_s: 1, t_h: 650 }] });
});

test("a view applied over another starts from the defaults, not from what was there", () => {
  const s = viewed({ lin_y_m: 0.004, sim: { duration_s: 5, controller: { y_amplitude_m: 0.003 } }, load: { kind: "damper", b_load: 1 }, locus: "a", fit: { unknowns: ["a"] }, compare: { preset: "two" } });
  applyView(s, {});
  assert.deepEqual([s.lin_y, s.sim, s.load, s.ctl, s.steps, s.compare], [null, {}, null, null, [], null]);
  assert.equal(s.locus, "a", "a choice the view does not name stays");
  assert.deepEqual(s.fit, { unknowns: [], targets: {}, uncertainties: {} });
  applyView(s, null);
  assert.equal(s.load, null);
});

test("an old view's damper is folded into b_p only beside an old alternator, never beside a load", () => {
  const alt = { motor_constant_n_per_a: 2, resistance_ohm: 4 };
  assert.equal(viewed({ sim: { b_load: 2, alternator: alt } }).overrides.b_p, 2.1);
  assert.deepEqual(viewed({ sim: { b_load: 0, alternator: alt } }).overrides, {}, "a zero damper adds nothing");
  assert.deepEqual(viewed({ sim: { b_load: 2, alternator: alt }, load: { kind: "damper", b_load: 3 } }).overrides, {});
  assert.deepEqual(viewed({ sim: { b_load: 2 } }).load, { kind: "damper", b_load: 2 });
  assert.equal(viewed({ sim: { b_load: 0 } }).load, null);
  assert.equal(viewed({ sim: { b_load: "2" } }).load, null);
  // An alternator missing its resistance is none, and its damper is then the load.
  assert.deepEqual(viewed({ sim: { b_load: 2, alternator: { motor_constant_n_per_a: 2 } } }).load, { kind: "damper", b_load: 2 });
  // The fold is over the saved record's parameters when it has them, else the preset's.
  const s = createState();
  s.preset = "two";
  applyView(s, { sim: { b_load: 2, alternator: alt } });
  assert.equal(s.overrides.b_p, 3, "preset two's b_p 1 + 2");
  assert.equal(viewed({ sim: { b_load: 2, alternator: alt } }, { t_h: 600, b_p: 0.5, a: 0.002 }).overrides.b_p, 2.5);
  const none = createState();
  none.preset = "zz";
  applyView(none, { sim: { b_load: 2, alternator: alt } });
  assert.deepEqual(none.overrides, {}, "no b_p to fold into");
});

test("an address's numbers: empty, blank, not a number or out of range is not there", () => {
  assert.equal(opened("?lin_y=0.004").lin_y, 0.004);
  for (const q of ["lin_y=0", "lin_y=-1", "lin_y=", "lin_y=%20", "lin_y=x", "lin_y=Infinity"]) assert.equal(opened(`?${q}`).lin_y, null, q);
  assert.deepEqual(opened("?sim_duration_s=4&sim_zz=3").sim, { duration_s: 4 });
  assert.deepEqual(opened("?sim_duration_s=%20").sim, {});
  assert.deepEqual(opened("?t_h=0").overrides, { t_h: 0 }, "a parameter's range is the core's to check");
  for (const [q, n] of [["mc_n=1", 1], ["mc_n=20000", 20000], ["mc_n=20001", 10000], ["mc_n=0", 10000], ["mc_n=2.5", 10000]]) assert.equal(opened(`?${q}`).mc.samples, n, q);
  assert.deepEqual(opened("?mc=t_h:0,b_p:0.999,a:1,zz:0.1,a:-0.1").mc.tolerances, { t_h: 0, b_p: 0.999 });
  assert.deepEqual(opened("?mc=").mc.tolerances, {}, "an empty list: no tolerances");
  assert.deepEqual(opened("").mc.tolerances, { t_h: 0.02, b_p: 0.1 });
  assert.deepEqual(opened("?load_kind=damper&load_b_load=1&mc=load.b_load:0.1").mc.tolerances, { "load.b_load": 0.1 });
  // The fit: its unknowns in order, its targets, positive uncertainties.
  const f = opened("?fit=a,zz,b_p&fit_frequency_hz=12&fitsd_frequency_hz=0").fit;
  assert.deepEqual(f, { unknowns: ["a", "b_p"], targets: { frequency_hz: 12 }, uncertainties: {} });
  assert.deepEqual(opened("?fitsd_frequency_hz=0.5").fit.uncertainties, { frequency_hz: 0.5 });
  assert.deepEqual(opened("?fitsd_frequency_hz=-0.5").fit.uncertainties, {});
  assert.deepEqual(opened("?fit=").fit.unknowns, []);
});

test("an address's controller, steps and pinned configuration", () => {
  assert.deepEqual(opened("?ctl_y=0.003&ctl_on=b_p&ctl_kp=-0.5&ctl_ki=2").ctl, { y_amplitude_m: 0.003, acts_on: "b_p", kp: -0.5, ki: 2 });
  assert.deepEqual(opened("?ctl_y=0.003").ctl, { y_amplitude_m: 0.003 });
  assert.equal(opened("?ctl_y=0").ctl, null);
  assert.equal(opened("?ctl_on=b_p").ctl, null, "no stroke: no controller");
  assert.deepEqual(opened("?th_steps=1:650,x:700,3:720,4").steps, [{ at_s: 1, t_h: 650 }, { at_s: 3, t_h: 720 }]);
  const pin = opened("?pin=two&pin_t_h=550&pin_zz=1&pin_load_kind=damper&pin_load_b_load=2").compare;
  assert.deepEqual(pin, { preset: "two", params: { t_h: 550 }, load: { kind: "damper", b_load: 2 } });
  assert.deepEqual(opened("?pin=one&pin_load_kind=pump").compare, { preset: "one", params: {} });
  assert.deepEqual(opened("?pin=one&pin_load_kind=damper").compare, { preset: "one", params: {} }, "a load missing its field is none");
  assert.equal(opened("?pin=nope&pin_t_h=1").compare, null);
  assert.equal(opened("?pin=").compare, null);
  // A saved record's page is given no preset list: a pin names one of the page's presets.
  const s = createState();
  fromQuery(s, "?pin=two", [], PLOTS);
  assert.deepEqual(s.compare, { preset: "two", params: {} });
  fromQuery(s, "?preset=two", [], PLOTS);
  assert.equal(s.preset, "one", "the record fixes the preset");
});

test("an address's load and its old forms", () => {
  assert.deepEqual(opened("?load_kind=alternator&load_motor_constant_n_per_a=2&load_load_resistance_ohm=3&load_inductance_h=0&load_coil_resistance_ohm=0.5&load_capacitance_f=0.01").load,
    { kind: "alternator", motor_constant_n_per_a: 2, load_resistance_ohm: 3, inductance_h: 0, coil_resistance_ohm: 0.5, capacitance_f: 0.01 });
  assert.equal(opened("?load_kind=none").load, null);
  // A new load wins over an old one, and folds nothing into b_p.
  const both = opened("?load_kind=damper&load_b_load=1&sim_b_load=2&alt_motor_constant_n_per_a=2&alt_resistance_ohm=3");
  assert.deepEqual(both.load, { kind: "damper", b_load: 1 });
  assert.deepEqual(both.overrides, {});
  // The old alternator without its inductance has none.
  assert.equal(opened("?alt_motor_constant_n_per_a=2&alt_resistance_ohm=3").load.inductance_h, 0);
  // Without its motor constant there is no old alternator.
  assert.equal(opened("?alt_resistance_ohm=3").load, null);
  // Over a saved record's view, `load_kind=none` takes its load away.
  const s = viewed({ load: { kind: "damper", b_load: 1 } });
  fromQuery(s, "?load_kind=none", ids, PLOTS);
  assert.equal(s.load, null);
  // An old damper over a saved record's load replaces it; no old load leaves it.
  const t = viewed({ load: { kind: "damper", b_load: 1 } });
  fromQuery(t, "?sim_b_load=3", ids, PLOTS);
  assert.deepEqual(t.load, { kind: "damper", b_load: 3 });
  const u = viewed({ load: { kind: "damper", b_load: 1 } });
  fromQuery(u, "?t_h=650", ids, PLOTS);
  assert.deepEqual(u.load, { kind: "damper", b_load: 1 });
});

test("the query written for each part, exactly", () => {
  const s = opened("");
  s.lin_y = 0.004;
  assert.equal(toQuery(s), "preset=one&lin_y=0.004");
  s.lin_y = null;
  s.sim = { duration_s: 5 };
  assert.equal(toQuery(s), "preset=one&sim_duration_s=5");
  s.sim = {};
  s.load = { kind: "damper", b_load: 2 };
  assert.equal(toQuery(s), "preset=one&load_kind=damper&load_b_load=2");
  s.load = null;
  s.ctl = { y_amplitude_m: 0.003, acts_on: "b_p", kp: 0, ki: -1 };
  assert.equal(toQuery(s), "preset=one&ctl_y=0.003&ctl_on=b_p&ctl_kp=0&ctl_ki=-1");
  s.ctl = null;
  s.steps = [{ at_s: 1, t_h: 650 }, { at_s: 2, t_h: 700 }];
  assert.equal(toQuery(s), "preset=one&th_steps=1%3A650%2C2%3A700");
  s.steps = [];
  s.fit = { unknowns: ["a", "b_p"], targets: { frequency_hz: 12 }, uncertainties: { frequency_hz: 0.1 } };
  assert.equal(toQuery(s), "preset=one&fit=a%2Cb_p&fit_frequency_hz=12&fitsd_frequency_hz=0.1");
  s.fit = { unknowns: [], targets: {}, uncertainties: {} };
  s.mc = { tolerances: { t_h: 0.05 }, samples: 10000 };
  assert.equal(toQuery(s), "preset=one&mc=t_h%3A0.05");
  s.mc = { tolerances: { t_h: 0.02, b_p: 0.1 }, samples: 500 };
  assert.equal(toQuery(s), "preset=one&mc_n=500");
  s.mc = { tolerances: {}, samples: 10000 };
  assert.equal(toQuery(s), "preset=one&mc=", "no tolerances at all, written so");
  s.mc = { tolerances: { t_h: 0.02, b_p: 0.1 }, samples: 10000 };
  s.compare = { preset: "two", params: { t_h: 550 }, load: { kind: "damper", b_load: 2 } };
  assert.equal(toQuery(s), "preset=one&pin=two&pin_t_h=550&pin_load_kind=damper&pin_load_b_load=2");
  s.compare = { preset: "one", params: {} };
  assert.equal(toQuery(s), "preset=one&pin=one");
  s.compare = null;
  s.present = ["locus"];
  assert.equal(toQuery(s), "preset=one&present=locus");
  s.present = [];
  s.freq_unit = "rad_s";
  setField(s, "t_h", 650);
  assert.equal(toQuery(s), "preset=one&t_h=650&freq_unit=rad_s");
});

test("a variant of a saved record writes each part only where it differs from the record's", () => {
  const view = { lin_y_m: 0.004, sim: { duration_s: 5, controller: { y_amplitude_m: 0.003 }, t_h_steps: [{ at_s: 1, t_h: 650 }] }, load: { kind: "damper", b_load: 2 }, fit: { unknowns: ["a"], targets: { frequency_hz: 12 }, uncertainties: { frequency_hz: 0.1 } }, monte_carlo: { tolerances: { t_h: 0.05 }, samples: 500 }, compare: { preset: "two", params: { t_h: 550 } } };
  const base = viewed(view);
  base.preset = false;
  const s = viewed(view);
  assert.equal(toQuery(s, base), "");
  s.sim = { duration_s: 6 }; // the controller and the steps are their own parts: unchanged
  s.fit.targets.frequency_hz = 13;
  s.fit.uncertainties.frequency_hz = 0.2;
  s.mc.samples = 400;
  assert.equal(toQuery(s, base), "sim_duration_s=6&fit_frequency_hz=13&fitsd_frequency_hz=0.2&mc_n=400");
  // The pin the record has is not written again; another is.
  s.compare = { preset: "two", params: { t_h: 560 } };
  assert.match(toQuery(s, base), /pin=two&pin_t_h=560/);
  // A lin_y equal to the record's is not written; null is not written either.
  const t = viewed(view);
  t.lin_y = null;
  assert.equal(toQuery(t, base), "");
});

test("the requests of the machine: the engine, its load, the locus and the stroke", () => {
  const s = opened("?t_h=650&load_kind=damper&load_b_load=2&locus=load.b_load&lin_y=0.004&sim_duration_s=3&ctl_y=0.003");
  assert.deepEqual(machineOf(s), { preset: "one", params: { t_h: 650, b_p: 0.1, a: 0.002 }, load: { kind: "damper", b_load: 2 } });
  assert.deepEqual(analysisBody(s), { ...machineOf(s), locus: { param: "load.b_load" }, linear: { y_amplitude_m: 0.004 } });
  assert.deepEqual(sweepBody(s), { ...machineOf(s), sim: { duration_s: 3 } });
  const bare = opened("");
  assert.deepEqual(analysisBody(bare), { preset: "one", params: { t_h: 600, b_p: 0.1, a: 0.002 }, locus: { param: "t_h" } });
  // A field of the load set by name, and none set where there is no load.
  setField(s, "load.b_load", 3);
  assert.deepEqual(s.load, { kind: "damper", b_load: 3 });
  setField(bare, "load.b_load", 3);
  assert.equal(bare.load, null);
  assert.deepEqual(bare.overrides, {});
  // Changed from the preset: an override that is not the preset's value.
  assert.equal(changedFromPreset(s, "t_h"), true);
  assert.equal(changedFromPreset(s, "b_p"), false);
  s.overrides.b_p = 0.1;
  assert.equal(changedFromPreset(s, "b_p"), false);
  assert.deepEqual(currentParams(s), { t_h: 650, b_p: 0.1, a: 0.002 });
});

test("a view as saved, exactly: only what is set, copies of the state's parts", () => {
  const bare = viewed({});
  assert.deepEqual(viewOf(bare), {
    freq_unit: "hz", locus: "t_h", nyquist: "near", map_x: "t_h", map_y: "b_p", map_color: "growth", sensitivity: "onset_t_h_k",
    sim: {}, fit: { unknowns: [], targets: {} }, monte_carlo: { tolerances: { t_h: 0.02, b_p: 0.1 }, samples: 10000 },
  });
  const full = viewed({
    lin_y_m: 0.004, load: { kind: "damper", b_load: 2 }, map_y: "load.b_load",
    fit: { unknowns: ["a"], targets: { frequency_hz: 12 }, uncertainties: { frequency_hz: 0.1 } },
    compare: { preset: "two", params: { t_h: 550 }, load: { kind: "damper", b_load: 1 } },
  });
  const v = viewOf(full);
  assert.deepEqual(v, {
    freq_unit: "hz", locus: "t_h", nyquist: "near", map_x: "t_h", map_y: "load.b_load", map_color: "growth", sensitivity: "onset_t_h_k",
    lin_y_m: 0.004, load: { kind: "damper", b_load: 2 }, sim: {},
    fit: { unknowns: ["a"], targets: { frequency_hz: 12 }, uncertainties: { frequency_hz: 0.1 } },
    monte_carlo: { tolerances: { t_h: 0.02, b_p: 0.1 }, samples: 10000 },
    compare: { preset: "two", params: { t_h: 550 }, load: { kind: "damper", b_load: 1 } },
  });
  // Copies: editing the saved view leaves the state as it was.
  v.load.b_load = 9;
  v.fit.unknowns.push("b_p");
  v.fit.targets.frequency_hz = 1;
  v.fit.uncertainties.frequency_hz = 1;
  v.monte_carlo.tolerances.t_h = 0.5;
  v.compare.params.t_h = 1;
  v.compare.load.b_load = 9;
  assert.deepEqual(viewOf(full).load, { kind: "damper", b_load: 2 });
  assert.deepEqual(viewOf(full).fit, { unknowns: ["a"], targets: { frequency_hz: 12 }, uncertainties: { frequency_hz: 0.1 } });
  assert.deepEqual(viewOf(full).monte_carlo.tolerances, { t_h: 0.02, b_p: 0.1 });
  assert.deepEqual(viewOf(full).compare, { preset: "two", params: { t_h: 550 }, load: { kind: "damper", b_load: 1 } });
});

test("a pinned configuration's parameters set back to the preset's are no change, with no preset known", () => {
  const s = createState();
  s.overrides = { t_h: 650 };
  assert.equal(changedFromPreset(s, "t_h"), true, "no preset parameters yet: an override is a change");
  assert.equal(changedFromPreset(s, "b_p"), false);
});

test("a variant's query over a record's view that lacks parts: each part against none", () => {
  const s = opened("");
  s.sim = { duration_s: 5 };
  s.steps = [];
  s.fit = { unknowns: ["a", "b_p"], targets: {}, uncertainties: { frequency_hz: 0.1 } };
  const choices = Object.fromEntries(Object.keys(DEFAULT_VIEW).map((k) => [k, s[k]]));
  assert.equal(toQuery(s, { preset: true, ...choices }), "preset=one&sim_duration_s=5&fit=a%2Cb_p&fitsd_frequency_hz=0.1");
  // A record whose fit had no uncertainties yet.
  const base = { ...viewed({}), preset: false, fit: { unknowns: ["a", "b_p"], targets: {} } };
  assert.equal(toQuery(s, base), "sim_duration_s=5&fitsd_frequency_hz=0.1", "the same two unknowns are not written");
  // Two tolerances, each written.
  s.sim = {};
  s.fit = { unknowns: [], targets: {}, uncertainties: {} };
  s.mc = { tolerances: { t_h: 0.05, b_p: 0.2 }, samples: 10000 };
  assert.equal(toQuery(s), "preset=one&mc=t_h%3A0.05%2Cb_p%3A0.2");
});

test("the simulation options carry a controller and steps only where there are some", () => {
  const s = viewed({});
  assert.deepEqual(simOptions(s), {});
  s.sim = { duration_s: 2 };
  s.ctl = { y_amplitude_m: 0.003 };
  assert.deepEqual(simOptions(s), { duration_s: 2, controller: { kind: "stroke", y_amplitude_m: 0.003 } });
  s.ctl = null;
  s.steps = [{ at_s: 1, t_h: 650 }];
  assert.deepEqual(simOptions(s), { duration_s: 2, t_h_steps: [{ at_s: 1, t_h: 650 }] });
  // The steps are copies.
  simOptions(s).t_h_steps[0].t_h = 1;
  assert.equal(s.steps[0].t_h, 650);
});

test("every map axis and the locus take a field of the view's load", () => {
  const load = { kind: "damper", b_load: 1 };
  for (const k of ["locus", "map_x", "map_y"]) {
    assert.equal(viewed({ load, [k]: "load.b_load" })[k], "load.b_load", k);
    assert.equal(opened(`?load_kind=damper&load_b_load=1&${k}=load.b_load`)[k], "load.b_load", k);
  }
});

test("a view's design takes the machine's fields; a variant without the record's design says so", () => {
  const design = { variables: { t_h: { from: 400, to: 700 }, "load.b_load": { from: 1, to: 5 } }, requirements: { frequency_hz: { min: 10 } } };
  assert.deepEqual(viewed({ design, load: { kind: "damper", b_load: 2 } }).design.variables, design.variables);
  assert.deepEqual(viewed({ design }).design.variables, { t_h: { from: 400, to: 700 } }, "no load: no load field");
  const base = { ...viewed({ design }), preset: false };
  const s = viewed({ design });
  assert.equal(toQuery(s, base), "");
  s.design = viewed({}).design;
  assert.equal(toQuery(s, base), "dr=", "an empty list of requirements: none");
  // Over a record with no fit at all, an empty fit writes nothing; two plots are both written.
  const t = viewed({});
  const bare = { preset: false, ...Object.fromEntries(Object.keys(DEFAULT_VIEW).map((k) => [k, t[k]])), mc: t.mc };
  assert.equal(toQuery(t, bare), "");
  t.present = ["locus", "traces"];
  assert.equal(toQuery(t, bare), "present=locus%2Ctraces");
});
