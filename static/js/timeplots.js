// The nonlinear plots: x(t) and y(t) of a simulated start-up, the PV loop of its last cycle, and
// limit-cycle power against load with the maximum-power point.

import uPlot from "../vendor/uplot/uPlot.esm.js";
import {
  axis, clip, fitBox, followSize, hide, hline, line, nearest, noteClashes, palette, placeLabel, pos, show, sizeOf, text,
  textBlock, vline, xyPlot, dpr as dprOf,
} from "./plot/kit.js";
import { described, num, paramText, shown, shownUnit, units } from "./units.js";

/** Whether a run ended with the motion dying out: nothing cycles. */
export const stalled = (sim) => ["decaying", "stopped"].includes(sim.outcome);

/** Displacer and piston against time, in mm, with the stops drawn; with a stroke controller its
 * estimate of the piston's stroke and the set point; the T_h steps as vertical lines. */
export function createTraces(el, tooltip) {
  const p = palette();
  let r = null;
  const opts = {
    ...sizeOf(el),
    legend: { show: false },
    cursor: { drag: { x: true, y: false }, points: { show: false } },
    scales: { x: { time: false }, y: { auto: true } },
    axes: [axis(p, "t  [s]"), axis(p, "position  [mm]", { size: 60 })],
    series: [{}, line(p.series[0], { width: 1.5 }), line(p.series[1], { width: 1.5 }), line(p.series[3], { width: 2 })],
    hooks: {
      draw: [(u) => {
        if (!r) return;
        const dpr = dprOf(), c = r.simulation.config;
        for (const s of [c.x_stop_m, -c.x_stop_m]) hline(u, s * 1e3, p.series[0], [3 * dpr, 4 * dpr]);
        for (const s of [c.y_stop_m, -c.y_stop_m]) hline(u, s * 1e3, p.series[1], [8 * dpr, 4 * dpr]);
        if (c.controller) hline(u, c.controller.y_amplitude_set_m * 1e3, p.series[3], [1.5 * dpr, 3 * dpr]);
        for (const st of c.t_h_steps ?? []) vline(u, st.at_s, p.stall, [6 * dpr, 3 * dpr]);
        const st = r.simulation.startup;
        if (st) {
          vline(u, st.window_s[0], p.muted, [2 * dpr, 3 * dpr]);
          vline(u, st.window_s[1], p.muted, [2 * dpr, 3 * dpr]);
        }
      }],
      setCursor: [(u) => {
        const i = u.cursor.idx;
        if (!r || i == null || u.cursor.left < 0) return hide(tooltip);
        const s = r.simulation, rect = u.over.getBoundingClientRect();
        show(tooltip, { clientX: rect.left + u.cursor.left, clientY: rect.top + u.cursor.top },
          `t = ${s.t_s[i].toFixed(4)} s\nx = ${(s.x_m[i] * 1e3).toFixed(3)} mm\ny = ${(s.y_m[i] * 1e3).toFixed(3)} mm\nP = ${(s.p_pa[i] / 1e3).toFixed(2)} kPa${s.stroke_m ? `\nstroke (controller's estimate) ${(s.stroke_m[i] * 1e3).toFixed(3)} mm` : ""}`);
      }],
    },
  };
  const u = new uPlot(opts, [[0, 1], [0, 0], [0, 0], [null, null]], el);
  u.over.addEventListener("mouseleave", () => hide(tooltip));
  u.over.addEventListener("dblclick", () => r && u.setScale("x", { min: r.simulation.t_s[0], max: r.simulation.t_s.at(-1) }));
  followSize(el, u);
  return {
    update(res) {
      r = res;
      el.dataset.ready = "true";
      const s = r.simulation;
      u.setData([s.t_s, s.x_m.map((v) => v * 1e3), s.y_m.map((v) => v * 1e3), s.stroke_m ? s.stroke_m.map((v) => v * 1e3) : s.t_s.map(() => null)]);
    },
    uplots: () => [u],
    csv: () => {
      if (!r) return null;
      const s = r.simulation;
      const held = s.stroke_m ? ["stroke_estimate_m", "actuator"] : [];
      return [["t_s", "x_m", "y_m", "p_pa", "load_power_w", ...held],
        ...s.t_s.map((t, i) => [t, s.x_m[i], s.y_m[i], s.p_pa[i], s.load_power_w[i], ...(s.stroke_m ? [s.stroke_m[i], s.actuator[i]] : [])])];
    },
  };
}

/** The stroke controller's actuator against time: the load field it moves, in the unit the page
 * shows that field in, with the T_h steps. */
export function createActuator(el, tooltip) {
  const p = palette();
  let r = null;
  const name = () => r?.simulation.config.controller?.acts_on ?? "";
  const opts = {
    ...sizeOf(el),
    legend: { show: false },
    cursor: { drag: { x: true, y: false }, points: { show: false } },
    scales: { x: { time: false }, y: { auto: true } },
    axes: [axis(p, "t  [s]"), axis(p, "actuator", { size: 60 })],
    series: [{}, line(p.series[3], { width: 1.5 })],
    hooks: {
      draw: [(u) => {
        if (!r) return;
        const dpr = dprOf(), c = r.simulation.config;
        for (const st of c.t_h_steps ?? []) vline(u, st.at_s, p.stall, [6 * dpr, 3 * dpr]);
        hline(u, shown(name(), c.controller.reference), p.muted, [2 * dpr, 3 * dpr]);
      }],
      setCursor: [(u) => {
        const i = u.cursor.idx;
        if (!r || i == null || u.cursor.left < 0) return hide(tooltip);
        const s = r.simulation, rect = u.over.getBoundingClientRect();
        show(tooltip, { clientX: rect.left + u.cursor.left, clientY: rect.top + u.cursor.top }, `t = ${s.t_s[i].toFixed(3)} s\n${paramText(name(), s.actuator[i])}`);
      }],
    },
  };
  const u = new uPlot(opts, [[0, 1], [null, null]], el);
  u.over.addEventListener("mouseleave", () => hide(tooltip));
  followSize(el, u);
  return {
    update(res) {
      r = res.simulation.actuator ? res : null;
      el.dataset.ready = "true";
      if (!r) return;
      const label = `${described(name())?.symbol ?? name()}  [${shownUnit(name()) || "–"}]`;
      if (u.axes[1].label !== label) {
        u.axes[1].label = label;
        u.redraw(false, true);
      }
      u.setData([r.simulation.t_s, r.simulation.actuator.map((v) => shown(name(), v))]);
    },
    uplots: () => [u],
    csv: () => r && [["t_s", name()], ...r.simulation.t_s.map((t, i) => [t, r.simulation.actuator[i]])],
  };
}

/** The PV diagram of the last cycle: total gas volume against pressure; its area is ∮P dV. */
export function createPV(el, tooltip) {
  const p = palette();
  let c = null;
  let why = "no full cycle yet: run longer";
  const plot = xyPlot(el, p, {
    xLabel: "gas volume  [cm³]",
    yLabel: "pressure  [kPa]",
    series: [line(p.series[2])],
    box: (u) => {
      if (!c) return [0, 1, 0, 1];
      const v = c.pv_volume_m3.map((x) => x * 1e6), q = c.pv_pressure_pa.map((x) => x / 1e3);
      return fitBox([Math.min(...v), Math.max(...v), Math.min(...q), Math.max(...q)], u.bbox.width || 300, u.bbox.height || 200, false);
    },
    draw: (u) => {
      const dpr = dprOf();
      if (!c) {
        text(u.ctx, why, u.bbox.left + 8 * dpr, u.bbox.top + 14 * dpr, p.muted, "left", p.panel);
        return;
      }
      clip(u, (ctx) => {
        // Fill the loop: its area is the indicated work.
        ctx.globalAlpha = 0.18;
        ctx.fillStyle = p.series[2];
        ctx.beginPath();
        c.pv_volume_m3.forEach((v, i) => {
          const [x, y] = pos(u, v * 1e6, c.pv_pressure_pa[i] / 1e3);
          if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
        });
        ctx.closePath();
        ctx.fill();
        ctx.globalAlpha = 1;
      });
      // Top right: a PV loop runs from high pressure at small volume to low at large, so the
      // corner above it is empty.
      text(u.ctx, `area ∮P dV = ${(c.indicated_work_j * 1e3).toFixed(2)} mJ per cycle`, u.bbox.left + u.bbox.width - 8 * dpr, u.bbox.top + 14 * dpr, p.ink, "right", p.panel);
    },
    onMove: (u, e) => {
      if (!c) return;
      const v = c.pv_volume_m3.map((x) => x * 1e6), q = c.pv_pressure_pa.map((x) => x / 1e3);
      const hit = nearest(u, e, [[v, q]]);
      if (!hit) return hide(tooltip);
      show(tooltip, e, `V = ${v[hit.i].toFixed(3)} cm³\nP = ${q[hit.i].toFixed(2)} kPa`);
    },
    onLeave: () => hide(tooltip),
  });
  return {
    update(res) {
      // A stalled run's last "cycle" is noise-sized: it is not drawn as if it were a loop.
      const dead = stalled(res.simulation);
      c = dead ? null : res.simulation.cycle;
      why = dead ? "the engine stalls: the motion dies out, so there is no cycle to draw" : "no full cycle yet: run longer";
      el.dataset.ready = "true";
      if (c) delete el.dataset.message;
      else el.dataset.message = why;
      plot.setData(c ? [null, [c.pv_volume_m3.map((x) => x * 1e6), c.pv_pressure_pa.map((x) => x / 1e3)]] : [null, [[], []]]);
    },
    uplots: () => [plot.u],
    csv: () => c && [["volume_m3", "pressure_pa"], ...c.pv_volume_m3.map((v, i) => [v, c.pv_pressure_pa[i]])],
  };
}

/** Power into the load (and indicated power) against the load's main field (log-spaced sweeps
 * on a log axis); the best point, the linear model's stall edge and the configured value marked. */
export function createLoadCurve(el, tooltip, onPick, freqUnit) {
  const p = palette();
  let s = null;
  let current = null; // the configured value of the swept field
  let u = null;
  let shape = null; // the axis the plot was made with: "log|label"
  const name = () => s?.field ?? "load.b_load";
  const say = (v) => paramText(name(), v);
  const axisLabel = () => `${described(name())?.symbol ?? name()}  [${shownUnit(name()) || "–"}]`;
  function build() {
    const log = Boolean(s?.log_spaced);
    shape = `${log}|${axisLabel()}`;
    const opts = {
      ...sizeOf(el),
      legend: { show: false },
      cursor: { drag: { x: false, y: false }, points: { show: true } },
      scales: { x: { time: false, ...(log ? { distr: 3 } : {}) }, y: { auto: true, range: (_, lo, hi) => [0, Math.max(hi * 1.1, 1e-6)] } },
      axes: [axis(p, axisLabel()), axis(p, "power  [W]", { size: 60 })],
      series: [{}, line(p.series[0], { width: 2.5, points: { show: true, size: 6 } }), line(p.series[3], { width: 1.5, dash: [6, 4] })],
      hooks: {
        draw: [(u) => {
          const dpr = dprOf();
          if (!s) {
            textBlock(u, "Press Sweep load: each point is a limit cycle at that load.", u.bbox.left + 8 * dpr, u.bbox.top + 14 * dpr, p.muted, p.panel);
            return;
          }
          // The labels keep clear of both curves, the best point and each other.
          const curves = [1, 2].map((k) => s.points.map((q, i) => pos(u, shown(name(), q.value), u.data[k][i])));
          const avoid = [];
          let clashes = 0;
          if (s.best) {
            const [x, y] = pos(u, shown(name(), s.best.value), s.best.load_power_w);
            clip(u, (ctx) => {
              ctx.fillStyle = p.run; ctx.strokeStyle = p.ink; ctx.lineWidth = 1.5 * dpr;
              ctx.beginPath(); ctx.arc(x, y, 7 * dpr, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
            });
            avoid.push({ x0: x - 9 * dpr, y0: y - 9 * dpr, x1: x + 9 * dpr, y1: y + 9 * dpr });
            const g = 12 * dpr, spots = [2, 4, 6, -2, -4].flatMap((k) => [[x + g, y + k * 13 * dpr, "left"], [x - g, y + k * 13 * dpr, "right"]]);
            if (!placeLabel(u, `max ${s.best.load_power_w.toFixed(3)} W at ${say(s.best.value)}`, spots, { avoid, curves, color: p.ink, bg: p.panel })) clashes += 1;
          }
          const edge = s.linear.critical;
          if (edge != null) {
            vline(u, shown(name(), edge), p.stall, [4 * dpr, 4 * dpr]);
            const [x] = pos(u, shown(name(), edge), 0);
            const spots = [1, 2, 3, 4, 5, 6].flatMap((k) => [[x - 6 * dpr, u.bbox.top + k * 18 * dpr, "right"], [x + 6 * dpr, u.bbox.top + k * 18 * dpr, "left"]]);
            if (!placeLabel(u, `linear model: stalls ${s.linear.runs_above ? "below" : "above"} ${num(shown(name(), edge), 3)}`, spots, { avoid, curves, color: p.stall, bg: p.panel })) clashes += 1;
          }
          noteClashes(u, clashes);
          if (current != null) vline(u, shown(name(), current), p.muted, [2 * dpr, 3 * dpr]);
        }],
        setCursor: [(u) => {
          const i = u.cursor.idx;
          if (!s || i == null || u.cursor.left < 0) return hide(tooltip);
          const pt = s.points[i], rect = u.over.getBoundingClientRect();
          show(tooltip, { clientX: rect.left + u.cursor.left, clientY: rect.top + u.cursor.top },
            `${say(pt.value)} (${pt.outcome.replace("_", " ")})\nload ${pt.load_power_w.toFixed(4)} W, indicated ${pt.indicated_power_w.toFixed(4)} W\ny amplitude ${(pt.y_amplitude_m * 1e3).toFixed(2)} mm, ${units(freqUnit()).hzText(pt.frequency_hz)}\n(click to use this load)`);
        }],
      },
    };
    u?.destroy();
    u = new uPlot(opts, s ? data() : [[1, 2], [null, null], [null, null]], el);
    for (const ax of u.axes) ax.show = Boolean(s);
    el.dataset.axes = s ? "shown" : "hidden";
    u.redraw(false, true);
    u.over.addEventListener("mouseleave", () => hide(tooltip));
    u.over.addEventListener("click", () => {
      const i = u.cursor.idx;
      if (s && i != null) onPick(s.points[i].value);
    });
    followSize(el, u);
  }
  const data = () => [s.points.map((q) => shown(name(), q.value)), s.points.map((q) => q.load_power_w), s.points.map((q) => q.indicated_power_w)];
  // No axes before the first sweep: ticks over no data would mean nothing.
  build();
  return {
    update(sweep) {
      s = sweep;
      el.dataset.ready = "true";
      if (shape !== `${Boolean(s.log_spaced)}|${axisLabel()}` || el.dataset.axes === "hidden") build();
      else u.setData(data());
    },
    mark(v) {
      current = v;
      u.redraw(false, false);
    },
    uplots: () => [u],
    csv: () => s && [[s.field, "outcome", "load_power_w", "indicated_power_w", "x_amplitude_m", "y_amplitude_m", "frequency_hz"],
      ...s.points.map((q) => [q.value, q.outcome, q.load_power_w, q.indicated_power_w, q.x_amplitude_m, q.y_amplitude_m, q.frequency_hz])],
  };
}
