// A Web Worker that runs the core's WebAssembly modules (core.js): it is sent the compiled
// workers' modules once, `{modules: {name: module}, moduleOf: {op: name}}`, and answers {ready};
// then each {id, op, body} (an operation's name and its request JSON) is answered by the module
// that holds the operation, {id, status, bytes} — the response JSON, the bytes the server sends
// for the same request. One message in, one message out, in order; a long search also sends
// {id, progress: [done, total]} as it goes.

import { instantiate } from "./core.js";

let modules = null;
let moduleOf = null;
const cores = {};
let running = null; // the id of the request being answered, for its progress
let told = 0; // when progress was last sent (ms): at most one message a frame

function progress(done, total) {
  const now = performance.now();
  if (done < total && now - told < 16) return;
  told = now;
  self.postMessage({ id: running, progress: [done, total] });
}

self.onmessage = async (e) => {
  const m = e.data;
  if (m.modules) {
    try {
      ({ modules, moduleOf } = m);
      for (const [name, module] of Object.entries(modules)) cores[name] = await instantiate(module, progress);
      self.postMessage({ ready: true });
    } catch (err) {
      self.postMessage({ ready: false, error: String(err) });
    }
    return;
  }
  const name = moduleOf[m.op];
  running = m.id;
  try {
    const { status, bytes } = cores[name].raw(m.op, m.body);
    self.postMessage({ id: m.id, status, bytes }, [bytes.buffer]);
  } catch (err) {
    // A trap (a bug in the core) leaves the instance unusable: start a fresh one.
    self.postMessage({ id: m.id, status: 500, error: `the in-browser core failed: ${err}` });
    if (name) cores[name] = await instantiate(modules[name], progress);
  }
};
