import assert from "node:assert/strict";
import { test } from "node:test";
import "./boot.mjs";

const { keyStep, linearTrack, onsetTrack } = await import("../../static/js/track.js");
const { sweepOf, sweepStep } = await import("../../static/js/animate.js");

// The B-10B's T_h track: 290–1500 K in steps of 1 K, the onset at 360 K, a 142 px slider.
const B10B = { from: 290, to: 1500, step: 1 };
const PX = 126; // 142 px less the thumb

/** The values a pointer meets moving one pixel at a time along the whole travel. */
const walk = (t, px) => Array.from({ length: px + 1 }, (_, i) => t.fromPos(i));

test("the onset's track moves at most one kelvin a pixel across its fine band, and covers the range", () => {
  const t = onsetTrack(B10B, 360, PX);
  const [lo, hi] = t.fine;
  assert.ok(lo < 360 && 360 < hi, `${lo}…${hi}`);
  // 40 % of 126 px at 0.9 K a pixel: about 45 K of band, centred on the onset.
  assert.ok(hi - lo > 40 && hi - lo < 50, `${hi - lo}`);
  const vs = walk(t, PX);
  assert.equal(vs[0], 290);
  assert.equal(vs.at(-1), 1500);
  for (let i = 1; i < vs.length; i++) {
    assert.ok(vs[i] >= vs[i - 1], `monotone at ${i} px`);
    if (vs[i - 1] >= lo && vs[i] <= hi) assert.ok(vs[i] - vs[i - 1] <= 1, `${vs[i - 1]} → ${vs[i]} at ${i} px`);
  }
  // Every kelvin in the band is on the track: none is skipped.
  const met = new Set(vs);
  for (let k = Math.ceil(lo); k <= Math.floor(hi); k++) assert.ok(met.has(k), `${k} K`);
  // The case: ten pixels right of 360 K lands within 10 K, not at 458 K.
  const at360 = t.toPos(360);
  assert.ok(t.fromPos(at360 + 10) - 360 <= 10 && t.fromPos(at360 + 10) > 360);
});

test("a position and its value agree: toPos then fromPos gives the value back in steps", () => {
  const t = onsetTrack(B10B, 360, PX);
  for (const v of [290, 300, 340, 355, 360, 361, 380, 400, 700, 1499, 1500]) {
    assert.equal(t.fromPos(t.toPos(v)), v, `${v} K`);
  }
  assert.equal(t.min, 0);
  assert.equal(t.max, PX);
});

test("outside the band the rest of the range shares the rest of the travel evenly", () => {
  const t = onsetTrack(B10B, 360, PX);
  const [lo, hi] = t.fine;
  const finePx = (hi - lo) / 0.9;
  const coarse = (1500 - 290 - (hi - lo)) / (PX - finePx);
  // Independently: the pixels of either side's coarse part hold its kelvins at one rate.
  assert.ok(Math.abs(t.toPos(lo) - (lo - 290) / coarse) < 1e-9);
  assert.ok(Math.abs(t.toPos(1500) - t.toPos(hi) - (1500 - hi) / coarse) < 1e-9);
});

test("a band clipped by the range's end, an onset off the track and a short range are handled", () => {
  const near = onsetTrack(B10B, 295, PX);
  assert.equal(near.fine[0], 290);
  assert.ok(near.fine[1] > 295);
  assert.equal(near.fromPos(0), 290);
  assert.equal(near.fromPos(PX), 1500);
  for (const onset of [null, 280, 1500, 2000]) {
    const t = onsetTrack(B10B, onset, PX);
    assert.equal(t.fine, null, `${onset}`);
    assert.equal(t.fromPos(500), 500, "linear: the input's value is the value");
  }
  // A range fine enough already (100 K over 126 px) stays linear.
  assert.equal(onsetTrack({ from: 290, to: 390, step: 1 }, 360, PX).fine, null);
  // A hidden slider (no pixels) too.
  assert.equal(onsetTrack(B10B, 360, 0).fine, null);
  assert.deepEqual(linearTrack(B10B).min, 290);
});

test("a phone's wider track gets a wider band, still a kelvin a pixel at most", () => {
  const t = onsetTrack(B10B, 360, 330);
  assert.ok(t.fine[1] - t.fine[0] > 100);
  const vs = walk(t, 330);
  for (let i = 1; i < vs.length; i++) if (vs[i - 1] >= t.fine[0] && vs[i] <= t.fine[1]) assert.ok(vs[i] - vs[i - 1] <= 1);
});

test("keys move by the core's step, ten with Page Up and Down, to the ends with Home and End", () => {
  assert.equal(keyStep("ArrowRight", 360, B10B), 361);
  assert.equal(keyStep("ArrowUp", 360, B10B), 361);
  assert.equal(keyStep("ArrowLeft", 360, B10B), 359);
  assert.equal(keyStep("ArrowDown", 360.4, B10B), 359);
  assert.equal(keyStep("PageUp", 360, B10B), 370);
  assert.equal(keyStep("PageDown", 295, B10B), 290);
  assert.equal(keyStep("ArrowRight", 1500, B10B), 1500);
  assert.equal(keyStep("Home", 700, B10B), 290);
  assert.equal(keyStep("End", 700, B10B), 1500);
  assert.equal(keyStep("a", 700, B10B), null);
  assert.equal(keyStep("ArrowRight", 0.05, { from: 0, to: 20, step: 0.01 }), 0.06);
});

test("the animation sweeps the onset ± 30 steps inside the range, the whole range without an onset", () => {
  assert.deepEqual(sweepOf(B10B, 360), [330, 390]);
  assert.deepEqual(sweepOf(B10B, 300), [290, 330]);
  assert.deepEqual(sweepOf(B10B, null), [290, 1500]);
  assert.deepEqual(sweepOf(B10B, 1600), [290, 1500]);
});

test("a sweep step moves at its speed and turns at either end", () => {
  assert.deepEqual(sweepStep(350, 1, 10, 0.5, [330, 390]), { v: 355, dir: 1 });
  assert.deepEqual(sweepStep(388, 1, 10, 0.5, [330, 390]), { v: 387, dir: -1 });
  assert.deepEqual(sweepStep(331, -1, 10, 0.5, [330, 390]), { v: 334, dir: 1 });
  assert.deepEqual(sweepStep(350, -1, 20, 0.25, [330, 390]), { v: 345, dir: -1 });
});
