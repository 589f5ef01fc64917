// The time-domain panel's controls and readouts. The fields edit `state.sim`, the stroke
// controller `state.ctl` and the T_h step `state.steps`; a blank field means the core's default,
// shown as the placeholder once a run has said it (a controller's gains: the core's proposal).

import { describeError } from "./api.js";
import { numberField, setText } from "./dom.js";
import { LOAD_KINDS, SIM_FIELDS, loadFieldNames } from "./state.js";
import { stalled } from "./timeplots.js";
import { described, paramText, units } from "./units.js";

const $ = (id) => document.getElementById(id);
const MAIN = ["duration_s"];
/** The controller's and the step's boxes: field, label, unit shown, factor from SI, optional. */
const CTL_FIELDS = [
  ["y_amplitude_m", "Stroke set point", "mm", 1e3, false],
  ["kp", "Proportional gain kp (blank: proposed)", "", 1, true],
  ["ki", "Integral gain ki (blank: proposed)", "1/s", 1, true],
];
const STEP_FIELDS = [["at_s", "At", "s", 1], ["t_h", "T_h steps to", "K", 1]];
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
  let lastStroke = null; // the piston's stroke in the last run's cycle, m

  function build() {
    const main = $("sim-fields"), more = $("sim-more-fields"), ctl = $("ctl-fields"), step = $("step-fields");
    for (const el of [main, more, ctl, step]) el.replaceChildren();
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
    for (const [k, label, unit, scale, optional] of CTL_FIELDS) {
      field(ctl, `ctl-${k}`, { label, display_unit: unit }, (box) => {
        const raw = box.value.trim();
        const v = Number(raw);
        if (raw === "" && optional) delete state.ctl[k];
        else if (raw !== "" && Number.isFinite(v)) state.ctl[k] = v / scale;
        else return o.markInvalid(box, optional ? "must be a number (blank: the core's proposal)" : "must be a number");
        o.clearInvalid(box);
        update();
      });
    }
    const acts = document.createElement("select");
    acts.id = "ctl-acts_on";
    const actsLabel = Object.assign(document.createElement("label"), { htmlFor: acts.id, textContent: "Acts on" });
    acts.addEventListener("change", () => {
      if (acts.value) state.ctl.acts_on = acts.value;
      else delete state.ctl.acts_on;
      update();
    });
    ctl.append(actsLabel, acts);
    $("ctl-on").addEventListener("change", () => {
      // 3 mm, or half the simulated piston stroke when there is one: a stroke the load can hold.
      const y = lastStroke ? Number((0.5 * lastStroke).toPrecision(2)) : 0.003;
      state.ctl = $("ctl-on").checked ? { y_amplitude_m: y } : null;
      update();
    });
    for (const [k, label, unit, scale] of STEP_FIELDS) {
      field(step, `step-${k}`, { label, display_unit: unit }, (box) => {
        const v = Number(box.value);
        if (box.value.trim() === "" || !Number.isFinite(v)) return o.markInvalid(box, "must be a number");
        o.clearInvalid(box);
        state.steps = [{ ...state.steps[0], [k]: v / scale }];
        update();
      });
    }
    $("step-on").addEventListener("change", () => {
      // Half-way through the run, 100 K hotter: the disturbance the controller is to reject.
      // A run of at least 20 s: the start-up settles before the step.
      const t = Math.max(20, state.sim.duration_s ?? config?.duration_s ?? 20);
      const th = o.params().t_h;
      state.steps = $("step-on").checked ? [{ at_s: Number((0.4 * t).toPrecision(2)), t_h: th + 100 }] : [];
      if ($("step-on").checked) state.sim.duration_s = t;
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
    $("ctl-on").disabled = !state.load;
    $("ctl-on").checked = state.ctl != null;
    $("ctl-fields").hidden = state.ctl == null;
    if (state.ctl || state.steps.length) $("ctl-box").open = true;
    const ran = config?.controller;
    for (const [k, , , scale] of CTL_FIELDS) {
      const box = $(`ctl-${k}`);
      if (!box || document.activeElement === box) continue;
      box.value = state.ctl?.[k] != null ? fmt(state.ctl[k] * scale) : "";
      box.placeholder = ran && ran[k] != null && k !== "y_amplitude_m" ? fmt(ran[k] * scale) : "";
    }
    const acts = $("ctl-acts_on");
    const kind = state.load && LOAD_KINDS[state.load.kind];
    const names = loadFieldNames(state.load);
    const key = names.join(",");
    if (acts.dataset.for !== key) {
      acts.dataset.for = key;
      acts.replaceChildren(new Option(kind ? `its main field (${described(`load.${kind.main_field}`).symbol})` : "—", ""),
        ...names.map((n) => new Option(described(n).label, n)));
    }
    acts.value = state.ctl?.acts_on ?? "";
    $("step-on").checked = state.steps.length > 0;
    $("step-fields").hidden = state.steps.length === 0;
    for (const [k, , , scale] of STEP_FIELDS) {
      const box = $(`step-${k}`);
      if (box && document.activeElement !== box) box.value = state.steps[0]?.[k] != null ? fmt(state.steps[0][k] * scale) : "";
    }
    setText($("ctl-note"), !state.load
      ? "A controller needs a load to act on: pick one under the engine's parameters."
      : ran?.loop_note ?? (ran ? `Starts at ${paramText(ran.acts_on, ran.reference)}, where the linear machine neither grows nor decays; ${ran.gains_proposed ? "gains proposed" : "gains as given"} (the amplitude loop is stable).` : ""));
  }

  const mm = (v) => `${(v * 1e3).toFixed(2)} mm`;
  const num4 = (v) => String(Number(v.toPrecision(4)));
  const watts = (v) => (Math.abs(v) >= 0.1 ? `${v.toFixed(3)} W` : `${(v * 1e3).toFixed(2)} mW`);

  function show(r) {
    const s = r.simulation;
    config = s.config;
    lastLinear = r.linear_load;
    lastStroke = s.cycle?.y_amplitude_m ?? null;
    sync();
    $("sim-error").hidden = true;
    $("panel-sim").classList.remove("stale");
    for (const k of [...Object.keys(SIM_FIELDS), ...CTL_FIELDS.map(([c]) => `controller.${c}`), "controller.acts_on", "t_h_steps[0].at_s", "t_h_steps[0].t_h"]) {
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
    const edge = l.critical == null
      ? (l.running_with_load ? `runs for every ${described(l.field).symbol} in its range` : `stalled for every ${described(l.field).symbol} in its range`)
      : `runs ${l.runs_above ? "above" : "below"} ${paramText(l.field, l.critical)}`;
    $("s-bmax").textContent = edge;
    $("s-bmax").title = "where the loaded linear model's leading pole crosses the axis along the load's main field";
    const m = l.matched;
    $("s-plin").textContent = `${watts(l.power_at_load_w)} at ${mm(l.y_amplitude_m)}` + (m.value == null ? "" : `; matched ${paramText(m.field, m.value)}: ${watts(m.load_power_w)}`);
    const ctl = s.controller;
    $("s-ctl").textContent = ctl
      ? `${ctl.settled ? "held" : "not held"}: last cycle ${mm(ctl.y_amplitude_set_m * (1 + ctl.error_rel))} against ${mm(ctl.y_amplitude_set_m)} (${(ctl.error_rel * 100).toFixed(2)} %, varying ${(ctl.variation_rel * 100).toFixed(2)} % over the last second)${ctl.settling_time_s != null ? `, settled ${ctl.settling_time_s.toFixed(1)} s after the ${s.config.t_h_steps?.length ? "step" : "start"}` : ""}; ${paramText(ctl.actuator.field, ctl.actuator.initial)} → ${num4(ctl.actuator.final)}`
      : "no controller";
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
    if (s.controller) {
      parts.length = 0;
      parts.push(s.controller.settled
        ? `The controller holds the piston's stroke at its set point by moving ${described(s.controller.actuator.field).symbol}: the stops are not reached.`
        : "The controller does not hold the stroke at its set point here: see its note and the actuator.");
    }
    if (s.cycle.load_power_w <= 0) parts.push("No load is set, so no power is delivered: pick a load under the engine's parameters.");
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
