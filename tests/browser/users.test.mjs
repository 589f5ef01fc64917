// The page for its users, round two (issue 24): the printed handout (the PDF read back with
// poppler's tools), the T_h slider near the onset with a mouse, a finger and the keys, Animate
// T_h, the projector view at 1920×1080 and 1280×720, and exports that stand alone.
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { test } from "node:test";
import { sims, suite } from "./harness.mjs";

const app = suite();
const DESKTOP = { width: 1440, height: 900 };
const PROJECTOR = { width: 1920, height: 1080 };
const SMALL_PROJECTOR = { width: 1280, height: 720 };
const PHONE = { width: 390, height: 844 };
const COLD = "/?preset=b10b-cold&t_h=340";

/** A poppler tool's output for a PDF given on its standard input. */
const poppler = (tool, pdf, ...args) => execFileSync(tool, [...args, "-", ...(tool === "pdftotext" ? ["-"] : [])], { input: pdf }).toString();
const pageCount = (pdf) => Number(/Pages:\s+(\d+)/.exec(poppler("pdfinfo", pdf))[1]);
const pageSize = (pdf) => /Page size:\s+([\d.]+) x ([\d.]+)/.exec(poppler("pdfinfo", pdf)).slice(1).map(Number);
/** The images of a PDF, one per line after pdfimages' two head lines. */
const images = (pdf) => poppler("pdfimages", pdf, "-list").trim().split("\n").slice(2);

/** The engine at 700 K pinned as A, then moved to 650 K (B). */
async function pinThenMove(page) {
  await page.click("#pin");
  await page.fill("#n-t_h", "650");
  await page.press("#n-t_h", "Enter");
  await page.waitForFunction(() => new URL(location.href).searchParams.get("t_h") === "650");
}

/** The OS's print dialog cannot open headless: the page's call to print() is counted instead, and
 * the PDF is what Chromium prints (which fires beforeprint and afterprint as a real print does). */
async function printed(page, options) {
  await page.evaluate(() => {
    window.__prints = 0;
    window.print = () => {
      window.__prints += 1;
    };
  });
  await page.click("#print");
  await page.waitForFunction(() => window.__prints > 0, null, { timeout: 60_000 });
  return page.pdf({ format: "A4", printBackground: true, ...options });
}

test("the Print button computes every panel first; the handout prints each chart at the printed size, captioned, and no control", async () => {
  // Not scrolled: the design map, the time domain, the sensitivities and the Monte Carlo have
  // never been near the screen.
  const { page, errors } = await app.open(COLD, DESKTOP);
  const pdf = await printed(page);
  const text = poppler("pdftotext", pdf).replace(/\s+/g, " ");
  // Each plot's caption names its parameters.
  for (const title of ["Root locus over T_h", "Bode plot of L(jω)", "Nyquist plot of L(jω)", "Design map T_h × b_p", "x(t) and y(t), nonlinear"]) {
    assert.ok(text.includes(`${title}: T_h = 340 K, b = 10 N·s/m, b_p = 0.1 N·s/m; every other parameter as the preset B-10B too cold`), `${title} captioned`);
  }
  // What waited for the screen was computed: the map's summary, the simulation's, the tornado's.
  assert.match(text, /Design map of T_h \(290 to 1500 K\) against b_p \(0 to 20 N·s\/m\): the engine runs in \d+ % of it/);
  assert.match(text, /The simulated engine stalls/);
  assert.match(text, /One per cent more T_k moves the onset T_h by 1 %/);
  assert.match(text, /\d+ of 10000 engines drawn run at T_h = 340\.0 K/);
  // What is only run on request says so in one line each; nothing asks to press a button.
  for (const s of ["Power against load: not run for this handout.", "Fit to measurements: not run for this handout.", "Design to requirements: not run for this handout."]) {
    assert.ok(text.includes(s), s);
  }
  for (const control of ["press Sweep", "Sweep load", "Animate T_h", "Fit to dominant poles", "PNG", "CSV", "Leave presentation", "Present live", "Save & share"]) {
    assert.ok(!text.includes(control), `${control} is not printed`);
  }
  // The parameters and the load, listed.
  // (340 K is the preset's own T_h: not a change.)
  for (const s of ["T_h = 340 K", "m_d = 75 g", "the engine without load"]) assert.ok(text.includes(s), s);
  assert.ok(!text.includes("(changed)"), "nothing is changed from the preset");
  // Every chart drawn shown is an image on paper (the locus, two Bode halves, Nyquist, the map,
  // the traces, the PV diagram, the Monte Carlo histogram), A4 portrait.
  assert.ok(images(pdf).length >= 8, `${images(pdf).length} images`);
  const [w, h] = pageSize(pdf);
  assert.ok(Math.abs(w - 595.9) < 1 && Math.abs(h - 842.9) < 1, `${w} × ${h} pt`);
  assert.ok(pageCount(pdf) >= 3 && pageCount(pdf) <= 7, `${pageCount(pdf)} pages`);
  // After the print the page is as it was: no image, no note, the plots on screen.
  assert.equal(await page.locator(".print-img, .print-unrun, .print-caption, .printed, .print-skip").count(), 0);
  assert.ok(await page.locator("#plot-locus canvas").first().isVisible());
  assert.deepEqual(errors, []);
  await page.close();
});

