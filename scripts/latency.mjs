// Input to paint while the T_h slider is dragged, measured from outside the page (the page is not
// asked anything: it is watched), so that the browser path, the server path and a slow network are
// measured the same way. An init script records every input event of a range input, every fetch
// (its start and the moment its body is parsed), every message to a Web Worker (answered by the
// worker's next message, first in first out), every canvas draw call and every animation frame.
// For input i the latency runs to the first frame after the first canvas draw that follows the
// answer to the first request sent at or after input i (a state at least as new as input i); a
// request is a fetch of /api/analysis or a message to a worker. A page with neither (computing on
// its own thread) is measured to the frame after the first draw that follows input i. The full_*
// figures run to the frame after the last draw of the burst that answers the input (draws less
// than 4 ms apart), not the first. Inputs never answered are counted as stale.
// The drag: sweeps of 60 mouse moves 16 ms apart between 0.9 and 0.1 of the track, with a 400 ms
// pause after each.
// Usage: node scripts/latency.mjs BASE_URL [sweeps]   (opens BASE_URL + "/"; sweeps default 4)
// A phone: LATENCY_VIEWPORT=390x844 LATENCY_CPU_THROTTLE=4 (Chromium's CPU throttling, set after
// the page has loaded). Prints one JSON line {mode, samples, inputs, requests, median_ms, p95_ms,
// full_median_ms, full_p95_ms, viewport, cpu_throttle, stale, fetch_median_ms}, or {error}.
// Chromium is /usr/bin/chromium (or $CHROMIUM); playwright-core comes from the project's
// node_modules (npm ci).
import { chromium } from "playwright-core";

const [base, sweepsArg] = process.argv.slice(2);
if (!base) {
  console.error("usage: node scripts/latency.mjs BASE_URL [sweeps]");
  process.exit(2);
}
const sweeps = Number(sweepsArg ?? 4);
const [width, height] = (process.env.LATENCY_VIEWPORT || "1440x900").split("x").map(Number);
const throttle = Number(process.env.LATENCY_CPU_THROTTLE || 1);

