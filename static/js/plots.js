// The four plots. Each `create*` builds a uPlot once; its `update(analysis)` redraws it from the
// analysis JSON with setData (no rebuild while a slider moves).

import uPlot from "../vendor/uplot/uPlot.esm.js";
import { unitOf } from "./boot.js";

const css = (name) => getComputedStyle(document.documentElement).getPropertyValue(name).trim();

function palette() {
  return {
    ink: css("--ink"),
    muted: css("--muted"),
    grid: css("--grid"),
    panel: css("--panel"),
    run: css("--run"),
    stall: css("--stall"),
    series: [css("--c1"), css("--c2"), css("--c3"), css("--c4"), css("--c5"), css("--c6")],
  };
}

const fmt = (v, d = 3) => (Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-2 && v !== 0) ? v.toExponential(2) : v.toFixed(d));

function sizeOf(el) {
  return { width: Math.max(200, el.clientWidth), height: Math.max(160, el.clientHeight) };
}

/** Resizes the plot with its element; `after` runs once the new size is set. */
function followSize(el, u, after = () => {}) {
  new ResizeObserver(() => {
    const s = sizeOf(el);
    if (s.width !== u.width || s.height !== u.height) {
      u.setSize(s);
      after();
    }
  }).observe(el);
}

function axis(p, label, extra = {}) {
  return {
    label,
    stroke: p.ink,
    grid: { stroke: p.grid, width: 1 },
    ticks: { stroke: p.grid, width: 1 },
    font: "12px system-ui, sans-serif",
    labelFont: "12px system-ui, sans-serif",
    ...extra,
  };
}

/** Padding and an optional equal-aspect fit of a data box to the plot's pixel box. */
function fitBox(box, width, height, equal) {
  let [x0, x1, y0, y1] = box;
  if (!(x1 > x0)) [x0, x1] = [x0 - 1, x0 + 1];
  if (!(y1 > y0)) [y0, y1] = [y0 - 1, y0 + 1];
  const px = (x1 - x0) * 0.06, py = (y1 - y0) * 0.08;
  x0 -= px; x1 += px; y0 -= py; y1 += py;
  if (equal) {
    const sx = (x1 - x0) / width, sy = (y1 - y0) / height;
    if (sx > sy) {
      const c = (y0 + y1) / 2, h = sx * height / 2;
      y0 = c - h; y1 = c + h;
    } else {
      const c = (x0 + x1) / 2, w = sy * width / 2;
      x0 = c - w; x1 = c + w;
    }
  }
  return [x0, x1, y0, y1];
}

/** A uPlot in x–y mode (non-monotone curves) whose ranges come from `box()` at each redraw. */
function xyPlot(el, p, { xLabel, yLabel, series, draw, box, onMove, onLeave, onClick }) {
  const view = { box: [-1, 1, -1, 1] };
  const opts = {
    mode: 2,
    ...sizeOf(el),
    legend: { show: false },
    cursor: { drag: { x: false, y: false, setScale: false }, points: { show: false }, x: false, y: false },
    scales: {
      x: { time: false, auto: false, range: () => [view.box[0], view.box[1]] },
      y: { auto: false, range: () => [view.box[2], view.box[3]] },
    },
    axes: [axis(p, xLabel), axis(p, yLabel, { size: 60 })],
    series: [{}, ...series],
    hooks: {
      draw: [(u) => draw(u)],
    },
  };
  const empty = [null, ...series.map(() => [[], []])];
  const u = new uPlot(opts, empty, el);
  if (onMove) u.over.addEventListener("mousemove", (e) => onMove(u, e));
  if (onLeave) u.over.addEventListener("mouseleave", () => onLeave());
  if (onClick) u.over.addEventListener("click", (e) => onClick(u, e));
  followSize(el, u, () => {
    view.box = box(u);
    u.redraw(false, true);
  });
  return {
    u,
    setData(data) {
      u.setData(data, false);
      view.box = box(u);
      u.setScale("x", { min: view.box[0], max: view.box[1] });
      u.setScale("y", { min: view.box[2], max: view.box[3] });
    },
    view,
  };
}

const line = (stroke, extra = {}) => ({
  stroke,
  width: 2,
  paths: uPlot.paths.linear(),
  points: { show: false },
  ...extra,
});

