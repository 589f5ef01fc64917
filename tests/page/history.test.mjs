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
