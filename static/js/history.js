// Undo and redo over the engine's parameters: each committed change is one step, and a slider
// drag is one step however many values it passes through (the step is taken when the drag
// begins, the value it ends on is what redo brings back).

/** @param {() => object} snapshot the state to restore later; @param {(s) => void} restore */
export function createHistory(snapshot, restore, limit = 200) {
  const past = [];
  const future = [];
  let gesture = null; // the gesture whose step is already recorded
  const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);
  /** One step back (from past to future) or forward (future to past); false if there is none. */
  const step = (from, to) => {
    if (!from.length) return false;
    to.push(snapshot());
    restore(from.pop());
    gesture = null;
    return true;
  };
  return {
    /** Call before a change; `gestureName` groups a drag's changes into one step. */
    before(gestureName = null) {
      if (gestureName !== null && gestureName === gesture) return;
      gesture = gestureName;
      const s = snapshot();
      if (past.length && same(past.at(-1), s)) return;
      past.push(s);
      if (past.length > limit) past.shift();
      future.length = 0;
    },
    /** A gesture ended: the next change is a new step. */
    end() {
      gesture = null;
    },
    undo: () => step(past, future),
    redo: () => step(future, past),
    get canUndo() {
      return past.length > 0;
    },
    get canRedo() {
      return future.length > 0;
    },
  };
}
