//! Lessons, questions and their counts (`api::lesson`): every rule of the checks at its bounds, the
//! answer computed for a step's engine against the state matrix written out in `loaded/mod.rs`
//! (its eigenvalues by nalgebra, the onset by a bisection written there), and the histogram
//! against bins worked out here.

use serde_json::{Value, json};
use stirling_lab::api::ApiError;
use stirling_lab::api::lesson::{
    self, Answer, AnswerKey, CHOICES_MAX, HISTOGRAM_BINS_MAX, OUTLIER_IQRS, PROMPT_MAX_CHARS,
    Question, QuestionKind, STEPS_MAX, TITLE_MAX_CHARS,
};
use stirling_lab::api::live;
use stirling_lab::numeric::C64;

mod loaded;
use loaded::*;

/// How close a computed answer is to the figure worked out here, relative to its size (the
/// core's onset search stops within 1e-7 of T_h; the eigenvalues agree to `POLE_REL`).
const ANSWER_REL: f64 = 1e-6;

fn fields(e: ApiError) -> Vec<String> {
    match e {
        ApiError::Invalid(p) => {
            let mut f: Vec<String> = p.into_iter().map(|p| p.field).collect();
            f.sort();
            f
        }
        e => panic!("not a field error: {e:?}"),
    }
}

fn refused_question(q: Value) -> Vec<String> {
    fields(lesson::check_question(q).unwrap_err())
}

#[test]
fn a_question_is_checked_field_by_field_at_its_bounds() {
    let ok = |q: Value| lesson::check_question(q.clone()).unwrap_or_else(|e| panic!("{q}: {e}"));
    let p = "p".repeat(PROMPT_MAX_CHARS);
    let q = ok(
        json!({"prompt": p, "kind": "number", "unit": "K".repeat(16), "answer": {"value": 1.5}}),
    );
    assert_eq!(q.kind, QuestionKind::Number);
    assert_eq!(q.answer.unwrap().value, Some(1.5));
    let choices: Vec<String> = (0..CHOICES_MAX).map(|i| format!("c{i}")).collect();
    let q = ok(
        json!({"prompt": "?", "kind": "choice", "choices": choices, "answer": {"choice": CHOICES_MAX - 1}}),
    );
    assert_eq!(q.choices.len(), CHOICES_MAX);
    ok(json!({"prompt": "?", "kind": "choice", "choices": ["a", "b"]}));
    // An empty unit is no unit.
    assert_eq!(
        ok(json!({"prompt": "?", "kind": "number", "unit": ""})).unit,
        None
    );
    for (q, want) in [
        (json!({"kind": "number"}), vec!["prompt"]),
        (
            json!({"prompt": "p".repeat(PROMPT_MAX_CHARS + 1), "kind": "number"}),
            vec!["prompt"],
        ),
        (json!({"prompt": "  ", "kind": "number"}), vec!["prompt"]),
        (json!({"prompt": "?"}), vec!["kind"]),
        (json!({"prompt": "?", "kind": "poll"}), vec!["kind"]),
        (
            json!({"prompt": "?", "kind": "number", "unit": "K".repeat(17)}),
            vec!["unit"],
        ),
        (
            json!({"prompt": "?", "kind": "number", "choices": ["a", "b"]}),
            vec!["choices"],
        ),
        (json!({"prompt": "?", "kind": "choice"}), vec!["choices"]),
        (
            json!({"prompt": "?", "kind": "choice", "choices": ["a"]}),
            vec!["choices"],
        ),
        (
            json!({"prompt": "?", "kind": "choice", "choices": ["a", "b", "c", "d", "e", "f", "g"]}),
            vec!["choices"],
        ),
        (
            json!({"prompt": "?", "kind": "choice", "choices": ["a", " "]}),
            vec!["choices[1]"],
        ),
        (
            json!({"prompt": "?", "kind": "choice", "choices": ["a", "b".repeat(121)]}),
            vec!["choices[1]"],
        ),
        (
            json!({"prompt": "?", "kind": "choice", "choices": ["a", "b"], "unit": "K"}),
            vec!["unit"],
        ),
        (
            json!({"prompt": "?", "kind": "choice", "choices": ["a", "b"], "answer": {"choice": 2}}),
            vec!["answer"],
        ),
        (
            json!({"prompt": "?", "kind": "choice", "choices": ["a", "b"], "answer": {"value": 1}}),
            vec!["answer"],
        ),
        (
            json!({"prompt": "?", "kind": "number", "answer": {"choice": 0}}),
            vec!["answer"],
        ),
        (
            json!({"prompt": "?", "kind": "number", "answer": {}}),
            vec!["answer"],
        ),
        (
            json!({"prompt": "?", "kind": "number", "answer": {"value": 1, "computed": "frequency_hz"}}),
            vec!["answer"],
        ),
        (
            json!({"prompt": "?", "kind": "number", "answer": {"computed": "nope"}}),
            vec!["answer.computed"],
        ),
        (
            json!({"prompt": "?", "kind": "number", "zz": 1}),
            vec!["zz"],
        ),
        (
            json!({"kind": "choice", "choices": ["a"], "unit": "K"}),
            vec!["choices", "prompt", "unit"],
        ),
    ] {
        assert_eq!(refused_question(q.clone()), want, "{q}");
    }
    assert_eq!(refused_question(json!([1])), ["body"]);
    // An over-long text is shown by its length, not echoed; a blank one as sent.
    let e =
        lesson::check_question(json!({"prompt": "p".repeat(301), "kind": "number"})).unwrap_err();
    let ApiError::Invalid(p) = e else { panic!() };
    assert_eq!(p[0].value, json!("(301 characters)"));
    assert_eq!(p[0].reason, "must be 1 to 300 characters, not only spaces");
    let ApiError::Invalid(p) =
        lesson::check_question(json!({"prompt": " ", "kind": "number", "unit": "u".repeat(17)}))
            .unwrap_err()
    else {
        panic!()
    };
    assert_eq!(
        (p[0].value.clone(), p[1].value.clone()),
        (json!(" "), json!("(17 characters)"))
    );
    assert_eq!(p[1].reason, "must be at most 16 characters");
    let ApiError::Invalid(p) =
        lesson::check_question(json!({"prompt": " ".repeat(300), "kind": "number"})).unwrap_err()
    else {
        panic!()
    };
    assert_eq!(
        p[0].value,
        json!(" ".repeat(300)),
        "a blank text within the bound is shown as sent"
    );
}

