// The status badge and the readouts: the analysis of the inputs now, asked on every input (it is
// what every plot of the linear model draws), and why it runs or stalls in words and numbers. A
// value the core refuses is marked where it was typed, the inputs go back to the last values it
// took, and the page says that what it shows is not current.

import { describeError } from "../api.js";
import { PARAMS } from "../boot.js";
import { $, setText } from "../dom.js";
import { ORDER } from "../controls.js";
import { analysisBody, changedFromPreset, currentParams, setParam } from "../state.js";
import { loadText } from "./machine.js";
import { num, paramText, shown, shownUnit, units } from "../units.js";

/** Why the engine runs or stalls, in words and numbers: which of the paper's levers says so. */
function reasons(a) {
  const [th, b, bp] = a.critical.details;
  const p = a.params;
  const out = { against: [], for: [] };
  const judge = (d, name) => {
    if (d.value == null || d.runs_above == null) return;
    const v = p[name], c = d.value;
    const runsHere = d.runs_above ? v > c : v < c;
    const word = v > c ? "above" : "below";
    const what = name === "t_h" ? "the onset" : "the critical";
    // As many digits as it takes for "above" and "below" to be seen (not "360 K is above 360 K").
    const digits = apart(shown(name, v), shown(name, c));
    (runsHere ? out.for : out.against).push(`${paramText(name, v, digits)} is ${word} ${what} ${num(shown(name, c), digits)} ${shownUnit(name)}`);
  };
  judge(th, "t_h");
  judge(bp, "b_p");
  judge(b, "b");
  return out;
}

const dash = (why) => ({ text: "—", why });

/** The significant digits (4 at least) at which `a` and `b` are written differently. */
export function apart(a, b) {
  let d = 4;
  while (d < 12 && num(a, d) === num(b, d)) d += 1;
  return d;
}

/** A readout: a figure, or a dash with why there is none; written only when it changed. */
function setReadout(id, value) {
  const el = $(id);
  const key = typeof value === "string" ? value : `${value.text}\n${value.why}`;
  if (el.dataset.shown === key) return;
  el.dataset.shown = key;
  el.replaceChildren();
  if (typeof value === "string") {
    el.textContent = value;
    return;
  }
  el.append(value.text);
  // Its title too: on a phone the words may be cut to two lines.
  el.append(Object.assign(document.createElement("small"), { className: "why", textContent: value.why, title: value.why }));
}