test("landscape holds too: two columns of panels on A4 turned, every chart an image", async () => {
  const { page, errors } = await app.open(COLD, DESKTOP);
  const pdf = await printed(page, { landscape: true });
  const [w, h] = pageSize(pdf);
  assert.ok(w > h, `${w} × ${h} pt`);
  assert.ok(images(pdf).length >= 8);
  assert.ok(pageCount(pdf) <= 6, `${pageCount(pdf)} pages`);
  assert.deepEqual(errors, []);
  await page.close();
});

/** The browser's own print (its menu, without the Print button): the events are the browser's;
 * what they leave on the page is read between them. */
const betweenPrintEvents = (page) => page.evaluate(async () => {
  dispatchEvent(new Event("beforeprint"));
  const img = document.querySelector("#plot-locus .print-img");
  await img.decode();
  const out = {
    src: img.src,
    size: [img.naturalWidth, img.naturalHeight],
    notes: [...document.querySelectorAll(".print-unrun")].map((x) => x.textContent),
    theme: document.documentElement.dataset.theme,
  };
  dispatchEvent(new Event("afterprint"));
  return out;
});

test("printed from a dark 1920 px screen the charts are drawn for paper, and the browser's own print states what was never run", async () => {
  const { page: light } = await app.open(COLD, PROJECTOR);
  const paper = await betweenPrintEvents(light);
  await light.close();
  const { page, errors } = await app.open(COLD, PROJECTOR);
  await page.click("#theme");
  const seen = await betweenPrintEvents(page);
  // The screen stays dark; the chart is drawn at the printed size (640 × 300 CSS px, twice as
  // fine) in the light palette: the very image a light screen prints.
  assert.equal(seen.theme, "dark");
  assert.deepEqual(seen.size, [1280, 600]);
  assert.ok(seen.src === paper.src, "the dark screen prints what the light one does");
  for (const s of ["Design map: not run for this handout.", "Time domain: the nonlinear engine starting: not run for this handout.", "Power against load: not run for this handout."]) {
    assert.ok(seen.notes.includes(s), `${s} in ${seen.notes}`);
  }
  const text = poppler("pdftotext", await page.pdf({ format: "A4" })).replace(/\s+/g, " ");
  assert.ok(text.includes("Root locus over T_h: T_h = 340 K"));
  assert.ok(text.includes("Design map: not run for this handout."));
  // The page's own text and marks are ink on paper too, and the marks and bars (backgrounds)
  // print without the browser's "background graphics".
  await page.emulateMedia({ media: "print" });
  const ink = await page.evaluate(() => ({
    heading: getComputedStyle(document.getElementById("locus-title")).color,
    value: getComputedStyle(document.getElementById("r-frequency")).color,
    mark: getComputedStyle(document.querySelector("#locus-legend .mark")).printColorAdjust,
  }));
  await page.emulateMedia({ media: "screen" });
  assert.deepEqual(ink, { heading: "rgb(0, 0, 0)", value: "rgb(0, 0, 0)", mark: "exact" });
  assert.deepEqual(errors, []);
  await page.close();
});

