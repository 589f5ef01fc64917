// Where a value sits along a slider's track. Most tracks are linear over the core's range. T_h's
// is fine around the onset and coarse far from it: on a 142 px track the 1210 K of the B-10B's
// range are 8.5 K a pixel, and the onset, where everything happens, would be three pixels wide.
// Within the fine band the thumb moves at most one step of the core's range (1 K) per pixel of
// the mouse or the finger; beyond it the rest of the range shares the rest of the track evenly.

/** The share of the track the fine band takes, when the range is too long to be fine throughout. */
export const FINE_SHARE = 0.4;
/** Steps per pixel inside the fine band: a little under one, so that a thumb's travel a few pixels
 * shorter than the element (the thumb's own width) still keeps one step per pixel at most. */
export const FINE_STEPS_PER_PX = 0.9;
/** The pixels a range input's thumb takes from its travel. */
export const THUMB_PX = 16;

const round = (v, step) => Number((Math.round(v / step) * step).toPrecision(12));

/** A linear track over `range` ({from, to, step}, shown units): the input's own value is the value. */
export function linearTrack({ from, to, step }) {
  return {
    min: from, max: to, step,
    fine: null,
    toPos: (v) => v,
    fromPos: (u) => u,
  };
}

/**
 * A track over `range` ({from, to, step}, shown units), `px` pixels of travel long, fine around
 * `center` (the onset; null or outside the range: linear). The input's value is then a position in
 * pixels along the travel (0 … px); `fine` is the band's [lo, hi] in shown units.
 */
export function onsetTrack(range, center, px) {
  const { from, to, step } = range;
  const fineSlope = FINE_STEPS_PER_PX * step; // units per pixel inside the band
  if (center == null || !(center > from && center < to) || !(px > 0) || (to - from) / px <= fineSlope) return linearTrack(range);
  const half = (FINE_SHARE * px * fineSlope) / 2; // the band's half width, shown units
  const lo = Math.max(from, center - half), hi = Math.min(to, center + half);
  const finePx = (hi - lo) / fineSlope;
  const coarse = (to - from - (hi - lo)) / (px - finePx); // units per pixel outside the band
  // The band's ends along the travel, in pixels.
  const pLo = (lo - from) / coarse, pHi = pLo + finePx;
  return {
    min: 0, max: px, step: "any",
    fine: [lo, hi],
    toPos(v) {
      if (v <= lo) return Math.max(0, (v - from) / coarse);
      if (v <= hi) return pLo + (v - lo) / fineSlope;
      return Math.min(px, pHi + (v - hi) / coarse);
    },
    fromPos(u) {
      const v = u <= pLo ? from + u * coarse : u <= pHi ? lo + (u - pLo) * fineSlope : hi + (u - pHi) * coarse;
      return Math.min(to, Math.max(from, round(v, step)));
    },
  };
}

/** The value a key press on a track moves `value` to, one step of the core's range at a time (ten
 * with Page Up and Down), or null for a key the track does not take. */
export function keyStep(key, value, { from, to, step }) {
  const by = { ArrowRight: 1, ArrowUp: 1, ArrowLeft: -1, ArrowDown: -1, PageUp: 10, PageDown: -10 }[key];
  if (key === "Home") return from;
  if (key === "End") return to;
  if (by == null) return null;
  return Math.min(to, Math.max(from, round(value + by * step, step)));
}
