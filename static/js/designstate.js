// The Design panel's problem as the page keeps it (`state.design`): the variables with their
// bounds, the requirements' bands, and an objective or a Pareto front — the fields of the core's
// `DesignSpec`, by the same names, so a saved view, a link and a live state carry it as the API
// reads it. Which figures exist comes from the core's meta (`design_figures`).

import { META } from "./boot.js";
import { units } from "./units.js";

/** The figures a requirement or an objective names, by id: {id, label, unit, needs_load}. */
export const FIGURES = Object.fromEntries(META.design_figures.map((f) => [f.id, f]));
const LIMITS = META.limits;

/** A problem with nothing in it yet. */
export const emptyDesign = () => ({ variables: {}, requirements: {}, objective: null, pareto: null, seed: null, starts: null });

const finite = (x) => (Number.isFinite(x) ? x : undefined);
const ends = (o, a, b) => Object.fromEntries([[a, finite(o?.[a])], [b, finite(o?.[b])]].filter(([, x]) => x !== undefined));

/** An objective `{minimize|maximize: figure}` of a known figure, or null. */
function checkedAim(o) {
  if (!o || typeof o !== "object") return null;
  const [[way, fig] = []] = Object.entries(o);
  return ["minimize", "maximize"].includes(way) && fig in FIGURES ? { [way]: fig } : null;
}

const aimFigure = (o) => (o ? Object.values(o)[0] : null);

/**
 * A problem as a view, a link or a live state carries it, its unknown parts dropped: variables
 * `fieldOk` takes (a parameter or a field of the load), requirements of known figures with a
 * finite min or max, at most the core's number of variables, starts within its limits.
 */
export function checkedDesign(v, fieldOk) {
  const d = emptyDesign();
  if (!v || typeof v !== "object") return d;
  for (const [k, b] of Object.entries(v.variables ?? {})) {
    if (fieldOk(k) && Object.keys(d.variables).length < LIMITS.design_variables_max) d.variables[k] = ends(b, "from", "to");
  }
  for (const [k, b] of Object.entries(v.requirements ?? {})) {
    const band = ends(b, "min", "max");
    if (k in FIGURES && Object.keys(band).length) d.requirements[k] = band;
  }
  d.objective = checkedAim(v.objective);
  const p = v.pareto;
  if (p && typeof p === "object" && checkedAim(p.x) && checkedAim(p.y) && aimFigure(p.x) !== aimFigure(p.y)) {
    d.pareto = { x: checkedAim(p.x), y: checkedAim(p.y) };
    if (Number.isInteger(p.points) && p.points >= 3 && p.points <= LIMITS.design_front_points_max) d.pareto.points = p.points;
  }
  if (d.pareto) d.objective = null;
  if (Number.isInteger(v.seed) && v.seed >= 0) d.seed = v.seed;
  if (Number.isInteger(v.starts) && v.starts >= 1 && v.starts <= LIMITS.design_starts_max) d.starts = v.starts;
  return d;
}

/** Whether nothing of the problem is filled in. */
export const isEmptyDesign = (d) => JSON.stringify(d) === JSON.stringify(emptyDesign());

/** The problem as the API takes it (and a saved view keeps it): only what is set (a requirement
 * just added, with no end yet, is not one). */
export function designSpec(d) {
  return {
    variables: structuredClone(d.variables),
    requirements: Object.fromEntries(Object.entries(d.requirements).filter(([, b]) => b.min != null || b.max != null).map(([k, b]) => [k, { ...b }])),
    ...(d.objective ? { objective: { ...d.objective } } : {}),
    ...(d.pareto ? { pareto: structuredClone(d.pareto) } : {}),
    ...(d.seed != null ? { seed: d.seed } : {}),
    ...(d.starts != null ? { starts: d.starts } : {}),
  };
}

const aimText = (o) => `${"minimize" in o ? "min" : "max"}:${aimFigure(o)}`;
const aimOf = (s) => {
  const [way, fig] = s.split(":");
  return checkedAim({ [way === "min" ? "minimize" : way === "max" ? "maximize" : way]: fig });
};
const pairText = (name, o, a, b) => `${name}:${o[a] ?? ""}:${o[b] ?? ""}`;
const pairs = (s, a, b) => Object.fromEntries(s.split(",").filter(Boolean).map((item) => {
  // A field's name may hold a dot, never a colon: the last two parts are the ends.
  const parts = item.split(":");
  const [lo, hi] = parts.splice(-2).map((x) => (x.trim() === "" ? NaN : Number(x)));
  return [parts.join(":"), { [a]: lo, [b]: hi }];
}));

/** The problem's part of the address: `dv=k_d:2e4:6e4,m_d::` (blank: the shown range),
 * `dr=onset_t_h_k::330,frequency_hz:13:14`, `dobj=max:load_power_w`,
 * `dpar=min:onset_t_h_k,max:load_power_w[,points]`, `dseed=`, `dstarts=`. */
