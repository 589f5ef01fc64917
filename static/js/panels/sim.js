// The time domain: the nonlinear simulation of the engine with its options (the form), its traces
// and the PV diagram of its last cycle. It runs while the panel is near the screen, once a change
// settles, and follows a drag once the drag pauses (SIM_SETTLE_MS without input), so that each
// redraw of the analysis gets the machine first while the thumb moves.

import { $, setText } from "../dom.js";
import { currentParams, simBody } from "../state.js";
import { createSimPanel } from "../simpanel.js";
import { createActuator, createPV, createTraces } from "../timeplots.js";
import { titled } from "./machine.js";

export const SIM_SETTLE_MS = 120;

export default function sim({ store, tip, freqUnit, touched, markInvalid, clearInvalid, boxFor }) {
  const form = createSimPanel(store.inputs, touched, { freqUnit, markInvalid, clearInvalid, boxFor, params: () => currentParams(store.inputs) });
  form.build();
  store.subscribe((s) => [s.inputs.sim, s.inputs.ctl, s.inputs.steps, s.inputs.load, s.inputs.lin_y], form.sync);
  const filled = (make) => ({
    make,
    fill(plot) {
      const r = store.result("sim");
      if (r) plot.update(r);
    },
  });
  const traces = { ids: ["plot-traces"], title: () => titled(`x(t) and y(t), nonlinear`, store.inputs.load), ...filled(([el]) => createTraces(el, tip)) };
  const pv = { ids: ["plot-pv"], title: () => titled(`PV diagram of the last cycle`, store.inputs.load), ...filled(([el]) => createPV(el, tip)) };
  const actuator = { ids: ["plot-actuator"], title: () => titled(`The stroke controller's actuator`, store.inputs.load), ...filled(([el]) => createActuator(el, tip)) };
  let sims = 0;
  let drawn = null;
  return {
    key: "sim",
    element: "panel-sim",
    charts: { traces, pv, actuator },
    present: { traces: "Time domain" },
    request: (inputs) => ({ op: "simulate", lane: "sim", when: "settled", pause: SIM_SETTLE_MS, body: simBody(inputs) }),
    watch: (s) => [s.entry("sim"), s.inputs.freq_unit],
    render(r) {
      if (!r || store.entry("sim") === drawn) return;
      drawn = store.entry("sim");
      form.show(r);
      traces.plot.update(r);
      pv.plot.update(r);
      const held = Boolean(r.simulation.controller);
      $("actuator-box").hidden = !held;
      $("legend-stroke").hidden = !held;
      actuator.plot.update(r);
      setText($("traces-summary"), form.describe(r));
      sims += 1;
      document.body.dataset.sims = String(sims);
    },
    error: (err) => form.showError(err),
  };
}
