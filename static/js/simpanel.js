// The time-domain panel's controls and readouts. The fields edit `state.sim` and `state.alt`;
// a blank field means the core's default, shown as the placeholder once a run has said it.

import { numberField } from "./dom.js";
import { ALT_FIELDS, SIM_FIELDS } from "./state.js";

const $ = (id) => document.getElementById(id);
const MAIN = ["b_load", "duration_s"];
const fmt = (v) => String(Number(v.toPrecision(6)));

function field(container, id, meta, onChange) {
  const { label, num, box } = numberField(id, meta.label, meta.display_unit);
  box.addEventListener("change", () => onChange(box));
  container.append(label, num);
}

/**
 * @param {object} state the page state
 * @param {() => void} update called after every change
 */
export function createSimPanel(state, update) {
  let config = null; // the resolved options of the last run
  let lastLinear = null; // the linear model's load figures of the last run

  function build() {
    const main = $("sim-fields"), more = $("sim-more-fields"), alt = $("alt-fields");
    main.replaceChildren();
    more.replaceChildren();
    alt.replaceChildren();
    for (const [k, meta] of Object.entries(SIM_FIELDS)) {
      field(MAIN.includes(k) ? main : more, `sim-${k}`, meta, (box) => {
        const raw = box.value.trim();
        const v = Number(raw);
        if (raw === "") delete state.sim[k];
        else if (Number.isFinite(v)) state.sim[k] = v / meta.display_scale;
        else return box.setAttribute("aria-invalid", "true");
        box.removeAttribute("aria-invalid");
        update();
      });
    }
    field(main, "lin-y", { label: "Stroke for the linear power", display_unit: "mm" }, (box) => {
      const raw = box.value.trim();
      const v = Number(raw);
      if (raw === "") state.lin_y = null;
      else if (Number.isFinite(v) && v > 0) state.lin_y = v / 1e3;
      else return box.setAttribute("aria-invalid", "true");
      box.removeAttribute("aria-invalid");
      update();
    });
    for (const [k, meta] of Object.entries(ALT_FIELDS)) {
      field(alt, `alt-${k}`, meta, (box) => {
        const v = Number(box.value);
        if (box.value.trim() === "" || !Number.isFinite(v)) return box.setAttribute("aria-invalid", "true");
        box.removeAttribute("aria-invalid");
        state.alt = { ...state.alt, [k]: v / meta.display_scale };
        update();
      });
    }
    $("alt-on").addEventListener("change", () => {
      state.alt = $("alt-on").checked ? { motor_constant_n_per_a: 2, resistance_ohm: 2, inductance_h: 0 } : null;
      update();
    });
  }

  function sync() {
    for (const [k, meta] of Object.entries(SIM_FIELDS)) {
      const box = $(`sim-${k}`);
      if (!box || document.activeElement === box) continue;
      box.value = k in state.sim ? fmt(state.sim[k] * meta.display_scale) : "";
      box.placeholder = config && config[k] != null ? fmt(config[k] * meta.display_scale) : "";
      box.title = "blank: the default, shown greyed";
    }
    const lin = $("lin-y");
    if (lin && document.activeElement !== lin) {
      lin.value = state.lin_y != null ? fmt(state.lin_y * 1e3) : "";
      lin.placeholder = lastLinear ? fmt(lastLinear.y_amplitude_m * 1e3) : "";
      lin.title = "blank: the simulated stroke";
    }
    $("alt-on").checked = state.alt != null;
    $("alt-fields").hidden = state.alt == null;
    if (state.alt) $("sim-more").open = true;
    for (const [k, meta] of Object.entries(ALT_FIELDS)) {
      const box = $(`alt-${k}`);
      if (box && document.activeElement !== box) box.value = state.alt ? fmt((state.alt[k] ?? 0) * meta.display_scale) : "";
    }
  }

  const mm = (v) => `${(v * 1e3).toFixed(2)} mm`;
  const watts = (v) => (Math.abs(v) >= 0.1 ? `${v.toFixed(3)} W` : `${(v * 1e3).toFixed(2)} mW`);

  function show(r) {
    const s = r.simulation;
    config = s.config;
    lastLinear = r.linear_load;
    sync();
    $("sim-error").hidden = true;
    const pill = $("sim-status");
    const words = {
      limit_cycle: "limit cycle reached",
      growing: "still growing: run longer",
      decaying: "decaying: the engine stalls",
      stopped: "died out: the engine stalls",
      unsettled: "not settled: run longer",
    };
    pill.textContent = words[s.outcome] ?? s.outcome;
    pill.dataset.state = s.outcome;
    const st = s.startup;
    const pct = (e) => `${(e * 100).toFixed(e < 0.001 ? 4 : 2)} %`;
    $("s-growth").textContent = st
      ? `${st.growth_rate_per_s.toFixed(3)} 1/s (linear ${st.linear_growth_rate_per_s.toFixed(3)}, off by ${pct(st.growth_error_rel)})`
      : `linear ${s.linearized.growth_rate_per_s.toFixed(3)} 1/s (too few cycles to measure)`;
    $("s-freq").textContent = st
      ? `${st.frequency_hz.toFixed(3)} Hz (linear ${st.linear_frequency_hz.toFixed(3)}, off by ${pct(st.frequency_error_rel)})`
      : `linear ${s.linearized.frequency_hz.toFixed(3)} Hz`;
    const c = s.cycle && !["decaying", "stopped"].includes(s.outcome) ? s.cycle : null;
    $("s-cfreq").textContent = c ? `${c.frequency_hz.toFixed(3)} Hz` : "—";
    $("s-amp").textContent = c ? `${mm(c.x_amplitude_m)} / ${mm(c.y_amplitude_m)}` : "—";
    $("s-phase").textContent = c ? `${c.phase_lead_deg.toFixed(1)}°` : "—";
    $("s-ind").textContent = c ? `${watts(c.indicated_power_w)} (${(c.indicated_work_j * 1e3).toFixed(2)} mJ/cycle)` : "—";
    $("s-load").textContent = c ? watts(c.load_power_w) : "—";
    $("s-loss").textContent = c ? watts(c.loss_power_w) : "—";
    $("s-bal").textContent = c ? `${(c.energy_balance_rel * 100).toExponential(1)} % of ∮P dV` : "—";
    const l = r.linear_load;
    $("s-bmax").textContent = l.b_load_max == null
      ? "no limit found"
      : l.b_load_max === 0 ? "none: it stalls even without load" : `b_load up to ${l.b_load_max.toFixed(3)} N·s/m`;
    $("s-bmax").title = "critical b_p minus b_p, from the linear model";
    $("s-plin").textContent = l.power_at_max_w == null
      ? "—"
      : `${watts(l.power_at_max_w)} at that load, ${mm(l.y_amplitude_m)} (this load: ${watts(l.power_at_load_w)})`;
  }

  function showError(err, message) {
    const e = $("sim-error");
    e.textContent = message;
    e.hidden = false;
    $("sim-status").textContent = "no run";
    $("sim-status").dataset.state = "unknown";
  }

  return { build, sync, show, showError };
}
