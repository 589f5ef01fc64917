// Presentation mode: one or two charts large, full screen, for a projector. Which charts may be
// shown comes from the panels' registry; which are shown is in the inputs (and the address).

import { $ } from "./dom.js";

/**
 * @param {object} store store.js (`inputs.present`: the charts shown large, none: not presenting)
 * @param {object} registry registry.js
 * @param {() => void} remount draws the plots again (their text follows the mode)
 */
export function createPresentation(store, registry, remount) {
  const state = store.inputs;
  const charts = registry.presentable();
  let shown = null; // the charts laid out large now

  $("present-plots").replaceChildren(...charts.map(({ key, label: name }) => {
    const label = document.createElement("label");
    label.className = "check";
    const box = Object.assign(document.createElement("input"), { type: "checkbox", id: `present-${key}`, value: key });
    box.addEventListener("change", () => {
      const set = state.present.filter((x) => x !== key);
      if (box.checked) set.push(key);
      // One plot at least: the last one stays (Leave presentation ends it).
      if (!set.length) {
        box.checked = true;
        return;
      }
      store.change((s) => {
        s.present = set.slice(-2);
      });
    });
    label.append(box, ` ${name}`);
    return label;
  }));

  function apply(present) {
    const key = present.join(",");
    if (key === shown) return;
    shown = key;
    const on = present.length > 0;
    document.body.classList.toggle("presenting", on);
    $("present-bar").hidden = !on;
    for (const { key: k, panel } of charts) {
      const at = present.indexOf(k);
      const el = $(panel.element);
      el.classList.toggle("shown", at >= 0);
      // Its place in the presentation's grid (style.css): first or second.
      el.style.gridArea = at >= 0 ? `p${at + 1}` : "";
      $(`present-${k}`).checked = at >= 0;
    }
    document.body.dataset.presentCount = String(present.length);
    // The plots' text follows the mode: rebuilt at the new size.
    remount();
  }

  const leave = () => store.change((s) => {
    s.present = [];
  });
  $("present").addEventListener("click", async () => {
    // The first time: the root locus beside the Nyquist plot.
    if (!state.present.length) store.change((s) => {
      s.present = ["locus", "nyquist"];
    });
    try {
      await document.documentElement.requestFullscreen?.();
    } catch {
      // Full screen refused (a test, an iframe): the layout is the presentation all the same.
    }
  });
  // A live session starts from the projector view as from the page.
  $("present-bar-live").addEventListener("click", () => $("present-live").click());
  $("present-exit").addEventListener("click", () => {
    leave();
    if (document.fullscreenElement) document.exitFullscreen();
  });
  addEventListener("fullscreenchange", () => {
    if (!document.fullscreenElement && state.present.length) leave();
  });
  return { apply, keys: charts.map((c) => c.key) };
}
