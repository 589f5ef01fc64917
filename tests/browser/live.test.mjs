// Live classroom sessions (issue 13), as a teacher and three students meet them: the teacher on a
// projector starts a session and drags T_h; two students on laptops and one on a phone follow.
// The students reach the server through a TCP proxy this test can cut and restore, as a
// classroom's Wi-Fi does (Chromium's offline mode does not close an open event stream).
import assert from "node:assert/strict";
import { mkdirSync } from "node:fs";
import { test } from "node:test";
import jsQR from "jsqr";
import { classroom, dragSlider, redraws, violations } from "./harness.mjs";

const SHOTS = "target/browser";
mkdirSync(SHOTS, { recursive: true });
const PROJECTOR = { width: 1920, height: 1080 };
const LAPTOP = { width: 1440, height: 900 };
const PHONE = { width: 390, height: 844 };
/** The longest a student may wait for what the teacher shows. */
const FOLLOW_MS = 1000;

const room = classroom();
const { open } = room;

const live = (page) => page.evaluate(() => document.body.dataset.live);
const status = (page) => page.locator("#status").getAttribute("data-state");
const tH = (page) => page.locator("#n-t_h").inputValue();
const until = (page, fn, arg, timeout = 10000) => page.waitForFunction(fn, arg, { timeout });
const liveIs = (page, mode, timeout) => until(page, (m) => document.body.dataset.live === m, mode, timeout);

/** Drags the T_h slider of `page` near the cold end of its track, below the onset (the track is
 * fine around the onset and coarse beyond it: track.js). */
async function dragThCold(page) {
  await dragSlider(page, "#s-t_h", 0.02, 12);
}

