import assert from "node:assert/strict";
import { test } from "node:test";
import "./boot.mjs";

const { num, paramText, shown, toSi, toStep, units } = await import("../../static/js/units.js");

test("a frequency is written in the unit chosen, from rad/s or from Hz", () => {
  const hz = units("hz"), rad = units("rad_s");
  assert.equal(hz.freqText(2 * Math.PI * 12.87), "12.87 Hz");
  assert.equal(rad.hzText(1, 3), "6.283 rad/s");
  assert.equal(rad.fromHz(1), 2 * Math.PI);
  assert.equal(hz.symbol, "f");
  assert.equal(rad.symbol, "ω");
});

test("a parameter is shown in the unit the core's meta gives it, and read back in SI", () => {
  assert.equal(shown("a", 0.002), 20);
  assert.equal(toSi("a", 20), 0.002);
  assert.equal(paramText("a", 0.002), "A = 20 cm²");
  assert.equal(paramText("t_h", 600.123456), "T_h = 600.1 K");
  assert.equal(num(0.000123456, 3), "0.000123");
});

test("a value picked on a plot is rounded to the control's step", () => {
  assert.equal(toStep("t_h", 603.7, { t_h: { step: 5 } }), 605);
  assert.equal(toStep("b_p", 0.123456789, null), 0.123457, "no step: six figures");
});

test("a CSV's frequency column follows the page's unit, and A's rows join B's under a first column", async () => {
  const { freqColumn, units, withPinned } = await import("../../static/js/units.js");
  const hz = freqColumn(units("hz")), rad = freqColumn(units("rad_s"), "im");
  assert.equal(hz.head, "f_hz");
  assert.ok(Math.abs(hz.of(2 * Math.PI * 13) - 13) < 1e-12);
  assert.equal(rad.head, "im_rad_s");
  assert.equal(rad.of(81.7), 81.7);
  assert.deepEqual(withPinned(["x", "y"], [[1, 2]], null), [["x", "y"], [1, 2]]);
  assert.deepEqual(withPinned(["x", "y"], [[1, 2]], [[3, 4, 5]]), [["config", "x", "y", ""], ["B", 1, 2, ""], ["A", 3, 4, 5]]);
});

test("a range in the unit shown, a load field described as a parameter, a figure in the page's unit", async () => {
  const { described, figureFromShown, figureShown, shownRange, shownUnit, units } = await import("../../static/js/units.js");
  // 0.0001 m² × 1e4 is 0.9999999999999999 in floating point: twelve figures make it 1.
  assert.deepEqual(shownRange({ a: { from: 0.0001, to: 0.003, step: 0.00001 } }, "a"), { from: 1, to: 30, step: 0.1 });
  assert.deepEqual(shownRange({ t_h: { from: 300, to: 1000, step: 1 } }, "t_h"), { from: 300, to: 1000, step: 1 });
  assert.equal(shownRange({ t_h: { from: 300, to: 1000, step: 1 } }, "a"), null);
  assert.equal(shownRange(null, "a"), null);
  assert.deepEqual(described("load.inductance_h"), { symbol: "L", label: "Coil inductance L", unit: "H", display_unit: "mH", display_scale: 1000 });
  assert.equal(described("load.zz"), undefined);
  assert.equal(shownUnit("load.inductance_h"), "mH");
  assert.equal(shownUnit("zz"), "", "a name the page does not know has no unit");
  const hz = units("hz"), rad = units("rad_s");
  assert.equal(figureShown("frequency_hz", 2, rad), 4 * Math.PI);
  assert.equal(figureShown("frequency_hz", 2, hz), 2);
  assert.equal(figureShown("onset_t_h_k", 2, rad), 2, "only a frequency changes unit");
  assert.equal(figureFromShown("frequency_hz", 4 * Math.PI, rad), 2);
  assert.equal(figureFromShown("onset_t_h_k", 4, rad), 4);
  assert.equal(rad.toHz(2 * Math.PI), 1);
  assert.equal(hz.toHz(3), 3);
  assert.equal(hz.fromHz(3), 3);
  assert.equal(rad.freq(5), 5);
  assert.equal(hz.hzText(1.234), "1.23 Hz");
  assert.equal(rad.freqText(1.234, 1), "1.2 rad/s");
  assert.deepEqual([hz.hz, hz.unit, rad.hz, rad.unit], [true, "Hz", false, "rad/s"]);
  assert.equal(paramTextOf("zz", 1.5), "zz = 1.5", "an unknown name: itself, no unit");
});

const { paramText: paramTextOf } = await import("../../static/js/units.js");

test("no step, a zero step or a negative one: six figures", () => {
  assert.equal(toStep("t_h", 603.7, { t_h: { step: 0 } }), 603.7);
  assert.equal(toStep("t_h", 603.7654321, { t_h: { step: -5 } }), 603.765);
  assert.equal(toStep("a", 0.0012345, { a: { step: 0.0001 } }), 0.0012);
  assert.equal(num("12.3456"), "12.35");
});

test("a name the page does not know is shown as it is, and a range without it gives no step", () => {
  assert.equal(toSi("zz", 5), 5);
  assert.equal(shown("zz", 5), 5);
  assert.equal(toStep("b_p", 0.1234567, { t_h: { step: 5 } }), 0.123457);
});
