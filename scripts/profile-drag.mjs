// Where the page's CPU time goes while T_h is dragged: Chromium's sampling profiler (CDP
// Profiler) over the same drag as scripts/latency.mjs (sweeps of 60 mouse moves 16 ms apart
// between 0.9 and 0.1 of the track, a 400 ms pause after each), its samples' self time summed by
// the file of the function they were in. "(program)" is the browser's own work outside any script
// (style, layout, paint, the compositor's main-thread part); "(idle)" is left out of the shares.
// Usage: node scripts/profile-drag.mjs BASE_URL [sweeps]   (opens BASE_URL + "/"; sweeps default 4)
// LATENCY_VIEWPORT and LATENCY_CPU_THROTTLE as for scripts/latency.mjs. PROFILE_OUT=file.cpuprofile
// also writes the raw profile (for DevTools). Prints one JSON line {viewport, cpu_throttle,
// busy_ms, by_file: [[file, share_pct, self_ms]...], top_functions: [[name file:line, share_pct]...]}.
import { writeFileSync } from "node:fs";
import { chromium } from "playwright-core";

const [base, sweepsArg] = process.argv.slice(2);
if (!base) {
  console.error("usage: node scripts/profile-drag.mjs BASE_URL [sweeps]");
  process.exit(2);
}
const sweeps = Number(sweepsArg ?? 4);
const [width, height] = (process.env.LATENCY_VIEWPORT || "1440x900").split("x").map(Number);
const throttle = Number(process.env.LATENCY_CPU_THROTTLE || 1);

/** A sample's place: the script file's name, or the profiler's own category ("(program)"...). */
function fileOf(frame) {
  if (!frame.url) return frame.functionName.startsWith("(") ? frame.functionName : "(native)";
  return new URL(frame.url).pathname.replace(/^\/static\//, "");
}

/** Self time per node from the samples and their time deltas (microseconds). */
function summarize(profile) {
  const self = new Map();
  profile.samples.forEach((id, i) => self.set(id, (self.get(id) ?? 0) + (profile.timeDeltas[i] ?? 0)));
  const byFile = new Map();
  const byFunction = new Map();
  for (const node of profile.nodes) {
    const us = self.get(node.id) ?? 0;
    if (!us) continue;
    const file = fileOf(node.callFrame);
    byFile.set(file, (byFile.get(file) ?? 0) + us);
    const name = `${node.callFrame.functionName || "(anonymous)"} ${file}:${node.callFrame.lineNumber + 1}`;
    byFunction.set(name, (byFunction.get(name) ?? 0) + us);
  }
  byFile.delete("(idle)");
  const busy = [...byFile.values()].reduce((a, b) => a + b, 0);
  const share = (us) => +((100 * us) / busy).toFixed(1);
  const sorted = (m, n) => [...m].filter(([k]) => !k.startsWith("(idle)")).sort((a, b) => b[1] - a[1]).slice(0, n);
  return {
    viewport: `${width}x${height}`,
    cpu_throttle: throttle,
    busy_ms: +(busy / 1000).toFixed(0),
    by_file: sorted(byFile, 20).map(([f, us]) => [f, share(us), +(us / 1000).toFixed(0)]),
    top_functions: sorted(byFunction, 15).map(([f, us]) => [f, share(us)]),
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
  await page.goto(base + "/", { waitUntil: "networkidle" });
  await page.waitForTimeout(1500);
  const cdp = await page.context().newCDPSession(page);
  if (throttle > 1) await cdp.send("Emulation.setCPUThrottlingRate", { rate: throttle });
  const slider = page.locator("#s-t_h");
  await slider.scrollIntoViewIfNeeded();
  const box = await slider.boundingBox();
  const y = box.y + box.height / 2;
  const x = (f) => box.x + 8 + f * (box.width - 16); // the track is inset by half the thumb
  await cdp.send("Profiler.enable");
  await cdp.send("Profiler.setSamplingInterval", { interval: 200 });
  await cdp.send("Profiler.start");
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
  const { profile } = await cdp.send("Profiler.stop");
  if (process.env.PROFILE_OUT) writeFileSync(process.env.PROFILE_OUT, JSON.stringify(profile));
  out = summarize(profile);
} catch (e) {
  out = { error: String(e).slice(0, 300) };
} finally {
  await browser.close();
  console.log(JSON.stringify(out));
}
