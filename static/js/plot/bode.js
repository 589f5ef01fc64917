// The Bode plot of the open loop L(jω): magnitude and phase on one frequency axis (in the unit
// chosen), every crossover marked with its margin, labels kept clear of the marks, the phase on
// 45° ticks, a hover that snaps to a crossover and names it, zoom and pan in frequency, the
// pinned configuration A as a ghost, and the design's margin requirements as bands whose edges
// drag (bands.js): the gain margin as the band |L| must be in at the phase crossover, the phase
// margin as the band ∠L must be in at the gain crossover.

import uPlot from "../../vendor/uplot/uPlot.esm.js";
import { freqColumn, units, withPinned } from "../units.js";
import { drawBands, edgeCursor, grabEdge, holdTouchOnEdges } from "./bands.js";
import {
  axis, followSize, fmt, fontPx, hide, hline, line, nearestIndex, noteClashes, palette, placeLabel, show, sizeOf, vline,
  dpr as dprOf,
} from "./kit.js";

/** Pixels within which the hover snaps to a crossover. */
const SNAP_PX = 10;

/**
 * @param {object} o tooltip, freqUnit(), onHover(w), bands(ref) (the requirement bands,
 *   bands.js: {mag, phase}, the phase margin measured from `ref` degrees), bandsDone()
 */