export default function readouts({ store, lastChanged, boxFor }) {
  const state = store.inputs;
  let redraws = 0;
  let drawn = null; // the answer drawn last
  let lastRunning = null;
  $("r-measured").title = "measured on the real Sunpower B-10B (the paper)";
  // Scrolled past the badge, its word and reason stay in a strip at the top (the dock's status: on
  // a phone it is there always).
  new IntersectionObserver(([e]) => document.body.toggleAttribute("data-badge-out", !e.isIntersecting && e.boundingClientRect.bottom < 0))
    .observe($("status"));

  function show(a) {
    const status = $("status");
    status.dataset.state = a.running ? "running" : "stalled";
    const r = reasons(a);
    const word = a.marginal ? "ON THE EDGE" : a.running ? "RUNNING" : "STALLED";
    setText(status.querySelector(".word"), word);
    // Running: the paper's two levers that say so (T_h over the onset, b_p under its critical value).
    const why = a.running
      ? (r.for.length ? r.for.slice(0, 2).join("; ") : `${a.rhp_poles} poles in the right half-plane`)
      : (r.against.length ? r.against.join("; ") : a.marginal ? "a pole pair is on the imaginary axis" : "every pole decays");
    // Which machine the figures are of: the load is in the loop.
    const reason = a.load ? `${why}; ${loadText(a.load)}` : why;
    setText(status.querySelector(".why"), reason);
    if (status.title !== reason) status.title = reason;
    const dock = $("dock-status");
    dock.dataset.state = status.dataset.state;
    setText(dock.querySelector(".word"), `${word}: `);
    setText(dock.querySelector(".why"), why);
    if (dock.title !== why) dock.title = why;
    if (lastRunning !== null && lastRunning !== a.running) {
      $("announce").textContent = `The engine ${a.running ? "now runs" : "stalls"}: ${why}.`;
    }
    lastRunning = a.running;
    const fr = units(state.freq_unit);
    setReadout("r-frequency", fr.freqText(a.w_rad_s));
    setReadout("r-measured", a.preset.measured_frequency_hz != null && a.preset.id === state.preset
      ? fr.hzText(a.preset.measured_frequency_hz)
      : dash("not measured for this engine"));
    setReadout("r-growth", `${a.growth_rate_per_s >= 0 ? "+" : ""}${a.growth_rate_per_s.toFixed(2)} 1/s`);
    const m = a.margins;
    setReadout("r-gm", m.gain_margin_db == null ? dash("no loop-gain scaling changes whether it runs") : `${m.gain_margin_db.toFixed(2)} dB`);
    setReadout("r-pm", m.phase_margin_deg == null ? dash("|L| never crosses 0 dB") : `${m.phase_margin_deg.toFixed(2)} °`);
    const iv = m.running_gain_interval_db;
    setReadout("r-interval", iv
      ? `${iv.lower_db == null ? "−∞" : iv.lower_db.toFixed(2)} … ${iv.upper_db == null ? "+∞" : `+${iv.upper_db.toFixed(2)}`}`
      : dash("stalled at 0 dB"));
    const [th, b, bp] = a.critical.details;
    setReadout("r-onset", a.onset_t_h_k == null ? dash(th.reason ?? "no onset in the range searched") : `${shown("t_h", a.onset_t_h_k).toFixed(1)} ${shownUnit("t_h")}`);
    // Written as the badge writes them (four significant figures): the same number in both.
    setReadout("r-bp", a.critical.b_p == null ? dash(bp.reason ?? "no critical value") : `${num(shown("b_p", a.critical.b_p), 4)} ${shownUnit("b_p")}`);
    setReadout("r-b", a.critical.b == null ? dash(b.reason ?? "no critical value") : `${num(shown("b", a.critical.b), 4)} ${shownUnit("b")}`);
    const n = a.nyquist;
    setReadout("r-nyquist", `N=${n.encirclements_cw} P=${n.open_loop_rhp_poles} Z=${n.predicted_rhp_poles}${n.consistent ? " ✓" : " ≠ eig"}`);
    const title = n.note ?? "Z = N + P agrees with the eigenvalues";
    if ($("r-nyquist").title !== title) $("r-nyquist").title = title;
  }

  /** Marks every figure that no longer matches the inputs, and says what it shows instead. */
  function showStale(a) {
    const refused = Object.keys(store.refused);
    const failure = store.failure("analysis");
    const stale = refused.length > 0 || failure !== null;
    document.body.classList.toggle("stale", stale);
    const note = $("stale");
    note.hidden = !stale;
    if (!stale) return;
    if (!a) {
      setText(note, failure ? `No figures yet: ${failure}` : "No figures yet: correct the marked values.");
      return;
    }
    const shownValues = refused.map((k) => paramText(k, a.params[k])).join(", ");
    setText(note, failure
      ? `Not current: ${failure} Showing the last values computed.`
      : `Not current: showing the last valid values (${shownValues}) until the marked ${refused.length === 1 ? "value is" : "values are"} corrected.`);
  }

  return {
    key: "analysis",
    request: (inputs) => ({ op: "analysis", body: analysisBody(inputs), when: "input" }),
    watch: (s) => [s.entry("analysis"), s.inputs.freq_unit, s.inputs.preset, s.refused, s.failure("analysis")],
    render(a) {
      if (a && store.entry("analysis") !== drawn) {
        drawn = store.entry("analysis");
        $("error").hidden = true;
        redraws += 1;
        document.body.dataset.redraws = String(redraws);
      }
      if (a) show(a);
      showStale(a);
    },
    /** The handout lists every parameter (in print, where the boxes are not). */
    print() {
      const params = currentParams(state);
      $("print-params").replaceChildren(...ORDER.map((n) => Object.assign(document.createElement("li"), {
        textContent: paramText(n, params[n]) + (changedFromPreset(state, n) ? " (changed)" : ""),
      })), Object.assign(document.createElement("li"), { className: "print-load", textContent: `the engine ${loadText(state.load)}` }));
    },
    /** A request that failed, or values the core refused: named where they were typed. */
    error(err) {
      let fields = err.fields ?? [];
      // "Numerically ill-conditioned" names no field: it is about the value just typed.
      if (!fields.length && lastChanged() && /ill-conditioned/.test(err.error ?? "")) {
        fields = [{ field: lastChanged(), reason: err.error }];
      }
      const ours = (f) => PARAMS[f] || f.startsWith("load.");
      const unplaced = fields.filter((p) => !(ours(p.field) && boxFor(p.field)));
      for (const p of fields) if (!unplaced.includes(p)) store.refuse(p.field, boxFor(p.field).value, p.reason, true);
      if (!fields.length) store.fail("analysis", err.error);
      // The inputs go back to the last values the core took; the boxes keep what was typed.
      const last = store.result("analysis");
      if (last && fields.some((p) => ours(p.field))) {
        store.change((s) => {
          for (const p of fields) if (PARAMS[p.field]) setParam(s, p.field, last.params[p.field]);
          if (fields.some((p) => p.field.startsWith("load."))) s.load = last.load ? { ...last.load } : null;
        }, store.gesture);
      }
      const e = $("error");
      e.hidden = unplaced.length === 0 && fields.length > 0;
      e.textContent = unplaced.length ? describeError({ ...err, fields: unplaced }) : err.error;
    },
  };
}
