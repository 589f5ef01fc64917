//! A lesson and its questions, as the API takes them: an ordered list of steps, each an engine and
//! a view with a title and a note and perhaps a question for the class — checked in full before
//! anything is stored, every problem named at once. And what a class's answers come to: the tally
//! of a choice, the histogram of a number, the answer a question reveals (given, or one of the
//! analysis' figures computed for the step's engine). Storing lessons, sessions and answers is
//! the server's.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::configs::NOTE_MAX_CHARS;
use super::error::{ApiError, Problem};
use super::live::{self, CheckedState};
use crate::analysis::design::{Figure, Figures};
use crate::model::{Load, Params};
use crate::nonlinear::engine::default_stop_m;

/// Longest lesson or step title, in characters.
pub const TITLE_MAX_CHARS: usize = 120;
/// Most steps in a lesson.
pub const STEPS_MAX: usize = 40;
/// Most charts a step shows large (present mode's two).
pub const PRESENT_MAX: usize = 2;
/// Longest name of a chart a step shows.
pub const PRESENT_KEY_MAX_CHARS: usize = 32;
/// Most plots a step keeps a zoom of.
pub const ZOOM_MAX: usize = 16;
/// Longest name of a plot a step keeps a zoom of (`panel.chart`).
pub const ZOOM_KEY_MAX_CHARS: usize = 64;
/// Longest question, in characters.
pub const PROMPT_MAX_CHARS: usize = 300;
/// Fewest and most choices of a multiple-choice question.
pub const CHOICES_MIN: usize = 2;
pub const CHOICES_MAX: usize = 6;
/// Longest choice, in characters.
pub const CHOICE_MAX_CHARS: usize = 120;
/// Longest unit of a number question, in characters.
pub const UNIT_MAX_CHARS: usize = 16;
/// Most bins of a number question's histogram.
pub const HISTOGRAM_BINS_MAX: usize = 12;
/// Answers farther than this many interquartile ranges outside the middle half are counted apart
/// (below, above): one typo of 1e9 does not flatten every bar.
pub const OUTLIER_IQRS: f64 = 3.0;

/// `POST /api/lessons` and `POST /api/lessons/check` (an exported file).
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct LessonRequest {
    /// 1 to 120 characters, not only spaces.
    #[cfg_attr(
        feature = "openapi",
        schema(required = true, nullable = false, min_length = 1, max_length = 120)
    )]
    #[serde(default)]
    pub title: Option<String>,
    /// 1 to 40 steps, in the order they are shown.
    #[cfg_attr(
        feature = "openapi",
        schema(required = true, nullable = false, min_items = 1, max_items = 40)
    )]
    #[serde(default)]
    pub steps: Option<Vec<StepRequest>>,
}

/// One step of a lesson as sent.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct StepRequest {
    /// 1 to 120 characters, not only spaces.
    #[cfg_attr(
        feature = "openapi",
        schema(required = true, nullable = false, min_length = 1, max_length = 120)
    )]
    #[serde(default)]
    pub title: Option<String>,
    /// What the teacher says at this step; at most 2,000 characters.
    #[cfg_attr(feature = "openapi", schema(max_length = 2000))]
    #[serde(default)]
    pub note: Option<String>,
    /// The engine and the page's view at this step: a saved configuration without its name and
    /// note (checked as a live state is).
    #[cfg_attr(
        feature = "openapi",
        schema(required = true, nullable = false, value_type = super::live::LiveState)
    )]
    #[serde(default)]
    pub view: Option<Value>,
    /// The charts shown large when the step is presented (the page's names; it ignores any it
    /// does not have).
    #[cfg_attr(feature = "openapi", schema(max_items = 2))]
    #[serde(default)]
    pub present: Option<Vec<String>>,
    /// The plots zoomed at this step, by the page's name of each (`panel.chart`): the box shown,
    /// `[x_min, x_max, y_min, y_max]` in the plot's own units (the page ignores any it has not).
    #[cfg_attr(feature = "openapi", schema(value_type = Option<BTreeMap<String, [f64; 4]>>))]
    #[serde(default)]
    pub zoom: Option<BTreeMap<String, Vec<f64>>>,
    /// A question for the class, asked at this step.
    #[cfg_attr(feature = "openapi", schema(value_type = Option<QuestionRequest>))]
    #[serde(default)]
    pub question: Option<Value>,
}

