// The load on the piston: its kind and fields (names, units, ranges and starting values from the
// core's meta), what the loaded machine's linear model says it takes at the stroke and which value
// of its main field is matched, and "Use the matched load". Every other panel draws the machine
// with this load: the requests carry it (state.js `machineOf`).

import { $, numberField, setText } from "../dom.js";
import { DEFAULT_VIEW, LOAD_KINDS, loadFieldNames } from "../state.js";
import { paramText } from "../units.js";

const fmt = (v) => String(Number(v.toPrecision(6)));
const watts = (v) => (Math.abs(v) >= 0.1 ? `${v.toFixed(3)} W` : `${(v * 1e3).toFixed(2)} mW`);

/** A load of `kind` with its fields at the values the core starts them from. */
export function initialLoad(kind) {
  const k = LOAD_KINDS[kind];
  if (!k || !k.fields.length) return null;
  return Object.fromEntries([["kind", k.kind], ...k.fields.filter((f) => f.initial != null).map((f) => [f.name, f.initial])]);
}

/** A chart's title with the load its machine drives ("…, with a damper (b_load = 2 N·s/m)"); the
 * bare engine's title as the paper's. */
export const titled = (title, load) => (load ? `${title}, ${loadText(load)}` : title);

/** "with a linear alternator (K = 2 N/A, …, R_l = 4 Ω)": which load a figure is of. */
export function loadText(load) {
  if (!load) return "without load";
  const k = LOAD_KINDS[load.kind];
  const values = k.fields.filter((f) => load[f.name] != null).map((f) => paramText(`load.${f.name}`, load[f.name]));
  return `with a ${k.label.toLowerCase()} (${values.join(", ")})`;
}

export default function machine({ store, edit, markInvalid, clearInvalid }) {
  const state = store.inputs;
  const select = $("load-kind");
  select.replaceChildren(...Object.values(LOAD_KINDS).map((k) => new Option(k.label, k.kind)));
  select.addEventListener("change", () => edit((s) => {
    s.load = initialLoad(select.value);
    // A locus or a controller over a field the new load lacks goes back to its default.
    const gone = (k) => s[k].startsWith("load.") && !loadFieldNames(s.load).includes(s[k]);
    if (gone("locus")) s.locus = DEFAULT_VIEW.locus;
    if (gone("map_x") || gone("map_y")) [s.map_x, s.map_y] = [DEFAULT_VIEW.map_x, DEFAULT_VIEW.map_y];
    if (s.ctl?.acts_on && !loadFieldNames(s.load).includes(s.ctl.acts_on)) delete s.ctl.acts_on;
    if (!s.load) s.ctl = null;
  }));
  $("use-matched").addEventListener("click", () => {
    const m = store.result("analysis")?.power?.matched;
    if (m?.value == null) return;
    edit((s) => {
      s.load = { ...s.load, [m.field.slice(5)]: Number(m.value.toPrecision(6)) };
    });
  });

  let built = null; // the kind whose boxes are on the page
  function build(kind) {
    built = kind;
    const box = $("load-fields");
    box.replaceChildren();
    for (const f of LOAD_KINDS[kind]?.fields ?? []) {
      const { label, num, box: input } = numberField(`load-${f.name}`, f.label, f.shown_unit);
      input.title = `${f.from * f.shown_factor} to ${f.to * f.shown_factor} ${f.shown_unit}${f.optional ? " (blank: none)" : ""}`;
      input.addEventListener("change", () => {
        store.accept(`load.${f.name}`);
        const raw = input.value.trim();
        const v = Number(raw);
        if (raw === "" && f.optional) {
          clearInvalid(input);
          return edit((s) => {
            const next = { ...s.load };
            delete next[f.name];
            s.load = next;
          });
        }
        if (raw === "" || !Number.isFinite(v)) return markInvalid(input, f.optional ? "must be a number (blank: none)" : "must be a number");
        clearInvalid(input);
        edit((s) => {
          s.load = { ...s.load, [f.name]: v / f.shown_factor };
        });
      });
      box.append(label, num);
    }
  }

  /** The tag beside each plot's title: which load the machine drawn drives. */
  function tag() {
    const k = state.load && LOAD_KINDS[state.load.kind];
    const main = k?.main_field;
    const text = k ? `with ${k.label.toLowerCase()}${main && state.load[main] != null ? `, ${paramText(`load.${main}`, state.load[main])}` : ""}` : "no load";
    for (const el of document.querySelectorAll("[data-load-tag]")) {
      setText(el, text);
      el.dataset.kind = k ? k.kind : "none";
    }
  }

  function sync() {
    tag();
    const kind = state.load?.kind ?? "none";
    if (select.value !== kind) select.value = kind;
    if (built !== kind) build(kind);
    for (const f of LOAD_KINDS[kind]?.fields ?? []) {
      const input = $(`load-${f.name}`);
      const refused = store.refused[`load.${f.name}`];
      // A refused value stays in its box, as typed and marked, until it is corrected.
      if (refused) markInvalid(input, refused.reason);
      if (!input || document.activeElement === input || refused) continue;
      const v = state.load?.[f.name];
      input.value = v == null ? "" : fmt(v * f.shown_factor);
    }
  }
  store.subscribe((s) => [s.inputs.load, s.refused], sync);
  sync();

  return {
    key: "machine",
    element: "panel-machine-load",
    uses: "analysis",
    watch: (s) => [s.entry("analysis"), s.inputs.load, s.inputs.freq_unit],
    render(a) {
      const note = $("load-power"), button = $("use-matched");
      const power = a?.power;
      button.hidden = !(state.load && power?.matched?.value != null);
      if (!state.load) return setText(note, "The bare engine of the paper: nothing takes its power.");
      if (!a || !power) return setText(note, "");
      const m = power.matched;
      const main = m.field;
      const here = state.load[main.slice(5)];
      const at = `at a ${(power.y_amplitude_m * 1e3).toFixed(2)} mm stroke`;
      const matched = m.value == null
        ? ` ${m.reason}.`
        : ` Matched: ${paramText(main, m.value)} takes ${watts(m.load_power_w)}${m.reason ? ` (${m.reason})` : ""}.`;
      setText(note, `${a.running ? "Runs" : "Stalled"} ${loadText(state.load)}: ${watts(power.load_power_w)} into the load ${at} (${(power.efficiency * 100).toFixed(1)} % of what the piston's motion spends).${matched}`);
      button.disabled = here != null && m.value != null && Math.abs(here / m.value - 1) < 1e-6;
      button.textContent = button.disabled ? "The matched load is in use" : `Use the matched load (${paramText(main, m.value ?? 0)})`;
    },
  };
}
