// What the server wrote into the page for it (#boot): the core's description of the model — every
// parameter's symbol, label and units, the choices of each view, the simulation's fields, the
// fit's targets, the limits — the presets, and where the core's WebAssembly modules are. The page
// keeps no copy of the model's knowledge: it reads it from here.

const el = document.getElementById("boot");

/** `GET /api/meta`, as the core says it. */
export const META = JSON.parse(el.dataset.meta);
/** `GET /api/presets`. */
export const PRESETS = JSON.parse(el.dataset.presets);
/** The core's modules, `{name: {url, ops}}` (`api::MODULES`), or null when the server was built
 * without them. */
export const CORE_MODULES = el.dataset.core ? JSON.parse(el.dataset.core) : null;

/** Each parameter's description by name. */
export const PARAMS = Object.fromEntries(META.params.map((p) => [p.name, p]));
export const PARAM_NAMES = META.params.map((p) => p.name);
/** The parameters with a slider of their own. */
export const MAIN_PARAMS = META.main_params;

/** A parameter's SI unit. */
export const unitOf = (name) => PARAMS[name]?.unit ?? "";
/** A field list of the meta ({name, label, unit, display_unit, display_scale}) by name. */
export const byName = (list) => Object.fromEntries(list.map((f) => [f.name, f]));
