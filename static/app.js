// The dashboard: sliders and boxes change the one state object; every change asks the core for a
// new analysis — in this browser by its WebAssembly module, or on the server — and redraws the
// readouts and plots from it. A value the core refuses is marked where it was typed, and every
// figure that no longer matches the inputs says so until they are valid again.

import { createRequester, describeError } from "./js/api.js";
import { CORE_MODULES, MAIN_PARAMS, META, PARAMS, PARAM_NAMES, PRESETS } from "./js/boot.js";
import { createCompute } from "./js/compute.js";
import { numberField } from "./js/dom.js";
import { downloadCsv, downloadJson, pngBlob, save } from "./js/export.js";
import { createFitPanel } from "./js/fitpanel.js";
import { createHistory } from "./js/history.js";
import { createFollower, createPresenter } from "./js/live.js";
import { atScale, hide } from "./js/plot/kit.js";
import { createBode, describeBode } from "./js/plot/bode.js";
import { createLocus, describeLocus } from "./js/plot/locus.js";
import { createDesignMap, describeMap } from "./js/plot/map.js";
import { createNyquist, describeNyquist } from "./js/plot/nyquist.js";
import { qrSvg } from "./js/qr.js";
import { createSimPanel } from "./js/simpanel.js";
import {
  PLOTS, analysisBody, applyView, createState, currentParams, engineOf,
  fromQuery, setParam, simOptions, toQuery, viewOf,
} from "./js/state.js";
import { createLoadCurve, createPV, createTraces } from "./js/timeplots.js";
import { createHarmonicPanel, createHistogram, createMonteCarloPanel, createTornado } from "./js/uncertainty.js";
import { num, paramText, shown, shownUnit, toStep, units } from "./js/units.js";

const $ = (id) => document.getElementById(id);
const state = createState();
const presets = PRESETS;
let plots = null;
let last = null; // the last analysis drawn (of the last valid inputs)
let pinned = null; // A's analysis, when a configuration is pinned
let redraws = 0;
let compute = null; // compute.js: where the numbers come from
let ranges = null; // each parameter's shown range, from the last analysis
/** Values typed that the page or the core refused: name -> {raw, reason}. */
const invalid = {};
let failure = null; // why the last analysis did not arrive (a failed request), or null
let gesture = null; // the slider being dragged, if any
let lastChanged = null; // the parameter changed last: the one a refusal without a field is about
let presenter = null; // live.js: this page presenting a live session
let follower = null; // live.js: this page following one
let applyingLive = false; // a state received from the presenter is being applied

// A saved configuration the page was opened with (/c/{id}), or null.
const savedEl = document.getElementById("saved-config");
const saved = savedEl ? JSON.parse(savedEl.dataset.json) : null;
// The live session this page follows (/live/{code}), or null.
const liveEl = document.getElementById("live-session");
const liveSession = liveEl ? { code: liveEl.dataset.code, ended: liveEl.dataset.ended } : null;

const f = () => units(state.freq_unit);

// ------------------------------------------------------------------ theme

function applyTheme(theme) {
  document.documentElement.dataset.theme = theme;
  $("theme").textContent = theme === "dark" ? "Light" : "Dark";
  $("theme").setAttribute("aria-pressed", String(theme === "dark"));
}
const savedTheme = localStorage.getItem("stirling-theme");
applyTheme(savedTheme ?? (matchMedia("(prefers-color-scheme: dark)").matches ? "dark" : "light"));

// ------------------------------------------------------------------ controls

const fmtInput = (v) => String(Number(v.toPrecision(6)));
/** Every parameter, the ones with sliders first. */
const ORDER = [...MAIN_PARAMS, ...PARAM_NAMES.filter((n) => !MAIN_PARAMS.includes(n))];

/** The box where a field is typed, by the name the core gives its problems. */
function boxFor(field) {
  if (PARAMS[field]) return MAIN_PARAMS.includes(field) ? $(`n-${field}`) : $(`p-${field}`);
  if (field.startsWith("sim.alternator.")) return $(`alt-${field.slice(15)}`);
  if (field.startsWith("sim.")) return $(`sim-${field.slice(4)}`);
  if (field === "linear.y_amplitude_m") return $("lin-y");
  return null;
}

/** Marks a box refused, with the reason beside it (tied to it for assistive technology). */
function markInvalid(box, reason) {
  if (!box) return;
  box.setAttribute("aria-invalid", "true");
  let msg = document.getElementById(`${box.id}-error`);
  if (!msg) {
    msg = document.createElement("span");
    msg.id = `${box.id}-error`;
    msg.className = "field-error";
    box.closest(".num")?.after(msg);
  }
  msg.textContent = reason;
  box.setAttribute("aria-describedby", msg.id);
}

function clearInvalid(box) {
  if (!box) return;
  box.removeAttribute("aria-invalid");
  box.removeAttribute("aria-describedby");
  document.getElementById(`${box.id}-error`)?.remove();
}

function buildControls() {
  const sliders = $("sliders");
  sliders.replaceChildren();
  const others = $("other-params");
  others.replaceChildren();
  for (const name of ORDER) {
    const meta = PARAMS[name];
    if (MAIN_PARAMS.includes(name)) {
      const wrap = document.createElement("div");
      wrap.className = "slider";
      wrap.innerHTML = `
        <label for="s-${name}"><span class="name"></span><span class="hint"></span></label>
        <div class="row">
          <input type="range" id="s-${name}" disabled>
          <span class="num"><input type="text" id="n-${name}" inputmode="decimal" autocomplete="off"><span class="unit"></span></span>
        </div>
        <div class="marks"><span class="lo"></span><span class="hi"></span></div>`;
      wrap.querySelector(".name").textContent = meta.label;
      wrap.querySelector(".unit").textContent = meta.display_unit;
      wrap.querySelector(`#n-${name}`).setAttribute("aria-label", `${meta.label} in ${meta.display_unit}`);
      sliders.append(wrap);
      const range = wrap.querySelector(`#s-${name}`);
      const box = wrap.querySelector(`#n-${name}`);
      range.addEventListener("input", () => slide(name, Number(range.value)));
      range.addEventListener("change", () => settle());
      box.addEventListener("change", () => commitBox(name, box));
    } else {
      const { label, num: field, box } = numberField(`p-${name}`, name, meta.display_unit);
      box.type = "text";
      const small = document.createElement("small");
      small.textContent = meta.label;
      label.append(small);
      box.addEventListener("change", () => commitBox(name, box));
      others.append(label, field);
    }
  }
  buildDock();
  applyRanges();
  syncControls();
}

/** A slider moved (the main one or the dock's): one step of a drag. */
function slide(name, shownValue) {
  if (gesture !== `drag:${name}`) {
    gesture = `drag:${name}`;
    holdViews();
  }
  change(name, shownValue / PARAMS[name].display_scale, gesture);
}

