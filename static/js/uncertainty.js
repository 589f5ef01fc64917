// Design under uncertainty (issue 14): the tornado chart of the sensitivities of one figure, the
// Monte Carlo "will it start?" (tolerances per parameter, the probability of running with its 95 %
// interval, the onset histogram; the pole cloud is drawn on the root locus), and the harmonic
// balance's prediction beside the simulated cycle. Each takes the state and the core's answers and
// draws; which figures, limits and defaults exist comes from the core's meta.

import uPlot from "../vendor/uplot/uPlot.esm.js";
import { describeError } from "./api.js";
import { META, PARAM_NAMES } from "./boot.js";
import { numberField } from "./dom.js";
import { axis, followSize, hide, palette, show, sizeOf, text, vline, dpr as dprOf } from "./plot/kit.js";
import { described, num, paramText, shown, shownUnit, units } from "./units.js";

const $ = (id) => document.getElementById(id);
const FIGURES = Object.fromEntries(META.sensitivity_figures.map((c) => [c.id, c]));
/** +0.207, −0.549, 0. */
const signed = (v) => (v === 0 ? "0" : `${v > 0 ? "+" : "−"}${num(Math.abs(v), 3)}`);
const pct = (x) => `${x >= 0 ? "+" : "−"}${Math.abs(100 * x).toFixed(2)} %`;

/** The ranked sensitivities of `figure` in a sensitivity answer: [{param, value}], largest first. */
export function ranked(s, figure) {
  const values = figure === "growth" ? s.growth_per_log_param : s.elasticities[figure];
  if (!values) return null;
  // With a load its fields rank beside the parameters (`load.<field>`).
  const load = s.load ? (figure === "growth" ? s.load.growth_per_log_field : s.load[figure]) : null;
  return Object.entries({ ...values, ...(load ?? {}) })
    .map(([param, value]) => ({ param, value }))
    .sort((a, b) => Math.abs(b.value) - Math.abs(a.value) || a.param.localeCompare(b.param));
}

/** Why `figure` has no sensitivities, from the answer. */
const why = (s, figure) => s.undefined[figure === "growth" ? "growth_rate_per_s" : figure] ?? "not defined here";

/**
 * The tornado chart: one bar per parameter, ranked by size, left for a negative sensitivity and
 * right for a positive one; a click picks that parameter (its locus, its slider).
 * @param {object} state the page state (`state.sensitivity`: the figure)
 * @param {(param: string) => void} onPick
 * @param {{apply(param, value, direction)}} o sets a parameter just past a critical value
 */
