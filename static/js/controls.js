// The engine's controls: a slider and a box for each main parameter, a box for every other one,
// the phone's dock (the status and the slider in use, pinned above whatever plot is on screen),
// and the refused values marked where they were typed. They follow the store: a value the user is
// dragging or typing is never written under their hand, and a refused value stays in its box as
// typed until it is corrected.

import { MAIN_PARAMS, PARAMS, PARAM_NAMES, PRESETS } from "./boot.js";
import { $, numberField, setText } from "./dom.js";
import { changedFromPreset, currentParams } from "./state.js";
import { keyStep, linearTrack, onsetTrack, THUMB_PX } from "./track.js";
import { num, shownRange as shownRangeOf } from "./units.js";

const fmtInput = (v) => String(Number(v.toPrecision(6)));
/** A control's value set only when it differs: the drag path writes nothing that did not change. */
const setValue = (el, v) => {
  if (el.value !== v) el.value = v;
};
/** The slider fine around the onset (track.js). */
export const ONSET_PARAM = "t_h";
/** Every parameter, the ones with sliders first. */
export const ORDER = [...MAIN_PARAMS, ...PARAM_NAMES.filter((n) => !MAIN_PARAMS.includes(n))];

/** The box where a field is typed, by the name the core gives its problems. */
export function boxFor(field) {
  if (PARAMS[field]) return MAIN_PARAMS.includes(field) ? $(`n-${field}`) : $(`p-${field}`);
  if (field.startsWith("load.")) return $(`load-${field.slice(5)}`);
  if (field.startsWith("sim.controller.")) return $(`ctl-${field.slice(15)}`);
  const step = /^sim\.t_h_steps\[\d+\]\.(\w+)$/.exec(field);
  if (step) return $(`step-${step[1]}`);
  if (field.startsWith("sim.")) return $(`sim-${field.slice(4)}`);
  if (field === "linear.y_amplitude_m") return $("lin-y");
  return null;
}

/** Marks a box refused, with the reason beside it (tied to it for assistive technology). */
export function markInvalid(box, reason) {
  if (!box) return;
  box.setAttribute("aria-invalid", "true");
  let msg = document.getElementById(`${box.id}-error`);
  if (!msg) {
    msg = document.createElement("span");
    msg.id = `${box.id}-error`;
    msg.className = "field-error";
    (box.closest(".num") ?? box).after(msg);
  }
  setText(msg, reason);
  box.setAttribute("aria-describedby", msg.id);
}

export function clearInvalid(box) {
  if (!box?.hasAttribute("aria-invalid")) return;
  box.removeAttribute("aria-invalid");
  box.removeAttribute("aria-describedby");
  document.getElementById(`${box.id}-error`)?.remove();
}

/**
 * @param {object} store store.js
 * @param {{change(name, si, gesture?), settle()}} on what a slider or box does
 */
