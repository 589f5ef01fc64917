// A against B: a configuration pinned as A, analysed with the locus sweep of B's, drawn dashed on
// the plots and compared figure by figure in the readouts.

import { PARAM_NAMES } from "../boot.js";
import { $ } from "../dom.js";
import { currentParams } from "../state.js";
import { described, num, shown, shownUnit, units } from "../units.js";
import { loadText } from "./machine.js";

const ROWS = [
  ["Frequency", (a, f) => f.freq(a.w_rad_s), (f) => f.unit, 3],
  ["Growth rate", (a) => a.growth_rate_per_s, () => "1/s", 3],
  ["Gain margin", (a) => a.margins.gain_margin_db, () => "dB", 2],
  ["Phase margin", (a) => a.margins.phase_margin_deg, () => "°", 2],
  ["Onset T_h", (a) => a.onset_t_h_k, () => "K", 2],
  ["Critical b_p", (a) => a.critical.b_p, () => "N·s/m", 3],
  ["Critical b", (a) => a.critical.b, () => "N·s/m", 2],
];

const row = (label, cells) => {
  const tr = document.createElement("tr");
  tr.append(Object.assign(document.createElement("th"), { scope: "row", textContent: label }),
    ...cells.map((s) => Object.assign(document.createElement("td"), { textContent: s })));
  return tr;
};

/** What differs between A's machine and B's, first in the table: each parameter changed (A's
 * value, B's, B − A as a per cent of A) and the load. */
function changes(a, b) {
  const out = [];
  for (const name of PARAM_NAMES) {
    const [va, vb] = [a.params[name], b.params[name]];
    if (va === vb) continue;
    const rel = va ? `${vb >= va ? "+" : "−"}${Math.abs(100 * (vb / va - 1)).toFixed(1)} %` : "changed";
    out.push(row(described(name).symbol, [`${num(shown(name, va), 5)} ${shownUnit(name)}`, `${num(shown(name, vb), 5)} ${shownUnit(name)}`, rel]));
  }
  const load = (x) => (x.load ? loadText(x.load) : "without load");
  if (load(a) !== load(b)) out.push(row("Load", [load(a), load(b), "changed"]));
  return out;
}

/** B's sweep, where A's machine has it; T_h where B sweeps a field of a load A does not have. */
const sweepOf = (inputs) => (!inputs.locus.startsWith("load.") || inputs.compare.load?.[inputs.locus.slice(5)] != null ? inputs.locus : "t_h");

export default function compare({ store, again }) {
  const state = store.inputs;
  $("pin").addEventListener("click", () => store.change((s) => {
    s.compare = { preset: s.preset, params: currentParams(s), ...(s.load ? { load: { ...s.load } } : {}) };
  }));
  $("unpin").addEventListener("click", () => {
    // Pinned again later, the same configuration is asked for again.
    store.forget("pinned");
    again("pinned");
    store.change((s) => {
      s.compare = null;
    });
  });
  return {
    key: "pinned",
    request: (inputs) => inputs.compare && {
      op: "analysis",
      when: "input",
      // A with its own load; the locus over B's sweep, where A's machine has that field.
      body: { preset: inputs.compare.preset, params: inputs.compare.params, ...(inputs.compare.load ? { load: inputs.compare.load } : {}), locus: { param: sweepOf(inputs) } },
    },
    watch: (s) => [s.entry("pinned"), s.entry("analysis"), s.inputs.compare, s.inputs.freq_unit],
    render(pinned) {
      $("pin").setAttribute("aria-pressed", String(state.compare !== null));
      $("pin").textContent = state.compare ? "Pin again as A" : "Pin as A";
      const last = store.result("analysis");
      const box = $("compare");
      box.hidden = !(state.compare && pinned && last);
      if (box.hidden) return;
      const f = units(state.freq_unit);
      const rows = ROWS.map(([label, get, unit, d]) => {
        const [va, vb] = [get(pinned, f), get(last, f)];
        const cell = (v) => (v == null ? "—" : `${v.toFixed(d)} ${unit(f)}`);
        const diff = va == null || vb == null ? "—" : `${vb - va >= 0 ? "+" : "−"}${Math.abs(vb - va).toFixed(d)} ${unit(f)}`;
        return row(label, [cell(va), cell(vb), diff]);
      });
      const runs = (a) => (a.running ? "runs" : "stalls");
      $("compare-rows").replaceChildren(...changes(pinned, last), row("Engine", [runs(pinned), runs(last), pinned.running === last.running ? "same" : "changed"]), ...rows);
    },
  };
}