export function createTornado(state, onPick, o) {
  let s = null;
  const el = $("tornado");
  function draw() {
    const note = $("tornado-note");
    if (!s) return;
    const figure = state.sensitivity;
    const rows = ranked(s, figure);
    el.replaceChildren();
    el.dataset.figure = figure;
    if (!rows) {
      el.dataset.ranks = "";
      note.textContent = `No sensitivities of the ${FIGURES[figure].label}: ${why(s, figure)}.`;
      return;
    }
    const top = Math.abs(rows[0].value) || 1;
    // An elasticity is per cent of the figure per per cent of the parameter.
    const unit = figure === "growth" ? " 1/s" : " %/%";
    for (const { param, value } of rows) {
      const b = document.createElement("button");
      b.type = "button";
      b.className = "bar";
      b.dataset.param = param;
      b.dataset.value = String(value);
      const label = Object.assign(document.createElement("span"), { className: "sym", textContent: described(param).symbol });
      const track = Object.assign(document.createElement("span"), { className: "track" });
      const fill = Object.assign(document.createElement("span"), { className: `fill ${value < 0 ? "neg" : "pos"}` });
      const w = (50 * Math.abs(value)) / top;
      fill.style.width = `${w}%`;
      fill.style.left = value < 0 ? `${50 - w}%` : "50%";
      track.append(fill);
      const v = Object.assign(document.createElement("span"), { className: "val", textContent: `${signed(value)}${unit}` });
      // Its name is what it shows, and then what the symbol stands for.
      const full = Object.assign(document.createElement("span"), { className: "visually-hidden", textContent: `, ${described(param).label}` });
      b.append(label, track, v, full);
      b.title = `${described(param).label}: ${FIGURES[figure].description}. Click to sweep the root locus over it.`;
      b.addEventListener("click", () => onPick(param));
      el.append(b);
    }
    el.dataset.ranks = rows.map((r) => r.param).join(",");
    const [a, b] = rows;
    note.textContent = figure === "growth"
      ? `One per cent more ${described(a.param).symbol} changes the growth rate by ${num(a.value / 100, 3)} 1/s; then ${described(b.param).symbol} (${num(b.value / 100, 3)} 1/s).`
      : `One per cent more ${described(a.param).symbol} moves the ${FIGURES[figure].label} by ${num(a.value, 3)} %; then ${described(b.param).symbol} (${num(b.value, 3)} %). The ${FIGURES[figure].label} is ${figureText(s, figure)} now.`;
  }
  /** The change of each parameter that starts the engine where it is (or stalls it), smallest
   * first as a per cent of its value, then those that never do in their range; a click applies one
   * (a step beyond the critical value, so that it does start). */
  function drawFlips() {
    const list = $("flips"), title = $("flips-title");
    title.hidden = !s?.flips;
    if (!s?.flips) return list.replaceChildren();
    const t_h = s.params.t_h, running = s.figures.growth_rate_per_s > 0;
    title.textContent = `What ${running ? "stalls" : "starts"} it at ${paramText("t_h", t_h)}, one change at a time`;
    const rel = (f) => (s.params[f.param] ? f.value / s.params[f.param] - 1 : null);
    const found = s.flips.filter((f) => f.value != null && f.value !== s.params[f.param])
      .sort((a, b) => Math.abs(rel(a) ?? Infinity) - Math.abs(rel(b) ?? Infinity));
    const never = s.flips.filter((f) => f.value == null);
    list.replaceChildren(...found.map((f) => {
      const li = document.createElement("li");
      const b = Object.assign(document.createElement("button"), { type: "button", className: "flip" });
      b.dataset.param = f.param;
      b.dataset.value = String(f.value);
      const r = rel(f);
      b.textContent = `${paramText(f.param, f.value)}${r == null ? "" : ` (${r >= 0 ? "+" : "−"}${Math.abs(100 * r).toFixed(1)} %)`}`;
      // It runs above the value when `runs_above`: a stalled engine starts past it on that side.
      const side = f.runs_above === !running ? "above" : "below";
      b.title = `${described(f.param).label}: the engine ${running ? "stalls" : "starts"} ${side} ${paramText(f.param, f.value)}, the others as they are. Click to set it just past that (Undo takes it back).`;
      b.addEventListener("click", () => o.apply(f.param, f.value, Math.sign(f.value - s.params[f.param])));
      li.append(b);
      return li;
    }), ...(never.length ? [Object.assign(document.createElement("li"), {
      className: "never",
      textContent: `Never in its range: ${never.map((f) => described(f.param).symbol).join(", ")}.`,
    })] : []));
  }

  return {
    show(answer) {
      s = answer;
      $("panel-tornado").classList.remove("stale");
      draw();
      drawFlips();
    },
    redraw: draw,
    showError(err) {
      $("panel-tornado").classList.add("stale");
      $("tornado-note").textContent = `${describeError(err)} Showing the last sensitivities computed.`;
    },
    csv: () => {
      if (!s) return null;
      const rows = ranked(s, state.sensitivity) ?? [];
      const head = state.sensitivity === "growth" ? "d_growth_per_s_per_ln_param" : `elasticity_of_${state.sensitivity}`;
      return [["rank", "param", head], ...rows.map((r, i) => [i + 1, r.param, r.value])];
    },
  };
}

function figureText(s, figure) {
  const f = s.figures;
  if (figure === "onset_t_h_k") return f.onset_t_h_k == null ? "undefined" : `${f.onset_t_h_k.toFixed(1)} K`;
  if (figure === "frequency_hz") return `${f.frequency_hz.toFixed(3)} Hz`;
  if (figure === "critical_b_p") return f.critical_b_p == null ? "undefined" : `${f.critical_b_p.toFixed(3)} N·s/m`;
  return `${f.growth_rate_per_s.toFixed(3)} 1/s`;
}