function text(ctx, s, x, y, color, align = "left", bg = null) {
  ctx.font = `${Math.round(12 * devicePixelRatio)}px system-ui, sans-serif`;
  ctx.textAlign = align;
  ctx.textBaseline = "middle";
  if (bg) {
    const w = ctx.measureText(s).width, h = 16 * devicePixelRatio;
    const x0 = align === "left" ? x : align === "right" ? x - w : x - w / 2;
    ctx.fillStyle = bg;
    ctx.globalAlpha = 0.85;
    ctx.fillRect(x0 - 3, y - h / 2, w + 6, h);
    ctx.globalAlpha = 1;
  }
  ctx.fillStyle = color;
  ctx.fillText(s, x, y);
}

function pos(u, x, y) {
  return [u.valToPos(x, "x", true), u.valToPos(y, "y", true)];
}

function vline(u, x, color, dash = []) {
  const ctx = u.ctx, [px] = pos(u, x, 0);
  ctx.save();
  ctx.strokeStyle = color; ctx.setLineDash(dash); ctx.lineWidth = devicePixelRatio;
  ctx.beginPath(); ctx.moveTo(px, u.bbox.top); ctx.lineTo(px, u.bbox.top + u.bbox.height); ctx.stroke();
  ctx.restore();
}

function hline(u, y, color, dash = [], scale = "y") {
  const ctx = u.ctx, py = u.valToPos(y, scale, true);
  ctx.save();
  ctx.strokeStyle = color; ctx.setLineDash(dash); ctx.lineWidth = devicePixelRatio;
  ctx.beginPath(); ctx.moveTo(u.bbox.left, py); ctx.lineTo(u.bbox.left + u.bbox.width, py); ctx.stroke();
  ctx.restore();
}

function clip(u, f) {
  const ctx = u.ctx;
  ctx.save();
  ctx.beginPath();
  ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
  ctx.clip();
  f(ctx);
  ctx.restore();
}

/** Nearest sample of any of `curves` ([[xs, ys], ...]) to the mouse, in pixels. */
function nearest(u, e, curves) {
  const r = u.over.getBoundingClientRect();
  const mx = e.clientX - r.left, my = e.clientY - r.top;
  let best = null;
  curves.forEach(([xs, ys], c) => {
    for (let i = 0; i < xs.length; i++) {
      const dx = u.valToPos(xs[i], "x") - mx, dy = u.valToPos(ys[i], "y") - my;
      const d = dx * dx + dy * dy;
      if (!best || d < best.d) best = { d, c, i };
    }
  });
  return best && best.d < 400 ? best : null;
}

// ---------------------------------------------------------------- root locus

