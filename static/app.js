// The dashboard's wiring. The inputs, every answer and the refused values live in one store
// (js/store.js); each panel is a module registered once (js/panels/index.js) that says what work
// it wants and draws its answer; js/work.js asks the core for that work — in this browser by its
// WebAssembly module, or on the server. Every change is drawn once per animation frame; during a
// drag a panel off screen waits until it comes near or the drag ends; the address bar is written
// when a change settles.

import { CORE_MODULES, PRESETS } from "./js/boot.js";
import { createCompute } from "./js/compute.js";
import { createAnimation } from "./js/animate.js";
import { boxFor, choice, clearInvalid, createControls, markInvalid, ONSET_PARAM } from "./js/controls.js";
import { $ } from "./js/dom.js";
import { perFrame } from "./js/frame.js";
import { createHandout, PRINT_SCALE } from "./js/handout.js";
import { createHistory } from "./js/history.js";
import { fromChecked } from "./js/lesson.js";
import { createLessonBar } from "./js/lessonbar.js";
import { createLessonEditor } from "./js/lessonpanel.js";
import { startFollowing, startPresenting } from "./js/livebar.js";
import { PANELS } from "./js/panels/index.js";
import { hide } from "./js/plot/kit.js";
import { createPresentation } from "./js/present.js";
import { createQuestionCard } from "./js/question.js";
import { createRegistry } from "./js/registry.js";
import { createSharing, importedState, record, savedBanner } from "./js/share.js";
import { applyView, createState, currentParams, fromQuery, setField, toQuery, viewOf } from "./js/state.js";
import { createStore } from "./js/store.js";
import { paramText } from "./js/units.js";
import { createWork } from "./js/work.js";

const store = createStore(createState(), perFrame(requestAnimationFrame, queueMicrotask));
const state = store.inputs;
let compute = null; // compute.js: where the numbers come from
let work = null; // work.js: the panels' work, once compute is there
let follower = null; // livebar.js: this page following a live session
let presenter = null; // livebar.js: this page presenting one
let lastChanged = null; // the parameter changed last: the one a refusal without a field is about

// A saved configuration the page was opened with (/c/{id}), or null.
const savedEl = $("saved-config");
const saved = savedEl ? JSON.parse(savedEl.dataset.json) : null;
// The live session this page follows (/live/{code}), or null.
const liveEl = $("live-session");
const liveSession = liveEl ? { code: liveEl.dataset.code, ended: liveEl.dataset.ended } : null;
// The lesson the page was opened with (/l/{id}), or null.
const lessonEl = $("lesson-data");
const openedLesson = lessonEl ? JSON.parse(lessonEl.dataset.json) : null;

/** What went wrong that no box is to blame for, under the readouts. */
function showError(message) {
  $("error").textContent = message;
  $("error").hidden = false;
}

function applyTheme(theme) {
  document.documentElement.dataset.theme = theme;
  $("theme").textContent = theme === "dark" ? "Light" : "Dark";
  $("theme").setAttribute("aria-pressed", String(theme === "dark"));
}
applyTheme(localStorage.getItem("stirling-theme") ?? (matchMedia("(prefers-color-scheme: dark)").matches ? "dark" : "light"));

// ------------------------------------------------------------------ changes and history

// A lesson being presented: its step is part of each record (Undo of Next goes back a step).
const history = createHistory(
  () => ({ preset: state.preset, presetParams: state.presetParams, overrides: { ...state.overrides }, load: state.load, lessonStep: lessonBar.step }),
  ({ lessonStep, ...s }) => {
    acceptAll();
    store.change((i) => Object.assign(i, s, { overrides: { ...s.overrides } }));
    lessonBar.restoreStep(lessonStep);
  },
);

/** A change of the engine by the user: one step of history (a drag: one in all); a follower explores. */
function edit(mutate, gesture = null) {
  follower?.explore();
  if (gesture && store.gesture !== gesture) for (const p of registry.panels) p.hold?.();
  history.before(gesture);
  store.change(mutate, gesture);
}

/** The parameter (or load field, `load.<name>`) `name` set to `si` (SI) by a slider, a box or a
 * plot. */
