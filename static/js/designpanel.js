// "Design to requirements": the problem's form (variables with bounds, requirements' bands, an aim
// or a Pareto front), kept in `state.design` (designstate.js: the address, saved views, a live
// session); a search run in the page's design worker with its progress and a cancel; the designs
// found, each with its figures and its change from the design searched from, to open or pin as
// A; the front as a plot whose points open their design; and "Start it here".

import { describeError } from "./api.js";
import { CANCELLED } from "./compute.js";
import { META, PARAM_NAMES } from "./boot.js";
import { FIGURES, bandText, designSpec } from "./designstate.js";
import { $, el } from "./dom.js";
import { createFront } from "./plot/front.js";
import { LOAD_KINDS, checkedLoad, currentParams, loadFieldNames, machineOf } from "./state.js";
import { described, figureFromShown, figureShown, num, shown, shownUnit, toSi, units } from "./units.js";

const LANE = "design";

/** A figure's value as the form and the table show it: frequencies in the page's unit. */
const figureUnit = (fig, f) => (fig === "frequency_hz" ? f.unit : FIGURES[fig].unit);
const toShown = figureShown;
const fromShown = figureFromShown;

/** Sets `el[prop]` only where it differs: what follows every input writes nothing unchanged
 * (an unchanged write would still cost the frame its style and layout). */
const put = (el, prop, v) => {
  if (el && el[prop] !== v) el[prop] = v;
};

const cell = (text, cls = "") => el("td", { textContent: text, className: cls });
const button = (text, label, onClick) => {
  const b = el("button", { type: "button", textContent: text });
  b.setAttribute("aria-label", label);
  b.addEventListener("click", onClick);
  return b;
};

/** "+12 %", "−32 %": a change from `from` to `to`, or "±0". */
function change(from, to) {
  if (!(Number.isFinite(from) && Number.isFinite(to))) return "";
  if (from === 0) return to === 0 ? "±0" : "from 0";
  const pct = ((to - from) / Math.abs(from)) * 100;
  if (Math.abs(pct) < 0.05) return "±0";
  return `${pct > 0 ? "+" : "−"}${num(Math.abs(pct), 3)} %`;
}

/** A field's value in its shown unit: "40.5 kN/m". */
const fieldText = (name, si) => {
  // A search's end a rounding away from zero (4e-18 N·s/m) is zero.
  const v = Math.abs(shown(name, si)) < 1e-9 ? 0 : shown(name, si);
  return `${num(v, 4)}${shownUnit(name) ? ` ${shownUnit(name)}` : ""}`;
};

/** A field's shown range (SI), from the analysis's ranges or the load's own fields. */
function rangeOf(name, state, analysis) {
  if (name.startsWith("load.")) {
    const f = LOAD_KINDS[state.load?.kind]?.fields.find((x) => `load.${x.name}` === name);
    return f ? [f.from, f.to] : null;
  }
  const r = analysis?.ranges?.[name];
  return r ? [r.from, r.to] : null;
}

/**
 * @param {object} o {store, tip, compute ({call, cancel}), open(candidate) (the engine set to a
 *   design: one step of history), pin(candidate) (pinned as A), touched() (the form changed)}
 */
