// The panels, registered once, and the rules that run their work; no DOM here. A panel is
//   { key, element?, uses?, charts?, request?(inputs, store), watch?(store),
//     render?(result, inputs), error?(err), hold?(), release?(), csv?(exportKey), print?(), ran?(),
//     present? }
// - key: its name; its answer is stored under it (store.js).
// - uses: the answer it draws, when it is another panel's (the plots draw the analysis).
// - element: the id of its section; work that waits for the screen runs once that is near it.
// - charts: {exportKey: {ids, title(), make(elements), fill(plot)}}, one per chart it draws (a
//   PNG export draws one again with `make` on copies of its elements and `fill`).
// - request: the work it wants for these inputs, {op, body, lane?, when, pause?, for?}, or null.
//   `when` is "input" (on every input), "visible" (on every input while it is near the screen) or
//   "settled" (once a change settles, while it is near the screen; `pause` ms without input also
//   counts). `lane` is compute.js's worker; none: the main thread. `for`: the inputs the answer
//   answers, when they are not all of the body.
// - watch: what its drawing reads (store.js `subscribe`); by default its own answer.
// - render: draws its answer (null until there is one) when what it watches changed, and once its
//   section comes near the screen; error(err): says why there is none.
// - hold/release: its view stays still while a slider is dragged, and follows the data again.
// - csv(exportKey): the rows of its CSV export; print: writes its print form (once a change
//   settles); ran: whether what it shows was run (false: the handout prints one line instead,
//   handout.js); present: {chartKey: its name in the presentation picker}.

/** The panels from their factories, each given `ctx`; a key used twice is a mistake said at once. */
export function createRegistry(factories, ctx) {
  const panels = factories.map((make) => make(ctx));
  const byKey = new Map();
  for (const p of panels) {
    if (!p.key || byKey.has(p.key)) throw new Error(`panel key ${p.key} is missing or used twice`);
    byKey.set(p.key, p);
  }
  return {
    panels,
    get: (key) => byKey.get(key),
    /** The panel and chart an export button names (a chart's key, or a panel's for its table). */
    exporter(key) {
      for (const p of panels) {
        if (p.charts?.[key]) return { panel: p, chart: p.charts[key] };
        if (p.key === key && p.csv) return { panel: p, chart: null };
      }
      return null;
    },
    /** The charts presentation mode may show large: [{key, panel, label}], in the page's order. */
    presentable: () => panels.flatMap((p) => Object.entries(p.present ?? {}).map(([key, label]) => ({ key, panel: p, label }))),
  };
}

/**
 * Whether `work` runs now: "now", "later" (when its panel comes near, or the gesture settles or
 * pauses) or "no" (nothing runs but the "input" work while a value is refused).
 * @param {{gesture: string|null, near: boolean, refused: boolean}} at
 */
export function due(work, { gesture, near, refused }) {
  if (work.when === "input") return "now";
  if (refused) return "no";
  if (!near) return "later";
  if (work.when === "visible" || gesture === null) return "now";
  return "later";
}