/** Runs in the page before its own scripts: records inputs, requests, draws and frames. */
function instrument() {
  const rec = (window.__probe = { inputs: [], reqs: [], draws: [], ticks: [] });
  document.addEventListener("input", (e) => {
    if (e.target.type === "range") rec.inputs.push(performance.now());
  }, true);

  // fetch: started when called, done when its body has been parsed (json, text or arrayBuffer).
  const fetch0 = window.fetch;
  window.fetch = function (...args) {
    const req = { start: performance.now(), url: String(args[0]), done: null };
    rec.reqs.push(req);
    return fetch0.apply(this, args).then((res) => {
      for (const name of ["json", "text", "arrayBuffer"]) {
        const read = res[name].bind(res);
        res[name] = () => read().then((v) => { req.done = performance.now(); return v; });
      }
      return res;
    });
  };

  // A worker: each postMessage is a request, answered by the worker's next message not yet
  // matched to one.
  const Worker0 = window.Worker;
  if (Worker0) {
    window.Worker = function (...args) {
      const worker = new Worker0(...args);
      const pending = [];
      const post = worker.postMessage.bind(worker);
      worker.postMessage = (...msg) => {
        const req = { start: performance.now(), url: "worker:/api/analysis", done: null };
        rec.reqs.push(req);
        pending.push(req);
        return post(...msg);
      };
      worker.addEventListener("message", () => {
        const req = pending.shift();
        if (req) req.done = performance.now();
      });
      return worker;
    };
    window.Worker.prototype = Worker0.prototype;
  }

  const ctx = CanvasRenderingContext2D.prototype;
  for (const name of ["stroke", "fill", "fillRect", "strokeRect", "drawImage", "putImageData", "fillText", "clearRect"]) {
    const draw = ctx[name];
    ctx[name] = function (...args) {
      rec.draws.push(performance.now());
      return draw.apply(this, args);
    };
  }

  const tick = () => {
    rec.ticks.push(performance.now());
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}

/** The first element of the sorted `xs` at or after `t`, or null. */
function firstAfter(xs, t) {
  for (const v of xs) if (v >= t) return v;
  return null;
}

/** The quantile `f` of the sorted `xs` (the element at floor(f·n)), to 0.1 ms. */
function quantile(xs, f) {
  if (!xs.length) throw new Error("no samples");
  return +xs[Math.min(xs.length - 1, Math.floor(f * xs.length))].toFixed(1);
}

/** The figures from what the page recorded. */
function figures(r) {
  const reqs = r.reqs.filter((q) => /\/api\/analysis/.test(q.url) && q.done != null);
  // The last draw of the burst that starts with `d`: draws less than 4 ms apart.
  const burstEnd = (d) => {
    let i = r.draws.indexOf(d);
    while (i + 1 < r.draws.length && r.draws[i + 1] - r.draws[i] < 4) i++;
    return r.draws[i];
  };
  const lat = [];
  const full = [];
  let stale = 0;
  for (const t of r.inputs) {
    let answered = t;
    if (reqs.length) {
      const q = reqs.find((q) => q.start >= t);
      if (!q) { stale++; continue; }
      answered = q.done;
    }
    const draw = firstAfter(r.draws, answered);
    const paint = draw == null ? null : firstAfter(r.ticks, draw);
    if (paint == null) { stale++; continue; }
    lat.push(paint - t);
    const fullPaint = firstAfter(r.ticks, burstEnd(draw));
    if (fullPaint != null) full.push(fullPaint - t);
  }
  const asc = (a, b) => a - b;
  lat.sort(asc);
  full.sort(asc);
  const fetches = reqs.map((q) => q.done - q.start).sort(asc);
  return {
    mode: reqs.length ? "requests" : "local",
    samples: lat.length,
    inputs: r.inputs.length,
    requests: reqs.length,
    median_ms: quantile(lat, 0.5),
    p95_ms: quantile(lat, 0.95),
    full_median_ms: quantile(full, 0.5),
    full_p95_ms: quantile(full, 0.95),
    viewport: `${width}x${height}`,
    cpu_throttle: throttle,
    stale,
    fetch_median_ms: reqs.length ? +fetches[reqs.length >> 1].toFixed(1) : null,
  };
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
  ],
});
let out = {};
try {
  const page = await browser.newPage({ viewport: { width, height } });
  await page.addInitScript(instrument);
  await page.goto(base + "/", { waitUntil: "networkidle" });
  await page.waitForTimeout(1500);
  if (throttle > 1) {
    const cdp = await page.context().newCDPSession(page);
    await cdp.send("Emulation.setCPUThrottlingRate", { rate: throttle });
  }

  // The T_h slider: the range input whose id, name, aria-label or label text says so.
  const sel = await page.evaluate(() => {
    const label = (el) => [el.id, el.name, el.getAttribute("aria-label"), el.labels && [...el.labels].map((l) => l.innerText).join(" ")].join(" ");
    const el = [...document.querySelectorAll("input[type=range]")].find((el) => /t_h|T_h|\bth\b|hot/i.test(label(el)));
    return el ? "#" + el.id : null;
  });
  if (!sel) throw new Error("no T_h slider");
  const slider = page.locator(sel);
  await slider.scrollIntoViewIfNeeded();
  const box = await slider.boundingBox();
  const y = box.y + box.height / 2;
  const x = (f) => box.x + 8 + f * (box.width - 16); // the track is inset by half the thumb

  // Only the drag is measured (frames keep their whole history).
  await page.evaluate(() => {
    const r = window.__probe;
    r.inputs.length = 0;
    r.reqs.length = 0;
    r.draws.length = 0;
  });
  let from = await slider.evaluate((e) => (e.value - e.min) / (e.max - e.min));
  for (let s = 0; s < sweeps; s++) {
    const to = s % 2 === 0 ? 0.9 : 0.1;
    await page.mouse.move(x(from), y);
    await page.mouse.down();
    for (let i = 1; i <= 60; i++) {
      await page.mouse.move(x(from + ((to - from) * i) / 60), y);
      await page.waitForTimeout(16);
    }
    await page.mouse.up();
    from = to;
    await page.waitForTimeout(400);
  }
  await page.waitForTimeout(500);
  out = figures(await page.evaluate(() => window.__probe));
} catch (e) {
  out = { error: String(e).slice(0, 300) };
} finally {
  await browser.close();
  console.log(JSON.stringify(out));
}