#[test]
fn an_answer_takes_exactly_its_question_s_field() {
    let choice = Question {
        prompt: "?".into(),
        kind: QuestionKind::Choice,
        choices: vec!["a".into(), "b".into(), "c".into()],
        unit: None,
        answer: None,
    };
    let number = Question {
        kind: QuestionKind::Number,
        choices: vec![],
        ..choice.clone()
    };
    let a = |q: &Question, v: Value| lesson::check_answer(q, v).map_err(fields);
    assert_eq!(a(&choice, json!({"choice": 2})).unwrap().choice, Some(2));
    assert_eq!(a(&choice, json!({"choice": 0})).unwrap().choice, Some(0));
    assert_eq!(
        a(&number, json!({"value": -3.5})).unwrap().value,
        Some(-3.5)
    );
    for (q, v, want) in [
        (&choice, json!({"choice": 3}), "choice"),
        (&choice, json!({"value": 1}), "choice"),
        (&choice, json!({"choice": 1, "value": 1}), "choice"),
        (&choice, json!({}), "choice"),
        (&number, json!({"choice": 1}), "value"),
        (&number, json!({}), "value"),
        (&number, json!({"value": "x"}), "value"),
        (&number, json!({"value": 1, "extra": 1}), "extra"),
        (&choice, json!({"choice": -1}), "choice"),
    ] {
        assert_eq!(a(q, v.clone()).unwrap_err(), [want], "{v}");
    }
}

fn step(view: Value) -> Value {
    json!({"title": "s", "view": view})
}

