// The page's one state object, mirrored to the URL query (replaceState): copying the address bar
// reproduces the view; opening such a URL restores it. Which keys and values are valid comes from
// the core's meta (boot.js), not from a list kept here.

import { META, PARAM_NAMES, PRESETS, byName } from "./boot.js";
import { checkedDesign, designFromQuery, designQuery, designSpec, emptyDesign, isEmptyDesign } from "./designstate.js";

export const SIM_FIELDS = byName(META.sim_fields);
/** The loads the core takes, by kind: {kind, label, fields: [{name, label, unit, shown_unit,
 * shown_factor, from, to, zero_allowed, optional}], main_field}. */
export const LOAD_KINDS = Object.fromEntries(META.load_kinds.map((k) => [k.kind, k]));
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
/** What the root locus may sweep and a map axis be: a parameter, or a field of the load
 * (`load.<field>`). */
const machineField = (state, v) => PARAM_NAMES.includes(v) || loadFieldNames(state.load).includes(v);
const FIELD_KEYS = ["locus", "map_x", "map_y"];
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
    load: null, // what the piston drives: {kind, ...its fields, SI}, or null for none
    sim: {}, // simulation option -> SI value, where set (the core fills in the rest)
    ctl: null, // the stroke controller: {y_amplitude_m, acts_on?, kp?, ki?}, or null
    steps: [], // steps of T_h during the run: [{at_s, t_h}]
    fit: { unknowns: [], targets: {}, uncertainties: {} },
    mc: defaultMc(), // the Monte Carlo form: {tolerances: {param: relative sd}, samples}
    compare: null, // {preset, params, load?}: the configuration pinned as A
    present: [], // the plots shown large in presentation mode (none: not presenting)
    design: emptyDesign(), // the Design panel's problem (designstate.js)
  };
}

/** The simulation options for the API (only what the user set). */
export function simOptions(state) {
  const o = { ...state.sim };
  if (state.ctl) o.controller = { kind: "stroke", ...state.ctl };
  if (state.steps.length) o.t_h_steps = state.steps.map((st) => ({ ...st }));
  return o;
}

/** `load.<field>` of each field of the load (none without one). */
export function loadFieldNames(load) {
  return load ? (LOAD_KINDS[load.kind]?.fields ?? []).map((f) => `load.${f.name}`) : [];
}

/** A load as a view, a link or a live state carries it: its kind known, every field a finite
 * number (an optional one may be left out); otherwise none. */
export function checkedLoad(v) {
  const kind = v && typeof v === "object" ? LOAD_KINDS[v.kind] : null;
  if (!kind || !kind.fields.length) return null;
  const out = { kind: kind.kind };
  for (const f of kind.fields) {
    const x = v[f.name];
    if (Number.isFinite(x)) out[f.name] = x;
    else if (!f.optional) return null;
  }
  return out;
}

/**
 * The load of a view or link written before the load was shared: its `sim.b_load` is a damper
 * and its alternator's resistance all load (R_c = 0); with both, the alternator is the load and
 * the damper joins b_p (the core reads old requests the same way: `SimOptions::migrate`).
 * Returns {load, b_p_extra}.
 */
function legacyLoad(b_load, alt) {
  const b = Number.isFinite(b_load) && b_load !== 0 ? b_load : null;
  if (alt && Number.isFinite(alt.motor_constant_n_per_a) && Number.isFinite(alt.resistance_ohm)) {
    return {
      load: checkedLoad({ kind: "alternator", motor_constant_n_per_a: alt.motor_constant_n_per_a, coil_resistance_ohm: 0, inductance_h: alt.inductance_h ?? 0, load_resistance_ohm: alt.resistance_ohm }),
      b_p_extra: b ?? 0,
    };
  }
  return { load: b != null ? checkedLoad({ kind: "damper", b_load: b }) : null, b_p_extra: 0 };
}

/** Folds a legacy damper beside an alternator into b_p (see `legacyLoad`). */
function foldIntoBp(state, extra) {
  if (!extra) return;
  const preset = state.presetParams ?? PRESETS.find((p) => p.id === state.preset)?.params;
  const b_p = state.overrides.b_p ?? preset?.b_p;
  if (Number.isFinite(b_p)) setParam(state, "b_p", b_p + extra);
}

/** The stroke controller of a view, link or live state, checked; or null. */
function checkedCtl(c) {
  if (!c || typeof c !== "object" || !(Number.isFinite(c.y_amplitude_m) && c.y_amplitude_m > 0)) return null;
  const out = { y_amplitude_m: c.y_amplitude_m };
  if (typeof c.acts_on === "string") out.acts_on = c.acts_on;
  for (const k of ["kp", "ki"]) if (Number.isFinite(c[k])) out[k] = c[k];
  return out;
}

const checkedSteps = (list) => (Array.isArray(list) ? list : [])
  .filter((st) => st && Number.isFinite(st.at_s) && Number.isFinite(st.t_h))
  .map((st) => ({ at_s: st.at_s, t_h: st.t_h }));

