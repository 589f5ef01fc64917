// "Will it start?": the Monte Carlo over the tolerances of the form (uncertainty.js), asked once a
// change settles while the panel is near the screen, in the uncertainty lane; its onset histogram
// here and its pole cloud on the root locus.

import { PARAM_NAMES } from "../boot.js";
import { loadFieldNames, machineOf } from "../state.js";
import { createHistogram, createMonteCarloPanel } from "../uncertainty.js";

export default function mc({ store, tip, touched }) {
  const form = createMonteCarloPanel(store.inputs, touched);
  form.build();
  // The load's fields may be toleranced too; a tolerance of a field the load no longer has goes.
  store.subscribe((s) => s.inputs.load?.kind ?? "none", () => {
    const names = [...PARAM_NAMES, ...loadFieldNames(store.inputs.load)];
    form.build(names);
    const t = store.inputs.mc.tolerances;
    if (Object.keys(t).some((k) => !names.includes(k))) {
      store.change((s) => {
        s.mc.tolerances = Object.fromEntries(Object.entries(t).filter(([k]) => names.includes(k)));
      });
    }
    form.sync();
  });
  store.subscribe((s) => s.inputs.mc, form.sync);
  const chart = {
    ids: ["plot-mc"],
    title: () => "Onset T_h of the engines drawn (Monte Carlo)",
    make: ([el]) => createHistogram(el, tip),
    fill(plot) {
      const r = store.result("mc");
      if (r) plot.update(r, r.params.t_h);
    },
  };
  return {
    key: "mc",
    element: "panel-uncertainty",
    charts: { mc: chart },
    request: (inputs) => ({
      op: "monte-carlo",
      lane: "uncertainty",
      when: "settled",
      body: { ...machineOf(inputs), tolerances: inputs.mc.tolerances, samples: inputs.mc.samples },
    }),
    watch: (s) => [s.entry("mc"), s.inputs.freq_unit],
    render(r) {
      if (!r) return;
      form.show(r, r.params.t_h);
      chart.fill(chart.plot);
    },
    error: (err) => form.showError(err),
  };
}