/** The sliders' tracks: each main parameter's shown range, as the core gives it for this engine. */
function applyRanges() {
  if (!ranges) return;
  for (const name of MAIN_PARAMS) {
    const r = ranges[name], scale = PARAMS[name].display_scale;
    const range = $(`s-${name}`);
    if (!range || !r) continue;
    const [min, max, step] = [r.from * scale, r.to * scale, r.step * scale].map((v) => String(Number(v.toPrecision(12))));
    if (range.min !== min || range.max !== max || range.step !== step) {
      Object.assign(range, { min, max, step });
      const marks = range.closest(".slider");
      marks.querySelector(".lo").textContent = min;
      marks.querySelector(".hi").textContent = `${max} ${PARAMS[name].display_unit}`;
    }
    range.disabled = false;
    // A track set after the value clamps it: the thumb goes back to the value now.
    if (document.activeElement !== range) range.value = String(currentParams(state)[name] * scale);
  }
  syncDock();
}

/** A number box: what cannot be read as a number is refused here; the core checks the rest. */
function commitBox(name, box) {
  const raw = box.value.trim();
  const v = Number(raw);
  if (raw === "" || !Number.isFinite(v)) {
    invalid[name] = { raw: box.value, reason: raw === "" ? "enter a number" : "must be a number" };
    markInvalid(box, invalid[name].reason);
    showStale();
    return;
  }
  delete invalid[name];
  clearInvalid(box);
  change(name, v / PARAMS[name].display_scale);
}

function syncControls() {
  const params = currentParams(state);
  for (const name of PARAM_NAMES) {
    const meta = PARAMS[name];
    const v = params[name] * meta.display_scale;
    const box = MAIN_PARAMS.includes(name) ? $(`n-${name}`) : $(`p-${name}`);
    // A refused value stays in its box, as typed, until it is corrected.
    if (box && document.activeElement !== box && !(name in invalid)) box.value = fmtInput(v);
    if (MAIN_PARAMS.includes(name)) {
      const range = $(`s-${name}`);
      if (document.activeElement !== range && ranges) range.value = String(v);
      range.closest(".slider").querySelector(".hint").textContent = name in state.overrides ? "changed" : "";
    }
  }
  // The handout's list of every parameter (shown only in print, where the boxes are not).
  $("print-params").replaceChildren(...ORDER.map((n) => Object.assign(document.createElement("li"), {
    textContent: paramText(n, params[n]) + (n in state.overrides ? " (changed)" : ""),
  })));
  $("preset").value = state.preset;
  $("locus-param").value = state.locus;
  $("map-x").value = state.map_x;
  $("map-y").value = state.map_y;
  const pressed = (sel, v) => { for (const b of document.querySelectorAll(sel)) b.setAttribute("aria-pressed", String(b.dataset[Object.keys(b.dataset)[0]] === v)); };
  pressed("button[data-color]", state.map_color);
  pressed("button[data-view]", state.nyquist);
  pressed("button[data-unit]", state.freq_unit);
  pressed("button[data-figure]", state.sensitivity);
  for (const b of document.querySelectorAll("#tornado .bar")) b.setAttribute("aria-pressed", String(b.dataset.param === state.locus));
  $("pin").setAttribute("aria-pressed", String(state.compare !== null));
  $("pin").textContent = state.compare ? "Pin again as A" : "Pin as A";
  $("undo").disabled = !undoHistory.canUndo;
  $("redo").disabled = !undoHistory.canRedo;
  simPanel.sync();
  fitPanel.sync();
  mcPanel.sync();
  syncDock();
  const p = presets.find((x) => x.id === state.preset);
  const prov = $("provenance");
  prov.replaceChildren();
  if (p) {
    if (p.provenance === "reconstructed") {
      const badge = document.createElement("span");
      badge.className = "badge";
      badge.textContent = "reconstructed";
      prov.append(badge, `The paper publishes ${p.given_in_paper.join(", ")}; ${p.reconstructed.join(", ")} are reconstructed to reproduce its four figures.`);
    } else {
      prov.textContent = p.description;
    }
  }
}

// ------------------------------------------------------------------ the phone's dock

/** On a phone: the status and the slider in use, pinned above whatever plot is on screen. */
function buildDock() {
  const sel = $("dock-param");
  sel.replaceChildren(...MAIN_PARAMS.map((n) => new Option(PARAMS[n].symbol, n)));
  sel.value = MAIN_PARAMS[0];
  sel.onchange = () => syncDock();
  const range = $("dock-range");
  range.oninput = () => slide(sel.value, Number(range.value));
  range.onchange = () => settle();
}

function syncDock() {
  const name = $("dock-param").value;
  const main = $(`s-${name}`), range = $("dock-range");
  if (!main || !name) return;
  Object.assign(range, { min: main.min, max: main.max, step: main.step, disabled: main.disabled });
  if (document.activeElement !== range) range.value = main.value;
  $("dock-value").textContent = `${num(Number(main.value))} ${PARAMS[name].display_unit}`;
}

// ------------------------------------------------------------------ changes and history

const undoHistory = createHistory(
  () => ({ preset: state.preset, presetParams: state.presetParams, overrides: { ...state.overrides } }),
  (s) => {
    state.preset = s.preset;
    state.presetParams = s.presetParams;
    state.overrides = { ...s.overrides };
    for (const n of Object.keys(invalid)) delete invalid[n];
    showPresetSummary();
    buildControls();
    update();
  },
);

/** Before a change of the engine the user makes: one step of history; a follower explores. */
function userChange(g = null) {
  if (follower && !applyingLive) follower.explore();
  undoHistory.before(g);
}

function change(name, value, g = null) {
  lastChanged = name;
  userChange(g);
  setParam(state, name, value);
  if (MAIN_PARAMS.includes(name) && !g) $("dock-param").value = name;
  update(g);
}

function update(g = null) {
  writeUrl();
  syncControls();
  showSavedBanner();
  requestAnalysis(g);
  requestSimulation(g);
  refreshMap(g);
  markSweepStale();
  requestUncertainty(g);
}

/** A drag ended: views follow the data again, the map is computed in full, history steps on. */
function settle() {
  gesture = null;
  undoHistory.end();
  releaseViews();
  refreshMap(null);
  requestSimulation(null);
  requestUncertainty(null);
}

function holdViews() {
  plots?.locus.view.hold();
  plots?.nyquist.view.hold();
  plots?.bode.hold();
}

function releaseViews() {
  plots?.locus.view.release();
  plots?.nyquist.view.release();
  plots?.bode.release();
}
addEventListener("pointerup", () => gesture && settle());

/** The analysis of the state now: computed here and drawn at once, or asked of the server. */
function requestAnalysis(g) {
  if (!compute) return;
  if (compute.now) {
    const r = compute.now("analysis", analysisBody(state));
    if (r.ok) showAnalysis(r.body);
    else showError(r.body);
  } else {
    analyzer.request(analysisBody(state), g);
  }
}

// ------------------------------------------------------------------ visibility

/** Runs `onShow` whenever `el` comes near the screen; `near(el)` says whether it is now. */
const nearScreen = new Map();
function watchNear(el, onShow) {
  new IntersectionObserver(([e]) => {
    nearScreen.set(el, e.isIntersecting);
    if (e.isIntersecting) onShow();
  }, { rootMargin: "300px" }).observe(el);
}
const near = (el) => nearScreen.get(el) === true;

// ------------------------------------------------------------------ the simulation

