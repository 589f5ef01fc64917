// Design to requirements in the page's design worker, timed as the user waits for it: from the
// press of "Design" (or "Start it here") to the answer read on the main thread (the Design panel's
// `#design-status[data-ms]`: the message to the worker, the search in the `design` module, the
// answer back), for the problems `cargo bench --bench api` times natively.
// Usage: node scripts/bench-design.mjs BASE_URL [runs]   (runs default 5; a server running the
// release binary at BASE_URL). A phone: BENCH_CPU_THROTTLE=4. Prints one JSON line per problem:
// {problem, ms: [...], median_ms, evaluations}.
// Chromium is /usr/bin/chromium (or $CHROMIUM); playwright-core from the project's node_modules.
import { chromium } from "playwright-core";

const [base, runsArg] = process.argv.slice(2);
if (!base) {
  console.error("usage: node scripts/bench-design.mjs BASE_URL [runs]");
  process.exit(2);
}
const runs = Number(runsArg ?? 5);
const throttle = Number(process.env.BENCH_CPU_THROTTLE || 1);
const ALTERNATOR = "load_kind=alternator&load_motor_constant_n_per_a=2&load_coil_resistance_ohm=0.5&load_inductance_h=0.01&load_load_resistance_ohm=4";
// The bodies of core/benches/api.rs, as page addresses.
const PROBLEMS = [
  { problem: "3 variables, 2 requirements, 16 starts", path: `/?${ALTERNATOR}&dv=k_d::,m_d::,a::&dr=onset_t_h_k::400,frequency_hz:13:14&dstarts=16`, button: "#design-run", status: "design-status" },
  { problem: "20-point Pareto front over 3 variables", path: `/?${ALTERNATOR}&lin_y=0.004&dv=k_d::,m_d::,load.load_resistance_ohm::&dr=frequency_hz:12:15&dpar=max:load_power_w,min:onset_t_h_k,20`, button: "#design-run", status: "design-status" },
  { problem: "start it here, b10b at 340 K", path: "/?t_h=340", button: "#start-here-run", status: "start-here-status" },
];

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--no-first-run"],
});
try {
  for (const p of PROBLEMS) {
    const page = await browser.newPage({ viewport: { width: 1440, height: 900 } });
    await page.goto(base + p.path);
    await page.waitForFunction(() => Number(document.body.dataset.redraws || 0) > 0, null, { timeout: 20000 });
    if (throttle > 1) {
      const cdp = await page.context().newCDPSession(page);
      await cdp.send("Emulation.setCPUThrottlingRate", { rate: throttle });
    }
    await page.locator(p.button).scrollIntoViewIfNeeded();
    const ms = [];
    for (let i = 0; i < runs; i++) {
      await page.evaluate((id) => { delete document.getElementById(id).dataset.ms; }, p.status);
      await page.click(p.button);
      await page.waitForFunction((id) => document.getElementById(id).dataset.ms !== undefined, p.status, { timeout: 120000 });
      ms.push(Number(await page.getAttribute(`#${p.status}`, "data-ms")));
    }
    const sorted = [...ms].sort((a, b) => a - b);
    console.log(JSON.stringify({ problem: p.problem, cpu_throttle: throttle, ms, median_ms: sorted[Math.floor(sorted.length / 2)] }));
    await page.close();
  }
} finally {
  await browser.close();
}
