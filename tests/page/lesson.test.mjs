import assert from "node:assert/strict";
import { test } from "node:test";
import "./boot.mjs";

const L = await import("../../static/js/lesson.js");
const { answerText, howClose, withUnit } = await import("../../static/js/question.js");

const cold = { preset: "b10b", params: { t_h: 340 }, view: {} };
const warm = { preset: "b10b", params: { t_h: 360 }, view: { locus: "t_h" } };
const hot = { preset: "b10b", params: { t_h: 600 }, view: {} };

/** A lesson of three steps made as the editor makes it: cold, warm, hot. */
function three() {
  let l = L.retitle(L.emptyLesson(), "Warming up");
  l = L.addStep(l, cold);
  l = L.addStep(l, warm, ["locus", "nyquist"]);
  return L.addStep(l, hot, [], "Hot");
}

test("steps are added at the end with a title of their place, the charts copied", () => {
  const l = three();
  assert.deepEqual(l.steps.map((s) => s.title), ["Step 1", "Step 2", "Hot"]);
  assert.deepEqual(l.steps.map((s) => s.view.params.t_h), [340, 360, 600]);
  assert.deepEqual(l.steps[1].present, ["locus", "nyquist"]);
  assert.deepEqual(l.steps[0].present, []);
  assert.equal(l.steps[0].question, null);
  // After a step of its own choosing.
  const mid = L.addStep(l, hot, [], "Between", 0);
  assert.deepEqual(mid.steps.map((s) => s.title), ["Step 1", "Between", "Step 2", "Hot"]);
});

test("moving a step swaps it with its neighbour and stays inside the list", () => {
  const l = three();
  assert.deepEqual(L.moveStep(l, 2, -1).steps.map((s) => s.title), ["Step 1", "Hot", "Step 2"]);
  assert.deepEqual(L.moveStep(l, 0, 1).steps.map((s) => s.title), ["Step 2", "Step 1", "Hot"]);
  assert.equal(L.moveStep(l, 0, -1), l, "the first step cannot go up: the same lesson");
  assert.equal(L.moveStep(l, 2, 1), l);
  assert.deepEqual(L.moveStep(l, 0, 5).steps.map((s) => s.title), ["Step 2", "Hot", "Step 1"]);
});

test("every edit makes a new lesson that is no longer the saved one; the old is untouched", () => {
  const saved = { ...three(), id: "abcdefghijkl" };
  const edits = [
    L.editStep(saved, 1, { note: "n" }),
    L.removeStep(saved, 0),
    L.moveStep(saved, 1, 1),
    L.retitle(saved, "Other"),
    L.addStep(saved, cold),
  ];
  for (const e of edits) assert.equal(e.id, null);
  assert.equal(saved.id, "abcdefghijkl");
  assert.equal(saved.steps[1].note, "");
  assert.equal(saved.steps.length, 3);
  assert.equal(edits[0].steps[1].note, "n");
  assert.equal(edits[0].steps[0], saved.steps[0], "steps not edited are shared");
  assert.deepEqual(edits[1].steps.map((s) => s.title), ["Step 2", "Hot"]);
});

test("the body sent leaves empty fields out and a question as the API takes it", () => {
  let l = L.editStep(three(), 0, { note: "It stalls." });
  l = L.editStep(l, 1, { question: { ...L.newQuestion(), prompt: "At what T_h?", unit: "K", answer: { computed: "onset_t_h_k" } } });
  l = L.editStep(l, 2, { question: { prompt: "Runs?", kind: "choice", choices: ["yes", "no"], unit: "ignored", answer: { choice: 0 } } });
  assert.deepEqual(L.body(l), {
    title: "Warming up",
    steps: [
      { title: "Step 1", note: "It stalls.", view: cold },
      { title: "Step 2", view: warm, present: ["locus", "nyquist"], question: { prompt: "At what T_h?", kind: "number", unit: "K", answer: { computed: "onset_t_h_k" } } },
      { title: "Hot", view: hot, question: { prompt: "Runs?", kind: "choice", choices: ["yes", "no"], answer: { choice: 0 } } },
    ],
  });
  // A number question without a unit or an answer sends neither.
  assert.deepEqual(L.questionBody({ ...L.newQuestion(), prompt: "p" }), { prompt: "p", kind: "number" });
});

test("a lesson read back from the server or a file is the lesson the editor made", () => {
  const l = L.editStep(three(), 1, { note: "x", question: { ...L.newQuestion(), prompt: "q", unit: "K", answer: { value: 360 } } });
  const back = L.fromChecked(L.body(l), "abcdefghijkl");
  assert.equal(back.id, "abcdefghijkl");
  assert.deepEqual(back.steps, l.steps);
  assert.deepEqual(L.fromChecked(L.body(l)).id, null);
  // The tab's storage: a draft, or nothing usable.
  assert.deepEqual(L.fromStorage(JSON.stringify(l)), l);
  for (const bad of [null, "", "{", "[]", '{"title": 1, "steps": []}', '{"title": "t"}']) assert.equal(L.fromStorage(bad), null, String(bad));
  const partial = L.fromStorage('{"title": "t", "steps": [{"title": "a", "view": {}}, {"title": "no view"}, null]}');
  assert.deepEqual(partial.steps, [{ title: "a", view: {}, note: "", present: [], zoom: {}, question: null }]);
});

test("a step keeps its plots' zoom, sent only when there is one", () => {
  const box = [-20, 5, -100, 100];
  const l = L.addStep(L.emptyLesson(), cold, [], "Zoomed", -1, { "locus.locus": box });
  assert.deepEqual(l.steps[0].zoom, { "locus.locus": box });
  assert.deepEqual(L.body(l).steps[0].zoom, { "locus.locus": box });
  assert.equal("zoom" in L.body(three()).steps[0], false);
  assert.deepEqual(L.fromChecked(L.body(l)).steps[0].zoom, { "locus.locus": box });
});

test("the step presented stays inside the lesson", () => {
  const l = three();
  assert.deepEqual([-1, 0, 2, 3, 99].map((i) => L.clampStep(l, i)), [0, 0, 2, 2, 2]);
});

test("an answer is written with its unit and set against the one revealed", () => {
  const num = { kind: "number", unit: "K", choices: [], answer: { value: 359.9999 } };
  assert.equal(withUnit(359.9999, "K"), "360 K");
  assert.equal(withUnit(2.5, ""), "2.5");
  assert.equal(answerText(num, { value: 350 }), "350 K");
  assert.equal(answerText(num, null), "");
  assert.equal(howClose(num, { value: 350 }), "Yours is 10 K below it.");
  assert.equal(howClose(num, { value: 365 }), "Yours is 5 K above it.");
  // Within a thousandth of the answer: right on.
  assert.equal(howClose(num, { value: 360.2 }), "Right on.");
  // The difference to the answer's last digit as written: 360 K, so whole kelvin; 363.1 K, tenths.
  assert.equal(howClose(num, { value: 360.5 }), "Yours is 1 K above it.");
  const finer = { ...num, answer: { value: 363.06 } };
  assert.equal(howClose(finer, { value: 400 }), "Yours is 36.9 K above it.");
  assert.equal(howClose({ ...finer, unit: "" }, { value: 363 }), "Right on.");
  const choice = { kind: "choice", choices: ["yes", "no"], answer: { choice: 1 } };
  assert.equal(answerText(choice, { choice: 0 }), "yes");
  assert.equal(howClose(choice, { choice: 1 }), "Right.");
  assert.equal(howClose(choice, { choice: 0 }), "Not this time.");
});
