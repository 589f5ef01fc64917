// The time-domain panel's controls and readouts. The fields edit `state.sim` and `state.alt`;
// a blank field means the core's default, shown as the placeholder once a run has said it.

import { describeError } from "./api.js";
import { numberField } from "./dom.js";
import { ALT_FIELDS, SIM_FIELDS } from "./state.js";
import { stalled } from "./timeplots.js";
import { units } from "./units.js";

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
 * @param {object} o freqUnit(), and markInvalid(box, reason), clearInvalid(box), boxFor(field)
 *   to mark a refused field where it was typed
 */
export function createSimPanel(state, update, o) {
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
        else return o.markInvalid(box, "must be a number (blank: the default)");
        o.clearInvalid(box);
        update();
      });
    }
    field(main, "lin-y", { label: "Stroke for the linear power", display_unit: "mm" }, (box) => {
      const raw = box.value.trim();
      const v = Number(raw);
      if (raw === "") state.lin_y = null;
      else if (Number.isFinite(v) && v > 0) state.lin_y = v / 1e3;
      else return o.markInvalid(box, "must be a positive number of mm (blank: the simulated stroke)");
      o.clearInvalid(box);
      update();
    });
    for (const [k, meta] of Object.entries(ALT_FIELDS)) {
      field(alt, `alt-${k}`, meta, (box) => {
        const v = Number(box.value);
        if (box.value.trim() === "" || !Number.isFinite(v)) return o.markInvalid(box, "must be a number");
        o.clearInvalid(box);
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
    $("panel-sim").classList.remove("stale");
    for (const k of [...Object.keys(SIM_FIELDS), ...Object.keys(ALT_FIELDS).map((a) => `alternator.${a}`)]) {
      o.clearInvalid(o.boxFor(`sim.${k}`));
    }
    explain(r);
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
    const f = units(o.freqUnit());
    $("s-freq").textContent = st
      ? `${f.hzText(st.frequency_hz, 3)} (linear ${f.hzText(st.linear_frequency_hz, 3)}, off by ${pct(st.frequency_error_rel)})`
      : `linear ${f.hzText(s.linearized.frequency_hz, 3)}`;
    const c = s.cycle && !stalled(s) ? s.cycle : null;
    $("s-cfreq").textContent = c ? f.hzText(c.frequency_hz, 3) : "—";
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

  /** The fraction of the last cycle each piston spends on its stop. */
  function onStops(s) {
    const c = s.cycle;
    if (!c) return [0, 0];
    const [t0, t1] = c.span_s;
    let n = 0, x = 0, y = 0;
    s.t_s.forEach((t, i) => {
      if (t < t0 || t > t1) return;
      n += 1;
      if (Math.abs(s.x_m[i]) > s.config.x_stop_m) x += 1;
      if (Math.abs(s.y_m[i]) > s.config.y_stop_m) y += 1;
    });
    return n ? [x / n, y / n] : [0, 0];
  }

  /** What the run shows, in a sentence or two: a stall, the stops, the jump in frequency. */
  function explain(r) {
    const s = r.simulation, f = units(o.freqUnit()), el = $("sim-explain");
    if (stalled(s)) {
      el.textContent = `The engine stalls: from the small start-up push the motion dies out (growth ${s.linearized.growth_rate_per_s.toFixed(2)} 1/s), so there is no cycle to draw and no power. Make it hotter or reduce the friction or the load.`;
      return;
    }
    if (!s.cycle || s.outcome !== "limit_cycle") {
      el.textContent = s.outcome === "growing"
        ? `Still growing when the run ends (${s.config.duration_s.toFixed(1)} s): the engine is near its onset and settles slowly; ask for a longer engine time.`
        : "";
      return;
    }
    const [x, y] = onStops(s);
    const start = s.startup?.frequency_hz ?? s.linearized.frequency_hz;
    const parts = [];
    if (x > 0 || y > 0) {
      const who = [x > 0 ? `the displacer is on its stop ${Math.round(x * 100)} %` : null, y > 0 ? `the piston ${Math.round(y * 100)} %` : null].filter(Boolean).join(" and ");
      parts.push(`The motion grows until the stops hold it: ${who} of each cycle.`);
      if (Math.abs(s.cycle.frequency_hz - start) / start > 0.03) {
        parts.push(`The stops push back like stiff springs, so the cycle runs at ${f.hzText(s.cycle.frequency_hz)}, not the start-up's ${f.hzText(start)}.`);
      }
    } else {
      parts.push("The load and friction hold the motion below the stops: a limit cycle without contact.");
    }
    if (s.cycle.load_power_w <= 0) parts.push("No load is set, so no power is delivered: use the maximum-power load.");
    el.textContent = parts.join(" ");
  }

  function showError(err) {
    const unplaced = [];
    for (const p of err.fields ?? []) {
      const box = o.boxFor(p.field);
      if (box) o.markInvalid(box, p.reason);
      else unplaced.push(p);
    }
    const e = $("sim-error");
    e.textContent = unplaced.length || !(err.fields ?? []).length ? describeError({ ...err, fields: unplaced }) : "Correct the marked values: the time domain shows the last run until then.";
    e.hidden = false;
    $("panel-sim").classList.add("stale");
    $("sim-status").textContent = "not current";
    $("sim-status").dataset.state = "unknown";
  }

  /** One line describing the run, for readers who cannot see the traces. */
  function describe(r) {
    const s = r.simulation, f = units(o.freqUnit());
    if (stalled(s)) return `The simulated engine stalls: the motion dies out within ${s.config.duration_s.toFixed(1)} s.`;
    const c = s.cycle;
    return c
      ? `The simulated engine ${s.outcome === "limit_cycle" ? "settles on a limit cycle" : "is still changing"} at ${f.hzText(c.frequency_hz)} with strokes of ${(c.x_amplitude_m * 1e3).toFixed(2)} mm (displacer) and ${(c.y_amplitude_m * 1e3).toFixed(2)} mm (piston), ${c.load_power_w.toFixed(3)} W into the load.`
      : "The simulated engine has no full cycle yet.";
  }

  return { build, sync, show, showError, describe };
}