test("the T_h slider moves at most 1 K a pixel near the onset, with a mouse and with a finger, and 1 K a key press", async () => {
  for (const [viewport, device] of [[DESKTOP, {}], [PHONE, { isMobile: true, hasTouch: true }]]) {
    const { page, errors } = await app.open("/?preset=b10b-cold&t_h=355", viewport, "local", device);
    const range = page.locator("#s-t_h");
    await range.scrollIntoViewIfNeeded();
    const box = await range.boundingBox();
    const { value, max } = await range.evaluate((e) => ({ value: Number(e.value), max: Number(e.max) }));
    const y = box.y + box.height / 2;
    const x0 = box.x + 8 + (value / max) * (box.width - 16);
    const values = [];
    const cdp = device.hasTouch ? await page.context().newCDPSession(page) : null;
    const touch = (type, x) => cdp.send("Input.dispatchTouchEvent", { type, touchPoints: type === "touchEnd" ? [] : [{ x, y }] });
    if (cdp) await touch("touchStart", x0);
    else {
      await page.mouse.move(x0, y);
      await page.mouse.down();
    }
    for (let i = 1; i <= 20; i++) {
      if (cdp) await touch("touchMove", x0 + i);
      else await page.mouse.move(x0 + i, y);
      await page.waitForTimeout(20);
      values.push(Number(await page.inputValue("#n-t_h")));
    }
    if (cdp) await touch("touchEnd");
    else await page.mouse.up();
    // A finger takes the thumb once it has moved past the browser's touch slop; from there the
    // thumb is under it. Every pixel after is 1 K at most, and 20 px of travel 20 K at most.
    const moving = values.findIndex((v) => v !== 355);
    const steps = values.slice(moving + 1).map((v, i) => v - values[moving + i]);
    assert.ok(moving >= 0 && steps.every((s) => s >= 0 && s <= 1), `${viewport.width} px: ${values.join(" ")}`);
    assert.ok(device.hasTouch || moving <= 1, `a mouse moves it at once: ${values.join(" ")}`);
    assert.ok(values.at(-1) > 360 && values.at(-1) <= 375, `${viewport.width} px: 20 px from 355 K went to ${values.at(-1)} K`);
    // The band is drawn and said.
    assert.match(await page.locator("#sliders .fine .label").innerText(), /fine near the onset \(360 K\): 1 K a pixel from \d+ to \d+ K/);
    // The keys: 1 K, 10 K with Page Up; the screen reader hears the value, not the track's position.
    await range.focus();
    const before = Number(await page.inputValue("#n-t_h"));
    await page.keyboard.press("ArrowRight");
    await page.waitForFunction((v) => Number(document.getElementById("n-t_h").value) === v, before + 1);
    await page.keyboard.press("PageUp");
    await page.waitForFunction((v) => Number(document.getElementById("n-t_h").value) === v, before + 11);
    assert.equal(await range.getAttribute("aria-valuetext"), `${before + 11} K`);
    assert.deepEqual(errors, []);
    await page.close();
  }
});

test("Animate T_h sweeps through the onset: the poles cross, the badge changes, Stop ends it and Undo takes it all back", async () => {
  const { page, errors } = await app.open(COLD, DESKTOP);
  await page.selectOption("#animate-speed", "50");
  await page.click("#animate-run");
  assert.equal(await page.locator("#animate-run").getAttribute("aria-pressed"), "true");
  // From 340 K (below the onset at 360 K) upwards: it starts…
  await page.waitForFunction(() => document.getElementById("status").dataset.state === "running", null, { timeout: 10_000 });
  // …and, turned at onset + 30 K, stalls again on the way back.
  await page.waitForFunction(() => Number(document.getElementById("n-t_h").value) > 385, null, { timeout: 10_000 });
  await page.waitForFunction(() => document.getElementById("status").dataset.state === "stalled", null, { timeout: 10_000 });
  const lowest = Number(await page.inputValue("#n-t_h"));
  assert.ok(lowest >= 330 && lowest < 360, `${lowest} K`);
  await page.click("#animate-run");
  assert.equal(await page.locator("#animate-run").getAttribute("aria-pressed"), "false");
  const stopped = await page.inputValue("#n-t_h");
  await page.waitForTimeout(300);
  assert.equal(await page.inputValue("#n-t_h"), stopped, "stopped");
  // One step of history: Undo brings back 340 K.
  await page.click("#undo");
  await page.waitForFunction(() => document.getElementById("n-t_h").value === "340");
  assert.deepEqual(errors, []);
  await page.close();
});

