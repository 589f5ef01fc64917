// Power against load: a sweep of the load's main field (a damper's b_load for the bare engine),
// each point a simulated limit cycle, run when asked (it takes seconds); the simulation's load
// marked on it. The sweep says when the engine has changed since, and a click on the curve (or
// the maximum-power button) sets the load.

import { describeError } from "../api.js";
import { $, setText } from "../dom.js";
import { LOAD_KINDS, sweepBody } from "../state.js";
import { createLoadCurve } from "../timeplots.js";
import { paramText, units } from "../units.js";
import { initialLoad, titled } from "./machine.js";

/** What a sweep answers: the machine and options, but not the swept field's value (the sweep
 * sets it; the bare engine's sweep is of a damper, the same as a damper's). */
const answers = (inputs) => {
  const { load = { kind: "damper" }, ...rest } = sweepBody(inputs);
  return { ...rest, load: { ...load, [LOAD_KINDS[load.kind].main_field]: undefined } };
};

export default function load({ store, tip, freqUnit, compute, edit }) {
  const state = store.inputs;
  /** The swept field at `v`: the bare engine's sweep is of a damper, which it then gets. */
  const setLoad = (v) => edit((s) => {
    const field = store.result("load")?.field ?? "load.b_load";
    const value = Number(v.toPrecision(4));
    s.load = s.load ? { ...s.load, [field.slice(5)]: value } : { ...initialLoad("damper"), [field.slice(5)]: value };
  });
  const chart = {
    ids: ["plot-load"],
    title: () => titled(`Power against load`, store.inputs.load),
    make: ([el]) => createLoadCurve(el, tip, setLoad, freqUnit),
    fill(plot) {
      const sweep = store.result("load"), sim = store.result("sim");
      if (sweep) plot.update(sweep);
      const l = sim?.simulation.config.load;
      if (sweep && l) plot.mark(l[sweep.field.slice(5)] ?? 0);
    },
  };

  async function run() {
    const btn = $("sweep-run");
    btn.disabled = true;
    btn.textContent = "Sweeping…";
    const asked = answers(state);
    try {
      const { ok, body: res } = await compute.call("load-sweep", sweepBody(state), "jobs");
      if (!ok) {
        $("sweep-note").textContent = describeError(res);
        return null;
      }
      store.answer("load", res, asked);
      return res;
    } catch (err) {
      $("sweep-note").textContent = `The server did not answer (${err.message}).`;
      return null;
    } finally {
      btn.disabled = false;
      btn.textContent = "Sweep load";
    }
  }
  $("sweep-run").addEventListener("click", run);
  $("best-load").addEventListener("click", async () => {
    const sweep = store.current("load", answers(state)) ? store.result("load") : await run();
    if (sweep?.best) setLoad(sweep.best.value);
  });

  return {
    key: "load",
    element: "panel-load",
    ran: () => store.result("load") !== null,
    charts: { load: chart },
    present: { load: "Power against load" },
    watch: (s) => [s.entry("load"), s.entry("sim"), answers(s.inputs), s.inputs.freq_unit],
    render(sweep) {
      chart.fill(chart.plot);
      const note = $("sweep-note");
      if (!sweep) return setText(note, "Simulates the limit cycle at each load (a few seconds of engine time each).");
      const stale = !store.current("load", answers(state));
      const best = sweep.best;
      setText(note, (best
        ? `Most power into the load: ${best.load_power_w.toFixed(3)} W at ${paramText(sweep.field, best.value)} (${(best.y_amplitude_m * 1e3).toFixed(2)} mm piston stroke, ${units(state.freq_unit).hzText(best.frequency_hz)}). The linear model's matched value at that stroke: ${sweep.linear.matched.value == null ? "none" : paramText(sweep.field, sweep.linear.matched.value)}.`
        : "No load of the sweep keeps the engine running.") + (stale ? " The engine has changed since: sweep again." : ""));
      note.dataset.stale = String(stale);
    },
  };
}
