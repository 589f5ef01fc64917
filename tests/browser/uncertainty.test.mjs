// Design under uncertainty on the page (issue 14): the tornado chart, the Monte Carlo, the fit's
// intervals and the harmonic balance, each checked against a calculation written here (central
// differences and a covariance of the server's own analyses, a Wilson interval, the simulation's
// cycle), in the URL and saved view, and in CSV.
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { test } from "node:test";
import { MODES, suite } from "./harness.mjs";

const app = suite();
const DESKTOP = { width: 1440, height: 900 };
const query = (page) => new URL(page.url()).searchParams;
const attr = (page, sel, name) => page.locator(sel).getAttribute(name);

async function post(op, body) {
  const res = await fetch(`${app.base}/api/${op}`, {
    method: "POST",
    headers: { "content-type": "application/json" },
    body: JSON.stringify(body),
  });
  return { status: res.status, body: await res.json() };
}

async function download(page, sel) {
  const [d] = await Promise.all([page.waitForEvent("download"), page.click(sel)]);
  return { name: d.suggestedFilename(), text: readFileSync(await d.path(), "utf8") };
}
// A CSV's table: its head of comment lines (what it is of) left out.
const rows = (csv) => csv.trim().split(/\r?\n/).filter((l) => !l.startsWith("#")).map((l) => l.split(","));

/** The page with the uncertainty panel on screen, after its tornado and Monte Carlo are drawn. */
async function openUncertainty(path, mode = "local") {
  const opened = await app.open(path, DESKTOP, mode);
  await opened.page.locator("#panel-uncertainty").scrollIntoViewIfNeeded();
  await opened.page.waitForFunction(() => document.getElementById("tornado").dataset.ranks && document.getElementById("mc-probability").dataset.p);
  return opened;
}

test("the tornado ranks the onset's elasticities as central differences of the server's analyses do, and a bar picks the parameter", async () => {
  const { page, errors } = await openUncertainty("/");
  const ranks = (await attr(page, "#tornado", "data-ranks")).split(",");
  const values = Object.fromEntries(await page.locator("#tornado .bar").evaluateAll((bs) => bs.map((b) => [b.dataset.param, Number(b.dataset.value)])));
  // Independently: d ln(onset) / d ln(p) by central differences of /api/analysis at ±0.1 %.
  const presets = await (await fetch(`${app.base}/api/presets`)).json();
  const base = presets[0].params;
  const h = 1e-3;
  for (const name of Object.keys(base)) {
    const at = async (k) => (await post("analysis", { params: { [name]: base[name] * k } })).body.onset_t_h_k;
    const [up, down] = [await at(1 + h), await at(1 - h)];
    const e = (Math.log(up) - Math.log(down)) / (Math.log(1 + h) - Math.log(1 - h));
    assert.ok(Math.abs(e - values[name]) < 2e-4 + 1e-3 * Math.abs(e), `${name}: page ${values[name]}, differences ${e}`);
  }
  // Ranked by size, largest first; for b10b the cold end's temperature leads (onset ∝ T_k).
  const sizes = ranks.map((n) => Math.abs(values[n]));
  assert.deepEqual(sizes, [...sizes].sort((a, b) => b - a));
  assert.equal(ranks[0], "t_k");
  assert.ok(Math.abs(values.t_k - 1) < 1e-9, String(values.t_k));
  // A click sweeps the locus over it; a parameter with a slider takes the focus.
  await page.click("#tornado .bar[data-param=k_d]");
  assert.equal(query(page).get("locus"), "k_d");
  assert.equal(await page.locator("#locus-param").inputValue(), "k_d");
  assert.equal(await attr(page, "#tornado .bar[data-param=k_d]", "aria-pressed"), "true");
  await page.waitForFunction(() => document.getElementById("locus-summary").textContent.includes("k_d") || document.getElementById("locus-summary").textContent.includes("K_d"));
  await page.click("#tornado .bar[data-param=b_p]");
  assert.equal(query(page).get("locus"), "b_p");
  assert.equal(await page.evaluate(() => document.activeElement.id), "s-b_p");
  // Another figure: the choice is in the URL, the bars follow it.
  await page.click("#sens-frequency_hz");
  assert.equal(query(page).get("sensitivity"), "frequency_hz");
  assert.equal(await attr(page, "#tornado", "data-figure"), "frequency_hz");
  const f = (await attr(page, "#tornado", "data-ranks")).split(",");
  assert.equal(f.length, 14);
  assert.notDeepEqual(f, ranks);
  await page.click("#sens-growth");
  assert.match(await page.locator("#tornado-note").innerText(), /growth rate by/);
  // The CSV is the chart: rank, parameter, value at full precision.
  await page.click("#sens-onset_t_h_k");
  const csv = await download(page, "[data-plot=tornado] [data-kind=csv]");
  // Named by the plot, the preset and the change.
  assert.match(csv.name, /^stirling-lab-tornado-b10b(-[\w.]+)*\.csv$/);
  const r = rows(csv.text);
  assert.deepEqual(r[0], ["rank", "param", "elasticity_of_onset_t_h_k"]);
  assert.deepEqual(r.slice(1).map((x) => x[1]), ranks);
  assert.equal(Number(r[1][2]), values[ranks[0]]);
  assert.deepEqual(errors, []);
  await page.close();
});