/// A lesson checked: what is stored and what `GET /api/lessons/{id}` answers (with the id).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Lesson {
    pub title: String,
    pub steps: Vec<Step>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Step {
    pub title: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// The engine (every parameter filled in) and the view as sent.
    #[cfg_attr(feature = "openapi", schema(value_type = Object))]
    pub view: Value,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub present: Vec<String>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub zoom: BTreeMap<String, [f64; 4]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub question: Option<Question>,
}

/// `POST /api/live/{code}/questions`, and a step's question.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct QuestionRequest {
    /// What is asked: 1 to 300 characters.
    #[cfg_attr(
        feature = "openapi",
        schema(required = true, nullable = false, min_length = 1, max_length = 300)
    )]
    #[serde(default)]
    pub prompt: Option<String>,
    #[cfg_attr(feature = "openapi", schema(required = true, nullable = false))]
    #[serde(default)]
    pub kind: Option<QuestionKind>,
    /// A choice question's 2 to 6 choices (each 1 to 120 characters); none for a number.
    #[cfg_attr(feature = "openapi", schema(min_items = 2, max_items = 6))]
    #[serde(default)]
    pub choices: Option<Vec<String>>,
    /// A number question's unit, as shown beside the box (at most 16 characters).
    #[cfg_attr(feature = "openapi", schema(max_length = 16))]
    #[serde(default)]
    pub unit: Option<String>,
    /// The answer to reveal: `{"choice": i}` (a choice question), `{"value": x}` or
    /// `{"computed": figure}` (a number question: one of the analysis' figures, computed for the
    /// step's engine when the question is asked).
    #[serde(default)]
    pub answer: Option<AnswerKey>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum QuestionKind {
    /// One of the choices.
    Choice,
    /// A number (with its unit).
    Number,
}

/// The answer a question reveals, as sent: exactly one field.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct AnswerKey {
    /// The right choice's index, from 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "openapi", schema(minimum = 0))]
    pub choice: Option<usize>,
    /// The number.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// A figure of the analysis (`GET /api/meta`'s `design_figures`), for the step's engine.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub computed: Option<Figure>,
}

/// A question checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Question {
    pub prompt: String,
    pub kind: QuestionKind,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub choices: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub answer: Option<AnswerKey>,
}

/// `PUT /api/live/{code}/questions/{qid}/answers/{follower_id}`: exactly one field, the question's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Answer {
    /// A choice question's: the index of the choice, from 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "openapi", schema(minimum = 0, maximum = 5))]
    pub choice: Option<usize>,
    /// A number question's: the number, in the question's unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
}

/// A text field: trimmed, 1 to `max` characters (when `required`; empty is `None` otherwise).
fn text(
    field: &str,
    sent: Option<String>,
    max: usize,
    required: bool,
    problems: &mut Vec<Problem>,
) -> Option<String> {
    let chars = sent.as_ref().map(|s| s.chars().count());
    match sent {
        Some(s) if s.trim().is_empty() && !required => None,
        Some(s) if !s.trim().is_empty() && chars <= Some(max) => Some(s),
        Some(s) => {
            let shown = if chars > Some(max) {
                Value::from(format!("({} characters)", s.chars().count()))
            } else {
                Value::String(s)
            };
            let reason = if required {
                format!("must be 1 to {max} characters, not only spaces")
            } else {
                format!("must be at most {max} characters")
            };
            problems.push(Problem::new(field, shown, reason));
            None
        }
        None if required && !problems.iter().any(|p| p.field == field) => {
            problems.push(Problem::new(field, Value::Null, "is required"));
            None
        }
        None => None,
    }
}

/// Every problem found under `prefix` (a part read on its own) named from the whole request.
fn prefixed(prefix: &str, problems: Vec<Problem>) -> impl Iterator<Item = Problem> + '_ {
    problems.into_iter().map(move |mut p| {
        p.field = if p.field == "body" {
            prefix.to_string()
        } else {
            format!("{prefix}.{}", p.field)
        };
        p
    })
}

