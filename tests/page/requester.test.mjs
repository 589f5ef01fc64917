import assert from "node:assert/strict";
import { test } from "node:test";
import { createRequester } from "../../static/js/api.js";

/** A send whose answers the test gives, one by one. */
function controlled() {
  const calls = [];
  const send = (body) => new Promise((resolve) => calls.push({ body, answer: (b) => resolve({ ok: true, body: b }), refuse: (b) => resolve({ ok: false, body: b }) }));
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
  const r = createRequester(() => Promise.reject(new Error("offline")), () => {}, (err) => errors.push(err));
  r.request("a");
  await settled();
  assert.deepEqual(errors, [{ error: "The server did not answer (offline).", fields: [] }]);
});

test("a refusal goes to the error path for the newest state only, with its tag and body", async () => {
  const { calls, send } = controlled();
  const results = [], errors = [];
  const r = createRequester(send, (res, tag, body) => results.push([res, tag, body]), (err, tag, body) => errors.push([err, tag, body]));
  assert.equal(r.request("a"), 1);
  assert.equal(r.latest, 1);
  calls[0].refuse({ error: "bad" });
  await settled();
  assert.deepEqual(errors, [[{ error: "bad" }, 1, "a"]]);
  assert.deepEqual(results, []);
  // A refusal of a state since changed is dropped like an answer.
  r.request("b");
  r.request("c");
  assert.equal(r.latest, 3);
  calls[1].refuse({ error: "stale" });
  await settled();
  assert.equal(errors.length, 1);
  calls[2].answer("C");
  await settled();
  assert.deepEqual(results, [["C", 3, "c"]]);
});

test("a failure to send for a state since changed is dropped; the next want still goes out", async () => {
  let n = 0;
  const pending = [];
  const send = (body) => {
    n += 1;
    return n === 1 ? new Promise((_, reject) => pending.push(() => reject(new Error("down")))) : Promise.resolve({ ok: true, body: body.toUpperCase() });
  };
  const results = [], errors = [];
  const r = createRequester(send, (res) => results.push(res), (err) => errors.push(err));
  r.request("a");
  r.request("b");
  pending[0]();
  await settled();
  await settled();
  assert.deepEqual(errors, [], "a's failure is not shown: b is wanted now");
  assert.deepEqual(results, ["B"]);
});

test("another gesture, or none, drops the answers of a drag still in flight", async () => {
  const { calls, send } = controlled();
  const got = [];
  const r = createRequester(send, (res) => got.push(res), () => {});
  r.request("a", "drag:t_h");
  r.request("b", "drag:b_p");
  calls[0].answer("A");
  await settled();
  assert.deepEqual(got, [], "a drag of another slider is another state");
  calls[1].answer("B");
  await settled();
  r.request("c", "drag:t_h");
  r.request("d");
  calls[2].answer("C");
  await settled();
  assert.deepEqual(got, ["B"], "a change outside the drag drops its answer");
});

test("a response's body, and the error shape where it is not JSON", async () => {
  const { createServer } = await import("node:http");
  const seen = [];
  const server = createServer((req, res) => {
    let text = "";
    req.on("data", (c) => { text += c; });
    req.on("end", () => {
      seen.push({ method: req.method, type: req.headers["content-type"], accept: req.headers.accept, text });
      if (req.url === "/json") {
        res.writeHead(422, { "content-type": "application/json" });
        res.end(JSON.stringify({ error: "invalid", fields: [{ field: "t_h", reason: "must be positive" }] }));
      } else {
        res.writeHead(502, { "content-type": "text/html" });
        res.end("<h1>Bad gateway</h1>");
      }
    });
  });
  await new Promise((r) => server.listen(0, "127.0.0.1", r));
  const base = `http://127.0.0.1:${server.address().port}`;
  try {
    const { postJson } = await import("../../static/js/api.js");
    const a = await postJson(`${base}/json`, { t_h: -1 });
    assert.deepEqual(a, { ok: false, status: 422, body: { error: "invalid", fields: [{ field: "t_h", reason: "must be positive" }] } });
    assert.deepEqual(seen[0], { method: "POST", type: "application/json", accept: "application/json", text: '{"t_h":-1}' });
    const b = await postJson(`${base}/html`, {});
    assert.deepEqual(b, { ok: false, status: 502, body: { error: "the server answered 502", fields: [] } });
  } finally {
    server.close();
  }
});

test("an error in words: the message, then each field and its reason", async () => {
  const { describeError } = await import("../../static/js/api.js");
  assert.equal(describeError({ error: "invalid", fields: [{ field: "t_h", reason: "too cold" }, { field: "a", reason: "negative" }] }), "invalid — t_h: too cold; a: negative");
  assert.equal(describeError({ error: "invalid", fields: [] }), "invalid");
  assert.equal(describeError({ error: "down" }), "down");
});
