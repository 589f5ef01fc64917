// The lesson editor (a dialog): the current view added as a step, steps retitled, noted, moved,
// shown (a preview), set again from the page, removed, each with perhaps a question for the
// class; the lesson saved (a link, /l/{id}), exported as JSON and imported (checked by the core).
// The draft is kept in this browser's storage, so a reload or a closed tab loses nothing.

import { bodyOf, describeError, postJson } from "./api.js";
import { META } from "./boot.js";
import { $, el } from "./dom.js";
import { downloadJson } from "./export.js";
import * as L from "./lesson.js";
import { copyButton } from "./share.js";
import { paramText } from "./units.js";

const DRAFT = "stirling-lesson-draft";


/** A short description of a step's view: its preset and the parameters that differ from it. */
function summary(step, presetParams) {
  const v = step.view;
  const changed = Object.entries(v.params).filter(([k, x]) => presetParams(v.preset)?.[k] !== x).map(([k, x]) => paramText(k, x));
  const load = v.view?.load && v.view.load.kind !== "none" ? [`load: ${v.view.load.kind}`] : [];
  const shows = step.present.length ? [`shows ${step.present.join(" and ")}`] : [];
  const zoomed = Object.keys(step.zoom ?? {}).map((k) => `${k.split(".")[0]} zoomed`);
  return [v.preset, ...changed, ...load, ...shows, ...zoomed].join(" · ");
}

/**
 * @param {object} o {view() (the page's view as a step keeps it: {preset, params, view}),
 *   present() (the charts shown large now), zoom() (the plots zoomed now, by `panel.chart`), presetParams(id), preview(step, i, lessonId) (shows
 *   step i on the page), presentLesson(lesson, i) (presents it from step i), opened (a lesson the page was
 *   opened with, or null)}
 */