/** The page's view as a saved configuration keeps it. */
export function viewOf(state) {
  return {
    ...Object.fromEntries(VIEW_KEYS.map((k) => [k, state[k]])),
    ...(state.lin_y != null ? { lin_y_m: state.lin_y } : {}),
    ...(state.load ? { load: { ...state.load } } : {}),
    sim: simOptions(state),
    fit: {
      unknowns: [...state.fit.unknowns],
      targets: { ...state.fit.targets },
      ...(Object.keys(state.fit.uncertainties).length ? { uncertainties: { ...state.fit.uncertainties } } : {}),
    },
    monte_carlo: { tolerances: { ...state.mc.tolerances }, samples: state.mc.samples },
    ...(state.compare ? { compare: { preset: state.compare.preset, params: { ...state.compare.params }, ...(state.compare.load ? { load: { ...state.compare.load } } : {}) } } : {}),
    ...(isEmptyDesign(state.design) ? {} : { design: designSpec(state.design) }),
  };
}

/** Applies a saved (or imported) view over the defaults; unknown or bad keys are ignored. */
export function applyView(state, view = {}) {
  const v = view ?? {};
  state.lin_y = Number.isFinite(v.lin_y_m) && v.lin_y_m > 0 ? v.lin_y_m : null;
  state.sim = {};
  const sim = v.sim ?? {};
  for (const [k, x] of Object.entries(sim)) {
    if (k in SIM_FIELDS && Number.isFinite(x)) state.sim[k] = x;
  }
  const old = legacyLoad(sim.b_load, sim.alternator);
  state.load = checkedLoad(v.load) ?? old.load;
  if (!v.load) foldIntoBp(state, old.b_p_extra);
  state.ctl = checkedCtl(sim.controller);
  state.steps = checkedSteps(sim.t_h_steps);
  for (const k of VIEW_KEYS) {
    if (FIELD_KEYS.includes(k) ? machineField(state, v[k]) : CHOICES[k].includes(v[k])) state[k] = v[k];
  }
  const c = v.compare;
  state.compare = c && typeof c === "object" && PRESETS.some((p) => p.id === (c.preset ?? PRESETS[0].id))
    ? withLoad({ preset: c.preset ?? PRESETS[0].id, params: Object.fromEntries(Object.entries(c.params ?? {}).filter(([k, x]) => PARAM_NAMES.includes(k) && Number.isFinite(x))) }, checkedLoad(c.load))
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
      tolerances: Object.fromEntries(Object.entries(mc.tolerances ?? {}).filter(([k, x]) => machineField(state, k) && okTolerance(x))),
      samples: Number.isInteger(mc.samples) && mc.samples >= 1 && mc.samples <= MC_SAMPLES_MAX ? mc.samples : defaultMc().samples,
    }
    : defaultMc();
  state.design = checkedDesign(v.design, (k) => machineField(state, k));
}

/** A pinned configuration with its load, where it has one. */
const withLoad = (pin, load) => (load ? { ...pin, load } : pin);

/** The full parameter set the state describes. */
/** Whether parameter `name` is set to other than the preset's (or the saved record's) value: an
 * override equal to it (an address that names the preset's own value) is no change. */
export const changedFromPreset = (state, name) => name in state.overrides && state.overrides[name] !== state.presetParams?.[name];

export function currentParams(state) {
  return { ...state.presetParams, ...state.overrides };
}

