// Design to requirements (issue 23), in a real Chromium against a real server: the engineer's
// problem — start below 330 K, run at 13–14 Hz, at least 50 mW at 4 mm, over k_d, m_d and A —
// answered as infeasible with what falls short and by how much, then relaxed and answered with
// designs that open and pin; the search's progress and its cancel; a Pareto front whose points
// open their design; requirement bands dragged on the root locus; "Start it here"; the problem
// in the address and in a saved link.
import assert from "node:assert/strict";
import { mkdirSync } from "node:fs";
import { test } from "node:test";
import { MODES, redraws, suite } from "./harness.mjs";

const SHOTS = "target/browser";
mkdirSync(SHOTS, { recursive: true });

const app = suite();
const text = (page, sel) => page.locator(sel).innerText();
const query = (page) => new URL(page.url()).searchParams;
const ALTERNATOR = "load_kind=alternator&load_motor_constant_n_per_a=2&load_coil_resistance_ohm=0.5&load_inductance_h=0.01&load_load_resistance_ohm=4";
const PROBLEM = `/?${ALTERNATOR}&lin_y=0.004&dv=k_d::,m_d::,a::&dr=onset_t_h_k::330,frequency_hz:13:14,load_power_w:0.05:`;

/** Presses a button of the Design panel and waits for its search to end. */
async function search(page, button, status) {
  await page.locator(button).scrollIntoViewIfNeeded();
  await page.click(button);
  await page.waitForFunction((id) => /^(Searched|Cancelled|The search)/.test(document.getElementById(id).textContent), status, { timeout: 120000 });
  return text(page, `#${status}`);
}

/** A number read from a readout's text. */
const readout = async (page, sel) => Number(/-?[\d.]+/.exec(await text(page, sel))[0]);

