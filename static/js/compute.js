// Where the page's numbers are computed. In this browser, by the core's WebAssembly module: the
// analysis on the main thread, synchronously on every input (a few milliseconds: the plots are
// drawn before the frame that shows the input), and everything heavier in Web Workers, one per
// lane so that a long load sweep never holds up the design map — "map", "sim" (time domain),
// "jobs" (load sweep, fit, checking a file), "uncertainty" (sensitivities, Monte Carlo). Or on the server: the same requests to /api/{op},
// the same answers. The page falls back to the server when the module cannot run here (and says
// why); `?compute=server` chooses the server.

import { instantiate, parse } from "./core.js";

const LANES = ["map", "sim", "jobs", "uncertainty"];
const READY_TIMEOUT_MS = 15000;

/** The server's answer to `op` on `body`: {ok, status, body}; rejects when it cannot be reached. */
async function viaServer(op, body) {
  const res = await fetch(`/api/${op}`, {
    method: "POST",
    headers: { "content-type": "application/json", accept: "application/json" },
    body: JSON.stringify(body),
  });
  return { ok: res.ok, status: res.status, body: await res.json() };
}

/** One worker: requests answered in order. */
function lane(module) {
  const worker = new Worker("/static/js/worker.js", { type: "module" });
  const pending = new Map();
  let next = 0;
  const ready = new Promise((resolve, reject) => {
    worker.onmessage = (e) => {
      if (!e.data.ready) return reject(new Error(e.data.error));
      resolve();
      worker.onmessage = (m) => {
        const { id, status, bytes, error } = m.data;
        const p = pending.get(id);
        pending.delete(id);
        if (!p) return;
        if (error) p.reject(new Error(error));
        else p.resolve(parse({ status, bytes }));
      };
    };
    worker.onerror = (e) => reject(new Error(e.message || "the worker did not start"));
  });
  worker.postMessage({ module });
  return {
    ready,
    call(op, body) {
      const id = next++;
      return new Promise((resolve, reject) => {
        pending.set(id, { resolve, reject });
        worker.postMessage({ id, op, body: JSON.stringify(body) });
      });
    },
  };
}

function timeout(ms) {
  return new Promise((_, reject) => setTimeout(() => reject(new Error(`no answer in ${ms / 1000} s`)), ms));
}

/**
 * @param {string|null} coreUrl the module's URL (null: the server has none)
 * @param {boolean} forceServer `?compute=server`
 * @returns {Promise<{local, forced, reason, now, call}>} `now(op, body)` answers at once on this
 *   thread ({ok, status, body}; local only); `call(op, body, lane)` resolves to the same.
 */
export async function createCompute(coreUrl, forceServer) {
  const server = (reason) => ({
    local: false,
    forced: forceServer,
    reason,
    now: null,
    call: (op, body) => viaServer(op, body),
  });
  if (forceServer) return server("chosen in the address (compute=server)");
  if (!coreUrl) return server("this server was built without the in-browser module");
  if (typeof WebAssembly === "undefined" || typeof Worker === "undefined") {
    return server("this browser cannot run WebAssembly in workers");
  }
  try {
    const module = await WebAssembly.compileStreaming(fetch(coreUrl));
    let here = await instantiate(module);
    const lanes = Object.fromEntries(LANES.map((name) => [name, lane(module)]));
    await Promise.race([Promise.all(Object.values(lanes).map((l) => l.ready)), timeout(READY_TIMEOUT_MS)]);
    return {
      local: true,
      forced: false,
      reason: null,
      now(op, body) {
        try {
          return parse(here.raw(op, JSON.stringify(body)));
        } catch (err) {
          // A trap (a bug in the core) leaves the instance unusable: a fresh one for next time.
          instantiate(module).then((c) => { here = c; });
          return { ok: false, status: 500, body: { error: `the in-browser core failed: ${err}`, fields: [] } };
        }
      },
      call: (op, body, name) => lanes[name].call(op, body),
    };
  } catch (err) {
    return server(`the in-browser module could not start (${err.message})`);
  }
}
