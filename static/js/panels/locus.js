// The root locus over the parameter chosen: the analysis's sweep, A's beside it when one is pinned,
// and the Monte Carlo's pole cloud when it is of the engine drawn. A click on a branch moves the
// parameter there.

import { requirementBand, requirementsSaid, settingEnd } from "../designstate.js";
import { $, setText } from "../dom.js";
import { createLocus, describeLocus } from "../plot/locus.js";
import { loadFieldNames } from "../state.js";
import { described, toStep } from "../units.js";
import { titled } from "./machine.js";

export default function locus({ store, tip, freqUnit, change }) {
  const grid = () => $("locus-grid").getAttribute("aria-pressed") === "true";
  /** The Monte Carlo's poles, when they are of the engine the locus shows. */
  const cloud = () => (store.sameEngine("mc", "analysis") ? store.result("mc").poles : null);
  const setEnd = settingEnd(store);
  /** The design's requirements on the dominant poles: the growth rate (Re s) and the frequency
   * (Im s, drawn as k·rad/s) with its conjugate. */
  const bands = (k) => [
    requirementBand(store.inputs.design, "growth_rate_per_s", { axis: "x" }, setEnd),
    requirementBand(store.inputs.design, "frequency_hz", { axis: "y", scale: 2 * Math.PI * k, mirror: true, freqUnit: store.inputs.freq_unit }, setEnd),
  ].filter(Boolean);
  const chart = {
    ids: ["plot-locus"],
    title: () => titled(`Root locus over ${described(store.inputs.locus)?.symbol ?? store.inputs.locus}`, store.inputs.load),
    make: ([el]) => createLocus(el, {
      tooltip: tip,
      legend: el === $("plot-locus") ? $("locus-legend") : null,
      freqUnit,
      grid,
      bands,
      bandsDone: () => store.settle(),
      onPick: (name, value) => change(name, toStep(name, value, store.result("analysis")?.ranges)),
    }),
    fill(plot) {
      const a = store.result("analysis");
      if (a) plot.update(a, store.result("pinned"));
      plot.cloud(cloud());
      // On a projector the dominant poles fill the view (the start-up is not hidden under the
      // sweep's marks) until the presenter zooms elsewhere.
      if (a && document.body.classList.contains("presenting") && !plot.view.zoomed()) plot.fitDominant();
    },
  };
  let swept = null; // the quantity of the locus drawn last
  $("locus-fit").addEventListener("click", () => chart.plot.fitDominant());
  $("locus-grid").addEventListener("click", () => {
    $("locus-grid").setAttribute("aria-pressed", String(!grid()));
    chart.plot.redraw();
  });
  $("locus-param").addEventListener("change", () => store.change((s) => {
    s.locus = $("locus-param").value;
  }));
  // The load's fields join the parameters the locus may sweep.
  store.subscribe((s) => s.inputs.load?.kind ?? "none", () => {
    const select = $("locus-param");
    for (const o of [...select.options]) if (o.value.startsWith("load.")) o.remove();
    for (const name of loadFieldNames(store.inputs.load)) select.add(new Option(`${described(name).symbol} (load)`, name));
    select.value = store.inputs.locus;
  });
  // The controls follow the inputs wherever the panel is (the plot may wait for the screen).
  store.subscribe((s) => s.inputs.locus, (v) => {
    $("locus-param").value = v;
  });
  return {
    key: "locus",
    element: "panel-locus",
    uses: "analysis",
    charts: { locus: chart },
    present: { locus: "Root locus" },
    watch: (s) => [s.entry("analysis"), s.entry("pinned"), s.entry("mc"), s.inputs.freq_unit, s.inputs.locus, s.inputs.design.requirements],
    render(a) {
      if (!a) return;
      chart.fill(chart.plot);
      // A load's field moves its own poles far out (an alternator's −R/L at thousands of 1/s):
      // the view starts on the engine's poles when the sweep turns to a load field.
      if (a.locus.param !== swept) {
        swept = a.locus.param;
        if (swept.startsWith("load.")) chart.plot.fitDominant();
      }
      setText($("locus-summary"), describeLocus(a, store.inputs.freq_unit) + requirementsSaid(store.inputs.design, {
        growth_rate_per_s: a.growth_rate_per_s,
        frequency_hz: a.frequency_hz,
      }, store.inputs.freq_unit));
    },
    hold: () => chart.plot.view.hold(),
    release: () => chart.plot.view.release(),
  };
}
