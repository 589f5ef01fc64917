// Power against load: a sweep of the load, each point a simulated limit cycle, run when asked (it
// takes seconds); the simulation's load marked on it. The sweep says when the engine has changed
// since, and a click on the curve (or the maximum-power button) sets the load.

import { describeError } from "../api.js";
import { $, setText } from "../dom.js";
import { sweepBody } from "../state.js";
import { createLoadCurve } from "../timeplots.js";
import { toStep, units } from "../units.js";

/** What a sweep answers: the engine and options, but not b_load (the sweep sets it). */
const answers = (inputs) => {
  const body = sweepBody(inputs);
  return { ...body, sim: { ...body.sim, b_load: undefined } };
};

export default function load({ store, tip, freqUnit, compute }) {
  const state = store.inputs;
  const setLoad = (b) => store.change((s) => {
    s.sim.b_load = toStep("b_p", b, store.result("analysis")?.ranges);
  });
  const chart = {
    ids: ["plot-load"],
    title: () => "Power against load",
    make: ([el]) => createLoadCurve(el, tip, setLoad, freqUnit),
    fill(plot) {
      const sweep = store.result("load"), sim = store.result("sim");
      if (sweep) plot.update(sweep);
      if (sim) plot.mark(sim.simulation.config.b_load);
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
    if (sweep?.best) setLoad(sweep.best.b_load);
  });

  return {
    key: "load",
    element: "panel-load",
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
        ? `Most power into the load: ${best.load_power_w.toFixed(3)} W at b_load = ${best.b_load.toFixed(3)} N·s/m (${(best.y_amplitude_m * 1e3).toFixed(2)} mm piston stroke, ${units(state.freq_unit).hzText(best.frequency_hz)}).`
        : "No load of the sweep keeps the engine running.") + (stale ? " The engine has changed since: sweep again." : ""));
      note.dataset.stale = String(stale);
    },
  };
}
