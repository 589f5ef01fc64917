// What every plot shares: the palette, axes, text and marks on the canvas, the tooltip, sizing,
// and the view of an x–y plot — fitted to its data, zoomed with the wheel, panned by dragging,
// reset by a double click, and held still while a slider is dragged (so that −1 on the Nyquist
// plot does not seem to move).

import uPlot from "../../vendor/uplot/uPlot.esm.js";

const css = (name) => getComputedStyle(document.documentElement).getPropertyValue(name).trim();

export function palette() {
  return {
    ink: css("--ink"),
    muted: css("--muted"),
    grid: css("--grid"),
    panel: css("--panel"),
    run: css("--run"),
    stall: css("--stall"),
    ghost: css("--ghost"),
    series: [css("--c1"), css("--c2"), css("--c3"), css("--c4"), css("--c5"), css("--c6")],
  };
}

/**
 * How much larger than on screen a plot is drawn: 1, or 2 (or more) while a PNG is rendered at a
 * higher resolution. Every size below (text, lines, marks) follows it.
 */
const drawing = { scale: 1 };

/** Runs `f` with plots built and drawn `scale` times larger. */
export function atScale(scale, f) {
  const before = drawing.scale;
  drawing.scale = scale;
  try {
    return f();
  } finally {
    drawing.scale = before;
  }
}

/** Canvas pixels per CSS pixel of a mark: the screen's density times the drawing scale. */
export const dpr = () => devicePixelRatio * drawing.scale;

/**
 * The plots' text size, CSS px: larger on a projector and in presentation mode. It is the page's
 * --plot-font as the body resolves it (a clamp() in presentation mode), read through a probe and
 * kept until the body's classes or the window's width change; on the body as data-plot-font.
 */
const fontCache = { key: null, px: 12 };
export function fontPx() {
  const key = `${document.body.className}|${innerWidth}`;
  if (fontCache.key !== key) {
    let probe = document.getElementById("plot-font-probe");
    if (!probe) {
      probe = Object.assign(document.createElement("span"), { id: "plot-font-probe" });
      probe.setAttribute("aria-hidden", "true");
      probe.style.cssText = "position:absolute;visibility:hidden;pointer-events:none;font-size:var(--plot-font)";
      document.body.append(probe);
    }
    const v = parseFloat(getComputedStyle(probe).fontSize);
    fontCache.key = key;
    fontCache.px = Number.isFinite(v) && v > 0 ? v : 12;
    document.body.dataset.plotFont = String(fontCache.px);
  }
  return fontCache.px * drawing.scale;
}

export const font = (weight = "") => `${weight} ${Math.round(fontPx())}px system-ui, sans-serif`.trim();

/** A number in a few significant figures, in exponent form when very large or small. */
export const fmt = (v, d = 3) =>
  Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-2 && v !== 0) ? v.toExponential(2) : v.toFixed(d);

export function sizeOf(el) {
  return { width: Math.max(200, el.clientWidth), height: Math.max(160, el.clientHeight) };
}

/** Resizes the plot with its element, until the plot is destroyed; `after` runs once the new size is set. */
export function followSize(el, u, after = () => {}) {
  const watch = new ResizeObserver(() => {
    const s = sizeOf(el);
    if (s.width !== u.width || s.height !== u.height) {
      u.setSize(s);
      after();
    }
  });
  watch.observe(el);
  (u.hooks.destroy ??= []).push(() => watch.disconnect());
}

export function axis(p, label, extra = {}) {
  const f = fontPx();
  return {
    label,
    stroke: p.ink,
    grid: { stroke: p.grid, width: 1 },
    ticks: { stroke: p.grid, width: 1 },
    font: font(),
    labelFont: font(),
    labelSize: Math.round(f * 1.7),
    ...extra,
    size: extra.size ? Math.round((extra.size * f) / 12) : Math.round(f * 3.3),
  };
}

