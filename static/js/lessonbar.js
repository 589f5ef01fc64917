// Presenting a lesson: the bar with the step's title and note (beside the plots in present mode),
// Previous and Next (buttons, the arrow keys, and Page Up / Page Down as a presenter's clicker
// sends them); in a live session the followers' pages follow each step, and at a step with a
// question the teacher asks the class and sees the count live, closes it and reveals the answer.
// A follower sees the step it is at and may step on its own (Follow again returns).

import { bodyOf, describeError } from "./api.js";
import { $ } from "./dom.js";
import { clampStep, fromChecked, questionBody } from "./lesson.js";
import { conceal, drawTally } from "./question.js";

const ASKED = "stirling-live-question"; // this tab's question being counted: {code, qid, step}
const PRESENTING = "stirling-lesson-presenting"; // this tab's lesson being presented: {lesson, step}
const TALLY_EVERY_MS = 100; // the answer-to-tally benchmark: scripts/bench-live.mjs --answers

const lessons = new Map(); // id → the stored lesson, fetched once
async function lessonById(id) {
  if (!lessons.has(id)) {
    lessons.set(id, fetch(`/api/lessons/${id}`).then(async (r) => {
      if (!r.ok) throw new Error((await bodyOf(r)).error);
      return fromChecked(await r.json(), id);
    }));
  }
  try {
    return await lessons.get(id);
  } catch (e) {
    lessons.delete(id);
    throw e;
  }
}

/**
 * @param {object} o {show(step) (the page shows the step: its engine, view and charts),
 *   presenter() (live.js's presenter, when this page presents live), follower (a follower's, or
 *   null), save(lesson) (the lesson's id, saved first when it has none), onStep() (the step
 *   changed: publish), leave() (presentation mode ends), redraw() (the plots drawn again: a
 *   figure the class predicts is hidden or shown)}
 */
