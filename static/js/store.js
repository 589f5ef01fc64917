// The page's one store: the inputs (state.js's state object: preset, parameters, load, view),
// every answer of the core with the inputs it answers, and the values refused with their reasons.
// Whether an answer is current is one comparison, the same everywhere: the inputs it was asked for
// against the inputs that would be asked now (`current`), or two answers' (`sameInputs`,
// `sameEngine`). Subscribers name what they read
// (`subscribe(select, fn)`); changes are gathered and each subscriber is told once per flush, and
// only when what it reads has changed. When a flush runs is the caller's (`schedule`): the page
// gives it one render per animation frame, a test runs it by hand. No DOM here.

/** The key two inputs are compared by: equal keys, the same inputs. */
export const keyOf = (v) => JSON.stringify(v);

/** Passes of one flush at most: subscribers that change what others read are told within it. */
const MAX_PASSES = 8;

/**
 * An answer as stored: a new one each time one arrives, so that subscribers compare it by
 * identity; with the key of the inputs it answers and of the engine among them (every request
 * names the engine by its `preset` and `params`).
 */
class Answer {
  constructor(value, inputs) {
    this.value = value;
    this.for = keyOf(inputs);
    this.engine = keyOf([inputs.preset, inputs.params]);
  }
}

/**
 * What a selection is compared by: an answer by identity (a new one each time one arrives), a list
 * item by item, anything else by value — written down when it is read, since the inputs are edited
 * in place.
 */
const signature = (v) => (Array.isArray(v) ? v.map(signature) : v instanceof Answer ? v : keyOf(v));
const same = (a, b) => (Array.isArray(a) ? Array.isArray(b) && a.length === b.length && a.every((x, i) => same(x, b[i])) : a === b);

/**
 * @param {object} inputs the state the page edits (state.js `createState()`)
 * @param {(flush: () => void) => void} schedule runs `flush` later (once per call)
 */
export function createStore(inputs, schedule) {
  const answers = new Map();
  /** name -> {raw, reason, fromCore}: a value typed that the page or the core refused. */
  const refused = {};
  const subscribers = [];
  let gesture = null; // the continuous gesture going on (a slider's drag), or null
  const failures = new Map(); // key -> why its last request got no answer
  let pending = false;
  let flushing = false;
  let dirty = false; // something changed during a flush: its subscribers are asked again
  let changes = 0; // how many changes of the inputs, ever (for subscribers that follow every one)

  const touch = () => {
    if (flushing) dirty = true;
    if (pending || flushing) return;
    pending = true;
    schedule(flush);
  };

  /** Tells each subscriber whose selection changed; what they change is told in the same flush
   * (an answer computed at once is drawn in the frame of the input that asked for it). */
  function flush() {
    pending = false;
    flushing = true;
    try {
      for (let pass = 0; pass < MAX_PASSES; pass++) {
        dirty = false;
        for (const s of [...subscribers]) {
          const now = s.select(store);
          const sig = signature(now);
          if (s.seen && same(sig, s.last)) continue;
          s.seen = true;
          s.last = sig;
          s.fn(now, store);
        }
        if (!dirty) return;
      }
      // Subscribers that keep changing what they read: the rest waits for the next flush.
      touchLater();
    } finally {
      flushing = false;
    }
  }
  const touchLater = () => {
    pending = true;
    schedule(flush);
  };

  const store = {
    inputs,
    /** Changes the inputs (`mutate(inputs)`), within `gestureName` (a drag) or as a change of its own. */
    change(mutate, gestureName = null) {
      mutate(inputs);
      gesture = gestureName;
      changes += 1;
      touch();
    },
    /** The gesture ended: what waits for a settled state may run. */
    settle() {
      if (gesture === null) return;
      gesture = null;
      touch();
    },
    get gesture() {
      return gesture;
    },
    get changes() {
      return changes;
    },
    /** Stores `value` as the answer `key` for `asked` (the inputs it was computed from). */
    answer(key, value, asked) {
      answers.set(key, new Answer(value, asked));
      failures.delete(key);
      touch();
    },
    /** Forgets the answer `key` (what it answered no longer exists, as a pin taken away). */
    forget(key) {
      if (answers.delete(key)) touch();
    },
    /** The answer `key`, or null. */
    result(key) {
      return answers.get(key)?.value ?? null;
    },
    /** The stored answer itself (for a subscriber's selection: a new one each time). */
    entry(key) {
      return answers.get(key) ?? null;
    },
    /** Whether the answer `key` answers `asked`: the one staleness test of the page. */
    current(key, asked) {
      return answers.get(key)?.for === keyOf(asked);
    },
    /** Whether answers `a` and `b` answer the same inputs (a prediction beside a simulation). */
    sameInputs(a, b) {
      const x = answers.get(a), y = answers.get(b);
      return Boolean(x && y) && x.for === y.for;
    },
    /** Whether answers `a` and `b` are of the same engine (a cloud of poles beside a locus). */
    sameEngine(a, b) {
      const x = answers.get(a), y = answers.get(b);
      return Boolean(x && y) && x.engine === y.engine;
    },
    refused,
    /** A value refused where it was typed (`fromCore`: by the core, cleared when it takes one). */
    refuse(name, raw, reason, fromCore = false) {
      refused[name] = { raw, reason, fromCore };
      touch();
    },
    accept(name) {
      if (!(name in refused)) return;
      delete refused[name];
      touch();
    },
    get anyRefused() {
      return Object.keys(refused).length > 0;
    },
    /** Why the last request of `key` got no answer (a failed request), or null. */
    failure(key) {
      return failures.get(key) ?? null;
    },
    fail(key, why) {
      failures.set(key, why);
      touch();
    },
    /** Calls `fn(selection, store)` at a flush when `select(store)` differs from the last time. */
    subscribe(select, fn) {
      const s = { select, fn, last: undefined, seen: false };
      subscribers.push(s);
      touch();
      return () => subscribers.splice(subscribers.indexOf(s), 1);
    },
    /** Tells the subscriber of `fn` again at the next flush, changed or not (a panel come near). */
    renew(fn) {
      for (const s of subscribers) if (s.fn === fn) s.seen = false;
      touch();
    },
    flush,
  };
  return store;
}