function change(name, si, gesture = null) {
  lastChanged = name;
  store.accept(name);
  controls.follow(name);
  edit((s) => setField(s, name, si), gesture);
}

/** A drag ended: views follow the data again, and what waits for a settled state runs. */
function settle() {
  history.end();
  for (const p of registry.panels) p.release?.();
  store.settle();
}

/** Inputs replaced as a whole (undo, another preset, a file, a live state): nothing is refused. */
function acceptAll() {
  for (const n of Object.keys(store.refused)) store.accept(n);
}
/** The user's own inputs replaced as a whole: one step of history. */
function replace(next) {
  acceptAll();
  edit((s) => Object.assign(s, next));
}

const controls = createControls(store, { change, settle });
const tip = $("tooltip");
const calls = {
  call: (op, body, lane, onProgress) => compute.call(op, body, lane, onProgress),
  cancel: (lane) => compute.cancel(lane),
};
// What a panel's factory is given (`ctx`): the store, the plots' tooltip, `compute.call(op, body,
// lane, onProgress)` for work run on demand (`compute.cancel(lane)` stops it), the frequency unit, the user's changes (`change(name, si)` of a
// parameter, `edit(mutate)` of the engine: a step of history; `touched()`: a form edited the
// inputs in place), another panel by key, a choice's buttons, the parameter changed last, `again`,
// and the refused boxes' marking.
const registry = createRegistry(PANELS, {
  store,
  tip,
  compute: calls,
  freqUnit: () => state.freq_unit,
  change,
  edit,
  touched: () => store.change(() => {}),
  panel: (key) => registry.get(key),
  choice: (attr, key) => choice(store, attr, key),
  lastChanged: () => lastChanged,
  /** The work of `key` runs again at the next change, however alike its inputs. */
  again: (key) => work?.again(key),
  markInvalid,
  clearInvalid,
  boxFor,
});

// ------------------------------------------------------------------ drawing

/** The plots made again on their elements (another theme, presentation mode), from the answers. */
function mount() {
  hide(tip);
  for (const p of registry.panels) {
    for (const chart of Object.values(p.charts ?? {})) {
      // The plots drawn before stop watching their elements.
      for (const u of chart.plot?.uplots() ?? []) u.destroy();
      const els = chart.ids.map((id) => $(id));
      for (const el of els) el.replaceChildren();
      chart.plot = chart.make(els);
      chart.fill(chart.plot);
    }
  }
}

// During a drag a panel off screen is not drawn: it is drawn when it comes near (within a screen's
// height, so that a plot scrolled to is already current) or the drag ends. Its work that waits
// for the screen runs only once it is near.
const nearScreen = new Map();
let everywhere = false; // the handout is being prepared: every panel counts as on screen
const near = (p) => everywhere || !p.element || nearScreen.get(p.element) === true;
const renders = new Map();
const owed = new Set();
for (const p of registry.panels) {
  if (!p.render) continue;
  const render = () => {
    if (store.gesture && !near(p)) return owed.add(p);
    owed.delete(p);
    p.render(store.result(p.uses ?? p.key), state);
  };
  renders.set(p, render);
  store.subscribe(p.watch ?? ((s) => [s.entry(p.key)]), render);
}
const repay = (which) => {
  for (const p of [...owed]) if (which(p)) store.renew(renders.get(p));
};
store.subscribe((s) => s.gesture, (g) => g === null && repay(() => true));
for (const id of new Set(registry.panels.map((p) => p.element).filter(Boolean))) {
  new IntersectionObserver(([e]) => {
    nearScreen.set(id, e.isIntersecting);
    if (!e.isIntersecting) return;
    repay((p) => p.element === id);
    work?.run();
  }, { rootMargin: "100% 0px" }).observe($(id));
}
// The print forms (the handout's list of every parameter) follow each settled change.
store.subscribe((s) => (s.gesture ? null : [currentParams(s.inputs), s.inputs.overrides, s.inputs.load]), (settled) => {
  if (settled) for (const p of registry.panels) p.print?.();
});

// ------------------------------------------------------------------ the address bar and banner

/** The saved record's view, the base its unsaved variants are written against. */
const savedBase = saved && (() => {
  const s = createState();
  applyView(s, saved.view);
  s.preset = false;
  return s;
})();
const query = () => (saved ? toQuery(state, savedBase) : toQuery(state));