for (const mode of MODES) {
  test(`Monte Carlo (${mode}): the probability of running with its Wilson interval, the histogram and the pole cloud on the locus`, async () => {
    const url = "/?t_h=362&mc=k_d:0.03,b_p:0.1&mc_n=10000";
    const { page, errors } = await openUncertainty(url, mode);
    const [p, lo, hi] = await Promise.all(["data-p", "data-lo", "data-hi"].map((a) => attr(page, "#mc-probability", a))).then((x) => x.map(Number));
    // The same request to the server: the same engines (a seed), so the same count.
    const there = (await post("monte-carlo", { params: { t_h: 362 }, tolerances: { k_d: 0.03, b_p: 0.1 }, samples: 10000 })).body;
    assert.equal(p, there.p_running);
    assert.ok(p > 0.05 && p < 0.95, `near the onset some run and some do not: ${p}`);
    // Wilson's score interval at 95 %, written out here.
    const n = 10000, z = 1.959963984540054, c = 1 + (z * z) / n;
    const mid = (p + (z * z) / (2 * n)) / c, half = (z / c) * Math.sqrt((p * (1 - p)) / n + (z * z) / (4 * n * n));
    assert.ok(Math.abs(lo - (mid - half)) < 1e-12 && Math.abs(hi - (mid + half)) < 1e-12, `${lo} ${hi} against ${mid - half} ${mid + half}`);
    const shown = await page.locator("#mc-probability").innerText();
    assert.equal(shown, `${(100 * p).toFixed(2)} %`);
    assert.match(await page.locator("#mc-interval").innerText(), new RegExp(`95 % interval ${(100 * lo).toFixed(2)}–${(100 * hi).toFixed(2)} %`));
    // The histogram holds every engine with an onset; the cloud is the first thousand's poles.
    assert.equal(await attr(page, "#plot-mc", "data-bins"), "40");
    assert.equal(Number(await attr(page, "#plot-mc", "data-samples")), there.onset_t_h_k.count);
    await page.waitForFunction(() => document.getElementById("plot-locus").dataset.cloud === "1000");
    // CSV of the histogram: bins that add up to the engines with an onset.
    const csv = rows((await download(page, "[data-plot=mc] [data-kind=csv]")).text);
    assert.deepEqual(csv[0], ["onset_from_k", "onset_to_k", "engines"]);
    assert.equal(csv.slice(1).reduce((s, r) => s + Number(r[2]), 0), there.onset_t_h_k.count);
    // And as a PNG, titled and captioned like every plot.
    const [png] = await Promise.all([page.waitForEvent("download"), page.click("[data-plot=mc] [data-kind=png]")]);
    assert.match(png.suggestedFilename(), /^stirling-lab-mc-b10b-T_h362K\.png$/);
    assert.equal(readFileSync(await png.path()).subarray(1, 4).toString("latin1"), "PNG");
    // A tolerance changed in the form: in the URL, computed again.
    await page.fill("#mc-t-k_d", "6");
    await page.press("#mc-t-k_d", "Enter");
    await page.waitForFunction(() => new URL(location.href).searchParams.get("mc") === "b_p:0.1,k_d:0.06");
    await page.waitForFunction((old) => document.getElementById("mc-probability").dataset.p !== old, String(p));
    // A refused value is named, not sent.
    await page.fill("#mc-samples", "999999");
    await page.press("#mc-samples", "Enter");
    assert.match(await page.locator("#mc-error").innerText(), /samples: must be a whole number from 1 to 20000/);
    assert.equal(query(page).get("mc_n"), null);
    assert.deepEqual(errors, []);
    await page.close();
  });
}