#[test]
fn a_lesson_is_checked_with_every_step_named_and_its_bounds() {
    let engine = json!({"params": {"t_h": 340}});
    let steps: Vec<Value> = (0..STEPS_MAX).map(|_| step(engine.clone())).collect();
    let l = lesson::check(json!({"title": "t".repeat(TITLE_MAX_CHARS), "steps": steps})).unwrap();
    assert_eq!(l.steps.len(), STEPS_MAX);
    // Each step's engine filled in from its preset.
    assert_eq!(l.steps[0].view["params"]["t_h"], 340.0);
    assert_eq!(l.steps[0].view["preset"], "b10b");
    assert_eq!(l.steps[0].view["params"]["m_p"], 0.465);
    let full = lesson::check(json!({"title": "t", "steps": [{
        "title": "x".repeat(TITLE_MAX_CHARS), "note": "n".repeat(2000),
        "view": {"preset": "b10b-cold", "params": {}, "view": {"locus": "b_p", "load": {"kind": "damper", "b_load": 2}}},
        "present": ["locus", "design_map"],
        "question": {"prompt": "?", "kind": "number", "answer": {"computed": "onset_t_h_k"}}
    }]}))
    .unwrap();
    let s = &full.steps[0];
    assert_eq!(s.present, ["locus", "design_map"]);
    assert_eq!(s.view["view"]["load"]["b_load"], 2.0);
    assert_eq!(s.view["preset"], "b10b-cold");
    // Stored as asked: the computed answer is worked out when it is asked live, not here.
    assert_eq!(
        s.question.as_ref().unwrap().answer,
        Some(AnswerKey {
            computed: Some(stirling_lab::analysis::design::Figure::OnsetTHK),
            ..Default::default()
        })
    );
    // A step's zoom: each plot's box, kept as sent.
    let zoomed = lesson::check(
        json!({"title": "t", "steps": [{"title": "z", "view": {"params": {}},
        "zoom": {"locus.locus": [-20, 5, -100, 100], "bode.bode": [0.1, 100, -40, 20]}}]}),
    )
    .unwrap();
    assert_eq!(
        zoomed.steps[0].zoom["locus.locus"],
        [-20.0, 5.0, -100.0, 100.0]
    );
    assert_eq!(zoomed.steps[0].zoom.len(), 2);
    assert!(full.steps[0].zoom.is_empty());
    let sixteen: serde_json::Map<String, Value> = (0..16)
        .map(|i| (format!("p.c{}", "x".repeat(i)), json!([0, 1, 0, 1])))
        .collect();
    let kept = lesson::check(
        json!({"title": "t", "steps": [{"title": "z", "view": {"params": {}}, "zoom": sixteen}]}),
    )
    .unwrap();
    assert_eq!(kept.steps[0].zoom.len(), 16);
    let many: serde_json::Map<String, Value> = (0..17)
        .map(|i| (format!("p.c{}", "x".repeat(i)), json!([0, 1, 0, 1])))
        .collect();
    let refused = |v: Value| fields(lesson::check(v).unwrap_err());
    assert_eq!(
        refused(
            json!({"title": "t", "steps": [{"title": "z", "view": {"params": {}}, "zoom": many}]})
        ),
        ["steps[0].zoom"]
    );
    assert_eq!(
        refused(
            json!({"title": "t", "steps": [{"title": "z", "view": {"params": {}}, "zoom": {
            "Locus": [0, 1, 0, 1], "a": [1, 0, 0, 1], "b": [0, 1, 1, 1], "e": [2, 2, 0, 1], "c": [0, 1, 0], "d": [0, 1, 0, 1, 2], "ok.one": [0, 1, 0, 1]}}]})
        ),
        [
            "steps[0].zoom.Locus",
            "steps[0].zoom.a",
            "steps[0].zoom.b",
            "steps[0].zoom.c",
            "steps[0].zoom.d",
            "steps[0].zoom.e"
        ]
    );
    assert_eq!(refused(json!({"steps": [step(engine.clone())]})), ["title"]);
    assert_eq!(refused(json!({"title": "t"})), ["steps"]);
    assert_eq!(refused(json!({"title": "t", "steps": []})), ["steps"]);
    assert_eq!(
        refused(json!({"title": "t", "steps": "all"})),
        ["steps"],
        "named once"
    );
    let ApiError::Invalid(p) =
        lesson::check(json!({"title": "t", "steps": [{"title": "a", "view": 3}]})).unwrap_err()
    else {
        panic!()
    };
    assert_eq!(p[0].reason, "must be a JSON object (an engine and a view)");
    let over: Vec<Value> = (0..=STEPS_MAX).map(|_| step(engine.clone())).collect();
    assert_eq!(refused(json!({"title": "t", "steps": over})), ["steps"]);
    assert_eq!(
        refused(json!({"title": "t".repeat(TITLE_MAX_CHARS + 1), "steps": [step(engine.clone())]})),
        ["title"]
    );
    assert_eq!(
        refused(json!({"title": "t", "steps": [
            {"title": "", "note": "n".repeat(2001), "view": {"params": {"t_h": 340}}},
            {"title": "b", "view": "x"},
            {"title": "c"},
            {"title": "d", "view": {"params": {"b_p": -1}, "view": {"locus": "load.b_load"}}},
            {"title": "e", "view": {"params": {}}, "present": ["a", "b", "c"]},
            {"title": "f", "view": {"params": {}}, "present": ["Locus", "", "x".repeat(33), "ok_one"]},
            {"title": "g", "view": {"params": {}}, "question": {"kind": "number"}},
            {"title": "h", "view": {"params": {}, "lesson": {"id": "x", "step": 40}}},
        ]})),
        [
            "steps[0].note",
            "steps[0].title",
            "steps[1].view",
            "steps[2].view",
            "steps[3].view.b_p",
            "steps[3].view.view.locus",
            "steps[4].present",
            "steps[5].present",
            "steps[5].present[0]",
            "steps[5].present[1]",
            "steps[5].present[2]",
            "steps[6].question.prompt",
            "steps[7].view.lesson.step",
        ]
    );
}

