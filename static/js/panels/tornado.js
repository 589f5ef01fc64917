// The sensitivities of one figure as a tornado chart (uncertainty.js), asked once a change
// settles while the panel is near the screen, in the uncertainty lane; a bar picks the locus's
// parameter (and takes its slider).

import { MAIN_PARAMS } from "../boot.js";
import { $ } from "../dom.js";
import { machineOf } from "../state.js";
import { createTornado } from "../uncertainty.js";

export default function tornado({ store, choice, change }) {
  const chart = createTornado(store.inputs, (param) => {
    store.change((s) => {
      s.locus = param;
    });
    if (MAIN_PARAMS.includes(param)) $(`s-${param}`).focus();
    $("panel-locus").scrollIntoView({ block: "nearest" });
  }, {
    // A step of the parameter's range past the critical value, the way it was asked to go.
    apply(param, value, direction) {
      const step = store.result("analysis")?.ranges?.[param]?.step;
      const past = step ? (direction > 0 ? Math.floor(value / step) + 1 : Math.ceil(value / step) - 1) * step : value * (1 + 1e-3 * direction);
      change(param, Number(past.toPrecision(12)));
    },
  });
  choice("figure", "sensitivity");
  return {
    key: "tornado",
    element: "panel-uncertainty",
    request: (inputs) => ({ op: "sensitivity", lane: "uncertainty", when: "settled", body: machineOf(inputs) }),
    watch: (s) => [s.entry("tornado"), s.inputs.sensitivity, s.inputs.locus],
    render(r) {
      if (r) chart.show(r);
      for (const b of document.querySelectorAll("#tornado .bar")) b.setAttribute("aria-pressed", String(b.dataset.param === store.inputs.locus));
    },
    error: (err) => chart.showError(err),
    csv: () => chart.csv(),
  };
}