export function createLocus(el, tooltip, onPick) {
  const p = palette();
  let a = null;
  const branches = [0, 1, 2, 3].map((k) => line(p.series[k]));
  const plot = xyPlot(el, p, {
    xLabel: "Re s  [1/s]",
    yLabel: "Im s  [rad/s]",
    series: branches,
    box: (u) => {
      if (!a) return [-1, 1, -1, 1];
      let x0 = 0, x1 = 0, y0 = 0, y1 = 0;
      for (const b of a.locus.branches) {
        for (const v of b.re) { if (v < x0) x0 = v; if (v > x1) x1 = v; }
        for (const v of b.im) { if (v < y0) y0 = v; if (v > y1) y1 = v; }
      }
      return fitBox([x0, x1, y0, y1], u.bbox.width || 400, u.bbox.height || 300, false);
    },
    draw: (u) => {
      if (!a) return;
      const ctx = u.ctx, dpr = devicePixelRatio;
      vline(u, 0, p.ink);
      hline(u, 0, p.muted, [4 * dpr, 4 * dpr]);
      clip(u, () => {
        // Where each branch starts: a small cross.
        a.locus.branches.forEach((b, k) => {
          const [x, y] = pos(u, b.re[0], b.im[0]);
          ctx.strokeStyle = p.series[k]; ctx.lineWidth = 2 * dpr;
          const s = 5 * dpr;
          ctx.beginPath(); ctx.moveTo(x - s, y - s); ctx.lineTo(x + s, y + s); ctx.moveTo(x - s, y + s); ctx.lineTo(x + s, y - s); ctx.stroke();
        });
        // The poles now: squares, as in the paper.
        for (const z of a.locus.operating.poles) {
          const [x, y] = pos(u, z.re, z.im);
          const s = 6 * dpr;
          ctx.fillStyle = p.panel; ctx.strokeStyle = p.ink; ctx.lineWidth = 2 * dpr;
          ctx.fillRect(x - s, y - s, 2 * s, 2 * s); ctx.strokeRect(x - s, y - s, 2 * s, 2 * s);
        }
        // Axis crossings, labelled with the parameter value.
        const unit = unitOf(a.locus.param);
        for (const c of a.locus.crossings) {
          for (const sign of [1, -1]) {
            const [x, y] = pos(u, 0, sign * c.w_rad_s);
            ctx.fillStyle = c.into_rhp ? p.run : p.stall;
            ctx.beginPath(); ctx.arc(x, y, 5 * dpr, 0, 2 * Math.PI); ctx.fill();
            if (sign > 0) {
              // Label on the side of the axis with more room.
              const right = x < u.bbox.left + u.bbox.width / 2;
              text(ctx, `${a.locus.param} = ${fmt(c.value, 3)} ${unit}  (${c.frequency_hz.toFixed(2)} Hz)`,
                x + (right ? 9 : -9) * dpr, y + 14 * dpr, p.ink, right ? "left" : "right", p.panel);
            }
          }
        }
      });
      text(ctx, "left of the axis: decays · right: grows (runs)", u.bbox.left + 6 * dpr, u.bbox.top + 12 * dpr, p.muted, "left", p.panel);
    },
    onMove: (u, e) => {
      if (!a) return;
      const hit = nearest(u, e, a.locus.branches.map((b) => [b.re, b.im]));
      if (!hit) return hide(tooltip);
      const b = a.locus.branches[hit.c];
      const unit = unitOf(a.locus.param);
      show(tooltip, e, `${a.locus.param} = ${fmt(a.locus.values[hit.i], 3)} ${unit}\ns = ${fmt(b.re[hit.i], 3)} ${b.im[hit.i] < 0 ? "−" : "+"} ${fmt(Math.abs(b.im[hit.i]), 3)}j\n${(Math.abs(b.im[hit.i]) / 2 / Math.PI).toFixed(3)} Hz   (click to set)`);
    },
    onLeave: () => hide(tooltip),
    onClick: (u, e) => {
      if (!a) return;
      const hit = nearest(u, e, a.locus.branches.map((b) => [b.re, b.im]));
      if (hit) onPick(a.locus.param, a.locus.values[hit.i]);
    },
  });
  return {
    update(analysis) {
      a = analysis;
      plot.setData([null, ...a.locus.branches.map((b) => [b.re, b.im])]);
    },
    u: plot.u,
    uplots: () => [plot.u],
    csv: () => {
      if (!a) return null;
      const l = a.locus;
      const head = [`${l.param}`, ...l.branches.flatMap((_, k) => [`re_${k + 1}_per_s`, `im_${k + 1}_rad_s`])];
      const rows = l.values.map((v, i) => [v, ...l.branches.flatMap((b) => [b.re[i], b.im[i]])]);
      return [head, ...rows];
    },
  };
}

// ---------------------------------------------------------------- Bode