// The simulation runs only while its panel is on (or near) the screen, and follows a drag once it
// pauses (SIM_SETTLE_MS without input), so that each redraw of the analysis gets the machine
// first while the thumb moves. Off screen, it is run when the panel comes into view.
const SIM_SETTLE_MS = 120;
let simTimer = null;
let simStale = true;
const simPanelEl = $("panel-sim");
function requestSimulation(g) {
  clearTimeout(simTimer);
  simStale = true;
  if (!simulator || !near(simPanelEl) || Object.keys(invalid).length) return;
  const run = () => {
    simStale = false;
    simulator.request(simBody());
    // The prediction of the same limit cycle, in the same lane after it.
    balancer.request({ ...simBody(), harmonics: META.limits.harmonics_default });
  };
  if (g) simTimer = setTimeout(run, SIM_SETTLE_MS);
  else run();
}

/** The load sweep's body: the engine and the simulation options. */
const sweepBody = () => ({ ...engineOf(state), sim: simOptions(state) });
/** The simulation's: the same, and the stroke for the linear power when one is chosen. */
const simBody = () => ({
  ...sweepBody(),
  ...(state.lin_y != null ? { linear: { y_amplitude_m: state.lin_y } } : {}),
});

// ------------------------------------------------------------------ URL and banner

/** The saved record's view, the base its unsaved variants are written against (read once). */
let savedBaseState = null;
function savedBase() {
  if (!savedBaseState) {
    savedBaseState = createState();
    applyView(savedBaseState, saved.view);
    savedBaseState.preset = false;
  }
  return savedBaseState;
}

/** The address bar holds the view: on /c/{id} only what differs from the saved record. */
function writeUrl() {
  presenter?.publish();
  // A follower's address stays the session's while it follows.
  if (follower && !follower.exploring) {
    window.history.replaceState(null, "", location.pathname);
    return;
  }
  let q = saved ? toQuery(state, savedBase()) : toQuery(state);
  if (compute && !compute.local && compute.forced) q += `${q ? "&" : ""}compute=server`;
  window.history.replaceState(null, "", q ? `${location.pathname}?${q}` : location.pathname);
}

function showSavedBanner() {
  const banner = $("saved-banner");
  if (!saved) return;
  banner.hidden = false;
  banner.replaceChildren();
  const strong = document.createElement("strong");
  strong.textContent = saved.name;
  const date = new Date(saved.created_at);
  const variant = Object.keys(state.overrides).length > 0 || toQuery(state, savedBase()) !== "";
  banner.append(
    variant ? "Unsaved variant of the saved configuration " : "Saved configuration ",
    strong,
    `, saved ${date.toLocaleString(undefined, { dateStyle: "medium", timeStyle: "short" })}.`,
  );
  if (saved.note) {
    const note = document.createElement("span");
    note.className = "note";
    note.textContent = ` ${saved.note}`;
    banner.append(note);
  }
  if (variant) banner.append(" The saved record is unchanged; Save & share to keep this variant.");
}

// ------------------------------------------------------------------ readouts

/** Why the engine runs or stalls, in words and numbers: which of the paper's levers says so. */
function reasons(a) {
  const [th, b, bp] = a.critical.details;
  const p = a.params;
  const out = { against: [], for: [] };
  const judge = (d, name) => {
    if (d.value == null || d.runs_above == null) return;
    const v = p[name], c = d.value;
    const runsHere = d.runs_above ? v > c : v < c;
    const word = v > c ? "above" : "below";
    const what = name === "t_h" ? "the onset" : "the critical";
    const crit = `${num(shown(name, c), 4)}${name === "t_h" ? ` ${shownUnit(name)}` : ""}`;
    (runsHere ? out.for : out.against).push(`${paramText(name, v)} is ${word} ${what} ${crit}`);
  };
  judge(th, "t_h");
  judge(bp, "b_p");
  judge(b, "b");
  return out;
}

const dash = (why) => ({ text: "—", why });

function setReadout(id, value) {
  const el = $(id);
  el.replaceChildren();
  if (typeof value === "string") {
    el.textContent = value;
    el.removeAttribute("title");
    return;
  }
  el.append(value.text);
  const small = document.createElement("small");
  small.className = "why";
  small.textContent = value.why;
  el.append(small);
}

let lastRunning = null;
function showAnalysis(a) {
  last = a;
  failure = null;
  // The inputs the core took are valid again: clear what it had refused.
  for (const name of Object.keys(invalid)) {
    if (a.params[name] === currentParams(state)[name] && invalid[name].fromCore) {
      delete invalid[name];
      clearInvalid(boxFor(name));
    }
  }
  if (JSON.stringify(a.ranges) !== JSON.stringify(ranges)) {
    ranges = a.ranges;
    applyRanges();
  }
  $("error").hidden = true;
  const status = $("status");
  status.dataset.state = a.running ? "running" : "stalled";
  const r = reasons(a);
  status.querySelector(".word").textContent = a.marginal ? "ON THE EDGE" : a.running ? "RUNNING" : "STALLED";
  // Running: the paper's two levers that say so (T_h over the onset, b_p under its critical value).
  const why = a.running
    ? (r.for.length ? r.for.slice(0, 2).join("; ") : `${a.rhp_poles} poles in the right half-plane`)
    : (r.against.length ? r.against.join("; ") : a.marginal ? "a pole pair is on the imaginary axis" : "every pole decays");
  status.querySelector(".why").textContent = why;
  const dock = $("dock-status");
  dock.dataset.state = status.dataset.state;
  dock.textContent = `${status.querySelector(".word").textContent}: ${why}`;
  if (lastRunning !== null && lastRunning !== a.running) {
    $("announce").textContent = `The engine ${a.running ? "now runs" : "stalls"}: ${why}.`;
  }
  lastRunning = a.running;
  const fr = f();
  setReadout("r-frequency", fr.freqText(a.w_rad_s));
  setReadout("r-measured", a.preset.measured_frequency_hz != null && a.preset.id === state.preset
    ? fr.hzText(a.preset.measured_frequency_hz)
    : dash("not measured for this engine"));
  $("r-measured").title = "measured on the real Sunpower B-10B (the paper)";
  setReadout("r-growth", `${a.growth_rate_per_s >= 0 ? "+" : ""}${a.growth_rate_per_s.toFixed(2)} 1/s`);
  const m = a.margins;
  setReadout("r-gm", m.gain_margin_db == null ? dash("no loop-gain scaling changes whether it runs") : `${m.gain_margin_db.toFixed(2)} dB`);
  setReadout("r-pm", m.phase_margin_deg == null ? dash("|L| never crosses 0 dB") : `${m.phase_margin_deg.toFixed(2)} °`);
  const iv = m.running_gain_interval_db;
  setReadout("r-interval", iv
    ? `${iv.lower_db == null ? "−∞" : iv.lower_db.toFixed(2)} … ${iv.upper_db == null ? "+∞" : `+${iv.upper_db.toFixed(2)}`}`
    : dash("stalled at 0 dB"));
  const [th, b, bp] = a.critical.details;
  setReadout("r-onset", a.onset_t_h_k == null ? dash(th.reason ?? "no onset in the range searched") : `${shown("t_h", a.onset_t_h_k).toFixed(1)} ${shownUnit("t_h")}`);
  setReadout("r-bp", a.critical.b_p == null ? dash(bp.reason ?? "no critical value") : `${a.critical.b_p.toFixed(3)} ${shownUnit("b_p")}`);
  setReadout("r-b", a.critical.b == null ? dash(b.reason ?? "no critical value") : `${a.critical.b.toFixed(1)} ${shownUnit("b")}`);
  const n = a.nyquist;
  setReadout("r-nyquist", `N=${n.encirclements_cw} P=${n.open_loop_rhp_poles} Z=${n.predicted_rhp_poles}${n.consistent ? " ✓" : " ≠ eig"}`);
  $("r-nyquist").title = n.note ?? "Z = N + P agrees with the eigenvalues";
  drawAnalysis();
  fitPanel.hint(a);
  showCompare();
  showStale();
  redraws += 1;
  document.body.dataset.redraws = String(redraws);
}

