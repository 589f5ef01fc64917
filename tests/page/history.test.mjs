import assert from "node:assert/strict";
import { test } from "node:test";
import { createHistory } from "../../static/js/history.js";

function engine() {
  const state = { t_h: 600 };
  const h = createHistory(() => ({ ...state }), (s) => Object.assign(state, s));
  const set = (v, gesture = null) => {
    h.before(gesture);
    state.t_h = v;
  };
  return { state, h, set };
}

test("each change is a step back and forth", () => {
  const { state, h, set } = engine();
  set(610);
  set(620);
  assert.ok(h.undo());
  assert.equal(state.t_h, 610);
  assert.ok(h.undo());
  assert.equal(state.t_h, 600);
  assert.ok(!h.undo(), "nothing before the first");
  assert.ok(h.redo());
  assert.equal(state.t_h, 610);
});

test("a drag is one step however many values it passes, and redo brings back where it ended", () => {
  const { state, h, set } = engine();
  for (const v of [601, 602, 603]) set(v, "drag:t_h");
  h.end();
  h.undo();
  assert.equal(state.t_h, 600);
  h.redo();
  assert.equal(state.t_h, 603);
  assert.ok(!h.canRedo);
});

test("a new change forgets what redo would bring back", () => {
  const { h, set } = engine();
  set(610);
  h.undo();
  set(700);
  assert.ok(!h.canRedo);
  assert.ok(h.canUndo);
});

test("a step that changes nothing is not a step, and the oldest go past the limit", () => {
  const state = { t_h: 600 };
  const h = createHistory(() => ({ ...state }), (s) => Object.assign(state, s), 3);
  h.before();
  h.before();
  assert.ok(h.undo());
  assert.ok(!h.undo(), "the same state twice is one step");
  assert.ok(h.canRedo);
  h.redo();
  for (const v of [601, 602, 603, 604]) {
    h.before();
    state.t_h = v;
  }
  let n = 0;
  while (h.undo()) n += 1;
  assert.equal(n, 3, "three steps kept");
  assert.equal(state.t_h, 601, "the oldest dropped");
  assert.ok(!h.canUndo);
});

test("after an undo the same drag's name starts a new step", () => {
  const state = { t_h: 600 };
  const h = createHistory(() => ({ ...state }), (s) => Object.assign(state, s));
  h.before("drag:t_h");
  state.t_h = 610;
  h.undo();
  h.before("drag:t_h");
  state.t_h = 620;
  assert.ok(h.undo());
  assert.equal(state.t_h, 600);
  assert.ok(h.redo());
  assert.equal(state.t_h, 620);
  // A new gesture after end() of the same name is a new step too.
  h.before("drag:t_h");
  state.t_h = 630;
  h.end();
  h.before("drag:t_h");
  state.t_h = 640;
  h.undo();
  assert.equal(state.t_h, 630);
});

test("a new history has nothing to undo or redo", () => {
  const h = createHistory(() => ({}), () => {});
  assert.equal(h.canUndo, false);
  assert.equal(h.canRedo, false);
  assert.equal(h.undo(), false);
  assert.equal(h.redo(), false);
});