export function createBode(magEl, phaseEl, tooltip, onHover = () => {}) {
  const p = palette();
  let a = null;
  let linked = null; // a frequency hovered on the Nyquist plot
  const sync = uPlot.sync("bode");
  const common = (yLabel, ySize, draw, label) => ({
    ...sizeOf(label === "mag" ? magEl : phaseEl),
    legend: { show: false },
    cursor: { sync: { key: sync.key }, drag: { x: false, y: false }, points: { show: false } },
    scales: { x: { time: false, distr: 3 }, y: { auto: true } },
    axes: [axis(p, label === "phase" ? "ω  [rad/s]" : ""), axis(p, yLabel, { size: ySize })],
    series: [{}, line(p.series[0])],
    hooks: {
      draw: [draw],
      setCursor: [(u) => {
        const i = u.cursor.idx;
        if (!a || i == null || u.cursor.left < 0) {
          onHover(null);
          return hide(tooltip);
        }
        onHover(a.bode.w_rad_s[i]);
        const r = u.over.getBoundingClientRect();
        show(tooltip, { clientX: r.left + u.cursor.left, clientY: r.top + u.cursor.top },
          `ω = ${fmt(a.bode.w_rad_s[i], 2)} rad/s (${(a.bode.w_rad_s[i] / 2 / Math.PI).toFixed(2)} Hz)\n|L| = ${a.bode.mag_db[i].toFixed(2)} dB\n∠L = ${a.bode.phase_deg[i].toFixed(1)}°`);
      }],
    },
  });
  const dpr = () => devicePixelRatio;
  const drawLinked = (u) => {
    if (linked != null && linked > 0) vline(u, linked, p.series[4], [2 * dpr(), 2 * dpr()]);
  };
  const drawMag = (u) => {
    if (!a) return;
    drawLinked(u);
    hline(u, 0, p.ink, [6 * dpr(), 4 * dpr()]);
    for (const c of a.margins.phase_crossovers) {
      if (c.w_rad_s <= 0) continue;
      vline(u, c.w_rad_s, c.stabilizing ? p.stall : p.muted, [3 * dpr(), 3 * dpr()]);
      const x = u.valToPos(c.w_rad_s, "x", true), y0 = u.valToPos(0, "y", true), y1 = u.valToPos(-c.gain_margin_db, "y", true);
      const ctx = u.ctx;
      ctx.strokeStyle = p.series[1]; ctx.lineWidth = 3 * dpr();
      ctx.beginPath(); ctx.moveTo(x, y0); ctx.lineTo(x, y1); ctx.stroke();
      text(ctx, `GM ${c.gain_margin_db.toFixed(2)} dB`, x + 6 * dpr(), (y0 + y1) / 2, p.ink, "left", p.panel);
    }
    for (const c of a.margins.gain_crossovers) {
      const x = u.valToPos(c.w_rad_s, "x", true), y = u.valToPos(0, "y", true);
      u.ctx.fillStyle = p.series[2];
      u.ctx.beginPath(); u.ctx.arc(x, y, 5 * dpr(), 0, 2 * Math.PI); u.ctx.fill();
    }
  };
  const drawPhase = (u) => {
    if (!a) return;
    drawLinked(u);
    const [lo, hi] = [u.scales.y.min, u.scales.y.max];
    for (let k = Math.ceil((lo + 180) / 360); k <= Math.floor((hi + 180) / 360); k++) {
      hline(u, -180 + 360 * k, p.ink, [6 * dpr(), 4 * dpr()]);
    }
    const ctx = u.ctx;
    for (const c of a.margins.gain_crossovers) {
      vline(u, c.w_rad_s, p.muted, [3 * dpr(), 3 * dpr()]);
      // The phase at the crossover and the −180° line nearest it.
      const i = nearestIndex(a.bode.w_rad_s, c.w_rad_s);
      const ph = a.bode.phase_deg[i];
      const ref = -180 + 360 * Math.round((ph + 180) / 360);
      const x = u.valToPos(c.w_rad_s, "x", true);
      const y0 = u.valToPos(ref, "y", true), y1 = u.valToPos(ref + c.phase_margin_deg, "y", true);
      ctx.strokeStyle = p.series[2]; ctx.lineWidth = 3 * dpr();
      ctx.beginPath(); ctx.moveTo(x, y0); ctx.lineTo(x, y1); ctx.stroke();
      text(ctx, `PM ${c.phase_margin_deg.toFixed(2)}°`, x + 6 * dpr(), (y0 + y1) / 2, p.ink, "left", p.panel);
    }
    for (const c of a.margins.phase_crossovers) {
      if (c.w_rad_s <= 0) continue;
      const i = nearestIndex(a.bode.w_rad_s, c.w_rad_s);
      const x = u.valToPos(c.w_rad_s, "x", true), y = u.valToPos(a.bode.phase_deg[i], "y", true);
      ctx.fillStyle = p.series[1];
      ctx.beginPath(); ctx.arc(x, y, 5 * dpr(), 0, 2 * Math.PI); ctx.fill();
    }
  };
  const empty = [[1, 10], [0, 0]];
  const mag = new uPlot(common("|L|  [dB]", 60, drawMag, "mag"), empty, magEl);
  const phase = new uPlot(common("∠L  [deg]", 60, drawPhase, "phase"), empty, phaseEl);
  for (const [u, el] of [[mag, magEl], [phase, phaseEl]]) {
    u.over.addEventListener("mouseleave", () => {
      hide(tooltip);
      onHover(null);
    });
    followSize(el, u);
  }
  return {
    update(analysis) {
      a = analysis;
      mag.setData([a.bode.w_rad_s, a.bode.mag_db]);
      phase.setData([a.bode.w_rad_s, a.bode.phase_deg]);
    },
    uplots: () => [mag, phase],
    csv: () => a && [["w_rad_s", "mag_db", "phase_deg"], ...a.bode.w_rad_s.map((w, i) => [w, a.bode.mag_db[i], a.bode.phase_deg[i]])],
    /** Marks a frequency hovered elsewhere (null clears it). */
    highlight(w) {
      if (w === linked) return;
      linked = w;
      mag.redraw(false, false);
      phase.redraw(false, false);
    },
    u: mag,
  };
}

