// The root locus: the closed-loop poles as the swept parameter runs over its range, with where
// each branch starts (×), the poles now (squares, as in the paper), the imaginary-axis crossings
// (dots, labelled with the parameter's value there), an optional grid of constant damping ratio ζ
// and natural frequency ωₙ, the pinned configuration A as a ghost, a hover readout of any pole,
// zoom and pan, the design's requirements on the dominant poles as bands whose edges drag
// (bands.js), and a text alternative for readers who cannot see it.

import { described, freqColumn, paramText, units, withPinned } from "../units.js";
import { drawBands, edgeCursor, grabEdge, holdTouchOnEdges } from "./bands.js";
import {
  clip, fitBox, fmt, hide, hline, line, measure, nearest, noteClashes, overlaps, palette, placeLabel, pos, show, text, vline, xyPlot,
  dpr as dprOf,
} from "./kit.js";

const TAU = 2 * Math.PI;

/**
 * @param {HTMLElement} el the chart
 * @param {object} o tooltip, legend (an element for the key), onPick(param, value), freqUnit(),
 *   grid() (whether the ζ/ωₙ grid is on), bands(k) (the requirement bands, bands.js, for Im s
 *   drawn as k·rad/s), bandsDone() (a band's drag ended)
 */
export function createLocus(el, o) {
  const p = palette();
  let a = null; // the analysis shown
  let ghost = null; // A's analysis, when a configuration is pinned
  let k = 1; // Im s on the plot: rad/s (1) or Hz (1/2π)
  let poleCloud = null; // a Monte Carlo's dominant poles {re, im, running}, or null
  const branches = [0, 1, 2, 3].map((i) => line(p.series[i]));
  const ghosts = [0, 1, 2, 3].map(() => line(p.ghost, { width: 1.5, dash: [6, 4] }));
  const im = (v) => v * k;
  const data = () => {
    const g = ghost ? ghost.locus.branches.map((b) => [b.re, b.im.map(im)]) : [0, 1, 2, 3].map(() => [[], []]);
    return [null, ...g, ...a.locus.branches.map((b) => [b.re, b.im.map(im)])];
  };
  const plot = xyPlot(el, p, {
    xLabel: "Re s  [1/s]",
    yLabel: "Im s  [rad/s]",
    series: [...ghosts, ...branches],
    box: (u) => {
      if (!a) return [-1, 1, -1, 1];
      let x0 = 0, x1 = 0, y0 = 0, y1 = 0;
      for (const b of a.locus.branches) {
        for (const v of b.re) { if (v < x0) x0 = v; if (v > x1) x1 = v; }
        for (const v of b.im) { const w = im(v); if (w < y0) y0 = w; if (w > y1) y1 = w; }
      }
      return fitBox([x0, x1, y0, y1], u.bbox.width || 400, u.bbox.height || 300, false);
    },
    draw: (u) => draw(u),
    grab: (u, e) => grabEdge(u, e, bands(), o.bandsDone),
    onMove: (u, e) => {
      const edge = edgeCursor(u, e, bands());
      u.over.style.cursor = edge;
      if (edge) return hide(o.tooltip);
      const hit = pick(u, e);
      if (!hit) return hide(o.tooltip);
      const { re, im: ima, value, now } = hit, wn = Math.hypot(re, ima);
      const f = units(o.freqUnit());
      show(o.tooltip, e, [
        `${paramText(a.locus.param, value)}${now ? " (the poles now)" : ""}`,
        `s = ${fmt(re, 3)} ${ima < 0 ? "−" : "+"} ${fmt(Math.abs(ima), 3)}j  1/s`,
        `ζ = ${(wn > 0 ? -re / wn : 1).toFixed(3)}   ωₙ = ${fmt(wn, 2)} rad/s`,
        `oscillates at ${f.freqText(Math.abs(ima))}${re > 0 ? ", grows" : ", decays"} (${fmt(re, 3)} 1/s)`,
        "(click to set it here)",
      ].join("\n"));
    },
    onLeave: () => hide(o.tooltip),
    onClick: (u, e) => {
      const hit = pick(u, e);
      if (hit && !hit.now) o.onPick(a.locus.param, hit.value);
    },
  });

  const bands = () => o.bands?.(k) ?? [];
  holdTouchOnEdges(plot.u, bands);

  /** The pole under the mouse: a sample of a branch, or one of the poles now (the squares). */
  function pick(u, e) {
    if (!a) return null;
    const now = a.locus.operating;
    // A square under the mouse wins over the branch samples around it.
    const square = nearest(u, e, [[now.poles.map((z) => z.re), now.poles.map((z) => im(z.im))]], 8);
    if (square) {
      const z = now.poles[square.i];
      return { re: z.re, im: z.im, value: now.value, now: true };
    }
    const hit = nearest(u, e, a.locus.branches.map((b) => [b.re, b.im.map(im)]));
    if (!hit) return null;
    const b = a.locus.branches[hit.c];
    return { re: b.re[hit.i], im: b.im[hit.i], value: a.locus.values[hit.i], now: false };
  }

  function draw(u) {
    if (!a) return;
    const ctx = u.ctx, dpr = dprOf();
    vline(u, 0, p.ink, [], 1.5);
    hline(u, 0, p.muted, [4 * dpr, 4 * dpr]);
    clip(u, () => {
      drawBands(u, bands(), p.series[4], p.ink, p.panel);
      if (o.grid()) drawGrid(u);
      // The Monte Carlo's engines: each one's dominant pole pair, filled where it runs.
      if (poleCloud) {
        ctx.save();
        ctx.globalAlpha = 0.55;
        const r = 2.2 * dpr;
        for (let i = 0; i < poleCloud.re.length; i++) {
          ctx.fillStyle = poleCloud.running[i] ? p.run : p.stall;
          for (const sign of [1, -1]) {
            const [x, y] = pos(u, poleCloud.re[i], sign * im(poleCloud.im[i]));
            ctx.fillRect(x - r, y - r, 2 * r, 2 * r);
          }
        }
        ctx.restore();
      }
      // Where each branch starts: a cross.
      a.locus.branches.forEach((b, i) => {
        const [x, y] = pos(u, b.re[0], im(b.im[0]));
        ctx.strokeStyle = p.series[i]; ctx.lineWidth = 2 * dpr;
        const s = 5 * dpr;
        ctx.beginPath(); ctx.moveTo(x - s, y - s); ctx.lineTo(x + s, y + s); ctx.moveTo(x - s, y + s); ctx.lineTo(x + s, y - s); ctx.stroke();
      });
      // The poles now: squares, as in the paper.
      const taken = [];
      const square = (z, color, filled) => {
        const [x, y] = pos(u, z.re, im(z.im));
        const s = 6 * dpr;
        ctx.fillStyle = filled ? p.panel : "transparent";
        ctx.strokeStyle = color; ctx.lineWidth = 2 * dpr;
        if (filled) ctx.fillRect(x - s, y - s, 2 * s, 2 * s);
        ctx.strokeRect(x - s, y - s, 2 * s, 2 * s);
        taken.push({ x0: x - s - 2, y0: y - s - 2, x1: x + s + 2, y1: y + s + 2 });
      };
      if (ghost) for (const z of ghost.locus.operating.poles) square(z, p.ghost, false);
      // Hollow over a Monte Carlo cloud: the engines drawn around the poles now stay in sight.
      for (const z of a.locus.operating.poles) square(z, p.ink, !poleCloud);
      // Axis crossings, labelled with the parameter's value, placed clear of the squares.
      const f = units(o.freqUnit());
      for (const c of a.locus.crossings) {
        for (const sign of [1, -1]) {
          const [x, y] = pos(u, 0, sign * im(c.w_rad_s));
          ctx.fillStyle = c.into_rhp ? p.run : p.stall;
          ctx.beginPath(); ctx.arc(x, y, 5 * dpr, 0, TAU); ctx.fill();
          taken.push({ x0: x - 6 * dpr, y0: y - 6 * dpr, x1: x + 6 * dpr, y1: y + 6 * dpr });
        }
      }
      let clashes = 0;
      // A value the class is asked to predict is not written on the plot (question.js's conceal).
      const crossings = document.body.dataset.conceal ? [] : a.locus.crossings;
      for (const c of crossings) {
        const [x, y] = pos(u, 0, im(c.w_rad_s));
        // With its frequency where there is room beside the axis for it (not on a projector's narrow
        // plot, where the long label would cover the poles now).
        const long = `${paramText(a.locus.param, c.value)}  (${f.freqText(c.w_rad_s)})`;
        const widthOf = (t) => {
          const b = measure(ctx, t, 0, 0);
          return b.x1 - b.x0 + 12 * dpr;
        };
        const room = Math.max(x - u.bbox.left, u.bbox.left + u.bbox.width - x);
        const label = widthOf(long) <= room ? long : paramText(a.locus.param, c.value);
        const side = x < u.bbox.left + u.bbox.width / 2 ? 1 : -1;
        const spots = [1, 2, 3, 4, 5].flatMap((far) => [[side, 1], [side, -1], [-side, 1], [-side, -1]]
          .map(([sx, sy]) => [x + sx * 10 * dpr, y + sy * far * 16 * dpr, sx > 0 ? "left" : "right"]));
        if (!placeLabel(u, label, spots, { avoid: taken, color: p.ink, bg: p.panel })) clashes += 1;
      }
      noteClashes(u, clashes);
    });
  }

  /** Lines of constant damping ratio (rays from the origin) and natural frequency (circles). */
  function drawGrid(u) {
    const ctx = u.ctx, dpr = dprOf();
    const [x0, x1] = [u.scales.x.min, u.scales.x.max], [y0, y1] = [u.scales.y.min / k, u.scales.y.max / k];
    const reach = Math.hypot(Math.max(-x0, x1), Math.max(-y0, y1));
    ctx.save();
    ctx.strokeStyle = p.muted; ctx.globalAlpha = 0.45; ctx.lineWidth = dpr; ctx.setLineDash([2 * dpr, 3 * dpr]);
    const labels = [];
    for (const zeta of [-0.2, -0.1, -0.05, 0.05, 0.1, 0.2, 0.4, 0.6, 0.8]) {
      const s = Math.sqrt(1 - zeta * zeta);
      for (const sy of [1, -1]) {
        const [ax, ay] = pos(u, 0, 0), [bx, by] = pos(u, -zeta * reach, im(sy * s * reach));
        ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(bx, by); ctx.stroke();
      }
      const r = 0.8 * Math.min(Math.max(-x0, x1) / Math.max(Math.abs(zeta), 1e-9), Math.max(-y0, y1) / s);
      const [lx, ly] = pos(u, -zeta * r, im(s * r));
      // A label that would sit on one already drawn is left out (the rays meet at the origin).
      const box = measure(ctx, `ζ ${zeta}`, lx, ly, "center");
      if (labels.some((b) => overlaps(b, box))) continue;
      labels.push(text(ctx, `ζ ${zeta}`, lx, ly, p.muted, "center"));
    }
    // For readers of the page's state: the ζ labels drawn, none on another.
    el.dataset.zetaLabels = labels.map((b) => [b.x0, b.y0, b.x1, b.y1].map(Math.round).join(" ")).join(",");
    const step = 10 ** Math.floor(Math.log10(reach / 2));
    const stepK = [1, 2, 5].map((m) => m * step).find((v) => reach / v <= 6) ?? step * 10;
    for (let wn = stepK; wn < reach; wn += stepK) {
      ctx.beginPath();
      for (let i = 0; i <= 96; i++) {
        const t = (TAU * i) / 96;
        const [x, y] = pos(u, wn * Math.cos(t), im(wn * Math.sin(t)));
        if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
      }
      ctx.stroke();
      const [lx, ly] = pos(u, -wn * 0.7071, im(wn * 0.7071));
      text(ctx, `ωₙ ${fmt(wn, 0)}`, lx, ly, p.muted, "right");
    }
    ctx.restore();
  }

  function legend() {
    if (!o.legend || !a) return;
    const l = a.locus, first = l.values[0], now = l.operating.value;
    const items = [
      ["mark-cross", `start of the sweep, ${paramText(l.param, first)} (not open-loop poles)`],
      ["mark-square", `the poles now, ${paramText(l.param, now)}`],
      ["mark-dot", "where a pair crosses the imaginary axis (green: into the right half-plane, the engine starts; red: back out, it stalls)"],
    ];
    if (ghost) items.push(["mark-ghost", "dashed: A, the pinned configuration"]);
    if (bands().length) items.push(["mark-band", "shaded: where the design's requirements want the dominant poles (drag an edge to change it)"]);
    if (poleCloud) items.push(["mark-cloud", `the dominant poles of ${poleCloud.re.length} Monte Carlo engines (green: they run; red: they stall)`]);
    // The same marks: only the words that changed are written (a drag changes "the poles now").
    const marks = items.map(([cls]) => cls).join(" ");
    if (o.legend.dataset.marks === marks) {
      items.forEach(([, s], i) => {
        const words = o.legend.children[i].lastChild;
        if (words.data !== s) words.data = s;
      });
      return;
    }
    o.legend.dataset.marks = marks;
    o.legend.replaceChildren(...items.map(([cls, s]) => {
      const li = document.createElement("li");
      const m = document.createElement("span");
      m.className = `mark ${cls}`;
      m.setAttribute("aria-hidden", "true");
      li.append(m, document.createTextNode(s));
      return li;
    }));
  }

  return {
    update(analysis, pinned = null) {
      a = analysis;
      ghost = pinned && pinned.locus.param === a.locus.param ? pinned : null;
      const f = units(o.freqUnit());
      const kNew = f.hz ? 1 / TAU : 1;
      if (kNew !== k) {
        k = kNew;
        plot.u.axes[1].label = f.hz ? "Im s / 2π  [Hz]" : "Im s  [rad/s]";
      }
      legend();
      plot.setData(data());
    },
    redraw() {
      legend();
      if (a) plot.setData(data());
    },
    /** Draws a Monte Carlo's pole cloud (null: none). */
    cloud(c) {
      if (c === poleCloud) return;
      poleCloud = c;
      el.dataset.cloud = String(c ? c.re.length : 0);
      el.dataset.squares = c ? "hollow" : "filled";
      legend();
      plot.u.redraw(false, false);
    },
    /** Zooms to the dominant pole pair and the axis next to it. */
    fitDominant() {
      if (!a) return;
      const z = a.locus.operating.poles[0];
      const r = Math.hypot(z.re, z.im) || 1;
      // The pair and the imaginary axis beside it, with room for the branches' last stretch.
      const x0 = Math.min(z.re, 0) - 0.15 * r, x1 = Math.max(z.re, 0) + 0.15 * r;
      const y = 1.25 * Math.abs(z.im) + 0.1 * r;
      plot.view.set([x0, x1, im(-y), im(y)]);
    },
    view: plot.view,
    u: plot.u,
    uplots: () => [plot.u],
    /** The branches (imaginary parts in the page's frequency unit, as drawn: Im s/2π in Hz), A's
     * rows too when one is pinned, the imaginary-axis crossings as comment lines above. */
    csv: () => {
      if (!a) return null;
      const f = units(o.freqUnit()), im = freqColumn(f, "im"), fc = freqColumn(f);
      const l = a.locus;
      const rows = (x) => x.values.map((v, j) => [v, ...x.branches.flatMap((b) => [b.re[j], im.of(b.im[j])])]);
      const head = [`${l.param}_${described(l.param)?.unit ?? ""}`.replace(/[^\w]+$/, ""), ...l.branches.flatMap((_, i) => [`re_${i + 1}_per_s`, `${im.head}_${i + 1}`])];
      const crossings = (x, who) => x.crossings.map((c) => [`# ${who}: a pair crosses ${c.into_rhp ? "into" : "out of"} the right half-plane at ${l.param} = ${c.value}, ${fc.head} = ${fc.of(c.w_rad_s)}`]);
      const same = ghost?.locus.param === l.param ? ghost.locus : null;
      return [...crossings(l, "B"), ...(same ? crossings(same, "A") : []), ...withPinned(head, rows(l), same && rows(same))];
    },
  };
}

/** One line describing the locus, for readers who cannot see the plot. */
export function describeLocus(a, freqUnit) {
  const l = a.locus, f = units(freqUnit);
  const span = `${paramText(l.param, l.values[0])} to ${paramText(l.param, l.values.at(-1))}`;
  const cross = l.crossings.length === 0
    ? "no pole pair crosses the imaginary axis"
    : l.crossings.map((c) => `a pair crosses ${c.into_rhp ? "into" : "out of"} the right half-plane at ${paramText(l.param, c.value)} (${f.freqText(c.w_rad_s)})`).join("; ");
  const now = a.running ? `${a.rhp_poles} poles are in the right half-plane: the engine runs` : "every pole is in the left half-plane: the engine stalls";
  return `Root locus over ${span}: ${cross}. At ${paramText(l.param, l.operating.value)}, ${now}.`;
}