/// A question (a step's, or one asked live), checked field by field: every problem at once.
pub fn check_question(body: Value) -> Result<Question, ApiError> {
    if !body.is_object() {
        return Err(ApiError::Invalid(vec![Problem::new(
            "body",
            body,
            "must be a JSON object",
        )]));
    }
    let (req, mut problems) = super::decode::read::<QuestionRequest>(body);
    let Some(req) = req else {
        return Err(ApiError::Invalid(problems));
    };
    let prompt = text("prompt", req.prompt, PROMPT_MAX_CHARS, true, &mut problems);
    let unit = text("unit", req.unit, UNIT_MAX_CHARS, false, &mut problems);
    let kind = req.kind;
    if kind.is_none() && !problems.iter().any(|p| p.field == "kind") {
        problems.push(Problem::new("kind", Value::Null, "is required"));
    }
    let mut choices = Vec::new();
    match (kind, req.choices) {
        (Some(QuestionKind::Choice), Some(list)) => {
            if !(CHOICES_MIN..=CHOICES_MAX).contains(&list.len()) {
                problems.push(Problem::new(
                    "choices",
                    Value::from(list.len()),
                    format!("a choice question has {CHOICES_MIN} to {CHOICES_MAX} choices"),
                ));
            }
            for (i, c) in list.into_iter().enumerate() {
                if let Some(c) = text(
                    &format!("choices[{i}]"),
                    Some(c),
                    CHOICE_MAX_CHARS,
                    true,
                    &mut problems,
                ) {
                    choices.push(c);
                }
            }
        }
        (Some(QuestionKind::Choice), None) => problems.push(Problem::new(
            "choices",
            Value::Null,
            "is required for a choice question",
        )),
        (Some(QuestionKind::Number), Some(list)) => problems.push(Problem::new(
            "choices",
            Value::from(list),
            "a number question has no choices",
        )),
        _ => {}
    }
    if kind == Some(QuestionKind::Choice) && unit.is_some() {
        problems.push(Problem::new(
            "unit",
            Value::from(unit.clone()),
            "a choice question has no unit",
        ));
    }
    let answer_read = !problems.iter().any(|p| p.field.starts_with("answer"));
    if let (Some(kind), Some(a), true) = (kind, &req.answer, answer_read) {
        let given = [a.choice.is_some(), a.value.is_some(), a.computed.is_some()];
        let reason = match (kind, given) {
            (_, g) if g.iter().filter(|&&x| x).count() != 1 => {
                Some("must be exactly one of choice, value, computed".to_string())
            }
            (QuestionKind::Choice, [true, _, _]) if a.choice >= Some(choices.len()) => Some(
                format!("is not one of the {} choices (from 0)", choices.len()),
            ),
            (QuestionKind::Choice, [false, _, _]) => {
                Some("a choice question's answer is {\"choice\": its index}".into())
            }
            (QuestionKind::Number, [true, _, _]) => Some(
                "a number question's answer is {\"value\": x} or {\"computed\": figure}".into(),
            ),
            // JSON numbers are finite: a value read is one.
            _ => None,
        };
        if let Some(reason) = reason {
            problems.push(Problem::new(
                "answer",
                serde_json::to_value(a).unwrap_or_default(),
                reason,
            ));
        }
    }
    match (prompt, kind) {
        (Some(prompt), Some(kind)) if problems.is_empty() => Ok(Question {
            prompt,
            kind,
            choices,
            unit,
            answer: req.answer,
        }),
        _ => Err(ApiError::Invalid(problems)),
    }
}

