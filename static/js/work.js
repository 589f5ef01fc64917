// Runs the panels' work (registry.js): after every flush of the store, each panel says what it
// wants for the inputs now; what is due is asked of the core — on this thread at once where the
// page computes here and the work has no lane, otherwise by a latest-wins requester of its own
// (api.js) — and each answer is stored with the inputs it answers. The same inputs are not asked
// for twice in a row, answered or refused (a refusal stands until the inputs change); work that waits (for the screen, for the gesture to settle or pause) runs
// when it may.

import { createRequester } from "./api.js";
import { due } from "./registry.js";
import { keyOf } from "./store.js";

/**
 * @param {object} registry registry.js
 * @param {object} store store.js
 * @param {{now, call}} compute compute.js
 * @param {(panel) => boolean} near whether the panel's section is near the screen
 */
export function createWork(registry, store, compute, near) {
  const asked = new Map(); // panel key -> the key of the inputs last asked for
  const requesters = new Map();
  const timers = new Map();

  /** What the answer is stored as having answered. */
  const answers = (work) => work.for ?? work.body;

  const settle = (p, res, work, ok) => {
    if (ok) store.answer(p.key, res, answers(work));
    else p.error?.(res, work);
  };

  function requester(p) {
    if (!requesters.has(p.key)) {
      requesters.set(p.key, createRequester(
        (work) => compute.call(work.op, work.body, work.lane),
        (res, _tag, work) => settle(p, res, work, true),
        (err, _tag, work) => settle(p, err, work, false),
      ));
    }
    return requesters.get(p.key);
  }

  function send(p, work) {
    asked.set(p.key, keyOf(answers(work)));
    if (!work.lane && compute.now) {
      const r = compute.now(work.op, work.body);
      settle(p, r.body, work, r.ok);
    } else {
      requester(p).request(work, store.gesture);
    }
  }

  /** Asks for what each panel wants now, if it is due and not asked for already. */
  function run() {
    const refused = store.anyRefused;
    for (const p of registry.panels) {
      if (!p.request) continue;
      const work = p.request(store.inputs, store);
      clearTimeout(timers.get(p.key));
      if (!work || asked.get(p.key) === keyOf(answers(work))) continue;
      const when = due(work, { gesture: store.gesture, near: near(p), refused });
      if (when === "now") send(p, work);
      // Followed during a drag once it pauses: each redraw of the analysis gets the machine first.
      else if (when === "later" && work.pause && near(p)) timers.set(p.key, setTimeout(() => send(p, work), work.pause));
    }
  }

  return {
    run,
    /** Forgets what `key` asked for: its work runs again however alike (its answer forgotten). */
    again(key) {
      asked.delete(key);
    },
  };
}
