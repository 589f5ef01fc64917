// The dashboard: sliders and boxes change the one state object; every change asks the core for a
// new analysis (latest wins) — in this browser by its WebAssembly module, or on the server — and
// redraws readouts and plots from it.

import { createRequester, describeError } from "./js/api.js";
import { CORE_URL, MAIN_PARAMS, PARAMS, PARAM_NAMES, PRESETS } from "./js/boot.js";
import { createCompute } from "./js/compute.js";
import { numberField } from "./js/dom.js";
import { downloadCsv, downloadJson, downloadPng } from "./js/export.js";
import { createBode, createDesignMap, createLocus, createNyquist } from "./js/plots.js";
import {
  analysisBody, applyView, createState, currentParams, engineOf,
  fromQuery, setParam, simOptions, toQuery, viewOf,
} from "./js/state.js";
import { createFitPanel } from "./js/fitpanel.js";
import { createSimPanel } from "./js/simpanel.js";
import { createLoadCurve, createPV, createTraces } from "./js/timeplots.js";

const $ = (id) => document.getElementById(id);
const state = createState();
const presets = PRESETS;
let plots = null;
let last = null; // the last analysis drawn
let redraws = 0;
let compute = null; // compute.js: where the numbers come from
let ranges = null; // each parameter's shown range, from the last analysis

// A saved configuration the page was opened with (/c/{id}), or null.
const savedEl = document.getElementById("saved-config");
const saved = savedEl ? JSON.parse(savedEl.dataset.json) : null;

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

function buildControls() {
  const sliders = $("sliders");
  sliders.replaceChildren();
  const others = $("other-params");
  others.replaceChildren();
  for (const name of [...MAIN_PARAMS, ...PARAM_NAMES.filter((n) => !MAIN_PARAMS.includes(n))]) {
    const meta = PARAMS[name];
    if (MAIN_PARAMS.includes(name)) {
      const wrap = document.createElement("div");
      wrap.className = "slider";
      wrap.innerHTML = `
        <label for="s-${name}"><span class="name"></span><span class="hint"></span></label>
        <div class="row">
          <input type="range" id="s-${name}" disabled>
          <span class="num"><input type="number" id="n-${name}" step="any" inputmode="decimal"><span class="unit"></span></span>
        </div>
        <div class="marks"><span class="lo"></span><span class="hi"></span></div>`;
      wrap.querySelector(".name").textContent = meta.label;
      wrap.querySelector(".unit").textContent = meta.display_unit;
      wrap.querySelector(`#n-${name}`).setAttribute("aria-label", `${meta.label} in ${meta.display_unit}`);
      sliders.append(wrap);
      const range = wrap.querySelector(`#s-${name}`);
      const box = wrap.querySelector(`#n-${name}`);
      range.addEventListener("input", () => {
        box.value = range.value;
        change(name, Number(range.value) / meta.display_scale, `drag:${name}`);
      });
      range.addEventListener("change", () => settle());
      box.addEventListener("change", () => commitBox(name, box, meta.display_scale));
    } else {
      const { label, num, box } = numberField(`p-${name}`, name, meta.display_unit);
      const small = document.createElement("small");
      small.textContent = meta.label;
      label.append(small);
      box.addEventListener("change", () => commitBox(name, box, meta.display_scale));
      others.append(label, num);
    }
  }
  applyRanges();
  syncControls();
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
    if (document.activeElement !== range) range.value = String(currentParams(state)[name] * scale);
  }
}

/** A number box: empty or invalid input is marked and not sent; the server names bad values. */
function commitBox(name, box, scale) {
  const v = Number(box.value);
  if (box.value.trim() === "" || !Number.isFinite(v)) {
    box.setAttribute("aria-invalid", "true");
    return;
  }
  box.removeAttribute("aria-invalid");
  change(name, v / scale);
}

