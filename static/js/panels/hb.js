// Harmonic balance: the limit cycle predicted for the simulation's machine and options, beside the
// simulated one in the time-domain panel (and as −1/N(A) on the Nyquist plot). Asked with the
// simulation, in its lane, after it. It predicts the free cycle: a run with a stroke controller or
// a step of T_h is not one, and is not compared with it.

import { META } from "../boot.js";
import { $ } from "../dom.js";
import { machineOf } from "../state.js";
import { createHarmonicPanel } from "../uncertainty.js";
import { SIM_SETTLE_MS } from "./sim.js";

/** What harmonic balance answers: the machine and the simulation's options, without a
 * controller or T_h steps (the free limit cycle). */
const freeBody = (inputs) => ({ ...machineOf(inputs), sim: { ...inputs.sim } });
/** Whether the simulation runs free (no controller, no step): then the two are compared. */
const free = (inputs) => !inputs.ctl && !inputs.steps.length;

export default function hb({ store }) {
  const table = createHarmonicPanel(store.inputs);
  return {
    key: "hb",
    element: "panel-sim",
    request: (inputs) => ({
      op: "harmonic-balance",
      lane: "sim",
      when: "settled",
      pause: SIM_SETTLE_MS,
      body: { ...freeBody(inputs), harmonics: META.limits.harmonics_default },
      // The number of harmonics is the page's, always the same.
      for: freeBody(inputs),
    }),
    watch: (s) => [s.entry("hb"), s.entry("sim"), s.inputs.freq_unit],
    render(r) {
      if (!r) return;
      table.show(r);
      const sim = store.result("sim");
      const comparable = free(store.inputs) && sim && !sim.simulation.controller && !sim.simulation.config.t_h_steps;
      table.compareWith(comparable ? sim : null);
      if (!comparable && r.converged) {
        $("hb-note").textContent += " The run has a stroke controller or a step of T_h: this is the free cycle, not compared with it.";
      }
    },
    error: (err) => table.showError(err),
    csv: () => table.csv(),
  };
}
