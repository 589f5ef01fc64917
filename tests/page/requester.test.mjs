import assert from "node:assert/strict";
import { test } from "node:test";
import { createRequester } from "../../static/js/api.js";

/** A send whose answers the test gives, one by one. */
function controlled() {
  const calls = [];
  const send = (body) => new Promise((resolve) => calls.push({ body, answer: (b) => resolve({ ok: true, body: b }) }));
  return { calls, send };
}
const settled = () => new Promise((r) => setImmediate(r));

test("one request in flight; the latest wanted is sent next and older wants are dropped", async () => {
  const { calls, send } = controlled();
  const got = [];
  const r = createRequester(send, (res, tag, body) => got.push([res, tag, body]), () => {});
  r.request("a");
  r.request("b");
  r.request("c");
  assert.equal(calls.length, 1, "only the first is in flight");
  calls[0].answer("A");
  await settled();
  assert.deepEqual(calls.map((c) => c.body), ["a", "c"], "b was never sent");
  assert.deepEqual(got, [], "the answer to a state since changed is dropped");
  calls[1].answer("C");
  await settled();
  assert.deepEqual(got, [["C", 3, "c"]], "the newest answer, with its tag and body");
});

test("within one gesture each answer is drawn as it comes", async () => {
  const { calls, send } = controlled();
  const got = [];
  const r = createRequester(send, (res) => got.push(res), () => {});
  r.request("a", "drag");
  r.request("b", "drag");
  calls[0].answer("A");
  await settled();
  calls[1].answer("B");
  await settled();
  assert.deepEqual(got, ["A", "B"]);
});

test("a request that cannot be sent is an error for the newest state", async () => {
  const errors = [];
  const r = createRequester(() => Promise.reject(new Error("offline")), () => {}, (err) => errors.push(err.error));
  r.request("a");
  await settled();
  assert.deepEqual(errors, ["The server did not answer (offline)."]);
});
