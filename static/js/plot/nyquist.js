// The Nyquist plot of L(jω): solid for ω > 0, dashed for ω < 0, arrows in the direction of rising
// ω, the critical point −1 and the unit circle; framed around −1 or in full, held still while a
// slider is dragged, zoomed and panned by hand; the pinned configuration A as a ghost.

import { freqColumn, units, withPinned } from "../units.js";
import {
  clip, fitBox, fmt, hide, hline, line, nearest, nearestIndex, palette, pos, show, text, vline, xyPlot,
  dpr as dprOf,
} from "./kit.js";

export function createNyquist(el, o) {
  const p = palette();
  let a = null, ghost = null;
  let linked = null; // a frequency hovered on the Bode plot, rad/s
  let hb = null; // a harmonic balance: −1/N(A) and where it meets L(jω), or null
  let posBranch = [[], []], negBranch = [[], []], ghostBranch = [[], []];
  const circle = [[], []];
  for (let i = 0; i <= 128; i++) {
    circle[0].push(Math.cos((2 * Math.PI * i) / 128));
    circle[1].push(Math.sin((2 * Math.PI * i) / 128));
  }
  const plot = xyPlot(el, p, {
    xLabel: "Re L(jω)",
    yLabel: "Im L(jω)",
    series: [
      line(p.muted, { width: 1, dash: [2, 3] }),
      line(p.ghost, { width: 1.5, dash: [6, 4] }),
      line(p.series[0]),
      line(p.series[0], { dash: [7, 5], width: 1.5 }),
    ],
    box: (u) => {
      const w = u.bbox.width || 400, h = u.bbox.height || 300;
      if (!a || o.view() === "near") {
        // Around −1: wide enough for the real-axis crossings near it (the gain margins), capped.
        let r = 2;
        for (const c of a ? a.margins.phase_crossovers : []) {
          const d = Math.abs(10 ** (-c.gain_margin_db / 20) - 1);
          if (d < 9) r = Math.max(r, d * 1.15);
        }
        return fitBox([-1 - r, -1 + r, -r * 0.6, r * 0.6], w, h, true);
      }
      let x0 = -1.2, x1 = 1.2, y0 = -1.2, y1 = 1.2;
      a.nyquist.re.forEach((v) => { if (v < x0) x0 = v; if (v > x1) x1 = v; });
      a.nyquist.im.forEach((v) => { if (v < y0) y0 = v; if (v > y1) y1 = v; });
      return fitBox([x0, x1, y0, y1], w, h, true);
    },
    draw: (u) => {
      if (!a) return;
      const ctx = u.ctx, dpr = dprOf();
      hline(u, 0, p.muted);
      vline(u, 0, p.muted);
      clip(u, () => {
        arrows(u, posBranch, p.series[0]);
        arrows(u, negBranch, p.series[0]);
        const [x, y] = pos(u, -1, 0);
        ctx.strokeStyle = p.stall; ctx.lineWidth = 2.5 * dpr;
        const s = 7 * dpr;
        ctx.beginPath(); ctx.moveTo(x - s, y); ctx.lineTo(x + s, y); ctx.moveTo(x, y - s); ctx.lineTo(x, y + s); ctx.stroke();
        text(ctx, "−1", x - 6 * dpr, y - 14 * dpr, p.stall, "right", p.panel);
        if (hb) {
          // The describing function's −1/N(A) from −1 (small amplitude) to the limit cycle.
          const d = hb.describing_function;
          ctx.save();
          ctx.strokeStyle = p.series[2]; ctx.lineWidth = 2.5 * dpr; ctx.setLineDash([2 * dpr, 2 * dpr]);
          ctx.beginPath();
          d.minus_inverse_n_re.forEach((re, i) => {
            const [x, y] = pos(u, re, d.minus_inverse_n_im[i]);
            if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
          });
          ctx.stroke();
          ctx.restore();
          const c = hb.intersection;
          if (c) {
            const [x, y] = pos(u, c.re, c.im);
            ctx.strokeStyle = p.series[2]; ctx.lineWidth = 2.5 * dpr;
            ctx.beginPath(); ctx.arc(x, y, 6 * dpr, 0, 2 * Math.PI); ctx.stroke();
            const f = units(o.freqUnit());
            // Under the mark: the first harmonic's frequency (the summary below the plot says more).
            text(ctx, f.freqText(c.w_rad_s), x, y + 18 * dpr, p.series[2], "center", p.panel);
          }
        }
        if (linked != null) {
          // L(jω) and its mirror L(−jω) at the frequency hovered on the Bode plot.
          const i = nearestIndex(a.nyquist.w_rad_s, linked);
          for (const sign of [1, -1]) {
            const [cx, cy] = pos(u, a.nyquist.re[i], sign * a.nyquist.im[i]);
            ctx.strokeStyle = p.series[4]; ctx.lineWidth = 2.5 * dpr;
            ctx.beginPath(); ctx.arc(cx, cy, 7 * dpr, 0, 2 * Math.PI); ctx.stroke();
          }
        }
      });
    },
    onMove: (u, e) => {
      if (!a) return;
      const hit = nearest(u, e, [[a.nyquist.re, a.nyquist.im]]);
      if (!hit) {
        o.onHover(null);
        return hide(o.tooltip);
      }
      const i = hit.i, n = a.nyquist, f = units(o.freqUnit());
      o.onHover(Math.abs(n.w_rad_s[i]));
      const dist = Math.hypot(n.re[i] + 1, n.im[i]);
      show(o.tooltip, e, `${f.symbol} = ${n.w_rad_s[i] < 0 ? "−" : ""}${f.freqText(Math.abs(n.w_rad_s[i]))}\nL = ${fmt(n.re[i], 3)} ${n.im[i] < 0 ? "−" : "+"} ${fmt(Math.abs(n.im[i]), 3)}j\n${fmt(dist, 3)} from −1`);
    },
    onLeave: () => {
      hide(o.tooltip);
      o.onHover(null);
    },
  });
  const data = () => [null, circle, ghostBranch, posBranch, negBranch];
  return {
    update(analysis, pinned = null) {
      a = analysis;
      ghost = pinned;
      const n = a.nyquist;
      const mid = n.w_rad_s.findIndex((w) => w >= 0);
      negBranch = [n.re.slice(0, mid + 1), n.im.slice(0, mid + 1)];
      posBranch = [n.re.slice(mid), n.im.slice(mid)];
      if (ghost) {
        const g = ghost.nyquist, gm = g.w_rad_s.findIndex((w) => w >= 0);
        ghostBranch = [g.re.slice(gm), g.im.slice(gm)];
      } else {
        ghostBranch = [[], []];
      }
      plot.setData(data());
    },
    redraw() {
      plot.setData(data());
    },
    view: plot.view,
    uplots: () => [plot.u],
    /** L(jω) against the frequency in the page's unit, A's rows too when one is pinned. */
    csv: () => {
      if (!a) return null;
      const fc = freqColumn(units(o.freqUnit()));
      const rows = (x) => x.nyquist.w_rad_s.map((w, i) => [fc.of(w), x.nyquist.re[i], x.nyquist.im[i]]);
      return withPinned([fc.head, "re", "im"], rows(a), ghost && rows(ghost));
    },
    /** Draws −1/N(A) and its intersection from a harmonic balance (null: none). */
    describing(h) {
      if (h === hb) return;
      hb = h && h.converged ? h : null;
      el.dataset.describing = String(hb ? hb.describing_function.minus_inverse_n_re.length : 0);
      el.dataset.intersection = hb?.intersection ? `${hb.intersection.re},${hb.intersection.im}` : "";
      plot.u.redraw(false, false);
    },
    /** Marks a frequency hovered elsewhere (null clears it). */
    highlight(w) {
      if (w === linked) return;
      linked = w;
      plot.u.redraw(false, false);
    },
    u: plot.u,
  };
}

