// The page as its three kinds of users meet it (issue 12): an engineer at 1440×900, a teacher on
// a 1920×1080 projector, a student on a 390×844 phone, in light and dark. Each test checks roles,
// text and the page's state (the `data-*` attributes the plots keep), not pixels.
import assert from "node:assert/strict";
import { mkdirSync, readFileSync } from "node:fs";
import { test } from "node:test";
import jsQR from "jsqr";
import { dragSlider, redraws, suite, tool, violations } from "./harness.mjs";

const SHOTS = "target/browser";
mkdirSync(SHOTS, { recursive: true });

const app = suite();
const DESKTOP = { width: 1440, height: 900 };
const PROJECTOR = { width: 1920, height: 1080 };
const PHONE = { width: 390, height: 844 };

const text = (page, sel) => page.locator(sel).innerText();
const query = (page) => new URL(page.url()).searchParams;
const attr = (page, sel, name) => page.locator(sel).getAttribute(name);
const state = (page) => page.locator("#status").getAttribute("data-state");

/** Types `value` into the box `sel` and commits it. */
async function type(page, sel, value) {
  await page.fill(sel, value);
  await page.press(sel, "Enter");
}

/** The page-pixel position of plot value (x, y) on the x–y plot `id` (from its data-range). */
async function at(page, id, x, y) {
  const [x0, x1, y0, y1] = (await attr(page, `#${id}`, "data-range")).split(",").map(Number);
  const box = await page.locator(`#${id} .u-over`).boundingBox();
  return [box.x + ((x - x0) / (x1 - x0)) * box.width, box.y + ((y1 - y) / (y1 - y0)) * box.height];
}

/** The analysis the server gives for `params` on the default preset. */
async function analysis(params = {}) {
  const res = await fetch(`${app.base}/api/analysis`, {
    method: "POST",
    headers: { "content-type": "application/json" },
    body: JSON.stringify({ params }),
  });
  return res.json();
}

// ------------------------------------------------------------------ trust

test("a refused value is marked in its box with the reason, and every figure says it is not current", async () => {
  const { page, errors } = await app.open("/?b_p=6.6", DESKTOP);
  for (const [raw, reason] of [
    ["-1", /must be at least 0|must not be negative|greater than or equal to 0/],
    ["abc", /must be a number/],
    ["", /enter a number/],
    ["1e300", /ill-conditioned/],
  ]) {
    await type(page, "#n-b_p", raw);
    await page.waitForSelector("#n-b_p[aria-invalid=true]");
    assert.equal(await attr(page, "#n-b_p", "aria-describedby"), "n-b_p-error");
    assert.match(await text(page, "#n-b_p-error"), reason, raw);
    assert.equal(await page.inputValue("#n-b_p"), raw, "the box keeps what was typed");
    assert.equal(await page.inputValue("#s-b_p"), "6.6", "the slider stays at the last valid value");
    assert.equal(query(page).get("b_p"), "6.6", "the address keeps the last valid value");
    assert.ok(await page.evaluate(() => document.body.classList.contains("stale")), raw);
    assert.match(await text(page, "#stale"), /Not current: showing the last valid values \(b_p = 6\.6 N·s\/m\)/);
    // The figures themselves look it: dimmed.
    for (const sel of ["#plot-locus", "#plot-nyquist", ".readouts .numbers", "#status"]) {
      assert.ok(Number(await page.locator(sel).evaluate((e) => getComputedStyle(e).opacity)) < 1, sel);
    }
  }
  await page.screenshot({ path: `${SHOTS}/people-refused.png` });
  assert.deepEqual(await violations(page), [], "axe-core in the refused state");
  await type(page, "#n-b_p", "5");
  await page.waitForFunction(() => !document.body.classList.contains("stale"));
  assert.equal(await attr(page, "#n-b_p", "aria-invalid"), null);
  assert.equal(await page.locator("#n-b_p-error").count(), 0);
  assert.ok(await page.locator("#stale").isHidden());
  assert.equal(query(page).get("b_p"), "5");
  assert.deepEqual(errors, []);
  await page.close();
});

test("a failed request and the offline server say the figures are the last ones computed", async () => {
  const { page } = await app.open("/", DESKTOP, "server");
  // The server answers with an error the core did not write: the figures are marked not current.
  await page.route("**/api/analysis", (route) => route.fulfill({ status: 503, contentType: "application/json", body: '{"error":"the server is overloaded; retry shortly","fields":[]}' }));
  await type(page, "#n-t_h", "650");
  await page.waitForFunction(() => document.body.classList.contains("stale"));
  assert.match(await text(page, "#stale"), /Not current: .*overloaded.* Showing the last values computed\./);
  // Off the network altogether.
  await page.unroute("**/api/analysis");
  await page.context().setOffline(true);
  await type(page, "#n-t_h", "700");
  await page.waitForFunction(() => /Not current/.test(document.getElementById("stale").textContent) && !/overloaded/.test(document.getElementById("stale").textContent));
  await page.context().setOffline(false);
  await type(page, "#n-t_h", "710");
  await page.waitForFunction(() => !document.body.classList.contains("stale"));
  assert.equal(await text(page, "#status .word"), "RUNNING");
  await page.close();

  // Computing in the page, the offline case is not a failure at all.
  const local = await app.open("/", DESKTOP);
  await local.page.context().setOffline(true);
  const n = await redraws(local.page);
  await type(local.page, "#n-t_h", "340");
  await redraws(local.page, n + 1);
  assert.equal(await state(local.page), "stalled");
  assert.equal(await local.page.evaluate(() => document.body.classList.contains("stale")), false);
  await local.page.context().setOffline(false);
  await local.page.close();
});

