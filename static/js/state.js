// The page's one state object, mirrored to the URL query (replaceState): copying the address bar
// reproduces the view; opening such a URL restores it.

/** Every parameter with its SI unit and how the page shows it (engineering units). */
export const PARAMS = {
  t_h: { unit: "K", scale: 1, main: true, label: "Hot-side temperature T_h" },
  b: { unit: "N·s/m", scale: 1, main: true, label: "Rod–piston damping b" },
  b_p: { unit: "N·s/m", scale: 1, main: true, label: "Piston–wall damping b_p" },
  a: { unit: "cm²", scale: 1e4 },
  a_r: { unit: "cm²", scale: 1e4 },
  b_d: { unit: "N·s/m", scale: 1 },
  k_d: { unit: "N/m", scale: 1 },
  k_p: { unit: "N/m", scale: 1 },
  m_d: { unit: "g", scale: 1e3 },
  m_p: { unit: "g", scale: 1e3 },
  p0: { unit: "kPa", scale: 1e-3 },
  t_k: { unit: "K", scale: 1 },
  v_h0: { unit: "cm³", scale: 1e6 },
  v_k0: { unit: "cm³", scale: 1e6 },
};

export const LOCUS_PARAMS = ["t_h", "b", "b_p"];
export const PARAM_NAMES = Object.keys(PARAMS);

/** The simulation options the page offers: URL key, unit shown, SI scale, API field. */
export const SIM_FIELDS = {
  b_load: { unit: "N·s/m", scale: 1, label: "Load damping b_load" },
  duration_s: { unit: "s", scale: 1, label: "Engine time" },
  x_stop_m: { unit: "mm", scale: 1e3, label: "Displacer stop |x|" },
  y_stop_m: { unit: "mm", scale: 1e3, label: "Piston stop |y|" },
  stop_stiffness_n_per_m: { unit: "kN/m", scale: 1e-3, label: "Stop stiffness" },
  stop_damping_ratio: { unit: "", scale: 1, label: "Stop damping ratio" },
  x0_m: { unit: "mm", scale: 1e3, label: "Initial displacer offset" },
  v_c: { unit: "cm³", scale: 1e6, label: "Cold dead volume V_c" },
  v_r: { unit: "cm³", scale: 1e6, label: "Regenerator volume V_r" },
  v_e: { unit: "cm³", scale: 1e6, label: "Hot dead volume V_e" },
};
/** The alternator's fields (all three given, or no alternator). */
export const ALT_FIELDS = {
  motor_constant_n_per_a: { unit: "N/A", scale: 1, label: "Motor constant K" },
  resistance_ohm: { unit: "Ω", scale: 1, label: "Resistance R" },
  inductance_h: { unit: "mH", scale: 1e3, label: "Inductance L" },
};
export const FIT_TARGETS = {
  onset_t_h_k: { unit: "K", label: "Onset T_h" },
  frequency_hz: { unit: "Hz", label: "Frequency" },
  gain_margin_db: { unit: "dB", label: "Gain margin" },
  phase_margin_deg: { unit: "°", label: "Phase margin" },
};
export const MAP_COLORS = ["growth", "frequency"];
export const DEFAULT_VIEW = { locus: "t_h", nyquist: "near", map_x: "t_h", map_y: "b_p", map_color: "growth" };
export const NYQUIST_VIEWS = ["near", "full"];

/** Slider ranges (SI) chosen to hold the onset temperature and both critical frictions. */
export function sliderRange(name, params) {
  switch (name) {
    case "t_h":
      return { min: Math.ceil(params.t_k + 1), max: 1500, step: 1 };
    case "b":
      return { min: 0, max: 300, step: 0.5 };
    case "b_p":
      return { min: 0, max: 20, step: 0.01 };
  }
  return null;
}

export function createState() {
  return {
    preset: "b10b",
    presetParams: null, // the preset's parameters (SI), from /api/presets
    overrides: {}, // parameter -> SI value, where it differs from the preset
    locus: "t_h",
    nyquist: "near",
    map_x: "t_h",
    map_y: "b_p",
    map_color: "growth",
    lin_y: null, // piston amplitude (m) for the linear power figure, or null: the simulated one
    sim: {}, // SIM_FIELDS key -> SI value, where set (the server fills in the rest)
    alt: null, // {motor_constant_n_per_a, resistance_ohm, inductance_h} or null
    fit: { unknowns: [], targets: {} },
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
    locus: state.locus,
    nyquist: state.nyquist,
    map_x: state.map_x,
    map_y: state.map_y,
    map_color: state.map_color,
    ...(state.lin_y != null ? { lin_y_m: state.lin_y } : {}),
    sim: simOptions(state),
    fit: { unknowns: [...state.fit.unknowns], targets: { ...state.fit.targets } },
  };
}

