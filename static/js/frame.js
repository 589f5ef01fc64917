// One render per animation frame. The first change of a frame is drawn as soon as the event that
// made it has run (a microtask: before the frame is painted, so an input is on screen in the
// frame it arrived in); a further change in the same frame waits for the next frame.

/**
 * A `schedule(run)` for the store (store.js).
 * @param {(f: () => void) => void} frame requestAnimationFrame
 * @param {(f: () => void) => void} soon queueMicrotask
 */
export function perFrame(frame, soon) {
  let drawn = false; // a render ran in this frame already
  const go = (run) => () => {
    drawn = true;
    frame(() => {
      drawn = false;
    });
    run();
  };
  return (run) => (drawn ? frame(go(run)) : soon(go(run)));
}
