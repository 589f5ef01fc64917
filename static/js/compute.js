// Where the page's numbers are computed. In this browser, by the core's WebAssembly modules: the
// analysis on the main thread by the small `redraw` module, synchronously on every input (a few
// milliseconds: the plots are drawn before the frame that shows the input), and everything
// heavier in Web Workers, one per lane so that a long load sweep never holds up the design map —
// "map", "sim" (time domain), "jobs" (load sweep, fit, checking a file), "uncertainty"
// (sensitivities, Monte Carlo), "design" (design to requirements, start it here; cancellable) — each running the workers' modules (`nonlinear`, `linear`: each
// operation in the one that holds it). The workers' modules are fetched and compiled once the
// page has drawn, so the first paint waits only for the redraw module; the workers start with
// the page, so it keeps working offline once loaded. Or on the server: the same requests to
// /api/{op}, the same answers. The page falls back to the server when the redraw module cannot
// run here (and says why), and a lane whose modules cannot start sends its work to the server;
// `?compute=server` chooses the server.

import { instantiate, parse } from "./core.js";

const READY_TIMEOUT_MS = 15000;

/** The server's answer to `op` on `body`: {ok, status, body}; rejects when it cannot be reached
 * (or `signal` aborts it). */
async function viaServer(op, body, signal) {
  try {
    const res = await fetch(`/api/${op}`, {
      method: "POST",
      headers: { "content-type": "application/json", accept: "application/json" },
      body: JSON.stringify(body),
      signal,
    });
    return { ok: res.ok, status: res.status, body: await res.json() };
  } catch (err) {
    throw err.name === "AbortError" ? cancelled() : err;
  }
}

const LANES = ["map", "sim", "jobs", "uncertainty", "design"];

/** What a cancelled request rejects with. */
export const CANCELLED = "cancelled";
const cancelled = () => Object.assign(new Error("cancelled"), { name: CANCELLED });

/** One worker, given the workers' modules (a promise of `{name: compiled}`) and which module
 * answers each operation: requests answered in order; `cancel` ends the worker and starts a
 * fresh one (a search inside the module cannot be interrupted otherwise). */
function lane(modules, moduleOf) {
  const pending = new Map();
  let next = 0;
  let worker = null;
  let ready = null;
  let server = new AbortController(); // the requests sent to the server instead
  function start() {
    worker = new Worker("/static/js/worker.js", { type: "module" });
    const started = new Promise((resolve, reject) => {
      worker.onmessage = (e) => {
        if (!e.data.ready) return reject(new Error(e.data.error));
        worker.onmessage = (m) => {
          const { id, status, bytes, error, progress } = m.data;
          const p = pending.get(id);
          if (progress) return p?.onProgress?.(...progress);
          pending.delete(id);
          if (!p) return;
          if (error) p.reject(new Error(error));
          else p.resolve(parse({ status, bytes }));
        };
        resolve();
      };
      worker.onerror = (e) => reject(new Error(e.message || "the worker did not start"));
    });
    started.catch(() => {}); // a worker that fails is answered by `ready` below, not left unhandled
    const w = worker;
    modules.then((compiled) => w.postMessage({ modules: compiled, moduleOf }), () => {});
    ready = Promise.race([modules.then(() => started), timeout(READY_TIMEOUT_MS)]).then(() => true, () => false);
  }
  start();
  return {
    async call(op, body, onProgress) {
      // A worker (or a module) that cannot start: this request goes to the server instead.
      if (!(await ready)) return viaServer(op, body, server.signal);
      const id = next++;
      return new Promise((resolve, reject) => {
        pending.set(id, { resolve, reject, onProgress });
        worker.postMessage({ id, op, body: JSON.stringify(body) });
      });
    },
    cancel() {
      worker.terminate();
      for (const p of pending.values()) p.reject(cancelled());
      pending.clear();
      server.abort();
      server = new AbortController();
      start();
    },
  };
}

function timeout(ms) {
  return new Promise((_, reject) => setTimeout(() => reject(new Error(`no answer in ${ms / 1000} s`)), ms));
}

/**
 * @param {object|null} modules the core's modules, `{name: {url, ops}}` (null: the server has none)
 * @param {boolean} forceServer `?compute=server`
 * @returns {Promise<{local, forced, reason, now, call, cancel}>} `now(op, body)` answers at once
 *   on this thread ({ok, status, body}; local only, the redraw module's operations); `call(op,
 *   body, lane, onProgress)` resolves to the same (`onProgress(done, total)` hears a long
 *   search's progress, in a worker); `cancel(lane)` rejects what the lane is working on with
 *   an error named CANCELLED.
 */
export async function createCompute(modules, forceServer) {
  const server = (reason) => {
    const aborts = Object.fromEntries(LANES.map((name) => [name, new AbortController()]));
    return {
      local: false,
      forced: forceServer,
      reason,
      now: null,
      call: (op, body, name) => viaServer(op, body, aborts[name]?.signal),
      cancel(name) {
        aborts[name]?.abort();
        aborts[name] = new AbortController();
      },
    };
  };
  if (forceServer) return server("chosen in the address (compute=server)");
  if (!modules) return server("this server was built without the in-browser module");
  if (typeof WebAssembly === "undefined" || typeof Worker === "undefined") {
    return server("this browser cannot run WebAssembly in workers");
  }
  try {
    const redraw = await WebAssembly.compileStreaming(fetch(modules.redraw.url));
    let here = await instantiate(redraw);
    // The workers' modules, fetched and compiled once the page has drawn (cached for good).
    const heavy = Object.keys(modules).filter((name) => name !== "redraw");
    const compiled = new Promise((resolve) => setTimeout(resolve, 0)).then(async () =>
      Object.fromEntries(await Promise.all(heavy.map(async (name) => [name, await WebAssembly.compileStreaming(fetch(modules[name].url))]))));
    const moduleOf = Object.fromEntries(heavy.flatMap((name) => modules[name].ops.map((op) => [op, name])));
    const lanes = Object.fromEntries(LANES.map((name) => [name, lane(compiled, moduleOf)]));
    return {
      local: true,
      forced: false,
      reason: null,
      now(op, body) {
        try {
          return parse(here.raw(op, JSON.stringify(body)));
        } catch (err) {
          // A trap (a bug in the core) leaves the instance unusable: a fresh one for next time.
          instantiate(redraw).then((c) => { here = c; });
          return { ok: false, status: 500, body: { error: `the in-browser core failed: ${err}`, fields: [] } };
        }
      },
      call: (op, body, name, onProgress) => lanes[name].call(op, body, onProgress),
      cancel: (name) => lanes[name].cancel(),
    };
  } catch (err) {
    return server(`the in-browser module could not start (${err.message})`);
  }
}