#[test]
fn a_live_state_may_name_a_lesson_step_within_a_lesson_s_length() {
    let s =
        live::check(json!({"params": {}, "lesson": {"id": "abc", "step": STEPS_MAX - 1}})).unwrap();
    assert_eq!(s.lesson.unwrap().step, STEPS_MAX - 1);
    // Without a lesson the state is as it was before lessons (the same JSON to old followers).
    let plain = serde_json::to_value(live::check(json!({"params": {}})).unwrap()).unwrap();
    assert!(plain.get("lesson").is_none(), "{plain}");
    let e =
        live::check(json!({"params": {}, "lesson": {"id": "abc", "step": STEPS_MAX}})).unwrap_err();
    assert_eq!(fields(e), ["lesson.step"]);
    let e = live::check(json!({"params": {}, "lesson": {"step": 1}})).unwrap_err();
    assert_eq!(fields(e), ["lesson.id"]);
}

/// A number question whose answer is `figure`, computed for `state`'s engine.
fn computed(figure: &str, state: Value) -> Result<f64, ApiError> {
    let q = lesson::check_question(
        json!({"prompt": "?", "kind": "number", "answer": {"computed": figure}}),
    )
    .unwrap();
    let s = live::check(state).unwrap();
    let r = lesson::resolve(q, &s)?;
    let a = r.answer.unwrap();
    assert_eq!(
        a.computed.unwrap().as_str(),
        figure,
        "the figure is kept beside its value"
    );
    Ok(a.value.unwrap())
}