/** Applies a saved (or imported) view over the defaults; unknown or bad keys are ignored. */
export function applyView(state, view = {}) {
  const v = view ?? {};
  if (LOCUS_PARAMS.includes(v.locus)) state.locus = v.locus;
  if (NYQUIST_VIEWS.includes(v.nyquist)) state.nyquist = v.nyquist;
  if (PARAM_NAMES.includes(v.map_x)) state.map_x = v.map_x;
  if (PARAM_NAMES.includes(v.map_y)) state.map_y = v.map_y;
  if (MAP_COLORS.includes(v.map_color)) state.map_color = v.map_color;
  state.lin_y = Number.isFinite(v.lin_y_m) && v.lin_y_m > 0 ? v.lin_y_m : null;
  state.sim = {};
  state.alt = null;
  for (const [k, x] of Object.entries(v.sim ?? {})) {
    if (k in SIM_FIELDS && Number.isFinite(x)) state.sim[k] = x;
    if (k === "alternator" && x) state.alt = { inductance_h: 0, ...x };
  }
  const f = v.fit ?? {};
  state.fit = {
    unknowns: (f.unknowns ?? []).filter((n) => PARAM_NAMES.includes(n)),
    targets: Object.fromEntries(Object.entries(f.targets ?? {}).filter(([k, x]) => k in FIT_TARGETS && Number.isFinite(x))),
  };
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

/** Reads the URL query into the state; unknown keys are ignored. */
export function fromQuery(state, search, presetIds) {
  const q = new URLSearchParams(search);
  const preset = q.get("preset");
  if (preset && presetIds.includes(preset)) state.preset = preset;
  const locus = q.get("locus");
  if (locus && LOCUS_PARAMS.includes(locus)) state.locus = locus;
  const nyq = q.get("nyquist");
  if (nyq && NYQUIST_VIEWS.includes(nyq)) state.nyquist = nyq;
  for (const k of ["map_x", "map_y"]) {
    const v = q.get(k);
    if (v && PARAM_NAMES.includes(v)) state[k] = v;
  }
  const color = q.get("map_color");
  if (color && MAP_COLORS.includes(color)) state.map_color = color;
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
  }
  state.overrides = {};
  for (const name of Object.keys(PARAMS)) {
    const raw = q.get(name);
    if (raw === null || raw.trim() === "") continue;
    const v = Number(raw);
    if (Number.isFinite(v)) state.overrides[name] = v;
  }
}

/**
 * The query string for the state: what differs from `base` (the page's defaults, or on a saved
 * link the saved record's view, with no preset: the record fixes it).
 */
export function toQuery(state, base = { preset: true, ...DEFAULT_VIEW, sim: {}, alt: null, fit: { unknowns: [], targets: {} } }) {
  const q = new URLSearchParams();
  if (base.preset) q.set("preset", state.preset);
  for (const name of Object.keys(PARAMS)) {
    if (name in state.overrides) q.set(name, String(state.overrides[name]));
  }
  for (const k of ["locus", "nyquist", "map_x", "map_y", "map_color"]) {
    if (state[k] !== base[k]) q.set(k, state[k]);
  }
  if (state.lin_y != null && state.lin_y !== base.lin_y) q.set("lin_y", String(state.lin_y));
  for (const [k, v] of Object.entries(state.sim)) {
    if (base.sim?.[k] !== v) q.set(`sim_${k}`, String(v));
  }
  if (JSON.stringify(state.alt) !== JSON.stringify(base.alt ?? null) && state.alt) {
    for (const k of Object.keys(ALT_FIELDS)) q.set(`alt_${k}`, String(state.alt[k] ?? 0));
  }
  const f = state.fit, bf = base.fit ?? { unknowns: [], targets: {} };
  if (f.unknowns.join(",") !== bf.unknowns.join(",")) q.set("fit", f.unknowns.join(","));
  for (const [k, v] of Object.entries(f.targets)) {
    if (bf.targets[k] !== v) q.set(`fit_${k}`, String(v));
  }
  return q.toString();
}

/** The request body for /api/analysis: every parameter, so a saved record's base travels too. */
export function requestBody(state) {
  return { preset: state.preset, params: currentParams(state), locus: { param: state.locus } };
}