for (const mode of MODES) {
  test(`[${mode}] the engineer's problem: what cannot be met and by how much, then designs that open and pin`, async () => {
    const { page, errors } = await app.open(PROBLEM, { width: 1440, height: 900 }, mode);
    // The problem from the address, in the form.
    assert.deepEqual(await page.locator("#design-vars .name").allInnerTexts(), ["A", "k_d", "m_d"]);
    assert.deepEqual(await page.locator("#design-reqs .name").allInnerTexts(), ["Onset T_h", "Frequency", "Load power"]);
    assert.equal(await page.inputValue("#design-r-onset_t_h_k-max"), "330");
    // The variables' blank bounds show the ranges searched.
    assert.equal(await page.getAttribute("#design-v-m_d-from", "placeholder"), "25");
    assert.match(await search(page, "#design-run", "design-status"), /^Searched in [\d.]+ s\.$/);
    assert.equal(await page.locator("#design-progress").isHidden(), true);
    // Each requirement the nearest miss falls short of, with how far, in the page's words.
    const miss = await text(page, "#design-message");
    // Which pairs cannot be met together, found by searching each alone and in pairs.
    assert.match(miss, /^No design within the bounds meets every requirement\. Each met alone, but not together: Onset T_h ≤ 330 K with Frequency 13–14 Hz; Frequency 13–14 Hz with Load power ≥ 0\.05 W\. /);
    assert.match(miss, /The nearest miss: (.+ reaches [\d.]+ (K|Hz|W), [\d.e-]+ (K|Hz|W) (above|below) (≤ 330 K|13–14 Hz|≥ 0\.05 W)(; )?)+\. Searched A 3\.333–30 cm², k_d 0–1856 N\/m, m_d 25–225 g from 16 starts \(seed 1\), \d+ machines evaluated\.$/);
    const first0 = page.locator("#design-rows tr").first();
    const missed = await first0.locator("td.miss").count();
    assert.ok(missed >= 1 && missed === (miss.match(/ (above|below) /g) ?? []).length, miss);
    assert.equal(await page.locator("#design-rows tr[data-feasible=true]").count(), 0);
    await page.locator("#panel-design").screenshot({ path: `${SHOTS}/${mode}-design-infeasible.png` });

    // Relaxed to 350 K and 13–15 Hz: designs that meet it, each opened as the engine the
    // readouts then show.
    await page.fill("#design-r-onset_t_h_k-max", "350");
    await page.press("#design-r-onset_t_h_k-max", "Enter");
    await page.fill("#design-r-frequency_hz-max", "15");
    await page.press("#design-r-frequency_hz-max", "Enter");
    await page.waitForFunction(() => new URL(location.href).searchParams.get("dr") === "onset_t_h_k::350,frequency_hz:13:15,load_power_w:0.05:");
    await search(page, "#design-run", "design-status");
    assert.match(await text(page, "#design-message"), /^(1 design meets every requirement|\d+ distinct designs meet every requirement, the best first)/);
    const first = page.locator("#design-rows tr").first();
    assert.equal(await first.getAttribute("data-feasible"), "true");
    // Each variable with its change from the design searched from.
    assert.match(await first.locator("td").nth(1).innerText(), /^[\d.]+ cm² [+−][\d.]+ %$/);
    const n = await redraws(page);
    await first.getByRole("button", { name: "Open design 1" }).click();
    await redraws(page, n + 1);
    // The page's own full analysis of the design opened: every requirement holds.
    const onset = await readout(page, "#r-onset");
    const freq = await readout(page, "#r-frequency");
    assert.ok(onset <= 350, `onset ${onset}`);
    assert.ok(freq >= 13 && freq <= 15, `frequency ${freq}`);
    for (const k of ["k_d", "m_d", "a"]) assert.ok(query(page).has(k), `${k} is in the address`);
    // The design opened is marked in the list; what was found is still of this problem.
    assert.equal(await first.getAttribute("data-open"), "true");
    assert.equal(await page.locator("#design-stale").isHidden(), true);
    // Another change of the engine: what was found is of another engine now, said and dimmed.
    await page.fill("#n-t_h", "700");
    await page.press("#n-t_h", "Enter");
    await page.locator("#design-stale").waitFor();
    assert.match(await text(page, "#design-stale"), /it has changed since/);
    assert.equal(await first.getAttribute("data-open"), "false");
    // Undone twice: the design searched from.
    await page.click("#undo");
    await page.locator("#design-stale").waitFor({ state: "hidden" });
    await page.click("#undo");
    await page.waitForFunction(() => !new URL(location.href).searchParams.has("k_d"));
    assert.equal(await page.locator("#design-stale").isHidden(), true);
    // Pinned as A: the comparison beside the engine now.
    await first.getByRole("button", { name: "Pin design 1 as A" }).click();
    await page.waitForSelector("#compare:not([hidden])");
    assert.equal(query(page).get("pin"), "b10b");
    // A is the design as listed, with its load: its onset is the table's.
    assert.equal(query(page).get("pin_load_kind"), "alternator");
    const listedOnset = Number(/^[\d.]+/.exec(await first.locator("td").nth(4).innerText())[0]);
    const onsetRow = page.locator("#compare-rows tr", { hasText: "Onset T_h" });
    const pinnedOnset = Number(/^[\d.]+/.exec(await onsetRow.locator("td").first().innerText())[0]);
    assert.ok(Math.abs(pinnedOnset - listedOnset) < 0.1, `A's onset ${pinnedOnset} K, the table's ${listedOnset} K`);
    assert.deepEqual(errors, []);
    await page.close();
  });
}

test("the search shows its progress, and a cancel stops it at once and leaves the worker ready", async () => {
  const { page, errors } = await app.open(`/?${ALTERNATOR}&dv=k_d::,m_d::,a::,p0::&dr=frequency_hz:13:14&dpar=min:onset_t_h_k,max:load_power_w,50&dstarts=64`);
  assert.equal(await page.inputValue("#design-aim"), "pareto");
  await page.locator("#panel-design").scrollIntoViewIfNeeded();
  await page.click("#design-run");
  // The worker's reports move the bar (the front's runs counted ahead: 64 + 128 + 48 × 2).
  await page.waitForFunction(() => Number(document.getElementById("design-progress").value) > 0, null, { timeout: 60000 });
  assert.equal(await page.getAttribute("#design-progress", "max"), String(64 + 2 * 64 + 48 * 2));
  assert.match(await text(page, "#design-status"), /^Searching: \d+ of 288 solver runs$/);
  assert.equal(await page.getAttribute("#design-run", "aria-disabled"), "true");
  assert.equal(await page.getAttribute("#start-here-run", "aria-disabled"), "true");
  await page.click("#design-cancel");
  assert.equal(await text(page, "#design-status"), "Cancelled: nothing changed.");
  assert.equal(await page.locator("#design-result").isHidden(), true);
  assert.equal(await page.getAttribute("#design-run", "aria-disabled"), null);
  // The focus Cancel had goes back to the button that started the search.
  assert.equal(await page.evaluate(() => document.activeElement.id), "design-run");
  // A fresh worker answers the next search.
  await page.selectOption("#design-aim", "nearest");
  await page.fill("#design-starts", "4");
  await page.press("#design-starts", "Enter");
  assert.match(await search(page, "#design-run", "design-status"), /^Searched/);
  assert.equal(await page.locator("#design-result").isHidden(), false);
  assert.deepEqual(errors, []);
  await page.close();
});

