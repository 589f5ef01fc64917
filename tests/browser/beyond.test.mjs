// Beyond the linear paper, in a real Chromium against a real server: the time-domain view, the
// load sweep, the fit form, the design map's axes, every view in the URL and in a saved link,
// PNG/CSV export and configuration export/import.
import assert from "node:assert/strict";
import { mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { test } from "node:test";
import { MODES, redraws, sims, suite } from "./harness.mjs";

const SHOTS = "target/browser";
mkdirSync(SHOTS, { recursive: true });

const app = suite();

const text = (page, sel) => page.locator(sel).innerText();
const query = (page) => new URL(page.url()).searchParams;

async function download(page, click) {
  const [d] = await Promise.all([page.waitForEvent("download"), click()]);
  return { name: d.suggestedFilename(), body: readFileSync(await d.path()) };
}

for (const mode of MODES) {
  /** The page in this mode, its time-domain panel on screen (it is computed there) and drawn. */
  async function open(url, viewport) {
    const opened = await app.open(url, viewport, mode);
    await opened.page.locator("section.sim").scrollIntoViewIfNeeded();
    await sims(opened.page);
    return opened;
  }

  test(`[${mode}] the time-domain view: the start-up follows the linear model, then a limit cycle with power`, async () => {
    const { page, errors } = await open(`${app.base}/?sim_b_load=2&sim_duration_s=3`);
    assert.equal(await text(page, "#sim-status"), "limit cycle reached");
    // "5.482 1/s (linear 5.481, off by 0.0011 %)": the numbers within 2 % and 1 %.
    const off = (s) => Number(/off by ([\d.]+) %/.exec(s)[1]);
    assert.ok(off(await text(page, "#s-growth")) < 2);
    assert.ok(off(await text(page, "#s-freq")) < 1);
    assert.match(await text(page, "#s-load"), /W$/);
    assert.match(await text(page, "#s-bmax"), /6\.604/);
    // The linear power at a stroke the user picks.
    const n = await sims(page);
    await page.fill("#lin-y", "4");
    await page.press("#lin-y", "Enter");
    await sims(page, n + 1);
    assert.match(await text(page, "#s-plin"), /W at 4\.00 mm; matched b_load = /);
    assert.equal(query(page).get("lin_y"), "0.004");
    for (const id of ["plot-traces", "plot-pv"]) {
      assert.equal(await page.locator(`#${id}`).getAttribute("data-ready"), "true", id);
    }
    // The old link's sim_b_load opened as a damper: the load box drives a new run and the URL.
    assert.equal(await page.inputValue("#load-kind"), "damper");
    assert.equal(query(page).get("sim_b_load"), null);
    const before = await sims(page);
    await page.fill("#load-b_load", "4");
    await page.press("#load-b_load", "Enter");
    await sims(page, before + 1);
    assert.equal(query(page).get("load_kind"), "damper");
    assert.equal(query(page).get("load_b_load"), "4");
    // A stalled preset decays, in words.
    await page.selectOption("#preset", "b10b-cold");
    await page.waitForFunction(() => /stalls/.test(document.getElementById("sim-status").textContent));
    await page.locator(".sim").screenshot({ path: `${SHOTS}/${mode}-time-domain.png` });
    assert.deepEqual(errors, []);
    await page.close();
  });

  test(`[${mode}] sweeping the load finds the maximum-power point; a click uses that load`, async () => {
    const { page, errors } = await open(`${app.base}/`);
    await page.click("#sweep-run");
    await page.waitForFunction(() => document.getElementById("plot-load").dataset.ready === "true");
    assert.match(await text(page, "#sweep-note"), /Most power into the load: [\d.]+ W at b_load = [\d.]+ N·s\/m/);
    await page.locator("#plot-load").scrollIntoViewIfNeeded();
    const box = await page.locator("#plot-load .u-over").boundingBox();
    const before = await sims(page);
    await page.mouse.move(box.x + box.width * 0.45, box.y + box.height / 2);
    await page.mouse.click(box.x + box.width * 0.45, box.y + box.height / 2);
    await sims(page, before + 1);
    const clicked = Number(query(page).get("load_b_load"));
    assert.ok(clicked > 0, "the clicked load is in the URL");
    assert.equal(query(page).get("load_kind"), "damper", "the bare engine's sweep is of a damper, which it gets");
    assert.equal(Number(await page.inputValue("#load-b_load")), clicked);
    // The sweep is over the load, so choosing a load leaves it current; changing the engine does not.
    assert.doesNotMatch(await text(page, "#sweep-note"), /sweep again/);
    await page.fill("#n-t_h", "700");
    await page.press("#n-t_h", "Enter");
    await page.waitForFunction(() => /sweep again/.test(document.getElementById("sweep-note").textContent));
    await page.locator("#panel-load").screenshot({ path: `${SHOTS}/${mode}-load-sweep.png` });
    assert.deepEqual(errors, []);
    await page.close();
  });

  test(`[${mode}] fit to measurements: the form is in the URL, the fit says what it can identify, Use applies it`, async () => {
    const { page, errors } = await open(`${app.base}/?k_d=680&k_p=1050`);
    for (const n of ["k_d", "k_p"]) await page.check(`#fit-u-${n}`);
    await page.fill("#fit-t-onset_t_h_k", "360");
    await page.press("#fit-t-onset_t_h_k", "Tab");
    await page.fill("#fit-t-frequency_hz", "12.87");
    await page.press("#fit-t-frequency_hz", "Tab");
    assert.equal(query(page).get("fit"), "k_d,k_p");
    assert.equal(query(page).get("fit_onset_t_h_k"), "360");
    await page.click("#fit-run");
    await page.waitForSelector("#fit-result:not([hidden])");
    assert.match(await text(page, "#fit-message"), /Every target is met/);
    assert.equal(await page.locator("#fit-residuals tr").count(), 2);
    const n = await redraws(page);
    await page.click("#fit-apply");
    await redraws(page, n + 1);
    assert.equal(await text(page, "#r-frequency"), "12.87 Hz");
    assert.equal(await text(page, "#r-onset"), "360.0 K");
    // One target, two unknowns: said plainly.
    await page.fill("#fit-t-onset_t_h_k", "");
    await page.press("#fit-t-onset_t_h_k", "Tab");
    await page.click("#fit-run");
    await page.waitForFunction(() => /cannot identify/.test(document.getElementById("fit-message").textContent));
    // Nothing ticked: the server's named error.
    for (const n of ["k_d", "k_p"]) await page.uncheck(`#fit-u-${n}`);
    await page.click("#fit-run");
    await page.waitForSelector("#fit-error:not([hidden])");
    assert.match(await text(page, "#fit-error"), /fit\.unknowns/);
    await page.locator(".fit").screenshot({ path: `${SHOTS}/${mode}-fit.png` });
    // The one 422 asked for above is the browser's only complaint.
    assert.deepEqual(errors.filter((e) => !/status of 422/.test(e)), []);
    await page.close();
  });

  test(`[${mode}] the design map takes any two parameters, keeps them in the URL, and a click sets both`, async () => {
    const { page, errors } = await open(`${app.base}/`);
    await page.locator("#plot-map").scrollIntoViewIfNeeded();
    await page.waitForFunction(() => document.getElementById("plot-map").dataset.axes === "t_h×b_p");
    await page.selectOption("#map-x", "k_d");
    await page.waitForFunction(() => document.getElementById("plot-map").dataset.axes === "k_d×b_p");
    assert.equal(query(page).get("map_x"), "k_d");
    const box = await page.locator("#plot-map .u-over").boundingBox();
    const n = await redraws(page);
    await page.mouse.click(box.x + box.width * 0.3, box.y + box.height * 0.5);
    await redraws(page, n + 1);
    assert.ok(query(page).has("k_d") && query(page).has("b_p"), page.url());
    // Coloured by frequency instead of growth: in the URL, the map redrawn.
    const before = await page.locator("#plot-map canvas").screenshot();
    await page.click("#map-frequency");
    assert.equal(query(page).get("map_color"), "frequency");
    assert.notDeepEqual(await page.locator("#plot-map canvas").screenshot(), before);
    // The same axis on both sides swaps them.
    await page.selectOption("#map-y", "k_d");
    assert.equal(query(page).get("map_y"), "k_d");
    assert.equal(query(page).get("map_x"), "b_p");
    await page.locator("#panel-map").screenshot({ path: `${SHOTS}/${mode}-design-map-axes.png` });
    assert.deepEqual(errors, []);
    await page.close();
  });

  test(`[${mode}] every view travels in a saved link`, async () => {
    const url = `${app.base}/?sim_b_load=2.5&map_x=k_p&map_y=b&fit=k_d,b_d&fit_frequency_hz=13&locus=b`;
    const { page, errors } = await open(url);
    await page.click("#save");
    await page.fill("#save-name", "all views");
    await page.click("#save-submit");
    await page.waitForSelector("#save-done:not([hidden])");
    const link = await page.inputValue("#share-url");
    await page.close();
    const { page: p2, errors: e2 } = await open(link);
    assert.equal(await p2.inputValue("#load-b_load"), "2.5");
    assert.equal(await p2.inputValue("#map-x"), "k_p");
    assert.equal(await p2.inputValue("#map-y"), "b");
    assert.equal(await p2.inputValue("#locus-param"), "b");
    assert.ok(await p2.isChecked("#fit-u-b_d"));
    assert.equal(await p2.inputValue("#fit-t-frequency_hz"), "13");
    const rest = new URL(p2.url()).searchParams;
    rest.delete("compute");
    assert.equal(rest.toString(), "", "nothing differs from the record");
    assert.match(await text(p2, "#saved-banner"), /^Saved configuration/);
    assert.deepEqual([...errors, ...e2], []);
    await p2.close();
  });

  test(`[${mode}] each plot exports as PNG and CSV; the configuration exports and imports, checked`, async () => {
    const { page, errors } = await open(`${app.base}/?t_h=650&sim_b_load=1`);
    for (const key of ["locus", "bode", "nyquist", "traces", "pv"]) {
      const png = await download(page, () => page.click(`.exports[data-plot="${key}"] [data-kind="png"]`));
      assert.equal(png.name, `stirling-lab-${key}-b10b-T_h650K.png`);
      assert.deepEqual([...png.body.subarray(0, 4)], [0x89, 0x50, 0x4e, 0x47], `${key} is a PNG`);
      const csv = await download(page, () => page.click(`.exports[data-plot="${key}"] [data-kind="csv"]`));
      const all = csv.body.toString().trim().split("\r\n");
      // A head of comment lines says what it is of: the figure, every parameter, the load, the unit.
      const head = all.filter((l) => l.startsWith("#")).join("\n");
      for (const s of ["# parameters: ", "t_h=650 K", "# load: kind=damper; b_load=1", "# frequency unit: hz"]) assert.ok(head.includes(s), `${key}: ${s}`);
      const lines = all.filter((l) => !l.startsWith("#"));
      if (key === "traces") assert.equal(lines[0], "t_s,x_m,y_m,p_pa,load_power_w");
      assert.ok(lines.length > 10, `${key} has rows`);
      const width = lines[0].split(",").length;
      assert.ok(lines.every((l) => l.split(",").length === width), `${key} rows are rectangular`);
      assert.ok(lines.slice(1).every((l) => l.split(",").every((c) => Number.isFinite(Number(c)))), `${key} numbers`);
    }

    await page.close();
    // A fresh page for the configuration (Chromium throttles a burst of downloads from one page).
    const { page: p1, errors: e1 } = await open(`${app.base}/?t_h=650&sim_b_load=1`);
    const exported = await download(p1, () => p1.click("#export-config"));
    await p1.close();
    const config = JSON.parse(exported.body.toString());
    assert.equal(config.params.t_h, 650);
    assert.deepEqual(config.view.load, { kind: "damper", b_load: 1 });
    // Change it and import it into a fresh page.
    config.params.t_h = 700;
    config.view.map_x = "k_d";
    const file = "target/browser/import.json";
    writeFileSync(file, JSON.stringify(config));
    const { page: p2, errors: e2 } = await open(`${app.base}/`);
    const n = await redraws(p2);
    await p2.setInputFiles("#import-config", file);
    await redraws(p2, n + 1);
    assert.equal(await p2.inputValue("#n-t_h"), "700");
    assert.equal(await p2.inputValue("#map-x"), "k_d");
    assert.equal(await p2.inputValue("#load-b_load"), "1");
    // A bad file is refused with the field named, and nothing changes.
    writeFileSync(file, JSON.stringify({ ...config, params: { m_d: -1 } }));
    await p2.setInputFiles("#import-config", file);
    await p2.waitForSelector("#error:not([hidden])");
    assert.match(await text(p2, "#error"), /import\.json cannot be imported.*m_d/);
    assert.equal(await p2.inputValue("#n-t_h"), "700");
    assert.deepEqual([...errors, ...e1, ...e2].filter((e) => !/status of 422/.test(e)), []);
    await p2.close();
  });
}