function syncControls() {
  const params = currentParams(state);
  for (const name of PARAM_NAMES) {
    const meta = PARAMS[name];
    const v = params[name] * meta.display_scale;
    if (MAIN_PARAMS.includes(name)) {
      const range = $(`s-${name}`), box = $(`n-${name}`);
      if (document.activeElement !== range && ranges) range.value = String(v);
      if (document.activeElement !== box) box.value = fmtInput(v);
      const hint = range.closest(".slider").querySelector(".hint");
      hint.textContent = name in state.overrides ? "changed" : "";
    } else {
      const box = $(`p-${name}`);
      if (document.activeElement !== box) box.value = fmtInput(v);
    }
  }
  $("preset").value = state.preset;
  $("locus-param").value = state.locus;
  $("map-x").value = state.map_x;
  $("map-y").value = state.map_y;
  for (const b of document.querySelectorAll("[data-color]")) b.setAttribute("aria-pressed", String(state.map_color === b.dataset.color));
  simPanel.sync();
  fitPanel.sync();
  for (const b of document.querySelectorAll("[data-view]")) b.setAttribute("aria-pressed", String(state.nyquist === b.dataset.view));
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

function change(name, value, gesture = null) {
  setParam(state, name, value);
  update(gesture);
}

function update(gesture = null) {
  writeUrl();
  syncControls();
  showSavedBanner();
  requestAnalysis(gesture);
  requestSimulation(gesture);
  refreshMap(gesture);
  markSweepStale();
}

/** The analysis of the state now: computed here and drawn at once, or asked of the server. */
function requestAnalysis(gesture) {
  if (!compute) return;
  if (compute.now) {
    const r = compute.now("analysis", analysisBody(state));
    if (r.ok) showAnalysis(r.body);
    else showError(r.body);
  } else {
    analyzer.request(analysisBody(state), gesture);
  }
}

/** Runs `onShow` whenever `el` comes near the screen; `near(el)` says whether it is now. */
const nearScreen = new Map();
function watchNear(el, onShow) {
  new IntersectionObserver(([e]) => {
    nearScreen.set(el, e.isIntersecting);
    if (e.isIntersecting) onShow();
  }, { rootMargin: "300px" }).observe(el);
}
const near = (el) => nearScreen.get(el) === true;

// The simulation runs only while its panel is on (or near) the screen, and follows a drag once it
// pauses (SIM_SETTLE_MS without input), so that each redraw of the analysis gets the machine
// first while the thumb moves. Off screen, it is run when the panel comes into view.
const SIM_SETTLE_MS = 120;
let simTimer = null;
let simStale = true;
const simPanelEl = document.querySelector("section.sim");
function requestSimulation(gesture) {
  clearTimeout(simTimer);
  simStale = true;
  if (!simulator || !near(simPanelEl)) return;
  const run = () => {
    simStale = false;
    simulator.request(simBody());
  };
  if (gesture) simTimer = setTimeout(run, SIM_SETTLE_MS);
  else run();
}

/** A drag ended: the design map at full resolution, the simulation now. */
function settle() {
  refreshMap(null);
}

/** The load sweep's body: the engine and the simulation options. */
const sweepBody = () => ({ ...engineOf(state), sim: simOptions(state) });
/** The simulation's: the same, and the stroke for the linear power when one is chosen. */
const simBody = () => ({
  ...sweepBody(),
  ...(state.lin_y != null ? { linear: { y_amplitude_m: state.lin_y } } : {}),
});

/** The address bar holds the view: on /c/{id} only what differs from the saved record. */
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

function writeUrl() {
  let q = saved ? toQuery(state, savedBase()) : toQuery(state);
  if (compute && !compute.local && compute.forced) q += `${q ? "&" : ""}compute=server`;
  history.replaceState(null, "", q ? `${location.pathname}?${q}` : location.pathname);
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

const num = (v, d, unit) => (v == null ? "—" : `${v.toFixed(d)} ${unit}`);

function showAnalysis(a) {
  last = a;
  if (JSON.stringify(a.ranges) !== JSON.stringify(ranges)) {
    ranges = a.ranges;
    applyRanges();
  }
  $("error").hidden = true;
  const status = $("status");
  status.dataset.state = a.running ? "running" : "stalled";
  status.innerHTML = "";
  status.append(a.running ? "RUNNING" : "STALLED");
  const small = document.createElement("small");
  small.textContent = a.running
    ? `${a.rhp_poles} poles in the right half-plane`
    : a.marginal ? "on the edge: a pole pair is on the axis" : "every pole decays";
  status.append(small);
  $("r-frequency").textContent = `${a.frequency_hz.toFixed(2)} Hz`;
  $("r-measured").textContent = a.preset.measured_frequency_hz != null && a.preset.id === state.preset
    ? `${a.preset.measured_frequency_hz.toFixed(2)} Hz` : "—";
  $("r-measured").title = "measured on the real Sunpower B-10B (the paper)";
  $("r-growth").textContent = `${a.growth_rate_per_s >= 0 ? "+" : ""}${a.growth_rate_per_s.toFixed(2)} 1/s`;
  const m = a.margins;
  $("r-gm").textContent = m.gain_margin_db == null ? "none" : num(m.gain_margin_db, 2, "dB");
  $("r-gm").title = m.gain_margin_db == null ? "no loop-gain scaling changes whether it runs" : "";
  $("r-interval").title = "loop-gain scalings (dB) over which the engine keeps running";
  $("r-pm").textContent = num(m.phase_margin_deg, 2, "°");
  const iv = m.running_gain_interval_db;
  $("r-interval").textContent = iv
    ? `${iv.lower_db == null ? "−∞" : iv.lower_db.toFixed(2)} … ${iv.upper_db == null ? "+∞" : `+${iv.upper_db.toFixed(2)}`}`
    : "stalled at 0 dB";
  $("r-onset").textContent = num(a.onset_t_h_k, 1, "K");
  $("r-bp").textContent = num(a.critical.b_p, 3, "N·s/m");
  $("r-b").textContent = num(a.critical.b, 1, "N·s/m");
  const n = a.nyquist;
  $("r-nyquist").textContent = `N=${n.encirclements_cw} P=${n.open_loop_rhp_poles} Z=${n.predicted_rhp_poles}${n.consistent ? " ✓" : " ≠ eig"}`;
  $("r-nyquist").title = n.note ?? "Z = N + P agrees with the eigenvalues";
  $("nyq-count").textContent = `${n.encirclements_cw} clockwise encirclement${n.encirclements_cw === 1 ? "" : "s"} of −1, ${n.open_loop_rhp_poles} open-loop RHP poles: Z = N + P = ${n.predicted_rhp_poles} growing closed-loop poles${n.consistent ? " (the eigenvalues agree)" : ` — ${n.note ?? "mismatch with the eigenvalues"}`}.`;
  plots.locus.update(a);
  plots.bode.update(a);
  plots.nyquist.update(a);
  plots.map.mark(a.params);
  fitPanel.hint(a);
  redraws += 1;
  document.body.dataset.redraws = String(redraws);
}

function showError(err) {
  const e = $("error");
  e.textContent = describeError(err);
  e.hidden = false;
}

let analyzer = null;

// ------------------------------------------------------------------ wiring

$("preset").addEventListener("change", () => {
  if (saved) {
    // Another preset leaves the saved configuration behind.
    location.href = `/?preset=${encodeURIComponent($("preset").value)}`;
    return;
  }
  state.preset = $("preset").value;
  state.presetParams = presets.find((p) => p.id === state.preset).params;
  state.overrides = {};
  showPresetSummary();
  buildControls();
  update();
});

/** The chosen preset's one-line reason beside the selector. */
function showPresetSummary() {
  const p = presets.find((x) => x.id === state.preset);
  $("preset-summary").textContent = p ? p.summary : "";
}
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
      const fields = (body.fields ?? []).map((f) => `${f.field}: ${f.reason}`).join("; ");
      $("save-error").textContent = fields || body.error;
      $("save-error").hidden = false;
      return;
    }
    $("share-url").value = new URL(body.url, location.origin).href;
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

$("reset").addEventListener("click", () => {
  state.overrides = {};
  update();
});
$("locus-param").addEventListener("change", () => {
  state.locus = $("locus-param").value;
  update();
});
for (const b of document.querySelectorAll("[data-view]")) {
  b.addEventListener("click", () => {
    state.nyquist = b.dataset.view;
    writeUrl();
    syncControls();
    plots.nyquist.redraw();
  });
}
$("theme").addEventListener("click", () => {
  const next = document.documentElement.dataset.theme === "dark" ? "light" : "dark";
  localStorage.setItem("stirling-theme", next);
  applyTheme(next);
  makePlots();
  if (last) showAnalysis(last);
});

// ------------------------------------------------------------------ time domain, load, fit

let lastSim = null;
let lastSweep = null;
const simPanel = createSimPanel(state, () => update());
const fitPanel = createFitPanel(state, () => writeUrl(), (values) => {
  for (const [k, v] of Object.entries(values)) setParam(state, k, v);
  buildControls();
  update();
}, (op, body) => compute.call(op, body, "jobs"));

function showSim(r) {
  lastSim = r;
  simPanel.show(r);
  plots.traces.update(r);
  plots.pv.update(r);
  plots.load.mark(r.simulation.config.b_load);
  document.body.dataset.sims = String(Number(document.body.dataset.sims ?? 0) + 1);
}
let simulator = null;

let sweepFor = null; // the request the shown sweep answers
function markSweepStale() {
  const note = $("sweep-note");
  if (!lastSweep) {
    note.textContent = "Simulates the limit cycle at each load (about 0.1 s of server time).";
    return;
  }
  const stale = JSON.stringify(sweepBody()) !== sweepFor;
  const best = lastSweep.best;
  note.textContent = (best
    ? `Most power into the load: ${best.load_power_w.toFixed(3)} W at b_load = ${best.b_load.toFixed(3)} N·s/m (${(best.y_amplitude_m * 1e3).toFixed(2)} mm piston stroke, ${best.frequency_hz.toFixed(2)} Hz).`
    : "No load of the sweep keeps the engine running.") + (stale ? " The engine has changed since: sweep again." : "");
  note.dataset.stale = String(stale);
}

$("sweep-run").addEventListener("click", async () => {
  const btn = $("sweep-run");
  btn.disabled = true;
  btn.textContent = "Sweeping…";
  const body = sweepBody();
  try {
    const { ok, body: res } = await compute.call("load-sweep", body, "jobs");
    if (!ok) {
      $("sweep-note").textContent = describeError(res);
      return;
    }
    lastSweep = res;
    sweepFor = JSON.stringify(body);
    plots.load.update(res);
    markSweepStale();
  } catch (err) {
    $("sweep-note").textContent = `The server did not answer (${err.message}).`;
  } finally {
    btn.disabled = false;
    btn.textContent = "Sweep load";
  }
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

for (const b of document.querySelectorAll("[data-color]")) {
  b.addEventListener("click", () => {
    state.map_color = b.dataset.color;
    writeUrl();
    syncControls();
    plots.map.redraw();
  });
}

// ------------------------------------------------------------------ export and import

const TITLES = {
  locus: () => `Root locus over ${state.locus}`,
  bode: () => "Bode plot of L(jω)",
  nyquist: () => "Nyquist plot of L(jω)",
  map: () => `Design map ${state.map_x} × ${state.map_y}`,
  traces: () => "x(t) and y(t), nonlinear",
  pv: () => "PV diagram of the last cycle",
  load: () => "Power against load",
};
for (const group of document.querySelectorAll(".exports")) {
  const key = group.dataset.plot;
  for (const btn of group.querySelectorAll("button")) {
    btn.addEventListener("click", () => {
      const plot = plots[key];
      const file = `stirling-lab-${key}`;
      const title = `${TITLES[key]()} — stirling-lab, ${state.preset}`;
      if (btn.dataset.kind === "png") return downloadPng(`${file}.png`, title, plot.uplots());
      const rows = plot.csv();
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
  // Checked by the server like any input: the same rules as saving.
  const { ok, body: checked } = await compute.call("configs/check", body, "jobs");
  if (!ok) return showError({ ...checked, error: `${file.name} cannot be imported: ${checked.error}` });
  if (saved) {
    // An imported file leaves the saved record behind, like another preset does.
    location.href = `/?${toQuery(importedState(checked))}`;
    return;
  }
  const s = importedState(checked);
  Object.assign(state, s);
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

// The design map over two parameters does not depend on their values: it is computed again only
// when another parameter or an axis changes, one request at a time (latest wins). During a drag it
// is coarse, so it keeps up; when the drag ends, full.
const MAP_FULL = [160, 120];
const MAP_COARSE = [64, 48];
let mapKey = null;
let mapper = null;
function mapBody(coarse) {
  const [x, y] = coarse ? MAP_COARSE : MAP_FULL;
  return { ...engineOf(state), x: { param: state.map_x, points: x }, y: { param: state.map_y, points: y } };
}
const mapPanelEl = document.getElementById("plot-map").closest("section");
function refreshMap(gesture) {
  if (!mapper || !near(mapPanelEl)) return;
  const rest = { ...currentParams(state) };
  delete rest[state.map_x];
  delete rest[state.map_y];
  const coarse = gesture !== null;
  const key = JSON.stringify([state.map_x, state.map_y, rest, coarse ? "coarse" : "full"]);
  const fullKey = JSON.stringify([state.map_x, state.map_y, rest, "full"]);
  // What is drawn is already right (a coarse map is not asked for over a full one).
  if (key === mapKey || fullKey === mapKey) return;
  mapKey = key;
  mapper.request(mapBody(coarse), gesture);
}
function showMap(map) {
  plots.map.update(map);
  plots.map.mark(currentParams(state));
}

function makePlots() {
  mapKey = null;
  const redrawMap = mapper !== null;
  for (const id of ["plot-locus", "plot-mag", "plot-phase", "plot-nyquist", "plot-map", "plot-traces", "plot-pv", "plot-load"]) $(id).replaceChildren();
  const tip = $("tooltip");
  plots = {
    locus: createLocus($("plot-locus"), tip, (name, value) => change(name, Number(value.toPrecision(6)))),
    // Bode and Nyquist are linked: a frequency hovered on one is marked on the other.
    bode: createBode($("plot-mag"), $("plot-phase"), tip, (w) => plots.nyquist.highlight(w)),
    nyquist: createNyquist($("plot-nyquist"), tip, () => state.nyquist, (w) => plots.bode.highlight(w)),
    map: createDesignMap($("plot-map"), tip, (xName, x, yName, y) => {
      setParam(state, xName, x);
      change(yName, y);
    }, () => state.map_color),
    traces: createTraces($("plot-traces"), tip),
    pv: createPV($("plot-pv"), tip),
    load: createLoadCurve($("plot-load"), tip, (b) => {
      state.sim.b_load = Number(b.toPrecision(4));
      update();
    }),
  };
  if (lastSim) showSim(lastSim);
  if (lastSweep) plots.load.update(lastSweep);
  if (redrawMap) refreshMap(null);
}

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
  makePlots();
  buildControls();
  const forceServer = new URLSearchParams(location.search).get("compute") === "server";
  compute = await createCompute(CORE_URL, forceServer);
  showComputeMode();
  analyzer = createRequester((b) => compute.call("analysis", b), showAnalysis, showError);
  simulator = createRequester((b) => compute.call("simulate", b, "sim"), showSim, (err) => simPanel.showError(err, describeError(err)));
  mapper = createRequester((b) => compute.call("design-map", b, "map"), showMap, () => {
    // A map that cannot be drawn leaves the last one; the readouts say what is wrong.
  });
  watchNear(simPanelEl, () => simStale && requestSimulation(null));
  watchNear(mapPanelEl, () => refreshMap(null));
  update();
}

start().catch((e) => showError({ error: `Could not start the page: ${e.message}`, fields: [] }));