function drawAnalysis() {
  if (!last || !plots) return;
  const a = last;
  plots.locus.update(a, pinned);
  plots.bode.update(a, pinned);
  plots.nyquist.update(a, pinned);
  plots.map.mark(a.params);
  drawCloud();
  drawDescribing();
  $("locus-summary").textContent = describeLocus(a, state.freq_unit);
  $("bode-summary").textContent = describeBode(a, state.freq_unit);
  $("nyq-count").textContent = describeNyquist(a);
}

/** A request that failed, or values the core refused: named where they were typed. */
function showError(err) {
  let fields = err.fields ?? [];
  // "Numerically ill-conditioned" names no field: it is about the value just typed.
  if (!fields.length && lastChanged && /ill-conditioned/.test(err.error ?? "")) {
    fields = [{ field: lastChanged, reason: err.error }];
  }
  const unplaced = [];
  for (const p of fields) {
    const box = boxFor(p.field);
    if (box && PARAMS[p.field]) {
      invalid[p.field] = { raw: box.value, reason: p.reason, fromCore: true };
      markInvalid(box, p.reason);
    } else {
      unplaced.push(p);
    }
  }
  if (!fields.length) failure = err.error;
  // The state goes back to the last values the core took; the boxes keep what was typed.
  if (last) {
    for (const p of fields) {
      if (PARAMS[p.field]) setParam(state, p.field, last.params[p.field]);
    }
    writeUrl();
    syncControls();
  }
  const e = $("error");
  e.hidden = unplaced.length === 0 && fields.length > 0;
  e.textContent = unplaced.length ? describeError({ ...err, fields: unplaced }) : err.error;
  showStale();
}

/** Marks every figure that no longer matches the inputs, and says what it shows instead. */
function showStale() {
  const refused = Object.keys(invalid);
  const stale = refused.length > 0 || failure !== null;
  document.body.classList.toggle("stale", stale);
  const note = $("stale");
  note.hidden = !stale;
  if (!stale) return;
  if (!last) {
    note.textContent = failure ? `No figures yet: ${failure}` : "No figures yet: correct the marked values.";
    return;
  }
  const shownValues = refused.map((n) => paramText(n, last.params[n])).join(", ");
  note.textContent = failure
    ? `Not current: ${failure} Showing the last values computed.`
    : `Not current: showing the last valid values (${shownValues}) until the marked ${refused.length === 1 ? "value is" : "values are"} corrected.`;
}

// ------------------------------------------------------------------ compare A and B

const COMPARE_ROWS = [
  ["Frequency", (a) => f().freq(a.w_rad_s), () => f().unit, 3],
  ["Growth rate", (a) => a.growth_rate_per_s, () => "1/s", 3],
  ["Gain margin", (a) => a.margins.gain_margin_db, () => "dB", 2],
  ["Phase margin", (a) => a.margins.phase_margin_deg, () => "°", 2],
  ["Onset T_h", (a) => a.onset_t_h_k, () => "K", 2],
  ["Critical b_p", (a) => a.critical.b_p, () => "N·s/m", 3],
  ["Critical b", (a) => a.critical.b, () => "N·s/m", 2],
];

/** A's analysis, with the same locus sweep as B's. */
function computePinned() {
  if (!state.compare || !compute) {
    pinned = null;
    return Promise.resolve();
  }
  const body = { preset: state.compare.preset, params: state.compare.params, locus: { param: state.locus } };
  const done = (r) => {
    pinned = r.ok ? r.body : null;
    drawAnalysis();
    showCompare();
  };
  if (compute.now) {
    done(compute.now("analysis", body));
    return Promise.resolve();
  }
  return compute.call("analysis", body).then(done, () => done({ ok: false }));
}

function showCompare() {
  const box = $("compare");
  box.hidden = !(state.compare && pinned && last);
  if (box.hidden) return;
  const rows = COMPARE_ROWS.map(([label, get, unit, d]) => {
    const [va, vb] = [get(pinned), get(last)];
    const cell = (v) => (v == null ? "—" : `${v.toFixed(d)} ${unit()}`);
    const diff = va == null || vb == null ? "—" : `${vb - va >= 0 ? "+" : "−"}${Math.abs(vb - va).toFixed(d)} ${unit()}`;
    const tr = document.createElement("tr");
    const th = document.createElement("th");
    th.scope = "row";
    th.textContent = label;
    tr.append(th, ...[cell(va), cell(vb), diff].map((s) => Object.assign(document.createElement("td"), { textContent: s })));
    return tr;
  });
  const state_ = (a) => (a.running ? "runs" : "stalls");
  const tr = document.createElement("tr");
  const th = Object.assign(document.createElement("th"), { scope: "row", textContent: "Engine" });
  tr.append(th, ...[state_(pinned), state_(last), pinned.running === last.running ? "same" : "changed"].map((s) => Object.assign(document.createElement("td"), { textContent: s })));
  $("compare-rows").replaceChildren(tr, ...rows);
}

$("pin").addEventListener("click", () => {
  state.compare = { preset: state.preset, params: currentParams(state) };
  computePinned();
  writeUrl();
  syncControls();
});
$("unpin").addEventListener("click", () => {
  state.compare = null;
  pinned = null;
  drawAnalysis();
  showCompare();
  writeUrl();
  syncControls();
});

// ------------------------------------------------------------------ wiring

const analyzer = { request: () => {} };
function showPresetSummary() {
  const p = presets.find((x) => x.id === state.preset);
  $("preset-summary").textContent = p ? p.summary : "";
}

$("preset").addEventListener("change", () => {
  if (saved) {
    // Another preset leaves the saved configuration behind.
    location.href = `/?preset=${encodeURIComponent($("preset").value)}`;
    return;
  }
  userChange();
  state.preset = $("preset").value;
  state.presetParams = presets.find((p) => p.id === state.preset).params;
  state.overrides = {};
  showPresetSummary();
  buildControls();
  update();
});

$("undo").addEventListener("click", () => undoHistory.undo());
$("redo").addEventListener("click", () => undoHistory.redo());
addEventListener("keydown", (e) => {
  const typing = e.target instanceof HTMLElement && e.target.matches("input[type=text], input[type=number], textarea");
  if (typing || !(e.ctrlKey || e.metaKey) || e.key.toLowerCase() !== "z" && e.key.toLowerCase() !== "y") return;
  e.preventDefault();
  if (e.key.toLowerCase() === "y" || e.shiftKey) undoHistory.redo();
  else undoHistory.undo();
});