test("a teacher's session: three students follow, see a drag within a second, explore, survive a cut and see it end", async (t) => {
  const teacher = await open(room.server.url, "/", PROJECTOR);
  const tp = teacher.page;

  // Starting: the code, the address to type and a QR code of it.
  await tp.getByRole("button", { name: "Present live" }).click();
  const dialog = tp.locator("#live-dialog");
  await dialog.waitFor({ state: "visible" });
  const code = (await tp.locator("#live-code").innerText()).trim();
  assert.match(code, /^[A-Z2-9]{5}-[A-Z2-9]{5}$/);
  const url = await tp.locator("#live-url").inputValue();
  assert.equal(url, `${room.server.url}/live/${code.replace("-", "")}`);
  const qr = await tp.locator("#live-qr svg").screenshot();
  const png = await tp.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = Object.assign(document.createElement("canvas"), { width: img.width, height: img.height });
    const g = c.getContext("2d");
    g.drawImage(img, 0, 0);
    return { w: img.width, h: img.height, data: Array.from(g.getImageData(0, 0, img.width, img.height).data) };
  }, qr.toString("base64"));
  assert.equal(jsQR(Uint8ClampedArray.from(png.data), png.w, png.h)?.data, url, "the QR code is the address");
  assert.deepEqual(await violations(tp), [], "the dialog is accessible");
  await tp.screenshot({ path: `${SHOTS}/live-teacher-dialog.png` });

  // Three students by the link, through the classroom's network.
  const path = `/live/${code}`;
  const students = [
    await open(room.via, path, LAPTOP),
    await open(room.via, path, LAPTOP, "dark"),
    await open(room.via, path, PHONE, "dark"),
  ];
  for (const { page } of students) await liveIs(page, "following");
  await until(tp, () => document.getElementById("live-followers").textContent.startsWith("3 "), null, 8000);
  await tp.locator("#live-close").click();
  assert.match(await tp.locator("#live-words").innerText(), new RegExp(`${code}.*3`));

  // The teacher drags T_h below the onset: every student sees STALLED and the same T_h at once.
  await dragThCold(tp);
  await until(tp, () => document.getElementById("status").dataset.state === "stalled", null);
  const shown = await tH(tp);
  const t0 = Date.now();
  await Promise.all(students.map(({ page }) =>
    until(page, (v) => document.getElementById("n-t_h").value === v && document.getElementById("status").dataset.state === "stalled", shown, FOLLOW_MS)));
  const waited = Date.now() - t0;
  assert.ok(waited <= FOLLOW_MS, `students caught up ${waited} ms after the teacher's page`);
  t.diagnostic(`three students showed the teacher's T_h = ${shown} K ${waited} ms after the teacher's page did`);
  for (const { page } of students) assert.match(new URL(page.url()).pathname, new RegExp(`/live/${code}`), "a follower's address stays the session's");
  await students[2].page.screenshot({ path: `${SHOTS}/live-student-phone-dark.png` });
  await students[0].page.screenshot({ path: `${SHOTS}/live-student-laptop.png` });
  assert.deepEqual(await violations(students[2].page), [], "following on a phone is accessible");

  // A student who moves a slider explores on their own; the session goes on without them.
  const [a, b] = students.map((s) => s.page);
  await a.fill("#n-b_p", "0.2");
  await a.press("#n-b_p", "Enter");
  await liveIs(a, "exploring");
  await b.getByRole("button", { name: /explore/i }).click();
  await liveIs(b, "exploring");
  await tp.fill("#n-t_h", "650");
  await tp.press("#n-t_h", "Enter");
  await until(students[2].page, () => document.getElementById("n-t_h").value === "650", null, FOLLOW_MS * 3);
  assert.notEqual(await tH(a), "650", "an exploring student keeps their own engine");
  assert.equal(await a.locator("#n-b_p").inputValue(), "0.2");
  // Following again shows the teacher's state at once.
  await a.getByRole("button", { name: /follow/i }).click();
  await liveIs(a, "following");
  assert.equal(await tH(a), "650");
  assert.equal(await status(a), "running");
  // The teacher states a requirement (design to requirements): the class sees it in the Design
  // panel and as a band on the root locus.
  await tp.selectOption("#design-add-req", "frequency_hz");
  await tp.click("#design-add-req-go");
  await tp.fill("#design-r-frequency_hz-min", "13");
  await tp.press("#design-r-frequency_hz-min", "Enter");
  await until(a, () => document.getElementById("design-r-frequency_hz-min")?.value === "13", null, FOLLOW_MS * 3);
  assert.match(await a.locator("#locus-legend").innerText(), /shaded: where the design's requirements want the dominant poles/);
  assert.equal(await live(a), "following", "a problem received is not the student's own change");
  // A student who saves gets an ordinary saved configuration of what they see, and goes on
  // following.
  await a.click("#save");
  await a.fill("#save-name", "from the lecture");
  await a.click("#save-submit");
  await a.waitForSelector("#save-done:not([hidden])");
  const link = await a.inputValue("#share-url");
  assert.match(link, /\/c\/[A-Za-z0-9_-]+$/);
  const record = await (await fetch(`${room.server.url}/api/configs/${link.split("/c/")[1]}`)).json();
  assert.equal(record.params.t_h, 650);
  assert.equal(record.name, "from the lecture");
  await a.keyboard.press("Escape");
  assert.equal(await live(a), "following");

  // The network drops: the students say they are reconnecting and keep the last state; back,
  // they show what the teacher changed meanwhile.
  room.relay.cut();
  for (const page of [a, students[2].page]) await liveIs(page, "reconnecting", 5000);
  assert.match(await a.locator("#live-words").innerText(), /reconnecting/i);
  assert.equal(await tH(a), "650", "the last state received stays");
  await tp.fill("#n-t_h", "600");
  await tp.press("#n-t_h", "Enter");
  // Restored once the server has the new state (the students cannot have seen it).
  for (let t = Date.now(); ; ) {
    const now = await (await fetch(`${room.server.url}/api/live/${code}`)).json();
    if (now.state.params.t_h === 600) break;
    assert.ok(Date.now() - t < 5000, "the teacher's change reaches the server");
    await new Promise((r) => setTimeout(r, 50));
  }
  room.relay.restore();
  for (const page of [a, students[2].page]) {
    await liveIs(page, "following", 10000);
    await until(page, () => document.getElementById("n-t_h").value === "600", null, 5000);
  }
  await liveIs(b, "exploring", 5000);

  // The teacher ends it: every student is told, and keeps the page to explore.
  await tp.locator("#live-end").click();
  for (const { page } of students) await liveIs(page, "ended", 5000);
  assert.match(await a.locator("#live-words").innerText(), /has ended/);
  assert.equal(await live(tp), "off");
  assert.ok(await tp.locator("#present-live").isVisible(), "the teacher can start another");
  assert.deepEqual(await violations(a), [], "an ended session's page is accessible");

  // The link afterwards says so too.
  const late = await open(room.server.url, path, LAPTOP);
  await liveIs(late.page, "ended");
  for (const p of [teacher, ...students, late]) assert.deepEqual(p.errors, []);
});

test("a link to no session says so, with what to check", async () => {
  const context = await room.browser.newContext({ viewport: PHONE });
  const page = await context.newPage();
  const res = await page.goto(`${room.server.url}/live/ABCDE-FGHJK`);
  assert.equal(res.status(), 404);
  assert.match(await page.locator("body").innerText(), /No live session has this code/);
  assert.deepEqual(await violations(page), []);
  await context.close();
});
