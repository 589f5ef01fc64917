import assert from "node:assert/strict";
import { test } from "node:test";
import { createRegistry, due } from "../../static/js/registry.js";

const chart = { ids: ["plot-x"], title: () => "X", make: () => ({}), fill: () => {} };

test("panels come from their factories, each given the context, in their order", () => {
  const ctx = { store: "the store" };
  const got = [];
  const r = createRegistry([(c) => { got.push(c); return { key: "a" }; }, () => ({ key: "b", csv: () => [["x"]] })], ctx);
  assert.deepEqual(r.panels.map((p) => p.key), ["a", "b"]);
  assert.equal(got[0], ctx);
  assert.equal(r.get("b").key, "b");
});

test("a key used twice is refused at once", () => {
  assert.throws(() => createRegistry([() => ({ key: "a" }), () => ({ key: "a" })], {}), /used twice/);
});

test("an export button finds its chart, or its panel's table", () => {
  const r = createRegistry([() => ({ key: "sim", charts: { traces: chart, pv: chart } }), () => ({ key: "fit", csv: () => [] })], {});
  assert.equal(r.exporter("pv").chart, chart);
  assert.equal(r.exporter("fit").chart, null);
  assert.equal(r.exporter("fit").panel.key, "fit");
  assert.equal(r.exporter("nothing"), null);
});

test("presentation mode offers the charts panels name, in the page's order", () => {
  const r = createRegistry([
    () => ({ key: "locus", element: "panel-locus", present: { locus: "Root locus" } }),
    () => ({ key: "fit" }),
    () => ({ key: "sim", element: "panel-sim", present: { traces: "Time domain" } }),
  ], {});
  assert.deepEqual(r.presentable().map((c) => [c.key, c.label, c.panel.element]), [["locus", "Root locus", "panel-locus"], ["traces", "Time domain", "panel-sim"]]);
});

test("work runs when its `when` says: on every input, while near the screen, or once settled", () => {
  const at = (gesture, near, refused = false) => ({ gesture, near, refused });
  assert.equal(due({ when: "input" }, at("drag", false, true)), "now", "the analysis runs whatever the rest");
  assert.equal(due({ when: "visible" }, at("drag", true)), "now");
  assert.equal(due({ when: "visible" }, at(null, false)), "later", "off screen: when it comes near");
  assert.equal(due({ when: "settled" }, at("drag", true)), "later", "during a drag: when it settles or pauses");
  assert.equal(due({ when: "settled" }, at(null, true)), "now");
  assert.equal(due({ when: "settled" }, at(null, true, true)), "no", "nothing heavy while a value is refused");
});