$("reset").addEventListener("click", () => {
  const changes = Object.keys(state.overrides);
  if (!changes.length) return;
  $("reset-what").textContent = `You changed ${changes.map((n) => paramText(n, state.overrides[n])).join(", ")}. Reset goes back to ${saved ? "the saved configuration" : "the preset"} (Undo brings them back).`;
  $("reset-dialog").showModal();
});
$("reset-dialog").addEventListener("close", () => {
  if ($("reset-dialog").returnValue !== "reset") return;
  userChange();
  state.overrides = {};
  for (const n of Object.keys(invalid)) {
    delete invalid[n];
    clearInvalid(boxFor(n));
  }
  update();
});

$("locus-param").addEventListener("change", () => {
  state.locus = $("locus-param").value;
  computePinned();
  update();
});
$("locus-fit").addEventListener("click", () => plots.locus.fitDominant());
$("locus-grid").addEventListener("click", () => {
  const on = $("locus-grid").getAttribute("aria-pressed") !== "true";
  $("locus-grid").setAttribute("aria-pressed", String(on));
  plots.locus.redraw();
});
/** The buttons of a choice (`data-{attr}` = the value): a press sets `state[key]`, then `after`. */
function onChoice(attr, key, after) {
  for (const b of document.querySelectorAll(`button[data-${attr}]`)) {
    b.addEventListener("click", () => {
      state[key] = b.dataset[attr];
      writeUrl();
      syncControls();
      after();
    });
  }
}
onChoice("view", "nyquist", () => {
  plots.nyquist.view.release();
  plots.nyquist.redraw();
});
onChoice("unit", "freq_unit", () => {
  if (last) showAnalysis(last);
  if (lastSim) showSim(lastSim);
  plots.map.redraw();
  markSweepStale();
});
$("theme").addEventListener("click", () => {
  const next = document.documentElement.dataset.theme === "dark" ? "light" : "dark";
  localStorage.setItem("stirling-theme", next);
  applyTheme(next);
  makePlots();
});

// ------------------------------------------------------------------ save & share

const dialog = $("save-dialog");
$("save").addEventListener("click", () => {
  $("save-form").hidden = false;
  $("save-done").hidden = true;
  $("save-error").hidden = true;
  if (!$("save-name").value && saved) $("save-name").value = saved.name;
  dialog.showModal();
  $("save-name").focus();
});
$("save-cancel").addEventListener("click", () => dialog.close());
$("save-close").addEventListener("click", () => dialog.close());
$("save-form").addEventListener("submit", async (e) => {
  e.preventDefault();
  $("save-submit").disabled = true;
  try {
    const res = await fetch("/api/configs", {
      method: "POST",
      headers: { "content-type": "application/json", accept: "application/json" },
      body: JSON.stringify({
        name: $("save-name").value,
        note: $("save-note").value || null,
        preset: state.preset,
        params: currentParams(state),
        view: viewOf(state),
      }),
    });
    const body = await res.json();
    if (!res.ok) {
      const fields = (body.fields ?? []).map((x) => `${x.field}: ${x.reason}`).join("; ");
      $("save-error").textContent = res.status === 503
        ? "Saving is unavailable right now (the server's store does not answer). Nothing is lost: the address bar still holds this view; try again in a moment."
        : fields || body.error;
      $("save-error").hidden = false;
      return;
    }
    const link = new URL(body.url, location.origin).href;
    $("share-url").value = link;
    $("share-qr").replaceChildren(qrSvg(link, 300));
    $("save-form").hidden = true;
    $("save-done").hidden = false;
    $("share-copied").hidden = true;
    $("share-url").select();
  } catch {
    $("save-error").textContent = "Saving and sharing need the server, which cannot be reached right now. Nothing is lost: the plots keep working here, and the address bar still holds this view.";
    $("save-error").hidden = false;
  } finally {
    $("save-submit").disabled = false;
  }
});
$("share-copy").addEventListener("click", async () => {
  const input = $("share-url");
  input.select();
  try {
    await navigator.clipboard.writeText(input.value);
  } catch {
    document.execCommand("copy");
  }
  $("share-copied").hidden = false;
});

// ------------------------------------------------------------------ time domain, load, fit

let lastSim = null;
let lastSweep = null;
const simPanel = createSimPanel(state, () => update(), { freqUnit: () => state.freq_unit, markInvalid, clearInvalid, boxFor });
const fitPanel = createFitPanel(state, () => writeUrl(), (values) => {
  userChange();
  for (const [k, v] of Object.entries(values)) setParam(state, k, v);
  buildControls();
  update();
}, (op, body) => compute.call(op, body, "jobs"));

function showSim(r) {
  lastSim = r;
  hbPanel.compareWith(sameEngine(lastHb, r) ? r : null);
  simPanel.show(r);
  plots.traces.update(r);
  plots.pv.update(r);
  plots.load.mark(r.simulation.config.b_load);
  $("traces-summary").textContent = simPanel.describe(r);
  document.body.dataset.sims = String(Number(document.body.dataset.sims ?? 0) + 1);
}
let simulator = null;

// ------------------------------------------------------------------ harmonic balance

let balancer = null;
let lastHb = null;
const hbPanel = createHarmonicPanel(state);
/** Whether a harmonic balance and a simulation are of the same engine with the same options. */
function sameEngine(hb, sim) {
  return Boolean(hb && sim) && JSON.stringify(hb.params) === JSON.stringify(sim.params)
    && JSON.stringify(hb.config) === JSON.stringify(sim.simulation.config);
}
function showHb(r) {
  lastHb = r;
  hbPanel.show(r);
  hbPanel.compareWith(sameEngine(r, lastSim) ? lastSim : null);
  drawDescribing();
}
/** −1/N(A) on the Nyquist plot, when the prediction is of the engine the plot shows. */
function drawDescribing() {
  const ok = lastHb && last && JSON.stringify(lastHb.params) === JSON.stringify(last.params);
  plots?.nyquist.describing(ok ? lastHb : null);
  const h = ok ? lastHb : null, one = h?.first_harmonic;
  $("nyq-hb").textContent = !h ? ""
    : !h.converged ? `No limit cycle: ${h.reason.replace(/^no limit cycle: /, "")}`
    : `Dotted green: −1/N(A), the first-harmonic describing function of the stops and the gas, from −1 at small amplitude to where it meets L(jω), the circle: a limit cycle at ${f().hzText(one?.frequency_hz ?? h.frequency_hz, 2)}${h.harmonics > 1 ? ` (with ${h.harmonics} harmonics ${f().hzText(h.frequency_hz, 2)}, beside the simulation in the time-domain panel)` : ""}.`;
}

// ------------------------------------------------------------------ sensitivities and Monte Carlo

