// Fit to measurements (fitpanel.js): the form follows the inputs, its placeholders what the model
// gives now; a fit is run when asked, and its values applied as one change of the engine.

import { createFitPanel } from "../fitpanel.js";
import { setParam } from "../state.js";

export default function fit({ store, touched, edit, compute }) {
  const form = createFitPanel(store.inputs, touched, (values) => edit((s) => {
    for (const [k, v] of Object.entries(values)) setParam(s, k, v);
  }), (op, body) => compute.call(op, body, "jobs"));
  form.build();
  store.subscribe((s) => [s.inputs.fit, s.inputs.freq_unit], form.sync);
  return {
    key: "fit",
    element: "panel-fit",
    ran: () => form.ran(),
    uses: "analysis",
    watch: (s) => [s.entry("analysis"), s.inputs.freq_unit],
    render(a) {
      if (a) form.hint(a);
    },
    csv: () => form.csv(),
  };
}
