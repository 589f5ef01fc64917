import assert from "node:assert/strict";
import { test } from "node:test";
import { createStore, keyOf } from "../../static/js/store.js";

/** A store whose flushes run when the test says. */
function manual(inputs = { t_h: 600, locus: "t_h" }) {
  const queue = [];
  const store = createStore(inputs, (f) => queue.push(f));
  const flush = () => {
    while (queue.length) queue.shift()();
  };
  return { store, flush, queue };
}

test("changes between two flushes are told once, and only to the subscribers whose selection changed", () => {
  const { store, flush, queue } = manual();
  const seen = { t_h: [], locus: [] };
  store.subscribe((s) => s.inputs.t_h, (v) => seen.t_h.push(v));
  store.subscribe((s) => s.inputs.locus, (v) => seen.locus.push(v));
  flush();
  assert.deepEqual(seen, { t_h: [600], locus: ["t_h"] }, "a new subscriber is told what it reads");
  store.change((s) => { s.t_h = 610; });
  store.change((s) => { s.t_h = 620; });
  assert.equal(queue.length, 1, "one flush is scheduled for both changes");
  flush();
  assert.deepEqual(seen, { t_h: [600, 620], locus: ["t_h"] });
});

test("an answer is current only for the inputs it was asked for: one comparison", () => {
  const { store } = manual();
  store.answer("analysis", { w: 1 }, { preset: "b10b", params: { t_h: 600 } });
  assert.ok(store.current("analysis", { preset: "b10b", params: { t_h: 600 } }));
  assert.ok(!store.current("analysis", { preset: "b10b", params: { t_h: 601 } }));
  assert.ok(!store.current("map", { preset: "b10b", params: { t_h: 600 } }), "no answer is never current");
  assert.deepEqual(store.result("analysis"), { w: 1 });
  assert.equal(keyOf({ a: 1 }), keyOf({ a: 1 }));
});

test("answers of the same engine or the same inputs are told apart from others", () => {
  const { store } = manual();
  const engine = { preset: "b10b", params: { t_h: 600 } };
  store.answer("analysis", {}, { ...engine, locus: { param: "t_h" } });
  store.answer("mc", {}, { ...engine, samples: 100 });
  store.answer("sim", {}, { ...engine, sim: {} });
  store.answer("hb", {}, { ...engine, sim: {} });
  assert.ok(store.sameEngine("mc", "analysis"));
  assert.ok(!store.sameInputs("mc", "analysis"));
  assert.ok(store.sameInputs("hb", "sim"));
  store.answer("mc", {}, { preset: "b10b", params: { t_h: 700 }, samples: 100 });
  assert.ok(!store.sameEngine("mc", "analysis"), "another engine's cloud is not drawn on this locus");
});

test("a subscriber reading an answer is told each new answer, even an equal one", () => {
  const { store, flush } = manual();
  let told = 0;
  store.subscribe((s) => [s.entry("analysis")], () => { told += 1; });
  flush();
  store.answer("analysis", { w: 1 }, {});
  flush();
  store.answer("analysis", { w: 1 }, {});
  flush();
  assert.equal(told, 3);
});

test("what a subscriber changes during a flush is told in the same flush", () => {
  const { store, flush, queue } = manual();
  const drawn = [];
  store.subscribe((s) => [s.entry("analysis")], () => drawn.push(store.result("analysis")));
  // The work: an answer computed at once for every change of the inputs.
  store.subscribe((s) => s.changes, () => store.answer("analysis", { t_h: store.inputs.t_h }, store.inputs));
  flush();
  store.change((s) => { s.t_h = 700; });
  flush();
  assert.deepEqual(drawn.at(-1), { t_h: 700 });
  assert.equal(queue.length, 0, "nothing left for another flush");
});

test("refused values carry their reason until accepted; renew tells a subscriber again", () => {
  const { store, flush } = manual();
  let told = 0;
  const fn = () => { told += 1; };
  store.subscribe((s) => s.anyRefused, fn);
  flush();
  store.refuse("b_p", "-1", "must be at least 0", true);
  assert.deepEqual(store.refused.b_p, { raw: "-1", reason: "must be at least 0", fromCore: true });
  flush();
  store.accept("b_p");
  flush();
  assert.equal(told, 3);
  store.renew(fn);
  flush();
  assert.equal(told, 4, "told again although nothing changed");
});

test("a gesture is the change's until it settles; a failure is its key's until an answer comes", () => {
  const { store, flush } = manual();
  store.change((s) => { s.t_h = 601; }, "drag:t_h");
  assert.equal(store.gesture, "drag:t_h");
  store.settle();
  assert.equal(store.gesture, null);
  store.fail("analysis", "the server is overloaded");
  assert.equal(store.failure("analysis"), "the server is overloaded");
  assert.equal(store.failure("map"), null);
  store.answer("analysis", {}, {});
  assert.equal(store.failure("analysis"), null);
  flush();
});

test("inputs edited in place are seen as changed (a selection is written down when it is read)", () => {
  const { store, flush } = manual({ overrides: {} });
  const seen = [];
  store.subscribe((s) => [s.inputs.overrides], ([o]) => seen.push({ ...o }));
  flush();
  store.change((s) => { s.overrides.t_h = 650; });
  flush();
  assert.deepEqual(seen, [{}, { t_h: 650 }]);
});
