// A Web Worker that runs the core's WebAssembly module (core.js): it is sent the compiled module
// once and answers {ready}; then each {id, op, body} (an operation's name and its request JSON) is
// answered {id, status, bytes} — the response JSON, the bytes the server sends for the same
// request. One message in, one message out, in order.

import { instantiate } from "./core.js";

let module = null;
let core = null;

self.onmessage = async (e) => {
  const m = e.data;
  if (m.module) {
    try {
      module = m.module;
      core = await instantiate(module);
      self.postMessage({ ready: true });
    } catch (err) {
      self.postMessage({ ready: false, error: String(err) });
    }
    return;
  }
  try {
    const { status, bytes } = core.raw(m.op, m.body);
    self.postMessage({ id: m.id, status, bytes }, [bytes.buffer]);
  } catch (err) {
    // A trap (a bug in the core) leaves the instance unusable: start a fresh one.
    self.postMessage({ id: m.id, status: 500, error: `the in-browser core failed: ${err}` });
    core = await instantiate(module);
  }
};