#[test]
fn a_computed_answer_is_the_figure_of_the_engine_shown_when_asked() {
    for (t_h, load) in [
        (340.0, TestLoad::None),
        (600.0, TestLoad::None),
        (450.0, TestLoad::Damper(2.0)),
    ] {
        let p = with(b10b(), "t_h", t_h);
        let view = match load {
            TestLoad::None => json!({}),
            l => json!({"load": l.json()}),
        };
        let state = json!({"params": {"t_h": t_h}, "view": view});
        // The onset: where the leading eigenvalue crosses into the right half-plane, by bisection
        // over T_h from just above T_k.
        let runs = |th: f64| leading(&eigen(&with(p.clone(), "t_h", th), load)).re > 0.0;
        let onset = bisect(runs, 290.0, 1500.0);
        let got = computed("onset_t_h_k", state.clone()).unwrap();
        assert!(
            (got - onset).abs() <= ANSWER_REL * onset,
            "onset {got} against {onset} at {t_h} K"
        );
        let lead: C64 = leading(&eigen(&p, load));
        let f = lead.im.abs() / (2.0 * std::f64::consts::PI);
        let got = computed("frequency_hz", state.clone()).unwrap();
        assert!(
            (got.abs() - f).abs() <= ANSWER_REL * f,
            "frequency {got} against {f}"
        );
        let got = computed("growth_rate_per_s", state.clone()).unwrap();
        assert!(
            (got - lead.re).abs() <= ANSWER_REL * lead.norm(),
            "growth {got} against {}",
            lead.re
        );
        let mass = 0.075 + 0.465;
        assert!((computed("moving_mass_kg", state).unwrap() - mass).abs() < 1e-12);
    }
    // A figure the engine has not: named, with why.
    let e = computed("load_power_w", json!({"params": {}})).unwrap_err();
    assert_eq!(fields(e.clone()), ["answer.computed"]);
    assert!(e.to_string().contains("answer.computed"), "{e}");
    // A question with a given answer (or none) is asked as it is.
    let q =
        lesson::check_question(json!({"prompt": "?", "kind": "number", "answer": {"value": 7}}))
            .unwrap();
    let s = live::check(json!({"params": {}})).unwrap();
    assert_eq!(lesson::resolve(q.clone(), &s).unwrap(), q);
}

#[test]
fn a_choice_question_s_tally_counts_each_choice() {
    let q = lesson::check_question(
        json!({"prompt": "?", "kind": "choice", "choices": ["a", "b", "c"]}),
    )
    .unwrap();
    let ans: Vec<Answer> = [0, 2, 2, 1, 2, 0]
        .iter()
        .map(|&c| Answer {
            choice: Some(c),
            value: None,
        })
        .collect();
    let c = lesson::count(&q, &ans, false);
    assert_eq!(c.count, 6);
    assert_eq!(c.tally, Some(vec![2, 1, 3]));
    assert!(c.histogram.is_none());
    let none = lesson::count(&q, &[], true);
    assert_eq!((none.count, none.tally), (0, Some(vec![0, 0, 0])));
}

/// The histogram worked out here: the middle half's reach, the answer inside the range, ⌈√n⌉ bins
/// (at most 12) of the smallest width of 1, 2 or 5 times a power of ten at least the span over
/// them, from a multiple of the width.
fn histogram_here(values: &[f64], mark: Option<f64>) -> (f64, f64, Vec<u64>, u64, u64) {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let at = p * (v.len() - 1) as f64;
        let i = at.floor() as usize;
        if i + 1 < v.len() {
            v[i] + (at - i as f64) * (v[i + 1] - v[i])
        } else {
            v[i]
        }
    };
    let iqr = q(0.75) - q(0.25);
    let mut lo = v[0].max(q(0.25) - OUTLIER_IQRS * iqr);
    let mut hi = v[v.len() - 1].min(q(0.75) + OUTLIER_IQRS * iqr);
    if let Some(m) = mark {
        lo = lo.min(m);
        hi = hi.max(m);
    }
    let bins = ((v.len() as f64).sqrt().ceil() as usize).clamp(1, HISTOGRAM_BINS_MAX);
    let raw = if hi > lo {
        (hi - lo) / bins as f64
    } else {
        lo.abs().max(1.0) * 0.01
    };
    let mut width = f64::INFINITY;
    for k in -30..30 {
        for m in [1.0, 2.0, 5.0] {
            let w = m * 10f64.powi(k);
            if w >= raw * (1.0 - 1e-12) && w < width {
                width = w;
            }
        }
    }
    let from = (lo / width).floor() * width;
    let n = ((hi - from) / width).floor() as usize + 1;
    let mut counts = vec![0; n];
    let (mut below, mut above) = (0, 0);
    for &x in &v {
        if x < lo {
            below += 1;
        } else if x > hi {
            above += 1;
        } else {
            counts[(((x - from) / width).floor() as usize).min(n - 1)] += 1;
        }
    }
    (from, width, counts, below, above)
}