/** The address holds the view: on /c/{id} only what differs from the saved record. */
function writeAddress() {
  // A follower's address stays the session's while it follows.
  if (follower && !follower.exploring) return window.history.replaceState(null, "", location.pathname);
  let q = query();
  if (compute && !compute.local && compute.forced) q += `${q ? "&" : ""}compute=server`;
  window.history.replaceState(null, "", q ? `${location.pathname}?${q}` : location.pathname);
}
// Not on every step of a drag (writing the address costs a tenth of one): when it settles.
store.subscribe((s) => (s.gesture ? null : [query(), follower?.exploring]), (q) => q && writeAddress());
addEventListener("pagehide", writeAddress);
store.subscribe((s) => s.changes, () => presenter?.publish());

if (saved) {
  store.subscribe((s) => (s.gesture ? null : query()), (q) => q !== null && savedBanner(saved, Object.keys(state.overrides).length > 0 || q !== ""));
}

// ------------------------------------------------------------------ the page's own controls

store.subscribe((s) => s.changes, () => {
  $("undo").disabled = !history.canUndo;
  $("redo").disabled = !history.canRedo;
});
$("preset").addEventListener("change", () => {
  // Another preset leaves the saved configuration behind.
  if (saved) return void (location.href = `/?preset=${encodeURIComponent($("preset").value)}`);
  replace({ preset: $("preset").value, presetParams: PRESETS.find((p) => p.id === $("preset").value).params, overrides: {} });
});
$("undo").addEventListener("click", () => history.undo());
// The phone's toolbar, behind More.
$("tools").addEventListener("click", () => {
  const bar = $("tools").closest(".top-actions"), open = !bar.hasAttribute("data-open");
  bar.toggleAttribute("data-open", open);
  $("tools").setAttribute("aria-expanded", String(open));
});
$("redo").addEventListener("click", () => history.redo());
addEventListener("keydown", (e) => {
  const typing = e.target instanceof HTMLElement && e.target.matches("input[type=text], input[type=number], textarea");
  const key = e.key.toLowerCase();
  if (typing || !(e.ctrlKey || e.metaKey) || (key !== "z" && key !== "y")) return;
  e.preventDefault();
  if (key === "y" || e.shiftKey) history.redo();
  else history.undo();
});
$("reset").addEventListener("click", () => {
  const changes = Object.keys(state.overrides);
  if (!changes.length) return;
  $("reset-what").textContent = `You changed ${changes.map((n) => paramText(n, state.overrides[n])).join(", ")}. Reset goes back to ${saved ? "the saved configuration" : "the preset"} (Undo brings them back).`;
  $("reset-dialog").showModal();
});
$("reset-dialog").addEventListener("close", () => {
  if ($("reset-dialog").returnValue !== "reset") return;
  replace({ overrides: {} });
});
choice(store, "unit", "freq_unit");
$("theme").addEventListener("click", () => {
  const next = document.documentElement.dataset.theme === "dark" ? "light" : "dark";
  localStorage.setItem("stirling-theme", next);
  applyTheme(next);
  mount();
});

const sharing = createSharing({
  store,
  registry,
  compute: calls,
  saved,
  load: replace,
  leave: (next) => {
    location.href = `/?${toQuery(next)}`;
  },
  showError,
});
const presentation = createPresentation(store, registry, mount);
createHandout({
  registry,
  store,
  work: () => work,
  everywhere: (on) => {
    everywhere = on;
  },
  render: (chart, sizes) => sharing.drawAgain(chart, sizes, PRINT_SCALE, (uplots) => uplots.map((u) => u.ctx.canvas.toDataURL("image/png"))),
  caption: sharing.caption,
});

// ------------------------------------------------------------------ lessons

/** A lesson step on the page: its engine and view (one step of history); when presenting, its
 * charts large (or those shown now, where it names none this page has). */
function showStep(step) {
  const large = step.present.filter((k) => presentation.keys.includes(k));
  const present = state.present.length ? (large.length ? large : state.present) : [];
  replace({ ...importedState(step.view), present });
  applyZoom(step.zoom);
}

