// The dashboard in a real Chromium against a real server: reads, drags, URL state, keyboard.
import assert from "node:assert/strict";
import { mkdirSync } from "node:fs";
import { test } from "node:test";
import { MODES, dragSlider, redraws, suite, tool } from "./harness.mjs";

const SHOTS = "target/browser";
mkdirSync(SHOTS, { recursive: true });

const app = suite();
for (const mode of MODES) {
  const open = (url, viewport) => app.open(url, viewport, mode);

  const text = (page, sel) => page.locator(sel).innerText();

  test(`[${mode}] b10b reads RUNNING at 12.87 Hz with the paper's margins`, async () => {
    const { page, errors } = await open(app.base + "/");
    assert.match(await text(page, "#status"), /RUNNING/);
    assert.equal(await text(page, "#r-frequency"), "12.87 Hz");
    assert.equal(await text(page, "#r-measured"), "12.82 Hz");
    assert.equal(await text(page, "#r-gm"), "-15.88 dB");
    assert.equal(await text(page, "#r-pm"), "-17.00 °");
    assert.equal(await text(page, "#r-onset"), "360.0 K");
    assert.match(await text(page, "#r-nyquist"), /N=2 P=0 Z=2/);
    assert.match(await text(page, "#provenance"), /reconstructed/);
    // Four plots, each a drawn canvas.
    for (const id of ["plot-locus", "plot-mag", "plot-phase", "plot-nyquist"]) {
      assert.equal(await page.locator(`#${id} canvas`).count(), 1, id);
    }
    await page.screenshot({ path: `${SHOTS}/${mode}-b10b.png`, fullPage: true });
    // Linked plots: hovering the Bode plot marks the same frequency on the Nyquist curve, with a
    // tooltip of values.
    await page.setViewportSize({ width: 1440, height: 1400 }); // the Bode and Nyquist plots both on screen
    await page.waitForTimeout(300);
    const nyqBefore = await page.locator("#plot-nyquist canvas").screenshot();
    const mag = await page.locator("#plot-mag .u-over").boundingBox();
    await page.mouse.move(mag.x + mag.width * 0.75, mag.y + mag.height / 2);
    await page.waitForSelector("#tooltip:not([hidden])");
    assert.match(await text(page, "#tooltip"), /f = .* Hz/);
    const nyqAfter = await page.locator("#plot-nyquist canvas").screenshot();
    assert.notDeepEqual(nyqAfter, nyqBefore, "the Nyquist plot marks the hovered frequency");
    await page.screenshot({ path: `${SHOTS}/${mode}-linked-hover.png` });
    assert.deepEqual(errors, []);
    await page.close();
  });

  test(`[${mode}] dragging T_h below the onset stalls the engine, redraws the plots and updates the URL`, async () => {
    const { page, errors } = await open(app.base + "/");
    const before = await redraws(page);
    const locusBefore = await page.locator("#plot-locus canvas").screenshot();
    // The track runs 290..1500 K: 3 % of it is about 326 K, below the 360 K onset.
    await dragSlider(page, "#s-t_h", 0.03);
    await page.waitForFunction(() => document.getElementById("status").dataset.state === "stalled");
    assert.match(await text(page, "#status"), /STALLED/);
    // The box holds the value (the slider's own value is a place on its track: track.js).
    const th = Number(await page.locator("#n-t_h").inputValue());
    assert.ok(th < 360, `T_h = ${th}`);
    assert.ok((await redraws(page)) > before + 1, "the plots redrew while dragging");
    const locusAfter = await page.locator("#plot-locus canvas").screenshot();
    assert.notDeepEqual(locusAfter, locusBefore, "the root locus changed");
    const url = new URL(page.url());
    assert.equal(Number(url.searchParams.get("t_h")), th);
    await page.screenshot({ path: `${SHOTS}/${mode}-stalled.png`, fullPage: true });

    // Opening that URL restores the state.
    const again = await open(page.url());
    assert.equal(await again.page.locator("#s-t_h").getAttribute("aria-valuetext"), `${th} K`);
    assert.equal(Number(await again.page.locator("#n-t_h").inputValue()), th);
    assert.match(await text(again.page, "#status"), /STALLED/);
    assert.deepEqual([...errors, ...again.errors], []);
    await again.page.close();
    await page.close();
  });

  test(`[${mode}] sliders work from the keyboard and the swept parameter is in the URL`, async () => {
    const { page } = await open(app.base + "/?preset=b10b&b_p=5");
    assert.equal(await page.locator("#s-b_p").inputValue(), "5");
    const n = await redraws(page);
    await page.locator("#s-b_p").focus();
    for (let i = 0; i < 200; i++) await page.keyboard.press("ArrowRight"); // +2.00 N·s/m
    await page.waitForFunction(() => document.getElementById("status").dataset.state === "stalled");
    assert.equal(Number(await page.locator("#s-b_p").inputValue()), 7);
    assert.ok((await redraws(page)) > n);
    await page.selectOption("#locus-param", "b_p");
    await page.waitForFunction(() => new URL(location.href).searchParams.get("locus") === "b_p");
    await page.click("#nyq-full");
    assert.equal(new URL(page.url()).searchParams.get("nyquist"), "full");
    await page.close();
  });

  test(`[${mode}] clicking the locus sets the swept parameter; bad numbers are named`, async () => {
    const { page } = await open(app.base + "/?locus=b_p");
    const n = await redraws(page);
    const canvas = await page.locator("#plot-locus .u-over").boundingBox();
    // Click along the plot until a branch is hit (the RHP branch crosses the axis near the top).
    let hit = false;
    for (let fy = 0.05; fy < 0.5 && !hit; fy += 0.02) {
      for (let fx = 0.85; fx < 1 && !hit; fx += 0.03) {
        await page.mouse.click(canvas.x + fx * canvas.width, canvas.y + fy * canvas.height);
        hit = new URL(page.url()).searchParams.has("b_p");
      }
    }
    assert.ok(hit, "a click on a branch set b_p");
    await redraws(page, n + 1);
    // A negative mass in the all-parameters panel: the box is marked with the core's reason, and
    // the figures say they are the last valid ones.
    await page.click("#all-params summary");
    await page.fill("#p-m_d", "-5");
    await page.locator("#p-m_d").press("Enter");
    await page.waitForSelector("#p-m_d[aria-invalid=true]");
    assert.equal(await text(page, "#p-m_d-error"), "must be greater than 0");
    assert.match(await text(page, "#stale"), /last valid values \(m_d = 75 g\)/);
    await page.close();
  });

  test(`[${mode}] phone width, projector width and the dark theme stay readable`, async () => {
    for (const [name, viewport] of [["phone", { width: 390, height: 844 }], ["projector", { width: 1920, height: 1080 }]]) {
      const { page, errors } = await open(app.base + "/", viewport);
      const overflow = await page.evaluate(() => document.documentElement.scrollWidth - innerWidth);
      assert.ok(overflow <= 1, `${name}: page scrolls sideways by ${overflow}px`);
      await tool(page, "#theme");
      await page.waitForFunction(() => document.documentElement.dataset.theme === "dark");
      await page.screenshot({ path: `${SHOTS}/${mode}-${name}-dark.png`, fullPage: true });
      assert.deepEqual(errors, []);
      await page.close();
    }
  });

  test(`[${mode}] save & share: a link that opens the same view, a variant that leaves the record alone, markup shown as text`, async () => {
    const { page, errors } = await open(app.base + "/?preset=b10b&b_p=8&locus=b_p");
    await page.click("#save");
    const name = "<script>alert(1)</script> B-10B, too much friction";
    await page.fill("#save-name", name);
    await page.fill("#save-note", "<img src=x onerror=alert(2)> hand this out");
    await page.click("#save-submit");
    await page.waitForSelector("#save-done:not([hidden])");
    const link = await page.locator("#share-url").inputValue();
    assert.match(link, /\/c\/[A-Za-z0-9_-]{12}$/);
    await page.click("#share-copy");
    await page.waitForSelector("#share-copied:not([hidden])");
    await page.screenshot({ path: `${SHOTS}/${mode}-saved-dialog.png` });
    let dialogs = 0;
    page.on("dialog", (d) => { dialogs += 1; d.dismiss(); });

    // A student opens the link: same view, the name as text in the title and the banner.
    const student = await open(link);
    student.page.on("dialog", (d) => { dialogs += 1; d.dismiss(); });
    assert.equal(await student.page.title(), `${name} — stirling-lab`);
    assert.match(await text(student.page, "#saved-banner"), /Saved configuration/);
    assert.ok((await text(student.page, "#saved-banner")).includes(name));
    assert.ok((await text(student.page, "#saved-banner")).includes("<img src=x onerror=alert(2)>"));
    assert.equal(await student.page.locator("#saved-banner script, #saved-banner img").count(), 0);
    assert.match(await text(student.page, "#status"), /STALLED/);
    assert.equal(await student.page.locator("#s-b_p").inputValue(), "8");
    assert.equal(await student.page.locator("#locus-param").inputValue(), "b_p");
    await student.page.screenshot({ path: `${SHOTS}/${mode}-saved-link.png`, fullPage: true });

    // Moving a slider makes an unsaved variant in the URL; the record is untouched.
    const id = link.split("/").pop();
    await student.page.locator("#s-b_p").focus();
    for (let i = 0; i < 300; i++) await student.page.keyboard.press("ArrowLeft");
    await student.page.waitForFunction(() => document.getElementById("status").dataset.state === "running");
    // The address is written once the keys settle, not on every press: wait for it.
    await student.page.waitForFunction(() => new URL(location.href).searchParams.get("b_p") === "5", null, { timeout: 10000 });
    await student.page.waitForFunction(() => /Unsaved variant/.test(document.getElementById("saved-banner").innerText), null, { timeout: 10000 });
    const variant = new URL(student.page.url());
    assert.equal(variant.pathname, `/c/${id}`);
    assert.equal(Number(variant.searchParams.get("b_p")), 5);
    assert.match(await text(student.page, "#saved-banner"), /Unsaved variant/);
    const record = await (await fetch(`${app.base}/api/configs/${id}`)).json();
    assert.equal(record.params.b_p, 8);
    assert.equal(record.name, name);
    assert.equal(dialogs, 0, "no script ran from the name or note");
    assert.deepEqual([...errors, ...student.errors], []);
    await student.page.close();
    await page.close();
  });

  test(`[${mode}] the design map shows where the engine runs; a click moves the operating point there`, async () => {
    const { page, errors } = await open(app.base + "/");
    // The map is computed when it comes near the screen.
    await page.locator("#plot-map").scrollIntoViewIfNeeded();
    await page.waitForSelector("#plot-map[data-ready]", { timeout: 20000 });
    const map = await page.locator("#plot-map .u-over").boundingBox();
    const n = await redraws(page);
    // Top left of T_h × b_p: cold and rough, stalled.
    await page.mouse.click(map.x + map.width * 0.05, map.y + map.height * 0.1);
    await page.waitForFunction(() => document.getElementById("status").dataset.state === "stalled");
    const url = new URL(page.url());
    assert.ok(Number(url.searchParams.get("t_h")) < 400, url.search);
    assert.ok(Number(url.searchParams.get("b_p")) > 15, url.search);
    assert.ok((await redraws(page)) > n);
    await page.locator("#plot-map").screenshot({ path: `${SHOTS}/${mode}-design-map.png` });
    assert.deepEqual(errors, []);
    await page.close();
  });
}
