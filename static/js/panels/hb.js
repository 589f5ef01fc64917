// Harmonic balance: the limit cycle predicted for the simulation's engine and options, beside the
// simulated one in the time-domain panel (and as −1/N(A) on the Nyquist plot). Asked with the
// simulation, in its lane, after it.

import { META } from "../boot.js";
import { simBody } from "../state.js";
import { createHarmonicPanel } from "../uncertainty.js";
import { SIM_SETTLE_MS } from "./sim.js";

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
      body: { ...simBody(inputs), harmonics: META.limits.harmonics_default },
      // It answers the simulation's inputs: the number of harmonics is the page's, always the same.
      for: simBody(inputs),
    }),
    watch: (s) => [s.entry("hb"), s.entry("sim"), s.inputs.freq_unit],
    render(r) {
      if (!r) return;
      table.show(r);
      table.compareWith(store.sameInputs("hb", "sim") ? store.result("sim") : null);
    },
    error: (err) => table.showError(err),
    csv: () => table.csv(),
  };
}