test("the projector view: every text at 24 px or more at 1920×1080, on one screen at 1920×1080 and 1280×720, the locus on the dominant poles, Present live inside", async () => {
  for (const viewport of [PROJECTOR, SMALL_PROJECTOR]) {
    const { page, errors } = await app.open(COLD, viewport);
    await page.click("#present");
    await page.waitForFunction(() => document.body.classList.contains("presenting"));
    await page.waitForTimeout(500);
    const seen = await page.evaluate(() => {
      const texts = [];
      for (const el of document.querySelectorAll("body *")) {
        if (!el.checkVisibility?.() || ![...el.childNodes].some((n) => n.nodeType === 3 && n.textContent.trim())) continue;
        const r = el.getBoundingClientRect();
        if (r.width && r.height) texts.push({ px: parseFloat(getComputedStyle(el).fontSize), bottom: r.bottom, right: r.right, what: el.textContent.trim().slice(0, 30) });
      }
      return { texts, scroll: [document.documentElement.scrollHeight, document.documentElement.scrollWidth], plotFont: Number(document.body.dataset.plotFont) };
    });
    const least = viewport.width === 1920 ? 24 : 16;
    const small = seen.texts.filter((t) => t.px < least);
    assert.deepEqual(small.map((t) => `${t.px} ${t.what}`), [], `${viewport.width}: text under ${least} px`);
    assert.ok(seen.plotFont >= least, `the plots' text ${seen.plotFont} px`);
    // On one screen: nothing below or beside it.
    const off = seen.texts.filter((t) => t.bottom > viewport.height + 1 || t.right > viewport.width + 1);
    assert.deepEqual(off.map((t) => t.what), [], `${viewport.width}: off screen`);
    assert.ok(seen.scroll[0] <= viewport.height && seen.scroll[1] <= viewport.width, `${seen.scroll}`);
    // The sliders, the badge with its reason and the locus zoomed to its dominant poles are there.
    assert.ok(await page.locator("#s-t_h").isVisible());
    assert.match(await page.locator("#status .why").innerText(), /below the onset 360 K/);
    assert.ok(await page.locator("#present-bar-live").isVisible());
    // Every label on the locus clear of the marks, in the projector's large text.
    assert.equal(await page.locator("#plot-locus").getAttribute("data-clashes"), "0");
    // The time domain large beside the locus: its plots stacked, still one screen.
    await page.check("#present-traces");
    await page.waitForFunction(() => document.getElementById("panel-sim").classList.contains("shown"));
    await page.waitForTimeout(500);
    const sim = await page.evaluate(() => ({
      scroll: document.documentElement.scrollHeight,
      traces: document.getElementById("plot-traces").getBoundingClientRect().toJSON(),
      pv: document.getElementById("plot-pv").getBoundingClientRect().toJSON(),
    }));
    assert.ok(sim.scroll <= viewport.height, `${viewport.width}: ${sim.scroll} px tall with the time domain`);
    for (const r of [sim.traces, sim.pv]) assert.ok(r.width > viewport.width / 4 && r.height > 80 && r.bottom <= viewport.height, JSON.stringify(r));
    assert.deepEqual(errors, []);
    await page.close();
  }
});