test("the badge says why it runs or stalls, in words and numbers; a dash says why there is no figure", async () => {
  const cases = [
    ["/?t_h=340", "STALLED", ["T_h = 340 K is below the onset 360 K"]],
    ["/?b_p=8", "STALLED", ["b_p = 8 N·s/m is above the critical 6.704"]],
    ["/?t_h=500&b_p=8", "STALLED", ["T_h = 500 K is below the onset 656 K", "b_p = 8 N·s/m is above the critical 4.201", "b = 10 N·s/m is above the critical 5.314"]],
    ["/", "RUNNING", ["T_h = 600 K is above the onset 360 K", "b_p = 0.1 N·s/m is below the critical 6.704"]],
  ];
  for (const [url, word, reasons] of cases) {
    const { page } = await app.open(url, DESKTOP);
    assert.equal(await text(page, "#status .word"), word, url);
    const why = await text(page, "#status .why");
    for (const r of reasons) assert.ok(why.includes(r), `${url}: ${why}`);
    await page.close();
  }
  // The cold preset has no measured frequency: the dash says so.
  const { page } = await app.open("/?preset=b10b-cold", DESKTOP);
  assert.match(await text(page, "#r-measured"), /^—\s*not measured for this engine$/);
  await page.close();
});

// ------------------------------------------------------------------ plots people can read

test("root locus: a legend, the ζ/ωₙ grid, a pole readout on hover, fit to dominant poles, zoom, pan and reset", async () => {
  const { page, errors } = await app.open("/?t_h=365", DESKTOP);
  const legend = await page.locator("#locus-legend li").allInnerTexts();
  assert.equal(legend.length, 3);
  assert.match(legend[0], /start of the sweep, T_h = 290 K \(not open-loop poles\)/);
  assert.match(legend[1], /the poles now, T_h = 365 K/);
  assert.match(legend[2], /crosses the imaginary axis/);
  // The crossing (at 360 K, next to the operating point at 365 K) is labelled clear of the squares.
  assert.equal(await attr(page, "#plot-locus", "data-clashes"), "0");
  assert.match(await text(page, "#locus-summary"), /crosses into the right half-plane at T_h = 360 K \(13\.80 Hz\)/);

  // Hover over the dominant pole: s, ζ, ωₙ, the frequency in the page's unit, and T_h there.
  const pole = (await analysis({ t_h: 365 })).locus.operating.poles[0];
  const [px, py] = await at(page, "plot-locus", pole.re, pole.im / (2 * Math.PI));
  await page.mouse.move(px, py);
  await page.waitForSelector("#tooltip:not([hidden])");
  const tip = await text(page, "#tooltip");
  assert.match(tip, /^T_h = 365 K \(the poles now\)$/m);
  assert.ok(tip.includes(`s = ${pole.re.toFixed(3)} + ${pole.im.toFixed(3)}j`), tip);
  assert.ok(tip.includes(`ζ = ${pole.damping_ratio.toFixed(3)}   ωₙ = ${pole.natural_frequency_rad_s.toFixed(2)} rad/s`), tip);
  assert.ok(tip.includes(`oscillates at ${pole.frequency_hz.toFixed(2)} Hz, grows`), tip);

  const range = () => attr(page, "#plot-locus", "data-range").then((s) => s.split(",").map(Number));
  const fitted = await range();
  // The grid of constant ζ and ωₙ: a toggle.
  await page.click("#locus-grid");
  assert.equal(await attr(page, "#locus-grid", "aria-pressed"), "true");
  // Fit to the dominant pair: a box around it and the imaginary axis, much smaller than the locus.
  await page.click("#locus-fit");
  const dom = await range();
  assert.ok(dom[0] < Math.min(pole.re, 0) && dom[1] > pole.re && dom[3] > pole.im / (2 * Math.PI), String(dom));
  assert.ok(dom[1] - dom[0] < (fitted[1] - fitted[0]) / 3, "zoomed in");
  await page.locator("#plot-locus").screenshot({ path: `${SHOTS}/people-locus-dominant.png` });
  // Wheel zooms about the mouse, a drag pans, a double click goes back to the fitted view.
  await page.dblclick("#plot-locus .u-over");
  assert.deepEqual(await range(), fitted);
  const box = await page.locator("#plot-locus .u-over").boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.wheel(0, -300);
  await page.waitForFunction((w) => { const r = document.getElementById("plot-locus").dataset.range.split(",").map(Number); return r[1] - r[0] < w; }, fitted[1] - fitted[0]);
  const zoomed = await range();
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 80, box.y + box.height / 2, { steps: 5 });
  await page.mouse.up();
  const panned = await range();
  assert.ok(panned[0] < zoomed[0] && Math.abs(panned[1] - panned[0] - (zoomed[1] - zoomed[0])) < 1e-4 * (zoomed[1] - zoomed[0]), "a drag to the right shows what is left of it, at the same width");
  assert.equal(query(page).get("t_h"), "365", "a drag is not a click: T_h stays");
  await page.dblclick("#plot-locus .u-over");
  assert.deepEqual(await range(), fitted);
  assert.deepEqual(errors, []);
  await page.close();
});

