// The design map: the dominant pole's growth rate (or frequency) over two parameters as a heat
// map, the running/stalled boundary drawn so that it shows on every colour in both themes, a
// colour bar with its unit, the operating point wholly inside, the axes in the page's units, and
// a click that moves the engine there (rounded to the controls' steps).

import uPlot from "../../vendor/uplot/uPlot.esm.js";
import { described, num, shown, shownUnit, toSi, toStep, units } from "../units.js";
import { axis, fmt, followSize, fontPx, hide, nearestIndex, palette, pos, show, sizeOf, text, dpr as dprOf } from "./kit.js";

/** Room for the colour bar at the plot's right, CSS px at the base text size. */
const BAR_ROOM = 86;
/** The boundary: a light halo under a dark line, visible on orange, blue and viridis alike. */
const HALO = "#ffffff", EDGE = "#111111";

// Diverging, colour-blind safe: blue (#0072b2) for decay, orange (#e69f00) for growth.
function diverging(g, scale) {
  const t = Math.min(1, Math.abs(g) / scale) ** 0.5;
  const [r, gr, b] = g > 0 ? [230, 159, 0] : [0, 114, 178];
  const mix = (c) => Math.round(255 + (c - 255) * (0.25 + 0.75 * t));
  return `rgb(${mix(r)},${mix(gr)},${mix(b)})`;
}
// Sequential (viridis stops) for frequency.
const VIRIDIS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
function sequential(t) {
  const x = Math.min(0.9999, Math.max(0, t)) * (VIRIDIS.length - 1), i = Math.floor(x), f = x - i;
  const [a, b] = [VIRIDIS[i], VIRIDIS[i + 1]];
  return `rgb(${a.map((c, k) => Math.round(c + (b[k] - c) * f)).join(",")})`;
}

/**
 * @param {object} o tooltip, onPick(xName, x, yName, y), colorBy() ("growth" | "frequency"),
 *   freqUnit(), ranges() (each parameter's shown range, for the steps)
 */
