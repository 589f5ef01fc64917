// The core's WebAssembly modules inside Chromium, on the same requests as `cargo bench --bench api`
// (native): the redraw while T_h is dragged (the T_h locus from the memo) and while b_p is dragged
// (everything computed), and while T_h is dragged with the load issue's alternator, on the page's
// main thread as the page runs it; and in a Web Worker as
// the page runs them, the 200 × 200 design map and 2 s of the nonlinear engine (each timed from
// postMessage to the answer's arrival, the worker's round trip included).
// Usage: cargo build --release && node scripts/bench-browser.mjs [rounds]
import { launch, redraws, startServer } from "../tests/browser/harness.mjs";

const rounds = Number(process.argv[2] ?? 200);
const server = await startServer(process.env.STIRLING_BIN ?? "target/release/stirling-lab");
const browser = await launch();
try {
  const page = await browser.newPage({ viewport: { width: 1440, height: 900 } });
  await page.goto(server.url + "/");
  await redraws(page);
  const out = await page.evaluate(async (rounds) => {
    const { instantiate } = await import("/static/js/core.js");
    const modules = JSON.parse(document.getElementById("boot").dataset.core);
    const compile = (name) => WebAssembly.compileStreaming(fetch(modules[name].url));
    const core = await instantiate(await compile("redraw"));
    const q = (xs, p) => {
      const s = xs.slice().sort((a, b) => a - b);
      return +s[Math.min(s.length - 1, Math.floor(p * s.length))].toFixed(3);
    };
    // The alternator of the load issue (K = 2 N/A, R_c = 0.5 Ω, L = 10 mH, R_l = 4 Ω).
    const alternator = { kind: "alternator", motor_constant_n_per_a: 2, coil_resistance_ohm: 0.5, inductance_h: 0.01, load_resistance_ohm: 4 };
    const drag = (name, lo, span, load = undefined) => {
      const ms = [];
      for (let i = 0; i < rounds; i++) {
        const v = lo + (span * (i % 997)) / 997;
        const body = JSON.stringify({ preset: "b10b", params: { [name]: v }, locus: { param: "t_h" }, load });
        const t = performance.now();
        core.raw("analysis", body);
        ms.push(performance.now() - t);
      }
      return ms.slice(10);
    };
    drag("t_h", 400, 800); // warm-up: tier-up of the module's code
    const th = drag("t_h", 400, 800), bp = drag("b_p", 0.05, 5);
    drag("t_h", 400, 800, alternator);
    const loaded = drag("t_h", 400, 800, alternator);
    const start = async (name) => {
      const worker = new Worker("/static/js/worker.js", { type: "module" });
      const reply = () => new Promise((r) => { worker.onmessage = (e) => r(e.data); });
      worker.postMessage({ module: await compile(name) });
      await reply();
      return { worker, reply };
    };
    const workers = { linear: await start("linear"), nonlinear: await start("nonlinear") };
    const inWorker = async (name, op, body, n) => {
      const { worker, reply } = workers[name];
      const ms = [];
      for (let i = 0; i < n; i++) {
        const t = performance.now();
        worker.postMessage({ id: i, op, body: JSON.stringify(body) });
        const r = await reply();
        if (r.status !== 200) throw new Error(`${op}: ${r.status}`);
        ms.push(performance.now() - t);
      }
      return ms.slice(1);
    };
    const map = await inWorker("linear", "design-map", { x: { param: "t_h", points: 200 }, y: { param: "b_p", points: 200 } }, 11);
    const sim = await inWorker("nonlinear", "simulate", { sim: { duration_s: 2 } }, 21);
    for (const { worker } of Object.values(workers)) worker.terminate();
    const bytes = async (name) => (await (await fetch(modules[name].url)).arrayBuffer()).byteLength;
    return {
      analysis_t_h_drag_median_ms: q(th, 0.5), analysis_t_h_drag_p95_ms: q(th, 0.95),
      analysis_b_p_drag_median_ms: q(bp, 0.5), analysis_b_p_drag_p95_ms: q(bp, 0.95),
      analysis_t_h_drag_alternator_median_ms: q(loaded, 0.5), analysis_t_h_drag_alternator_p95_ms: q(loaded, 0.95),
      design_map_200x200_worker_median_ms: q(map, 0.5),
      simulate_2s_worker_median_ms: q(sim, 0.5),
      module_bytes: Object.fromEntries(await Promise.all(Object.keys(modules).map(async (n) => [n, await bytes(n)]))),
    };
  }, rounds);
  console.log(JSON.stringify(out));
} finally {
  await browser.close();
  await server.stop();
}
