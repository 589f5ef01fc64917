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
  await page.evaluate(() => { window.__stirlingPerf.marks.length = 0; });
  for (let i = 0; i < sweeps; i++) {
    await dragSlider(page, "#s-t_h", i % 2 === 0 ? 0.95 : 0.05, 60);
  }
  await page.waitForTimeout(200);
  const marks = await page.evaluate(() => window.__stirlingPerf.marks.slice());
  marks.sort((a, b) => a - b);
  const q = (p) => marks[Math.min(marks.length - 1, Math.floor(p * marks.length))];
  console.log(JSON.stringify({
    samples: marks.length,
    median_ms: +q(0.5).toFixed(2),
    p95_ms: +q(0.95).toFixed(2),
    max_ms: +marks[marks.length - 1].toFixed(2),
  }));
} finally {
  await browser.close();
  await server.stop();
}