/// A lesson (to save, or an exported file), checked field by field: every problem at once, each
/// step's named `steps[i].…`.
pub fn check(body: Value) -> Result<Lesson, ApiError> {
    let (req, mut problems) = super::decode::read::<LessonRequest>(body);
    let Some(req) = req else {
        return Err(ApiError::Invalid(problems));
    };
    let title = text("title", req.title, TITLE_MAX_CHARS, true, &mut problems);
    let sent = match req.steps {
        Some(s) => s,
        None => {
            if !problems.iter().any(|p| p.field == "steps") {
                problems.push(Problem::new("steps", Value::Null, "is required"));
            }
            Vec::new()
        }
    };
    if !problems.iter().any(|p| p.field == "steps") && !(1..=STEPS_MAX).contains(&sent.len()) {
        problems.push(Problem::new(
            "steps",
            Value::from(sent.len()),
            format!("a lesson has 1 to {STEPS_MAX} steps"),
        ));
    }
    let mut steps = Vec::new();
    for (i, s) in sent.into_iter().enumerate() {
        let at = format!("steps[{i}]");
        let title = text(
            &format!("{at}.title"),
            s.title,
            TITLE_MAX_CHARS,
            true,
            &mut problems,
        );
        let note = text(
            &format!("{at}.note"),
            s.note,
            NOTE_MAX_CHARS,
            false,
            &mut problems,
        );
        let view = match s.view {
            None => {
                problems.push(Problem::new(
                    format!("{at}.view"),
                    Value::Null,
                    "is required",
                ));
                None
            }
            Some(v) if !v.is_object() => {
                problems.push(Problem::new(
                    format!("{at}.view"),
                    v,
                    "must be a JSON object (an engine and a view)",
                ));
                None
            }
            Some(v) => match live::check(v) {
                Ok(c) => Some(c),
                Err(ApiError::Invalid(p)) => {
                    problems.extend(prefixed(&format!("{at}.view"), p));
                    None
                }
                Err(e) => {
                    problems.push(Problem::new(
                        format!("{at}.view"),
                        Value::Null,
                        e.to_string(),
                    ));
                    None
                }
            },
        };
        let present = s.present.unwrap_or_default();
        if present.len() > PRESENT_MAX {
            problems.push(Problem::new(
                format!("{at}.present"),
                Value::from(present.clone()),
                format!("at most {PRESENT_MAX} charts are shown large"),
            ));
        }
        for (j, k) in present.iter().enumerate() {
            let ok = !k.is_empty()
                && k.len() <= PRESENT_KEY_MAX_CHARS
                && k.bytes().all(|b| b.is_ascii_lowercase() || b == b'_');
            if !ok {
                problems.push(Problem::new(
                    format!("{at}.present[{j}]"),
                    Value::from(k.as_str()),
                    format!(
                        "must be a chart's name: 1 to {PRESENT_KEY_MAX_CHARS} lower-case letters or _"
                    ),
                ));
            }
        }
        let mut zoom = BTreeMap::new();
        let sent_zoom = s.zoom.unwrap_or_default();
        if sent_zoom.len() > ZOOM_MAX {
            problems.push(Problem::new(
                format!("{at}.zoom"),
                Value::from(sent_zoom.len()),
                format!("at most {ZOOM_MAX} plots keep a zoom"),
            ));
        }
        for (k, b) in sent_zoom {
            let field = format!("{at}.zoom.{k}");
            let named = !k.is_empty()
                && k.len() <= ZOOM_KEY_MAX_CHARS
                && k.bytes()
                    .all(|c| c.is_ascii_lowercase() || c == b'_' || c == b'.');
            if !named {
                problems.push(Problem::new(
                    field,
                    Value::from(k.as_str()),
                    format!(
                        "must be a plot's name: 1 to {ZOOM_KEY_MAX_CHARS} lower-case letters, _ or ."
                    ),
                ));
            } else if let [x0, x1, y0, y1] = b[..]
                && x0 < x1
                && y0 < y1
            {
                zoom.insert(k, [x0, x1, y0, y1]);
            } else {
                problems.push(Problem::new(
                    field,
                    Value::from(b),
                    "must be [x_min, x_max, y_min, y_max], each min below its max",
                ));
            }
        }
        let question = match s.question {
            None | Some(Value::Null) => None,
            Some(q) => match check_question(q) {
                Ok(q) => Some(q),
                Err(ApiError::Invalid(p)) => {
                    problems.extend(prefixed(&format!("{at}.question"), p));
                    None
                }
                Err(e) => {
                    problems.push(Problem::new(
                        format!("{at}.question"),
                        Value::Null,
                        e.to_string(),
                    ));
                    None
                }
            },
        };
        if let (Some(title), Some(view)) = (title, view) {
            steps.push(Step {
                title,
                note,
                view: serde_json::to_value(view).expect("a checked state serializes"),
                present,
                zoom,
                question,
            });
        }
    }
    match title {
        Some(title) if problems.is_empty() => Ok(Lesson { title, steps }),
        _ => Err(ApiError::Invalid(problems)),
    }
}

/// The machine of a checked live state: its parameters and the view's load.
fn machine_of(state: &CheckedState) -> Result<(Params, Load), String> {
    let params = Params::new(state.params).map_err(|e| e.to_string())?;
    let load = state
        .view
        .as_ref()
        .and_then(|v| v.get("load"))
        .filter(|l| !l.is_null())
        .map(|l| serde_json::from_value::<Load>(l.clone()))
        .transpose()
        .map_err(|e| e.to_string())?
        .unwrap_or_default();
    Ok((params, load))
}