export function createControls(store, on) {
  const state = store.inputs;
  let dragging = null; // the gesture of the slider being dragged
  /** Each main parameter's shown range, as the core gives it for this engine. */
  const ranges = () => store.result("analysis")?.ranges ?? null;

  /** Each slider's track (track.js), kept while the slider is dragged. */
  const tracks = new Map();
  const trackOf = (range) => tracks.get(range) ?? linearTrack({ from: Number(range.min), to: Number(range.max), step: Number(range.step) });

  /** A slider moved (the main one or the dock's) to `pos` along its track: one step of a drag. */
  function slide(name, range) {
    dragging = `drag:${name}`;
    on.change(name, trackOf(range).fromPos(Number(range.value)) / PARAMS[name].display_scale, dragging);
  }
  /** Arrow keys, Page Up and Down, Home and End move a slider by the core's step, whatever its track. */
  function key(name, range, e) {
    const r = shownRange(name);
    const v = r && keyStep(e.key, currentParams(state)[name] * PARAMS[name].display_scale, r);
    if (v == null) return;
    e.preventDefault();
    on.change(name, v / PARAMS[name].display_scale);
  }
  const release = () => {
    dragging = null;
    on.settle();
  };

  /** A number box: what cannot be read as a number is refused here; the core checks the rest. */
  function commitBox(name, box) {
    const raw = box.value.trim();
    const v = Number(raw);
    if (raw === "" || !Number.isFinite(v)) {
      store.refuse(name, box.value, raw === "" ? "enter a number" : "must be a number");
      return;
    }
    on.change(name, v / PARAMS[name].display_scale);
  }

  function build() {
    const sliders = $("sliders"), others = $("other-params");
    sliders.replaceChildren();
    others.replaceChildren();
    for (const name of ORDER) {
      const meta = PARAMS[name];
      if (MAIN_PARAMS.includes(name)) {
        const wrap = document.createElement("div");
        wrap.className = "slider";
        wrap.innerHTML = `
          <label for="s-${name}"><span class="name"></span><span class="hint"></span></label>
          <div class="row">
            <input type="range" id="s-${name}" disabled>
            <span class="num"><input type="text" id="n-${name}" inputmode="decimal" autocomplete="off"><span class="unit"></span></span>
          </div>
          <div class="marks"><span class="lo"></span><span class="hi"></span></div>`;
        wrap.querySelector(".name").textContent = meta.label;
        wrap.querySelector(".unit").textContent = meta.display_unit;
        wrap.querySelector(`#n-${name}`).setAttribute("aria-label", `${meta.label} in ${meta.display_unit}`);
        sliders.append(wrap);
        const range = wrap.querySelector(`#s-${name}`);
        const box = wrap.querySelector(`#n-${name}`);
        range.addEventListener("input", () => slide(name, range));
        range.addEventListener("keydown", (e) => key(name, range, e));
        range.addEventListener("change", release);
        box.addEventListener("change", () => commitBox(name, box));
      } else {
        const { label, num: field, box } = numberField(`p-${name}`, name, meta.display_unit);
        box.type = "text";
        const small = document.createElement("small");
        small.textContent = meta.label;
        label.append(small);
        box.addEventListener("change", () => commitBox(name, box));
        others.append(label, field);
      }
    }
    const sel = $("dock-param");
    sel.replaceChildren(...MAIN_PARAMS.map((n) => new Option(PARAMS[n].symbol, n)));
    sel.value = MAIN_PARAMS[0];
    sel.onchange = () => sync();
    const dock = $("dock-range");
    dock.oninput = () => slide(sel.value, dock);
    dock.onchange = release;
    dock.onkeydown = (e) => key(sel.value, dock, e);
    // A track's pixels change with the screen: the fine band is laid out again.
    const resized = new ResizeObserver(() => sync());
    for (const name of MAIN_PARAMS) resized.observe($(`s-${name}`));
    resized.observe(dock);
    // A drag that ends off the slider ends all the same.
    addEventListener("pointerup", () => dragging && release());
    // The fine band is centred on the onset of the answer drawn (it arrives after the change).
    store.subscribe((s) => [currentParams(s.inputs), s.inputs.overrides, s.inputs.preset, s.refused, ranges(), store.result("analysis")?.onset_t_h_k], sync);
  }

  /** A main parameter's shown range, as the core gives it for this engine, in shown units. */
  const shownRange = (name) => shownRangeOf(ranges(), name);

  /** A slider's track for `name`: the onset's fine around the onset the core found, the others
   * linear; not laid out again under a drag. */
  function layTrack(name, range) {
    const r = shownRange(name);
    if (!r || (dragging === `drag:${name}` && tracks.has(range))) return;
    let t = linearTrack(r);
    if (name === ONSET_PARAM) {
      const onset = store.result("analysis")?.onset_t_h_k;
      const px = range.getBoundingClientRect().width - THUMB_PX;
      t = onsetTrack(r, onset == null ? null : onset * PARAMS[name].display_scale, px);
    }
    tracks.set(range, t);
    const [min, max, step] = [t.min, t.max, t.step].map(String);
    if (range.min !== min || range.max !== max || range.step !== step) Object.assign(range, { min, max, step });
    return { r, t };
  }

  /** The sliders' tracks: each main parameter's shown range, as the core gives it for this engine. */
  function applyRanges() {
    if (!ranges()) return;
    for (const name of MAIN_PARAMS) {
      const range = $(`s-${name}`);
      const laid = range && layTrack(name, range);
      if (!laid) continue;
      const { r, t } = laid;
      const slider = range.closest(".slider");
      setText(slider.querySelector(".lo"), String(r.from));
      setText(slider.querySelector(".hi"), `${r.to} ${PARAMS[name].display_unit}`);
      fineBand(slider, t, r);
      range.disabled = false;
    }
  }

  /** The fine band drawn under its track, with the onset it is centred on. */
  function fineBand(slider, t, r) {
    let band = slider.querySelector(".fine");
    if (!t.fine) {
      band?.remove();
      return;
    }
    if (!band) {
      band = Object.assign(document.createElement("div"), { className: "fine" });
      band.innerHTML = `<span class="band"></span><span class="label" data-shows="onset_t_h_k"></span>`;
      slider.querySelector(".row").after(band);
    }
    // Under the thumb's travel: half a thumb in from the range's left edge.
    const range = slider.querySelector('input[type="range"]');
    const [lo, hi] = t.fine.map((v) => t.toPos(v));
    const bar = band.querySelector(".band");
    bar.style.marginLeft = `${range.offsetLeft - slider.offsetLeft + THUMB_PX / 2 + lo}px`;
    bar.style.width = `${hi - lo}px`;
    const onset = store.result("analysis").onset_t_h_k * PARAMS[ONSET_PARAM].display_scale;
    const unit = PARAMS[ONSET_PARAM].display_unit, ends = t.fine.map((v) => Math.round(v / r.step) * r.step);
    setText(band.querySelector(".label"), `fine near the onset (${num(onset, 4)} ${unit}): ${r.step} ${unit} a pixel from ${num(ends[0], 4)} to ${num(ends[1], 4)} ${unit}, coarse beyond`);
  }

  const differs = (name) => changedFromPreset(state, name);

  /** What each parameter's controls show: a drag of one leaves the others untouched. */
  const shown = new Map();

  function sync() {
    applyRanges();
    const params = currentParams(state);
    const focus = document.activeElement;
    for (const name of PARAM_NAMES) {
      const v = params[name] * PARAMS[name].display_scale;
      const refused = store.refused[name];
      const t = MAIN_PARAMS.includes(name) && tracks.get($(`s-${name}`));
      const now = `${v} ${refused?.reason} ${name in state.overrides} ${Boolean(ranges())} ${t && [t.max, t.fine]}`;
      if (shown.get(name) === now) continue;
      // A focused control is not written under the user's hand: it is looked at again next time.
      if (focus?.id?.endsWith(`-${name}`)) shown.delete(name);
      else shown.set(name, now);
      const box = boxFor(name);
      if (refused) markInvalid(box, refused.reason);
      else clearInvalid(box);
      // A refused value stays in its box, as typed, until it is corrected.
      if (box && document.activeElement !== box && !refused) setValue(box, fmtInput(v));
      if (MAIN_PARAMS.includes(name)) {
        const range = $(`s-${name}`);
        // The thumb under the user's drag is theirs; a key press moves it here.
        if (dragging !== `drag:${name}` && ranges()) setValue(range, String(trackOf(range).toPos(v)));
        range.setAttribute("aria-valuetext", `${num(v)} ${PARAMS[name].display_unit}`);
        setText(range.closest(".slider").querySelector(".hint"), differs(name) ? "changed" : "");
      }
    }
    setValue($("preset"), state.preset);
    syncDock();
    const p = PRESETS.find((x) => x.id === state.preset);
    // The preset's words are of the preset: once a parameter changes they are said to be.
    const changed = Object.keys(state.overrides).some((n) => differs(n));
    setText($("preset-summary"), p ? (changed ? `As preset, before your changes: ${p.summary}` : p.summary) : "");
    const prov = $("provenance");
    if (prov.dataset.preset !== state.preset) {
      prov.dataset.preset = state.preset;
      prov.replaceChildren();
      if (p?.provenance === "reconstructed") {
        const badge = Object.assign(document.createElement("span"), { className: "badge", textContent: "reconstructed" });
        prov.append(badge, `The paper publishes ${p.given_in_paper.join(", ")}; ${p.reconstructed.join(", ")} are reconstructed to reproduce its four figures.`);
      } else if (p) {
        prov.textContent = p.description;
      }
    }
  }

  function syncDock() {
    const name = $("dock-param").value;
    const main = $(`s-${name}`), range = $("dock-range");
    if (!main || !name) return;
    layTrack(name, range);
    range.disabled = main.disabled;
    const v = currentParams(state)[name] * PARAMS[name].display_scale;
    if (dragging !== `drag:${name}`) setValue(range, String(trackOf(range).toPos(v)));
    range.setAttribute("aria-valuetext", `${num(v)} ${PARAMS[name].display_unit}`);
    setText($("dock-value"), `${num(v)} ${PARAMS[name].display_unit}`);
  }

  return {
    build,
    /** The dock follows the parameter changed last (not during its own drag). */
    follow(name) {
      if (MAIN_PARAMS.includes(name) && !dragging) $("dock-param").value = name;
    },
  };
}

/** The buttons of a choice (`data-{attr}` = the value): a press sets `inputs[key]`; the pressed one
 * follows the inputs. */
export function choice(store, attr, key) {
  const buttons = [...document.querySelectorAll(`button[data-${attr}]`)];
  for (const b of buttons) {
    b.addEventListener("click", () => store.change((s) => {
      s[key] = b.dataset[attr];
    }));
  }
  store.subscribe((s) => s.inputs[key], (v) => {
    for (const b of buttons) b.setAttribute("aria-pressed", String(b.dataset[attr] === v));
  });
}
