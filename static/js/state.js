// The page's one state object, mirrored to the URL query (replaceState): copying the address bar
// reproduces the view; opening such a URL restores it. Which keys and values are valid comes from
// the core's meta (boot.js), not from a list kept here.

import { META, PARAM_NAMES, PRESETS, byName } from "./boot.js";

export const SIM_FIELDS = byName(META.sim_fields);
export const ALT_FIELDS = byName(META.alternator_fields);
export const FIT_TARGETS = byName(META.fit_targets);
const MAP_COLORS = META.map_colors.map((c) => c.id);
const NYQUIST_VIEWS = META.nyquist_views.map((c) => c.id);
const FREQ_UNITS = META.freq_units.map((c) => c.id);
const SENSITIVITY_FIGURES = META.sensitivity_figures.map((c) => c.id);
const MC_SAMPLES_MAX = META.limits.monte_carlo_samples_max;
/** A relative standard deviation the core takes: at least 0, below its limit. */
const okTolerance = (x) => Number.isFinite(x) && x >= 0 && x < META.limits.tolerance_below;
export const DEFAULT_VIEW = META.default_view;
const VIEW_KEYS = Object.keys(DEFAULT_VIEW);
const CHOICES = {
  freq_unit: FREQ_UNITS,
  locus: PARAM_NAMES,
  nyquist: NYQUIST_VIEWS,
  map_x: PARAM_NAMES,
  map_y: PARAM_NAMES,
  map_color: MAP_COLORS,
  sensitivity: SENSITIVITY_FIGURES,
};

/** The Monte Carlo form the page opens with: the core's tolerances and sample count. */
const defaultMc = () => ({ tolerances: { ...META.monte_carlo_tolerances }, samples: META.limits.monte_carlo_samples_default });
const sameMc = (a, b) => JSON.stringify(a) === JSON.stringify(b);

export function createState() {
  return {
    preset: PRESETS[0].id,
    presetParams: null, // the preset's (or the saved record's) parameters, SI
    overrides: {}, // parameter -> SI value, where it differs from presetParams
    ...DEFAULT_VIEW,
    lin_y: null, // piston amplitude (m) for the linear power figure, or null: the simulated one
    sim: {}, // simulation option -> SI value, where set (the core fills in the rest)
    alt: null, // {motor_constant_n_per_a, resistance_ohm, inductance_h} or null
    fit: { unknowns: [], targets: {}, uncertainties: {} },
    mc: defaultMc(), // the Monte Carlo form: {tolerances: {param: relative sd}, samples}
    compare: null, // {preset, params}: the configuration pinned as A
    present: [], // the plots shown large in presentation mode (none: not presenting)
  };
}

/** The simulation options for the API (only what the user set). */
export function simOptions(state) {
  const o = { ...state.sim };
  if (state.alt) o.alternator = { ...state.alt };
  return o;
}

/** The page's view as a saved configuration keeps it. */
export function viewOf(state) {
  return {
    ...Object.fromEntries(VIEW_KEYS.map((k) => [k, state[k]])),
    ...(state.lin_y != null ? { lin_y_m: state.lin_y } : {}),
    sim: simOptions(state),
    fit: {
      unknowns: [...state.fit.unknowns],
      targets: { ...state.fit.targets },
      ...(Object.keys(state.fit.uncertainties).length ? { uncertainties: { ...state.fit.uncertainties } } : {}),
    },
    monte_carlo: { tolerances: { ...state.mc.tolerances }, samples: state.mc.samples },
    ...(state.compare ? { compare: { preset: state.compare.preset, params: { ...state.compare.params } } } : {}),
  };
}

