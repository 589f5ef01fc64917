// Animate T_h, for teaching: T_h swept to and fro through the onset at a chosen speed, the poles
// moving on the root locus and the badge changing as they cross. One gesture, like a drag: Undo
// takes the whole animation back. It stops on its button, on Escape, and when the user takes any
// other control.

import { PARAMS } from "./boot.js";
import { $, setText } from "./dom.js";
import { currentParams } from "./state.js";
import { shown, shownRange, toSi, toStep } from "./units.js";

/** How far either side of the onset the sweep goes, in steps of the core's range (1 K for T_h). */
export const SWEEP_HALF_STEPS = 30;

/** The speeds offered, in the parameter's shown unit a second. */
export const SPEEDS = [2, 5, 10, 20, 50];

/** The sweep's ends for a range ({from, to, step}, shown units) and an onset (shown units, or
 * null): the onset ± `SWEEP_HALF_STEPS` steps inside the range, or the whole range without one. */
export function sweepOf({ from, to, step }, onset) {
  if (onset == null || !(onset > from && onset < to)) return [from, to];
  const half = SWEEP_HALF_STEPS * step;
  return [Math.max(from, onset - half), Math.min(to, onset + half)];
}

/** The next value of a sweep between `lo` and `hi`, `speed` units a second for `dt` seconds in
 * direction `dir` (±1), turning at the ends. */
export function sweepStep(v, dir, speed, dt, [lo, hi]) {
  let next = v + dir * speed * dt;
  if (next >= hi) return { v: hi - (next - hi), dir: -1 };
  if (next <= lo) return { v: lo + (lo - next), dir: 1 };
  return { v: next, dir };
}

/**
 * @param {object} store store.js
 * @param {{change(name, si, gesture), settle()}} on what the animation does with each value
 * @param {string} name the parameter swept (its shown range comes from the analysis)
 */
export function createAnimation(store, on, name) {
  const button = $("animate-run"), speedBox = $("animate-speed");
  const gesture = `animate:${name}`;
  const { display_unit: unit, symbol } = PARAMS[name];
  let run = null;
  // Beside its slider, the speeds in the parameter's own unit.
  $(`s-${name}`).closest(".slider").after($("animate"));
  setText(button, `Animate ${symbol}`);
  speedBox.replaceChildren(...SPEEDS.map((v) => new Option(`${v} ${unit}/s`, String(v), false, v === 10)));
  setText($("animate-hint"), `sweeps ${symbol} through the onset and back (Esc stops; Undo takes it back)`);

  function stop() {
    if (!run) return;
    cancelAnimationFrame(run.frame);
    // It ends on a whole step of the core's range (1 K), as a value picked on a plot does.
    const ranges = store.result("analysis")?.ranges;
    if (ranges) on.change(name, toStep(name, currentParams(store.inputs)[name], ranges), gesture);
    run = null;
    button.setAttribute("aria-pressed", "false");
    setText(button, `Animate ${symbol}`);
    on.settle();
  }

  function start() {
    const a = store.result("analysis");
    const r = a?.ranges?.[name];
    if (!r) return;
    const range = shownRange(a.ranges, name);
    const ends = sweepOf(range, a.onset_t_h_k == null ? null : shown(name, a.onset_t_h_k));
    const now = shown(name, currentParams(store.inputs)[name]);
    let v = Math.min(ends[1], Math.max(ends[0], now));
    // Towards the far end first: from below the onset it starts, from above it stalls.
    let dir = v - ends[0] < ends[1] - v ? 1 : -1;
    let last = performance.now();
    button.setAttribute("aria-pressed", "true");
    setText(button, "Stop");
    const frame = (t) => {
      if (!run) return;
      const step = sweepStep(v, dir, Number(speedBox.value), Math.min(0.1, (t - last) / 1000), ends);
      last = t;
      ({ v, dir } = step);
      on.change(name, Number(toSi(name, v).toPrecision(6)), gesture);
      run.frame = requestAnimationFrame(frame);
    };
    run = { frame: requestAnimationFrame(frame) };
  }

  button.addEventListener("click", () => (run ? stop() : start()));
  addEventListener("keydown", (e) => e.key === "Escape" && stop());
  // Another control taken: the user's hand wins.
  store.subscribe((s) => s.gesture, (g) => {
    if (run && g !== gesture && g !== null) stop();
  });
  addEventListener("pointerdown", (e) => {
    if (run && !e.target.closest?.("#animate")) stop();
  }, true);
  addEventListener("change", (e) => {
    if (run && !e.target.closest?.("#animate")) stop();
  }, true);
  return { stop, get running() { return run !== null; } };
}