/** Each plot with a view of its own (the root locus, the Nyquist plot), by `panel.chart`. */
const views = () => registry.panels.flatMap((p) => Object.entries(p.charts ?? {})
  .map(([name, chart]) => [`${p.key}.${name}`, chart.plot?.view]).filter(([, v]) => v?.set));
/** The plots zoomed now: each one's box. */
const zoomOf = () => Object.fromEntries(views().filter(([, v]) => v.zoomed())
  .map(([k, v]) => [k, v.box().map((x) => Number(x.toPrecision(6)))]));
/** A step's zoom on the plots: each named plot at its box, the others fitted to their data. */
function applyZoom(zoom = {}) {
  for (const [k, v] of views()) {
    if (zoom[k]) v.set(zoom[k]);
    else if (v.zoomed()) v.set(null);
  }
}
const editor = createLessonEditor({
  view: () => record(state),
  present: () => [...state.present],
  zoom: zoomOf,
  presetParams: (id) => PRESETS.find((p) => p.id === id)?.params,
  // Shown from the editor: the lesson presented goes to that step; another, only the page.
  preview: (step, i, id) => lessonBar.showFromEditor(id, i) || showStep(step),
  presentLesson: async (lesson, i) => {
    // Full screen asks for the click itself; the projector view follows.
    document.documentElement.requestFullscreen?.().catch(() => {});
    if (!state.present.length) store.change((s) => {
      s.present = ["locus", "nyquist"];
    });
    await lessonBar.present(lesson, i);
  },
  opened: openedLesson && fromChecked(openedLesson, openedLesson.id),
});
const lessonBar = createLessonBar({
  show: showStep,
  presenter: () => presenter,
  follower: liveSession ? { explore: () => follower?.explore(), follow: () => follower?.follow() } : null,
  save: async (l) => l.id ?? (await editor.save()),
  onStep: () => presenter?.publish(),
  leave: () => $("present-exit").click(),
  redraw: () => mount(),
});
$("lesson-edit").addEventListener("click", () => $("lesson-open").click());

// ------------------------------------------------------------------ start

/** A state the presenter published, shown on this follower's page (not a step of its history). */
function applyLive(s) {
  acceptAll();
  store.change((i) => Object.assign(i, importedState(s), { present: i.present }));
  // A new step of the lesson followed: its plots as the teacher zoomed them.
  lessonBar.follow(s.lesson ?? null).then((step) => step && applyZoom(step.zoom));
}

async function start() {
  if (saved) {
    // The saved record is the base; the query holds an unsaved variant's changes on top of it.
    state.preset = saved.preset;
    applyView(state, saved.view);
    fromQuery(state, location.search, [], presentation.keys);
    state.presetParams = saved.params;
  } else {
    fromQuery(state, location.search, PRESETS.map((p) => p.id), presentation.keys);
    state.presetParams = PRESETS.find((p) => p.id === state.preset).params;
  }
  controls.build();
  createAnimation(store, { change, settle }, ONSET_PARAM);
  mount();
  store.subscribe((s) => s.inputs.present, (present) => presentation.apply(present));
  compute = await createCompute(CORE_MODULES, new URLSearchParams(location.search).get("compute") === "server");
  const el = $("compute-mode");
  el.dataset.mode = compute.local ? "local" : "server";
  el.textContent = compute.local
    ? "Computed in this browser (the core as WebAssembly); the server only saves and shares."
    : `Computed on the server: ${compute.reason}.`;
  work = createWork(registry, store, compute, near);
  store.subscribe((s) => [s.changes, s.gesture, s.anyRefused], () => work.run());
  if (liveSession) {
    const card = createQuestionCard(liveSession.code.replace("-", ""), () => mount());
    follower = startFollowing(liveSession, applyLive, () => store.change(() => {}), (q) => card.show(q), () => lessonBar.rejoin());
  } else {
    presenter = startPresenting(() => ({ preset: state.preset, params: currentParams(state), view: viewOf(state), ...(lessonBar.at() ? { lesson: lessonBar.at() } : {}) }), () => lessonBar.redraw());
    lessonBar.resume();
    if (openedLesson && lessonBar.at()?.id !== openedLesson.id) await lessonBar.present(editor.lesson, 0);
  }
}

start().catch((e) => showError(`Could not start the page: ${e.message}`));
