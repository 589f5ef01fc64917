// The Nyquist plot of L(jω) with its count of encirclements, A's curve when one is pinned, and the
// harmonic balance's −1/N(A) when it is of the engine drawn; a frequency hovered here is marked on
// the Bode plot.

import { $, setText } from "../dom.js";
import { createNyquist, describeNyquist } from "../plot/nyquist.js";
import { units } from "../units.js";
import { titled } from "./machine.js";

export default function nyquist({ store, tip, freqUnit, panel, choice }) {
  const state = store.inputs;
  /** The harmonic balance, when it is of the engine the plot shows. */
  const describing = () => (store.sameEngine("hb", "analysis") ? store.result("hb") : null);
  const chart = {
    ids: ["plot-nyquist"],
    title: () => titled(`Nyquist plot of L(jω)`, store.inputs.load),
    make: ([el]) => createNyquist(el, { tooltip: tip, freqUnit, view: () => state.nyquist, onHover: (w) => panel("bode").highlight(w) }),
    fill(plot) {
      const a = store.result("analysis");
      if (a) plot.update(a, store.result("pinned"));
      plot.describing(describing());
    },
  };
  let view = state.nyquist;
  choice("view", "nyquist");
  return {
    key: "nyquist",
    element: "panel-nyquist",
    uses: "analysis",
    charts: { nyquist: chart },
    present: { nyquist: "Nyquist" },
    watch: (s) => [s.entry("analysis"), s.entry("pinned"), s.entry("hb"), s.inputs.freq_unit, s.inputs.nyquist],
    render(a) {
      // Another view of the curve: the box fits it again.
      if (view !== state.nyquist) {
        view = state.nyquist;
        chart.plot.view.release();
      }
      if (!a) return;
      chart.fill(chart.plot);
      setText($("nyq-count"), describeNyquist(a));
      const h = describing(), one = h?.first_harmonic, f = units(state.freq_unit);
      setText($("nyq-hb"), !h ? ""
        : !h.converged ? `No limit cycle: ${h.reason.replace(/^no limit cycle: /, "")}`
        : `Dotted green: −1/N(A), the first-harmonic describing function of the stops and the gas, from −1 at small amplitude to where it meets L(jω), the circle: a limit cycle at ${f.hzText(one?.frequency_hz ?? h.frequency_hz, 2)}${h.harmonics > 1 ? ` (with ${h.harmonics} harmonics ${f.hzText(h.frequency_hz, 2)}, beside the simulation in the time-domain panel)` : ""}.`);
    },
    highlight: (w) => chart.plot.highlight(w),
    hold: () => chart.plot.view.hold(),
    release: () => chart.plot.view.release(),
  };
}
