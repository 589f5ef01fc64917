// A question for the class on the page: the count the teacher sees (a bar per choice, or a
// histogram of the numbers with the answer marked once revealed), and the card a follower answers
// on (choices as buttons, or a number with its unit; changeable until the teacher closes it; the
// answer shown when revealed). The numbers are the server's (the core's count); this draws them.

import { bodyOf } from "./api.js";
import { $, el } from "./dom.js";
import { num } from "./units.js";

const SVG = "http://www.w3.org/2000/svg";
const svg = (tag, attrs = {}) => {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
};

/** A number with its unit, as a question shows it. */
export const withUnit = (v, unit) => `${num(v)}${unit ? ` ${unit}` : ""}`;

/** The answer of a question (`{choice}` or `{value}`), in words. */
export function answerText(q, a) {
  if (!a) return "";
  return a.choice != null ? q.choices[a.choice] : withUnit(a.value, q.unit);
}

/** How a follower's answer `a` stands against the revealed answer of `q`. */
export function howClose(q, a) {
  if (q.kind === "choice") return a.choice === q.answer.choice ? "Right." : "Not this time.";
  const off = a.value - q.answer.value;
  const near = Math.abs(off) <= 1e-3 * Math.max(1, Math.abs(q.answer.value));
  // The difference to the answer's own last digit, as the answer is written.
  const decimals = (num(q.answer.value).split(".")[1] ?? "").length;
  const by = Number(Math.abs(off).toFixed(decimals));
  return near ? "Right on." : `Yours is ${by}${q.unit ? ` ${q.unit}` : ""} ${off < 0 ? "below" : "above"} it.`;
}

/** The teacher's count of `t` (`GET …/questions/{qid}`) drawn into `box`. */
export function drawTally(box, t) {
  const shown = t.revealed && t.answer;
  const head = el("p", { className: "tally-head" },
    el("strong", { textContent: `${t.count} answered` }),
    t.open ? " · open" : t.revealed ? " · answer shown" : " · closed");
  const body = [];
  if (t.tally) {
    const most = Math.max(1, ...t.tally);
    const list = el("ul", { className: "tally-bars" });
    t.tally.forEach((n, i) => {
      const right = shown && t.answer.choice === i;
      const bar = el("span", { className: "bar" });
      bar.style.width = `${(100 * n) / most}%`;
      list.append(el("li", { className: right ? "right" : "" },
        el("span", { className: "choice", textContent: `${right ? "✓ " : ""}${t.choices[i]}` }),
        el("span", { className: "track" }, bar),
        el("span", { className: "n", textContent: String(n) })));
    });
    body.push(list);
  } else if (t.histogram) {
    body.push(histogram(t.histogram, shown ? t.answer.value : null, t.unit));
    const h = t.histogram;
    const far = [h.below && `${h.below} far below`, h.above && `${h.above} far above`].filter(Boolean);
    body.push(el("p", { className: "hint", textContent: [
      h.median != null ? `Median ${withUnit(h.median, t.unit)}.` : "No answers yet.",
      far.length ? `${far.join(", ")} the rest, not drawn.` : "",
      shown ? `The answer: ${withUnit(t.answer.value, t.unit)}${t.answer.computed ? " (computed for this engine)" : ""}.` : "",
    ].filter(Boolean).join(" ") }));
  }
  if (shown && t.tally) body.push(el("p", { className: "hint", textContent: `The answer: ${t.choices[t.answer.choice]}.` }));
  box.replaceChildren(el("p", { className: "tally-prompt", textContent: t.prompt }), head, ...body);
}

/** A histogram of `h` as SVG, the answer `mark` drawn over it (when known). */
function histogram(h, mark, unit) {
  const W = 480, H = 190, L = 24, R = 24, B = 36, T = 16;
  const n = Math.max(1, h.counts.length);
  const most = Math.max(1, ...h.counts);
  const x = (v) => L + ((v - h.from) / (n * h.width)) * (W - L - R);
  const y = (c) => H - B - (c / most) * (H - B - T);
  const out = svg("svg", { viewBox: `0 0 ${W} ${H}`, class: "histogram", role: "img" });
  const words = h.counts.map((c, i) => `${c} from ${num(h.from + i * h.width)} to ${num(h.from + (i + 1) * h.width)}`).join(", ");
  out.setAttribute("aria-label", `Histogram of the answers${unit ? ` in ${unit}` : ""}: ${words}${mark != null ? `; the answer ${num(mark)}` : ""}`);
  out.append(svg("line", { x1: L, x2: W - R, y1: H - B, y2: H - B, class: "axis" }));
  h.counts.forEach((c, i) => {
    const x0 = x(h.from + i * h.width), x1 = x(h.from + (i + 1) * h.width);
    out.append(svg("rect", { x: x0 + 1, y: y(c), width: Math.max(1, x1 - x0 - 2), height: H - B - y(c), class: "bin" }));
    if (c) out.append(Object.assign(svg("text", { x: (x0 + x1) / 2, y: y(c) - 3, "text-anchor": "middle", class: "count" }), { textContent: String(c) }));
  });
  // Every other edge labelled when they are many.
  const every = n > 8 ? 2 : 1;
  for (let i = 0; i <= n; i += every) {
    const v = h.from + i * h.width;
    out.append(Object.assign(svg("text", { x: x(v), y: H - B + 15, "text-anchor": "middle", class: "tick" }), { textContent: num(v) }));
  }
  if (unit) out.append(Object.assign(svg("text", { x: W - 2, y: H - 4, "text-anchor": "end", class: "tick" }), { textContent: unit }));
  if (mark != null && Number.isFinite(mark)) {
    const mx = Math.max(L, Math.min(W - R, x(mark)));
    out.append(svg("line", { x1: mx, x2: mx, y1: T - 6, y2: H - B, class: "mark" }));
    out.append(Object.assign(svg("text", { x: mx, y: T - 2 + 0, "text-anchor": mx > W * 0.7 ? "end" : "start", dx: mx > W * 0.7 ? -4 : 4, class: "mark-label" }), { textContent: `answer ${num(mark)}` }));
  }
  return out;
}