/**
 * The Monte Carlo form (a tolerance per parameter, in per cent, and the sample count) and its
 * answer: the probability of running at the engine's T_h with its 95 % interval.
 * @param {object} state the page state (`state.mc`)
 * @param {() => void} onFormChange the form changed (URL to rewrite, run again)
 */
export function createMonteCarloPanel(state, onFormChange) {
  let r = null;
  let names = PARAM_NAMES; // the parameters, and the load's fields as `load.<field>`
  /** The form for `list`: every parameter and the load's fields. */
  function build(list = PARAM_NAMES) {
    names = list;
    const grid = $("mc-tolerances");
    grid.replaceChildren();
    for (const name of names) {
      const d = described(name);
      const { label, num: field, box } = numberField(`mc-t-${name}`, d.symbol, "%");
      box.min = "0";
      box.step = "any";
      label.title = d.label;
      box.setAttribute("aria-label", `Tolerance of ${d.label}, per cent (one standard deviation)`);
      box.addEventListener("change", () => {
        const v = Number(box.value);
        const t = { ...state.mc.tolerances };
        if (box.value.trim() === "" || v === 0) delete t[name];
        else if (Number.isFinite(v) && v > 0 && v / 100 < META.limits.tolerance_below) t[name] = v / 100;
        else {
          box.setAttribute("aria-invalid", "true");
          $("mc-error").textContent = `tolerances.${name}: a relative standard deviation must be at least 0 and below ${100 * META.limits.tolerance_below} %`;
          $("mc-error").hidden = false;
          $("panel-mc").classList.add("stale");
          return;
        }
        box.removeAttribute("aria-invalid");
        $("mc-error").hidden = true;
        state.mc.tolerances = Object.fromEntries(names.filter((n) => n in t).map((n) => [n, t[n]]));
        onFormChange();
      });
      grid.append(label, field);
    }
    const n = $("mc-samples");
    n.max = String(META.limits.monte_carlo_samples_max);
    n.min = "1";
    n.addEventListener("change", () => {
      const v = Number(n.value);
      if (!Number.isInteger(v) || v < 1 || v > META.limits.monte_carlo_samples_max) {
        n.setAttribute("aria-invalid", "true");
        $("mc-error").textContent = `samples: must be a whole number from 1 to ${META.limits.monte_carlo_samples_max}`;
        $("mc-error").hidden = false;
        $("panel-mc").classList.add("stale");
        return;
      }
      n.removeAttribute("aria-invalid");
      $("mc-error").hidden = true;
      state.mc.samples = v;
      onFormChange();
    });
  }
  function sync() {
    for (const name of names) {
      const box = $(`mc-t-${name}`);
      if (box && document.activeElement !== box) {
        box.value = name in state.mc.tolerances ? num(100 * state.mc.tolerances[name], 6) : "";
        box.removeAttribute("aria-invalid");
      }
    }
    const n = $("mc-samples");
    if (document.activeElement !== n) n.value = String(state.mc.samples);
  }
  function showResult(res, t_h) {
    r = res;
    $("mc-error").hidden = true;
    $("panel-mc").classList.remove("stale");
    const m = res;
    const [lo, hi] = m.p_running_ci95;
    const p = $("mc-probability");
    p.dataset.p = String(m.p_running);
    p.dataset.lo = String(lo);
    p.dataset.hi = String(hi);
    p.textContent = `${(100 * m.p_running).toFixed(2)} %`;
    $("mc-interval").textContent = `run at their T_h (95 % interval ${(100 * lo).toFixed(2)}–${(100 * hi).toFixed(2)} %)`;
    const o = m.onset_t_h_k;
    const fq = m.frequency_hz;
    const f = units(state.freq_unit);
    $("mc-summary").textContent = `${m.running} of ${m.samples} engines drawn run at T_h = ${shown("t_h", t_h).toFixed(1)} ${shownUnit("t_h")} (seed ${m.seed}). `
      + (o ? `Their onset T_h: 90 % between ${o.p05.toFixed(1)} and ${o.p95.toFixed(1)} K (median ${o.p50.toFixed(1)} K). ` : `No sample has an onset in the range searched. `)
      + (fq ? `Those running, at ${f.hzText(fq.p05)} to ${f.hzText(fq.p95)}.` : "")
      + (m.no_onset ? ` ${m.no_onset} samples have no onset in the range searched.` : "");
  }
  return {
    build,
    sync,
    show: showResult,
    showError(err) {
      $("mc-error").textContent = `${describeError(err)} The figures below are the last computed.`;
      $("mc-error").hidden = false;
      $("panel-mc").classList.add("stale");
    },
    get result() {
      return r;
    },
  };
}