#[test]
fn a_number_question_s_histogram_is_the_bins_worked_out_here() {
    // A small generator of its own: the same answers on every run.
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for n in [1usize, 2, 3, 5, 17, 100, 400] {
        for spread in [0.5, 20.0, 3000.0] {
            let mut values: Vec<f64> = (0..n).map(|_| 340.0 + spread * (next() - 0.5)).collect();
            // Typos far out, once the class is large enough to have them.
            if n >= 17 {
                values.push(1e9);
                values.push(-4.0e6);
            }
            for mark in [None, Some(360.0), Some(1e4)] {
                let h = lesson::histogram(&values, mark);
                let (from, width, counts, below, above) = histogram_here(&values, mark);
                let what = format!("n {n}, spread {spread}, mark {mark:?}");
                assert!(
                    (h.width - width).abs() <= 1e-12 * width,
                    "{what}: width {} against {width}",
                    h.width
                );
                assert!(
                    (h.from - from).abs() <= 1e-9 * width.max(from.abs()),
                    "{what}: from {} against {from}",
                    h.from
                );
                assert_eq!(
                    (h.counts.clone(), h.below, h.above),
                    (counts, below, above),
                    "{what}"
                );
                assert!(
                    h.counts.len() <= HISTOGRAM_BINS_MAX + 2,
                    "{what}: {} bins",
                    h.counts.len()
                );
                assert_eq!(
                    h.counts.iter().sum::<u64>() + h.below + h.above,
                    values.len() as u64,
                    "{what}: every answer counted once"
                );
                let mut sorted = values.clone();
                sorted.sort_by(f64::total_cmp);
                let mid = sorted.len() / 2;
                let median = if sorted.len() % 2 == 1 {
                    sorted[mid]
                } else {
                    0.5 * (sorted[mid - 1] + sorted[mid])
                };
                assert!(
                    (h.median.unwrap() - median).abs() <= 1e-12 * median.abs().max(1.0),
                    "{what}: median"
                );
            }
        }
    }
    // All alike: one bin around the value; none: no bins, no median.
    let h = lesson::histogram(&[360.0; 4], None);
    assert_eq!((h.counts.clone(), h.width), (vec![4], 5.0));
    assert!(h.from <= 360.0 && 360.0 < h.from + h.width);
    let none = lesson::histogram(&[], Some(360.0));
    assert_eq!(none.median, None);
    assert_eq!(none.counts.iter().sum::<u64>(), 0);
    let empty = lesson::histogram(&[], None);
    assert!(empty.counts.is_empty() && empty.median.is_none());
    // The count of a number question is its histogram, the answer (once computed) in its range.
    let q = Question {
        prompt: "?".into(),
        kind: QuestionKind::Number,
        choices: vec![],
        unit: Some("K".into()),
        answer: Some(AnswerKey {
            value: Some(400.0),
            ..Default::default()
        }),
    };
    let ans: Vec<Answer> = [345.0, 352.0, 359.0]
        .iter()
        .map(|&v| Answer {
            choice: None,
            value: Some(v),
        })
        .collect();
    let c = lesson::count(&q, &ans, true);
    assert_eq!(c.count, 3);
    assert!(c.tally.is_none());
    let h = c.histogram.unwrap();
    assert!(
        h.from + h.width * h.counts.len() as f64 > 400.0,
        "the answer inside the range"
    );
    assert_eq!(h.counts.iter().sum::<u64>(), 3);
    // Before the reveal the range is the answers' alone: it does not point at the answer.
    let before = lesson::count(&q, &ans, false).histogram.unwrap();
    assert_eq!(before, lesson::histogram(&[345.0, 352.0, 359.0], None));
    assert!(before.from + before.width * before.counts.len() as f64 <= 360.0 + before.width);
}