test("the fit shows 95 % intervals that match a covariance computed here from the server's analyses", async () => {
  const url = "/?fit=k_d,k_p&fit_frequency_hz=13&fit_onset_t_h_k=365&fitsd_frequency_hz=0.05&fitsd_onset_t_h_k=2";
  const { page, errors } = await app.open(url, DESKTOP);
  await page.locator("#panel-fit").scrollIntoViewIfNeeded();
  assert.equal(await page.locator("#fit-sd-frequency_hz").inputValue(), "0.05");
  assert.equal(await page.locator("#fit-sd-onset_t_h_k").inputValue(), "2");
  await page.click("#fit-run");
  await page.waitForFunction(() => document.getElementById("fit-params").dataset.uncertainty === "true");
  const ci = Object.fromEntries(await page.locator("#fit-params tr").evaluateAll((trs) => trs.map((t) => [t.dataset.param, t.dataset.ci95.split(",").map(Number)])));
  const fitted = Object.fromEntries(await page.locator("#fit-params tr").evaluateAll((trs) => trs.map((t) => [t.dataset.param, t.children[2].textContent])));
  assert.match(await page.locator("#fit-params").innerText(), /…/);
  // Independently: J = d(onset, f)/d ln(k_d, k_p) by central differences at the fitted values,
  // cov(ln p) = (JᵀWJ)⁻¹ with W = diag(1/σ²), the interval exp(ln p ± 1.96 σ_ln).
  const fit = (await post("fit", { fit: { unknowns: ["k_d", "k_p"], targets: { frequency_hz: 13, onset_t_h_k: 365 }, uncertainties: { frequency_hz: 0.05, onset_t_h_k: 2 } } })).body;
  const at = Object.fromEntries(fit.fitted.map((x) => [x.param, x.value]));
  const h = 1e-4, names = ["k_d", "k_p"], sd = [2, 0.05];
  const J = [[0, 0], [0, 0]];
  for (const [j, n] of names.entries()) {
    const fig = async (k) => {
      const a = (await post("analysis", { params: { ...at, [n]: at[n] * Math.exp(k) } })).body;
      return [a.onset_t_h_k, a.frequency_hz];
    };
    const [up, down] = [await fig(h), await fig(-h)];
    for (let i = 0; i < 2; i++) J[i][j] = (up[i] - down[i]) / (2 * h) / sd[i];
  }
  const A = [[0, 0], [0, 0]];
  for (let a = 0; a < 2; a++) for (let b = 0; b < 2; b++) A[a][b] = J[0][a] * J[0][b] + J[1][a] * J[1][b];
  const det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
  const cov = [A[1][1] / det, A[0][0] / det];
  for (const [j, n] of names.entries()) {
    const s = Math.sqrt(cov[j]);
    const want = [at[n] * Math.exp(-1.959963984540054 * s), at[n] * Math.exp(1.959963984540054 * s)];
    for (let e = 0; e < 2; e++) assert.ok(Math.abs(ci[n][e] - want[e]) / want[e] < 2e-3, `${n}: page ${ci[n]}, here ${want}`);
    assert.ok(fitted[n].length > 0);
  }
  const csv = rows((await download(page, "[data-plot=fit] [data-kind=csv]")).text);
  assert.deepEqual(csv[0], ["param", "start", "fitted", "sd", "ci95_low", "ci95_high"]);
  assert.deepEqual(csv.slice(1).map((r) => [r[0], Number(r[4]), Number(r[5])]), names.map((n) => [n, ci[n][0], ci[n][1]]));
  assert.deepEqual(errors, []);
  await page.close();
});

