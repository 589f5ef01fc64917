// The printed handout. The Print button (and Ctrl+P or ⌘P) first computes what the printed
// panels need — the design map, the time domain, the sensitivities, the Monte Carlo wait for the
// screen and would print as empty axes — then prints. However the print starts (the browser's
// own menu too), each chart is drawn once more at the printed size, on white, as an image that
// scales with the paper (A4 portrait or landscape), captioned with the parameters it is drawn
// for; a panel never run prints as one line saying so; no control prints (style.css). After the
// print the page is as it was.

import { $, setText } from "./dom.js";

/** The size a chart is drawn at for paper, CSS px: about the width of A4 portrait's text. */
export const PRINT_WIDTH_PX = 640;
/** Its height, by the chart's class on screen (a short chart is one of a stacked pair). */
export const PRINT_HEIGHT_PX = { chart: 300, medium: 230, short: 160 };
/** How much finer than a screen pixel the printed image is drawn. */
export const PRINT_SCALE = 2;
/** How long the Print button waits for the work it asked for before it prints what it has. */
export const PREPARE_TIMEOUT_MS = 60_000;

/** A chart element's printed height, by its classes. */
export const printHeight = (el) => PRINT_HEIGHT_PX[["short", "medium"].find((c) => el.classList.contains(c)) ?? "chart"];

/**
 * @param {object} o
 * @param {object} o.registry registry.js
 * @param {object} o.store store.js
 * @param {() => object|null} o.work work.js (null until the page computes)
 * @param {(on: boolean) => void} o.everywhere every panel counts as on screen (its work runs)
 * @param {(chart, sizes) => string[]} o.render a chart drawn again at `sizes`, as PNG data URLs (share.js)
 * @param {() => string} o.caption the parameters a figure is drawn for, in one line
 */
export function createHandout({ registry, store, work, everywhere, render, caption }) {
  const status = $("print-status");
  let made = []; // what the print added, taken away after it

  /** The panels whose work is due and not yet answered for the inputs now. */
  const pending = () => registry.panels.filter((p) => {
    const w = p.request?.(store.inputs, store);
    return w && !store.current(p.key, w.for ?? w.body) && !store.failure(p.key);
  });

  /** Runs every panel's work, waits for it (or the timeout), and prints. */
  async function prepare() {
    everywhere(true);
    try {
      work()?.run();
      const until = Date.now() + PREPARE_TIMEOUT_MS;
      for (let left = pending(); left.length && Date.now() < until; left = pending()) {
        status.hidden = false;
        setText(status, `Preparing the handout: computing ${left.map((p) => p.key).join(", ")}…`);
        await new Promise((r) => setTimeout(r, 100));
      }
      // Drawn on screen too: a panel that waited for the screen has its answer now.
      await new Promise((r) => requestAnimationFrame(() => r()));
    } finally {
      status.hidden = true;
      everywhere(false);
    }
    print();
  }

  /** Whether a panel has what it shows: its own word, or an answer for the work it asks. */
  const ran = (p) => (p.ran ? p.ran() : !(p.request || p.charts) || store.result(p.uses ?? p.key) !== null);

  /** `el` off paper, one line in its place saying what was not run. */
  function skip(el, what) {
    const note = Object.assign(document.createElement("p"), { className: "print-only print-unrun" });
    note.textContent = `${what}: not run for this handout.`;
    el.classList.add("print-skip");
    el.before(note);
    made.push(() => {
      note.remove();
      el.classList.remove("print-skip");
    });
  }

  /** Each chart as an image at the printed size; what was never run as one line. */
  function before() {
    after();
    const root = document.documentElement, theme = root.dataset.theme;
    // Drawn in the light palette whatever the screen's: ink on paper.
    root.dataset.theme = "light";
    try {
      const sections = new Map();
      for (const p of registry.panels) if (p.element) sections.set(p.element, [...(sections.get(p.element) ?? []), p]);
      for (const [id, panels] of sections) {
        const section = $(id);
        // A section none of whose panels ran: one line for all of it.
        if (!panels.some(ran)) {
          skip(section, section.querySelector("h2, h3")?.textContent ?? id);
          continue;
        }
        for (const p of panels) {
          for (const chart of Object.values(p.charts ?? {})) {
            if (ran(p)) printChart(chart);
            else for (const el of chart.ids.map((i) => $(i))) skip(el, chart.title());
          }
        }
      }
    } finally {
      root.dataset.theme = theme;
    }
  }

  function printChart(chart) {
    const els = chart.ids.map((id) => $(id));
    // A chart hidden on screen (the actuator without a controller) stays off paper.
    if (els.every((el) => el.closest("[hidden]"))) return;
    const images = render(chart, els.map((el) => ({ width: PRINT_WIDTH_PX, height: printHeight(el) })));
    els.forEach((el, i) => {
      const img = Object.assign(document.createElement("img"), { className: "print-only print-img", alt: chart.title() });
      img.src = images[i];
      el.classList.add("printed");
      el.append(img);
      made.push(() => {
        img.remove();
        el.classList.remove("printed");
      });
    });
    const last = els.at(-1);
    const cap = Object.assign(document.createElement("p"), { className: "print-only print-caption" });
    cap.textContent = `${chart.title()}: ${caption()}`;
    // Under the chart's key where it has one.
    const legend = last.nextElementSibling?.classList.contains("legend") ? last.nextElementSibling : last;
    legend.after(cap);
    made.push(() => cap.remove());
  }

  function after() {
    for (const undo of made.splice(0)) undo();
  }

  addEventListener("beforeprint", before);
  addEventListener("afterprint", after);
  $("print").addEventListener("click", prepare);
  addEventListener("keydown", (e) => {
    if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === "p" && !e.altKey) {
      e.preventDefault();
      prepare();
    }
  });
  return { prepare, before, after };
}
