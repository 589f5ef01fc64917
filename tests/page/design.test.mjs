// The Design panel's problem as the page keeps it (designstate.js): read from views and
// addresses with what the page does not know left out, written back the same, and its bands on
// the plots mapped to and from the requirements' own units.
import assert from "node:assert/strict";
import { test } from "node:test";
import { PRESETS } from "./boot.mjs";

const { checkedDesign, designFromQuery, designQuery, designSpec, emptyDesign, requirementBand, withEnd, bandText } = await import("../../static/js/designstate.js");
const { applyView, createState, fromQuery, toQuery, viewOf } = await import("../../static/js/state.js");
const ids = PRESETS.map((p) => p.id);
const params = ["t_h", "b_p", "a"];
const fieldOk = (k) => params.includes(k) || k === "load.load_resistance_ohm";

function opened(search) {
  const s = createState();
  fromQuery(s, search, ids, []);
  s.presetParams = PRESETS.find((p) => p.id === s.preset).params;
  return s;
}

test("a problem survives the address bar and a saved view: what is written is read back the same", () => {
  const s = opened("?load_kind=alternator&load_motor_constant_n_per_a=2&load_load_resistance_ohm=4&load_inductance_h=0.01&load_coil_resistance_ohm=0.5");
  s.design = {
    variables: { a: { from: 0.001, to: 0.003 }, "load.load_resistance_ohm": {} },
    requirements: { onset_t_h_k: { max: 330 }, frequency_hz: { min: 13, max: 14 }, load_power_w: { min: 0.05 } },
    objective: null,
    pareto: { x: { minimize: "onset_t_h_k" }, y: { maximize: "load_power_w" }, points: 12 },
    seed: 7,
    starts: 8,
  };
  const q = new URLSearchParams(toQuery(s));
  assert.equal(q.get("dv"), "a:0.001:0.003,load.load_resistance_ohm::");
  assert.equal(q.get("dr"), "onset_t_h_k::330,frequency_hz:13:14,load_power_w:0.05:");
  assert.equal(q.get("dpar"), "min:onset_t_h_k,max:load_power_w,12");
  const back = opened(`?${q}`);
  assert.deepEqual(back.design, s.design);
  // A saved view keeps it as the API reads it: only what is set.
  assert.deepEqual(viewOf(s).design, {
    variables: { a: { from: 0.001, to: 0.003 }, "load.load_resistance_ohm": {} },
    requirements: { onset_t_h_k: { max: 330 }, frequency_hz: { min: 13, max: 14 }, load_power_w: { min: 0.05 } },
    pareto: { x: { minimize: "onset_t_h_k" }, y: { maximize: "load_power_w" }, points: 12 },
    seed: 7,
    starts: 8,
  });
  const again = createState();
  applyView(again, viewOf(s));
  assert.deepEqual(again.design.requirements, s.design.requirements);
  // No problem: nothing in the address or the view; an old view without one opens with none.
  assert.equal(toQuery(opened("")), "preset=one");
  assert.equal("design" in viewOf(opened("")), false);
  const old = createState();
  applyView(old, { locus: "b_p" });
  assert.deepEqual(old.design, emptyDesign());
});

