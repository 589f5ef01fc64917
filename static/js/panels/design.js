// Design to requirements (designpanel.js): the problem's form follows `state.design` wherever it
// changes (typed here, dragged on the root locus or the Bode plot, a saved view, a live session);
// a design opened is one change of the engine (a step of history), a design pinned is A.

import { createDesignPanel } from "../designpanel.js";
import { checkedLoad, currentParams, setParam } from "../state.js";

export default function design({ store, tip, compute, edit, touched }) {
  const form = createDesignPanel({
    store,
    tip,
    compute,
    touched,
    open: (c) => edit((s) => {
      for (const [k, v] of Object.entries(c.params)) setParam(s, k, v);
      if (s.load) s.load = checkedLoad(c.load) ?? s.load;
    }),
    pin: (c) => store.change((s) => {
      const load = checkedLoad(c.load);
      s.compare = { preset: s.preset, params: { ...c.params }, ...(load ? { load } : {}) };
    }),
  });
  form.build();
  store.subscribe((s) => [s.inputs.design, s.inputs.load?.kind ?? "none", s.inputs.freq_unit], form.sync);
  return {
    key: "design",
    element: "panel-design",
    ran: () => form.ran(),
    uses: "analysis",
    // The ranges shown as the bounds' placeholders, and whether what was found is of this engine.
    watch: (s) => [s.entry("analysis"), currentParams(s.inputs), s.inputs.load, s.inputs.lin_y],
    render: () => form.sync(),
    csv: () => form.csv(),
  };
}