/** Applies a saved (or imported) view over the defaults; unknown or bad keys are ignored. */
export function applyView(state, view = {}) {
  const v = view ?? {};
  for (const k of VIEW_KEYS) if (CHOICES[k].includes(v[k])) state[k] = v[k];
  state.lin_y = Number.isFinite(v.lin_y_m) && v.lin_y_m > 0 ? v.lin_y_m : null;
  state.sim = {};
  state.alt = null;
  for (const [k, x] of Object.entries(v.sim ?? {})) {
    if (k in SIM_FIELDS && Number.isFinite(x)) state.sim[k] = x;
    if (k === "alternator" && x) state.alt = { inductance_h: 0, ...x };
  }
  const c = v.compare;
  state.compare = c && typeof c === "object" && PRESETS.some((p) => p.id === (c.preset ?? PRESETS[0].id))
    ? { preset: c.preset ?? PRESETS[0].id, params: Object.fromEntries(Object.entries(c.params ?? {}).filter(([k, x]) => PARAM_NAMES.includes(k) && Number.isFinite(x))) }
    : null;
  const f = v.fit ?? {};
  state.fit = {
    unknowns: (f.unknowns ?? []).filter((n) => PARAM_NAMES.includes(n)),
    targets: Object.fromEntries(Object.entries(f.targets ?? {}).filter(([k, x]) => k in FIT_TARGETS && Number.isFinite(x))),
    uncertainties: Object.fromEntries(Object.entries(f.uncertainties ?? {}).filter(([k, x]) => k in FIT_TARGETS && Number.isFinite(x) && x > 0)),
  };
  const mc = v.monte_carlo;
  state.mc = mc && typeof mc === "object"
    ? {
      tolerances: Object.fromEntries(Object.entries(mc.tolerances ?? {}).filter(([k, x]) => PARAM_NAMES.includes(k) && okTolerance(x))),
      samples: Number.isInteger(mc.samples) && mc.samples >= 1 && mc.samples <= MC_SAMPLES_MAX ? mc.samples : defaultMc().samples,
    }
    : defaultMc();
}

/** The full parameter set the state describes. */
export function currentParams(state) {
  return { ...state.presetParams, ...state.overrides };
}

export function setParam(state, name, value) {
  if (state.presetParams && state.presetParams[name] === value) {
    delete state.overrides[name];
  } else {
    state.overrides[name] = value;
  }
}

/**
 * Reads the URL query into the state; unknown keys are ignored. `plots`: the charts presentation
 * mode may show (the panels' registry says which).
 */
export function fromQuery(state, search, presetIds, plots) {
  const q = new URLSearchParams(search);
  const preset = q.get("preset");
  if (preset && presetIds.includes(preset)) state.preset = preset;
  for (const k of VIEW_KEYS) {
    const v = q.get(k);
    if (v && CHOICES[k].includes(v)) state[k] = v;
  }
  const numberAt = (key) => {
    const raw = q.get(key);
    if (raw === null || raw.trim() === "") return null;
    const v = Number(raw);
    return Number.isFinite(v) ? v : null;
  };
  const linY = numberAt("lin_y");
  if (linY !== null && linY > 0) state.lin_y = linY;
  for (const k of Object.keys(SIM_FIELDS)) {
    const v = numberAt(`sim_${k}`);
    if (v !== null) state.sim[k] = v;
  }
  const alt = Object.keys(ALT_FIELDS).map((k) => numberAt(`alt_${k}`));
  if (alt[0] !== null && alt[1] !== null) {
    state.alt = { motor_constant_n_per_a: alt[0], resistance_ohm: alt[1], inductance_h: alt[2] ?? 0 };
  }
  const unknowns = q.get("fit");
  if (unknowns !== null) state.fit.unknowns = unknowns.split(",").filter((n) => PARAM_NAMES.includes(n));
  for (const k of Object.keys(FIT_TARGETS)) {
    const v = numberAt(`fit_${k}`);
    if (v !== null) state.fit.targets[k] = v;
    const sd = numberAt(`fitsd_${k}`);
    if (sd !== null && sd > 0) state.fit.uncertainties[k] = sd;
  }
  // The Monte Carlo form: `mc=k_d:0.05,b_p:0.1` (every tolerance, so the form is exact), `mc_n=`.
  const mc = q.get("mc");
  if (mc !== null) {
    state.mc.tolerances = Object.fromEntries(mc.split(",").map((kv) => kv.split(":"))
      .map(([k, x]) => [k, Number(x)]).filter(([k, x]) => PARAM_NAMES.includes(k) && okTolerance(x)));
  }
  const n = numberAt("mc_n");
  if (n !== null && Number.isInteger(n) && n >= 1 && n <= MC_SAMPLES_MAX) state.mc.samples = n;
  state.overrides = {};
  for (const name of PARAM_NAMES) {
    const v = numberAt(name);
    if (v !== null) state.overrides[name] = v;
  }
  // A: the preset after `pin=`, its parameters after `pin_` (all of them, so the pin is exact).
  const pin = q.get("pin");
  if (pin && presetIds.concat(PRESETS.map((p) => p.id)).includes(pin)) {
    const params = {};
    for (const name of PARAM_NAMES) {
      const v = numberAt(`pin_${name}`);
      if (v !== null) params[name] = v;
    }
    state.compare = { preset: pin, params };
  }
  const present = q.get("present");
  if (present !== null) state.present = present.split(",").filter((k) => plots.includes(k)).slice(0, 2);
}

