// What leaves the page: Save & share (the server stores the configuration and gives its link and
// QR code), the configuration as a JSON file and back (checked by the core like any input), and
// each panel's exports — a chart drawn again off screen at a chosen scale as a PNG with its key
// and a caption of the parameters, its data or a panel's table as CSV under a head that says what
// it is of; file names that name the preset and the changes.

import { describeError } from "./api.js";
import { MAIN_PARAMS, META, PARAM_NAMES, PARAMS, PRESETS } from "./boot.js";
import { $ } from "./dom.js";
import { downloadCsv, downloadJson, legendOf, pngBlob, save } from "./export.js";
import { atScale } from "./plot/kit.js";
import { qrSvg } from "./qr.js";
import { createState, currentParams, setParam, applyView, viewOf } from "./state.js";
import { paramText, shown, shownUnit } from "./units.js";

/** The state a checked configuration (a file, a live session's state) describes. */
export function importedState(c) {
  const s = createState();
  s.preset = c.preset;
  s.presetParams = PRESETS.find((p) => p.id === c.preset).params;
  for (const [k, v] of Object.entries(c.params)) setParam(s, k, v);
  applyView(s, c.view);
  return s;
}

/** The banner of a page opened on a saved record: its name, date and note, and whether what the
 * page shows is an unsaved `variant` of it. */
export function savedBanner(saved, variant) {
  const banner = $("saved-banner");
  banner.hidden = false;
  banner.replaceChildren();
  const strong = Object.assign(document.createElement("strong"), { textContent: saved.name });
  const date = new Date(saved.created_at);
  banner.append(
    variant ? "Unsaved variant of the saved configuration " : "Saved configuration ",
    strong,
    `, saved ${date.toLocaleString(undefined, { dateStyle: "medium", timeStyle: "short" })}.`,
  );
  if (saved.note) banner.append(Object.assign(document.createElement("span"), { className: "note", textContent: ` ${saved.note}` }));
  if (variant) banner.append(" The saved record is unchanged; Save & share to keep this variant.");
}

/** The configuration as the server saves it and a file keeps it. */
export const record = (state) => ({ preset: state.preset, params: currentParams(state), view: viewOf(state) });

/**
 * @param {object} o {store, registry, compute, saved (the record the page was opened with, or
 *   null), load(state) (replaces the inputs: one step of history), leave(state) (opens the page
 *   for a state that leaves the saved record behind), showError(message)}
 */