test("the Nyquist and locus axes hold still while a slider is dragged, and follow the data after", async () => {
  const { page } = await app.open("/", DESKTOP);
  const slider = await page.locator("#s-t_h").boundingBox();
  const thumb = (v) => slider.x + 8 + ((v - 290) / (1500 - 290)) * (slider.width - 16);
  const n = await redraws(page);
  await page.mouse.move(thumb(600), slider.y + slider.height / 2);
  await page.mouse.down();
  await page.mouse.move(thumb(620), slider.y + slider.height / 2);
  await redraws(page, n + 1);
  // From the first step of the drag on, the axes are those of the moment it began.
  const before = { nyq: await attr(page, "#plot-nyquist", "data-range"), locus: await attr(page, "#plot-locus", "data-range") };
  for (let i = 1; i <= 10; i++) {
    await page.mouse.move(thumb(600 + i * 40), slider.y + slider.height / 2);
    await page.waitForTimeout(20);
    assert.equal(await attr(page, "#plot-nyquist", "data-range"), before.nyq, "−1 does not move during the drag");
    assert.equal(await attr(page, "#plot-locus", "data-range"), before.locus);
  }
  assert.ok((await redraws(page)) > n + 3, "the plots redrew during the drag");
  await page.mouse.up();
  await page.waitForFunction((r) => document.getElementById("plot-nyquist").dataset.range !== r, before.nyq);
  // One drag, one step of history.
  await page.click("#undo");
  await page.waitForFunction(() => new URL(location.href).searchParams.get("t_h") === null);
  await page.close();
});

test("Bode: labels clear of the marks, a hover that snaps to and names each crossover, 45° phase ticks, zoom", async () => {
  const { page, errors } = await app.open("/", { width: 1440, height: 1400 });
  assert.equal(await attr(page, "#plot-mag", "data-clashes"), "0");
  assert.equal(await attr(page, "#plot-phase", "data-clashes"), "0");
  const ticks = (await attr(page, "#plot-phase", "data-ticks")).split(",").map(Number);
  assert.ok(ticks.length >= 3 && ticks.every((t, i) => t % 45 === 0 && (i === 0 || t - ticks[i - 1] === 45)), String(ticks));
  const a = await analysis();
  const [lo, hi] = (await attr(page, "#plot-mag", "data-range")).split(",").map(Number);
  const over = await page.locator("#plot-mag .u-over").boundingBox();
  const xOf = (hz) => over.x + (Math.log(hz / lo) / Math.log(hi / lo)) * over.width;
  const hz = (w) => w / (2 * Math.PI);
  // 6 px off the phase crossover at 9.69 Hz, the hover snaps to it and names it with its margin.
  // A pointer moves in many events; one synthetic event can land while the page is still busy
  // drawing on two busy cores, so the hover moves by a pixel until the tooltip shows.
  const x0 = xOf(hz(a.margins.phase_crossovers[0].w_rad_s)) + 6;
  for (let k = 0; k < 20 && await page.locator("#tooltip").isHidden(); k++) {
    await page.mouse.move(x0 + (k % 2), over.y + over.height / 2);
    await page.waitForTimeout(100);
  }
  await page.waitForSelector("#tooltip:not([hidden])");
  assert.match(await text(page, "#tooltip"), /phase crossover \(∠L = −180°\): gain margin -15\.88 dB/);
  assert.match(await text(page, "#tooltip"), /f = 9\.(69|70) Hz/);
  await page.mouse.move(xOf(hz(a.margins.gain_crossovers[0].w_rad_s)) - 5, over.y + over.height / 2);
  await page.waitForFunction(() => /gain crossover \(\|L\| = 0 dB\): phase margin -17\.00°/.test(document.getElementById("tooltip").textContent));
  assert.match(await text(page, "#bode-summary"), /gain margin -15\.88 dB/);
  // Wheel zoom in frequency, on both plots at once; a double click resets.
  await page.mouse.wheel(0, -400);
  await page.waitForFunction((w) => { const [l, h] = document.getElementById("plot-mag").dataset.range.split(",").map(Number); return h / l < w; }, hi / lo);
  assert.equal(await attr(page, "#plot-phase", "data-range"), await attr(page, "#plot-mag", "data-range"));
  await page.dblclick("#plot-mag .u-over");
  assert.equal(await attr(page, "#plot-mag", "data-range"), `${lo},${hi}`);
  await page.locator("#panel-bode").screenshot({ path: `${SHOTS}/people-bode.png` });
  assert.deepEqual(errors, []);
  await page.close();
});

