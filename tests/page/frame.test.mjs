import assert from "node:assert/strict";
import { test } from "node:test";
import { perFrame } from "../../static/js/frame.js";

test("the first render of a frame runs right after its event, a second one waits for the next frame", () => {
  const frames = [], soon = [];
  const schedule = perFrame((f) => frames.push(f), (f) => soon.push(f));
  const ran = [];
  schedule(() => ran.push("a"));
  assert.equal(soon.length, 1, "the first: as soon as the event has run");
  soon.shift()();
  schedule(() => ran.push("b"));
  assert.equal(soon.length, 0, "the second in the same frame: not before the next frame");
  assert.deepEqual(ran, ["a"]);
  // The next frame: the frame's reset, then the render that waited.
  for (const f of frames.splice(0)) f();
  assert.deepEqual(ran, ["a", "b"]);
});
