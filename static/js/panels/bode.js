// The Bode plot of the loop L(jω), A's beside it when one is pinned; a frequency hovered here is
// marked on the Nyquist plot.

import { requirementBand, requirementsSaid, settingEnd } from "../designstate.js";
import { $, setText } from "../dom.js";
import { createBode, describeBode } from "../plot/bode.js";
import { titled } from "./machine.js";

export default function bode({ store, tip, freqUnit, panel }) {
  const setEnd = settingEnd(store);
  /** The design's margin requirements: |L| = −GM at the phase crossover, ∠L = ref + PM at the
   * gain crossover. */
  const bands = (ref) => ({
    mag: [requirementBand(store.inputs.design, "gain_margin_db", { axis: "y", scale: -1 }, setEnd)].filter(Boolean),
    phase: [requirementBand(store.inputs.design, "phase_margin_deg", { axis: "y", offset: ref }, setEnd)].filter(Boolean),
  });
  const chart = {
    ids: ["plot-mag", "plot-phase"],
    title: () => titled(`Bode plot of L(jω)`, store.inputs.load),
    make: ([mag, phase]) => createBode(mag, phase, { tooltip: tip, freqUnit, bands, bandsDone: () => store.settle(), onHover: (w) => panel("nyquist").highlight(w) }),
    fill(plot) {
      const a = store.result("analysis");
      if (a) plot.update(a, store.result("pinned"));
    },
  };
  return {
    key: "bode",
    element: "panel-bode",
    uses: "analysis",
    charts: { bode: chart },
    present: { bode: "Bode" },
    watch: (s) => [s.entry("analysis"), s.entry("pinned"), s.inputs.freq_unit, s.inputs.design.requirements],
    render(a) {
      if (!a) return;
      chart.fill(chart.plot);
      setText($("bode-summary"), describeBode(a, store.inputs.freq_unit) + requirementsSaid(store.inputs.design, {
        gain_margin_db: a.margins.gain_margin_db,
        phase_margin_deg: a.margins.phase_margin_deg,
      }));
    },
    highlight: (w) => chart.plot.highlight(w),
    hold: () => chart.plot.hold(),
    release: () => chart.plot.release(),
  };
}