test("one frequency unit for the whole page, in the URL and in saved links; engineering units on every axis", async () => {
  const { page, errors } = await app.open("/", DESKTOP);
  assert.equal(await text(page, "#r-frequency"), "12.87 Hz");
  await page.click("#unit-rad_s");
  assert.equal(query(page).get("freq_unit"), "rad_s");
  assert.equal(await attr(page, "#unit-rad_s", "aria-pressed"), "true");
  assert.equal(await text(page, "#r-frequency"), "80.86 rad/s");
  assert.equal(await text(page, "#r-measured"), "80.55 rad/s");
  assert.match(await text(page, "#locus-summary"), /\(86\.71 rad\/s\)/);
  assert.match(await text(page, "#bode-summary"), /rad\/s/);
  assert.doesNotMatch(await text(page, ".readouts"), /Hz/);
  // The saved link opens in rad/s.
  await page.click("#save");
  await page.fill("#save-name", "in rad/s");
  await page.click("#save-submit");
  await page.waitForSelector("#save-done:not([hidden])");
  const link = await page.inputValue("#share-url");
  const again = await app.open(link, DESKTOP);
  assert.equal(await text(again.page, "#r-frequency"), "80.86 rad/s");
  assert.equal(await attr(again.page, "#unit-rad_s", "aria-pressed"), "true");
  await again.page.close();

  // The design map over p0 and m_d: axes in kPa and g, as the sliders and boxes show them.
  await page.goto(`${app.base}/?map_x=p0&map_y=m_d`);
  await redraws(page);
  await page.locator("#plot-map").scrollIntoViewIfNeeded();
  await page.waitForSelector("#plot-map[data-ready]");
  assert.equal(await attr(page, "#plot-map", "data-labels"), "P_0  [kPa]|m_d  [g]");
  assert.equal(await attr(page, "#plot-map", "data-bar"), "growth [1/s]");
  assert.equal(await attr(page, "#plot-map", "data-mark"), "inside");
  assert.match(await text(page, "#map-summary"), /P_0 \([\d.]+ to [\d.]+ kPa\) against m_d \([\d.]+ to [\d.]+ g\)/);
  await page.click("#map-frequency");
  await page.waitForFunction(() => document.getElementById("plot-map").dataset.bar === "freq. [Hz]");
  // A click on the map moves there, rounded to the controls' steps (100 Pa, 0.1 g).
  const box = await page.locator("#plot-map .u-over").boundingBox();
  await page.mouse.click(box.x + box.width * 0.37, box.y + box.height * 0.61);
  await page.waitForFunction(() => new URL(location.href).searchParams.has("p0"));
  const p0 = Number(query(page).get("p0")), md = Number(query(page).get("m_d"));
  assert.ok(Math.abs(p0 / 100 - Math.round(p0 / 100)) < 1e-9, `p0 = ${p0}`);
  assert.ok(Math.abs(md / 1e-4 - Math.round(md / 1e-4)) < 1e-6, `m_d = ${md}`);
  await page.locator("#panel-map").screenshot({ path: `${SHOTS}/people-map-units.png` });

  // The fit's table in the panel's units.
  await page.goto(`${app.base}/?fit=m_d,p0&fit_frequency_hz=13&fit_onset_t_h_k=365`);
  await redraws(page);
  await page.click("#fit-run");
  await page.waitForSelector("#fit-result:not([hidden])");
  const table = await text(page, "#fit-params");
  assert.match(table, / g\b/);
  assert.match(table, /kPa/);
  assert.doesNotMatch(table, /\bkg\b|\bPa\b/);
  assert.deepEqual(errors, []);
  await page.close();
});

test("the design map's boundary and operating point in both themes and both colourings", async () => {
  for (const theme of ["light", "dark"]) {
    const { page } = await app.open("/?t_h=420&b_p=3", DESKTOP);
    if (theme === "dark") await tool(page, "#theme");
    await page.locator("#plot-map").scrollIntoViewIfNeeded();
    await page.waitForSelector("#plot-map[data-ready]");
    for (const color of ["growth", "frequency"]) {
      await page.click(`#map-${color}`);
      assert.equal(await attr(page, "#plot-map", "data-mark"), "inside", `${theme} ${color}`);
      await page.locator("#panel-map").screenshot({ path: `${SHOTS}/people-map-${theme}-${color}.png` });
    }
    // The corners: the square is never cut at the map's edge.
    for (const q of ["t_h=290&b_p=0", "t_h=1500&b_p=20"]) {
      await page.goto(`${app.base}/?${q}`);
      await redraws(page);
      await page.locator("#plot-map").scrollIntoViewIfNeeded();
      await page.waitForSelector("#plot-map[data-ready]");
      assert.equal(await attr(page, "#plot-map", "data-mark"), "inside", q);
    }
    await page.close();
  }
});

