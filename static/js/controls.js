// The engine's controls: a slider and a box for each main parameter, a box for every other one,
// the phone's dock (the status and the slider in use, pinned above whatever plot is on screen),
// and the refused values marked where they were typed. They follow the store: a value the user is
// dragging or typing is never written under their hand, and a refused value stays in its box as
// typed until it is corrected.

import { MAIN_PARAMS, PARAMS, PARAM_NAMES, PRESETS } from "./boot.js";
import { $, numberField, setText } from "./dom.js";
import { currentParams } from "./state.js";
import { num } from "./units.js";

const fmtInput = (v) => String(Number(v.toPrecision(6)));
/** A control's value set only when it differs: the drag path writes nothing that did not change. */
const setValue = (el, v) => {
  if (el.value !== v) el.value = v;
};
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

  /** A slider moved (the main one or the dock's): one step of a drag. */
  function slide(name, shownValue) {
    dragging = `drag:${name}`;
    on.change(name, shownValue / PARAMS[name].display_scale, dragging);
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
        range.addEventListener("input", () => slide(name, Number(range.value)));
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
    dock.oninput = () => slide(sel.value, Number(dock.value));
    dock.onchange = release;
    // A drag that ends off the slider ends all the same.
    addEventListener("pointerup", () => dragging && release());
    store.subscribe((s) => [currentParams(s.inputs), s.inputs.overrides, s.inputs.preset, s.refused, ranges()], sync);
  }

  /** The sliders' tracks: each main parameter's shown range, as the core gives it for this engine. */
  function applyRanges() {
    const r = ranges();
    if (!r) return;
    for (const name of MAIN_PARAMS) {
      const range = $(`s-${name}`), scale = PARAMS[name].display_scale;
      if (!range || !r[name]) continue;
      const [min, max, step] = [r[name].from * scale, r[name].to * scale, r[name].step * scale].map((v) => String(Number(v.toPrecision(12))));
      if (range.min !== min || range.max !== max || range.step !== step) {
        Object.assign(range, { min, max, step });
        const marks = range.closest(".slider");
        marks.querySelector(".lo").textContent = min;
        marks.querySelector(".hi").textContent = `${max} ${PARAMS[name].display_unit}`;
      }
      range.disabled = false;
    }
  }

  /** What each parameter's controls show: a drag of one leaves the others untouched. */
  const shown = new Map();

  function sync() {
    applyRanges();
    const params = currentParams(state);
    const focus = document.activeElement;
    for (const name of PARAM_NAMES) {
      const v = params[name] * PARAMS[name].display_scale;
      const refused = store.refused[name];
      const now = `${v} ${refused?.reason} ${name in state.overrides} ${Boolean(ranges())}`;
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
        if (document.activeElement !== range && ranges()) setValue(range, String(v));
        setText(range.closest(".slider").querySelector(".hint"), name in state.overrides ? "changed" : "");
      }
    }
    setValue($("preset"), state.preset);
    syncDock();
    const p = PRESETS.find((x) => x.id === state.preset);
    setText($("preset-summary"), p ? p.summary : "");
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
    for (const k of ["min", "max", "step"]) if (range[k] !== main[k]) range[k] = main[k];
    range.disabled = main.disabled;
    if (document.activeElement !== range) setValue(range, main.value);
    setText($("dock-value"), `${num(Number(main.value))} ${PARAMS[name].display_unit}`);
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