test("harmonic balance beside the simulated cycle with the difference in %, −1/N(A) on the Nyquist plot, and no limit cycle where the engine stalls", async () => {
  const { page, errors } = await app.open("/?sim_b_load=2", DESKTOP);
  await page.locator("#panel-sim").scrollIntoViewIfNeeded();
  await page.waitForFunction(() => document.querySelector("#hb-rows tr[data-key=frequency_hz][data-diff]"));
  const sim = (await post("simulate", { sim: { b_load: 2 } })).body.simulation.cycle;
  const hb = (await post("harmonic-balance", { sim: { b_load: 2 } })).body;
  const cells = await page.locator("#hb-rows tr[data-key=frequency_hz] td").allInnerTexts();
  assert.equal(cells[0], "Frequency");
  assert.equal(cells[1], `${hb.frequency_hz.toFixed(3)} Hz`);
  assert.equal(cells[2], `${sim.frequency_hz.toFixed(3)} Hz`);
  // The difference, computed here from the two answers.
  const d = (hb.frequency_hz - sim.frequency_hz) / sim.frequency_hz;
  assert.equal(cells[3], `${d >= 0 ? "+" : "−"}${Math.abs(100 * d).toFixed(2)} %`);
  assert.ok(Math.abs(d) < 0.03, `frequency within the 3 % aimed at: ${d}`);
  for (const [key, got] of [["x_stroke_m", sim.x_amplitude_m], ["y_stroke_m", sim.y_amplitude_m]]) {
    const diff = Number(await attr(page, `#hb-rows tr[data-key=${key}]`, "data-diff"));
    const want = ((key === "x_stroke_m" ? hb.x_amplitude_m : hb.y_amplitude_m) - got) / got;
    assert.ok(Math.abs(diff - want) < 1e-12 && Math.abs(diff) < 0.05, `${key}: ${diff} ${want}`);
  }
  // −1/N(A) on the Nyquist plot, its intersection on L(jω) of the analysis drawn there.
  await page.waitForFunction(() => Number(document.getElementById("plot-nyquist").dataset.describing) > 2);
  const [re, im] = (await attr(page, "#plot-nyquist", "data-intersection")).split(",").map(Number);
  assert.equal(re, hb.intersection.re);
  const a = (await post("analysis", { params: {} })).body.nyquist;
  const gap = Math.min(...a.re.map((x, i) => Math.hypot(x - re, a.im[i] - im)));
  assert.ok(gap < 0.02, `the intersection is on L(jω): ${gap} away`);
  const csv = rows((await download(page, "[data-plot=hb] [data-kind=csv]")).text);
  assert.deepEqual(csv[0], ["quantity", "harmonic_balance", "simulation", "difference_rel"]);
  assert.deepEqual(csv[1], ["frequency_hz", String(hb.frequency_hz), String(sim.frequency_hz), String(d)]);
  assert.deepEqual(errors, []);
  await page.close();
  // The cold engine stalls: said plainly, and nothing drawn on the Nyquist plot.
  const cold = await app.open("/?preset=b10b-cold", DESKTOP);
  await cold.page.locator("#panel-sim").scrollIntoViewIfNeeded();
  await cold.page.waitForFunction(() => document.getElementById("hb").dataset.converged === "false");
  assert.match(await cold.page.locator("#hb-note").innerText(), /^No limit cycle: the engine stalls/);
  assert.equal(await cold.page.locator("#hb-table").isHidden(), true);
  assert.equal(await attr(cold.page, "#plot-nyquist", "data-describing"), "0");
  assert.deepEqual(cold.errors, []);
  await cold.page.close();
});

test("the panels' state round-trips through the URL and the saved view", async () => {
  const url = "/?sensitivity=critical_b_p&mc=b_p:0.2,k_p:0.04&mc_n=5000&fitsd_frequency_hz=0.1&fit_frequency_hz=12.9";
  const { page, errors } = await openUncertainty(url);
  const q = query(page);
  assert.equal(q.get("sensitivity"), "critical_b_p");
  assert.equal(q.get("mc"), "b_p:0.2,k_p:0.04");
  assert.equal(q.get("mc_n"), "5000");
  assert.equal(q.get("fitsd_frequency_hz"), "0.1");
  assert.equal(await attr(page, "#sens-critical_b_p", "aria-pressed"), "true");
  assert.equal(await page.locator("#mc-t-b_p").inputValue(), "20");
  assert.equal(await page.locator("#mc-t-k_d").inputValue(), "");
  assert.equal(await page.locator("#mc-samples").inputValue(), "5000");
  assert.equal(Number(await attr(page, "#plot-mc", "data-samples")) <= 5000, true);
  // Saved: the view the page exports is one the core takes, and it opens as it was.
  const [dl] = await Promise.all([page.waitForEvent("download"), page.click("#export-config")]);
  const config = JSON.parse(readFileSync(await dl.path(), "utf8"));
  assert.deepEqual(config.view.monte_carlo, { tolerances: { b_p: 0.2, k_p: 0.04 }, samples: 5000 });
  assert.equal(config.view.sensitivity, "critical_b_p");
  assert.deepEqual(config.view.fit.uncertainties, { frequency_hz: 0.1 });
  const saved = await post("configs", { ...config, name: "uncertain" });
  assert.equal(saved.status, 201, JSON.stringify(saved.body));
  const back = await openUncertainty(saved.body.url);
  assert.equal(await attr(back.page, "#sens-critical_b_p", "aria-pressed"), "true");
  assert.equal(await back.page.locator("#mc-t-k_p").inputValue(), "4");
  assert.equal(await back.page.locator("#mc-samples").inputValue(), "5000");
  assert.equal(await back.page.locator("#fit-sd-frequency_hz").inputValue(), "0.1");
  // A bad view is refused with the field named.
  const bad = await post("configs/check", { ...config, name: "x", view: { ...config.view, monte_carlo: { tolerances: { k_d: 1.5 } } } });
  assert.equal(bad.status, 422);
  assert.equal(bad.body.fields[0].field, "view.monte_carlo.tolerances.k_d");
  const unknown = await post("configs/check", { ...config, name: "x", view: { ...config.view, monte_carlo: { tolerances: {}, sigma: 1 } } });
  assert.equal(unknown.status, 422);
  assert.deepEqual(errors, []);
  assert.deepEqual(back.errors, []);
  await page.close();
  await back.page.close();
});