// Both follow the engine once a change settles (not on every step of a drag), while their panel is
// near the screen, each in the uncertainty lane (a worker of its own), latest wins.
let sensitizer = null;
let sampler = null;
let lastMc = null;
const uncPanelEl = $("panel-uncertainty");
const tornado = createTornado(state, (param) => {
  state.locus = param;
  writeUrl();
  syncControls();
  if (last) requestAnalysis(null);
  if (MAIN_PARAMS.includes(param)) $(`s-${param}`).focus();
  $("panel-locus").scrollIntoView({ block: "nearest" });
});
const mcPanel = createMonteCarloPanel(state, () => {
  writeUrl();
  requestUncertainty(null, true);
});
const mcBody = () => ({ ...engineOf(state), tolerances: state.mc.tolerances, samples: state.mc.samples });
let uncKey = null;
function requestUncertainty(g, force = false) {
  if (!sensitizer || g || !near(uncPanelEl) || Object.keys(invalid).length) return;
  const key = JSON.stringify([engineOf(state), state.mc]);
  if (key === uncKey && !force) return;
  uncKey = key;
  sensitizer.request(engineOf(state));
  sampler.request(mcBody());
}
function showMc(r) {
  lastMc = r;
  mcPanel.show(r, r.params.t_h);
  plots.mc.update(r, r.params.t_h);
  drawCloud();
}
/** The Monte Carlo's pole cloud on the root locus, when it is of the engine the locus shows. */
function drawCloud() {
  const ok = lastMc && last && JSON.stringify(lastMc.params) === JSON.stringify(last.params);
  plots?.locus.cloud(ok ? lastMc.poles : null);
}
onChoice("figure", "sensitivity", () => {
  tornado.redraw();
  syncControls();
});

/** What the shown sweep was for: the engine and options, but not b_load (the sweep sets it). */
const sweepKey = (body) => JSON.stringify({ ...body, sim: { ...body.sim, b_load: undefined } });
let sweepFor = null;
function markSweepStale() {
  const note = $("sweep-note");
  if (!lastSweep) {
    note.textContent = "Simulates the limit cycle at each load (a few seconds of engine time each).";
    return;
  }
  const stale = sweepKey(sweepBody()) !== sweepFor;
  const best = lastSweep.best;
  note.textContent = (best
    ? `Most power into the load: ${best.load_power_w.toFixed(3)} W at b_load = ${best.b_load.toFixed(3)} N·s/m (${(best.y_amplitude_m * 1e3).toFixed(2)} mm piston stroke, ${f().hzText(best.frequency_hz)}).`
    : "No load of the sweep keeps the engine running.") + (stale ? " The engine has changed since: sweep again." : "");
  note.dataset.stale = String(stale);
}

async function runSweep() {
  const btn = $("sweep-run");
  btn.disabled = true;
  btn.textContent = "Sweeping…";
  const body = sweepBody();
  try {
    const { ok, body: res } = await compute.call("load-sweep", body, "jobs");
    if (!ok) {
      $("sweep-note").textContent = describeError(res);
      return null;
    }
    lastSweep = res;
    sweepFor = sweepKey(body);
    plots.load.update(res);
    markSweepStale();
    return res;
  } catch (err) {
    $("sweep-note").textContent = `The server did not answer (${err.message}).`;
    return null;
  } finally {
    btn.disabled = false;
    btn.textContent = "Sweep load";
  }
}
$("sweep-run").addEventListener("click", runSweep);
$("best-load").addEventListener("click", async () => {
  const fresh = lastSweep && sweepKey(sweepBody()) === sweepFor;
  const sweep = fresh ? lastSweep : await runSweep();
  if (!sweep?.best) return;
  state.sim.b_load = toStep("b_p", sweep.best.b_load, ranges);
  update();
});

for (const id of ["map-x", "map-y"]) {
  $(id).addEventListener("change", () => {
    const x = $("map-x").value, y = $("map-y").value;
    if (x === y) {
      // Two axes must differ: swap instead.
      [state.map_x, state.map_y] = id === "map-x" ? [x, state.map_x] : [state.map_y, y];
    } else {
      [state.map_x, state.map_y] = [x, y];
    }
    update();
  });
}
onChoice("color", "map_color", () => plots.map.redraw());

// ------------------------------------------------------------------ export and import

const TITLES = {
  locus: () => `Root locus over ${PARAMS[state.locus].symbol}`,
  bode: () => "Bode plot of L(jω)",
  nyquist: () => "Nyquist plot of L(jω)",
  map: () => `Design map ${PARAMS[state.map_x].symbol} × ${PARAMS[state.map_y].symbol}`,
  traces: () => "x(t) and y(t), nonlinear",
  pv: () => "PV diagram of the last cycle",
  load: () => "Power against load",
  mc: () => "Onset T_h of the engines drawn (Monte Carlo)",
};

/** The parameters a figure is drawn for, in one line under it. */
function caption() {
  const p = currentParams(state);
  const changed = MAIN_PARAMS.map((n) => paramText(n, p[n]));
  const others = Object.keys(state.overrides).filter((n) => !MAIN_PARAMS.includes(n)).map((n) => paramText(n, p[n]));
  const preset = presets.find((x) => x.id === state.preset);
  const base = saved ? `the saved configuration “${saved.name}”` : `the preset ${preset?.short_name ?? state.preset}`;
  return `${[...changed, ...others].join(", ")}; every other parameter as ${base} — stirling-lab ${META.version}, ${new Date().toISOString().slice(0, 10)}`;
}

/** The plot `key` drawn again `scale` times larger, off screen, as a PNG. */
async function renderPng(key, scale) {
  const els = CHARTS[key].map((id) => $(id));
  const box = document.createElement("div");
  box.className = "render-box";
  const copies = els.map((el) => {
    const c = document.createElement("div");
    c.style.width = `${el.clientWidth * scale}px`;
    c.style.height = `${el.clientHeight * scale}px`;
    box.append(c);
    return c;
  });
  document.body.append(box);
  let uplots = [];
  try {
    uplots = atScale(scale, () => {
      const plot = FACTORIES[key](copies);
      fill(key, plot);
      const us = plot.uplots();
      for (const u of us) u.batch(() => {});
      return us;
    });
    return await pngBlob(TITLES[key](), caption(), uplots, scale);
  } finally {
    for (const u of uplots) u.destroy();
    box.remove();
  }
}

for (const group of document.querySelectorAll(".exports")) {
  const key = group.dataset.plot;
  for (const btn of group.querySelectorAll("button")) {
    btn.addEventListener("click", async () => {
      const file = `stirling-lab-${key}`;
      if (btn.dataset.kind === "png") {
        save(`${file}.png`, await renderPng(key, Number($("png-scale").value)));
        return;
      }
      // The plots, and the panels drawn as tables or bars (CSV only).
      const rows = (plots[key] ?? panels[key]).csv();
      if (rows) downloadCsv(`${file}.csv`, rows);
    });
  }
}

$("export-config").addEventListener("click", () => {
  downloadJson("stirling-lab-config.json", {
    name: saved?.name ?? `${state.preset} configuration`,
    note: saved?.note ?? null,
    preset: state.preset,
    params: currentParams(state),
    view: viewOf(state),
  });
});
$("import").addEventListener("click", () => $("import-config").click());
$("import-config").addEventListener("change", async () => {
  const file = $("import-config").files[0];
  $("import-config").value = "";
  if (!file) return;
  let body;
  try {
    body = JSON.parse(await file.text());
  } catch (err) {
    return showError({ error: `${file.name} is not JSON (${err.message}).`, fields: [] });
  }
  // Checked by the core like any input: the same rules as saving.
  const { ok, body: checked } = await compute.call("configs/check", body, "jobs");
  if (!ok) {
    const e = $("error");
    e.textContent = `${file.name} cannot be imported: ${describeError(checked)}`;
    e.hidden = false;
    return;
  }
  if (saved) {
    // An imported file leaves the saved record behind, like another preset does.
    location.href = `/?${toQuery(importedState(checked))}`;
    return;
  }
  userChange();
  Object.assign(state, importedState(checked));
  computePinned();
  buildControls();
  update();
});