export function createDesignPanel({ store, tip, compute, open, pin, touched }) {
  const state = store.inputs;
  const f = () => units(state.freq_unit);
  let result = null; // {body, asked (the machine searched from), at}
  let starting = null; // Start it here's answer, likewise
  let front = null;
  let searching = false; // a search is running (one at a time: the other button waits)

  const edit = (mutate) => {
    mutate(state.design);
    touched();
  };

  /** The variables' bounds searched, in words: a blank bound is the range shown at the time. */
  function boundsText(problem) {
    const a = store.result("analysis");
    return [...PARAM_NAMES, ...loadFieldNames(state.load)].filter((n) => n in problem.variables).map((name) => {
      const b = problem.variables[name];
      const range = rangeOf(name, state, a) ?? [NaN, NaN];
      const [lo, hi] = [b.from ?? range[0], b.to ?? range[1]];
      return `${described(name)?.symbol ?? name} ${num(shown(name, lo), 4)}–${fieldText(name, hi)}`;
    }).join(", ");
  }

  /** Focuses the element `id` once the form has been drawn again (after the store's flush). */
  const focusLater = (id) => requestAnimationFrame(() => $(id)?.focus());

  /** A number box with its unit; `set(v)` takes the SI value or null (blank). */
  function numberBox(id, label, unit, set) {
    const box = el("input", { type: "number", id, step: "any", inputMode: "decimal" });
    box.setAttribute("aria-label", `${label}${unit ? ` in ${unit}` : ""}`);
    box.addEventListener("change", () => {
      const raw = box.value.trim();
      const v = Number(raw);
      if (raw !== "" && !Number.isFinite(v)) return box.setAttribute("aria-invalid", "true");
      box.removeAttribute("aria-invalid");
      set(raw === "" ? null : v);
    });
    const wrap = el("span", { className: "num" }, box, el("span", { className: "unit", textContent: unit }));
    return { box, wrap };
  }

  const setEnd = (obj, key, v) => {
    if (v == null) delete obj[key];
    else obj[key] = v;
  };

  function buildVariables() {
    const rows = $("design-vars");
    rows.replaceChildren();
    // In the parameters' own order, however the problem was written (a saved record sorts it).
    for (const name of [...PARAM_NAMES, ...loadFieldNames(state.load)].filter((n) => n in state.design.variables)) {
      const d = described(name);
      const unit = shownUnit(name);
      const from = numberBox(`design-v-${name}-from`, `${d?.symbol ?? name} from`, unit, (v) => edit((s) => setEnd(s.variables[name], "from", v == null ? null : toSi(name, v))));
      const to = numberBox(`design-v-${name}-to`, `${d?.symbol ?? name} to`, unit, (v) => edit((s) => setEnd(s.variables[name], "to", v == null ? null : toSi(name, v))));
      rows.append(
        el("span", { className: "name", textContent: `${d?.symbol ?? name}${name.startsWith("load.") ? " (load)" : ""}`, title: d?.label ?? name }),
        from.wrap, to.wrap,
        button("✕", `Remove the variable ${d?.symbol ?? name}`, () => {
          edit((s) => { delete s.variables[name]; });
          focusLater("design-add-var");
        }),
      );
    }
    const add = $("design-add-var");
    add.replaceChildren(new Option("a parameter…", ""));
    const full = Object.keys(state.design.variables).length >= META.limits.design_variables_max;
    for (const name of [...PARAM_NAMES, ...loadFieldNames(state.load)]) {
      if (name in state.design.variables) continue;
      const d = described(name);
      add.add(new Option(`${d?.symbol ?? name}${name.startsWith("load.") ? " (load)" : ""} — ${d?.label ?? ""}`, name));
    }
    add.disabled = full;
    $("design-add-var-go").disabled = full;
    add.title = full ? `at most ${META.limits.design_variables_max} variables` : "";
  }

  function buildRequirements() {
    const rows = $("design-reqs");
    rows.replaceChildren();
    for (const fig of Object.keys(FIGURES).filter((k) => k in state.design.requirements)) {
      const info = FIGURES[fig];
      const unit = figureUnit(fig, f());
      const min = numberBox(`design-r-${fig}-min`, `${info.label} at least`, unit, (v) => edit((s) => setEnd(s.requirements[fig], "min", v == null ? null : fromShown(fig, v, f()))));
      const max = numberBox(`design-r-${fig}-max`, `${info.label} at most`, unit, (v) => edit((s) => setEnd(s.requirements[fig], "max", v == null ? null : fromShown(fig, v, f()))));
      min.box.placeholder = "at least";
      max.box.placeholder = "at most";
      rows.append(
        el("span", { className: "name", textContent: info.label }),
        min.wrap, max.wrap,
        button("✕", `Remove the requirement on ${info.label}`, () => {
          edit((s) => { delete s.requirements[fig]; });
          focusLater("design-add-req");
        }),
      );
    }
    const add = $("design-add-req");
    add.replaceChildren(new Option("a figure…", ""));
    for (const fig of Object.values(FIGURES)) {
      if (fig.id in state.design.requirements) continue;
      const o = new Option(`${fig.label} [${figureUnit(fig.id, f())}]`, fig.id);
      // The load's power exists only with a load.
      if (fig.needs_load && !state.load) { o.disabled = true; o.textContent += " (with a load)"; }
      add.add(o);
    }
  }

  function figureOptions(select) {
    const key = `${Boolean(state.load)}|${state.freq_unit}`;
    if (select.dataset.built === key) return;
    select.dataset.built = key;
    const was = select.value;
    select.replaceChildren(...Object.values(FIGURES).map((fig) => {
      const o = new Option(`${fig.label} [${figureUnit(fig.id, f())}]`, fig.id);
      if (fig.needs_load && !state.load) o.disabled = true;
      return o;
    }));
    if (was) select.value = was;
  }

  /** The aim as the form shows it, from the state. */
  function syncAim() {
    const d = state.design;
    const kind = d.pareto ? "pareto" : d.objective ? Object.keys(d.objective)[0] : "nearest";
    for (const id of ["design-aim-fig", "design-par-x", "design-par-y"]) figureOptions($(id));
    put($("design-aim"), "value", kind);
    put($("design-aim-fig"), "hidden", !(kind === "minimize" || kind === "maximize"));
    put($("design-front"), "hidden", kind !== "pareto");
    if (d.objective) put($("design-aim-fig"), "value", Object.values(d.objective)[0]);
    if (d.pareto) {
      put($("design-par-x-way"), "value", Object.keys(d.pareto.x)[0]);
      put($("design-par-x"), "value", Object.values(d.pareto.x)[0]);
      put($("design-par-y-way"), "value", Object.keys(d.pareto.y)[0]);
      put($("design-par-y"), "value", Object.values(d.pareto.y)[0]);
    }
    const box = (id, v) => { if (document.activeElement !== $(id)) put($(id), "value", v == null ? "" : String(v)); };
    box("design-points", d.pareto?.points);
    box("design-starts", d.starts);
    box("design-seed", d.seed);
  }

  /** The aim from the form's choices. */
  function readAim() {
    const kind = $("design-aim").value;
    edit((d) => {
      const points = d.pareto?.points;
      d.objective = null;
      d.pareto = null;
      if (kind === "minimize" || kind === "maximize") d.objective = { [kind]: $("design-aim-fig").value || "onset_t_h_k" };
      if (kind === "pareto") {
        const x = $("design-par-x").value || "onset_t_h_k";
        let y = $("design-par-y").value || "frequency_hz";
        if (y === x) y = Object.keys(FIGURES).find((k) => k !== x && !(FIGURES[k].needs_load && !state.load));
        d.pareto = { x: { [$("design-par-x-way").value]: x }, y: { [$("design-par-y-way").value]: y }, ...(points ? { points } : {}) };
      }
    });
  }

  /** Every box of the form as the state has it (a box being typed in is left alone). */
  function sync() {
    const live = (id) => document.activeElement?.id === id;
    const keys = JSON.stringify([Object.keys(state.design.variables), Object.keys(state.design.requirements), state.load?.kind, state.freq_unit]);
    if ($("design-form").dataset.rows !== keys) {
      $("design-form").dataset.rows = keys;
      buildVariables();
      buildRequirements();
    }
    const a = store.result("analysis");
    for (const [name, b] of Object.entries(state.design.variables)) {
      const range = rangeOf(name, state, a);
      for (const end of ["from", "to"]) {
        const box = $(`design-v-${name}-${end}`);
        if (!box) continue;
        if (!live(box.id)) put(box, "value", b[end] == null ? "" : num(shown(name, b[end]), 6));
        put(box, "placeholder", range ? num(shown(name, range[end === "from" ? 0 : 1]), 4) : "");
      }
    }
    for (const [fig, b] of Object.entries(state.design.requirements)) {
      for (const end of ["min", "max"]) {
        const box = $(`design-r-${fig}-${end}`);
        if (box && !live(box.id)) put(box, "value", b[end] == null ? "" : num(toShown(fig, b[end], f()), 6));
      }
    }
    syncAim();
    // Every frequency in the page's unit: the table and the front again in the new one.
    if (result && result.unit !== state.freq_unit) {
      result.unit = state.freq_unit;
      show();
    }
    stale();
  }

  function build() {
    // Chosen, then added by its button (a closed list's arrow keys change it at once).
    $("design-add-var-go").addEventListener("click", () => {
      const name = $("design-add-var").value;
      if (!name) return $("design-add-var").focus();
      edit((d) => { d.variables[name] = {}; });
      focusLater(`design-v-${name}-from`);
    });
    $("design-add-req-go").addEventListener("click", () => {
      const fig = $("design-add-req").value;
      if (!fig) return $("design-add-req").focus();
      edit((d) => { d.requirements[fig] = fig === "growth_rate_per_s" ? { min: 0.5 } : {}; });
      focusLater(`design-r-${fig}-min`);
    });
    for (const id of ["design-aim", "design-aim-fig", "design-par-x-way", "design-par-x", "design-par-y-way", "design-par-y"]) {
      $(id).addEventListener("change", readAim);
    }
    // A whole number within the box's limits (the core's), or blank; anything else is marked and
    // not kept.
    const whole = (id, apply) => $(id).addEventListener("change", () => {
      const box = $(id), raw = box.value.trim();
      const v = Number(raw);
      const inside = (box.min === "" || v >= Number(box.min)) && (box.max === "" || v <= Number(box.max));
      if (raw !== "" && !(Number.isInteger(v) && inside)) return box.setAttribute("aria-invalid", "true");
      $(id).removeAttribute("aria-invalid");
      edit((d) => apply(d, raw === "" ? null : v));
    });
    whole("design-starts", (d, v) => { d.starts = v; });
    whole("design-seed", (d, v) => { d.seed = v; });
    whole("design-points", (d, v) => {
      if (!d.pareto) return;
      if (v == null) delete d.pareto.points;
      else d.pareto.points = v;
    });
    $("design-form").addEventListener("submit", (e) => {
      e.preventDefault();
      run();
    });
    for (const id of ["design-cancel", "start-here-cancel"]) $(id).addEventListener("click", () => compute.cancel(LANE));
    $("start-here-form").addEventListener("submit", (e) => {
      e.preventDefault();
      runStartHere();
    });
    $("start-here-margin").placeholder = "0.5";
    $("design-points").placeholder = String(META.limits.design_front_points_default);
    $("design-points").max = String(META.limits.design_front_points_max);
    $("design-starts").placeholder = String(META.limits.design_starts_default);
    $("design-starts").max = String(META.limits.design_starts_max);
    $("design-seed").placeholder = "1";
  }

  /** The machine a search starts from, as its request and the staleness test name it. */
  const machine = () => ({ ...machineOf(state), ...(state.lin_y != null ? { linear: { y_amplitude_m: state.lin_y } } : {}) });

  /** Runs `op` in the design worker with its progress shown; resolves to its answer or null. */
  /**
   * Runs `op` in the design worker with its progress shown in the row of `which` ("design" or
   * "start-here": its status, bar and Cancel); resolves to its answer, or null when cancelled,
   * failed or refused — refused, what was found before is of another problem: `forget()` and its
   * result hidden, the reason shown. Both searches' buttons wait meanwhile; the one pressed keeps
   * the focus.
   */
  async function search(op, body, which, forget) {
    const [status, bar, cancel, go] = ["status", "progress", "cancel", "run"].map((k) => $(`${which}-${k}`));
    const busy = [$("design-run"), $("start-here-run")];
    // The button pressed stays focusable (aria-disabled): the keyboard keeps its place.
    for (const b of busy) b.setAttribute("aria-disabled", "true");
    searching = true;
    cancel.hidden = false;
    bar.hidden = false;
    bar.removeAttribute("value"); // indeterminate until the first report
    status.textContent = "Searching…";
    delete status.dataset.ms;
    const started = performance.now();
    try {
      const r = await compute.call(op, body, LANE, (done, total) => {
        bar.max = total;
        bar.value = done;
        status.textContent = `Searching: ${done} of ${total} solver runs`;
      });
      const ms = performance.now() - started;
      // The time from asking to the answer, for readers of the page's state (the benchmark).
      status.dataset.ms = String(Math.round(ms));
      status.textContent = `Searched in ${num(ms / 1000, 2)} s.`;
      if (r.ok) return r;
      forget();
      $(`${which}-result`).hidden = true;
      status.textContent = "Not searched: refused (below).";
      $(`${which}-error`).textContent = describeError(r.body);
      $(`${which}-error`).hidden = false;
      return null;
    } catch (err) {
      status.textContent = err.name === CANCELLED ? "Cancelled: nothing changed." : `The search did not finish (${err.message}).`;
      return null;
    } finally {
      searching = false;
      for (const b of busy) b.removeAttribute("aria-disabled");
      // Cancel goes away: the focus it had goes back to the button that started the search.
      if (document.activeElement === cancel || document.activeElement === document.body) go.focus();
      cancel.hidden = true;
      bar.hidden = true;
    }
  }

  async function run() {
    if (searching) return;
    $("design-error").hidden = true;
    const blank = Object.entries(state.design.requirements).filter(([, b]) => b.min == null && b.max == null);
    if (blank.length) {
      $("design-error").textContent = `${blank.map(([fig]) => FIGURES[fig].label).join(", ")}: give an “at least”, an “at most” or both (or remove the requirement).`;
      $("design-error").hidden = false;
      return;
    }
    const asked = machine();
    const problem = designSpec(state.design);
    const r = await search("design", { ...asked, ...problem }, "design", () => { result = null; });
    if (!r) return;
    // The problem searched, and the machine it started from, as they were sent.
    result = { body: r.body, asked: JSON.stringify(asked), from: asked, problem, problemKey: JSON.stringify(problem), unit: state.freq_unit, bounds: boundsText(problem) };
    show();
  }

  async function runStartHere() {
    if (searching) return;
    $("start-here-error").hidden = true;
    const asked = machineOf(state);
    const raw = $("start-here-margin").value.trim();
    const body = { ...asked, ...(raw !== "" ? { margin_per_s: Number(raw) } : {}) };
    const r = await search("start-here", body, "start-here", () => { starting = null; });
    if (!r) return;
    starting = { body: r.body, asked: JSON.stringify(asked) };
    showStartHere();
  }

  /** Results of an engine no longer the one shown are said to be so, and dimmed. */
  function stale() {
    // The engine shown: the one searched from, one of the designs listed (opened), or another.
    const mark = (res, box, note, now, rows, list, problem) => {
      const open = list.map(isOpen);
      [...$(rows).querySelectorAll("tr:not(.group)")].forEach((tr, i) => {
        const v = String(Boolean(open[i]));
        if (tr.dataset.open !== v) tr.dataset.open = v;
      });
      if (res) res.open = open.indexOf(true);
      const engine = Boolean(res) && res.asked !== JSON.stringify(now) && !open.some(Boolean);
      const asked = Boolean(res) && problem !== undefined && res.problemKey !== problem;
      if ($(box).classList.contains("stale") !== (engine || asked)) $(box).classList.toggle("stale", engine || asked);
      put($(note), "hidden", !(engine || asked));
      put($(note), "textContent", [
        asked ? "The problem has changed since these were found: press Design to search for it." : "",
        engine ? "These were found from the engine as it was when they were searched; it has changed since. The changes listed are from that engine: search again to start from this one." : "",
      ].filter(Boolean).join(" "));
    };
    mark(result, "design-result", "design-stale", machine(), "design-rows", result ? listed() : [], JSON.stringify(designSpec(state.design)));
    mark(starting, "start-here-result", "start-here-stale", machineOf(state), "start-here-rows", starting ? [...starting.body.single, ...starting.body.pairs] : []);
    const running = store.result("analysis")?.running;
    put($("start-here-opened"), "textContent", starting?.open >= 0 ? `Change ${starting.open + 1} is open: the engine now ${running ? "runs" : "stalls"} at this T_h.` : "");
    const open = result?.plotted?.findIndex(isOpen) ?? -1;
    front?.mark(open);
    put($("start-here-run"), "textContent", store.result("analysis")?.running ? "What would stall it here" : "Start it here");
  }

  /** Whether the engine shown is design `c` (opened from the list). */
  function isOpen(c) {
    const now = currentParams(state);
    if (!Object.entries(c.params).every(([k, v]) => now[k] === v)) return false;
    const load = checkedLoad(c.load);
    return JSON.stringify(Object.entries(load ?? {}).sort()) === JSON.stringify(Object.entries(state.load ?? {}).sort());
  }

  /** The designs the table lists: the front's, where there is one, or the candidates. */
  const listed = () => (result.body.front?.length ? result.body.front : result.body.candidates);

  /** A design's cells: each variable with its change, each requirement met or not, the aim. */
  function rowOf(c, base, i) {
    const tr = el("tr");
    const ok = Object.values(c.requirements).every((m) => m.met);
    tr.dataset.feasible = String(ok);
    tr.append(el("th", { scope: "row", textContent: `${i + 1} ${ok ? "✓" : "✗"}`, title: ok ? "meets every requirement" : "misses a requirement" }));
    const actions = el("td", { className: "actions" });
    actions.append(
      button("Open", `Open design ${i + 1}`, () => open(c)),
      " ",
      button("Pin as A", `Pin design ${i + 1} as A`, () => pin(c)),
    );
    tr.append(actions);
    for (const [name, v] of Object.entries(c.variables)) {
      const td = cell(fieldText(name, v));
      td.append(el("span", { className: "change", textContent: ` ${change(baseValue(name, base), v)}` }));
      tr.append(td);
    }
    for (const [fig, m] of Object.entries(c.requirements)) {
      tr.append(cell(m.value == null ? "none" : `${num(toShown(fig, m.value, f()), 4)} ${m.met ? "✓" : "✗"}`, m.met ? "met" : "miss"));
    }
    const aim = aimFigures();
    for (const fig of aim) {
      const v = c.figures[fig];
      tr.append(cell(v == null ? "none" : `${num(toShown(fig, v, f()), 4)}`));
    }
    return tr;
  }

  /** The figures the aim names (beside the requirements' own). */
  function aimFigures() {
    const { body: b, problem } = result;
    const aims = [problem.objective, problem.pareto?.x, problem.pareto?.y].filter(Boolean).map((o) => Object.values(o)[0]);
    return [...new Set(aims)].filter((fig) => !(fig in (b.best?.requirements ?? {})));
  }

  /** The value a variable had in the design searched from (`base`: its full parameters). */
  function baseValue(name, base) {
    return name.startsWith("load.") ? result.from.load?.[name.slice(5)] : base[name];
  }

  function show() {
    const b = result.body;
    $("design-result").hidden = false;
    const msg = $("design-message");
    const named = (list) => list.map((fig) => FIGURES[fig]?.label ?? fig).join(", ");
    const n = b.candidates.filter((c) => Object.values(c.requirements).every((m) => m.met)).length;
    msg.dataset.state = b.feasible ? "ok" : "warn";
    const searched = `Searched ${result.bounds} from ${b.starts} starts (seed ${b.seed}), ${b.evaluations} machines evaluated.`;
    const aims = result.problem.pareto && [result.problem.pareto.x, result.problem.pareto.y].map((o) => `the ${"minimize" in o ? "least" : "most"} ${FIGURES[Object.values(o)[0]].label}`);
    msg.textContent = b.feasible && b.front?.length
      ? `${b.front.length} designs on the front between ${aims[0]} and ${aims[1]}, each meeting every requirement; none is better than another in both. ${searched}`
      : b.feasible
      ? `${n === 1 ? "1 design meets" : `${n} distinct designs meet`} every requirement${n === 1 ? "" : ", the best first"}${b.binding.length ? `; what limits it: ${named(b.binding)}` : ""}. ${searched}`
      : b.best
        ? `No design within the bounds meets every requirement. ${conflictText(b)}The nearest miss: ${shortfall(b.best)}. ${searched}`
        : `${b.reason ?? "No design could be analysed."} ${searched}`;
    const head = el("tr");
    head.append(el("th", { scope: "col", textContent: "design" }));
    head.append(el("th", { scope: "col" }, el("span", { className: "visually-hidden", textContent: "actions" })));
    const first = listed()[0];
    for (const name of Object.keys(first?.variables ?? {})) head.append(el("th", { scope: "col", textContent: `${described(name)?.symbol ?? name}${shownUnit(name) ? ` [${shownUnit(name)}]` : ""}` }));
    for (const fig of Object.keys(first?.requirements ?? {})) head.append(el("th", { scope: "col", textContent: `${FIGURES[fig].label} [${figureUnit(fig, f())}]` }));
    for (const fig of first ? aimFigures() : []) head.append(el("th", { scope: "col", textContent: `${FIGURES[fig].label} [${figureUnit(fig, f())}]` }));
    $("design-head").replaceChildren(head);
    $("design-rows").replaceChildren(...listed().map((c, i) => rowOf(c, b.params, i)));
    showFront();
    stale();
  }

  function showFront() {
    const b = result.body, p = result.problem.pareto;
    const box = $("design-front-box");
    // No design meets the requirements: no front to draw (the message says so).
    box.hidden = !b.front?.length;
    if (!b.front?.length) return;
    if (!front) {
      front = createFront($("plot-front"), {
        tooltip: tip,
        onOpen: (i) => open(result.plotted[i]),
        describe: (i) => `Design ${result.body.front.indexOf(result.plotted[i]) + 1}\n${describeDesign(result.plotted[i])}`,
      });
    }
    const [fx, fy] = [p.x, p.y].map((o) => Object.values(o)[0]);
    const val = (c, fig) => toShown(fig, c.figures[fig], f());
    const pts = b.front.filter((c) => c.figures[fx] != null && c.figures[fy] != null);
    result.plotted = pts;
    front.update(pts.map((c) => val(c, fx)), pts.map((c) => val(c, fy)), {
      x: `${FIGURES[fx].label}  [${figureUnit(fx, f())}]`,
      y: `${FIGURES[fy].label}  [${figureUnit(fy, f())}]`,
    });
    $("front-summary").textContent = pts.length
      ? `Pareto front of ${pts.length} designs: ${FIGURES[fx].label} from ${num(val(pts[0], fx), 4)} to ${num(val(pts.at(-1), fx), 4)} ${figureUnit(fx, f())}, ${FIGURES[fy].label} from ${num(val(pts[0], fy), 4)} to ${num(val(pts.at(-1), fy), 4)} ${figureUnit(fy, f())}.`
      : "No design meets the requirements: the front is empty.";
  }

  /** Which requirements cannot be met even alone, and which pairs cannot be met together. */
  function conflictText(b) {
    const req = (fig) => `${FIGURES[fig].label} ${bandText(fig, result.problem.requirements[fig], state.freq_unit)}`;
    const alone = b.unmet_alone.length ? `Not met by any design even alone: ${b.unmet_alone.map(req).join(", ")}. ` : "";
    const pairs = b.conflicts.length ? `Each met alone, but not together: ${b.conflicts.map(([x, y]) => `${req(x)} with ${req(y)}`).join("; ")}. ` : "";
    return alone + pairs;
  }

  /** What a design misses, in the page's units: "Onset T_h reaches 347.9 K, 17.9 K short of ≤ 330 K". */
  function shortfall(c) {
    return Object.entries(c.requirements).filter(([, m]) => !m.met).map(([fig, m]) => {
      const u = figureUnit(fig, f()), v = (x) => num(toShown(fig, x, f()), 4);
      const reach = m.value == null ? "has no value" : `reaches ${v(m.value)} ${u}`;
      const side = m.max != null && m.value > m.max ? "above" : "below";
      const off = m.slack == null ? " for" : `, ${num(Math.abs(toShown(fig, m.slack, f())), 3)} ${u} ${side}`;
      return `${FIGURES[fig].label} ${reach}${off} ${bandText(fig, m, state.freq_unit)}`;
    }).join("; ");
  }

  /** A design in words: its variables and its figures. */
  function describeDesign(c) {
    const vars = Object.entries(c.variables).map(([name, v]) => `${described(name)?.symbol ?? name} = ${fieldText(name, v)}`);
    const figs = Object.entries(c.figures).filter(([, v]) => v != null).map(([fig, v]) => `${FIGURES[fig]?.label ?? fig}: ${num(toShown(fig, v, f()), 4)} ${figureUnit(fig, f())}`);
    return [...vars, ...figs].join("\n");
  }

  function showStartHere() {
    const b = starting.body;
    $("start-here-result").hidden = false;
    const wants = b.running ? "stall it" : "start it";
    const total = b.single.length + b.pairs.length;
    $("start-here-message").textContent = total
      ? `At this T_h the engine ${b.running ? "runs" : "stalls"} (growth ${num(b.growth_rate_per_s, 3)} 1/s). The smallest changes that ${wants} to a growth rate of ${num(b.target_per_s, 3)} 1/s: of one parameter, then of two, each ranked by size (the log change, √Σ ln(new/old)²; over its width for a range from zero).`
      : `No change of one or two parameters within their ranges would ${wants} to a growth rate of ${num(b.target_per_s, 3)} 1/s.`;
    const group = (words) => {
      const tr = el("tr", { className: "group" });
      tr.append(el("th", { scope: "rowgroup", colSpan: 4, textContent: words }));
      return tr;
    };
    const rows = [...b.single.map((c) => ["one", c]), ...b.pairs.map((c) => ["two", c])].map(([kind, c], i) => {
      const words = Object.entries(c.to).map(([name, v]) => `${described(name)?.symbol ?? name} ${fieldText(name, c.from[name])} → ${fieldText(name, v)} (${change(c.from[name], v)})`).join(", ");
      const tr = el("tr");
      tr.dataset.kind = kind;
      tr.append(cell(words), cell(num(c.distance, 3)), cell(`${num(c.growth_rate_per_s, 3)} 1/s`));
      const actions = el("td");
      actions.append(button("Open", `Open change ${i + 1}`, () => open(c)), " ", button("Pin as A", `Pin change ${i + 1} as A`, () => pin(c)));
      tr.append(actions);
      return tr;
    });
    const ones = rows.filter((tr) => tr.dataset.kind === "one"), twos = rows.filter((tr) => tr.dataset.kind === "two");
    $("start-here-rows").replaceChildren(
      ...(ones.length ? [group("One parameter"), ...ones] : []),
      ...(twos.length ? [group("Two parameters"), ...twos] : []),
    );
    stale();
  }

  return {
    build,
    sync,
    /** Whether a design was searched for (the handout prints one line for none). */
    ran: () => result !== null,
    /** The designs found, for the CSV export: variables, figures, whether each meets them. */
    csv: () => {
      if (!result) return null;
      const c0 = listed()[0];
      if (!c0) return null;
      const vars = Object.keys(c0.variables), figs = Object.keys(c0.figures);
      return [["design", "meets_all", ...vars, ...figs, "distance"],
        ...listed().map((c, i) => [i + 1, Object.values(c.requirements).every((m) => m.met), ...vars.map((v) => c.variables[v]), ...figs.map((k) => c.figures[k] ?? ""), c.distance])];
    },
  };
}
