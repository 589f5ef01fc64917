import { launch, redraws, startServer } from "../tests/browser/harness.mjs";
const server = await startServer("target/release/stirling-lab");
const browser = await launch();
const page = await browser.newPage({ viewport: { width: 1440, height: 1000 } });
await page.goto(server.url + "/");
await redraws(page);
const r = await page.evaluate(async () => {
  const out = { get: [], health: [], presets: [] };
  for (let i = 0; i < 40; i++) {
    let t = performance.now(); await (await fetch("/api/analysis?t_h=" + (600 + i))).text(); out.get.push(performance.now() - t);
    t = performance.now(); await (await fetch("/api/health")).text(); out.health.push(performance.now() - t);
    t = performance.now(); await (await fetch("/api/presets")).text(); out.presets.push(performance.now() - t);
  }
  const med = (a) => a.sort((x, y) => x - y)[a.length >> 1].toFixed(2);
  return { get: med(out.get), health: med(out.health), presets: med(out.presets) };
});
console.log(r);
await browser.close(); await server.stop();