function importedState(c) {
  const s = createState();
  s.preset = c.preset;
  s.presetParams = presets.find((p) => p.id === c.preset).params;
  for (const [k, v] of Object.entries(c.params)) setParam(s, k, v);
  applyView(s, c.view);
  return s;
}

// ------------------------------------------------------------------ the design map

// The design map over two parameters does not depend on their values: it is computed again only
// when another parameter or an axis changes, one request at a time (latest wins). During a drag it
// is coarse, so it keeps up; when the drag ends, full.
const MAP_FULL = [160, 120];
const MAP_COARSE = [64, 48];
let mapKey = null;
let mapper = null;
let lastMap = null;
function mapBody(coarse) {
  const [x, y] = coarse ? MAP_COARSE : MAP_FULL;
  return { ...engineOf(state), x: { param: state.map_x, points: x }, y: { param: state.map_y, points: y } };
}
const mapPanelEl = $("panel-map");
function refreshMap(g) {
  if (!mapper || !near(mapPanelEl) || Object.keys(invalid).length) return;
  const rest = { ...currentParams(state) };
  delete rest[state.map_x];
  delete rest[state.map_y];
  const coarse = g !== null;
  const key = JSON.stringify([state.map_x, state.map_y, rest, coarse ? "coarse" : "full"]);
  const fullKey = JSON.stringify([state.map_x, state.map_y, rest, "full"]);
  // What is drawn is already right (a coarse map is not asked for over a full one).
  if (key === mapKey || fullKey === mapKey) return;
  mapKey = key;
  mapper.request(mapBody(coarse), g);
}
function showMap(map) {
  lastMap = map;
  plots.map.update(map);
  plots.map.mark(currentParams(state));
  $("map-summary").textContent = describeMap(map);
}

// ------------------------------------------------------------------ plots

/** The chart elements of each plot. */
const CHARTS = {
  locus: ["plot-locus"], bode: ["plot-mag", "plot-phase"], nyquist: ["plot-nyquist"], map: ["plot-map"],
  traces: ["plot-traces"], pv: ["plot-pv"], load: ["plot-load"], mc: ["plot-mc"],
};
/** The panels that export their data but are not uPlots. */
const panels = { tornado, hb: hbPanel, fit: fitPanel };
const tip = $("tooltip");
const freqUnit = () => state.freq_unit;
/** How each plot is made on its chart elements. */
const FACTORIES = {
  locus: ([el]) => createLocus(el, {
    tooltip: tip,
    legend: el === $("plot-locus") ? $("locus-legend") : null,
    freqUnit,
    grid: () => $("locus-grid").getAttribute("aria-pressed") === "true",
    onPick: (name, value) => change(name, toStep(name, value, ranges)),
  }),
  // Bode and Nyquist are linked: a frequency hovered on one is marked on the other.
  bode: ([mag, phase]) => createBode(mag, phase, { tooltip: tip, freqUnit, onHover: (w) => plots?.nyquist.highlight(w) }),
  nyquist: ([el]) => createNyquist(el, { tooltip: tip, freqUnit, view: () => state.nyquist, onHover: (w) => plots?.bode.highlight(w) }),
  map: ([el]) => createDesignMap(el, {
    tooltip: tip,
    freqUnit,
    colorBy: () => state.map_color,
    ranges: () => ranges,
    onPick: (xName, x, yName, y) => {
      userChange();
      setParam(state, xName, x);
      change(yName, y);
    },
  }),
  traces: ([el]) => createTraces(el, tip),
  mc: ([el]) => createHistogram(el, tip),
  pv: ([el]) => createPV(el, tip),
  load: ([el]) => createLoadCurve(el, tip, (b) => {
    state.sim.b_load = toStep("b_p", b, ranges);
    update();
  }, freqUnit),
};

/** Gives plot `key` what it shows now. */
function fill(key, plot) {
  if (["locus", "bode", "nyquist"].includes(key) && last) plot.update(last, pinned);
  if (key === "map" && lastMap) {
    plot.update(lastMap);
    plot.mark(currentParams(state));
  }
  if ((key === "traces" || key === "pv") && lastSim) plot.update(lastSim);
  if (key === "mc" && lastMc) plot.update(lastMc, lastMc.params.t_h);
  if (key === "load") {
    if (lastSweep) plot.update(lastSweep);
    if (lastSim) plot.mark(lastSim.simulation.config.b_load);
  }
}

function makePlots() {
  // The plots drawn before (another theme, presentation mode) stop watching their elements.
  for (const p of Object.values(plots ?? {})) for (const u of p.uplots()) u.destroy();
  for (const ids of Object.values(CHARTS)) for (const id of ids) $(id).replaceChildren();
  hide(tip);
  plots = Object.fromEntries(Object.entries(FACTORIES).map(([key, make]) => [key, make(CHARTS[key].map((id) => $(id)))]));
  for (const key of Object.keys(plots)) fill(key, plots[key]);
  if (lastMap) $("map-summary").textContent = describeMap(lastMap);
}

// ------------------------------------------------------------------ presentation and print

const PLOT_TITLES = { locus: "Root locus", bode: "Bode", nyquist: "Nyquist", map: "Design map", traces: "Time domain", pv: "PV diagram", load: "Power against load" };
const PANEL_OF = { locus: "panel-locus", bode: "panel-bode", nyquist: "panel-nyquist", map: "panel-map", traces: "panel-sim", pv: "panel-sim", load: "panel-load" };

function buildPresentPicker() {
  $("present-plots").replaceChildren(...PLOTS.filter((k) => k !== "pv").map((k) => {
    const label = document.createElement("label");
    label.className = "check";
    const box = Object.assign(document.createElement("input"), { type: "checkbox", id: `present-${k}`, value: k });
    box.addEventListener("change", () => {
      const set = state.present.filter((x) => x !== k);
      if (box.checked) set.push(k);
      // One plot at least: the last one stays (Leave presentation ends it).
      if (!set.length) {
        box.checked = true;
        return;
      }
      state.present = set.slice(-2);
      applyPresent();
    });
    label.append(box, ` ${PLOT_TITLES[k]}`);
    return label;
  }));
}

function applyPresent() {
  const on = state.present.length > 0;
  document.body.classList.toggle("presenting", on);
  $("present-bar").hidden = !on;
  for (const [k, id] of Object.entries(PANEL_OF)) {
    if (k === "pv") continue;
    const at = state.present.indexOf(k);
    $(id).classList.toggle("shown", at >= 0);
    // Its place in the presentation's grid (style.css): first or second.
    $(id).style.gridArea = at >= 0 ? `p${at + 1}` : "";
  }
  for (const k of PLOTS) {
    const box = $(`present-${k}`);
    if (box) box.checked = state.present.includes(k);
  }
  document.body.dataset.presentCount = String(state.present.length);
  writeUrl();
  // The plots' text follows the mode: rebuilt at the new size.
  makePlots();
  if (on && state.present.some((k) => PANEL_OF[k] === "panel-map")) refreshMap(null);
  if (on && state.present.some((k) => PANEL_OF[k] === "panel-sim")) requestSimulation(null);
}