export function createBode(magEl, phaseEl, o) {
  const p = palette();
  /** −180° (+ a turn) nearest the phase at the first gain crossover: what a phase margin adds to. */
  const phaseRef = () => {
    const c = a?.margins.gain_crossovers[0];
    if (!c) return -180;
    const i = nearestIndex(a.bode.w_rad_s, c.w_rad_s);
    return -180 + 360 * Math.round((a.bode.phase_deg[i] + 180) / 360);
  };
  const bands = () => o.bands?.(phaseRef()) ?? { mag: [], phase: [] };
  let a = null, ghost = null;
  let linked = null; // a frequency (rad/s) hovered on the Nyquist plot
  let xs = [1, 10]; // the frequency axis, in the unit shown
  let xView = null; // the user's own frequency range, until a double click
  let held = null; // y ranges held during a slider drag: [mag, phase]
  const f = () => units(o.freqUnit());
  const sync = uPlot.sync("bode");
  const rangeY = (which) => (u, lo, hi) => {
    if (held) return held[which];
    const pad = (hi - lo) * 0.06 || 1;
    return [lo - pad, hi + pad];
  };
  const phaseSplits = (u, ax, min, max) => {
    const step = max - min > 540 ? 90 : 45;
    const out = [];
    for (let v = Math.ceil(min / step) * step; v <= max; v += step) out.push(v);
    phaseEl.dataset.ticks = out.join(","); // for readers of the page's state
    return out;
  };
  const common = (el, yLabel, draw, which, extraY = {}) => ({
    ...sizeOf(el),
    legend: { show: false },
    cursor: { sync: { key: sync.key }, drag: { x: false, y: false }, points: { show: false } },
    scales: {
      x: { time: false, distr: 3, range: (u, lo, hi) => xView ?? [lo, hi] },
      y: { auto: true, range: rangeY(which) },
    },
    axes: [axis(p, which === 1 ? `${f().symbol}  [${f().unit}]` : ""), axis(p, yLabel, { size: 60, ...extraY })],
    series: [{}, line(p.ghost, { width: 1.5, dash: [6, 4] }), line(p.series[0])],
    hooks: {
      draw: [draw],
      setCursor: [hover],
      // The frequency range shown, on the element, for readers of the page's state.
      setScale: [(u, key) => { if (key === "x") el.dataset.range = `${Number(u.scales.x.min.toPrecision(6))},${Number(u.scales.x.max.toPrecision(6))}`; }],
    },
  });
  const marks = { mag: [], phase: [] }; // pixel boxes of the marks drawn, for the labels to avoid
  

  function drawLinked(u) {
    if (linked != null && linked > 0) vline(u, f().freq(linked), p.series[4], [2 * dprOf(), 2 * dprOf()]);
  }

  /** Places to try for a label beside a mark at (x, y): right and left, then further up and down. */
  const around = (x, y) => {
    const g = 8 * dprOf(), h = fontPx() * 1.5 * devicePixelRatio;
    return [0, -1, 1, -2, 2, -3].flatMap((k) => [[x + g, y + k * h, "left"], [x - g, y + k * h, "right"]]);
  };

  /** The labels `[text, spots]` placed clear of the marks in `list`; the clashes noted. */
  function labels(u, list, items) {
    let clashes = 0;
    for (const [s, spots] of items) if (!placeLabel(u, s, spots, { avoid: list, color: p.ink, bg: p.panel })) clashes += 1;
    noteClashes(u, clashes);
  }

  function drawMag(u) {
    if (!a) return;
    const ctx = u.ctx, d = dprOf(), list = (marks.mag = []);
    drawLinked(u);
    drawBands(u, bands().mag, p.series[4], p.ink, p.panel);
    hline(u, 0, p.ink, [6 * d, 4 * d]);
    const pcs = a.margins.phase_crossovers.filter((c) => c.w_rad_s > 0);
    for (const c of pcs) {
      const x = u.valToPos(f().freq(c.w_rad_s), "x", true);
      vline(u, f().freq(c.w_rad_s), c.stabilizing ? p.stall : p.muted, [3 * d, 3 * d]);
      const y0 = u.valToPos(0, "y", true), y1 = u.valToPos(-c.gain_margin_db, "y", true);
      ctx.strokeStyle = p.series[1]; ctx.lineWidth = 3 * d;
      ctx.beginPath(); ctx.moveTo(x, y0); ctx.lineTo(x, y1); ctx.stroke();
      list.push({ x0: x - 3 * d, y0: Math.min(y0, y1), x1: x + 3 * d, y1: Math.max(y0, y1) });
    }
    for (const c of a.margins.gain_crossovers) {
      const x = u.valToPos(f().freq(c.w_rad_s), "x", true), y = u.valToPos(0, "y", true);
      ctx.fillStyle = p.series[2];
      ctx.beginPath(); ctx.arc(x, y, 5 * d, 0, 2 * Math.PI); ctx.fill();
      list.push({ x0: x - 7 * d, y0: y - 7 * d, x1: x + 7 * d, y1: y + 7 * d });
    }
    labels(u, list, pcs.map((c) => {
      const x = u.valToPos(f().freq(c.w_rad_s), "x", true);
      const y0 = u.valToPos(0, "y", true), y1 = u.valToPos(-c.gain_margin_db, "y", true);
      return [`GM ${c.gain_margin_db.toFixed(2)} dB`, around(x, (y0 + y1) / 2)];
    }));
  }

  function drawPhase(u) {
    if (!a) return;
    const ctx = u.ctx, d = dprOf(), list = (marks.phase = []);
    drawLinked(u);
    drawBands(u, bands().phase, p.series[4], p.ink, p.panel);
    const [lo, hi] = [u.scales.y.min, u.scales.y.max];
    for (let kk = Math.ceil((lo + 180) / 360); kk <= Math.floor((hi + 180) / 360); kk++) {
      hline(u, -180 + 360 * kk, p.ink, [6 * d, 4 * d]);
    }
    const w = a.bode.w_rad_s;
    for (const c of a.margins.phase_crossovers) {
      if (c.w_rad_s <= 0) continue;
      const i = nearestIndex(w, c.w_rad_s);
      const x = u.valToPos(f().freq(c.w_rad_s), "x", true), y = u.valToPos(a.bode.phase_deg[i], "y", true);
      ctx.fillStyle = p.series[1];
      ctx.beginPath(); ctx.arc(x, y, 5 * d, 0, 2 * Math.PI); ctx.fill();
      list.push({ x0: x - 7 * d, y0: y - 7 * d, x1: x + 7 * d, y1: y + 7 * d });
    }
    const bars = a.margins.gain_crossovers.map((c) => {
      vline(u, f().freq(c.w_rad_s), p.muted, [3 * d, 3 * d]);
      const i = nearestIndex(w, c.w_rad_s);
      const ref = -180 + 360 * Math.round((a.bode.phase_deg[i] + 180) / 360);
      const x = u.valToPos(f().freq(c.w_rad_s), "x", true);
      const y0 = u.valToPos(ref, "y", true), y1 = u.valToPos(ref + c.phase_margin_deg, "y", true);
      ctx.strokeStyle = p.series[2]; ctx.lineWidth = 3 * d;
      ctx.beginPath(); ctx.moveTo(x, y0); ctx.lineTo(x, y1); ctx.stroke();
      list.push({ x0: x - 3 * d, y0: Math.min(y0, y1), x1: x + 3 * d, y1: Math.max(y0, y1) });
      return [c, x, (y0 + y1) / 2];
    });
    labels(u, list, bars.map(([c, x, ym]) => [`PM ${c.phase_margin_deg.toFixed(2)}°`, around(x, ym)]));
  }

  /** The crossover within SNAP_PX of pixel `left`, if any: {kind, c, i}. */
  function snap(u, left) {
    if (!a) return null;
    let best = null;
    const consider = (kind, c) => {
      const px = u.valToPos(f().freq(c.w_rad_s), "x");
      const dist = Math.abs(px - left);
      if (dist <= SNAP_PX && (!best || dist < best.dist)) best = { kind, c, dist, i: nearestIndex(a.bode.w_rad_s, c.w_rad_s) };
    };
    for (const c of a.margins.phase_crossovers) if (c.w_rad_s > 0) consider("phase", c);
    for (const c of a.margins.gain_crossovers) consider("gain", c);
    return best;
  }

  function hover(u) {
    let i = u.cursor.idx;
    if (!a || i == null || u.cursor.left < 0) {
      o.onHover(null);
      return hide(o.tooltip);
    }
    const s = snap(u, u.cursor.left);
    const lines = [];
    if (s) {
      i = s.i;
      lines.push(s.kind === "phase"
        ? `phase crossover (∠L = −180°): gain margin ${s.c.gain_margin_db.toFixed(2)} dB — ${s.c.stabilizing ? "scaling the loop gain past it stalls the engine" : "the engine keeps running past it"}`
        : `gain crossover (|L| = 0 dB): phase margin ${s.c.phase_margin_deg.toFixed(2)}°`);
    }
    const w = a.bode.w_rad_s[i];
    o.onHover(w);
    const r = u.over.getBoundingClientRect();
    lines.push(`${f().symbol} = ${f().freqText(w)}`, `|L| = ${a.bode.mag_db[i].toFixed(2)} dB`, `∠L = ${a.bode.phase_deg[i].toFixed(1)}°`);
    show(o.tooltip, { clientX: r.left + u.valToPos(f().freq(w), "x"), clientY: r.top + u.cursor.top }, lines.join("\n"));
  }

  const empty = [[1, 10], [null, null], [0, 0]];
  const mag = new uPlot(common(magEl, "|L|  [dB]", drawMag, 0), empty, magEl);
  const phase = new uPlot(common(phaseEl, "∠L  [deg]", drawPhase, 1, { splits: phaseSplits }), empty, phaseEl);

  // Zoom with the wheel and pan by dragging, in log frequency, on either plot; a double click resets.
  for (const [u, el, which] of [[mag, magEl, "mag"], [phase, phaseEl, "phase"]]) {
    let down = null;
    let grabbed = null; // a requirement's edge being dragged
    const setX = (lo, hi) => {
      xView = [lo, hi];
      for (const v of [mag, phase]) v.setScale("x", { min: lo, max: hi });
    };
    u.over.addEventListener("wheel", (e) => {
      e.preventDefault();
      const r = u.over.getBoundingClientRect();
      const c = Math.log(u.posToVal(e.clientX - r.left, "x"));
      const k = Math.exp(Math.sign(e.deltaY) * 0.15);
      const [lo, hi] = [Math.log(u.scales.x.min), Math.log(u.scales.x.max)];
      setX(Math.exp(c + (lo - c) * k), Math.exp(c + (hi - c) * k));
    }, { passive: false });
    u.over.addEventListener("pointerdown", (e) => {
      u.over.setPointerCapture(e.pointerId);
      grabbed = grabEdge(u, e, bands()[which], o.bandsDone);
      if (!grabbed) down = { x: e.clientX, lo: Math.log(u.scales.x.min), hi: Math.log(u.scales.x.max) };
    });
    u.over.addEventListener("pointermove", (e) => {
      if (grabbed) return grabbed.move(e);
      u.over.style.cursor = edgeCursor(u, e, bands()[which]);
      if (!down || Math.abs(e.clientX - down.x) < 4) return;
      const shift = ((e.clientX - down.x) / u.over.clientWidth) * (down.hi - down.lo);
      setX(Math.exp(down.lo - shift), Math.exp(down.hi - shift));
    });
    const release = () => {
      grabbed?.end();
      grabbed = null;
      down = null;
    };
    u.over.addEventListener("pointerup", release);
    u.over.addEventListener("pointercancel", release);
    holdTouchOnEdges(u, () => bands()[which]);
    u.over.addEventListener("dblclick", () => {
      xView = null;
      for (const v of [mag, phase]) v.setScale("x", { min: xs[0], max: xs.at(-1) });
    });
    u.over.addEventListener("mouseleave", () => {
      hide(o.tooltip);
      o.onHover(null);
    });
    followSize(el, u);
  }

  function setData() {
    const fr = f();
    xs = a.bode.w_rad_s.map(fr.freq);
    const gw = ghost ? ghost.bode.w_rad_s.map(fr.freq) : null;
    // The ghost on A's own grid, sampled onto B's (both log-spaced over similar bands).
    const at = (vals) => xs.map((x) => {
      if (!gw || x < gw[0] || x > gw.at(-1)) return null;
      return vals[nearestIndex(gw, x)];
    });
    mag.axes[0].label = "";
    phase.axes[0].label = `${fr.symbol}  [${fr.unit}]`;
    mag.setData([xs, at(ghost?.bode.mag_db ?? []), a.bode.mag_db]);
    phase.setData([xs, at(ghost?.bode.phase_deg ?? []), a.bode.phase_deg]);
  }

  return {
    update(analysis, pinned = null) {
      a = analysis;
      ghost = pinned;
      setData();
    },
    redraw() {
      if (a) setData();
    },
    /** Holds the y ranges while a slider is dragged; `release` lets them follow the data again. */
    hold() {
      if (!held) held = [[mag.scales.y.min, mag.scales.y.max], [phase.scales.y.min, phase.scales.y.max]];
    },
    release() {
      held = null;
      if (a) setData();
    },
    uplots: () => [mag, phase],
    /** |L| and ∠L against the frequency in the page's unit, A's rows too when one is pinned, the
     * crossovers with their margins as comment lines above. */
    csv: () => {
      if (!a) return null;
      const fc = freqColumn(f());
      const rows = (x) => x.bode.w_rad_s.map((w, i) => [fc.of(w), x.bode.mag_db[i], x.bode.phase_deg[i]]);
      const crossovers = (x, who) => [
        ...x.margins.gain_crossovers.map((c) => [`# ${who}: |L| = 0 dB at ${fc.head} = ${fc.of(c.w_rad_s)}, phase margin ${c.phase_margin_deg} deg`]),
        ...x.margins.phase_crossovers.map((c) => [`# ${who}: phase −180° at ${fc.head} = ${fc.of(c.w_rad_s)}, gain margin ${c.gain_margin_db} dB`]),
      ];
      return [...crossovers(a, "B"), ...(ghost ? crossovers(ghost, "A") : []), ...withPinned([fc.head, "mag_db", "phase_deg"], rows(a), ghost && rows(ghost))];
    },
    /** Marks a frequency (rad/s) hovered elsewhere (null clears it). */
    highlight(w) {
      if (w === linked) return;
      linked = w;
      mag.redraw(false, false);
      phase.redraw(false, false);
    },
    u: mag,
  };
}

/** One line describing the Bode plot, for readers who cannot see it. */
export function describeBode(a, freqUnit) {
  const f = units(freqUnit), m = a.margins;
  const pcs = m.phase_crossovers.filter((c) => c.w_rad_s > 0).map((c) => `the phase crosses −180° at ${f.freqText(c.w_rad_s)} (gain margin ${c.gain_margin_db.toFixed(2)} dB)`);
  const gcs = m.gain_crossovers.map((c) => `the gain crosses 0 dB at ${f.freqText(c.w_rad_s)} (phase margin ${c.phase_margin_deg.toFixed(2)}°)`);
  const all = [...pcs, ...gcs];
  return `Bode plot of the open loop: ${all.length ? all.join("; ") : "no crossover"}.${m.gain_margin_db == null ? "" : ` Headline margins ${m.gain_margin_db.toFixed(2)} dB and ${m.phase_margin_deg == null ? "no phase margin" : `${m.phase_margin_deg.toFixed(2)}°`}.`}`;
}

export { fmt };