export function createLessonBar({ show, presenter, follower, save, onStep, leave, redraw }) {
  let lesson = null;
  let step = 0;
  let mine = null; // a follower stepping on its own: the step it is at
  let asked = JSON.parse(sessionStorage.getItem(ASKED) ?? "null");
  let timer = null;
  const bar = $("lesson-bar");

  function draw() {
    if (!follower) {
      if (lesson) sessionStorage.setItem(PRESENTING, JSON.stringify({ lesson, step }));
      else sessionStorage.removeItem(PRESENTING);
    }
    bar.hidden = !lesson;
    document.body.toggleAttribute("data-lesson", !!lesson);
    if (!lesson) return;
    const at = mine ?? step;
    const s = lesson.steps[at];
    const behind = mine !== null && mine !== step ? ` · the class is at step ${step + 1}` : "";
    $("lesson-where").textContent = `${lesson.title} · step ${at + 1} of ${lesson.steps.length}${behind}`;
    $("lesson-step-title").textContent = s.title;
    $("lesson-note").textContent = s.note;
    $("lesson-note").hidden = !s.note;
    $("lesson-prev").disabled = at === 0;
    // A follower steps back on their own, never ahead of the class.
    $("lesson-next").disabled = at === (follower ? step : lesson.steps.length - 1);
    const live = presenter()?.session;
    // Asked once: the count of that question, until the teacher hides it and asks anew.
    const counting = asked && asked.lesson === lesson.id && asked.step === step;
    $("lesson-ask").hidden = !(s.question && live && !follower) || counting;
    $("lesson-leave").hidden = !!follower;
    $("lesson-edit").hidden = !!follower;
  }

  function go(i) {
    if (!lesson) return;
    if (follower) {
      // A follower steps on its own (back, up to the class's step); the presenter's step waits
      // behind Follow again.
      mine = Math.min(clampStep(lesson, i), step);
      if (mine === step) return rejoin();
      follower.explore();
      show(lesson.steps[mine]);
      return draw();
    }
    // The step moves after the page does, so that Undo's record of the page before has the
    // step before.
    const next = clampStep(lesson, i);
    show(lesson.steps[next]);
    step = next;
    draw();
    onStep();
  }

  /** A follower back at the class's step. */
  function rejoin() {
    mine = null;
    follower?.follow();
    draw();
  }

  // ---------------------------------------------------------------- the teacher's question

  const session = () => presenter()?.session;
  /** A request of the presenter's (its token), with a JSON `body` if given. */
  const authorized = (method = "GET", body) => ({
    method,
    headers: { authorization: `Bearer ${session().token}`, accept: "application/json", ...(body ? { "content-type": "application/json" } : {}) },
    ...(body ? { body: JSON.stringify(body) } : {}),
  });

  async function poll() {
    const s = session();
    if (!asked || !s || asked.code !== s.code) return stopCounting();
    try {
      const res = await fetch(`/api/live/${s.code}/questions/${asked.qid}`, authorized());
      if (res.status === 404 || res.status === 403) return stopCounting();
      if (!res.ok) return;
      const t = await res.json();
      showTally(true);
      // What the class predicts stays hidden on the projector too, until it is revealed.
      conceal(t.revealed ? null : t.answer?.computed ?? null, redraw);
      drawTally($("tally-box"), t);
      $("tally-close").hidden = !t.open;
      $("tally-reveal").hidden = t.revealed || !t.answer;
      // Closed and settled: the count no longer moves.
      if (!t.open) {
        clearInterval(timer);
        timer = null;
      }
    } catch {
      // Offline a moment: the next poll catches up.
    }
  }
  function count() {
    clearInterval(timer);
    timer = setInterval(poll, TALLY_EVERY_MS);
    poll();
  }
  function stopCounting() {
    clearInterval(timer);
    timer = null;
    asked = null;
    sessionStorage.removeItem(ASKED);
    showTally(false);
    conceal(null, redraw);
    draw();
  }
  function showTally(on) {
    $("question-tally").hidden = !on;
    document.body.toggleAttribute("data-tally", on);
  }

  $("lesson-ask").addEventListener("click", async () => {
    const s = session(), q = lesson?.steps[step].question;
    if (!s || !q) return;
    $("tally-error").hidden = true;
    const res = await fetch(`/api/live/${s.code}/questions`, authorized("POST", questionBody(q)));
    const b = await bodyOf(res);
    if (res.status !== 201) {
      $("tally-error").textContent = `The question cannot be asked: ${describeError(b)}`;
      $("tally-error").hidden = false;
      showTally(true);
      return;
    }
    asked = { code: s.code, qid: b.question_id, lesson: lesson.id, step };
    sessionStorage.setItem(ASKED, JSON.stringify(asked));
    draw();
    count();
  });
  const settle = (what) => async () => {
    const s = session();
    if (!s || !asked) return;
    await fetch(`/api/live/${s.code}/questions/${asked.qid}/${what}`, authorized("POST")).catch(() => {});
    poll();
  };
  $("tally-close").addEventListener("click", settle("close"));
  $("tally-reveal").addEventListener("click", settle("reveal"));
  $("tally-hide").addEventListener("click", stopCounting);

  // ---------------------------------------------------------------- moving

  $("lesson-prev").addEventListener("click", () => go((mine ?? step) - 1));
  $("lesson-next").addEventListener("click", () => go((mine ?? step) + 1));
  $("lesson-leave").addEventListener("click", () => {
    lesson = null;
    stopCounting();
    draw();
    onStep();
    leave();
  });
  addEventListener("keydown", (e) => {
    if (!lesson || e.ctrlKey || e.metaKey || e.altKey || document.querySelector("dialog[open]")) return;
    const typing = e.target instanceof HTMLElement && e.target.matches("input, textarea, select, [contenteditable]");
    // A clicker's Page Up / Page Down always turn the step; the arrows only where they move nothing else.
    const clicker = e.key === "PageDown" || e.key === "PageUp";
    const arrow = (e.key === "ArrowRight" || e.key === "ArrowLeft") && !typing;
    if (!(clicker && !(typing && e.target.matches("textarea, input[type=text], input[type=number]"))) && !arrow) return;
    e.preventDefault();
    go((mine ?? step) + (e.key === "PageDown" || e.key === "ArrowRight" ? 1 : -1));
  });

  // A lesson presented and a question being counted when this page was reloaded go on (the
  // page's own state comes back from its address).
  const before = !follower && JSON.parse(sessionStorage.getItem(PRESENTING) ?? "null");
  if (before?.lesson?.steps?.length) {
    lesson = before.lesson;
    step = clampStep(lesson, before.step);
    draw();
  }

  return {
    /** Presents `l` from step `i` (saved first: a live session names it by its id). */
    async present(l, i = 0) {
      const id = await save(l);
      if (!id) return false;
      lesson = { ...l, id };
      mine = null;
      go(i);
      return true;
    },
    /** The lesson step a live state names (a follower's page): shown beside the plots. The step,
     * when it is another than the one before (its plots' zoom is the page's to apply), else null. */
    async follow(at) {
      if (!at) {
        lesson = null;
        draw();
        return null;
      }
      const before = lesson && `${lesson.id}:${step}`;
      try {
        lesson = await lessonById(at.id);
        step = clampStep(lesson, at.step);
        draw();
        return before === `${lesson.id}:${step}` ? null : lesson.steps[step];
      } catch {
        lesson = null;
        draw();
        return null;
      }
    },
    /** Following again (the live bar's button): the presenter's step. */
    rejoin() {
      mine = null;
      draw();
    },
    /** The step presented (Undo's record of it). */
    get step() {
      return lesson && !follower ? step : null;
    },
    /** Undo or redo took the page back to step `i`'s record: the bar goes with it. */
    restoreStep(i) {
      if (!lesson || follower || i == null) return;
      step = clampStep(lesson, i);
      draw();
      onStep();
    },
    /** Step `i` of the lesson with this id shown from the editor: the bar goes there too. */
    showFromEditor(id, i) {
      if (!lesson || follower || lesson.id !== id) return false;
      go(i);
      return true;
    },
    /** Once this page presents live: a question counted before a reload is counted again. */
    resume() {
      if (asked && session()?.code === asked.code) count();
    },
    /** Whether a lesson is being presented. */
    get presenting() {
      return !!lesson;
    },
    /** What a live state says of the lesson: `{id, step}`, or nothing. */
    at: () => (lesson && !follower ? { id: lesson.id, step } : null),
    redraw: draw,
  };
}
