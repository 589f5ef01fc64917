// A lesson and a question for the class (issue 25), as a teacher and three students meet them:
// the teacher on a projector builds a five-step lesson from the page's views (one step with a
// question), saves, exports and imports it, presents it live; two students on laptops and one on
// a phone (dark) follow each step through a classroom network this test cuts and restores, step
// back on their own and follow again, answer on their phones; the teacher sees the count live,
// across a reload, closes the question and reveals the answer the core computed — marked on the
// histogram and shown on every phone. axe-clean in each state.
import assert from "node:assert/strict";
import { mkdirSync, readFileSync } from "node:fs";
import { test } from "node:test";
import { classroom, redraws, violations } from "./harness.mjs";

const SHOTS = "target/browser";
mkdirSync(SHOTS, { recursive: true });
const PROJECTOR = { width: 1920, height: 1080 };
const LAPTOP = { width: 1440, height: 900 };
const PHONE = { width: 390, height: 844 };

const room = classroom();
const { open } = room;

const until = (page, fn, arg, timeout = 10000) => page.waitForFunction(fn, arg, { timeout });
const text = (page, sel) => page.locator(sel).innerText();
const stepTitle = (page, title) => until(page, (t) => document.getElementById("lesson-step-title").textContent === t, title);

/** Sets the page as a step should show it, then adds it with `title` and `note`. */
async function addStep(page, set, title, note) {
  await set();
  await redraws(page, 1);
  await page.click("#lesson-open");
  await page.click("#lesson-add");
  const n = await page.locator(".lesson-step").count();
  await page.fill(`[aria-label="Step ${n}: title"]`, title);
  await page.fill(`[aria-label="Step ${n}: note"]`, note);
  await page.click("#lesson-close");
  return n;
}

