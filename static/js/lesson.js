// A lesson as the page edits it: a title and steps, each a view of the page (the engine and the
// view, as a saved configuration keeps them) with a title, a note, the charts shown large and
// perhaps a question for the class. Every edit makes a new lesson (the one before is untouched,
// so a draft can be compared and kept); an edited lesson is no longer the saved one (`id` goes:
// a saved lesson never changes). What a lesson may hold is the core's to check: `body()` is what
// the server is sent.

/** A lesson with no steps. */
export const emptyLesson = () => ({ id: null, title: "", steps: [] });

/** The question a step starts with when one is added: a number the class predicts. */
export const newQuestion = () => ({ prompt: "", kind: "number", choices: [], unit: "", answer: null });

const edited = (lesson, steps, more = {}) => ({ ...lesson, ...more, id: null, steps });

/** `lesson` with a step of `view` (`{preset, params, view}`), the charts shown large and the
 * plots' zoom (`{"panel.chart": [x0, x1, y0, y1]}`) at its end (or after `at`). */
export function addStep(lesson, view, present = [], title = "", at = lesson.steps.length - 1, zoom = {}) {
  const step = { title: title || `Step ${lesson.steps.length + 1}`, note: "", view, present: [...present], zoom: { ...zoom }, question: null };
  const steps = [...lesson.steps];
  steps.splice(at + 1, 0, step);
  return edited(lesson, steps);
}

/** Step `i` moved by `by` places (kept inside the list). */
export function moveStep(lesson, i, by) {
  const j = Math.max(0, Math.min(lesson.steps.length - 1, i + by));
  if (j === i) return lesson;
  const steps = [...lesson.steps];
  const [s] = steps.splice(i, 1);
  steps.splice(j, 0, s);
  return edited(lesson, steps);
}

export function removeStep(lesson, i) {
  return edited(lesson, lesson.steps.filter((_, k) => k !== i));
}

/** Step `i` with the fields of `patch` replaced. */
export function editStep(lesson, i, patch) {
  return edited(lesson, lesson.steps.map((s, k) => (k === i ? { ...s, ...patch } : s)));
}

export const retitle = (lesson, title) => edited(lesson, lesson.steps, { title });

/** A question as the server takes it (empty fields left out; `answering`, the editor's choice of
 * how the answer is given, is the page's own). */
export function questionBody(q) {
  const out = { prompt: q.prompt, kind: q.kind };
  if (q.kind === "choice") out.choices = q.choices;
  if (q.kind === "number" && q.unit) out.unit = q.unit;
  if (q.answer) out.answer = q.answer;
  return out;
}

/** The lesson as `POST /api/lessons` takes it. */
export function body(lesson) {
  return {
    title: lesson.title,
    steps: lesson.steps.map((s) => ({
      title: s.title,
      ...(s.note ? { note: s.note } : {}),
      view: s.view,
      ...(s.present.length ? { present: s.present } : {}),
      ...(Object.keys(s.zoom ?? {}).length ? { zoom: s.zoom } : {}),
      ...(s.question ? { question: questionBody(s.question) } : {}),
    })),
  };
}

/** A lesson the server checked or stored (`GET /api/lessons/{id}`, an imported file's check). */
export function fromChecked(l, id = null) {
  return {
    id,
    title: l.title,
    steps: l.steps.map((s) => ({
      title: s.title,
      note: s.note ?? "",
      view: s.view,
      present: s.present ?? [],
      zoom: s.zoom ?? {},
      question: s.question ? { ...newQuestion(), ...s.question, choices: s.question.choices ?? [], unit: s.question.unit ?? "", answer: s.question.answer ?? null } : null,
    })),
  };
}

/** The lesson as kept in a tab's storage, or null when what is there is not one. */
export function fromStorage(text) {
  try {
    const l = JSON.parse(text ?? "null");
    if (!l || typeof l.title !== "string" || !Array.isArray(l.steps)) return null;
    return { id: typeof l.id === "string" ? l.id : null, title: l.title, steps: l.steps.filter((s) => s && s.view && typeof s.title === "string").map((s) => ({ note: "", present: [], zoom: {}, question: null, ...s })) };
  } catch {
    return null;
  }
}

/** Where the presented lesson is: its step, clamped to the lesson. */
export const clampStep = (lesson, i) => Math.max(0, Math.min(lesson.steps.length - 1, i));
