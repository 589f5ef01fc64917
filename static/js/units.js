// How the page writes quantities: every frequency in the one unit chosen (Hz or rad/s, kept in
// the URL and saved views), every parameter in the unit the core's meta gives it for the page
// (cm², g, kPa…), and values picked on a plot rounded to the control's step.

import { META, PARAMS } from "./boot.js";

/** Each load field as `load.<name>`, described as a parameter is (symbol, unit shown, scale). */
const LOAD_FIELDS = Object.fromEntries(META.load_kinds.flatMap((k) => k.fields.map((f) => [`load.${f.name}`, {
  symbol: f.symbol, label: f.label, unit: f.unit, display_unit: f.shown_unit, display_scale: f.shown_factor,
}])));
/** A parameter's description, or a load field's (`load.<name>`). */
export const described = (name) => PARAMS[name] ?? LOAD_FIELDS[name];

const TAU = 2 * Math.PI;

/** The formatters for a frequency unit ("hz" or "rad_s"). */
export function units(freqUnit) {
  const hz = freqUnit !== "rad_s";
  const unit = hz ? "Hz" : "rad/s";
  /** A frequency given in rad/s, in the chosen unit. */
  const freq = (w) => (hz ? w / TAU : w);
  return {
    hz,
    unit,
    freq,
    /** A frequency given in Hz, in the chosen unit. */
    fromHz: (f) => (hz ? f : f * TAU),
    /** A frequency in the chosen unit, back in Hz. */
    toHz: (v) => (hz ? v : v / TAU),
    /** "12.87 Hz" or "80.86 rad/s", from rad/s. */
    freqText: (w, digits = 2) => `${freq(w).toFixed(digits)} ${unit}`,
    /** The same from Hz. */
    hzText: (f, digits = 2) => `${(hz ? f : f * TAU).toFixed(digits)} ${unit}`,
    /** The symbol of the frequency axis: ω in rad/s, f in Hz. */
    symbol: hz ? "f" : "ω",
  };
}

/** A frequency column of a CSV in the page's unit `f` (units()): its heading and its values from
 * rad/s. */
export const freqColumn = (f, name = "f") => ({ head: f.hz ? `${name}_hz` : `${name}_rad_s`, of: f.freq });

/** One table of a CSV from B's rows (the configuration now) and A's (the pinned one, or null): as
 * it is without A; with A, a first column saying whose each row is (A's rows padded to B's width). */
export function withPinned(head, b, a) {
  if (!a) return [head, ...b];
  const width = Math.max(head.length, ...a.map((r) => r.length));
  const pad = (r) => [...r, ...Array(Math.max(0, width - r.length)).fill("")];
  return [["config", ...pad(head)], ...b.map((r) => ["B", ...pad(r)]), ...a.map((r) => ["A", ...pad(r)])];
}

/** A figure or target named `name` as a form shows it: a frequency (`frequency_hz`) in the
 * page's unit `f` (units()), anything else as it is; and back. */
export const figureShown = (name, v, f) => (name === "frequency_hz" ? f.fromHz(v) : v);
export const figureFromShown = (name, v, f) => (name === "frequency_hz" ? f.toHz(v) : v);

/** A parameter's SI value in the unit the page shows it in. */
export const shown = (name, si) => si * (described(name)?.display_scale ?? 1);
/** The unit a parameter is shown in. */
export const shownUnit = (name) => described(name)?.display_unit ?? "";
/** A parameter's range as the core gives it (`analysis.ranges[name]`: {from, to, step}, SI) in
 * the unit the page shows it in, or null. */
export function shownRange(ranges, name) {
  const r = ranges?.[name];
  if (!r) return null;
  const [from, to, step] = [r.from, r.to, r.step].map((v) => Number(shown(name, v).toPrecision(12)));
  return { from, to, step };
}

/** A shown value back in SI. */
export const toSi = (name, v) => v / (described(name)?.display_scale ?? 1);

/** A number as short as it can be written to `digits` significant figures. */
export const num = (v, digits = 4) => String(Number(Number(v).toPrecision(digits)));

/** "T_h = 600 K", "m_d = 75 g": a parameter's symbol, shown value and unit. */
export function paramText(name, si, digits = 4) {
  const p = described(name);
  const unit = shownUnit(name);
  return `${p?.symbol ?? name} = ${num(shown(name, si), digits)}${unit ? ` ${unit}` : ""}`;
}

/**
 * A value picked on a plot, rounded to the control's step: the step of the parameter's shown
 * range (a slider's step where it has one), in SI.
 */
export function toStep(name, si, ranges) {
  const step = ranges?.[name]?.step;
  if (!(step > 0)) return Number(si.toPrecision(6));
  return Number((Math.round(si / step) * step).toPrecision(12));
}