export function createDesignMap(el, o) {
  const p = palette();
  let m = null;
  let here = null; // [x, y] of the operating point, SI
  const sx = (v) => shown(m.x_param, v), sy = (v) => shown(m.y_param, v);
  /** [lo, hi] widened so that `px` canvas pixels are left at each end of `size` pixels. */
  const padded = (lo, hi, px, size) => {
    const pad = size > 2 * px ? ((hi - lo) * px) / (size - 2 * px) : 0;
    return [lo - pad, hi + pad];
  };
  /** The scales: the map's span, padded so that the operating point is never cut at an edge. */
  const PAD_PX = 9;
  function applyScales() {
    if (!m) return;
    const [x0, x1] = padded(sx(m.x[0]), sx(m.x.at(-1)), PAD_PX * dprOf(), u.bbox.width);
    const [y0, y1] = padded(sy(m.y[0]), sy(m.y.at(-1)), PAD_PX * dprOf(), u.bbox.height);
    u.batch(() => {
      u.setScale("x", { min: x0, max: x1 });
      u.setScale("y", { min: y0, max: y1 });
    });
  }
  const opts = {
    ...sizeOf(el),
    padding: [null, Math.round((BAR_ROOM * fontPx()) / 12), null, null],
    legend: { show: false },
    cursor: { drag: { x: false, y: false, setScale: false }, points: { show: false } },
    scales: {
      // Set by applyScales.
      x: { time: false, auto: false, range: (_, lo, hi) => [lo, hi] },
      y: { auto: false, range: (_, lo, hi) => [lo, hi] },
    },
    // The x ticks as far apart as five characters of the text ("1,000" never runs into "1,050").
    axes: [axis(p, "", { space: Math.round(5 * fontPx()) }), axis(p, "", { size: 60 })],
    series: [{}, { show: false }],
    hooks: { draw: [(u) => draw(u)] },
  };
  const u = new uPlot(opts, [[0, 1], [0, 0]], el);
  const label = (name) => `${described(name)?.symbol ?? name}  [${shownUnit(name)}]`;

  // The cells, boundary and colour bar are painted once into a layer per map, colouring, theme
  // and plot geometry; a redraw (the operating point moving with a slider) only copies it.
  let layer = null;
  function paint(ctx) {
    const dpr = dprOf();
    const nx = m.x.length, ny = m.y.length, g = m.growth_rate_per_s;
    const scale = Math.max(1e-9, ...g.map(Math.abs)) * 0.5;
    const byFreq = o.colorBy() === "frequency";
    const f = units(o.freqUnit());
    const fr = m.frequency_hz.map((v) => f.fromHz(v));
    let fLo = Infinity, fHi = -Infinity;
    for (const v of fr) { if (v < fLo) fLo = v; if (v > fHi) fHi = v; }
    const span = Math.max(1e-12, fHi - fLo);
    const cell = byFreq ? (k) => sequential((fr[k] - fLo) / span) : (k) => diverging(g[k], scale);
    const xs = m.x.map((v) => u.valToPos(sx(v), "x", true)), ys = m.y.map((v) => u.valToPos(sy(v), "y", true));
    const half = (arr, i) => (i + 1 < arr.length ? (arr[i + 1] - arr[i]) / 2 : (arr[i] - arr[i - 1]) / 2);
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        const hx = half(xs, i), hy = half(ys, j);
        ctx.fillStyle = cell(j * nx + i);
        ctx.fillRect(xs[i] - hx, ys[j] - hy, 2 * hx + 1, 2 * hy - 1);
      }
    }
    // The boundary: cell edges between a running and a stalled cell, halo then line.
    const edges = new Path2D();
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        const run = g[j * nx + i] > 0;
        if (i + 1 < nx && (g[j * nx + i + 1] > 0) !== run) {
          const x = (xs[i] + xs[i + 1]) / 2;
          edges.moveTo(x, ys[j] - half(ys, j)); edges.lineTo(x, ys[j] + half(ys, j));
        }
        if (j + 1 < ny && (g[(j + 1) * nx + i] > 0) !== run) {
          const y = (ys[j] + ys[j + 1]) / 2;
          edges.moveTo(xs[i] - half(xs, i), y); edges.lineTo(xs[i] + half(xs, i), y);
        }
      }
    }
    ctx.lineCap = "round";
    ctx.strokeStyle = HALO; ctx.lineWidth = 4.5 * dpr; ctx.stroke(edges);
    ctx.strokeStyle = EDGE; ctx.lineWidth = 2 * dpr; ctx.stroke(edges);
    // The colour bar, right of the plot.
    // Its title above it inside the plot's height (not cut off at the canvas's top), the bar below.
    const left = u.bbox.left + u.bbox.width + 14 * dpr, w = 14 * dpr;
    const fpx = fontPx() * devicePixelRatio; // the text size in canvas pixels, as text() draws it
    const titleY = u.bbox.top + 0.7 * fpx;
    const top = u.bbox.top + 1.8 * fpx, h = u.bbox.height - (top - u.bbox.top) - 10 * dpr;
    for (let k = 0; k < h; k++) {
      const t = 1 - k / h;
      ctx.fillStyle = byFreq ? sequential(t) : diverging((2 * t - 1) * 2 * scale, scale);
      ctx.fillRect(left, top + k, w, 1.5);
    }
    ctx.strokeStyle = p.ink; ctx.lineWidth = dpr; ctx.strokeRect(left, top, w, h);
    const ticks = byFreq
      ? [[0, fLo], [0.5, (fLo + fHi) / 2], [1, fHi]]
      : [[0, -2 * scale], [0.5, 0], [1, 2 * scale]];
    for (const [t, v] of ticks) {
      const y = top + (1 - t) * h;
      ctx.fillStyle = p.ink;
      ctx.fillRect(left + w, y - 0.5 * dpr, 4 * dpr, dpr);
      text(ctx, fmt(v, byFreq ? 1 : 2), left + w + 6 * dpr, y, p.ink, "left");
    }
    const unit = byFreq ? f.unit : "1/s";
    const title = byFreq ? `freq. [${unit}]` : `growth [${unit}]`;
    text(ctx, title, left - 2 * dpr, titleY, p.ink, "left");
    el.dataset.bar = title; // for readers of the page's state
    if (!byFreq) {
      text(ctx, "runs", left + w + 6 * dpr, top + 0.22 * h, p.muted, "left");
      text(ctx, "stalls", left + w + 6 * dpr, top + 0.78 * h, p.muted, "left");
    }
  }

  function draw(uu) {
    if (!m) return;
    const ctx = uu.ctx, dpr = dprOf();
    const { left, top, width, height } = uu.bbox;
    const key = [o.colorBy(), o.freqUnit(), p.ink, left, top, width, height, ctx.canvas.width, ctx.canvas.height,
      uu.scales.x.min, uu.scales.x.max, uu.scales.y.min, uu.scales.y.max].join("|");
    if (!layer || layer.key !== key || layer.map !== m) {
      const canvas = layer?.canvas ?? document.createElement("canvas");
      canvas.width = ctx.canvas.width;
      canvas.height = ctx.canvas.height;
      const lc = canvas.getContext("2d");
      lc.clearRect(0, 0, canvas.width, canvas.height);
      paint(lc);
      layer = { key, map: m, canvas };
    }
    ctx.drawImage(layer.canvas, 0, 0);
    if (here) {
      const [x, y] = pos(uu, sx(here[0]), sy(here[1]));
      const s = 7 * dpr;
      ctx.fillStyle = p.panel; ctx.strokeStyle = p.ink; ctx.lineWidth = 2 * dpr;
      ctx.fillRect(x - s, y - s, 2 * s, 2 * s); ctx.strokeRect(x - s, y - s, 2 * s, 2 * s);
      // Whether the square is wholly inside the plot area, for readers of the page's state.
      const { left: l, top: t, width: w, height: h } = uu.bbox, edge = s + dpr;
      el.dataset.mark = x - edge >= l && x + edge <= l + w && y - edge >= t && y + edge <= t + h ? "inside" : "cut";
    }
  }

  /** The SI values under the mouse, clamped to the map. */
  const at = (e) => {
    const r = u.over.getBoundingClientRect();
    const clampTo = (arr, v) => Math.min(Math.max(v, Math.min(arr[0], arr.at(-1))), Math.max(arr[0], arr.at(-1)));
    return [
      clampTo(m.x, toSi(m.x_param, u.posToVal(e.clientX - r.left, "x"))),
      clampTo(m.y, toSi(m.y_param, u.posToVal(e.clientY - r.top, "y"))),
    ];
  };
  u.over.addEventListener("mousemove", (e) => {
    if (!m) return;
    const [x, y] = at(e);
    const i = nearestIndex(m.x, x), j = nearestIndex(m.y, y);
    const g = m.growth_rate_per_s[j * m.x.length + i];
    const f = units(o.freqUnit());
    const name = (n, v) => `${described(n)?.symbol ?? n} = ${num(shown(n, v))} ${shownUnit(n)}`;
    show(o.tooltip, e, `${name(m.x_param, x)}, ${name(m.y_param, y)}\n${g > 0 ? "runs" : "stalls"}: growth ${g.toFixed(2)} 1/s, ${f.hzText(m.frequency_hz[j * m.x.length + i])}\n(click to move there)`);
  });
  u.over.addEventListener("mouseleave", () => hide(o.tooltip));
  u.over.addEventListener("click", (e) => {
    if (!m) return;
    const [x, y] = at(e);
    const r = o.ranges();
    o.onPick(m.x_param, toStep(m.x_param, x, r), m.y_param, toStep(m.y_param, y, r));
  });
  followSize(el, u, applyScales);
  return {
    update(map) {
      m = map;
      hide(o.tooltip);
      el.dataset.ready = "true";
      el.dataset.axes = `${m.x_param}×${m.y_param}`;
      u.axes[0].label = label(m.x_param);
      u.axes[1].label = label(m.y_param);
      el.dataset.labels = `${u.axes[0].label}|${u.axes[1].label}`;
      u.setData([[sx(m.x[0]), sx(m.x.at(-1))], [null, null]], false);
      applyScales();
    },
    mark(params) {
      here = m ? [params[m.x_param], params[m.y_param]] : null;
      u.redraw(false, false);
    },
    redraw() {
      layer = null;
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

/** One line describing the map, for readers who cannot see it. */
export function describeMap(m) {
  const name = (n) => described(n)?.symbol ?? n;
  const range = (n, arr) => `${num(shown(n, arr[0]))} to ${num(shown(n, arr.at(-1)))} ${shownUnit(n)}`;
  return `Design map of ${name(m.x_param)} (${range(m.x_param, m.x)}) against ${name(m.y_param)} (${range(m.y_param, m.y)}): the engine runs in ${Math.round(m.running_fraction * 100)} % of it.`;
}
