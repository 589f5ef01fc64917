// Shared by the browser tests and the browser benchmark: a real stirling-lab server on a loopback
// port and Debian's Chromium driven by playwright-core.
import { spawn } from "node:child_process";
import { once } from "node:events";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import net from "node:net";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { createInterface } from "node:readline";
import { after, before } from "node:test";
import { chromium } from "playwright-core";

export const CHROMIUM = process.env.CHROMIUM ?? "/usr/bin/chromium";

/** Where the page computes: in the browser (the core's WebAssembly module) or on the server. */
export const MODES = ["local", "server"];

/** `url` opened in `mode`: the server path is chosen in the address (`compute=server`). */
export function inMode(url, mode) {
  if (mode !== "server") return url;
  const u = new URL(url);
  u.searchParams.set("compute", "server");
  return u.href;
}

/**
 * Starts the server binary on 127.0.0.1:0 with a fresh SQLite file in a temporary folder, and
 * resolves with its URL and a stop function (which removes the folder).
 */
export async function startServer(bin = process.env.STIRLING_BIN ?? "target/debug/stirling-lab") {
  const dir = mkdtempSync(join(tmpdir(), "stirling-browser-"));
  // The request timeout is raised: the browser test files run side by side on two cores, and a
  // debug build's fit can take seconds; the timeout itself is tested in tests/reliability.rs.
  const args = ["serve", "--addr", "127.0.0.1:0", "--db", join(dir, "browser.db"), "--request-timeout-secs", "120"];
  const child = spawn(bin, args, {
    stdio: ["ignore", "pipe", "inherit"],
    env: { ...process.env, RUST_LOG: "warn" },
  });
  const lines = createInterface({ input: child.stdout });
  const [line] = await Promise.race([
    once(lines, "line"),
    once(child, "exit").then(() => { throw new Error(`${bin} exited before listening`); }),
  ]);
  const url = line.trim().split(" ").pop();
  if (!url.startsWith("http://127.0.0.1:")) throw new Error(`unexpected server line: ${line}`);
  return {
    url,
    async stop() {
      child.kill("SIGTERM");
      await once(child, "exit");
      rmSync(dir, { recursive: true, force: true });
    },
  };
}

export async function launch() {
  return chromium.launch({
    executablePath: CHROMIUM,
    args: [
      "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
    ],
  });
}

/** Waits until the page has drawn at least `n` analyses. */
export async function redraws(page, n = 1) {
  await page.waitForFunction((k) => Number(document.body.dataset.redraws || 0) >= k, n, { timeout: 20000 });
  return page.evaluate(() => Number(document.body.dataset.redraws));
}

/** Waits until the page has drawn at least `n` simulations (the time domain runs once its
 * panel comes near the screen); returns how many it has. */
export async function sims(page, n = 1, timeout = 20000) {
  await page.waitForFunction((k) => Number(document.body.dataset.sims || 0) >= k, n, { timeout });
  return page.evaluate(() => Number(document.body.dataset.sims));
}

/** Clicks a control of the page's toolbar: on a phone it is behind More, opened first. */
export async function tool(page, selector) {
  const more = page.locator("#tools");
  if ((await more.isVisible()) && (await more.getAttribute("aria-expanded")) !== "true") await more.click();
  await page.click(selector);
}

/** Drags a range input's thumb to the fraction `to` of its track, in `steps` mouse moves. */
export async function dragSlider(page, selector, to, steps = 20) {
  const el = page.locator(selector);
  const box = await el.boundingBox();
  const { min, max, value } = await el.evaluate((e) => ({ min: +e.min, max: +e.max, value: +e.value }));
  const from = (value - min) / (max - min);
  const thumb = 8; // half the thumb's width: the track is inset by it
  const x = (f) => box.x + thumb + f * (box.width - 2 * thumb);
  const y = box.y + box.height / 2;
  await page.mouse.move(x(from), y);
  await page.mouse.down();
  for (let i = 1; i <= steps; i++) {
    await page.mouse.move(x(from + ((to - from) * i) / steps), y);
    await page.waitForTimeout(16);
  }
  await page.mouse.up();
}

