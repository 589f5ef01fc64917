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
