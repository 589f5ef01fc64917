// One core, two hosts: the WebAssembly module the page runs answers every request with the same
// bytes as the server; the page falls back to the server when the module cannot load, and keeps
// computing when the server goes away.
import assert from "node:assert/strict";
import { test } from "node:test";
import { instantiate, parse } from "../../static/js/core.js";
import { dragSlider, redraws, suite } from "./harness.mjs";

const app = suite();

/** A small seeded generator (mulberry32), so a failing case can be replayed. */
function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

const PRESETS = ["b10b", "b10b-cold", "b10b-friction"];
const PARAMS = ["a", "a_r", "b", "b_d", "b_p", "k_d", "k_p", "m_d", "m_p", "p0", "t_h", "t_k", "v_h0", "v_k0"];

/** Random requests for each operation: mostly valid engines near the presets, some bad fields. */
function requests(seed, base) {
  const r = rng(seed);
  const pick = (xs) => xs[Math.floor(r() * xs.length)];
  const between = (lo, hi) => lo + (hi - lo) * r();
  const engine = () => {
    const preset = pick(PRESETS);
    const params = {};
    for (const name of PARAMS) if (r() < 0.25) params[name] = base[preset][name] * between(0.7, 1.4);
    const bad = r();
    if (bad < 0.05) params.m_d = -1;
    else if (bad < 0.08) params.zz = 1;
    else if (bad < 0.1) params.t_h = "hot";
    return { preset, params };
  };
  const sweep = (max) => ({
    ...(r() < 0.7 ? { param: pick(PARAMS) } : {}),
    ...(r() < 0.8 ? { points: 2 + Math.floor(r() * max) } : {}),
    ...(r() < 0.2 ? { spacing: pick(["linear", "log"]) } : {}),
  });
  const sim = () => ({
    duration_s: between(0.3, 2.5),
    samples: 200 + Math.floor(r() * 1500),
    ...(r() < 0.2 ? { v_r: between(0, 4e-6) } : {}),
  });
  // Every kind of load (issue 21), and now and then the old request's sim.b_load and
  // sim.alternator, which both hosts read the same way.
  const load = () => {
    const k = r();
    if (k < 0.2) return {};
    if (k < 0.4) return { load: { kind: "damper", b_load: between(0, 4) } };
    if (k < 0.65) {
      return { load: { kind: "alternator", motor_constant_n_per_a: between(0.5, 4), coil_resistance_ohm: between(0, 1), inductance_h: between(0.001, 0.02), load_resistance_ohm: between(0.5, 8), ...(r() < 0.4 ? { capacitance_f: between(0.005, 0.05) } : {}) } };
    }
    if (k < 0.85) return { load: { kind: "spring_mass_damper", mass_kg: between(0.2, 2), stiffness_n_per_m: between(500, 5000), damping_n_s_per_m: between(0, 10) } };
    return { old: { b_load: between(0, 4), ...(r() < 0.5 ? { alternator: { motor_constant_n_per_a: between(0.5, 3), resistance_ohm: between(1, 5), inductance_h: between(0, 0.02) } } : {}) } };
  };
  /** A machine: the engine, its load as a request names it, and the simulation's options. */
  const machine = (simOpts) => {
    const { load: l, old } = load();
    return { ...engine(), ...(l ? { load: l } : {}), sim: { ...simOpts, ...(old ?? {}) } };
  };
  const out = [];
  for (let i = 0; i < 50; i++) {
    out.push(["analysis", { ...engine(), ...(r() < 0.5 ? { load: load().load } : {}), locus: sweep(400) }]);
    out.push(["locus", { ...engine(), locus: sweep(400) }]);
    out.push(["design-map", { ...engine(), x: { ...sweep(30), param: "t_h" }, y: { ...sweep(30), param: pick(["b_p", "b", "k_d"]) } }]);
    out.push(["simulate", { ...machine(sim()), ...(r() < 0.3 ? { linear: { y_amplitude_m: between(1e-3, 8e-3) } } : {}) }]);
    out.push(["load-sweep", { ...machine({ ...sim(), duration_s: undefined }), sweep: { points: 3 + Math.floor(r() * 3) } }]);
    out.push(["fit", { ...engine(), fit: { unknowns: [pick(["k_d", "k_p"]), ...(r() < 0.5 ? ["b_d"] : [])], targets: { frequency_hz: between(11, 14), ...(r() < 0.6 ? { onset_t_h_k: between(340, 380) } : {}) } } }]);
    out.push(["configs/check", { name: `case ${i}`, ...engine(), view: r() < 0.5 ? { locus: pick(PARAMS), sim: sim() } : { map_x: pick(["t_h", "zz"]) } }]);
    // Design under uncertainty (issue 14): the same bytes from both hosts too.
    out.push(["sensitivity", engine()]);
    out.push(["monte-carlo", {
      ...engine(),
      tolerances: { k_d: between(0.005, 0.1), ...(r() < 0.5 ? { [pick(PARAMS)]: between(0, 0.2) } : {}) },
      samples: 20 + Math.floor(r() * 600),
      ...(r() < 0.5 ? { seed: Math.floor(r() * 1e6) } : {}),
    }]);
    // Design to requirements and "Start it here" (issue 23): a few (each is many searches).
    if (i < 2) out.push(["start-here", { ...engine(), ...(r() < 0.5 ? { margin_per_s: between(0.1, 2) } : {}) }]);
    if (i < 6) out.push(["design", {
      ...engine(),
      ...(r() < 0.5 ? { load: load().load } : {}),
      variables: Object.fromEntries([pick(["k_d", "m_d"]), pick(["a", "b_p"])].map((n) => [n, {}])),
      requirements: { frequency_hz: { min: between(10, 12), max: between(13, 16) }, ...(r() < 0.5 ? { onset_t_h_k: { max: between(350, 500) } } : {}) },
      ...(r() < 0.5 ? { objective: { [pick(["minimize", "maximize"])]: pick(["onset_t_h_k", "growth_rate_per_s", "moving_mass_kg"]) } } : {}),
      starts: 1 + Math.floor(r() * 4),
      seed: Math.floor(r() * 1e6),
    }]);
    out.push(["harmonic-balance", {
      ...machine({ ...sim(), duration_s: undefined, samples: undefined }),
      ...(r() < 0.3 ? { harmonics: 1 + Math.floor(r() * 40) } : {}),
    }]);
  }
  for (const preset of PRESETS) {
    for (const op of ["analysis", "locus", "design-map", "simulate", "load-sweep"]) out.push([op, { preset }]);
  }
  return out;
}