/// The question as asked for the engine of `state`: a computed answer becomes its value (the
/// figure kept beside it, to say where it came from). Refused, naming `answer.computed`, when the
/// engine has no such figure (no onset in T_h's range, a power without a load).
pub fn resolve(mut q: Question, state: &CheckedState) -> Result<Question, ApiError> {
    let Some(AnswerKey {
        computed: Some(figure),
        ..
    }) = q.answer
    else {
        return Ok(q);
    };
    let refuse = |reason: String| {
        ApiError::Invalid(vec![Problem::new(
            "answer.computed",
            Value::from(figure.as_str()),
            reason,
        )])
    };
    let (params, load) = machine_of(state).map_err(refuse)?;
    let y = default_stop_m(&params);
    let value = Figures::of(&params, &load, y, &[figure])
        .map_err(|e| refuse(e.to_string()))?
        .get(figure)
        .filter(|v| v.is_finite())
        .ok_or_else(|| refuse(format!("this engine has no {}", figure.info().label)))?;
    q.answer = Some(AnswerKey {
        choice: None,
        value: Some(value),
        computed: Some(figure),
    });
    Ok(q)
}

/// An answer to `q` checked: exactly the field its kind takes, in range.
pub fn check_answer(q: &Question, body: Value) -> Result<Answer, ApiError> {
    let (a, mut problems) = super::decode::read::<Answer>(body);
    let Some(a) = a.filter(|_| problems.is_empty()) else {
        return Err(ApiError::Invalid(problems));
    };
    match (q.kind, a.choice, a.value) {
        (QuestionKind::Choice, Some(c), None) if c < q.choices.len() => {}
        (QuestionKind::Choice, Some(c), None) => problems.push(Problem::new(
            "choice",
            Value::from(c),
            format!("is not one of the {} choices (from 0)", q.choices.len()),
        )),
        // JSON numbers are finite: a value read is one.
        (QuestionKind::Number, None, Some(_)) => {}
        (QuestionKind::Choice, _, _) => problems.push(Problem::new(
            "choice",
            serde_json::to_value(a).unwrap_or_default(),
            "a choice question is answered {\"choice\": its index}",
        )),
        (QuestionKind::Number, _, _) => problems.push(Problem::new(
            "value",
            serde_json::to_value(a).unwrap_or_default(),
            "a number question is answered {\"value\": a finite number}",
        )),
    }
    ApiError::unless_any(problems).map(|()| a)
}

/// A number question's answers binned.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct AnswerHistogram {
    /// Where the first bin starts; each bin is `width` wide, its lower edge inside it.
    pub from: f64,
    pub width: f64,
    pub counts: Vec<u64>,
    /// Answers far below or above the rest (beyond `OUTLIER_IQRS` interquartile ranges), not binned.
    pub below: u64,
    pub above: u64,
    /// The answers' median, or null when none.
    pub median: Option<f64>,
}

/// How a question's answers stand: the count and, by its kind, the tally or the histogram.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Count {
    pub count: u64,
    /// A choice question's: how many chose each choice, in order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tally: Option<Vec<u64>>,
    /// A number question's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub histogram: Option<AnswerHistogram>,
}

/// A bin width a reader takes in at a glance: 1, 2 or 5 times a power of ten, at least `raw`.
fn nice_width(raw: f64) -> f64 {
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&w| w >= raw * (1.0 - 1e-12))
        // Never reached: 10·p exceeds raw, p being the power of ten at or below it.
        .unwrap_or(raw)
}

/// The `q`-quantile of sorted `v` (linear between neighbours).
fn quantile(v: &[f64], q: f64) -> f64 {
    let at = q * (v.len() - 1) as f64;
    let (i, f) = (at.floor() as usize, at.fract());
    if i + 1 < v.len() {
        v[i] + f * (v[i + 1] - v[i])
    } else {
        v[i]
    }
}