function nearestIndex(xs, x) {
  let best = 0;
  for (let i = 1; i < xs.length; i++) if (Math.abs(xs[i] - x) < Math.abs(xs[best] - x)) best = i;
  return best;
}

// ---------------------------------------------------------------- Nyquist

export function createNyquist(el, tooltip, getView, onHover = () => {}) {
  const p = palette();
  let a = null;
  let linked = null; // a frequency hovered on the Bode plot
  let pos_ = [[], []], neg = [[], []];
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
      line(p.series[0]),
      line(p.series[0], { dash: [7, 5], width: 1.5 }),
    ],
    box: (u) => {
      const w = u.bbox.width || 400, h = u.bbox.height || 300;
      if (!a || getView() === "near") {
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
      const ctx = u.ctx, dpr = devicePixelRatio;
      hline(u, 0, p.muted);
      vline(u, 0, p.muted);
      clip(u, () => {
        arrows(u, pos_, p.series[0]);
        arrows(u, neg, p.series[0]);
        // The critical point.
        const [x, y] = pos(u, -1, 0);
        ctx.strokeStyle = p.stall; ctx.lineWidth = 2.5 * dpr;
        const s = 7 * dpr;
        ctx.beginPath(); ctx.moveTo(x - s, y); ctx.lineTo(x + s, y); ctx.moveTo(x, y - s); ctx.lineTo(x, y + s); ctx.stroke();
        text(ctx, "−1", x - 6 * dpr, y - 12 * dpr, p.stall, "right", p.panel);
      });
      if (linked != null) {
        // L(jω) and its mirror L(−jω) at the frequency hovered on the Bode plot.
        const i = nearestIndex(a.nyquist.w_rad_s, linked);
        clip(u, () => {
          for (const sign of [1, -1]) {
            const [x, y] = pos(u, a.nyquist.re[i], sign * a.nyquist.im[i]);
            ctx.strokeStyle = p.series[4]; ctx.lineWidth = 2.5 * dpr;
            ctx.beginPath(); ctx.arc(x, y, 7 * dpr, 0, 2 * Math.PI); ctx.stroke();
          }
        });
      }
      const n = a.nyquist;
      text(ctx, `N = ${n.encirclements_cw}  P = ${n.open_loop_rhp_poles}  Z = ${n.predicted_rhp_poles}`, u.bbox.left + 8 * dpr, u.bbox.top + 14 * dpr, p.ink, "left", p.panel);
    },
    onMove: (u, e) => {
      if (!a) return;
      const hit = nearest(u, e, [[a.nyquist.re, a.nyquist.im]]);
      if (!hit) {
        onHover(null);
        return hide(tooltip);
      }
      const i = hit.i, n = a.nyquist;
      onHover(Math.abs(n.w_rad_s[i]));
      show(tooltip, e, `ω = ${fmt(n.w_rad_s[i], 2)} rad/s\nL = ${fmt(n.re[i], 3)} ${n.im[i] < 0 ? "−" : "+"} ${fmt(Math.abs(n.im[i]), 3)}j`);
    },
    onLeave: () => {
      hide(tooltip);
      onHover(null);
    },
  });
  return {
    update(analysis) {
      a = analysis;
      const n = a.nyquist;
      const mid = n.w_rad_s.findIndex((w) => w >= 0);
      neg = [n.re.slice(0, mid + 1), n.im.slice(0, mid + 1)];
      pos_ = [n.re.slice(mid), n.im.slice(mid)];
      plot.setData([null, circle, pos_, neg]);
    },
    redraw() {
      plot.setData([null, circle, pos_, neg]);
    },
    uplots: () => [plot.u],
    csv: () => a && [["w_rad_s", "re", "im"], ...a.nyquist.w_rad_s.map((w, i) => [w, a.nyquist.re[i], a.nyquist.im[i]])],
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
  const ctx = u.ctx, dpr = devicePixelRatio;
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

function show(tip, e, s) {
  tip.textContent = s;
  tip.hidden = false;
  const x = Math.min(e.clientX + 14, innerWidth - tip.offsetWidth - 8);
  const y = Math.min(e.clientY + 14, innerHeight - tip.offsetHeight - 8);
  tip.style.left = `${x}px`;
  tip.style.top = `${y}px`;
}

function hide(tip) {
  tip.hidden = true;
}

// ---------------------------------------------------------------- design map

/**
 * Growth rate over two parameters as a heat map (orange: runs, blue: stalled, the running/stalled
 * boundary drawn), the operating point marked; a click moves the operating point there.
 */
export function createDesignMap(el, tooltip, onPick, getColorBy = () => "growth") {
  const p = palette();
  let m = null;
  let here = null; // [x, y] of the operating point
  const opts = {
    ...sizeOf(el),
    legend: { show: false },
    cursor: { drag: { x: false, y: false, setScale: false }, points: { show: false } },
    scales: {
      x: { time: false, auto: false, range: () => (m ? [m.x[0], m.x[m.x.length - 1]] : [0, 1]) },
      y: { auto: false, range: () => (m ? [m.y[0], m.y[m.y.length - 1]] : [0, 1]) },
    },
    axes: [axis(p, "T_h  [K]"), axis(p, "b_p  [N·s/m]", { size: 60 })],
    series: [{}, { show: false }],
    hooks: { draw: [(u) => draw(u)] },
  };
  const u = new uPlot(opts, [[0, 1], [0, 0]], el);
  const label = (name) => `${name}  [${unitOf(name)}]`;
  const color = (g, scale) => {
    // Diverging, colour-blind safe: blue (#0072b2) for decay, orange (#e69f00) for growth.
    const t = Math.min(1, Math.abs(g) / scale) ** 0.5;
    const [r, gr, b] = g > 0 ? [230, 159, 0] : [0, 114, 178];
    const mix = (c) => Math.round(255 + (c - 255) * (0.25 + 0.75 * t));
    return `rgb(${mix(r)},${mix(gr)},${mix(b)})`;
  };
  // Sequential (viridis stops) for frequency.
  const VIRIDIS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const seq = (t) => {
    const x = Math.min(0.9999, Math.max(0, t)) * (VIRIDIS.length - 1), i = Math.floor(x), f = x - i;
    const [a, b] = [VIRIDIS[i], VIRIDIS[i + 1]];
    return `rgb(${a.map((c, k) => Math.round(c + (b[k] - c) * f)).join(",")})`;
  };
  // The cells, the boundary and the legend are painted once into a layer per map, colouring and
  // plot geometry; a redraw (the operating point moving with a slider) only copies it.
  let layer = null; // { key, map, canvas }
  function paintCells(ctx, u) {
    const dpr = devicePixelRatio;
    const nx = m.x.length, ny = m.y.length, g = m.growth_rate_per_s;
    const scale = Math.max(1e-9, ...g.map(Math.abs)) * 0.5;
    const byFreq = getColorBy() === "frequency";
    const fr = m.frequency_hz;
    let fLo = Infinity, fHi = -Infinity;
    for (const v of fr) { if (v < fLo) fLo = v; if (v > fHi) fHi = v; }
    const cell = byFreq ? (k) => seq((fr[k] - fLo) / Math.max(1e-12, fHi - fLo)) : (k) => color(g[k], scale);
    const xs = m.x.map((v) => u.valToPos(v, "x", true)), ys = m.y.map((v) => u.valToPos(v, "y", true));
    const half = (a, i) => (i + 1 < a.length ? (a[i + 1] - a[i]) / 2 : (a[i] - a[i - 1]) / 2);
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        const hx = half(xs, i), hy = half(ys, j);
        ctx.fillStyle = cell(j * nx + i);
        ctx.fillRect(xs[i] - hx, ys[j] - hy, 2 * hx + 1, 2 * hy - 1);
      }
    }
    // The boundary: cell edges between a running and a stalled cell.
    ctx.strokeStyle = p.ink; ctx.lineWidth = 2 * dpr;
    ctx.beginPath();
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        const run = g[j * nx + i] > 0;
        if (i + 1 < nx && (g[j * nx + i + 1] > 0) !== run) {
          const x = (xs[i] + xs[i + 1]) / 2;
          ctx.moveTo(x, ys[j] - half(ys, j)); ctx.lineTo(x, ys[j] + half(ys, j));
        }
        if (j + 1 < ny && (g[(j + 1) * nx + i] > 0) !== run) {
          const y = (ys[j] + ys[j + 1]) / 2;
          ctx.moveTo(xs[i] - half(xs, i), y); ctx.lineTo(xs[i] + half(xs, i), y);
        }
      }
    }
    ctx.stroke();
    text(ctx, byFreq
      ? `frequency ${fLo.toFixed(1)} Hz (dark) … ${fHi.toFixed(1)} Hz (light) · line: runs/stalled boundary`
      : "orange: runs · blue: stalled", u.bbox.left + 6 * dpr, u.bbox.top + 12 * dpr, p.ink, "left", p.panel);
  }
  function draw(u) {
    if (!m) return;
    const ctx = u.ctx, dpr = devicePixelRatio;
    const { left, top, width, height } = u.bbox;
    const key = [getColorBy(), left, top, width, height, ctx.canvas.width, ctx.canvas.height,
      u.scales.x.min, u.scales.x.max, u.scales.y.min, u.scales.y.max].join("|");
    if (!layer || layer.key !== key || layer.map !== m) {
      const canvas = layer?.canvas ?? document.createElement("canvas");
      canvas.width = ctx.canvas.width;
      canvas.height = ctx.canvas.height;
      const lc = canvas.getContext("2d");
      lc.clearRect(0, 0, canvas.width, canvas.height);
      paintCells(lc, u);
      layer = { key, map: m, canvas };
    }
    ctx.drawImage(layer.canvas, 0, 0);
    if (here) {
      const [x, y] = pos(u, here[0], here[1]);
      const s = 7 * dpr;
      ctx.fillStyle = p.panel; ctx.strokeStyle = p.ink; ctx.lineWidth = 2 * dpr;
      ctx.fillRect(x - s, y - s, 2 * s, 2 * s); ctx.strokeRect(x - s, y - s, 2 * s, 2 * s);
    }
  }
  const at = (e) => {
    const r = u.over.getBoundingClientRect();
    return [u.posToVal(e.clientX - r.left, "x"), u.posToVal(e.clientY - r.top, "y")];
  };
  u.over.addEventListener("mousemove", (e) => {
    if (!m) return;
    const [x, y] = at(e);
    const i = nearestIndex(m.x, x), j = nearestIndex(m.y, y);
    const g = m.growth_rate_per_s[j * m.x.length + i];
    show(tooltip, e, `${m.x_param} = ${fmt(x, 4)} ${unitOf(m.x_param)}, ${m.y_param} = ${fmt(y, 4)} ${unitOf(m.y_param)}\n${g > 0 ? "runs" : "stalled"}: growth ${g.toFixed(2)} 1/s, ${m.frequency_hz[j * m.x.length + i].toFixed(2)} Hz\n(click to move there)`);
  });
  u.over.addEventListener("mouseleave", () => hide(tooltip));
  u.over.addEventListener("click", (e) => {
    if (!m) return;
    const [x, y] = at(e);
    onPick(m.x_param, Number(Math.max(0, x).toPrecision(5)), m.y_param, Number(Math.max(0, y).toPrecision(5)));
  });
  followSize(el, u);
  return {
    update(map) {
      m = map;
      hide(tooltip);
      el.dataset.ready = "true";
      el.dataset.axes = `${m.x_param}×${m.y_param}`;
      u.axes[0].label = label(m.x_param);
      u.axes[1].label = label(m.y_param);
      u.setData([[m.x[0], m.x[m.x.length - 1]], [null, null]], false);
      u.setScale("x", { min: m.x[0], max: m.x[m.x.length - 1] });
      u.setScale("y", { min: m.y[0], max: m.y[m.y.length - 1] });
    },
    mark(params) {
      here = m ? [params[m.x_param], params[m.y_param]] : null;
      u.redraw(false, false);
    },
    redraw() {
      u.redraw(false, false);
    },
    uplots: () => [u],
    csv: () => {
      if (!m) return null;
      const rows = [[m.x_param, m.y_param, "growth_rate_per_s", "frequency_hz"]];
      m.y.forEach((y, j) => m.x.forEach((x, i) => rows.push([x, y, m.growth_rate_per_s[j * m.x.length + i], m.frequency_hz[j * m.x.length + i]])));
      return rows;
    },
  };
}

export { axis, clip, fitBox, followSize, hide, hline, line, nearest, palette, pos, show, sizeOf, text, vline, xyPlot };