/**
 * The query string for the state: what differs from `base` (the page's defaults, or on a saved
 * link the saved record's view, with no preset: the record fixes it).
 */
export function toQuery(state, base = { preset: true, ...DEFAULT_VIEW, sim: {}, alt: null, fit: { unknowns: [], targets: {}, uncertainties: {} }, mc: defaultMc() }) {
  const q = new URLSearchParams();
  if (base.preset) q.set("preset", state.preset);
  for (const name of PARAM_NAMES) {
    if (name in state.overrides) q.set(name, String(state.overrides[name]));
  }
  for (const k of VIEW_KEYS) {
    if (state[k] !== base[k]) q.set(k, state[k]);
  }
  if (state.lin_y != null && state.lin_y !== base.lin_y) q.set("lin_y", String(state.lin_y));
  for (const [k, v] of Object.entries(state.sim)) {
    if (base.sim?.[k] !== v) q.set(`sim_${k}`, String(v));
  }
  if (JSON.stringify(state.alt) !== JSON.stringify(base.alt ?? null) && state.alt) {
    for (const k of Object.keys(ALT_FIELDS)) q.set(`alt_${k}`, String(state.alt[k] ?? 0));
  }
  const f = state.fit, bf = base.fit ?? { unknowns: [], targets: {}, uncertainties: {} };
  if (f.unknowns.join(",") !== bf.unknowns.join(",")) q.set("fit", f.unknowns.join(","));
  for (const [k, v] of Object.entries(f.targets)) {
    if (bf.targets[k] !== v) q.set(`fit_${k}`, String(v));
  }
  for (const [k, v] of Object.entries(f.uncertainties)) {
    if (bf.uncertainties?.[k] !== v) q.set(`fitsd_${k}`, String(v));
  }
  const bmc = base.mc ?? defaultMc();
  if (!sameMc(state.mc.tolerances, bmc.tolerances)) {
    q.set("mc", Object.entries(state.mc.tolerances).map(([k, x]) => `${k}:${x}`).join(","));
  }
  if (state.mc.samples !== bmc.samples) q.set("mc_n", String(state.mc.samples));
  if (state.compare && JSON.stringify(state.compare) !== JSON.stringify(base.compare ?? null)) {
    q.set("pin", state.compare.preset);
    for (const [k, v] of Object.entries(state.compare.params)) q.set(`pin_${k}`, String(v));
  }
  if (state.present.length) q.set("present", state.present.join(","));
  return q.toString();
}

/** The engine part of every request: the preset and every parameter (a saved record's base too). */
export function engineOf(state) {
  return { preset: state.preset, params: currentParams(state) };
}

/** The analysis request. */
export function analysisBody(state) {
  return { ...engineOf(state), locus: { param: state.locus } };
}

/** The load sweep's body: the engine and the simulation options. */
export const sweepBody = (state) => ({ ...engineOf(state), sim: simOptions(state) });

/** The simulation's: the same, and the stroke for the linear power when one is chosen. */
export const simBody = (state) => ({
  ...sweepBody(state),
  ...(state.lin_y != null ? { linear: { y_amplitude_m: state.lin_y } } : {}),
});