$("present").addEventListener("click", async () => {
  if (!state.present.length) state.present = ["locus", "nyquist"];
  applyPresent();
  try {
    await document.documentElement.requestFullscreen?.();
  } catch {
    // Full screen refused (a test, an iframe): the layout is the presentation all the same.
  }
});
$("present-exit").addEventListener("click", () => {
  state.present = [];
  applyPresent();
  if (document.fullscreenElement) document.exitFullscreen();
});
addEventListener("fullscreenchange", () => {
  if (!document.fullscreenElement && state.present.length) {
    state.present = [];
    applyPresent();
  }
});
$("print").addEventListener("click", () => print());

// ------------------------------------------------------------------ live sessions

/** What a live session shows its followers: the engine and the view. */
const liveBody = () => ({ preset: state.preset, params: currentParams(state), view: viewOf(state) });

function liveBar(mode, words, buttons) {
  const bar = $("live-bar");
  bar.hidden = mode === "off";
  bar.dataset.mode = mode;
  document.body.dataset.live = mode;
  $("live-words").textContent = words;
  for (const id of ["live-explore", "live-follow", "live-show", "live-end"]) $(id).hidden = !buttons.includes(id);
}

function showPresenting(s) {
  if (!s) {
    liveBar("off", "", []);
    $("present-live").hidden = false;
    if ($("live-dialog").open) $("live-dialog").close();
    return;
  }
  $("present-live").hidden = true;
  const n = `${s.followers} following`;
  liveBar("presenting", `Live session ${s.code} · ${n}`, ["live-show", "live-end"]);
  $("live-followers").textContent = `${n} now.`;
  if ($("live-code").textContent !== s.code) {
    $("live-code").textContent = s.code;
    $("live-url").value = s.url;
    $("live-qr").replaceChildren(qrSvg(s.url, 320));
  }
}

function showLiveDialog() {
  $("live-error").hidden = true;
  $("live-copied").hidden = true;
  if (!$("live-dialog").open) $("live-dialog").showModal();
}

$("present-live").addEventListener("click", async () => {
  try {
    await presenter.start();
    showLiveDialog();
  } catch (e) {
    showLiveDialog();
    $("live-error").textContent = `The live session could not start: ${e.message}`;
    $("live-error").hidden = false;
  }
});
$("live-show").addEventListener("click", showLiveDialog);
$("live-close").addEventListener("click", () => $("live-dialog").close());
for (const id of ["live-end", "live-dialog-end"]) $(id).addEventListener("click", () => presenter.end());
$("live-copy").addEventListener("click", async () => {
  $("live-url").select();
  try {
    await navigator.clipboard.writeText($("live-url").value);
  } catch {
    document.execCommand("copy");
  }
  $("live-copied").hidden = false;
});

/** A state the presenter published, shown on this follower's page (not a step of its history). */
function applyLive(s) {
  applyingLive = true;
  try {
    Object.assign(state, importedState(s));
    for (const n of Object.keys(invalid)) {
      delete invalid[n];
      clearInvalid(boxFor(n));
    }
    computePinned();
    showPresetSummary();
    buildControls();
    update();
  } finally {
    applyingLive = false;
  }
}

const FOLLOW_WORDS = {
  connecting: ["Connecting to the live session %…", []],
  following: ["Following the live session % — this page shows what the presenter shows", ["live-explore"]],
  exploring: ["Exploring on your own; the live session % goes on", ["live-follow"]],
  reconnecting: ["Reconnecting to the live session %… (the page shows the last state received)", []],
  ended: ["The live session % has ended", []],
};
function showFollowing(mode, detail) {
  const [words, buttons] = FOLLOW_WORDS[mode];
  const why = mode === "ended" && detail ? ` (${detail}). The page stays as it was: explore it, or Save & share your own copy.` : "";
  liveBar(mode, words.replace("%", liveSession.code) + why, buttons);
  if (mode === "ended" || mode === "following") $("announce").textContent = mode === "ended" ? `The live session has ended.` : "";
  writeUrl();
}
$("live-explore").addEventListener("click", () => follower.explore());
$("live-follow").addEventListener("click", () => follower.follow());

/** A follower's page: follow the session, or show how it ended with its last state. */
async function startFollowing() {
  $("present-live").hidden = true;
  follower = createFollower({ code: liveSession.code.replace("-", ""), apply: applyLive, onMode: showFollowing });
  if (!liveSession.ended) {
    showFollowing("connecting");
    follower.connect();
    return;
  }
  try {
    const s = await (await fetch(`/api/live/${liveSession.code}`)).json();
    if (s.state) applyLive(s.state);
  } catch {
    // The last state is not to be had: the page shows the default engine.
  }
  showFollowing("ended", liveSession.ended);
}

// ------------------------------------------------------------------ start

/** Says where the numbers come from, and why when it is the server. */
function showComputeMode() {
  const el = $("compute-mode");
  el.dataset.mode = compute.local ? "local" : "server";
  el.textContent = compute.local
    ? "Computed in this browser (the core as WebAssembly); the server only saves and shares."
    : `Computed on the server: ${compute.reason}.`;
}

async function start() {
  if (saved) {
    // The saved record is the base; the query holds an unsaved variant's changes on top of it.
    state.preset = saved.preset;
    applyView(state, saved.view);
    fromQuery(state, location.search, []);
    state.presetParams = saved.params;
  } else {
    fromQuery(state, location.search, presets.map((p) => p.id));
    state.presetParams = presets.find((p) => p.id === state.preset).params;
  }
  showPresetSummary();
  simPanel.build();
  fitPanel.build();
  mcPanel.build();
  buildPresentPicker();
  buildControls();
  if (state.present.length) applyPresent();
  else makePlots();
  const forceServer = new URLSearchParams(location.search).get("compute") === "server";
  compute = await createCompute(CORE_MODULES, forceServer);
  showComputeMode();
  if (!compute.now) {
    Object.assign(analyzer, createRequester((b) => compute.call("analysis", b), showAnalysis, showError));
  }
  simulator = createRequester((b) => compute.call("simulate", b, "sim"), showSim, (err) => simPanel.showError(err));
  mapper = createRequester((b) => compute.call("design-map", b, "map"), showMap, () => {
    // A map that cannot be drawn leaves the last one; the readouts say what is wrong.
  });
  balancer = createRequester((b) => compute.call("harmonic-balance", b, "sim"), showHb, (err) => hbPanel.showError(err));
  sensitizer = createRequester((b) => compute.call("sensitivity", b, "uncertainty"), (r) => {
    tornado.show(r);
    syncControls();
  }, (err) => tornado.showError(err));
  sampler = createRequester((b) => compute.call("monte-carlo", b, "uncertainty"), showMc, (err) => mcPanel.showError(err));
  watchNear(simPanelEl, () => simStale && requestSimulation(null));
  watchNear(uncPanelEl, () => requestUncertainty(null));
  watchNear(mapPanelEl, () => refreshMap(null));
  await computePinned();
  if (liveSession) {
    await startFollowing();
  } else {
    presenter = createPresenter({
      state: liveBody,
      onChange: showPresenting,
      // A value refused while typing is marked in its box already; other failures are said here.
      onError: (err) => {
        if (!err.fields?.length && $("live-dialog").open) {
          $("live-error").textContent = err.error;
          $("live-error").hidden = false;
        }
      },
    });
  }
  update();
}

start().catch((e) => showError({ error: `Could not start the page: ${e.message}`, fields: [] }));