test("time domain: a stalled run says so, the stops and the frequency jump are explained, one click sets the best load", async () => {
  const { page, errors } = await app.open("/?t_h=340", DESKTOP);
  await page.locator("#panel-sim").scrollIntoViewIfNeeded();
  await page.waitForFunction(() => /stalls/.test(document.getElementById("sim-explain").textContent));
  assert.match(await text(page, "#sim-explain"), /The engine stalls: .* no cycle to draw and no power/);
  assert.match(await attr(page, "#plot-pv", "data-message"), /the engine stalls/);
  await page.close();

  const run = await app.open("/", DESKTOP);
  const p = run.page;
  await p.locator("#panel-sim").scrollIntoViewIfNeeded();
  await p.waitForFunction(() => /stops hold it/.test(document.getElementById("sim-explain").textContent));
  const explain = await text(p, "#sim-explain");
  assert.match(explain, /the displacer is on its stop \d+ %|the piston \d+ %/);
  assert.match(explain, /the cycle runs at 1\d\.\d\d Hz, not the start-up's 12\.\d\d Hz/);
  assert.match(explain, /No load is set, so no power is delivered: pick a load/);
  assert.equal(await attr(p, "#plot-pv", "data-message"), null, "a running engine's PV loop is drawn");
  // Power against load: no axes before the first sweep.
  assert.equal(await attr(p, "#plot-load", "data-axes"), "hidden");
  const sims = Number(await p.evaluate(() => document.body.dataset.sims ?? 0));
  await p.click("#best-load");
  await p.waitForFunction((n) => Number(document.body.dataset.sims ?? 0) > n && new URL(location.href).searchParams.has("load_b_load"), sims);
  const best = Number(query(p).get("load_b_load"));
  assert.ok(best > 4 && best < 8, `b_load = ${best}`);
  assert.equal(await attr(p, "#plot-load", "data-axes"), "shown");
  assert.equal(await attr(p, "#plot-load", "data-clashes"), "0", "the labels keep clear of the curves");
  await p.waitForFunction(() => /W/.test(document.getElementById("s-load").textContent) && parseFloat(document.getElementById("s-load").textContent) > 1);
  assert.match(await text(p, "#sweep-note"), /Most power into the load: 1\.\d+ W/);
  assert.doesNotMatch(await text(p, "#sweep-note"), /sweep again/);
  await p.locator("#panel-load").screenshot({ path: `${SHOTS}/people-load.png` });
  assert.deepEqual([...errors, ...run.errors], []);
  await p.close();
});

test("the presets have short, distinct names and say in one line why each is there", async () => {
  const { page } = await app.open("/", DESKTOP);
  const names = await page.locator("#preset option").allInnerTexts();
  assert.equal(new Set(names).size, names.length, names.join(" | "));
  const width = await page.locator("#preset").evaluate((e) => e.clientWidth);
  for (const name of names) {
    const w = await page.evaluate(([s, font]) => { const c = document.createElement("canvas").getContext("2d"); c.font = font; return c.measureText(s).width; }, [name, await page.locator("#preset").evaluate((e) => getComputedStyle(e).font)]);
    assert.ok(w < width - 24, `"${name}" fits the selector (${w} of ${width} px)`);
  }
  const summaries = new Set();
  let before = await text(page, "#preset-summary");
  for (const v of await page.locator("#preset option").evaluateAll((os) => os.map((o) => o.value))) {
    const was = await page.locator("#preset").inputValue();
    await page.selectOption("#preset", v);
    // The summary is written when the preset's answer is drawn: wait for it to be this preset's
    // (a new text, unless the preset was the one shown already).
    if (v !== was) {
      await page.waitForFunction((prev) => document.querySelector("#preset-summary").textContent.trim() !== prev, before.trim(), { timeout: 10000 });
    }
    const s = await text(page, "#preset-summary");
    before = s;
    assert.ok(s.length > 20 && !s.includes("\n"), s);
    summaries.add(s);
  }
  assert.equal(summaries.size, names.length);
  await page.close();
});

// ------------------------------------------------------------------ the teacher

test("presentation: full screen, one or two plots large, plot text at least 18 px, the badge and sliders in view", async () => {
  const { page, errors } = await app.open("/", PROJECTOR);
  await page.click("#present");
  await page.waitForFunction(() => document.body.classList.contains("presenting"));
  assert.equal(query(page).get("present"), "locus,nyquist");
  const inView = async (sel) => {
    const b = await page.locator(sel).boundingBox();
    return b && b.y >= 0 && b.y + b.height <= PROJECTOR.height && b.x >= 0 && b.x + b.width <= PROJECTOR.width;
  };
  for (const sel of ["#status", "#s-t_h", "#s-b", "#s-b_p", "#plot-locus", "#plot-nyquist"]) assert.ok(await inView(sel), sel);
  assert.ok(await page.locator("#panel-bode").isHidden(), "the plots not chosen are out of the way");
  const fontPx = Number(await page.evaluate(() => document.body.dataset.plotFont));
  assert.ok(fontPx >= 18, `plot text ${fontPx}px`);
  const big = await page.locator("#plot-locus").boundingBox();
  assert.ok(big.width > 600 && big.height > 500, JSON.stringify(big));
  await page.screenshot({ path: `${SHOTS}/people-present-two.png` });
  assert.deepEqual(await violations(page), [], "axe-core while presenting");
  // One plot: the Bode plot alone, from the picker.
  await page.check("#present-bode");
  assert.equal(query(page).get("present"), "nyquist,bode", "two at most: the first chosen gives way");
  await page.uncheck("#present-nyquist");
  assert.equal(query(page).get("present"), "bode");
  await page.click("#present-bode");
  assert.ok(await page.isChecked("#present-bode"), "the last plot stays");
  assert.ok(await inView("#plot-mag") && await inView("#plot-phase") && await inView("#status"));
  // Dragging a slider still redraws what is shown.
  const n = await redraws(page);
  await dragSlider(page, "#s-t_h", 0.05, 8);
  assert.ok((await redraws(page)) > n);
  await page.screenshot({ path: `${SHOTS}/people-present-bode.png` });
  await page.click("#present-exit");
  assert.equal(query(page).get("present"), null);
  assert.ok(await page.locator("#panel-bode").isVisible());
  // The URL opens presenting.
  const url = await app.open("/?present=map", PROJECTOR);
  assert.ok(await url.page.evaluate(() => document.body.classList.contains("presenting")));
  await url.page.waitForSelector("#plot-map[data-ready]");
  assert.ok(await url.page.locator("#plot-map").isVisible());
  await url.page.close();
  assert.deepEqual(errors, []);
  await page.close();
});

test("the share dialog's QR code, made in the page, scans to the link", async () => {
  const { page, errors } = await app.open("/?b_p=3", PROJECTOR);
  const outside = [];
  page.on("request", (r) => { if (!r.url().startsWith(app.base)) outside.push(r.url()); });
  await page.click("#save");
  await page.fill("#save-name", "for the class");
  await page.click("#save-submit");
  await page.waitForSelector("#save-done:not([hidden])");
  const link = await page.inputValue("#share-url");
  const qr = page.locator("#share-qr svg");
  const size = await qr.boundingBox();
  assert.ok(size.width >= 280 && size.height >= 280, `QR ${size.width}×${size.height}`);
  assert.deepEqual(await violations(page), [], "axe-core with the share dialog open");
  await page.locator("#save-dialog").screenshot({ path: `${SHOTS}/people-share-qr.png` });
  // Decoded by an independent reader (jsQR) from the pixels the page draws.
  const { width, height, data } = await page.evaluate(async () => {
    const svg = document.querySelector("#share-qr svg");
    const img = new Image();
    img.src = `data:image/svg+xml;base64,${btoa(new XMLSerializer().serializeToString(svg))}`;
    await img.decode();
    const c = Object.assign(document.createElement("canvas"), { width: 400, height: 400 });
    const ctx = c.getContext("2d");
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, 400, 400);
    ctx.drawImage(img, 20, 20, 360, 360);
    const d = ctx.getImageData(0, 0, 400, 400);
    return { width: d.width, height: d.height, data: Array.from(d.data) };
  });
  const code = jsQR(Uint8ClampedArray.from(data), width, height);
  assert.equal(code?.data, link);
  assert.deepEqual(outside, [], "nothing fetched from elsewhere");
  assert.deepEqual(errors, []);
  await page.close();
});