test("a Pareto front of onset against load power whose points open their design", async () => {
  const { page, errors } = await app.open(`/?${ALTERNATOR}&dv=k_d::,load.load_resistance_ohm::&dr=frequency_hz:12:15&dpar=min:onset_t_h_k,max:load_power_w,6&dstarts=6`);
  await search(page, "#design-run", "design-status");
  await page.waitForSelector("#design-front-box:not([hidden])");
  const at = JSON.parse(await page.getAttribute("#plot-front", "data-at"));
  assert.ok(at.length >= 3, `${at.length} designs on the front`);
  assert.match(await text(page, "#front-summary"), /^Pareto front of \d+ designs: Onset T_h from [\d.]+ to [\d.]+ K, Load power from/);
  // The table lists the front's designs and names the two objectives beside the requirement.
  assert.match(await text(page, "#design-message"), new RegExp(`^${at.length} designs on the front between the least Onset T_h and the most Load power, each meeting every requirement`));
  assert.equal(await page.locator("#design-rows tr").count(), at.length);
  const head = await page.locator("#design-head th").allInnerTexts();
  assert.ok(head.includes("Onset T_h [K]") && head.includes("Load power [W]"), head.join(" | "));
  const box = await page.locator("#plot-front .u-over").boundingBox();
  const [x, y] = at.at(-1);
  const n = await redraws(page);
  await page.mouse.click(box.x + x, box.y + y);
  await redraws(page, n + 1);
  assert.ok(query(page).has("k_d") || query(page).get("load_load_resistance_ohm") !== "4");
  // The point clicked is the last row's design, now open.
  assert.equal(await page.locator("#design-rows tr").last().getAttribute("data-open"), "true");
  assert.equal(await page.locator("#design-stale").isHidden(), true);
  await page.locator("#panel-design").screenshot({ path: `${SHOTS}/design-front.png` });
  assert.deepEqual(errors, []);
  await page.close();
});