/** The box (canvas pixels) that `text` takes to draw `s` at (x, y). */
export function measure(ctx, s, x, y, align = "left") {
  const d = devicePixelRatio;
  ctx.font = `${Math.round(fontPx() * d)}px system-ui, sans-serif`;
  const w = ctx.measureText(s).width, h = fontPx() * 1.35 * d;
  const x0 = align === "left" ? x : align === "right" ? x - w : x - w / 2;
  return { x0: x0 - 3, y0: y - h / 2, x1: x0 + w + 3, y1: y + h / 2 };
}

/** Text on the canvas, on an optional backing box so it stays legible over curves. */
export function text(ctx, s, x, y, color, align = "left", bg = null) {
  const box = measure(ctx, s, x, y, align);
  ctx.textAlign = align;
  ctx.textBaseline = "middle";
  if (bg) {
    ctx.fillStyle = bg;
    ctx.globalAlpha = 0.85;
    ctx.fillRect(box.x0, box.y0, box.x1 - box.x0, box.y1 - box.y0);
    ctx.globalAlpha = 1;
  }
  ctx.fillStyle = color;
  ctx.fillText(s, x, y);
  return box;
}

/** Wraps `s` into lines no wider than `width` on `ctx`. */
export function wrap(ctx, s, width) {
  const lines = [];
  let line = "";
  for (const word of s.split(" ")) {
    const next = line ? `${line} ${word}` : word;
    if (ctx.measureText(next).width > width && line) {
      lines.push(line);
      line = word;
    } else {
      line = next;
    }
  }
  if (line) lines.push(line);
  return lines;
}

/** `s` from (x, y) on the canvas, wrapped to the plot's right edge, line under line. */
export function textBlock(u, s, x, y, color, bg = null) {
  const d = devicePixelRatio;
  u.ctx.font = `${Math.round(fontPx() * d)}px system-ui, sans-serif`;
  const lines = wrap(u.ctx, s, u.bbox.left + u.bbox.width - x - 8 * d);
  lines.forEach((l, i) => text(u.ctx, l, x, y + i * fontPx() * 1.35 * d, color, "left", bg));
}

export const overlaps = (a, b) => a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;

/** Whether the segment from a to b ([x, y]) passes through `box` (Liang–Barsky clipping). */
function crosses(box, [ax, ay], [bx, by]) {
  let t0 = 0, t1 = 1;
  const dx = bx - ax, dy = by - ay;
  for (const [p, q] of [[-dx, ax - box.x0], [dx, box.x1 - ax], [-dy, ay - box.y0], [dy, box.y1 - ay]]) {
    if (p === 0) {
      if (q < 0) return false;
    } else {
      const t = q / p;
      if (p < 0) t0 = Math.max(t0, t);
      else t1 = Math.min(t1, t);
      if (t0 > t1) return false;
    }
  }
  return true;
}

/**
 * Draws the label `s` at the first of `spots` ([x, y, align], canvas pixels) that lies inside the
 * plot area and clear of the boxes in `avoid` (marks and labels drawn so far) and of `curves`
 * (polylines, [[x, y], ...]); at the first spot when none is. Its box joins `avoid`. Returns
 * whether it is clear, for the plot's count of labels that are not (`noteClashes`).
 */
export function placeLabel(u, s, spots, { avoid, curves = [], color, bg }) {
  const { left, top, width, height } = u.bbox;
  const inside = (box) => box.x0 >= left && box.x1 <= left + width && box.y0 >= top && box.y1 <= top + height;
  const clear = (box) =>
    inside(box) && !avoid.some((m) => overlaps(m, box)) &&
    !curves.some((c) => c.some((pt, i) => i > 0 && crosses(box, c[i - 1], pt)));
  const at = ([x, y, align]) => measure(u.ctx, s, x, y, align);
  const spot = spots.find((sp) => clear(at(sp)));
  // None clear (large text on a projector, a label near the plot's edge): the spot inside the plot
  // over the fewest marks, else the first moved inside. (Looked for only then: each look measures.)
  let best = null;
  if (!spot) {
    let fewest = Infinity;
    for (const sp of spots) {
      const box = at(sp);
      if (!inside(box)) continue;
      const n = avoid.filter((m) => overlaps(m, box)).length;
      if (n < fewest) [best, fewest] = [sp, n];
    }
  }
  let [x, y, align] = spot ?? best ?? spots[0];
  if (!spot) {
    const box = at([x, y, align]);
    x += Math.max(0, left - box.x0) - Math.max(0, box.x1 - (left + width));
  }
  avoid.push(text(u.ctx, s, x, y, color, align, bg));
  return spot !== undefined;
}

