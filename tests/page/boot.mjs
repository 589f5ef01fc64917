// A stand-in for what the server writes into the page (#boot), for the page's modules under
// node:test: a small model of its own (three parameters, two presets), not the core's — these
// tests check the page's logic (the query string, units), not the model's data.
export const META = {
  version: "test",
  params: [
    { name: "t_h", symbol: "T_h", label: "Hot-side temperature T_h", unit: "K", display_unit: "K", display_scale: 1 },
    { name: "b_p", symbol: "b_p", label: "Piston damping b_p", unit: "N·s/m", display_unit: "N·s/m", display_scale: 1 },
    { name: "a", symbol: "A", label: "Displacer area A", unit: "m²", display_unit: "cm²", display_scale: 1e4 },
  ],
  main_params: ["t_h", "b_p"],
  sim_fields: [{ name: "duration_s", label: "Engine time", unit: "s", display_unit: "s", display_scale: 1 }],
  load_kinds: [
    { kind: "none", label: "No load", fields: [], main_field: null },
    { kind: "damper", label: "Damper", main_field: "b_load", fields: [
      { name: "b_load", symbol: "b_load", label: "Load damping", unit: "N·s/m", shown_unit: "N·s/m", shown_factor: 1, from: 0, to: 50, zero_allowed: true, optional: false, initial: 2 },
    ] },
    { kind: "alternator", label: "Alternator", main_field: "load_resistance_ohm", fields: [
      { name: "motor_constant_n_per_a", symbol: "K", label: "Motor constant K", unit: "N/A", shown_unit: "N/A", shown_factor: 1, from: 0.1, to: 20, zero_allowed: false, optional: false, initial: 2 },
      { name: "load_resistance_ohm", symbol: "R_l", label: "Load resistance R_l", unit: "Ω", shown_unit: "Ω", shown_factor: 1, from: 0.01, to: 100, zero_allowed: true, optional: false, initial: 4 },
      { name: "inductance_h", symbol: "L", label: "Coil inductance L", unit: "H", shown_unit: "mH", shown_factor: 1000, from: 0, to: 0.1, zero_allowed: true, optional: false, initial: 0.01 },
      { name: "coil_resistance_ohm", symbol: "R_c", label: "Coil resistance R_c", unit: "Ω", shown_unit: "Ω", shown_factor: 1, from: 0, to: 10, zero_allowed: true, optional: false, initial: 0.5 },
      { name: "capacitance_f", symbol: "C", label: "Tuning capacitor C", unit: "F", shown_unit: "mF", shown_factor: 1000, from: 1e-4, to: 1, zero_allowed: false, optional: true, initial: null },
    ] },
  ],
  fit_targets: [{ name: "frequency_hz", label: "Frequency", unit: "Hz", display_unit: "Hz", display_scale: 1 }],
  map_colors: [{ id: "growth" }, { id: "frequency" }],
  nyquist_views: [{ id: "near" }, { id: "full" }],
  freq_units: [{ id: "hz" }, { id: "rad_s" }],
  sensitivity_figures: [{ id: "onset_t_h_k" }, { id: "growth" }],
  monte_carlo_tolerances: { t_h: 0.02, b_p: 0.1 },
  default_view: { freq_unit: "hz", locus: "t_h", nyquist: "near", map_x: "t_h", map_y: "b_p", map_color: "growth", sensitivity: "onset_t_h_k" },
  design_figures: [
    { id: "onset_t_h_k", label: "Onset T_h", unit: "K", needs_load: false },
    { id: "frequency_hz", label: "Frequency", unit: "Hz", needs_load: false },
    { id: "growth_rate_per_s", label: "Growth rate", unit: "1/s", needs_load: false },
    { id: "gain_margin_db", label: "Gain margin", unit: "dB", needs_load: false },
    { id: "phase_margin_deg", label: "Phase margin", unit: "°", needs_load: false },
    { id: "load_power_w", label: "Load power", unit: "W", needs_load: true },
  ],
  limits: {
    monte_carlo_samples_max: 20000, monte_carlo_samples_default: 10000, tolerance_below: 1, harmonics_default: 32,
    design_variables_max: 2, design_starts_max: 64, design_starts_default: 16, design_front_points_max: 50, design_front_points_default: 20,
  },
};
export const PRESETS = [
  { id: "one", params: { t_h: 600, b_p: 0.1, a: 0.002 } },
  { id: "two", params: { t_h: 500, b_p: 1, a: 0.003 } },
];

globalThis.document = {
  getElementById: (id) => (id === "boot" ? { dataset: { meta: JSON.stringify(META), presets: JSON.stringify(PRESETS) } } : null),
};
