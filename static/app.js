// The dashboard: sliders and boxes change the one state object; every change asks the server for
// a new analysis (latest wins) and redraws readouts and plots from it.

import { createAnalyzer, describeError, getJson, postJson } from "./js/api.js";
import { numberField } from "./js/dom.js";
import { downloadCsv, downloadJson, downloadPng } from "./js/export.js";
import { createBode, createDesignMap, createLocus, createNyquist } from "./js/plots.js";
import {
  PARAMS, PARAM_NAMES, applyView, createState, currentParams,
  fromQuery, requestBody, setParam, simOptions, sliderRange, toQuery, viewOf,
} from "./js/state.js";
import { createFitPanel } from "./js/fitpanel.js";
import { createSimPanel } from "./js/simpanel.js";
import { createLoadCurve, createPV, createTraces } from "./js/timeplots.js";

const $ = (id) => document.getElementById(id);
const state = createState();
let presets = [];
let plots = null;
let last = null; // the last analysis drawn
const perf = (window.__stirlingPerf = { marks: [], redraws: 0 });

// A saved configuration the page was opened with (/c/{id}), or null.
const savedEl = document.getElementById("saved-config");
const saved = savedEl ? JSON.parse(savedEl.dataset.json) : null;

const labels = {};
for (const span of $("param-meta").content.querySelectorAll("span")) {
  labels[span.dataset.name] = span.dataset.label;
}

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
  const params = currentParams(state);
  for (const [name, meta] of Object.entries(PARAMS)) {
    if (meta.main) {
      const r = sliderRange(name, params);
      const wrap = document.createElement("div");
      wrap.className = "slider";
      wrap.innerHTML = `
        <label for="s-${name}"><span class="name"></span><span class="hint"></span></label>
        <div class="row">
          <input type="range" id="s-${name}" min="${r.min}" max="${r.max}" step="${r.step}">
          <span class="num"><input type="number" id="n-${name}" step="any" inputmode="decimal"><span class="unit"></span></span>
        </div>
        <div class="marks"><span>${r.min}</span><span>${r.max} ${meta.unit}</span></div>`;
      wrap.querySelector(".name").textContent = meta.label;
      wrap.querySelector(".unit").textContent = meta.unit;
      wrap.querySelector(`#n-${name}`).setAttribute("aria-label", `${meta.label} in ${meta.unit}`);
      sliders.append(wrap);
      const range = wrap.querySelector(`#s-${name}`);
      const box = wrap.querySelector(`#n-${name}`);
      range.addEventListener("input", () => {
        perf.pending = performance.now();
        box.value = range.value;
        change(name, Number(range.value), `drag:${name}`);
      });
      box.addEventListener("change", () => commitBox(name, box, 1));
    } else {
      const { label, num, box } = numberField(`p-${name}`, name, meta.unit);
      const small = document.createElement("small");
      small.textContent = labels[name] ?? "";
      label.append(small);
      box.addEventListener("change", () => commitBox(name, box, meta.scale));
      others.append(label, num);
    }
  }
  syncControls();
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
  for (const [name, meta] of Object.entries(PARAMS)) {
    const v = params[name];
    if (meta.main) {
      const range = $(`s-${name}`), box = $(`n-${name}`);
      if (document.activeElement !== range) range.value = String(v);
      if (document.activeElement !== box) box.value = fmtInput(v);
      const hint = range.closest(".slider").querySelector(".hint");
      hint.textContent = name in state.overrides ? "changed" : "";
    } else {
      const box = $(`p-${name}`);
      if (document.activeElement !== box) box.value = fmtInput(v * meta.scale);
    }
  }
  $("preset").value = state.preset;
  $("locus-param").value = state.locus;
  $("map-x").value = state.map_x;
  $("map-y").value = state.map_y;
  $("map-growth").setAttribute("aria-pressed", String(state.map_color === "growth"));
  $("map-frequency").setAttribute("aria-pressed", String(state.map_color === "frequency"));
  simPanel.sync();
  fitPanel.sync();
  $("nyq-near").setAttribute("aria-pressed", String(state.nyquist === "near"));
  $("nyq-full").setAttribute("aria-pressed", String(state.nyquist === "full"));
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
  analyzer.request(requestBody(state), gesture);
  requestSimulation(gesture);
  markSweepStale();
}