export function createSharing({ store, registry, compute, saved, load, leave, showError }) {
  const state = store.inputs;
  const dialog = $("save-dialog");

  $("save").addEventListener("click", () => {
    $("save-form").hidden = false;
    $("save-done").hidden = true;
    $("save-error").hidden = true;
    if (!$("save-name").value && saved) $("save-name").value = saved.name;
    dialog.showModal();
    $("save-name").focus();
  });
  $("save-cancel").addEventListener("click", () => dialog.close());
  $("save-close").addEventListener("click", () => dialog.close());
  $("save-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    $("save-submit").disabled = true;
    try {
      const res = await fetch("/api/configs", {
        method: "POST",
        headers: { "content-type": "application/json", accept: "application/json" },
        body: JSON.stringify({ name: $("save-name").value, note: $("save-note").value || null, ...record(state) }),
      });
      const body = await res.json();
      if (!res.ok) {
        const fields = (body.fields ?? []).map((x) => `${x.field}: ${x.reason}`).join("; ");
        $("save-error").textContent = res.status === 503
          ? "Saving is unavailable right now (the server's store does not answer). Nothing is lost: the address bar still holds this view; try again in a moment."
          : fields || body.error;
        $("save-error").hidden = false;
        return;
      }
      const link = new URL(body.url, location.origin).href;
      $("share-url").value = link;
      $("share-qr").replaceChildren(qrSvg(link, 300));
      $("save-form").hidden = true;
      $("save-done").hidden = false;
      $("share-copied").hidden = true;
      $("share-url").select();
    } catch {
      $("save-error").textContent = "Saving and sharing need the server, which cannot be reached right now. Nothing is lost: the plots keep working here, and the address bar still holds this view.";
      $("save-error").hidden = false;
    } finally {
      $("save-submit").disabled = false;
    }
  });
  copyButton("share-copy", "share-url", "share-copied");

  $("export-config").addEventListener("click", () => {
    downloadJson("stirling-lab-config.json", { name: saved?.name ?? `${state.preset} configuration`, note: saved?.note ?? null, ...record(state) });
  });
  $("import").addEventListener("click", () => $("import-config").click());
  $("import-config").addEventListener("change", async () => {
    const file = $("import-config").files[0];
    $("import-config").value = "";
    if (!file) return;
    let body;
    try {
      body = JSON.parse(await file.text());
    } catch (err) {
      return showError(`${file.name} is not JSON (${err.message}).`);
    }
    // Checked by the core like any input: the same rules as saving.
    const { ok, body: checked } = await compute.call("configs/check", body, "jobs");
    if (!ok) return showError(`${file.name} cannot be imported: ${describeError(checked)}`);
    // An imported file leaves a saved record behind, like another preset does.
    if (saved) leave(importedState(checked));
    else load(importedState(checked));
  });

  /** The parameters a figure is drawn for, in one line under it. */
  function caption() {
    const p = currentParams(state);
    const changed = MAIN_PARAMS.map((n) => paramText(n, p[n]));
    const others = Object.keys(state.overrides).filter((n) => !MAIN_PARAMS.includes(n)).map((n) => paramText(n, p[n]));
    const preset = PRESETS.find((x) => x.id === state.preset);
    const base = saved ? `the saved configuration “${saved.name}”` : `the preset ${preset?.short_name ?? state.preset}`;
    return `${[...changed, ...others].join(", ")}; every other parameter as ${base} — stirling-lab ${META.version}, ${new Date().toISOString().slice(0, 10)}`;
  }

  /** A chart drawn again off screen, each element at `sizes[i]` (CSS px) and `scale` times finer;
   * `use(uplots)` reads it before it goes. */
  function drawAgain(chart, sizes, scale, use) {
    const box = document.createElement("div");
    box.className = "render-box";
    const copies = sizes.map(({ width, height }) => {
      const c = document.createElement("div");
      c.style.width = `${width * scale}px`;
      c.style.height = `${height * scale}px`;
      box.append(c);
      return c;
    });
    document.body.append(box);
    let uplots = [];
    try {
      uplots = atScale(scale, () => {
        const plot = chart.make(copies);
        chart.fill(plot);
        const us = plot.uplots();
        for (const u of us) u.batch(() => {});
        return us;
      });
      return use(uplots);
    } finally {
      for (const u of uplots) u.destroy();
      box.remove();
    }
  }

  /** A chart drawn again `scale` times larger, off screen, as a PNG with its key and caption. */
  function renderPng(chart, scale) {
    const sizes = chart.ids.map((id) => ({ width: $(id).clientWidth, height: $(id).clientHeight }));
    return drawAgain(chart, sizes, scale, (uplots) => pngBlob(chart.title(), caption(), uplots, scale, legendOf(chart)));
  }

  for (const group of document.querySelectorAll(".exports")) {
    const key = group.dataset.plot;
    const { panel, chart } = registry.exporter(key);
    for (const btn of group.querySelectorAll("button")) {
      btn.addEventListener("click", async () => {
        const file = fileName(key);
        // What is only run on request (a load sweep, a fit, a design) has nothing to give before.
        if (panel.ran && !panel.ran()) return say(group, "Nothing to export yet: run it first.");
        if (btn.dataset.kind === "png") return save(`${file}.png`, await renderPng(chart, Number($("png-scale").value)));
        // A chart's data, or a panel drawn as a table or bars (CSV only), under what it is of.
        const rows = chart ? chart.plot.csv() : panel.csv();
        // A table's name: its heading on the page.
        const title = chart?.title() ?? group.closest("section, .unc-part, .hb")?.querySelector("h2, h3")?.textContent ?? key;
        if (!rows?.length) return say(group, "Nothing to export yet.");
        downloadCsv(`${file}.csv`, [...csvHead(title), ...rows]);
      });
    }
  }

  /** A few words beside an export's buttons, for a few seconds. */
  function say(group, words) {
    let note = group.querySelector(".export-note");
    if (!note) {
      note = Object.assign(document.createElement("span"), { className: "export-note" });
      note.setAttribute("role", "status");
      group.append(note);
    }
    note.textContent = words;
    clearTimeout(note.timer);
    note.timer = setTimeout(() => (note.textContent = ""), 4000);
  }

  /** A file's name: the plot, the preset (or the saved record) and the parameters changed. */
  function fileName(key) {
    const p = currentParams(state);
    const base = saved ? `saved-${saved.id}` : state.preset;
    const changes = Object.keys(state.overrides).map((n) => `${PARAMS[n]?.symbol ?? n}${Number(shown(n, p[n]).toPrecision(4))}${shownUnit(n)}`);
    const name = ["stirling-lab", key, base, ...changes].join("-");
    // Letters, digits, dots, dashes and underscores: a name every file system takes.
    return name.normalize("NFKD").replace(/[^\w.-]+/g, "").slice(0, 120);
  }

  /** What a CSV is of, as comment lines before its table: the figure, every parameter, the load,
   * the frequency unit the page shows and A when one is pinned. */
  function csvHead(title) {
    const p = currentParams(state);
    const rows = [[`# ${title}`]];
    rows.push([`# ${caption()}`]);
    rows.push([`# parameters: ${PARAM_NAMES.map((n) => `${n}=${p[n]} ${PARAMS[n].unit}`).join("; ")}`]);
    rows.push([`# load: ${state.load ? Object.entries(state.load).map(([k, v]) => `${k}=${v}`).join("; ") : "none"}`]);
    rows.push([`# frequency unit: ${state.freq_unit}`]);
    if (state.compare) rows.push([`# A (pinned): preset ${state.compare.preset}; ${Object.entries(state.compare.params).map(([k, v]) => `${k}=${v}`).join("; ")}`]);
    return rows;
  }

  return { drawAgain, caption };
}

/** A button that copies a link from its box (selected, for a browser that refuses the clipboard). */
export function copyButton(button, input, done) {
  $(button).addEventListener("click", async () => {
    $(input).select();
    try {
      await navigator.clipboard.writeText($(input).value);
    } catch {
      document.execCommand("copy");
    }
    $(done).hidden = false;
  });
}
