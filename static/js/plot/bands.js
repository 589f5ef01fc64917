// Requirement regions on a plot: each band a range of one axis (the growth rate and frequency
// the dominant poles must have on the root locus, the margins on the Bode plot), shaded, with its
// edges drawn and named; an edge grabbed with the pointer is dragged, and the requirement follows.
//
// A band: {axis: "x" | "y", lo, hi (plot units; null: open on that side), label, mirror (also
// drawn at −hi…−lo: the conjugate poles), set(end, value)}, `set` called with "lo" or "hi" and the
// edge's new value in plot units while it is dragged.

import { dpr, text } from "./kit.js";

/** Pixels from an edge within which the pointer grabs it: a mouse's, and a finger's. */
const GRAB_PX = 6;
const GRAB_TOUCH_PX = 16;

/** The band's spans in plot units: itself, and its mirror image. */
const spans = (b) => (b.mirror ? [[b.lo, b.hi, 1], [b.hi == null ? null : -b.hi, b.lo == null ? null : -b.lo, -1]] : [[b.lo, b.hi, 1]]);

/** Draws `bands` on `u` (call from its draw hook) in `color`, their labels in `ink` on `bg`. */
export function drawBands(u, bands, color, ink, bg) {
  if (!bands.length) return;
  const ctx = u.ctx, d = dpr();
  const { left, top, width, height } = u.bbox;
  for (const b of bands) {
    for (const [lo, hi, sign] of spans(b)) {
      const scale = b.axis === "x" ? "x" : "y";
      const at = (v) => u.valToPos(v, scale, true);
      // An open end runs to the plot's edge.
      // Kept to the plot area: a band beyond the range shown is not drawn over the axes.
      const [a0, a1] = b.axis === "x" ? [left, left + width] : [top, top + height];
      const inside = (px) => px >= a0 - 0.5 && px <= a1 + 0.5;
      const to = (px) => Math.min(a1, Math.max(a0, px));
      const [e0, e1] = b.axis === "x"
        ? [lo == null ? left : at(lo), hi == null ? left + width : at(hi)]
        : [lo == null ? top + height : at(lo), hi == null ? top : at(hi)];
      const [p0, p1] = [to(e0), to(e1)];
      ctx.save();
      ctx.fillStyle = color;
      ctx.globalAlpha = 0.13;
      if (b.axis === "x") ctx.fillRect(Math.min(p0, p1), top, Math.abs(p1 - p0), height);
      else ctx.fillRect(left, Math.min(p0, p1), width, Math.abs(p1 - p0));
      ctx.globalAlpha = 0.9;
      ctx.strokeStyle = color;
      ctx.lineWidth = 2 * d;
      ctx.setLineDash([8 * d, 4 * d]);
      for (const [v, p] of [[lo, e0], [hi, e1]]) {
        if (v == null || !inside(p)) continue;
        ctx.beginPath();
        if (b.axis === "x") { ctx.moveTo(p, top); ctx.lineTo(p, top + height); } else { ctx.moveTo(left, p); ctx.lineTo(left + width, p); }
        ctx.stroke();
      }
      ctx.restore();
      if (sign > 0 && Math.abs(p1 - p0) > 0) {
        // The label beside the band, on a backing box: at its top (x: on the side of the plot with
        // more room), or just above its upper edge at the left (y; below it where there is no room).
        const right = (p0 + p1) / 2 > left + width / 2;
        const up = Math.min(p0, p1), room = 12 * d;
        const [x, y, align] = b.axis === "x"
          ? [right ? Math.min(p0, p1) - 4 * d : Math.max(p0, p1) + 4 * d, top + room, right ? "right" : "left"]
          : [left + 6 * d, up - 2 * room > top ? up - room : Math.max(p0, p1) + room, "left"];
        text(ctx, b.label, x, y, ink, align, bg);
      }
    }
  }
}

/**
 * The edge of `bands` under the pointer event `e`, if any: {band, end, sign, axis} (`sign` −1 on a
 * mirror image).
 */
export function edgeAt(u, e, bands) {
  const r = u.over.getBoundingClientRect();
  const mx = e.clientX - r.left, my = e.clientY - r.top;
  const reach = e.pointerType === "touch" || e.touches ? GRAB_TOUCH_PX : GRAB_PX;
  let best = null;
  for (const b of bands) {
    for (const [lo, hi, sign] of spans(b)) {
      for (const [v, end] of [[lo, sign > 0 ? "lo" : "hi"], [hi, sign > 0 ? "hi" : "lo"]]) {
        if (v == null) continue;
        const px = u.valToPos(v, b.axis === "x" ? "x" : "y");
        const dist = Math.abs((b.axis === "x" ? mx : my) - px);
        if (dist <= reach && (!best || dist < best.dist)) best = { band: b, end, sign, axis: b.axis, dist };
      }
    }
  }
  return best;
}

/**
 * A drag of the edge under `e`, or null: {move(e), end()} — each move sets the band's edge to
 * the pointer's value (on a mirror image, its negative), kept inside the plot so that the edge
 * stays where it can be grabbed again; `end` (once) ends the gesture.
 */
export function grabEdge(u, e, bands, done) {
  const hit = edgeAt(u, e, bands);
  if (!hit) return null;
  let ended = false;
  return {
    move(ev) {
      const r = u.over.getBoundingClientRect();
      const [px, size] = hit.axis === "x" ? [ev.clientX - r.left, r.width] : [ev.clientY - r.top, r.height];
      const v = u.posToVal(Math.min(size, Math.max(0, px)), hit.axis === "x" ? "x" : "y");
      hit.band.set(hit.end, hit.sign * v);
    },
    end() {
      if (ended) return;
      ended = true;
      done();
    },
  };
}

/**
 * A finger that lands on a band's edge drags it instead of scrolling the page: its touchstart is
 * taken (the page scrolls as ever from anywhere else on the plot).
 */
export function holdTouchOnEdges(u, bands) {
  u.over.addEventListener("touchstart", (e) => {
    const t = e.touches[0];
    if (e.touches.length === 1 && edgeAt(u, { clientX: t.clientX, clientY: t.clientY, touches: e.touches }, bands())) e.preventDefault();
  }, { passive: false });
}

/** The cursor over a band's edge: the resize arrows of its axis, or none. */
export function edgeCursor(u, e, bands) {
  const hit = edgeAt(u, e, bands);
  return hit ? (hit.axis === "x" ? "ew-resize" : "ns-resize") : "";
}
