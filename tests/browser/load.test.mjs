// The load is part of the loop (issue 21), in a real Chromium against a real server, computed in
// the page and on the server: an engineer picks an alternator, sees the loaded machine's root
// locus over the load resistance, presses "Use the matched load", sets a stroke and watches the
// controller hold it through a T_h step; the load travels in the address, a saved link and an old
// link's sim_b_load.
import assert from "node:assert/strict";
import { mkdirSync } from "node:fs";
import { test } from "node:test";
import { MODES, redraws, sims as waitSims, suite } from "./harness.mjs";

const SHOTS = "target/browser";
mkdirSync(SHOTS, { recursive: true });

const app = suite();
const text = (page, sel) => page.locator(sel).innerText();
const query = (page) => new URL(page.url()).searchParams;

/** The simulations drawn, waited for up to a minute: a loaded run is the slowest. */
const sims = (page, n = 1) => waitSims(page, n, 60000);

for (const mode of MODES) {
  test(`[${mode}] an alternator: the locus over R_l, the matched load, the stroke held through a T_h step`, async () => {
    const { page, errors } = await app.open("/", { width: 1440, height: 900 }, mode);
    let n = await redraws(page);
    await page.selectOption("#load-kind", "alternator");
    await redraws(page, n + 1);
    // Every view is of the loaded machine, and says so.
    assert.match(await text(page, "#status .why"), /T_h = 600 K is above the onset 386\.8 K.*with a linear alternator \(K = 2 N\/A, R_c = 0\.5 Ω, L = 10 mH, R_l = 4 Ω\)/);
    assert.match(await text(page, "#r-onset"), /^386\.8 K/);
    for (const tag of await page.locator("[data-load-tag]").allInnerTexts()) assert.equal(tag, "with linear alternator, R_l = 4 Ω");
    assert.equal(query(page).get("load_kind"), "alternator");
    // The root locus over the load resistance.
    n = await redraws(page);
    await page.selectOption("#locus-param", "load.load_resistance_ohm");
    await redraws(page, n + 1);
    assert.match(await text(page, "#locus-summary"), /^Root locus over R_l = 0\.01 Ω to R_l = 100 Ω/);
    assert.equal(query(page).get("locus"), "load.load_resistance_ohm");
    // The matched load: the loaded machine's own answer at the stroke, then used.
    assert.match(await text(page, "#load-power"), /Matched: R_l = 0\.93\d+ Ω takes 0\.3\d+ W/);
    n = await redraws(page);
    await page.click("#use-matched");
    await redraws(page, n + 1);
    assert.equal(await page.inputValue("#load-load_resistance_ohm"), "0.933659");
    assert.equal(await text(page, "#use-matched"), "The matched load is in use");
    await page.locator("#panel-machine-load").screenshot({ path: `${SHOTS}/${mode}-load-box.png` });
    // A stroke held by the motor constant through a step to 700 K (the load resistance cannot
    // hold it with K = 2: the page says why).
    await page.fill("#load-load_resistance_ohm", "4");
    await page.press("#load-load_resistance_ohm", "Enter");
    await page.locator("#panel-sim").scrollIntoViewIfNeeded();
    await page.locator("#ctl-box summary").click();
    const before = await sims(page);
    await page.check("#ctl-on");
    await page.waitForSelector("#sim-error:not([hidden])");
    assert.match(await text(page, "#ctl-acts_on-error"), /runs for every load_resistance_ohm/);
    await page.selectOption("#ctl-acts_on", "load.motor_constant_n_per_a");
    await page.fill("#ctl-y_amplitude_m", "3");
    await page.press("#ctl-y_amplitude_m", "Enter");
    await page.check("#step-on");
    assert.equal(await page.inputValue("#step-at_s"), "8");
    assert.equal(await page.inputValue("#step-t_h"), "700");
    await page.waitForFunction(() => /^held/.test(document.getElementById("s-ctl").textContent), null, { timeout: 60000 });
    assert.ok(await sims(page) > before);
    const held = await text(page, "#s-ctl");
    const err = Number(/\((-?[\d.]+) %, varying/.exec(held)[1]);
    assert.ok(Math.abs(err) <= 2, held);
    assert.match(held, /settled [\d.]+ s after the step; K = /);
    assert.match(await text(page, "#ctl-note"), /where the linear machine neither grows nor decays; gains proposed/);
    assert.equal(await page.locator("#actuator-box").isHidden(), false);
    assert.equal(await page.locator("#plot-actuator").getAttribute("data-ready"), "true");
    assert.match(await text(page, "#hb-note"), /free cycle, not compared/);
    const q = query(page);
    assert.equal(q.get("ctl_y"), "0.003");
    assert.equal(q.get("ctl_on"), "load.motor_constant_n_per_a");
    assert.equal(q.get("th_steps"), "8:700");
    await page.locator("#panel-sim").screenshot({ path: `${SHOTS}/${mode}-stroke-held.png` });
    assert.deepEqual(errors.filter((e) => !/status of 422/.test(e)), []);
    await page.close();
  });

  test(`[${mode}] the load travels in a saved link, and an old link's damper opens as the load`, async () => {
    // A link made before the load was shared: sim_b_load is a damper.
    const { page, errors } = await app.open("/?sim_b_load=2&locus=b_p", { width: 1440, height: 900 }, mode);
    assert.equal(await page.inputValue("#load-kind"), "damper");
    assert.equal(await page.inputValue("#load-b_load"), "2");
    assert.match(await text(page, "#status .why"), /with a damper \(b_load = 2 N·s\/m\)/);
    // The onset with a 2 N·s/m damper is the bare engine's with b_p + 2 (the damper is b_p).
    const onset = await text(page, "#r-onset");
    await page.close();
    const bare = await app.open("/?b_p=2.1", { width: 1440, height: 900 }, mode);
    assert.equal(await text(bare.page, "#r-onset"), onset);
    await bare.page.close();
    const { page: p1, errors: e1 } = await app.open("/?load_kind=spring_mass_damper&load_mass_kg=0.5&load_stiffness_n_per_m=2000&load_damping_n_s_per_m=5&locus=load.damping_n_s_per_m", { width: 1440, height: 900 }, mode);
    await p1.click("#save");
    await p1.fill("#save-name", "coupled load");
    await p1.click("#save-submit");
    await p1.waitForSelector("#save-done:not([hidden]), #save-error:not([hidden])");
    assert.equal(await p1.locator("#save-error").isHidden(), true, await text(p1, "#save-error"));
    const link = await p1.inputValue("#share-url");
    await p1.close();
    const { page: p2, errors: e2 } = await app.open(link, { width: 1440, height: 900 }, mode);
    assert.equal(await p2.inputValue("#load-kind"), "spring_mass_damper");
    assert.equal(await p2.inputValue("#load-stiffness_n_per_m"), "2");
    assert.equal(await p2.inputValue("#locus-param"), "load.damping_n_s_per_m");
    const rest = query(p2);
    rest.delete("compute");
    assert.equal(rest.toString(), "", "nothing differs from the record");
    // A bad value is refused where it was typed, the figures marked not current.
    await p2.fill("#load-mass_kg", "-1");
    await p2.press("#load-mass_kg", "Enter");
    await p2.waitForSelector("#load-mass_kg[aria-invalid=true]");
    assert.match(await text(p2, "#load-mass_kg-error"), /must be positive/);
    assert.equal(await p2.locator("#stale").isHidden(), false);
    assert.deepEqual([...errors, ...e1, ...e2].filter((e) => !/status of 422/.test(e)), []);
    await p2.close();
  });
}
