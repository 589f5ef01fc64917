// Slider input to painted plots in Chromium while dragging: drags the T_h slider across its
// track and back several times and reports the median and p95 of the time from each input event
// to the animation frame after the redraw it caused (performance marks in static/app.js).
// Usage: cargo build --release && node scripts/bench-browser.mjs [sweeps]
import { dragSlider, launch, redraws, startServer } from "../tests/browser/harness.mjs";

const sweeps = Number(process.argv[2] ?? 6);
const server = await startServer(process.env.STIRLING_BIN ?? "target/release/stirling-lab");
const browser = await launch();
try {
  const page = await browser.newPage({ viewport: { width: 1440, height: 1000 } });
  await page.goto(server.url + "/");
  await redraws(page);
  await page.evaluate(() => {
    const p = window.__stirlingPerf;
    p.marks.length = 0;
    p.fetch = [];
    p.render = [];
  });
  for (let i = 0; i < sweeps; i++) {
    await dragSlider(page, "#s-t_h", i % 2 === 0 ? 0.95 : 0.05, 60);
  }
  await page.waitForTimeout(200);
  const perf = await page.evaluate(() => window.__stirlingPerf);
  const q = (xs, p) => {
    const s = xs.slice().sort((a, b) => a - b);
    return +s[Math.min(s.length - 1, Math.floor(p * s.length))].toFixed(2);
  };
  console.log(JSON.stringify({
    samples: perf.marks.length,
    input_to_paint_median_ms: q(perf.marks, 0.5),
    input_to_paint_p95_ms: q(perf.marks, 0.95),
    fetch_median_ms: q(perf.fetch, 0.5),
    render_median_ms: q(perf.render, 0.5),
  }));
} finally {
  await browser.close();
  await server.stop();
}