/** A parameter, or a field of the load (`load.<name>`), set to `value` (SI). */
export function setField(state, name, value) {
  if (name.startsWith("load.")) {
    if (state.load) state.load = { ...state.load, [name.slice(5)]: value };
  } else {
    setParam(state, name, value);
  }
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
  // The load as the API's GET query writes it: `load_kind=`, `load_<field>=`.
  const kind = LOAD_KINDS[q.get("load_kind")];
  if (kind) {
    state.load = checkedLoad(Object.fromEntries([["kind", kind.kind], ...kind.fields.map((f) => [f.name, numberAt(`load_${f.name}`)])]));
  }
  // Links made before: `sim_b_load=`, `alt_motor_constant_n_per_a=`, `alt_resistance_ohm=`, `alt_inductance_h=`.
  const alt = { motor_constant_n_per_a: numberAt("alt_motor_constant_n_per_a"), resistance_ohm: numberAt("alt_resistance_ohm"), inductance_h: numberAt("alt_inductance_h") ?? 0 };
  const old = legacyLoad(numberAt("sim_b_load"), alt.motor_constant_n_per_a !== null ? alt : null);
  const oldExtra = kind ? 0 : old.b_p_extra;
  if (!kind && old.load) state.load = old.load;
  const ctlY = numberAt("ctl_y");
  if (ctlY !== null) {
    state.ctl = checkedCtl({ y_amplitude_m: ctlY, acts_on: q.get("ctl_on") ?? undefined, kp: numberAt("ctl_kp") ?? undefined, ki: numberAt("ctl_ki") ?? undefined });
  }
  const steps = q.get("th_steps");
  if (steps !== null) state.steps = checkedSteps(steps.split(",").map((pair) => pair.split(":").map(Number)).map(([at_s, t_h]) => ({ at_s, t_h })));
  for (const k of VIEW_KEYS) {
    const v = q.get(k);
    if (v && (FIELD_KEYS.includes(k) ? machineField(state, v) : CHOICES[k].includes(v))) state[k] = v;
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
      .map(([k, x]) => [k, Number(x)]).filter(([k, x]) => machineField(state, k) && okTolerance(x)));
  }
  const n = numberAt("mc_n");
  if (n !== null && Number.isInteger(n) && n >= 1 && n <= MC_SAMPLES_MAX) state.mc.samples = n;
  state.overrides = {};
  for (const name of PARAM_NAMES) {
    const v = numberAt(name);
    if (v !== null) state.overrides[name] = v;
  }
  foldIntoBp(state, oldExtra);
  // A: the preset after `pin=`, its parameters after `pin_` (all of them, so the pin is exact).
  const pin = q.get("pin");
  if (pin && presetIds.concat(PRESETS.map((p) => p.id)).includes(pin)) {
    const params = {};
    for (const name of PARAM_NAMES) {
      const v = numberAt(`pin_${name}`);
      if (v !== null) params[name] = v;
    }
    // A's load: `pin_load_kind=`, `pin_load_<field>=` (none: the bare engine).
    const kindA = LOAD_KINDS[q.get("pin_load_kind")];
    const loadA = kindA && checkedLoad(Object.fromEntries([["kind", kindA.kind], ...kindA.fields.map((f) => [f.name, numberAt(`pin_load_${f.name}`)])]));
    state.compare = withLoad({ preset: pin, params }, loadA);
  }
  const design = designFromQuery(q, (k) => machineField(state, k));
  if (design) state.design = design;
  const present = q.get("present");
  if (present !== null) state.present = present.split(",").filter((k) => plots.includes(k)).slice(0, 2);
}

/**
 * The query string for the state: what differs from `base` (the page's defaults, or on a saved
 * link the saved record's view, with no preset: the record fixes it).
 */
export function toQuery(state, base = { preset: true, ...DEFAULT_VIEW, sim: {}, load: null, ctl: null, steps: [], fit: { unknowns: [], targets: {}, uncertainties: {} }, mc: defaultMc(), design: emptyDesign() }) {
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
  if (JSON.stringify(state.load) !== JSON.stringify(base.load ?? null)) {
    q.set("load_kind", state.load?.kind ?? "none");
    for (const [k, v] of Object.entries(state.load ?? {})) if (k !== "kind") q.set(`load_${k}`, String(v));
  }
  if (JSON.stringify(state.ctl) !== JSON.stringify(base.ctl ?? null)) {
    // `ctl_y=0`: no controller (a variant of a saved record that had one).
    q.set("ctl_y", String(state.ctl?.y_amplitude_m ?? 0));
    if (state.ctl?.acts_on) q.set("ctl_on", state.ctl.acts_on);
    for (const k of ["kp", "ki"]) if (state.ctl?.[k] != null) q.set(`ctl_${k}`, String(state.ctl[k]));
  }
  if (JSON.stringify(state.steps) !== JSON.stringify(base.steps ?? [])) {
    q.set("th_steps", state.steps.map((st) => `${st.at_s}:${st.t_h}`).join(","));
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
    if (state.compare.load) {
      q.set("pin_load_kind", state.compare.load.kind);
      for (const [k, v] of Object.entries(state.compare.load)) if (k !== "kind") q.set(`pin_load_${k}`, String(v));
    }
  }
  if (JSON.stringify(state.design) !== JSON.stringify(base.design ?? emptyDesign())) {
    designQuery(state.design, q);
    // None, where the saved record's view has one: an empty list of requirements says so.
    if (isEmptyDesign(state.design)) q.set("dr", "");
  }
  if (state.present.length) q.set("present", state.present.join(","));
  return q.toString();
}

/** The engine part of every request: the preset and every parameter (a saved record's base too). */
export function engineOf(state) {
  return { preset: state.preset, params: currentParams(state) };
}

/** The engine with its load, as every request of the machine sends it (no load: left out, the
 * bare engine). */
export function machineOf(state) {
  return { ...engineOf(state), ...(state.load ? { load: { ...state.load } } : {}) };
}

/** The stroke the linear power is given for, when one is chosen. */
const linearOf = (state) => (state.lin_y != null ? { linear: { y_amplitude_m: state.lin_y } } : {});

/** The analysis request. */
export function analysisBody(state) {
  return { ...machineOf(state), locus: { param: state.locus }, ...linearOf(state) };
}

/** The load sweep's body: the machine and the simulation options (a controller and T_h steps
 * are not part of a sweep). */
export const sweepBody = (state) => ({ ...machineOf(state), sim: { ...state.sim } });

/** The simulation's: the machine, every option, and the stroke for the linear power. */
export const simBody = (state) => ({ ...machineOf(state), sim: simOptions(state), ...linearOf(state) });