/**
 * The number of labels a plot could not place clear of its marks, on its element (`data-clashes`)
 * for readers of the page's state: the tests ask it to be 0.
 */
export function noteClashes(u, n) {
  const el = u.root.parentElement;
  if (el) el.dataset.clashes = String(n);
}

export function pos(u, x, y) {
  return [u.valToPos(x, "x", true), u.valToPos(y, "y", true)];
}

export function vline(u, x, color, dash = [], width = 1) {
  const ctx = u.ctx, [px] = pos(u, x, 0);
  ctx.save();
  ctx.strokeStyle = color; ctx.setLineDash(dash); ctx.lineWidth = width * dpr();
  ctx.beginPath(); ctx.moveTo(px, u.bbox.top); ctx.lineTo(px, u.bbox.top + u.bbox.height); ctx.stroke();
  ctx.restore();
}

export function hline(u, y, color, dash = [], scale = "y", width = 1) {
  const ctx = u.ctx, py = u.valToPos(y, scale, true);
  ctx.save();
  ctx.strokeStyle = color; ctx.setLineDash(dash); ctx.lineWidth = width * dpr();
  ctx.beginPath(); ctx.moveTo(u.bbox.left, py); ctx.lineTo(u.bbox.left + u.bbox.width, py); ctx.stroke();
  ctx.restore();
}

/** Draws with `f` clipped to the plot area. */
export function clip(u, f) {
  const ctx = u.ctx;
  ctx.save();
  ctx.beginPath();
  ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
  ctx.clip();
  f(ctx);
  ctx.restore();
}

/** Nearest sample of any of `curves` ([[xs, ys], ...]) to the mouse, within `px` (CSS px). */
export function nearest(u, e, curves, px = 20) {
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
  return best && best.d < px * px ? best : null;
}

export function nearestIndex(xs, x) {
  let best = 0;
  for (let i = 1; i < xs.length; i++) if (Math.abs(xs[i] - x) < Math.abs(xs[best] - x)) best = i;
  return best;
}

export function show(tip, e, s) {
  tip.textContent = s;
  tip.hidden = false;
  const x = Math.min(e.clientX + 14, innerWidth - tip.offsetWidth - 8);
  const y = Math.min(e.clientY + 14, innerHeight - tip.offsetHeight - 8);
  tip.style.left = `${Math.max(4, x)}px`;
  tip.style.top = `${Math.max(4, y)}px`;
}

export function hide(tip) {
  tip.hidden = true;
}

export const line = (stroke, extra = {}) => ({
  stroke,
  paths: uPlot.paths.linear(),
  points: { show: false },
  ...extra,
  width: (extra.width ?? 2) * drawing.scale,
  ...(extra.dash ? { dash: extra.dash.map((d) => d * drawing.scale) } : {}),
});