/**
 * One server and one browser for a test file: registers `before`/`after` and returns
 * `{ base, open(path, viewport) }`; `open` resolves with the page (after its first redraw)
 * and the errors its console reports.
 */
export function suite() {
  let server, browser;
  before(async () => {
    server = await startServer();
    browser = await launch();
  });
  after(async () => {
    await browser?.close();
    await server?.stop();
  });
  const url = (path = "/") => (path.startsWith("http") ? path : server.url + path);
  return {
    /** The server's origin, http://127.0.0.1:PORT. */
    get base() {
      return server.url;
    },
    /** The page at `path` in `mode` (see MODES), after its first redraw; `device` adds to the
     * page's options (a phone's `{isMobile: true, hasTouch: true}`). */
    async open(path, viewport = { width: 1440, height: 1000 }, mode = "local", device = {}) {
      const page = await browser.newPage({ viewport, ...device });
      const errors = [];
      page.on("pageerror", (e) => errors.push(e.message));
      page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
      await page.goto(inMode(url(path), mode));
      await redraws(page);
      const computed = await page.locator("#compute-mode").getAttribute("data-mode");
      if (computed !== mode) throw new Error(`the page computes ${computed}, not ${mode}`);
      return { page, errors };
    },
    /** The browser, for tests that need their own context. */
    get browser() {
      return browser;
    },
  };
}

/** A loopback TCP proxy to `port` that can drop every connection and refuse new ones. */
export function proxy(port) {
  const open = new Set();
  let refusing = false;
  const server = net.createServer((client) => {
    if (refusing) return client.destroy();
    const upstream = net.connect(port, "127.0.0.1");
    for (const [a, b] of [[client, upstream], [upstream, client]]) {
      open.add(a);
      a.on("close", () => { open.delete(a); b.destroy(); });
      a.on("error", () => b.destroy());
      a.pipe(b);
    }
  });
  return {
    server,
    listen: () => new Promise((ok) => server.listen(0, "127.0.0.1", () => ok(`http://127.0.0.1:${server.address().port}`))),
    cut() {
      refusing = true;
      for (const s of open) s.destroy();
    },
    restore() {
      refusing = false;
    },
    close: () => new Promise((ok) => { for (const s of open) s.destroy(); server.close(ok); }),
  };
}

const AXE = readFileSync("node_modules/axe-core/axe.min.js", "utf8");

/** axe-core's violations on the page as it is now, one line each. */
export async function violations(page) {
  await page.evaluate(AXE);
  return page.evaluate(async () => {
    const r = await window.axe.run(document, { resultTypes: ["violations"] });
    return r.violations.map((v) => `${v.id}: ${v.nodes.map((n) => n.target.join(" ")).join(", ")}`);
  });
}

/**
 * A classroom for a test file: one server, one browser, and a proxy to the server the students
 * reach it through (see `proxy`), started before the file's tests and stopped after. `open(base,
 * path, viewport, colorScheme, device)` opens a page in a context of its own (downloads taken),
 * after its first redraw, with the errors its console reports.
 */
export function classroom() {
  const room = {};
  before(async () => {
    room.server = await startServer();
    room.browser = await launch();
    room.relay = proxy(Number(new URL(room.server.url).port));
    room.via = await room.relay.listen();
  });
  after(async () => {
    await room.browser?.close();
    await room.relay?.close();
    await room.server?.stop();
  });
  room.open = async (base, path, viewport, colorScheme = "light", device = {}) => {
    const context = await room.browser.newContext({ viewport, colorScheme, acceptDownloads: true, ...device });
    const page = await context.newPage();
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    await page.goto(base + path);
    await redraws(page);
    return { page, errors, context };
  };
  return room;
}