/** The onset histogram of a Monte Carlo answer, with the engine's T_h marked. */
export function createHistogram(el, tooltip) {
  const p = palette();
  let m = null, t_h = null;
  const opts = {
    ...sizeOf(el),
    legend: { show: false },
    cursor: { drag: { x: false, y: false }, points: { show: false } },
    scales: { x: { time: false }, y: { auto: true, range: (u, lo, hi) => [0, hi * 1.08 || 1] } },
    axes: [axis(p, "onset T_h  [K]"), axis(p, "engines", { size: 60 })],
    series: [{}, { stroke: p.series[0], fill: `${p.series[0]}88`, width: 1, paths: uPlot.paths.bars({ size: [0.92, Infinity] }), points: { show: false } }],
    hooks: {
      draw: [(u) => {
        if (!m || t_h == null || !m.onset_histogram) return;
        const { min, max } = u.scales.x, dpr = dprOf();
        if (t_h >= min && t_h <= max) return vline(u, t_h, p.run, [6 * dpr, 4 * dpr], 2);
        // Far off the histogram: said at the edge it lies beyond.
        const right = t_h > max;
        const x = right ? u.bbox.left + u.bbox.width - 4 * dpr : u.bbox.left + 4 * dpr;
        text(u.ctx, right ? `T_h = ${t_h.toFixed(0)} K →` : `← T_h = ${t_h.toFixed(0)} K`, x, u.bbox.top + 12 * dpr, p.run, right ? "right" : "left", p.panel);
      }],
      setCursor: [(u) => {
        const i = u.cursor.idx;
        if (!m || i == null || u.cursor.left < 0) return hide(tooltip);
        const h = m.onset_histogram, w = (h.to_k - h.from_k) / h.counts.length, rect = u.over.getBoundingClientRect();
        show(tooltip, { clientX: rect.left + u.cursor.left, clientY: rect.top + u.cursor.top },
          `onset ${(h.from_k + i * w).toFixed(1)}–${(h.from_k + (i + 1) * w).toFixed(1)} K\n${h.counts[i]} engines`);
      }],
    },
  };
  const u = new uPlot(opts, [[0], [0]], el);
  u.over.addEventListener("mouseleave", () => hide(tooltip));
  followSize(el, u);
  const data = () => {
    const h = m?.onset_histogram;
    if (!h) return [[], []];
    const w = (h.to_k - h.from_k) / h.counts.length;
    return [h.counts.map((_, i) => h.from_k + (i + 0.5) * w), h.counts];
  };
  return {
    update(res, th) {
      m = res;
      t_h = th;
      const d = data();
      el.dataset.bins = String(d[0].length);
      el.dataset.samples = String(d[1].reduce((a, b) => a + b, 0));
      u.setData(d);
      const h = res.onset_histogram;
      if (h) {
        // The histogram's span, widened to the engine's T_h when that is near it.
        const pad = Math.max((h.to_k - h.from_k) * 0.05, 0.5);
        const near = th > h.from_k - 0.5 * (h.to_k - h.from_k) && th < h.to_k + 0.5 * (h.to_k - h.from_k);
        u.setScale("x", { min: Math.min(h.from_k, near ? th : h.from_k) - pad, max: Math.max(h.to_k, near ? th : h.to_k) + pad });
      }
    },
    uplots: () => [u],
    csv: () => {
      const h = m?.onset_histogram;
      if (!h) return null;
      const w = (h.to_k - h.from_k) / h.counts.length;
      return [["onset_from_k", "onset_to_k", "engines"], ...h.counts.map((c, i) => [h.from_k + i * w, h.from_k + (i + 1) * w, c])];
    },
  };
}

