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
  sim_fields: [{ name: "b_load", label: "Load damping b_load", unit: "N·s/m", display_unit: "N·s/m", display_scale: 1 }],
  alternator_fields: [
    { name: "motor_constant_n_per_a", label: "Motor constant K", unit: "N/A", display_unit: "N/A", display_scale: 1 },
    { name: "resistance_ohm", label: "Resistance R", unit: "Ω", display_unit: "Ω", display_scale: 1 },
    { name: "inductance_h", label: "Inductance L", unit: "H", display_unit: "mH", display_scale: 1000 },
  ],
  fit_targets: [{ name: "frequency_hz", label: "Frequency", unit: "Hz", display_unit: "Hz", display_scale: 1 }],
  map_colors: [{ id: "growth" }, { id: "frequency" }],
  nyquist_views: [{ id: "near" }, { id: "full" }],
  freq_units: [{ id: "hz" }, { id: "rad_s" }],
  sensitivity_figures: [{ id: "onset_t_h_k" }, { id: "growth" }],
  monte_carlo_tolerances: { t_h: 0.02, b_p: 0.1 },
  default_view: { freq_unit: "hz", locus: "t_h", nyquist: "near", map_x: "t_h", map_y: "b_p", map_color: "growth", sensitivity: "onset_t_h_k" },
  limits: { monte_carlo_samples_max: 20000, monte_carlo_samples_default: 10000, tolerance_below: 1, harmonics_default: 32 },
};
export const PRESETS = [
  { id: "one", params: { t_h: 600, b_p: 0.1, a: 0.002 } },
  { id: "two", params: { t_h: 500, b_p: 1, a: 0.003 } },
];

globalThis.document = {
  getElementById: (id) => (id === "boot" ? { dataset: { meta: JSON.stringify(META), presets: JSON.stringify(PRESETS) } } : null),
};