/** Padding and an optional equal-aspect fit of a data box to the plot's pixel box. */
export function fitBox(box, width, height, equal) {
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

/** Mouse gestures on a plot: a drag (more than a few pixels) or a click, and wheel and dblclick;
 * a drag that `grab(e)` takes ({move(e), end()}: a requirement's edge) is its own, not a pan. */
function gestures(u, { onPan, onClick, onZoom, onReset, grab }) {
  const over = u.over;
  let down = null;
  over.addEventListener("pointerdown", (e) => {
    if (e.button !== 0) return;
    down = { x: e.clientX, y: e.clientY, moved: false, last: [e.clientX, e.clientY], grabbed: grab?.(e) ?? null };
    over.setPointerCapture(e.pointerId);
  });
  over.addEventListener("pointermove", (e) => {
    if (!down) return;
    if (down.grabbed) return down.grabbed.move(e);
    if (!down.moved && Math.hypot(e.clientX - down.x, e.clientY - down.y) > 4) down.moved = true;
    if (down.moved) {
      onPan(e.clientX - down.last[0], e.clientY - down.last[1]);
      down.last = [e.clientX, e.clientY];
      over.style.cursor = "grabbing";
    }
  });
  over.addEventListener("pointerup", (e) => {
    if (down?.grabbed) down.grabbed.end();
    else if (down && !down.moved) onClick?.(e);
    down = null;
    over.style.cursor = "";
  });
  over.addEventListener("pointercancel", () => {
    down?.grabbed?.end();
    down = null;
  });
  over.addEventListener("wheel", (e) => {
    e.preventDefault();
    const r = over.getBoundingClientRect();
    onZoom(e.clientX - r.left, e.clientY - r.top, Math.exp(Math.sign(e.deltaY) * 0.15));
  }, { passive: false });
  over.addEventListener("dblclick", () => onReset());
}

/**
 * The view of an x–y plot: `auto()` gives the box that fits the data; a wheel zoom or a drag sets
 * the user's own box until a double click; `hold()` keeps the box of the moment (during a slider
 * drag) until `release()`.
 */
export function createView(u, auto, { onChange = () => {}, onClick, grab } = {}) {
  let user = null, held = null;
  const current = () => user ?? held ?? auto();
  const apply = () => {
    const [x0, x1, y0, y1] = current();
    // The view on the element, for readers of the page's state (tests, assistive tools).
    const el = u.root.parentElement;
    if (el) el.dataset.range = [x0, x1, y0, y1].map((v) => Number(v.toPrecision(6))).join(",");
    u.batch(() => {
      u.setScale("x", { min: x0, max: x1 });
      u.setScale("y", { min: y0, max: y1 });
    });
    onChange();
  };
  gestures(u, {
    onPan(dx, dy) {
      const [x0, x1, y0, y1] = current();
      const sx = (x1 - x0) / u.bbox.width * devicePixelRatio, sy = (y1 - y0) / u.bbox.height * devicePixelRatio;
      user = [x0 - dx * sx, x1 - dx * sx, y0 + dy * sy, y1 + dy * sy];
      apply();
    },
    onZoom(px, py, k) {
      const [x0, x1, y0, y1] = current();
      const cx = u.posToVal(px, "x"), cy = u.posToVal(py, "y");
      user = [cx + (x0 - cx) * k, cx + (x1 - cx) * k, cy + (y0 - cy) * k, cy + (y1 - cy) * k];
      apply();
    },
    onReset() {
      user = null;
      apply();
    },
    onClick,
    grab,
  });
  return {
    box: current,
    apply,
    /** The user's own box (a zoom to something), kept until a double click. */
    set(box) {
      user = box;
      apply();
    },
    zoomed: () => user !== null,
    hold() {
      if (!held) held = current();
    },
    release() {
      held = null;
      apply();
    },
  };
}

/** A uPlot in x–y mode (non-monotone curves) with a view (see createView). */
export function xyPlot(el, p, { xLabel, yLabel, series, draw, box, onMove, onLeave, onClick, grab, axes = {} }) {
  // The view sets both scales; uPlot keeps what it is given.
  const given = (u, min, max) => [min, max];
  const opts = {
    mode: 2,
    ...sizeOf(el),
    legend: { show: false },
    cursor: { drag: { x: false, y: false, setScale: false }, points: { show: false }, x: false, y: false },
    scales: {
      x: { time: false, auto: false, range: given },
      y: { auto: false, range: given },
    },
    axes: [axis(p, xLabel, axes.x), axis(p, yLabel, { size: 60, ...axes.y })],
    series: [{}, ...series],
    hooks: { draw: [(u) => draw(u)] },
  };
  const empty = [null, ...series.map(() => [[], []])];
  const u = new uPlot(opts, empty, el);
  const view = createView(u, () => box(u), { onClick: onClick && ((e) => onClick(u, e)), grab: grab && ((e) => grab(u, e)) });
  if (onMove) u.over.addEventListener("mousemove", (e) => onMove(u, e));
  if (onLeave) u.over.addEventListener("mouseleave", () => onLeave());
  followSize(el, u, () => view.apply());
  return {
    u,
    view,
    setData(data) {
      u.setData(data, false);
      view.apply();
    },
  };
}