/**
 * While a question whose answer is the analysis' `figure` waits for its reveal, what shows that
 * figure on the page is hidden (the elements marked `data-shows`, the locus's crossing labels);
 * `null` shows it all again. `redraw()` draws the plots again when it changes.
 */
export function conceal(figure, redraw) {
  const was = document.body.dataset.conceal ?? null;
  if (was === (figure ?? null)) return;
  if (figure) document.body.dataset.conceal = figure;
  else delete document.body.dataset.conceal;
  for (const el of document.querySelectorAll("[data-shows]")) {
    el.classList.toggle("concealed", !!figure && el.dataset.shows.split(" ").includes(figure));
  }
  redraw();
}

/** The figure a question's answer is (`conceals`), while it is not yet revealed. */
export const concealed = (q) => (q && !q.revealed ? q.conceals ?? null : null);

const ANSWERER = (code) => `stirling-answerer:${code}`;
const ANSWERS = (code) => `stirling-answers:${code}`;

/**
 * A follower's card for the questions of session `code`: `show(asked)` with each `question` or
 * `reveal` event's question; `redraw()` draws the plots again (what they show is concealed).
 */
export function createQuestionCard(code, redraw) {
  const card = $("question-card");
  let asked = null;
  const mine = () => JSON.parse(localStorage.getItem(ANSWERS(code)) ?? "{}");
  const keepMine = (qid, a) => localStorage.setItem(ANSWERS(code), JSON.stringify({ ...mine(), [qid]: a }));

  async function identity(fresh = false) {
    let id = fresh ? null : localStorage.getItem(ANSWERER(code));
    if (id) return id;
    const res = await fetch(`/api/live/${code}/followers`, { method: "POST" });
    const b = await bodyOf(res);
    if (res.status !== 201) throw new Error(b.error);
    localStorage.setItem(ANSWERER(code), b.follower_id);
    return b.follower_id;
  }

  async function send(a) {
    const q = asked;
    $("question-status").textContent = "Sending…";
    const put = async (id) => fetch(`/api/live/${code}/questions/${q.question_id}/answers/${id}`, { method: "PUT", headers: { "content-type": "application/json" }, body: JSON.stringify(a) });
    try {
      let res = await put(await identity());
      // An identity this session does not know (storage of another server's session): a new one.
      if (res.status === 404 && /no follower/.test((await bodyOf(res.clone())).error)) res = await put(await identity(true));
      if (res.status === 204) {
        keepMine(q.question_id, a);
        if (asked?.question_id === q.question_id) draw();
        return;
      }
      const b = await bodyOf(res);
      $("question-status").textContent = res.status === 409 ? "The question is closed: your answer was not taken." : `Not sent: ${b.error}. Try again.`;
    } catch (e) {
      $("question-status").textContent = `Not sent (${e.message}). Try again.`;
    }
  }

  function draw() {
    const q = asked;
    card.hidden = false;
    card.dataset.state = q.revealed ? "revealed" : q.open ? "open" : "closed";
    const a = mine()[q.question_id] ?? null;
    $("question-prompt").textContent = q.prompt;
    const form = $("question-form");
    form.replaceChildren();
    if (q.kind === "choice") {
      q.choices.forEach((c, i) => {
        const b = el("button", { type: "button", textContent: c, disabled: !q.open, className: a?.choice === i ? "primary" : "" });
        b.setAttribute("aria-pressed", String(a?.choice === i));
        if (q.revealed && q.answer?.choice === i) b.classList.add("right");
        b.addEventListener("click", () => send({ choice: i }));
        form.append(b);
      });
    } else {
      const input = el("input", { type: "number", step: "any", inputMode: "decimal", id: "question-value", disabled: !q.open, value: a?.value ?? "" });
      const label = el("label", { htmlFor: "question-value", className: "inline" }, "Your answer ", input, q.unit ? ` ${q.unit}` : "");
      const go = el("button", { type: "submit", className: "primary", textContent: a ? "Change" : "Send", disabled: !q.open });
      form.append(label, go);
    }
    const yours = a ? `Your answer: ${answerText(q, a)}.` : "";
    $("question-status").textContent = q.revealed
      ? `${yours} The answer: ${answerText(q, q.answer)}.${a ? ` ${howClose(q, a)}` : ""}`.trim()
      : q.open
        ? (a ? `${yours} You can change it until the question is closed.` : "Answer on your own: no one sees who answered what.")
        : `Closed. ${yours || "You did not answer."}`;
  }

  $("question-form").addEventListener("submit", (e) => {
    e.preventDefault();
    const v = $("question-value")?.valueAsNumber;
    if (Number.isFinite(v)) send({ value: v });
    else $("question-status").textContent = "Type a number first.";
  });

  return {
    show(q) {
      const fresh = asked?.question_id !== q.question_id;
      asked = q;
      conceal(concealed(q), redraw);
      draw();
      if (fresh || q.revealed) $("announce").textContent = q.revealed ? `The answer: ${answerText(q, q.answer)}.` : `A question: ${q.prompt}`;
      if (fresh) card.scrollIntoView({ block: "nearest" });
    },
  };
}
