// "Fit to measurements": tick the unknown parameters, type what was measured, fit; the result
// says plainly when the measurements cannot pin the unknowns down. The form lives in `state.fit`
// (so it is in the URL and in saved views).

import { describeError } from "./api.js";
import { PARAMS, PARAM_NAMES } from "./boot.js";
import { numberField } from "./dom.js";
import { FIT_TARGETS, machineOf } from "./state.js";
import { figureFromShown, figureShown, num, shown, shownUnit, units } from "./units.js";

/** A target as the form shows it: frequencies in the page's unit, the rest as the API has them. */
const toForm = figureShown;
const fromForm = figureFromShown;

const $ = (id) => document.getElementById(id);
const fmt = (v) => (v == null ? "—" : String(Number(v.toPrecision(6))));

/**
 * @param {object} state the page state
 * @param {() => void} onFormChange the form changed (URL to rewrite)
 * @param {(values: object) => void} onApply set these parameters (SI)
 * @param {(op: string, body: object) => Promise<{ok, body}>} compute runs a request (compute.js)
 */
export function createFitPanel(state, onFormChange, onApply, compute) {
  let result = null;

  function build() {
    const boxes = $("fit-unknowns");
    boxes.replaceChildren();
    for (const name of PARAM_NAMES) {
      const label = document.createElement("label");
      label.className = "check";
      const box = document.createElement("input");
      box.type = "checkbox";
      box.id = `fit-u-${name}`;
      box.addEventListener("change", () => {
        const set = new Set(state.fit.unknowns);
        if (box.checked) set.add(name); else set.delete(name);
        state.fit.unknowns = PARAM_NAMES.filter((n) => set.has(n));
        onFormChange();
      });
      label.append(box, ` ${PARAMS[name].symbol}`);
      label.title = PARAMS[name].label;
      boxes.append(label);
    }
    const targets = $("fit-targets");
    targets.replaceChildren();
    for (const [k, meta] of Object.entries(FIT_TARGETS)) {
      const unit = k === "frequency_hz" ? units(state.freq_unit).unit : meta.display_unit;
      const { label, num: field, box } = numberField(`fit-t-${k}`, meta.label, unit);
      box.addEventListener("change", () => {
        const v = Number(box.value);
        if (box.value.trim() === "") delete state.fit.targets[k];
        else if (Number.isFinite(v)) state.fit.targets[k] = fromForm(k, v, units(state.freq_unit));
        else return box.setAttribute("aria-invalid", "true");
        box.removeAttribute("aria-invalid");
        onFormChange();
      });
      targets.append(label, field);
      // One standard deviation of the measurement: with it the fit gives its intervals.
      const sd = numberField(`fit-sd-${k}`, `± σ`, unit);
      sd.label.title = `one standard deviation of the measured ${meta.label}`;
      sd.box.setAttribute("aria-label", `Uncertainty (one standard deviation) of the measured ${meta.label}${unit ? ` in ${unit}` : ""}`);
      sd.box.min = "0";
      sd.box.addEventListener("change", () => {
        const v = Number(sd.box.value);
        if (sd.box.value.trim() === "") delete state.fit.uncertainties[k];
        else if (Number.isFinite(v) && v > 0) state.fit.uncertainties[k] = fromForm(k, v, units(state.freq_unit));
        else return sd.box.setAttribute("aria-invalid", "true");
        sd.box.removeAttribute("aria-invalid");
        onFormChange();
      });
      targets.append(sd.label, sd.num);
    }
    $("fit-form").addEventListener("submit", (e) => {
      e.preventDefault();
      run();
    });
    $("fit-apply").addEventListener("click", () => {
      if (!result) return;
      onApply(Object.fromEntries(result.fitted.map((f) => [f.param, f.value])));
    });
  }

  function sync() {
    for (const name of PARAM_NAMES) {
      const box = $(`fit-u-${name}`);
      if (box) box.checked = state.fit.unknowns.includes(name);
    }
    const f = units(state.freq_unit);
    for (const k of Object.keys(FIT_TARGETS)) {
      const box = $(`fit-t-${k}`);
      if (box && document.activeElement !== box) box.value = k in state.fit.targets ? num(toForm(k, state.fit.targets[k], f), 8) : "";
      if (k === "frequency_hz" && box) box.parentElement.querySelector(".unit").textContent = f.unit;
      const sd = $(`fit-sd-${k}`);
      if (sd && document.activeElement !== sd) sd.value = k in state.fit.uncertainties ? num(toForm(k, state.fit.uncertainties[k], f), 8) : "";
      if (k === "frequency_hz" && sd) sd.parentElement.querySelector(".unit").textContent = f.unit;
    }
  }

  /** Placeholders: what the model gives now, so a user sees what each target means. */
  function hint(a) {
    const now = {
      onset_t_h_k: a.onset_t_h_k,
      frequency_hz: a.frequency_hz,
      gain_margin_db: a.margins.gain_margin_db,
      phase_margin_deg: a.margins.phase_margin_deg,
    };
    const f = units(state.freq_unit);
    for (const [k, v] of Object.entries(now)) {
      const box = $(`fit-t-${k}`);
      if (box) {
        box.placeholder = v == null ? "none" : num(toForm(k, v, f), 4);
        box.title = v == null ? "the model has none now" : `the model gives ${fmt(v)} now`;
      }
    }
  }

  async function run() {
    $("fit-error").hidden = true;
    $("fit-run").disabled = true;
    try {
      const { ok, body } = await compute("fit", {
        ...machineOf(state),
        fit: {
          unknowns: state.fit.unknowns,
          targets: state.fit.targets,
          // Only the targets typed have a standard deviation that counts.
          ...(Object.keys(state.fit.uncertainties).some((k) => k in state.fit.targets)
            ? { uncertainties: Object.fromEntries(Object.entries(state.fit.uncertainties).filter(([k]) => k in state.fit.targets)) }
            : {}),
        },
      });
      if (!ok) {
        $("fit-error").textContent = describeError(body);
        $("fit-error").hidden = false;
        $("fit-result").hidden = true;
        return;
      }
      result = body;
      show(body);
    } catch (err) {
      $("fit-error").textContent = `The server did not answer (${err.message}).`;
      $("fit-error").hidden = false;
    } finally {
      $("fit-run").disabled = false;
    }
  }

  function show(f) {
    $("fit-result").hidden = false;
    const msg = $("fit-message");
    msg.textContent = f.message;
    msg.dataset.state = f.converged && f.identifiable ? "ok" : "warn";
    const rows = (body, cells) => {
      body.replaceChildren();
      for (const c of cells) {
        const tr = document.createElement("tr");
        for (const v of c) {
          const td = document.createElement("td");
          td.textContent = v;
          tr.append(td);
        }
        body.append(tr);
      }
    };
    // Parameters in the units the panel shows them in.
    const p = (x, v) => `${num(shown(x.param, v), 6)} ${shownUnit(x.param)}`;
    const u = f.uncertainty;
    // The 95 % interval beside each fitted value, or why there is none.
    const interval = (x) => {
      if (!u) return "give each measurement a ± σ";
      if (u.unbounded?.[x.param]) return `unbounded: ${u.unbounded[x.param]}`;
      const ci = u.ci95?.[x.param];
      return ci ? `${num(shown(x.param, ci[0]), 5)} … ${num(shown(x.param, ci[1]), 5)} ${shownUnit(x.param)}` : "—";
    };
    rows($("fit-params"), f.fitted.map((x) => [PARAMS[x.param].symbol, p(x, x.start), p(x, x.value), interval(x)]));
    for (const [i, x] of f.fitted.entries()) {
      const tr = $("fit-params").children[i];
      tr.dataset.param = x.param;
      const ci = u?.ci95?.[x.param];
      if (ci) tr.dataset.ci95 = ci.join(",");
    }
    $("fit-params").dataset.uncertainty = String(Boolean(u));
    rows($("fit-residuals"), f.targets.map((t) => [t.target, fmt(t.wanted), fmt(t.achieved), t.residual == null ? "—" : `${t.residual.toExponential(2)}${t.met ? " ✓" : ""}`]));
  }

  return {
    build,
    sync,
    hint,
    /** Whether a fit was run (the handout prints one line for a fit never run). */
    ran: () => result !== null,
    /** The fit's values with their intervals, for the CSV export. */
    csv: () => result && [["param", "start", "fitted", "sd", "ci95_low", "ci95_high"],
      ...result.fitted.map((x) => [x.param, x.start, x.value, result.uncertainty?.sd?.[x.param] ?? "", ...(result.uncertainty?.ci95?.[x.param] ?? ["", ""])])],
  };
}