/** Arrowheads along a curve in the direction of its samples, spaced by arc length on screen. */
function arrows(u, [xs, ys], color) {
  if (xs.length < 3) return;
  const ctx = u.ctx, dpr = dprOf();
  const px = xs.map((x) => u.valToPos(x, "x", true)), py = ys.map((y) => u.valToPos(y, "y", true));
  let total = 0;
  const seg = [0];
  for (let i = 1; i < px.length; i++) {
    const d = Math.hypot(px[i] - px[i - 1], py[i] - py[i - 1]);
    total += Number.isFinite(d) ? Math.min(d, 1e5) : 0;
    seg.push(total);
  }
  const step = Math.max(90 * dpr, total / 9);
  ctx.fillStyle = color;
  for (let s = step / 2, i = 1; s < total; s += step) {
    while (i < seg.length - 1 && seg[i] < s) i++;
    const dx = px[i] - px[i - 1], dy = py[i] - py[i - 1], len = Math.hypot(dx, dy);
    if (!(len > 0)) continue;
    const ux = dx / len, uy = dy / len, h = 9 * dpr, w = 5 * dpr;
    const x = px[i], y = py[i];
    ctx.beginPath();
    ctx.moveTo(x + ux * h / 2, y + uy * h / 2);
    ctx.lineTo(x - ux * h / 2 - uy * w, y - uy * h / 2 + ux * w);
    ctx.lineTo(x - ux * h / 2 + uy * w, y - uy * h / 2 - ux * w);
    ctx.closePath();
    ctx.fill();
  }
}

/** One line describing the Nyquist plot, for readers who cannot see it. */
export function describeNyquist(a) {
  const n = a.nyquist;
  return `Nyquist plot: the curve goes ${n.encirclements_cw} time${n.encirclements_cw === 1 ? "" : "s"} clockwise around −1; with ${n.open_loop_rhp_poles} open-loop poles in the right half-plane, Z = N + P = ${n.predicted_rhp_poles} closed-loop poles grow${n.consistent ? ", as the eigenvalues say" : ` (${n.note ?? "the eigenvalues disagree"})`}.`;
}
