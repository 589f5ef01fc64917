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

test("subscribers that keep changing what they read stop after eight passes; the rest waits for the next flush", () => {
  const { store, queue } = manual({ n: 0 });
  let passes = 0;
  store.subscribe((s) => s.changes, () => {
    passes += 1;
    store.change((s) => { s.n += 1; });
  });
  queue.shift()();
  assert.equal(passes, 8, "one flush tells it eight times at most");
  assert.equal(queue.length, 1, "the next flush is scheduled, once");
  queue.shift()();
  assert.equal(passes, 16);
  assert.equal(queue.length, 1);
  // A change while that flush waits schedules no second one.
  store.change((s) => { s.n += 1; });
  assert.equal(queue.length, 1);
});

test("a flush tells nothing that did not change, and one scheduled flush covers a change made before it runs", () => {
  const { store, flush, queue } = manual({ t_h: 600, b_p: 1 });
  const told = [];
  store.subscribe((s) => s.inputs.t_h, (v) => told.push(["t_h", v]));
  store.subscribe((s) => s.inputs.b_p, (v) => told.push(["b_p", v]));
  assert.equal(queue.length, 1, "two subscriptions, one flush");
  flush();
  store.change((s) => { s.b_p = 2; });
  flush();
  assert.deepEqual(told, [["t_h", 600], ["b_p", 1], ["b_p", 2]]);
  flush();
  assert.equal(told.length, 3, "a flush with no change tells no one");
  // Unsubscribed: never told again.
  const { store: s2, flush: f2 } = manual({ t_h: 600 });
  const seen = [];
  const off = s2.subscribe((s) => s.inputs.t_h, (v) => seen.push(v));
  f2();
  off();
  s2.change((s) => { s.t_h = 1; });
  f2();
  assert.deepEqual(seen, [600]);
});

test("a list is compared item by item, an answer by identity, anything else by value", () => {
  const { store, flush } = manual({ list: [1, 2] });
  let told = 0;
  store.subscribe((s) => [s.inputs.list, s.entry("x")], () => { told += 1; });
  flush();
  store.change((s) => { s.list = [1, 2]; });
  flush();
  assert.equal(told, 1, "an equal list is no change");
  store.change((s) => { s.list = [1, 2, 3]; });
  flush();
  assert.equal(told, 2, "a longer list is");
  store.change((s) => { s.list = [1, 3, 3]; });
  flush();
  assert.equal(told, 3, "an item changed is");
  store.change((s) => { s.list = [1, 3]; });
  flush();
  assert.equal(told, 4, "a shorter list is");
  // A selection that stops being a list is a change.
  const { store: t, flush: g } = manual({ v: [1] });
  let n = 0;
  t.subscribe((s) => s.inputs.v, () => { n += 1; });
  g();
  t.change((s) => { s.v = "1"; });
  g();
  t.change((s) => { s.v = ["1"]; });
  g();
  assert.equal(n, 3);
  // A list of one number and the number itself read alike as text ("5"): still a change.
  t.change((s) => { s.v = [5]; });
  g();
  t.change((s) => { s.v = 5; });
  g();
  assert.equal(n, 5);
});

test("forgetting an answer tells its readers; forgetting none tells no one; accepting a value never refused changes nothing", () => {
  const { store, flush, queue } = manual();
  let told = 0;
  store.subscribe((s) => [s.entry("pin")], () => { told += 1; });
  store.answer("pin", 1, {});
  flush();
  store.forget("pin");
  assert.equal(store.entry("pin"), null);
  assert.equal(store.result("pin"), null);
  flush();
  assert.equal(told, 2);
  store.forget("pin");
  store.accept("t_h");
  assert.equal(queue.length, 0, "nothing scheduled");
  assert.equal(store.anyRefused, false);
  store.refuse("t_h", "x", "not a number");
  assert.deepEqual(store.refused.t_h, { raw: "x", reason: "not a number", fromCore: false });
  assert.equal(store.anyRefused, true);
  // Settling with no gesture going on changes nothing either.
  flush();
  store.settle();
  assert.equal(queue.length, 0);
  assert.equal(store.changes, 0);
  store.change(() => {});
  assert.equal(store.changes, 1);
  assert.equal(store.gesture, null);
  store.answer("pin", 2, {});
  assert.equal(store.sameInputs("pin", "zz"), false, "one answer missing: not the same");
  assert.equal(store.sameInputs("zz", "pin"), false);
  assert.equal(store.sameEngine("zz", "pin"), false);
  assert.equal(store.sameEngine("pin", "zz"), false);
});

test("an answer's engine is its preset and parameters, nothing else of its inputs", () => {
  const { store } = manual();
  store.answer("a", 1, { preset: "one", params: { t_h: 1 }, locus: "t_h" });
  store.answer("b", 2, { preset: "one", params: { t_h: 1 }, sim: {} });
  store.answer("c", 3, { preset: "two", params: { t_h: 1 } });
  assert.ok(store.sameEngine("a", "b"));
  assert.ok(!store.sameEngine("a", "c"), "another preset");
  assert.ok(!store.sameInputs("a", "b"));
  assert.equal(keyOf([1, "a"]), '[1,"a"]');
});

test("a new subscriber is told once even of nothing, and renew tells only the subscriber named", () => {
  const { store, flush } = manual({});
  const told = { a: 0, b: 0 };
  const a = () => { told.a += 1; };
  const b = () => { told.b += 1; };
  store.subscribe((s) => s.inputs.missing, a);
  store.subscribe((s) => s.inputs.missing, b);
  flush();
  assert.deepEqual(told, { a: 1, b: 1 }, "undefined is read too");
  store.renew(a);
  flush();
  assert.deepEqual(told, { a: 2, b: 1 });
});