test("a PNG carries its key and caption; a CSV its head, A's rows when pinned, the page's unit and the crossings; file names say what they are of", async () => {
  const { page, errors } = await app.open("/?preset=b10b&t_h=700", DESKTOP);
  await pinThenMove(page);
  const [csv] = await Promise.all([page.waitForEvent("download"), page.click("[data-plot=locus] [data-kind=csv]")]);
  assert.equal(csv.suggestedFilename(), "stirling-lab-locus-b10b-T_h650K.csv");
  const lines = (await (await import("node:fs")).promises.readFile(await csv.path(), "utf8")).trim().split("\r\n");
  const head = lines.filter((l) => l.startsWith("#"));
  assert.equal(head[0], "# Root locus over T_h");
  assert.match(head[1], /^# T_h = 650 K, .*every other parameter as the preset B-10B at 600 K — stirling-lab /);
  assert.ok(head.some((l) => /^# parameters: .*; t_h=650 K;/.test(l)));
  assert.ok(head.some((l) => l === "# frequency unit: hz"));
  assert.ok(head.some((l) => /^# A \(pinned\): preset b10b; .*t_h=700/.test(l)));
  // The crossing at the onset (360 K), its frequency in Hz as the page shows it.
  const cross = head.find((l) => l.startsWith("# B: a pair crosses into the right half-plane at t_h = "));
  assert.ok(cross, head.join("\n"));
  const [at, f] = /t_h = ([\d.]+), f_hz = ([\d.]+)/.exec(cross).slice(1).map(Number);
  assert.ok(Math.abs(at - 360) < 1 && f > 13 && f < 14.5, cross);
  const table = lines.filter((l) => !l.startsWith("#"));
  assert.match(table[0], /^config,t_h_K,re_1_per_s,im_hz_1,/);
  assert.ok(table.some((l) => l.startsWith("A,")) && table.some((l) => l.startsWith("B,")));
  // The PNG: the key's words are in its image (drawn) — here its size grows by the key's lines.
  const [png] = await Promise.all([page.waitForEvent("download"), page.click("[data-plot=locus] [data-kind=png]")]);
  assert.equal(png.suggestedFilename(), "stirling-lab-locus-b10b-T_h650K.png");
  const bytes = await (await import("node:fs")).promises.readFile(await png.path());
  const height = bytes.readUInt32BE(20), plot = await page.locator("#plot-locus").evaluate((e) => e.clientHeight);
  const scale = Number(await page.inputValue("#png-scale"));
  // Title, plot, four lines of key at least (×, □, ●, A's dashes) and the caption.
  assert.ok(height >= scale * (30 + plot + 4 * 17), `${height} px for a ${plot} px plot`);
  // What is run only on request says so instead of giving an empty file.
  let downloads = 0;
  page.on("download", () => downloads++);
  await page.click('[data-plot="load"] [data-kind="csv"]');
  await page.waitForFunction(() => document.querySelector('[data-plot="load"] .export-note')?.textContent === "Nothing to export yet: run it first.");
  assert.equal(downloads, 0);
  assert.deepEqual(errors, []);
  await page.close();
});

test("the engineer's terms: the single changes that start the cold B-10B, smallest first, the rest never in their range; a click applies one and Undo takes it back", async () => {
  const { page, errors } = await app.open(COLD, DESKTOP);
  await page.locator("#panel-uncertainty").scrollIntoViewIfNeeded();
  await page.waitForSelector("#flips .flip");
  assert.equal(await page.locator("#flips-title").innerText(), "What starts it at T_h = 340 K, one change at a time");
  const rows = await page.locator("#flips .flip").allInnerTexts();
  // Issue 24's numbers, read off the root loci by hand: T_k −5.6 %, A +12.5 %, k_d −32 %, A_r −35 %,
  // m_d +36 %, P_0 +45 %; T_h itself starts it at the onset.
  for (const s of ["T_k = 272.1 K (−5.6 %)", "T_h = 360 K (+5.9 %)", "A = 11.25 cm² (+12.5 %)", "k_d = 422.6 N/m (−31.7 %)", "A_r = 1.023 cm² (−35.3 %)", "m_d = 101.9 g (+35.9 %)", "P_0 = 147.4 kPa (+45.5 %)"]) {
    assert.ok(rows.includes(s), `${s} in ${rows}`);
  }
  const pcts = rows.map((r) => Math.abs(Number(/\(([−+])([\d.]+) %\)/.exec(r)[2])));
  assert.deepEqual(pcts, [...pcts].sort((a, b) => a - b), "smallest change first");
  assert.equal(await page.locator("#flips .never").innerText(), "Never in its range: b, b_d, b_p, k_p, m_p, V_h0.");
  // Each says on which side it starts: below the critical T_k, above the onset.
  assert.match(await page.locator("#flips .flip[data-param=t_k]").getAttribute("title"), /the engine starts below T_k = 272\.1 K/);
  assert.match(await page.locator("#flips .flip[data-param=t_h]").getAttribute("title"), /the engine starts above T_h = 360 K/);
  // The bars say what they are: per cent of the onset per per cent of the parameter.
  assert.match(await page.locator("#tornado .bar[data-param=t_k] .val").innerText(), /^\+1 %\/%$/);
  // Applied: the engine runs; Undo: it is stalled again, T_k as it was.
  await page.click("#flips .flip[data-param=t_k]");
  await page.waitForFunction(() => document.getElementById("status").dataset.state === "running");
  // Just past the critical value, on the side that runs (the step of T_k's range beyond it).
  const critical = Number(await page.locator("#flips .flip[data-param=t_k]").getAttribute("data-value"));
  const applied = Number(await page.inputValue("#p-t_k"));
  assert.ok(applied < critical && critical - applied <= 0.1 + 1e-9, `${applied} K against ${critical} K`);
  await page.click("#undo");
  await page.waitForFunction(() => document.getElementById("status").dataset.state === "stalled");
  assert.equal(await page.inputValue("#p-t_k"), "288.15");
  assert.deepEqual(errors, []);
  await page.close();
});

// ------------------------------------------------------------------ words that agree

test("words that agree: the preset's words qualified once changed, the badge's numbers as the readouts', above and below never the same number", async () => {
  const { page, errors } = await app.open("/?preset=b10b-cold&t_h=700", DESKTOP);
  assert.equal(await page.locator("#status").getAttribute("data-state"), "running");
  assert.match(await page.locator("#preset-summary").innerText(), /^As preset, before your changes: Below the 360 K onset/);
  await page.close();
  // At 345 K the badge names the critical b; the readout writes the same number.
  const cold = await app.open("/?preset=b10b-cold&t_h=345", DESKTOP);
  const why = await cold.page.locator("#status .why").innerText();
  const critical = /b = 10 N·s\/m is above the critical ([\d.]+) N·s\/m/.exec(why)?.[1];
  assert.ok(critical, why);
  assert.equal((await cold.page.locator("#r-b").innerText()).split(" ")[0], critical);
  await cold.page.close();
  // A hair above the onset: the two numbers are written with the digits that tell them apart.
  const onset = (await (await fetch(`${app.base}/api/analysis`, { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify({ preset: "b10b" }) })).json()).onset_t_h_k;
  const t = Number((onset + 0.02).toFixed(2));
  const near = await app.open(`/?preset=b10b&t_h=${t}`, DESKTOP);
  const words = await near.page.locator("#status .why").innerText();
  const [, a, b] = /T_h = ([\d.]+) K is above the onset ([\d.]+) K/.exec(words) ?? [];
  assert.ok(a && b && a !== b && Number(a) > Number(b), words);
  assert.deepEqual([...errors, ...near.errors], []);
  await near.page.close();
});

test("every readout is explained on hover (its title) and on a tap or click of its ?", async () => {
  const { page, errors } = await app.open(COLD, PHONE, "local", { isMobile: true, hasTouch: true });
  // The simulation and the harmonic balance run once the time domain comes near the screen, and
  // grow its panel as they land (by some 120 px on the phone): a tap then would hit what was under
  // the ? a moment before. They are brought in and drawn before the first tap.
  await page.locator("#panel-sim").evaluate((e) => e.scrollIntoView());
  await sims(page);
  await page.waitForFunction(() => document.getElementById("hb-note").dataset.state);
  // The ten readouts under the badge and the time domain's twelve.
  const ids = await page.locator(".readouts .numbers dd, #sim-numbers dd").evaluateAll((dds) => dds.map((d) => d.id));
  assert.equal(ids.length, 22);
  for (const id of ids) {
    const dt = page.locator(`.numbers div:has(#${id}) dt`);
    // In the middle of the screen: not under the phone's dock (pinned at the top), whatever the
    // panels above it do meanwhile.
    await dt.evaluate((e) => e.scrollIntoView({ block: "center" }));
    assert.ok(((await dt.getAttribute("title")) ?? "").length > 40, `${id} has a title`);
    const q = dt.locator("button.explain-q");
    const box = await q.boundingBox();
    assert.ok(box.width >= 24 && box.height >= 24, `${id}: its ? is a tap target`);
    await q.tap();
    const pop = page.locator(`#${await q.getAttribute("popovertarget")}`);
    await pop.waitFor({ state: "visible" });
    assert.equal((await pop.innerText()).trim(), (await dt.getAttribute("title")).trim());
    await page.keyboard.press("Escape");
    await pop.waitFor({ state: "hidden" });
  }
  assert.match(await page.locator("#ex-nyquist").textContent(), /Z = N \+ P/);
  assert.deepEqual(errors, []);
  await page.close();
});

// ------------------------------------------------------------------ the smaller items

test("the phone's first screen shows the engine's state before the toolbar, which waits behind More", async () => {
  const { page, errors } = await app.open(COLD, PHONE, "local", { isMobile: true, hasTouch: true });
  const badge = await page.locator("#status").boundingBox();
  assert.ok(badge.y + badge.height <= PHONE.height, `the badge ends at ${badge.y + badge.height} px`);
  assert.ok(await page.locator("#dock-status").isVisible());
  assert.ok(await page.locator("#save").isHidden(), "the toolbar's groups wait behind More");
  await page.locator("#tools").tap();
  assert.equal(await page.locator("#tools").getAttribute("aria-expanded"), "true");
  assert.ok(await page.locator("#save").isVisible());
  assert.ok(await page.evaluate(() => document.documentElement.scrollWidth - innerWidth) <= 1);
  assert.deepEqual(errors, []);
  await page.close();
});

test("on the desktop the badge's words stay at the top once it scrolls away; the uncertainty panel fits 1280–1440 px", async () => {
  for (const width of [1280, 1366, 1440]) {
    const { page, errors } = await app.open(COLD, { width, height: 900 });
    assert.ok(await page.locator("#dock").isHidden(), "with the badge in view, no strip");
    await page.locator("#panel-uncertainty").scrollIntoViewIfNeeded();
    await page.waitForSelector("#tornado .bar");
    await page.waitForFunction(() => document.body.hasAttribute("data-badge-out"));
    const strip = await page.locator("#dock").boundingBox();
    assert.ok(strip && strip.y === 0 && strip.height < 60, JSON.stringify(strip));
    assert.match(await page.locator("#dock-status").innerText(), /^STALLED: T_h = 340 K is below the onset 360 K/);
    assert.ok(await page.locator("#dock-range").isHidden(), "the sliders stay in their own column");
    assert.ok(await page.evaluate(() => document.documentElement.scrollWidth - innerWidth) <= 0, `${width}: no sideways scroll`);
    // The tornado's CSV button beside its figure buttons, not on them.
    const csv = await page.locator('[data-plot="tornado"] button').boundingBox();
    for (const id of await page.locator("#panel-tornado .seg button").evaluateAll((bs) => bs.map((b) => b.id))) {
      const b = await page.locator(`#${id}`).boundingBox();
      const apart = csv.x >= b.x + b.width || csv.x + csv.width <= b.x || csv.y >= b.y + b.height || csv.y + csv.height <= b.y;
      assert.ok(apart, `${width}: CSV on ${id}`);
    }
    assert.deepEqual(errors, []);
    await page.close();
  }
});

test("A against B names the parameters that changed; the ζ labels never pile up; the Monte Carlo cloud shows through the squares", async () => {
  const { page, errors } = await app.open("/?preset=b10b&t_h=700&mc=k_d:0.05&mc_n=2000", DESKTOP);
  await pinThenMove(page);
  await page.waitForSelector("#compare:not([hidden])");
  const rows = await page.locator("#compare-rows tr").allInnerTexts();
  assert.ok(rows.some((r) => /^T_h\s+700 K\s+650 K\s+−7\.1 %$/.test(r)), rows.join(" | "));
  // The ζ grid's labels: none on another.
  await page.click("#locus-grid");
  const boxes = (await page.locator("#plot-locus").getAttribute("data-zeta-labels")).split(",").map((b) => b.split(" ").map(Number));
  assert.ok(boxes.length >= 3);
  for (let i = 0; i < boxes.length; i++) for (let j = i + 1; j < boxes.length; j++) {
    const [a, b] = [boxes[i], boxes[j]];
    assert.ok(a[2] <= b[0] || b[2] <= a[0] || a[3] <= b[1] || b[3] <= a[1], `ζ labels ${i} and ${j} overlap`);
  }
  // With the Monte Carlo's engines on the locus the squares are hollow.
  await page.locator("#panel-uncertainty").scrollIntoViewIfNeeded();
  await page.waitForFunction(() => Number(document.getElementById("plot-locus").dataset.cloud) > 0, null, { timeout: 20_000 });
  await page.locator("#panel-locus").scrollIntoViewIfNeeded();
  await page.waitForFunction(() => document.getElementById("plot-locus").dataset.squares === "hollow");
  assert.deepEqual(errors, []);
  await page.close();
});

test("Ctrl+Z on a slider undoes and leaves the focus on the slider", async () => {
  const { page, errors } = await app.open("/", DESKTOP);
  await page.fill("#n-b", "20");
  await page.press("#n-b", "Enter");
  await page.waitForFunction(() => new URL(location.href).searchParams.get("b") === "20");
  await page.locator("#s-b_p").focus();
  await page.keyboard.press("Control+z");
  await page.waitForFunction(() => document.getElementById("n-b").value === "10");
  assert.equal(await page.evaluate(() => document.activeElement.id), "s-b_p");
  assert.deepEqual(errors, []);
  await page.close();
});