test("the module in the page and the server send the same bytes for the same request", async () => {
  const page = await (await fetch(`${app.base}/`)).text();
  const boot = /data-core="([^"]+)"/.exec(page)?.[1];
  assert.ok(boot, "the server embeds the modules");
  const named = { quot: '"', amp: "&", lt: "<", gt: ">", apos: "'" };
  const unescaped = boot.replace(/&(#x[0-9a-f]+|#[0-9]+|[a-z]+);/gi, (_, e) =>
    e[0] !== "#" ? named[e] : String.fromCodePoint(e[1] === "x" ? parseInt(e.slice(2), 16) : Number(e.slice(1))));
  const modules = JSON.parse(unescaped);
  // Each operation answered by the module the page runs it in.
  const instances = {};
  for (const [name, m] of Object.entries(modules)) {
    const bytes = await (await fetch(app.base + m.url)).arrayBuffer();
    instances[name] = await instantiate(await WebAssembly.compile(bytes));
  }
  const moduleOf = Object.fromEntries(Object.entries(modules).flatMap(([n, m]) => m.ops.map((op) => [op, n])));
  const core = { raw: (op, text) => instances[moduleOf[op] ?? "redraw"].raw(op, text) };
  const presets = await (await fetch(`${app.base}/api/presets`)).json();
  const base = Object.fromEntries(presets.map((p) => [p.id, p.params]));
  const cases = requests(20081124, base);
  const seen = {};
  for (const [op, body] of cases) {
    const text = JSON.stringify(body);
    const here = core.raw(op, text);
    const res = await fetch(`${app.base}/api/${op}`, { method: "POST", headers: { "content-type": "application/json" }, body: text });
    const there = new Uint8Array(await res.arrayBuffer());
    assert.equal(here.status, res.status, `${op} ${text}`);
    assert.ok(Buffer.from(here.bytes).equals(Buffer.from(there)), `${op} ${text}: the bytes differ`);
    seen[op] = seen[op] ?? { ok: 0, refused: 0 };
    seen[op][res.ok ? "ok" : "refused"] += 1;
  }
  for (const op of ["meta", "presets"]) {
    const here = core.raw(op, "");
    const there = new Uint8Array(await (await fetch(`${app.base}/api/${op}`)).arrayBuffer());
    assert.ok(Buffer.from(here.bytes).equals(Buffer.from(there)), op);
  }
  // Each endpoint was tried on at least 50 requests, most of which it answered.
  // (The design's and start-here's searches, a few each: at least one answered.)
  const FEW = { design: 6, "start-here": 2 };
  for (const [op, n] of Object.entries(seen)) {
    assert.ok(n.ok + n.refused >= (FEW[op] ?? 50), `${op}: ${JSON.stringify(n)}`);
    assert.ok(FEW[op] ? n.ok >= 1 : n.ok > n.refused, `${op}: ${JSON.stringify(n)}`);
  }
  // A malformed body and an unknown operation are answered alike too; a module refuses the
  // operations it does not hold.
  assert.equal(core.raw("analysis", "{bad").status, 400);
  assert.equal(parse(core.raw("nothing", "{}")).status, 404);
  assert.equal(parse(instances.redraw.raw("simulate", "{}")).status, 404);
  assert.deepEqual(Object.keys(modules).sort(), ["design", "linear", "nonlinear", "redraw"]);
});

