//! A live session's state: what the teacher's page publishes and every follower's page applies —
//! the preset, the parameters and the view. It is checked as a saved configuration is (the same
//! engine and view rules, every problem named at once), without a name or a note. The sessions
//! themselves (codes, tokens, fan-out) are the server's.

use serde::{Deserialize, Serialize};
use serde_json::Value;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::configs::{View, design_of, engine_and_view};
use super::engine::Overrides;
use super::error::{ApiError, Problem};
use crate::model::{ParamValues, PresetId};

/// Largest state body a teacher may publish, bytes: a full view with a pinned engine is about 2 KiB.
pub const STATE_MAX_BYTES: usize = 16 * 1024;

/// `PUT /api/live/{code}` (and, optionally, `POST /api/live`): the state to show every follower.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct LiveState {
    /// Preset the parameters start from (default b10b).
    #[serde(default)]
    pub preset: Option<PresetId>,
    /// Parameters in SI units, validated as an analysis validates them; each left out is the
    /// preset's.
    #[serde(default)]
    pub params: Option<Overrides>,
    #[serde(default)]
    pub view: Option<View>,
    /// The lesson being presented and its step (the server checks that the lesson has it).
    #[serde(default)]
    pub lesson: Option<LessonAt>,
}

/// A lesson's step, as a live state names it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct LessonAt {
    /// The id `POST /api/lessons` gave it.
    pub id: String,
    /// From 0.
    #[cfg_attr(feature = "openapi", schema(minimum = 0, maximum = 39))]
    pub step: usize,
}

/// A live state checked and normalized (every parameter filled in from the preset): what the
/// followers receive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct CheckedState {
    pub preset: PresetId,
    pub params: ParamValues,
    /// The view as sent.
    #[cfg_attr(feature = "openapi", schema(value_type = Option<Object>))]
    pub view: Option<Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lesson: Option<LessonAt>,
}

/// A state body checked field by field: every problem at once.
pub fn check(body: Value) -> Result<CheckedState, ApiError> {
    let view_sent = body.get("view").filter(|v| !v.is_null()).cloned();
    let (req, mut problems) = super::decode::read::<LiveState>(body);
    let Some(req) = req else {
        return Err(ApiError::Invalid(problems));
    };
    if let Some(at) = &req.lesson
        && at.step >= super::lesson::STEPS_MAX
    {
        problems.push(Problem::new(
            "lesson.step",
            Value::from(at.step),
            format!(
                "a lesson has at most {} steps (from 0)",
                super::lesson::STEPS_MAX
            ),
        ));
    }
    let overrides = Some(req.params.unwrap_or_default());
    let (preset, params) = engine_and_view(
        req.preset,
        overrides,
        req.view.as_ref(),
        design_of(view_sent.as_ref()),
        &mut problems,
    );
    match params {
        Some(params) if problems.is_empty() => Ok(CheckedState {
            preset,
            params,
            view: view_sent,
            lesson: req.lesson,
        }),
        _ => Err(ApiError::Invalid(problems)),
    }
}

/// The state a session starts with when its teacher sends none: the default preset as it is.
pub fn initial() -> CheckedState {
    CheckedState {
        preset: PresetId::default(),
        params: PresetId::default().preset().params.values(),
        view: None,
        lesson: None,
    }
}

/// Problems with a state body's size, before it is read.
pub fn too_large(bytes: usize) -> Option<Problem> {
    (bytes > STATE_MAX_BYTES).then(|| {
        Problem::new(
            "body",
            Value::from(bytes),
            format!("a live state must be at most {STATE_MAX_BYTES} bytes"),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_state_is_checked_like_a_saved_configuration_without_a_name() {
        let ok = check(json!({"preset": "b10b", "params": {"t_h": 340}, "view": {"locus": "b_p"}}))
            .unwrap();
        assert_eq!(ok.params.get(crate::model::ParamName::TH), 340.0);
        assert_eq!(ok.view, Some(json!({"locus": "b_p"})));
        let Err(ApiError::Invalid(p)) =
            check(json!({"params": {"t_h": -1, "m_d": "x"}, "view": {"map_x": "zz"}, "name": "a"}))
        else {
            panic!("refused")
        };
        let fields: Vec<&str> = p.iter().map(|p| p.field.as_str()).collect();
        for f in ["t_h", "m_d", "view.map_x", "name"] {
            assert!(fields.contains(&f), "{f} in {fields:?}");
        }
        let Err(ApiError::Invalid(p)) = check(json!({"params": []})) else {
            panic!("refused")
        };
        assert_eq!(p[0].field, "params");
    }

    #[test]
    fn the_initial_state_is_the_default_preset() {
        let s = initial();
        assert_eq!(s.preset, PresetId::default());
        assert_eq!(s, check(json!({"params": {}})).unwrap());
        assert_eq!(s, check(json!({})).unwrap());
    }

    #[test]
    fn a_body_over_the_bound_is_named() {
        assert!(too_large(STATE_MAX_BYTES).is_none());
        let p = too_large(STATE_MAX_BYTES + 1).unwrap();
        assert_eq!(p.field, "body");
    }
}