test("print: the parameters, readouts and plots on A4, no controls", async () => {
  const { page } = await app.open("/?b_p=3&t_h=500", DESKTOP);
  await page.locator("#panel-map").scrollIntoViewIfNeeded();
  await page.waitForSelector("#plot-map[data-ready]");
  await page.emulateMedia({ media: "print" });
  for (const sel of ["#s-t_h", "#preset", "#save", "#present", "#undo", ".exports button", "#sweep-run", "#fit-run"]) {
    assert.ok(await page.locator(sel).first().isHidden(), `${sel} is not printed`);
  }
  for (const sel of ["#status", "#r-frequency", "#plot-locus canvas", "#plot-mag canvas", "#plot-nyquist canvas", "#plot-map canvas", "#provenance"]) {
    assert.ok(await page.locator(sel).isVisible(), `${sel} is printed`);
  }
  // Every parameter's value is printed, not only the three with sliders.
  const printed = await text(page, "#layout");
  for (const s of ["T_h = 500 K (changed)", "b_p = 3 N·s/m (changed)", "m_d = 75 g", "P_0 = 101.3 kPa", "V_k0 = "]) assert.ok(printed.includes(s), s);
  const pdf = await page.pdf({ format: "A4", printBackground: true });
  const pages = (pdf.toString("latin1").match(/\/Type\s*\/Page[^s]/g) ?? []).length;
  // Each chart at the printed size with its caption (users.test.mjs reads the PDF).
  assert.ok(pages >= 1 && pages <= 7, `${pages} A4 pages`);
  await page.emulateMedia({ media: "screen" });
  await page.close();
});

// ------------------------------------------------------------------ the engineer

test("undo and redo over parameter changes (buttons and keys); Reset asks first", async () => {
  const { page, errors } = await app.open("/", DESKTOP);
  assert.ok(await page.locator("#undo").isDisabled());
  await type(page, "#n-t_h", "700");
  await page.waitForFunction(() => new URL(location.href).searchParams.get("t_h") === "700");
  await type(page, "#n-b", "20");
  await page.waitForFunction(() => new URL(location.href).searchParams.get("b") === "20");
  await page.locator("#s-b_p").focus();
  await page.keyboard.press("Control+z");
  assert.equal(query(page).get("b"), null);
  assert.equal(query(page).get("t_h"), "700");
  await page.click("#undo");
  assert.equal(query(page).get("t_h"), null);
  assert.equal(await page.inputValue("#n-t_h"), "600");
  assert.ok(await page.locator("#undo").isDisabled());
  await page.keyboard.press("Control+Shift+z");
  assert.equal(query(page).get("t_h"), "700");
  await page.click("#redo");
  assert.equal(query(page).get("b"), "20");
  assert.ok(await page.locator("#redo").isDisabled());

  // Reset names what it discards; keeping changes nothing, discarding goes back to the preset.
  await page.click("#reset");
  await page.waitForSelector("#reset-dialog[open]");
  assert.match(await text(page, "#reset-what"), /You changed T_h = 700 K, b = 20 N·s\/m/);
  assert.deepEqual(await violations(page), [], "axe-core with the reset dialog open");
  await page.locator("#reset-dialog").screenshot({ path: `${SHOTS}/people-reset.png` });
  await page.click("#reset-dialog button[value=keep]");
  assert.equal(query(page).get("t_h"), "700");
  await page.click("#reset");
  await page.click("#reset-confirm");
  await page.waitForFunction(() => new URL(location.href).searchParams.get("t_h") === null);
  assert.equal(query(page).get("b"), null);
  // Undo brings the discarded changes back.
  await page.click("#undo");
  assert.equal(query(page).get("t_h"), "700");
  assert.equal(query(page).get("b"), "20");
  assert.deepEqual(errors, []);
  await page.close();
});