test("what the page does not know is left out of a problem", () => {
  const d = checkedDesign({
    variables: { zz: {}, t_h: { from: "x", to: 700 }, b_p: {}, a: {} },
    requirements: { speed: { min: 1 }, onset_t_h_k: {}, frequency_hz: { min: 13, max: NaN } },
    objective: { maximize: "beauty" },
    pareto: { x: { minimize: "onset_t_h_k" }, y: { minimize: "onset_t_h_k" } },
    seed: -1,
    starts: 65,
  }, fieldOk);
  // At most the core's number of variables (two in this model), each known.
  assert.deepEqual(d.variables, { t_h: { to: 700 }, b_p: {} });
  // A band needs a finite end; an unknown figure goes.
  assert.deepEqual(d.requirements, { frequency_hz: { min: 13 } });
  assert.equal(d.objective, null);
  assert.equal(d.pareto, null, "a front needs two different figures");
  assert.equal(d.seed, null);
  assert.equal(d.starts, null);
  assert.deepEqual(designFromQuery(new URLSearchParams("dobj=max:zz&dr=onset_t_h_k:a:"), fieldOk).requirements, {});
  assert.equal(designFromQuery(new URLSearchParams("x=1"), fieldOk), null);
  // An empty list of requirements in the address: none, over a saved record's.
  assert.deepEqual(designFromQuery(new URLSearchParams("dr="), fieldOk), emptyDesign());
  // An objective and a front: the front.
  const both = checkedDesign({ objective: { minimize: "onset_t_h_k" }, pareto: { x: { minimize: "onset_t_h_k" }, y: { maximize: "frequency_hz" } } }, fieldOk);
  assert.equal(both.objective, null);
  assert.ok(both.pareto);
  const q = new URLSearchParams();
  designQuery(emptyDesign(), q);
  assert.equal(q.toString(), "");
  assert.deepEqual(designSpec(emptyDesign()), { variables: {}, requirements: {} });
  // A requirement just added, with no end yet, is none for the API and a saved view.
  assert.deepEqual(designSpec({ ...emptyDesign(), requirements: { onset_t_h_k: {}, frequency_hz: { min: 13 } } }).requirements, { frequency_hz: { min: 13 } });
});

test("a requirement's band maps to the plot and its dragged edge back to the requirement", () => {
  const set = [];
  const setEnd = (fig, which, v) => set.push([fig, which, v]);
  const design = { requirements: { frequency_hz: { min: 13, max: 14 }, gain_margin_db: { max: -3 }, growth_rate_per_s: { min: 0.5 } } };
  // The frequency on a locus drawn in rad/s: Im s = 2π f, mirrored for the conjugate poles.
  const f = requirementBand(design, "frequency_hz", { axis: "y", scale: 2 * Math.PI, mirror: true }, setEnd);
  assert.ok(Math.abs(f.lo - 26 * Math.PI) < 1e-12 && Math.abs(f.hi - 28 * Math.PI) < 1e-12);
  assert.equal(f.mirror, true);
  f.set("hi", 30 * Math.PI);
  assert.deepEqual(set.pop(), ["frequency_hz", "max", 15]);
  // The gain margin on the magnitude plot: |L| = −GM, so its max is the band's lower edge.
  const g = requirementBand(design, "gain_margin_db", { axis: "y", scale: -1 }, setEnd);
  assert.deepEqual([g.lo, g.hi], [3, null]);
  g.set("lo", 6);
  assert.deepEqual(set.pop(), ["gain_margin_db", "max", -6]);
  // The phase margin added to the −180° the phase is read from.
  const p = requirementBand({ requirements: { phase_margin_deg: { min: -20, max: -10 } } }, "phase_margin_deg", { axis: "y", offset: -180 }, setEnd);
  assert.deepEqual([p.lo, p.hi], [-200, -190]);
  p.set("hi", -185);
  assert.deepEqual(set.pop(), ["phase_margin_deg", "max", -5]);
  assert.equal(requirementBand(design, "onset_t_h_k", { axis: "x" }, setEnd), null);
  assert.equal(requirementBand({ requirements: { onset_t_h_k: {} } }, "onset_t_h_k", { axis: "x" }, setEnd), null, "just added, no end yet");
  assert.equal(bandText("onset_t_h_k", {}), "(no bound yet)");
  // Labels in the page's unit; a band kept in order while an edge is dragged past the other.
  assert.equal(bandText("frequency_hz", { min: 13, max: 14 }), "13–14 Hz");
  assert.equal(bandText("frequency_hz", { min: 13 }, "rad_s"), "≥ 81.68 rad/s");
  assert.equal(bandText("onset_t_h_k", { max: 330 }), "≤ 330 K");
  assert.deepEqual(withEnd({ min: 13, max: 14 }, "min", 15), { min: 14, max: 14 });
  assert.deepEqual(withEnd({ min: 13, max: 14 }, "max", 12), { min: 13, max: 13 });
  assert.deepEqual(withEnd({ min: 13 }, "max", 20), { min: 13, max: 20 });
});