test("requirement bands on the root locus: drawn, named in the key, dragged", async () => {
  const { page, errors } = await app.open("/?dr=frequency_hz:13:14,growth_rate_per_s:0.5:&locus=t_h");
  assert.match(await text(page, "#locus-legend"), /shaded: where the design's requirements want the dominant poles/);
  // Said to a reader who cannot see the plot, against the engine now (b10b: 12.87 Hz, 5.48 1/s).
  assert.match(await text(page, "#locus-summary"), / Required: Frequency 13–14 Hz \(now 12\.87 Hz, outside it\); Growth rate ≥ 0\.5 1\/s \(now 5\.48\d? 1\/s, inside it\)\.$/);
  // The frequency band's upper edge, at 14 Hz on the view shown (data-range: x0,x1,y0,y1).
  const [, , y0, y1] = (await page.getAttribute("#plot-locus", "data-range")).split(",").map(Number);
  const over = await page.locator("#plot-locus .u-over").boundingBox();
  const yAt = (v) => over.y + ((y1 - v) / (y1 - y0)) * over.height;
  const x = over.x + over.width * 0.3;
  await page.mouse.move(x, yAt(14));
  await page.mouse.down();
  for (let i = 1; i <= 5; i++) await page.mouse.move(x, yAt(14) - 3 * i);
  await page.mouse.up();
  await page.waitForFunction(() => !new URL(location.href).searchParams.get("dr")?.includes("frequency_hz:13:14"));
  const max = Number(/frequency_hz:13:([\d.]+)/.exec(query(page).get("dr"))[1]);
  const hzPerPx = (y1 - y0) / over.height;
  assert.ok(Math.abs(max - (14 + 15 * hzPerPx)) < 3 * hzPerPx, `dragged to ${max}, ${hzPerPx} Hz a pixel`);
  // Dragged past the top of the view, the edge stays at it, where it can be grabbed again.
  await page.mouse.move(x, yAt(max));
  await page.mouse.down();
  for (let i = 1; i <= 10; i++) await page.mouse.move(x, yAt(max) - 10 * i);
  await page.mouse.up();
  await page.waitForFunction((m) => Number(/frequency_hz:13:([\d.]+)/.exec(new URL(location.href).searchParams.get("dr"))?.[1]) > m, max);
  const top = Number(/frequency_hz:13:([\d.]+)/.exec(query(page).get("dr"))[1]);
  assert.ok(Math.abs(top - y1) <= 0.06, `${top} at the top ${y1}`);
  await page.fill("#design-r-frequency_hz-max", String(max));
  await page.press("#design-r-frequency_hz-max", "Enter");
  // The form follows the drag; the view was not panned by it.
  assert.equal(Number(await page.inputValue("#design-r-frequency_hz-max")), max);
  assert.equal((await page.getAttribute("#plot-locus", "data-range")).split(",").map(Number)[2], y0);
  await page.locator("#panel-locus").screenshot({ path: `${SHOTS}/design-locus-bands.png` });
  assert.deepEqual(errors, []);
  await page.close();
});

test("on a phone a finger drags a band's edge, and scrolls the page from anywhere else on the plot", async () => {
  const { page, errors } = await app.open("/?dr=frequency_hz:13:14&locus=t_h", { width: 390, height: 844 }, "local", { isMobile: true, hasTouch: true });
  await page.locator("#plot-locus").scrollIntoViewIfNeeded();
  const [, , y0, y1] = (await page.getAttribute("#plot-locus", "data-range")).split(",").map(Number);
  const over = await page.locator("#plot-locus .u-over").boundingBox();
  const yAt = (v) => over.y + ((y1 - v) / (y1 - y0)) * over.height;
  const x = over.x + over.width * 0.3;
  const cdp = await page.context().newCDPSession(page);
  const touch = (type, y) => cdp.send("Input.dispatchTouchEvent", { type, touchPoints: type === "touchEnd" ? [] : [{ x, y }] });
  const swipe = async (from, by) => {
    await touch("touchStart", from);
    for (let i = 1; i <= 6; i++) {
      await touch("touchMove", from - (by * i) / 6);
      await page.waitForTimeout(16);
    }
    await touch("touchEnd");
  };
  // A finger 8 px above the edge (a mouse's reach is 6 px) takes it and moves 4 px further up:
  // the edge follows the finger, 12 px above where it was; the page stays.
  const before = await page.evaluate(() => scrollY);
  await swipe(yAt(14) - 8, 4);
  await page.waitForFunction(() => !new URL(location.href).searchParams.get("dr")?.includes("frequency_hz:13:14"));
  assert.equal(await page.evaluate(() => scrollY), before, "the page did not scroll");
  const max = Number(/frequency_hz:13:([\d.]+)/.exec(new URL(page.url()).searchParams.get("dr"))[1]);
  const hzPerPx = (y1 - y0) / over.height;
  assert.ok(Math.abs(max - (14 + 12 * hzPerPx)) < 3 * hzPerPx, `dragged to ${max}, ${hzPerPx} Hz a pixel`);
  // Away from an edge the plot scrolls the page as ever.
  await swipe(over.y + over.height * 0.5, 60);
  await page.waitForFunction((y) => scrollY > y, before);
  assert.deepEqual(errors, []);
  await page.close();
});

test("start it here: the smallest changes that start b10b-cold at 340 K, one opened runs it", async () => {
  const { page, errors } = await app.open("/?preset=b10b-cold&t_h=340");
  assert.equal(await text(page, "#start-here-run"), "Start it here");
  // Just started (a growth rate of 0.001 1/s): the changes the issue found by hand, one parameter
  // at a time through the sensitivities and root loci — T_k −5.6 %, A +12.5 %, k_d −32 %,
  // A_r −35 %, m_d +36 %, P_0 +45 %.
  await page.fill("#start-here-margin", "0.001");
  assert.match(await search(page, "#start-here-run", "start-here-status"), /^Searched/);
  assert.match(await text(page, "#start-here-message"), /^At this T_h the engine stalls \(growth -[\d.]+ 1\/s\)\. The smallest changes that start it to a growth rate of 0\.001 1\/s: of one parameter, then of two, each ranked by size/);
  assert.deepEqual(await page.locator("#start-here-rows tr.group").allInnerTexts(), ["One parameter", "Two parameters"]);
  const singles = await page.locator("#start-here-rows tr[data-kind=one] td:first-child").allInnerTexts();
  const pct = Object.fromEntries(singles.map((s) => {
    const [, sym, sign, v] = /^(\S+) .*\(([+−])([\d.]+) %\)$/.exec(s);
    return [sym, (sign === "−" ? -1 : 1) * Number(v)];
  }));
  const byHand = { T_k: -5.6, A: 12.5, k_d: -32, A_r: -35, m_d: 36, P_0: 45 };
  for (const [sym, want] of Object.entries(byHand)) {
    if (!(sym in pct)) continue; // ranked: the list keeps the smallest
    assert.ok(Math.abs(pct[sym] - want) <= 1, `${sym}: ${pct[sym]} % against ${want} % by hand`);
  }
  // Ranked by size (a log change; k_d's range from 0 measured linearly): T_k's is the smallest.
  assert.equal(Object.keys(pct)[0], "T_k", singles.join(" | "));
  assert.ok(Object.keys(pct).length >= 4, singles.join(" | "));
  assert.ok(await page.locator("#start-here-rows tr[data-kind=two]").count() >= 1);
  const rows = page.locator("#start-here-rows tr:not(.group)");
  const n = await redraws(page);
  await rows.first().getByRole("button", { name: "Open change 1" }).click();
  await redraws(page, n + 1);
  assert.match(await text(page, "#status"), /RUNNING/i);
  assert.equal(await text(page, "#start-here-run"), "What would stall it here");
  assert.equal(await text(page, "#start-here-opened"), "Change 1 is open: the engine now runs at this T_h.");
  assert.equal(await page.locator("#start-here-stale").isHidden(), true);
  assert.deepEqual(errors, []);
  await page.close();
});

test("the problem travels in a saved link and back into the form", async () => {
  const { page, errors } = await app.open(`${PROBLEM}&dobj=max:power_density_w_per_kg&dseed=7`);
  assert.equal(await page.inputValue("#design-aim"), "maximize");
  assert.equal(await page.inputValue("#design-aim-fig"), "power_density_w_per_kg");
  await page.click("#save");
  await page.fill("#save-name", "a design problem");
  await page.click("#save-submit");
  await page.waitForSelector("#save-done:not([hidden]), #save-error:not([hidden])");
  assert.equal(await page.locator("#save-error").isHidden(), true, await text(page, "#save-error"));
  const link = await page.inputValue("#share-url");
  const record = await (await fetch(`${app.base}/api/configs/${link.split("/c/")[1]}`)).json();
  assert.deepEqual(record.view.design, {
    variables: { a: {}, k_d: {}, m_d: {} },
    requirements: { onset_t_h_k: { max: 330 }, frequency_hz: { min: 13, max: 14 }, load_power_w: { min: 0.05 } },
    objective: { maximize: "power_density_w_per_kg" },
    seed: 7,
  });
  await page.close();
  const { page: p2, errors: e2 } = await app.open(link);
  assert.deepEqual(await p2.locator("#design-reqs .name").allInnerTexts(), ["Onset T_h", "Frequency", "Load power"]);
  assert.equal(await p2.inputValue("#design-seed"), "7");
  const rest = query(p2);
  assert.equal(rest.toString(), "", "nothing differs from the record");
  assert.deepEqual([...errors, ...e2], []);
  await p2.close();
});