test("without the module the page computes on the server and says so", async () => {
  const page = await app.browser.newPage({ viewport: { width: 1440, height: 900 } });
  await page.route("**/core/*.wasm", (route) => route.abort());
  await page.goto(`${app.base}/`);
  await redraws(page);
  assert.equal(await page.locator("#compute-mode").getAttribute("data-mode"), "server");
  assert.match(await page.locator("#compute-mode").innerText(), /Computed on the server: the in-browser module could not start/);
  assert.match(await page.locator("#status").innerText(), /RUNNING/);
  const n = await redraws(page);
  const answered = page.waitForResponse((r) => r.url().endsWith("/api/analysis") && r.status() === 200);
  await dragSlider(page, "#s-t_h", 0.03, 8);
  await answered;
  await page.waitForFunction(() => document.getElementById("status").dataset.state === "stalled");
  assert.ok((await redraws(page)) > n);
  await page.close();
});

test("once loaded, the page keeps computing without the server; only saving says it cannot", async () => {
  const context = await app.browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(`${app.base}/`);
  await redraws(page);
  assert.equal(await page.locator("#compute-mode").getAttribute("data-mode"), "local");
  await context.setOffline(true);
  let requests = 0;
  page.on("request", (r) => r.url().startsWith(app.base) && (requests += 1));
  // The analysis, the design map and the time domain all follow.
  await dragSlider(page, "#s-t_h", 0.03, 8);
  await page.waitForFunction(() => document.getElementById("status").dataset.state === "stalled");
  await page.locator("#plot-map").scrollIntoViewIfNeeded();
  await page.waitForFunction(() => document.getElementById("plot-map").dataset.ready === "true");
  await page.locator("section.sim").scrollIntoViewIfNeeded();
  await page.waitForFunction(() => /stalls/.test(document.getElementById("sim-status").textContent));
  // Saving needs the server: it says so, and nothing else changes.
  await page.click("#save");
  await page.fill("#save-name", "offline");
  await page.click("#save-submit");
  await page.waitForSelector("#save-error:not([hidden])");
  assert.match(await page.locator("#save-error").innerText(), /need the server, which cannot be reached/);
  assert.equal(requests, 1, "only the save tried the network");
  assert.deepEqual(errors, []);
  await context.close();
});
