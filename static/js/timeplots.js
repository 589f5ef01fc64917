// The nonlinear plots: x(t) and y(t) of a simulated start-up, the PV loop of its last cycle, and
// limit-cycle power against load with the maximum-power point.

import uPlot from "../vendor/uplot/uPlot.esm.js";
import {
  axis, clip, fitBox, followSize, hide, hline, line, nearest, noteClashes, palette, placeLabel, pos, show, sizeOf, text,
  vline, xyPlot, dpr as dprOf,
} from "./plot/kit.js";
import { units } from "./units.js";

/** Whether a run ended with the motion dying out: nothing cycles. */
export const stalled = (sim) => ["decaying", "stopped"].includes(sim.outcome);

/** Displacer and piston against time, in mm, with the stops drawn. */
export function createTraces(el, tooltip) {
  const p = palette();
  let r = null;
  const opts = {
    ...sizeOf(el),
    legend: { show: false },
    cursor: { drag: { x: true, y: false }, points: { show: false } },
    scales: { x: { time: false }, y: { auto: true } },
    axes: [axis(p, "t  [s]"), axis(p, "position  [mm]", { size: 60 })],
    series: [{}, line(p.series[0], { width: 1.5 }), line(p.series[1], { width: 1.5 })],
    hooks: {
      draw: [(u) => {
        if (!r) return;
        const dpr = dprOf(), c = r.simulation.config;
        for (const s of [c.x_stop_m, -c.x_stop_m]) hline(u, s * 1e3, p.series[0], [3 * dpr, 4 * dpr]);
        for (const s of [c.y_stop_m, -c.y_stop_m]) hline(u, s * 1e3, p.series[1], [8 * dpr, 4 * dpr]);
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
          `t = ${s.t_s[i].toFixed(4)} s\nx = ${(s.x_m[i] * 1e3).toFixed(3)} mm\ny = ${(s.y_m[i] * 1e3).toFixed(3)} mm\nP = ${(s.p_pa[i] / 1e3).toFixed(2)} kPa`);
      }],
    },
  };
  const u = new uPlot(opts, [[0, 1], [0, 0], [0, 0]], el);
  u.over.addEventListener("mouseleave", () => hide(tooltip));
  u.over.addEventListener("dblclick", () => r && u.setScale("x", { min: r.simulation.t_s[0], max: r.simulation.t_s.at(-1) }));
  followSize(el, u);
  return {
    update(res) {
      r = res;
      el.dataset.ready = "true";
      const s = r.simulation;
      u.setData([s.t_s, s.x_m.map((v) => v * 1e3), s.y_m.map((v) => v * 1e3)]);
    },
    uplots: () => [u],
    csv: () => {
      if (!r) return null;
      const s = r.simulation;
      return [["t_s", "x_m", "y_m", "p_pa", "load_power_w"], ...s.t_s.map((t, i) => [t, s.x_m[i], s.y_m[i], s.p_pa[i], s.load_power_w[i]])];
    },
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

/** Power into the load (and indicated power) against load damping; the best load marked. */
export function createLoadCurve(el, tooltip, onPick, freqUnit) {
  const p = palette();
  let s = null;
  let current = null; // the configured b_load
  const opts = {
    ...sizeOf(el),
    legend: { show: false },
    cursor: { drag: { x: false, y: false }, points: { show: true } },
    scales: { x: { time: false }, y: { auto: true, range: (u, lo, hi) => [0, Math.max(hi * 1.1, 1e-6)] } },
    axes: [axis(p, "b_load  [N·s/m]"), axis(p, "power  [W]", { size: 60 })],
    series: [{}, line(p.series[0], { width: 2.5, points: { show: true, size: 6 } }), line(p.series[3], { width: 1.5, dash: [6, 4] })],
    hooks: {
      draw: [(u) => {
        const dpr = dprOf();
        if (!s) {
          text(u.ctx, "press Sweep load: each point is a limit cycle at that load", u.bbox.left + 8 * dpr, u.bbox.top + 14 * dpr, p.muted, "left", p.panel);
          return;
        }
        // The labels keep clear of both curves, the best point and each other.
        const curves = [1, 2].map((k) => s.points.map((q, i) => pos(u, q.b_load, u.data[k][i])));
        const avoid = [];
        let clashes = 0;
        if (s.best) {
          const [x, y] = pos(u, s.best.b_load, s.best.load_power_w);
          clip(u, (ctx) => {
            ctx.fillStyle = p.run; ctx.strokeStyle = p.ink; ctx.lineWidth = 1.5 * dpr;
            ctx.beginPath(); ctx.arc(x, y, 7 * dpr, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
          });
          avoid.push({ x0: x - 9 * dpr, y0: y - 9 * dpr, x1: x + 9 * dpr, y1: y + 9 * dpr });
          const g = 12 * dpr, spots = [2, 4, 6, -2, -4].flatMap((k) => [[x + g, y + k * 13 * dpr, "left"], [x - g, y + k * 13 * dpr, "right"]]);
          if (!placeLabel(u, `max ${s.best.load_power_w.toFixed(3)} W at b_load = ${s.best.b_load.toFixed(2)}`, spots, { avoid, curves, color: p.ink, bg: p.panel })) clashes += 1;
        }
        const max = s.linear.b_load_max;
        if (max != null && max > 0) {
          vline(u, max, p.stall, [4 * dpr, 4 * dpr]);
          const [x] = pos(u, max, 0);
          const spots = [1, 2, 3, 4, 5, 6].flatMap((k) => [[x - 6 * dpr, u.bbox.top + k * 18 * dpr, "right"], [x + 6 * dpr, u.bbox.top + k * 18 * dpr, "left"]]);
          if (!placeLabel(u, `linear model: stalls above ${max.toFixed(2)}`, spots, { avoid, curves, color: p.stall, bg: p.panel })) clashes += 1;
        }
        noteClashes(u, clashes);
        if (current != null) vline(u, current, p.muted, [2 * dpr, 3 * dpr]);
      }],
      setCursor: [(u) => {
        const i = u.cursor.idx;
        if (!s || i == null || u.cursor.left < 0) return hide(tooltip);
        const pt = s.points[i], rect = u.over.getBoundingClientRect();
        show(tooltip, { clientX: rect.left + u.cursor.left, clientY: rect.top + u.cursor.top },
          `b_load = ${pt.b_load.toFixed(3)} N·s/m (${pt.outcome.replace("_", " ")})\nload ${pt.load_power_w.toFixed(4)} W, indicated ${pt.indicated_power_w.toFixed(4)} W\ny amplitude ${(pt.y_amplitude_m * 1e3).toFixed(2)} mm, ${units(freqUnit()).hzText(pt.frequency_hz)}\n(click to use this load)`);
      }],
    },
  };
  const u = new uPlot(opts, [[0, 1], [null, null], [null, null]], el);
  // No axes before the first sweep: ticks over no data would mean nothing.
  for (const ax of u.axes) ax.show = false;
  el.dataset.axes = "hidden";
  u.redraw(false, true);
  u.over.addEventListener("mouseleave", () => hide(tooltip));
  u.over.addEventListener("click", () => {
    const i = u.cursor.idx;
    if (s && i != null) onPick(s.points[i].b_load);
  });
  followSize(el, u);
  return {
    update(sweep) {
      s = sweep;
      el.dataset.ready = "true";
      for (const ax of u.axes) ax.show = true;
      el.dataset.axes = "shown";
      u.setData([s.points.map((q) => q.b_load), s.points.map((q) => q.load_power_w), s.points.map((q) => q.indicated_power_w)]);
    },
    mark(bLoad) {
      current = bLoad;
      u.redraw(false, false);
    },
    uplots: () => [u],
    csv: () => s && [["b_load", "outcome", "load_power_w", "indicated_power_w", "x_amplitude_m", "y_amplitude_m", "frequency_hz"],
      ...s.points.map((q) => [q.b_load, q.outcome, q.load_power_w, q.indicated_power_w, q.x_amplitude_m, q.y_amplitude_m, q.frequency_hz])],
  };
}