test("a teacher builds a five-step lesson with a question, presents it live, and sees how many predicted the onset", async (t) => {
  const teacher = await open(room.server.url, "/", PROJECTOR);
  const tp = teacher.page;
  const started = Date.now();

  // ---------------------------------------------------------------- building the lesson
  await tp.click("#lesson-open");
  await tp.fill("#lesson-title", "Warming up a Stirling engine");
  assert.equal(await tp.locator("#lesson-present").isDisabled(), true, "nothing to present yet");
  await tp.click("#lesson-close");
  await addStep(tp, () => tp.fill("#n-t_h", "340"), "The cold engine", "At 340 K every pole is in the left half-plane: it stalls.");
  await addStep(tp, () => tp.fill("#n-t_h", "350"), "Warming up", "The dominant pair moves right as T_h rises.");
  // The third step zooms the root locus to where the pair will cross.
  await addStep(tp, async () => {
    await tp.fill("#n-t_h", "355");
    await redraws(tp, 1);
    const box = await tp.locator("#plot-locus").boundingBox();
    await tp.mouse.move(box.x + box.width * 0.55, box.y + box.height * 0.3);
    await tp.mouse.wheel(0, -300);
    await until(tp, () => document.getElementById("plot-locus").dataset.range);
  }, "Predict the onset", "Where will the pair cross the axis?");
  const zoomed = await tp.locator("#plot-locus").getAttribute("data-range");
  await addStep(tp, async () => {
    await tp.fill("#n-t_h", "600");
    await tp.fill("#n-b_p", "0.3");
  }, "Friction", "More piston friction stalls it again.");
  await addStep(tp, async () => {
    await tp.fill("#n-b_p", "0.1");
    await tp.selectOption("#load-kind", "damper");
  }, "A load", "A damper on the piston is more dynamics in the loop.");
  await tp.click("#lesson-open");
  assert.equal(await tp.locator(".lesson-step").count(), 5);
  // Reordered and back: the fifth step up one and down one.
  await tp.click('[aria-label="Move step 5 up"]');
  assert.equal(await tp.inputValue('[aria-label="Step 4: title"]'), "A load");
  await tp.click('[aria-label="Move step 4 down"]');
  assert.equal(await tp.inputValue('[aria-label="Step 5: title"]'), "A load");
  // The third step asks the class for the onset, which the core computes.
  await tp.selectOption('[aria-label="Step 3: question"]', "number");
  await tp.fill('[aria-label="Step 3: question asked"]', "At what T_h does this engine start?");
  await tp.selectOption('[aria-label="Step 3: answer"]', "computed:onset_t_h_k");
  assert.equal(await tp.inputValue('[aria-label="Step 3: unit"]'), "K", "the figure's unit");
  assert.match(await tp.locator(".lesson-step").nth(0).locator(".step-summary").innerText(), /T_h = 340 K/);
  assert.match(await tp.locator(".lesson-step").nth(4).locator(".step-summary").innerText(), /load: damper/);
  assert.match(await tp.locator(".lesson-step").nth(2).locator(".step-summary").innerText(), /locus zoomed/);
  assert.doesNotMatch(await tp.locator(".lesson-step").nth(1).locator(".step-summary").innerText(), /zoomed/);
  assert.deepEqual(await violations(tp), [], "the editor is accessible");
  await tp.screenshot({ path: `${SHOTS}/lesson-editor.png` });
  // A preview: step 1 on the page.
  await tp.click('[aria-label="Show step 1 on the page"]');
  await until(tp, () => document.getElementById("n-t_h").value === "340");

  // Exported and imported again: checked by the core, the same lesson.
  const [dl] = await Promise.all([tp.waitForEvent("download"), tp.click("#lesson-export")]);
  const file = JSON.parse(readFileSync(await dl.path(), "utf8"));
  assert.equal(file.steps.length, 5);
  assert.equal(file.steps[2].question.answer.computed, "onset_t_h_k");
  await tp.setInputFiles("#lesson-file", { name: "lesson.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(file)) });
  await until(tp, () => document.querySelectorAll(".lesson-step").length === 5);
  // A broken file is refused with the field named, and the lesson stays.
  file.steps[1].view.params.t_h = -5;
  await tp.setInputFiles("#lesson-file", { name: "broken.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(file)) });
  await tp.locator("#lesson-error").waitFor({ state: "visible" });
  assert.match(await text(tp, "#lesson-error"), /steps\[1\]\.view\.t_h/);
  assert.equal(await tp.locator(".lesson-step").count(), 5);

  // Saved: a link to it.
  await tp.click("#lesson-save");
  await tp.locator("#lesson-saved").waitFor({ state: "visible" });
  const link = await tp.inputValue("#lesson-url");
  assert.match(link, /\/l\/[A-Za-z0-9_-]{12}$/);
  const built = (Date.now() - started) / 1000;
  t.diagnostic(`the lesson was built, checked and saved in ${built.toFixed(0)} s of the page's time`);

  // ---------------------------------------------------------------- presenting live
  await tp.click("#lesson-present");
  await until(tp, () => document.body.classList.contains("presenting") && document.getElementById("lesson-step-title").textContent === "The cold engine");
  assert.equal(await tp.inputValue("#n-t_h"), "340");
  await tp.click("#present-bar-live");
  await tp.locator("#live-code:not(:empty)").waitFor();
  const code = (await text(tp, "#live-code")).trim();
  await tp.click("#live-close");
  // Pressed again, the projector's button shows the session running, never starts a second one.
  assert.equal(await text(tp, "#present-bar-live"), `Live ${code}`);
  await tp.click("#present-bar-live");
  await tp.locator("#live-dialog").waitFor({ state: "visible" });
  assert.equal((await text(tp, "#live-code")).trim(), code);
  await tp.click("#live-close");
  const path = `/live/${code.replace("-", "")}`;
  const students = [await open(room.via, path, LAPTOP), await open(room.via, path, LAPTOP, "dark")];
  for (const { page } of students) {
    await stepTitle(page, "The cold engine");
    assert.match(await text(page, "#lesson-note"), /it stalls/);
    assert.equal(await page.inputValue("#n-t_h"), "340");
  }
  // The clicker's Page Down: every follower at the next step.
  await tp.keyboard.press("PageDown");
  await stepTitle(tp, "Warming up");
  for (const { page } of students) await stepTitle(page, "Warming up");
  // A late joiner on a phone starts at the teacher's step.
  const phone = await open(room.via, path, PHONE, "dark", { isMobile: true, hasTouch: true });
  students.push(phone);
  await stepTitle(phone.page, "Warming up");
  assert.equal(await phone.page.inputValue("#n-t_h"), "350");
  // A student steps back on their own, and follows again.
  const own = students[0].page;
  assert.equal(await own.locator("#lesson-next").isDisabled(), true, "never ahead of the class");
  await own.click("#lesson-prev");
  await stepTitle(own, "The cold engine");
  await until(own, () => document.body.dataset.live === "exploring");
  assert.match(await text(own, "#lesson-where"), /step 1 of 5 · the class is at step 2/);
  await tp.keyboard.press("ArrowRight");
  await stepTitle(tp, "Predict the onset");
  await own.waitForTimeout(300);
  assert.equal(await text(own, "#lesson-step-title"), "The cold engine", "exploring stays where it is");
  await own.click("#live-follow");
  await stepTitle(own, "Predict the onset");
  for (const { page } of students) await stepTitle(page, "Predict the onset");
  // The step's zoom on the projector and on every follower's root locus.
  for (const page of [tp, ...students.map((s) => s.page)]) {
    await until(page, (r) => document.getElementById("plot-locus").dataset.range === r, zoomed);
  }
  assert.deepEqual(await violations(tp), [], "the projector view with a lesson is accessible");

  // ---------------------------------------------------------------- the question
  await tp.click("#lesson-ask");
  for (const { page } of students) await page.locator("#question-card:not([hidden])").waitFor();
  assert.equal(await tp.locator("#lesson-ask").isHidden(), true, "asked once: its count, not a second question");
  // What the class predicts is hidden on every screen until the reveal: the onset's readout,
  // the badge's reasons (in words), the T_h slider's band, the locus's crossing labels.
  const hidden = (page) => until(page, () => document.body.dataset.conceal === "onset_t_h_k"
    && ["r-onset", "locus-summary"].every((id) => getComputedStyle(document.getElementById(id)).visibility === "hidden")
    && getComputedStyle(document.querySelector("#status .why")).visibility === "hidden");
  for (const page of [tp, ...students.map((s) => s.page)]) await hidden(page);
  assert.equal(await tp.locator("#r-frequency").evaluate((e) => getComputedStyle(e).visibility), "visible", "the rest shows");
  assert.equal(await text(phone.page, "#question-prompt"), "At what T_h does this engine start?");
  assert.deepEqual(await violations(phone.page), [], "the phone's question is accessible");
  await phone.page.screenshot({ path: `${SHOTS}/lesson-phone-question.png` });
  const answerIt = async (page, v) => {
    await page.fill("#question-value", String(v));
    await page.click("#question-form button[type=submit]");
    await until(page, (x) => document.getElementById("question-status").textContent.includes(`Your answer: ${x} K`), String(v));
  };
  await answerIt(students[0].page, 350);
  await answerIt(students[1].page, 345);
  await answerIt(students[1].page, 365); // changed their mind: still one answer
  await answerIt(phone.page, 360);
  const count = (n) => until(tp, (k) => document.querySelector("#tally-box .tally-head strong")?.textContent === `${k} answered`, n);
  await count(3);
  // A reload on the phone keeps its answer and its identity: no second vote.
  await phone.page.reload();
  await redraws(phone.page);
  await phone.page.locator("#question-card:not([hidden])").waitFor();
  await until(phone.page, () => document.getElementById("question-status").textContent.includes("Your answer: 360 K"));
  await answerIt(phone.page, 358);
  await tp.waitForTimeout(600);
  await count(3);
  // The classroom's network drops; the students come back; the teacher reloads the projector.
  room.relay.cut();
  for (const { page } of students) await until(page, () => document.body.dataset.live === "reconnecting");
  room.relay.restore();
  for (const { page } of students) await until(page, () => document.body.dataset.live === "following", null, 15000);
  await tp.reload();
  await redraws(tp);
  await stepTitle(tp, "Predict the onset");
  await count(3);
  assert.equal(await tp.locator("#question-tally .histogram .bin").count() > 0, true, "a histogram");
  assert.equal(await tp.locator("#question-tally .histogram .mark").count(), 0, "the answer not shown before the reveal");
  assert.deepEqual(await violations(tp), [], "the count on the projector is accessible");
  await tp.screenshot({ path: `${SHOTS}/lesson-projector-count.png` });

  // Closed: answers refused; revealed: on every phone, and marked on the histogram.
  await tp.click("#tally-close");
  for (const { page } of students) await until(page, () => document.getElementById("question-card").dataset.state === "closed");
  assert.equal(await phone.page.locator("#question-value").isDisabled(), true);
  await tp.click("#tally-reveal");
  for (const { page } of students) {
    await until(page, () => document.getElementById("question-card").dataset.state === "revealed");
    assert.match(await text(page, "#question-status"), /The answer: 360 K\./);
  }
  await tp.locator("#question-tally .histogram .mark").waitFor({ state: "attached" });
  for (const page of [tp, ...students.map((s) => s.page)]) {
    await until(page, () => !document.body.dataset.conceal && getComputedStyle(document.getElementById("r-onset")).visibility === "visible");
  }
  assert.match(await text(tp, "#tally-box"), /The answer: 360 K \(computed for this engine\)/);
  assert.match(await text(phone.page, "#question-status"), /Your answer: 358 K\. The answer: 360 K\./);
  for (const { page } of students) assert.deepEqual(await violations(page), [], "a revealed question is accessible");
  await tp.screenshot({ path: `${SHOTS}/lesson-projector-reveal.png` });
  await phone.page.screenshot({ path: `${SHOTS}/lesson-phone-reveal.png` });

  // On to the load: the followers go with it.
  await tp.keyboard.press("PageDown");
  await tp.keyboard.press("PageDown");
  await stepTitle(tp, "A load");
  for (const { page } of students) {
    await stepTitle(page, "A load");
    await until(page, () => document.getElementById("load-kind").value === "damper");
  }
  for (const p of [teacher, ...students]) assert.deepEqual(p.errors, [], "no page error");
  t.diagnostic(`the whole class taken through in ${((Date.now() - started) / 1000).toFixed(0)} s`);
});

test("a lesson's link opens it at its first step, ready to present", async () => {
  const res = await fetch(`${room.server.url}/api/lessons`, {
    method: "POST",
    headers: { "content-type": "application/json" },
    body: JSON.stringify({ title: "By link", steps: [
      { title: "First", note: "One.", view: { params: { t_h: 345 } } },
      { title: "Second", view: { params: { t_h: 370 } } },
    ] }),
  });
  assert.equal(res.status, 201);
  const { url } = await res.json();
  const { page, errors } = await open(room.server.url, url, LAPTOP);
  await stepTitle(page, "First");
  assert.equal(await page.inputValue("#n-t_h"), "345");
  assert.equal(await page.title(), "By link (lesson) — stirling-lab");
  await page.click("#lesson-next");
  await stepTitle(page, "Second");
  assert.equal(await page.inputValue("#n-t_h"), "370");
  // Undo goes back a step's view.
  await page.keyboard.press("Control+z");
  await until(page, () => document.getElementById("n-t_h").value === "345");
  await stepTitle(page, "First");
  await page.keyboard.press("Control+Shift+z");
  await stepTitle(page, "Second");
  assert.equal(await page.inputValue("#n-t_h"), "370");
  assert.deepEqual(await violations(page), []);
  assert.deepEqual(errors, []);
  const missing = await fetch(`${room.server.url}/l/AAAAAAAAAAAA`);
  assert.equal(missing.status, 404);
});