// The simulation follows a drag once it pauses (SIM_SETTLE_MS without input), so that the
// analysis keeps the browser's and the server's attention while the thumb moves.
const SIM_SETTLE_MS = 120;
let simTimer = null;
function requestSimulation(gesture) {
  clearTimeout(simTimer);
  if (gesture) simTimer = setTimeout(() => simulator.request(simBody()), SIM_SETTLE_MS);
  else simulator.request(simBody());
}

/** The load sweep's body: the engine and the simulation options. */
const sweepBody = () => ({ preset: state.preset, params: currentParams(state), sim: simOptions(state) });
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
  const q = saved ? toQuery(state, savedBase()) : toQuery(state);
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
  const t0 = performance.now();
  last = a;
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
  refreshMap(a.params);
  fitPanel.hint(a);
  perf.redraws += 1;
  perf.render = (perf.render ?? []);
  perf.render.push(performance.now() - t0);
  if (perf.pending != null) {
    const t0 = perf.pending;
    perf.pending = null;
    requestAnimationFrame(() => {
      perf.marks.push(performance.now() - t0);
      performance.measure("slider-to-paint", { start: t0, end: performance.now() });
    });
  }
  document.body.dataset.redraws = String(perf.redraws);
}

function showError(err) {
  const e = $("error");
  e.textContent = describeError(err);
  e.hidden = false;
}

const analyzer = createAnalyzer(showAnalysis, showError);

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
  buildControls();
  update();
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
  } catch (err) {
    $("save-error").textContent = `The server did not answer (${err.message}).`;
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
for (const [id, view] of [["nyq-near", "near"], ["nyq-full", "full"]]) {
  $(id).addEventListener("click", () => {
    state.nyquist = view;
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
});

function showSim(r) {
  lastSim = r;
  simPanel.show(r);
  plots.traces.update(r);
  plots.pv.update(r);
  plots.load.mark(r.simulation.config.b_load);
  document.body.dataset.sims = String(Number(document.body.dataset.sims ?? 0) + 1);
}
const simulator = createAnalyzer(showSim, (err) => simPanel.showError(err, describeError(err)), "/api/simulate");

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
    const { ok, body: res } = await postJson("/api/load-sweep", body);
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

for (const [id, color] of [["map-growth", "growth"], ["map-frequency", "frequency"]]) {
  $(id).addEventListener("click", () => {
    state.map_color = color;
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
  const { ok, body: checked } = await postJson("/api/configs/check", body);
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

// The design map over two parameters does not depend on their values: it is fetched again only
// when another parameter or an axis changes, one request at a time.
let mapKey = null;
let mapBusy = false;
async function refreshMap(params) {
  const rest = { ...params };
  delete rest[state.map_x];
  delete rest[state.map_y];
  const key = new URLSearchParams([
    ["x_param", state.map_x], ["y_param", state.map_y], ["x_points", "160"], ["y_points", "120"],
    ...Object.entries(rest).map(([k, v]) => [k, String(v)]),
  ]).toString();
  if (key === mapKey || mapBusy) return;
  mapBusy = true;
  try {
    const map = await getJson(`/api/design-map?${key}`);
    mapKey = key;
    plots.map.update(map);
    plots.map.mark(params);
  } catch {
    // A map that cannot be drawn leaves the last one; the readouts say what is wrong.
  } finally {
    mapBusy = false;
  }
  if (last) {
    const now = currentParams(state);
    const changed = PARAM_NAMES.some((n) => now[n] !== params[n]);
    if (changed || key !== mapKey) refreshMap(now);
  }
}

function makePlots() {
  mapKey = null;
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
}

async function start() {
  presets = await getJson("/api/presets");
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
  simPanel.build();
  fitPanel.build();
  makePlots();
  buildControls();
  update();
}

start().catch((e) => showError({ error: `Could not load the page's data: ${e.message}` }));