test("compare: A pinned stays as ghosts beside B, with a table of A, B and the difference, in the URL and saved links", async () => {
  const { page, errors } = await app.open("/", DESKTOP);
  await page.click("#pin");
  assert.equal(query(page).get("pin"), "b10b");
  assert.equal(query(page).get("pin_t_h"), "600");
  await type(page, "#n-b_p", "8");
  await page.waitForFunction(() => document.getElementById("status").dataset.state === "stalled");
  await page.waitForSelector("#compare:not([hidden])");
  const rows = await page.locator("#compare-rows tr").evaluateAll((trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
  // First what differs between A and B (the parameter changed), then the engine and its figures.
  assert.deepEqual(rows[0], ["b_p", "0.1 N·s/m", "8 N·s/m", "+7900.0 %"]);
  assert.deepEqual(rows[1], ["Engine", "runs", "stalls", "changed"]);
  const freq = rows.find((r) => r[0] === "Frequency");
  assert.equal(freq[1], "12.870 Hz");
  assert.match(freq[3], /^[+−]\d+\.\d{3} Hz$/);
  const gr = rows.find((r) => r[0] === "Growth rate");
  assert.equal(gr[1], "5.481 1/s");
  assert.ok(gr[2].startsWith("-"), "B decays");
  // A's curves as ghosts, named in the legend.
  assert.match(await text(page, "#locus-legend"), /dashed: A, the pinned configuration/);
  await page.screenshot({ path: `${SHOTS}/people-compare.png`, fullPage: true });
  assert.deepEqual(await violations(page), [], "axe-core while comparing");
  // The URL holds A and B.
  const again = await app.open(page.url(), DESKTOP);
  await again.page.waitForSelector("#compare:not([hidden])");
  assert.equal(await again.page.locator("#compare-rows tr").nth(1).innerText(), "Engine\truns\tstalls\tchanged");
  await again.page.close();
  // So does a saved link.
  await page.click("#save");
  await page.fill("#save-name", "A against B");
  await page.click("#save-submit");
  await page.waitForSelector("#save-done:not([hidden])");
  const link = await page.inputValue("#share-url");
  const record = await (await fetch(`${app.base}/api/configs/${link.split("/").pop()}`)).json();
  assert.equal(record.view.compare.params.b_p, 0.1);
  const opened = await app.open(link, DESKTOP);
  await opened.page.waitForSelector("#compare:not([hidden])");
  await opened.page.close();
  // Unpinning removes A.
  await page.click("#save-close");
  await page.click("#unpin");
  assert.ok(await page.locator("#compare").isHidden());
  assert.equal(query(page).get("pin"), null);
  assert.deepEqual(errors, []);
  await page.close();
});

test("PNG export at the chosen scale, with a caption of the parameters in the image and its text", async () => {
  const { page } = await app.open("/?t_h=500&k_d=650", DESKTOP);
  const chart = await page.locator("#plot-locus").boundingBox();
  for (const scale of ["2", "3"]) {
    await page.selectOption("#png-scale", scale);
    const [dl] = await Promise.all([page.waitForEvent("download"), page.click("[data-plot=locus] [data-kind=png]")]);
    // Named by the plot, the preset and what was changed.
    assert.equal(dl.suggestedFilename(), "stirling-lab-locus-b10b-k_d650Nm-T_h500K.png");
    const png = readFileSync(await dl.path());
    const width = png.readUInt32BE(16);
    assert.ok(Math.abs(width - Math.round(chart.width) * Number(scale)) <= 2 * Number(scale), `${width} px at ${scale}×`);
    const texts = {};
    for (let at = 8; at < png.length;) {
      const n = png.readUInt32BE(at), type = png.toString("latin1", at + 4, at + 8);
      if (type === "iTXt") {
        const body = png.subarray(at + 8, at + 8 + n);
        const key = body.subarray(0, body.indexOf(0)).toString();
        texts[key] = body.subarray(body.indexOf(0) + 5).toString("utf8");
      }
      at += 12 + n;
    }
    assert.equal(texts.Title, "Root locus over T_h");
    assert.match(texts.Description, /^T_h = 500 K, b = 10 N·s\/m, b_p = 0\.1 N·s\/m, k_d = 650 N\/m; every other parameter as the preset B-10B/);
  }
  // CSV unchanged: full precision, a header.
  const [csv] = await Promise.all([page.waitForEvent("download"), page.click("[data-plot=locus] [data-kind=csv]")]);
  const lines = readFileSync(await csv.path(), "utf8").split("\r\n").filter((l) => !l.startsWith("#"));
  // The imaginary parts in the page's unit, as drawn (Im s/2π in Hz).
  assert.match(lines[0], /^t_h_K,re_1_per_s,im_hz_1/);
  await page.close();
});

// ------------------------------------------------------------------ the student on a phone

test("on a phone: the status and the slider in use stay on screen over the plot, no sideways scroll, big tap targets", async () => {
  const { page, errors } = await app.open("/", PHONE);
  assert.ok(await page.evaluate(() => document.documentElement.scrollWidth - innerWidth) <= 1);
  await page.locator("#panel-nyquist").scrollIntoViewIfNeeded();
  const dock = await page.locator("#dock").boundingBox();
  assert.ok(dock && dock.y >= 0 && dock.y + dock.height <= PHONE.height, "the dock is on screen");
  assert.match(await text(page, "#dock-status"), /^RUNNING: T_h = 600 K is above the onset/);
  // The dock's slider moves T_h; the status follows.
  await dragSlider(page, "#dock-range", 0.03, 10);
  await page.waitForFunction(() => document.getElementById("dock-status").dataset.state === "stalled");
  assert.ok(Number(query(page).get("t_h")) < 360);
  // The same value in the dock and the box (each slider's track is its own: the fine band's pixels).
  assert.equal((await text(page, "#dock-value")).split(" ")[0], await page.inputValue("#n-t_h"));
  // The dock does not hide the plot under it.
  const nyq = await page.locator("#plot-nyquist").boundingBox();
  const dock2 = await page.locator("#dock").boundingBox();
  assert.ok(nyq.y >= dock2.y + dock2.height - 1 || nyq.y + nyq.height <= dock2.y + 1 || nyq.height > 2 * dock2.height, "the plot is mostly visible beside the dock");
  await page.screenshot({ path: `${SHOTS}/people-phone-dock.png` });
  // Every control a finger can reach is at least 24 × 24 px.
  await page.click("#all-params summary");
  await page.locator("#sim-more summary").click();
  const small = await page.evaluate(() => [...document.querySelectorAll("button, input, select, summary, a[href], textarea")]
    .filter((e) => e.offsetParent !== null && e.type !== "hidden" && e.type !== "file")
    .map((e) => [e.id || e.textContent.trim().slice(0, 20) || e.tagName, e.getBoundingClientRect()])
    .filter(([, r]) => r.width < 24 || r.height < 24)
    .map(([n, r]) => `${n} ${Math.round(r.width)}×${Math.round(r.height)}`));
  assert.deepEqual(small, []);
  assert.ok(await page.evaluate(() => document.documentElement.scrollWidth - innerWidth) <= 1);
  assert.deepEqual(errors, []);
  await page.close();
});

test("accessibility: Import by keyboard, text for every plot, only status changes announced, distinct names", async () => {
  const { page, errors } = await app.open("/", DESKTOP);
  // Import is a button the keyboard reaches; Enter opens the file chooser.
  // (The chooser is intercepted from before the focus: Playwright turns interception on
  // asynchronously, and a chooser opened before that is the browser's own, unseen.)
  const chooser = page.waitForEvent("filechooser");
  await page.locator("#import").focus();
  assert.equal(await page.evaluate(() => document.activeElement.id), "import");
  await page.keyboard.press("Enter");
  assert.ok(await chooser);
  // Every plot has a text alternative that follows the figures.
  for (const id of ["plot-locus", "plot-mag", "plot-phase", "plot-nyquist", "plot-map", "plot-mc"]) {
    const described = await attr(page, `#${id}`, "aria-describedby");
    assert.ok(described, id);
    assert.equal(await attr(page, `#${id}`, "role"), "img");
  }
  const before = await text(page, "#locus-summary");
  // A drag that does not change whether it runs announces nothing; crossing the onset does.
  await dragSlider(page, "#s-t_h", 0.5, 10);
  assert.equal(await text(page, "#announce"), "");
  assert.notEqual(await text(page, "#locus-summary"), before);
  assert.equal(await page.locator(".readouts [aria-live]").count(), 0, "the readouts are not read out on every step");
  await dragSlider(page, "#s-t_h", 0.03, 10);
  await page.waitForFunction(() => /The engine stalls: T_h = \d+ K is below the onset/.test(document.getElementById("announce").textContent));
  assert.equal(await attr(page, "#announce", "aria-live"), "polite");
  // Buttons have distinct names.
  const names = await page.evaluate(() => [...document.querySelectorAll("button")]
    .filter((b) => b.offsetParent !== null)
    .map((b) => b.getAttribute("aria-label") ?? b.textContent.trim()));
  const dupes = names.filter((n, i) => names.indexOf(n) !== i);
  assert.deepEqual(dupes, []);
  assert.ok(names.includes("Root locus as PNG") && names.includes("Nyquist data as CSV"), names.join(" | "));
  assert.deepEqual(errors, []);
  await page.close();
});

test("axe-core finds nothing on the page in light, dark, on a phone, and on a shared link opened on a phone", async () => {
  const res = await fetch(`${app.base}/api/configs`, {
    method: "POST",
    headers: { "content-type": "application/json" },
    body: JSON.stringify({ name: "Shared with the class", note: "Try b_p = 8.", preset: "b10b", params: { b_p: 3 } }),
  });
  const { url: shared } = await res.json();
  for (const [name, url, viewport, dark] of [
    ["desktop", "/", DESKTOP, false],
    ["desktop-dark", "/", DESKTOP, true],
    ["projector", "/", PROJECTOR, false],
    ["phone", "/", PHONE, false],
    ["phone-dark", "/", PHONE, true],
    ["shared-phone", shared, PHONE, false],
    ["stalled-phone-dark", "/?t_h=340", PHONE, true],
  ]) {
    const { page, errors } = await app.open(url, viewport);
    if (dark) {
      await tool(page, "#theme");
      await page.waitForFunction(() => document.documentElement.dataset.theme === "dark");
    }
    // The lazy panels drawn too.
    // (Scrolled by the page itself: playwright's scrollIntoViewIfNeeded waits for the panel to
    // stop moving, and panels above it still grow while their answers arrive.)
    const show = (sel) => page.evaluate((s) => document.querySelector(s).scrollIntoView({ block: "center" }), sel);
    await show("#panel-map");
    await page.waitForSelector("#plot-map[data-ready]");
    await show("#panel-sim");
    await show("#panel-uncertainty");
    await page.waitForSelector("#tornado .bar");
    await page.evaluate(() => scrollTo(0, 0));
    assert.deepEqual(await violations(page), [], name);
    await page.screenshot({ path: `${SHOTS}/people-${name}.png`, fullPage: true });
    assert.deepEqual(errors, [], name);
    await page.close();
  }
});
