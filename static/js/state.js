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
export function toQuery(state, base = { preset: true, locus: "t_h", nyquist: "near" }) {
  const q = new URLSearchParams();
  if (base.preset) q.set("preset", state.preset);
  for (const name of Object.keys(PARAMS)) {
    if (name in state.overrides) q.set(name, String(state.overrides[name]));
  }
  if (state.locus !== base.locus) q.set("locus", state.locus);
  if (state.nyquist !== base.nyquist) q.set("nyquist", state.nyquist);
  return q.toString();
}

/** The request body for /api/analysis: every parameter, so a saved record's base travels too. */
export function requestBody(state) {
  return { preset: state.preset, params: currentParams(state), locus: { param: state.locus } };
}