/** What harmonic balance predicts and what the simulation measured, row by row. */
const HB_ROWS = [
  ["frequency_hz", "Frequency", (h) => h.frequency_hz, (c) => c.frequency_hz, (v, f) => f.hzText(v, 3)],
  ["x_stroke_m", "x stroke", (h) => h.x_amplitude_m, (c) => c.x_amplitude_m, (v) => `${(v * 1e3).toFixed(3)} mm`],
  ["y_stroke_m", "y stroke", (h) => h.y_amplitude_m, (c) => c.y_amplitude_m, (v) => `${(v * 1e3).toFixed(3)} mm`],
  ["pv_work_j", "∮P dV", (h) => h.pv_work_j, (c) => c.indicated_work_j, (v) => `${(v * 1e3).toFixed(3)} mJ`],
  ["load_power_w", "Into the load", (h) => h.load_power_w, (c) => c.load_power_w, (v) => `${v.toFixed(4)} W`],
];

/** The rows of the comparison: [key, label, predicted, simulated, relative difference or null]. */
export function hbRows(hb, sim) {
  const c = sim?.simulation.outcome === "limit_cycle" ? sim.simulation.cycle : null;
  return HB_ROWS.map(([key, label, get, measured, fmt]) => {
    const a = hb.converged ? get(hb) : null, b = c ? measured(c) : null;
    const d = a != null && b != null && b !== 0 ? (a - b) / b : null;
    return { key, label, predicted: a, simulated: b, diff: d, fmt };
  });
}

/** The harmonic balance beside the simulated cycle (in the time-domain panel). */
export function createHarmonicPanel(state) {
  let hb = null, sim = null;
  function draw() {
    const box = $("hb");
    if (!hb) return;
    const f = units(state.freq_unit);
    const table = $("hb-rows");
    table.replaceChildren();
    box.dataset.converged = String(hb.converged);
    const note = $("hb-note");
    if (!hb.converged) {
      $("hb-table").hidden = true;
      note.dataset.state = "none";
      note.textContent = `No limit cycle: ${hb.reason.replace(/^no limit cycle: /, "")}.`.replace(/\.\.$/, ".");
      return;
    }
    $("hb-table").hidden = false;
    const rows = hbRows(hb, sim);
    for (const r of rows) {
      const tr = document.createElement("tr");
      tr.dataset.key = r.key;
      if (r.diff != null) tr.dataset.diff = String(r.diff);
      for (const v of [r.label, r.predicted == null ? "—" : r.fmt(r.predicted, f), r.simulated == null ? "—" : r.fmt(r.simulated, f), r.diff == null ? "—" : pct(r.diff)]) {
        const td = document.createElement("td");
        td.textContent = v;
        tr.append(td);
      }
      table.append(tr);
    }
    const one = hb.first_harmonic;
    note.dataset.state = "ok";
    const simNote = rows[0].simulated == null ? " The simulation has no settled cycle to compare with." : "";
    note.textContent = `Harmonic balance with ${hb.harmonics} harmonic${hb.harmonics === 1 ? "" : "s"}`
      + (one && hb.harmonics > 1 ? `; the first harmonic alone (the describing function drawn on the Nyquist plot) predicts ${f.hzText(one.frequency_hz, 3)}.` : ".")
      + simNote;
  }
  return {
    show(answer) {
      hb = answer;
      draw();
    },
    /** The simulation the prediction is compared with (null: none for the same engine). */
    compareWith(s) {
      sim = s;
      draw();
    },
    redraw: draw,
    showError(err) {
      $("hb-table").hidden = true;
      $("hb-note").dataset.state = "error";
      $("hb-note").textContent = describeError(err);
    },
    get result() {
      return hb;
    },
    csv: () => {
      if (!hb) return null;
      return [["quantity", "harmonic_balance", "simulation", "difference_rel"], ...hbRows(hb, sim).map((r) => [r.key, r.predicted ?? "", r.simulated ?? "", r.diff ?? ""])];
    },
  };
}