/// The histogram of `values` (finite numbers), with `mark` (the answer, once known) inside its
/// range: at most `HISTOGRAM_BINS_MAX` bins of a readable width.
pub fn histogram(values: &[f64], mark: Option<f64>) -> AnswerHistogram {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let median = (!v.is_empty()).then(|| quantile(&v, 0.5));
    let (mut lo, mut hi) = match (v.first(), v.last()) {
        (Some(&a), Some(&b)) => {
            let (q1, q3) = (quantile(&v, 0.25), quantile(&v, 0.75));
            let reach = OUTLIER_IQRS * (q3 - q1);
            (a.max(q1 - reach), b.min(q3 + reach))
        }
        _ => (f64::INFINITY, f64::NEG_INFINITY),
    };
    if let Some(m) = mark.filter(|m| m.is_finite()) {
        lo = lo.min(m);
        hi = hi.max(m);
    }
    if !lo.is_finite() {
        return AnswerHistogram {
            from: 0.0,
            width: 1.0,
            counts: Vec::new(),
            below: 0,
            above: 0,
            median,
        };
    }
    let bins = ((v.len() as f64).sqrt().ceil() as usize).clamp(1, HISTOGRAM_BINS_MAX);
    let span = hi - lo;
    let width = if span > 0.0 {
        nice_width(span / bins as f64)
    } else {
        nice_width(lo.abs().max(1.0) * 0.01)
    };
    let from = (lo / width).floor() * width;
    // At most `bins` + 2: the width is at least the span over `bins`, and `from` at most a width
    // below `lo`.
    let n = ((hi - from) / width).floor() as usize + 1;
    let mut counts = vec![0u64; n];
    let (mut below, mut above) = (0, 0);
    for &x in &v {
        if x < lo {
            below += 1;
        } else if x > hi {
            above += 1;
        } else {
            let i = ((x - from) / width).floor() as usize;
            counts[i.min(n - 1)] += 1;
        }
    }
    AnswerHistogram {
        from,
        width,
        counts,
        below,
        above,
        median,
    }
}

/// The count of `answers` to `q`: a tally per choice, or the histogram, with the answer inside its
/// range when `with_answer` (once it is revealed: a range stretched to it before would give it away).
pub fn count(q: &Question, answers: &[Answer], with_answer: bool) -> Count {
    let n = answers.len() as u64;
    match q.kind {
        QuestionKind::Choice => {
            let mut tally = vec![0u64; q.choices.len()];
            for c in answers.iter().filter_map(|a| a.choice) {
                if let Some(t) = tally.get_mut(c) {
                    *t += 1;
                }
            }
            Count {
                count: n,
                tally: Some(tally),
                histogram: None,
            }
        }
        QuestionKind::Number => {
            let values: Vec<f64> = answers.iter().filter_map(|a| a.value).collect();
            let mark = q.answer.and_then(|a| a.value).filter(|_| with_answer);
            Count {
                count: n,
                tally: None,
                histogram: Some(histogram(&values, mark)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn fields(e: ApiError) -> Vec<String> {
        match e {
            ApiError::Invalid(p) => p.into_iter().map(|p| p.field).collect(),
            e => panic!("not a field error: {e:?}"),
        }
    }

    #[test]
    fn a_lesson_names_every_problem_of_every_step() {
        let e = check(json!({
            "title": " ",
            "steps": [
                {"title": "ok", "view": {"params": {"t_h": 340}}},
                {"view": {"params": {"t_h": -1}, "view": {"locus": "zz"}}, "present": ["a", "B!", "c"]},
                {"title": "q", "view": {"params": {}}, "question": {"prompt": "", "kind": "choice"}},
            ]
        }))
        .unwrap_err();
        let f = fields(e);
        for want in [
            "title",
            "steps[1].title",
            "steps[1].view.t_h",
            "steps[1].view.view.locus",
            "steps[1].present",
            "steps[1].present[1]",
            "steps[2].question.prompt",
            "steps[2].question.choices",
        ] {
            assert!(f.iter().any(|x| x == want), "{want} in {f:?}");
        }
    }

    #[test]
    fn a_number_question_computed_takes_the_figure_of_the_engine() {
        let q = check_question(json!({"prompt": "At what T_h?", "kind": "number", "unit": "K", "answer": {"computed": "onset_t_h_k"}})).unwrap();
        let s = live::check(json!({"params": {}})).unwrap();
        let r = resolve(q, &s).unwrap();
        let v = r.answer.unwrap().value.unwrap();
        assert!(v > 300.0 && v < 1000.0, "{v}");
        assert_eq!(r.answer.unwrap().computed, Some(Figure::OnsetTHK));
    }

    #[test]
    fn nice_widths() {
        assert_eq!(nice_width(0.7), 1.0);
        assert_eq!(nice_width(1.0), 1.0);
        assert_eq!(nice_width(1.2), 2.0);
        assert_eq!(nice_width(3.0), 5.0);
        assert_eq!(nice_width(6.0), 10.0);
        assert_eq!(nice_width(0.03), 0.05);
    }
}