export function createLessonEditor({ view, present, zoom, presetParams, preview, presentLesson, opened }) {
  let lesson = opened ?? L.fromStorage(localStorage.getItem(DRAFT)) ?? L.emptyLesson();
  const dialog = $("lesson-dialog");

  function keep() {
    localStorage.setItem(DRAFT, JSON.stringify(lesson));
    $("lesson-open").textContent = lesson.steps.length ? `Lesson (${lesson.steps.length})` : "Lesson";
  }
  function set(next, rebuild = true) {
    lesson = next;
    keep();
    if (!lesson.id) $("lesson-saved").hidden = true;
    if (rebuild) draw();
  }
  const error = (message) => {
    $("lesson-error").textContent = message;
    $("lesson-error").hidden = !message;
  };

  function questionEditor(i, step) {
    const q = step.question;
    const box = el("fieldset", { className: "step-q" }, el("legend", { textContent: "Question for the class" }));
    const kind = el("select");
    kind.setAttribute("aria-label", `Step ${i + 1}: question`);
    for (const [v, t] of [["", "None"], ["number", "A number (with its unit)"], ["choice", "Multiple choice"]]) kind.append(el("option", { value: v, textContent: t, selected: (q?.kind ?? "") === v }));
    kind.addEventListener("change", () => set(L.editStep(lesson, i, { question: kind.value ? { ...L.newQuestion(), ...(q ?? {}), kind: kind.value, answer: null } : null })));
    box.append(el("label", { className: "inline" }, "Kind ", kind));
    if (!q) return box;
    const prompt = el("input", { type: "text", value: q.prompt, maxLength: 300, placeholder: q.kind === "number" ? "At what T_h does this engine start?" : "Will this engine run?" });
    prompt.setAttribute("aria-label", `Step ${i + 1}: question asked`);
    prompt.addEventListener("input", () => set(L.editStep(lesson, i, { question: { ...lesson.steps[i].question, prompt: prompt.value } }), false));
    box.append(el("label", {}, "Asked ", prompt));
    if (q.kind === "choice") {
      const choices = el("textarea", { rows: 3, value: q.choices.join("\n"), placeholder: "One choice a line (2 to 6)" });
      choices.setAttribute("aria-label", `Step ${i + 1}: choices, one a line`);
      const right = el("select", {});
      right.setAttribute("aria-label", `Step ${i + 1}: the right choice`);
      const fill = () => {
        const cur = lesson.steps[i].question;
        right.replaceChildren(el("option", { value: "", textContent: "No answer to reveal" }), ...cur.choices.map((c, k) => el("option", { value: String(k), textContent: c || `Choice ${k + 1}`, selected: cur.answer?.choice === k })));
      };
      choices.addEventListener("input", () => {
        const list = choices.value.split("\n").map((c) => c.trim()).filter(Boolean);
        const cur = lesson.steps[i].question;
        set(L.editStep(lesson, i, { question: { ...cur, choices: list, answer: cur.answer && cur.answer.choice < list.length ? cur.answer : null } }), false);
        fill();
      });
      right.addEventListener("change", () => set(L.editStep(lesson, i, { question: { ...lesson.steps[i].question, answer: right.value === "" ? null : { choice: Number(right.value) } } }), false));
      fill();
      box.append(el("label", {}, "Choices ", choices), el("label", {}, "Answer ", right));
    } else {
      const unit = el("input", { type: "text", value: q.unit, maxLength: 16, size: 6, placeholder: "K" });
      unit.setAttribute("aria-label", `Step ${i + 1}: unit`);
      unit.addEventListener("input", () => set(L.editStep(lesson, i, { question: { ...lesson.steps[i].question, unit: unit.value } }), false));
      const how = el("select", {});
      how.setAttribute("aria-label", `Step ${i + 1}: answer`);
      const hasLoad = step.view.view?.load && step.view.view.load.kind !== "none";
      const giving = q.answering === "value" || (q.answer?.value != null && !q.answer?.computed);
      how.append(el("option", { value: "", textContent: "No answer to reveal" }), el("option", { value: "value", textContent: "A number I give", selected: giving }));
      for (const f of META.design_figures.filter((f) => hasLoad || !f.needs_load)) {
        how.append(el("option", { value: `computed:${f.id}`, textContent: `Computed: ${f.label} (${f.unit})`, selected: q.answer?.computed === f.id }));
      }
      const value = el("input", { type: "number", step: "any", value: q.answer?.value ?? "", hidden: !giving, placeholder: "the answer" });
      value.setAttribute("aria-label", `Step ${i + 1}: the answer`);
      how.addEventListener("change", () => {
        const cur = lesson.steps[i].question;
        let answer = null, unitNow = cur.unit;
        // A number given: none until it is typed (an empty box is no answer, never 0).
        if (how.value === "value") answer = Number.isFinite(value.valueAsNumber) ? { value: value.valueAsNumber } : null;
        else if (how.value.startsWith("computed:")) {
          const id = how.value.slice(9);
          answer = { computed: id };
          // The figure's unit is the question's unless one was typed.
          if (!unitNow) unitNow = META.design_figures.find((f) => f.id === id)?.unit ?? "";
        }
        value.hidden = how.value !== "value";
        set(L.editStep(lesson, i, { question: { ...cur, answer, unit: unitNow, answering: how.value === "value" ? "value" : undefined } }));
      });
      value.addEventListener("input", () => set(L.editStep(lesson, i, { question: { ...lesson.steps[i].question, answer: Number.isFinite(value.valueAsNumber) ? { value: value.valueAsNumber } : null } }), false));
      box.append(el("label", { className: "inline" }, "Unit ", unit), el("label", {}, "Answer ", how, value));
    }
    return box;
  }

  function draw() {
    $("lesson-title").value = lesson.title;
    $("lesson-empty").hidden = lesson.steps.length > 0;
    for (const id of ["lesson-present", "lesson-save", "lesson-export"]) $(id).disabled = !lesson.steps.length;
    $("lesson-steps").replaceChildren(...lesson.steps.map((step, i) => {
      const n = i + 1;
      const title = el("input", { type: "text", value: step.title, maxLength: 120 });
      title.setAttribute("aria-label", `Step ${n}: title`);
      title.addEventListener("input", () => set(L.editStep(lesson, i, { title: title.value }), false));
      const note = el("textarea", { rows: 2, value: step.note, maxLength: 2000, placeholder: "What you say at this step (shown beside the plots)" });
      note.setAttribute("aria-label", `Step ${n}: note`);
      note.addEventListener("input", () => set(L.editStep(lesson, i, { note: note.value }), false));
      const button = (text, label, onClick, disabled = false) => {
        const b = el("button", { type: "button", textContent: text, disabled, title: label });
        b.setAttribute("aria-label", label);
        b.addEventListener("click", onClick);
        return b;
      };
      return el("li", { className: "lesson-step" },
        el("div", { className: "step-head" },
          el("span", { className: "step-n", textContent: String(n) }), title,
          button("↑", `Move step ${n} up`, () => set(L.moveStep(lesson, i, -1)), i === 0),
          button("↓", `Move step ${n} down`, () => set(L.moveStep(lesson, i, 1)), i === lesson.steps.length - 1),
          button("Show", `Show step ${n} on the page`, () => preview(lesson.steps[i], i, lesson.id)),
          button("Set from page", `Set from page: step ${n} shows the page as it is now`, () => set(L.editStep(lesson, i, { view: view(), present: present(), zoom: zoom() }))),
          button("Remove", `Remove step ${n}`, () => set(L.removeStep(lesson, i)))),
        note,
        el("p", { className: "hint step-summary", textContent: summary(step, presetParams) }),
        questionEditor(i, step));
    }));
  }

  // Beside the page, not over it: the page stays live, so a step is set there and added here.
  $("lesson-open").addEventListener("click", () => {
    error("");
    draw();
    if (!dialog.open) dialog.show();
  });
  $("lesson-close").addEventListener("click", () => dialog.close());
  // Not modal, so the browser leaves Escape to the page: it closes the editor when inside it.
  dialog.addEventListener("keydown", (e) => {
    if (e.key === "Escape") {
      e.preventDefault();
      dialog.close();
      $("lesson-open").focus();
    }
  });
  $("lesson-title").addEventListener("input", () => set(L.retitle(lesson, $("lesson-title").value), false));
  $("lesson-add").addEventListener("click", () => {
    set(L.addStep(lesson, view(), present(), "", lesson.steps.length - 1, zoom()));
    $("lesson-steps").lastElementChild?.querySelector("input")?.focus();
  });
  $("lesson-present").addEventListener("click", () => {
    dialog.close();
    presentLesson(lesson, 0);
  });

  /** Saves the lesson (unless it is the saved one): its id, or null when refused (said in the dialog). */
  async function save() {
    if (lesson.id) return lesson.id;
    error("");
    const { status, body: b } = await postJson("/api/lessons", L.body(lesson));
    if (status !== 201) {
      error(`The lesson cannot be saved: ${describeError(b)}`);
      if (!dialog.open) dialog.show();
      return null;
    }
    set({ ...lesson, id: b.id }, false);
    $("lesson-url").value = new URL(b.url, location.origin).href;
    $("lesson-saved").hidden = false;
    return b.id;
  }
  $("lesson-save").addEventListener("click", () => save().catch((e) => error(`The lesson cannot be saved: ${e.message}`)));
  copyButton("lesson-copy", "lesson-url", "lesson-copied");
  $("lesson-export").addEventListener("click", () => downloadJson(`stirling-lab-lesson-${(lesson.title || "untitled").replace(/[^\w-]+/g, "-").toLowerCase()}.json`, L.body(lesson)));
  $("lesson-import").addEventListener("click", () => $("lesson-file").click());
  $("lesson-file").addEventListener("change", async () => {
    const file = $("lesson-file").files[0];
    $("lesson-file").value = "";
    if (!file) return;
    error("");
    try {
      const res = await fetch("/api/lessons/check", { method: "POST", headers: { "content-type": "application/json" }, body: await file.text() });
      const b = await bodyOf(res);
      if (!res.ok) return error(`${file.name} is not a lesson this page takes: ${describeError(b)}`);
      set(L.fromChecked(b));
    } catch (e) {
      error(`${file.name} cannot be read: ${e.message}`);
    }
  });
  keep();
  return {
    get lesson() {
      return lesson;
    },
    save,
  };
}