export function designQuery(d, q) {
  const v = Object.entries(d.variables);
  if (v.length) q.set("dv", v.map(([k, b]) => pairText(k, b, "from", "to")).join(","));
  const r = Object.entries(d.requirements);
  if (r.length) q.set("dr", r.map(([k, b]) => pairText(k, b, "min", "max")).join(","));
  if (d.objective) q.set("dobj", aimText(d.objective));
  if (d.pareto) q.set("dpar", [aimText(d.pareto.x), aimText(d.pareto.y), ...(d.pareto.points ? [d.pareto.points] : [])].join(","));
  if (d.seed != null) q.set("dseed", String(d.seed));
  if (d.starts != null) q.set("dstarts", String(d.starts));
}

/** The problem an address holds (see `designQuery`), checked as a view's is; null: none. */
export function designFromQuery(q, fieldOk) {
  if (!["dv", "dr", "dobj", "dpar", "dseed", "dstarts"].some((k) => q.has(k))) return null;
  const par = q.get("dpar")?.split(",") ?? [];
  const int = (k) => (q.get(k) !== null && q.get(k).trim() !== "" ? Number(q.get(k)) : undefined);
  return checkedDesign({
    variables: pairs(q.get("dv") ?? "", "from", "to"),
    requirements: pairs(q.get("dr") ?? "", "min", "max"),
    objective: q.get("dobj") ? aimOf(q.get("dobj")) : null,
    pareto: par.length >= 2 ? { x: aimOf(par[0]), y: aimOf(par[1]), ...(par[2] ? { points: Number(par[2]) } : {}) } : null,
    seed: int("dseed"),
    starts: int("dstarts"),
  }, fieldOk);
}

/** A requirement's band in words: "13–14 Hz", "≥ 0.5 1/s", "≤ 330 K" (a frequency in rad/s
 * where the page shows them so). */
export function bandText(fig, band, freqUnit = "hz") {
  const f = units(freqUnit), freq = fig === "frequency_hz";
  const unit = freq ? f.unit : FIGURES[fig]?.unit ?? "";
  const n = (v) => String(Number((freq ? f.fromHz(v) : v).toPrecision(4)));
  const u = unit ? ` ${unit}` : "";
  if (band.min != null && band.max != null) return `${n(band.min)}–${n(band.max)}${u}`;
  if (band.min != null) return `≥ ${n(band.min)}${u}`;
  return band.max != null ? `≤ ${n(band.max)}${u}` : "(no bound yet)";
}

/**
 * The requirement on `fig` as a band of a plot (plot/bands.js), where the plot's value is
 * `offset + scale · figure`, or null where there is none. Dragging an edge sets the
 * requirement's end through `setEnd(fig, "min" | "max", value)` (kept below the other end).
 */
export function requirementBand(design, fig, { axis, scale = 1, offset = 0, mirror = false, freqUnit }, setEnd) {
  const band = design.requirements[fig];
  // A requirement still without an end (just added) is no band yet.
  if (band?.min == null && band?.max == null) return null;
  const toPlot = (v) => (v == null ? null : offset + scale * v);
  const [lo, hi] = scale > 0 ? [band.min, band.max] : [band.max, band.min];
  return {
    axis,
    mirror,
    lo: toPlot(lo),
    hi: toPlot(hi),
    label: `${FIGURES[fig].label} ${bandText(fig, band, freqUnit)}`,
    set(end, v) {
      const which = (end === "lo") === scale > 0 ? "min" : "max";
      setEnd(fig, which, Number(((v - offset) / scale).toPrecision(3)));
    },
  };
}

/** The requirement's end set to `value`, the band kept in order (min ≤ max). */
export function withEnd(band, which, value) {
  const next = { ...band, [which]: value };
  if (next.min != null && next.max != null && next.min > next.max) next[which] = which === "min" ? next.max : next.min;
  return next;
}

/** What a band's drag calls (`requirementBand`'s `setEnd`): the requirement changed in `store`,
 * within one gesture until the drag ends (`store.settle()`). */
export const settingEnd = (store) => (fig, which, v) => store.change((s) => {
  s.design.requirements[fig] = withEnd(s.design.requirements[fig], which, v);
}, "design-band");

/**
 * The requirements on the figures `now` gives ({figure: value or null}), in words, each against
 * its value now, for the plots' text alternatives: " Required: Frequency 13–14 Hz (now 12.87 Hz,
 * outside it)." ("" without any).
 */
export function requirementsSaid(design, now, freqUnit = "hz") {
  const said = (fig) => fig in now && (design.requirements[fig]?.min != null || design.requirements[fig]?.max != null);
  const parts = Object.keys(FIGURES).filter(said).map((fig) => {
    const b = design.requirements[fig], v = now[fig];
    const inside = v != null && (b.min == null || v >= b.min) && (b.max == null || v <= b.max);
    const f = units(freqUnit), freq = fig === "frequency_hz";
    const value = v == null ? "none" : `${Number((freq ? f.fromHz(v) : v).toPrecision(4))} ${freq ? f.unit : FIGURES[fig].unit}`;
    return `${FIGURES[fig].label} ${bandText(fig, b, freqUnit)} (now ${value}, ${inside ? "inside it" : "outside it"})`;
  });
  return parts.length ? ` Required: ${parts.join("; ")}.` : "";
}
