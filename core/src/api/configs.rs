//! A saved configuration as the API takes it: the engine, a name and note, and the page's view —
//! checked in full before anything is stored, every problem named at once.

use serde::{Deserialize, Serialize};
use serde_json::Value;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::engine::{self, Overrides};
use super::error::{ApiError, Problem};
use super::nonlinear::sim_engine;
use super::uncertainty::ToleranceMap;
use crate::analysis::fit::{Targets, Uncertainties};
use crate::analysis::monte_carlo;
use crate::model::{Field, Load, ParamName, ParamValues, PresetId};
use crate::nonlinear::SimOptions;

/// Longest name, in characters.
pub const NAME_MAX_CHARS: usize = 120;
/// Longest note, in characters.
pub const NOTE_MAX_CHARS: usize = 2000;
/// A text that must hold more than spaces (a name, a title, a prompt), as a JSON Schema pattern:
/// one character that is not white space as `str::trim` sees it (ECMA's `\s` and U+0085).
pub const NOT_ONLY_SPACES: &str = r"[^\s\u0085]";

/// `POST /api/configs` and `POST /api/configs/check` (an exported file).
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct SaveRequest {
    /// 1 to 120 characters, not only spaces.
    #[cfg_attr(
        feature = "openapi",
        schema(required = true, nullable = false, min_length = 1, max_length = 120)
    )]
    #[serde(default)]
    pub name: Option<String>,
    /// At most 2,000 characters.
    #[cfg_attr(feature = "openapi", schema(max_length = 2000))]
    #[serde(default)]
    pub note: Option<String>,
    /// Preset the parameters start from (default b10b).
    #[serde(default)]
    pub preset: Option<PresetId>,
    /// Parameters in SI units, validated as an analysis validates them.
    #[cfg_attr(feature = "openapi", schema(required = true, nullable = false))]
    #[serde(default)]
    pub params: Option<Overrides>,
    #[serde(default)]
    pub view: Option<View>,
}

/// The page's view: which plots show what. Every field may be left out.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct View {
    /// The parameter (or field of the view's load, `load.<field>`) the root locus sweeps.
    pub locus: Option<Field>,
    pub nyquist: Option<NyquistView>,
    /// The design map's axes (parameters or fields of the view's load).
    pub map_x: Option<Field>,
    pub map_y: Option<Field>,
    pub map_color: Option<MapColor>,
    /// The piston stroke the linear power figure is given for, m.
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
    pub lin_y_m: Option<f64>,
    /// What the piston drives, in every view of the page (absent: none; a view saved before the
    /// load was shared keeps it in `sim.b_load` / `sim.alternator`, read as `SimOptions::migrate`
    /// reads them).
    pub load: Option<Load>,
    /// The time domain's simulation options.
    pub sim: Option<SimOptions>,
    /// The fit form as filled in.
    pub fit: Option<FitView>,
    /// Every frequency on the page in Hz or in rad/s.
    pub freq_unit: Option<FreqUnit>,
    /// A configuration pinned as "A" that the current one ("B") is compared with.
    pub compare: Option<CompareWith>,
    /// The figure whose sensitivities the tornado chart ranks.
    pub sensitivity: Option<SensitivityFigure>,
    /// The Monte Carlo form: tolerances and sample count.
    pub monte_carlo: Option<MonteCarloView>,
    /// The Design panel's problem as filled in (a `DesignSpec`: its variables against the view's
    /// load). Passed over here and read on its own (`engine_and_view`'s `design`): read as part
    /// of the view, its reader would be compiled into the view's, path tracking and all, and take
    /// the nonlinear module past 300 kB.
    #[cfg_attr(feature = "openapi", schema(value_type = Option<super::design::DesignSpec>))]
    pub design: Option<serde::de::IgnoredAny>,
}

/// The figure a tornado chart ranks the parameters by: its elasticity (the relative change per
/// relative change of a parameter), or for the growth rate, which passes through zero, its change
/// per relative change of a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum SensitivityFigure {
    OnsetTHK,
    FrequencyHz,
    CriticalBP,
    Growth,
}

/// The Monte Carlo form as the page keeps it.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct MonteCarloView {
    #[serde(default)]
    pub tolerances: ToleranceMap,
    #[cfg_attr(feature = "openapi", schema(minimum = 1, maximum = 20000))]
    pub samples: Option<usize>,
}

/// The unit every frequency on the page is shown in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum FreqUnit {
    Hz,
    RadS,
}

/// The engine pinned for a comparison: its preset and parameter overrides.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct CompareWith {
    #[serde(default)]
    pub preset: Option<PresetId>,
    #[serde(default)]
    pub params: Overrides,
    /// What A's piston drives (absent: none, as a view saved before A kept its load).
    #[serde(default)]
    pub load: Option<Load>,
}

/// How the Nyquist plot is framed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum NyquistView {
    /// Around −1, where the encirclements are read.
    Near,
    /// The whole curve.
    Full,
}

/// What colours the design map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum MapColor {
    /// The dominant pole's real part, 1/s: orange where it runs, blue where it stalls.
    Growth,
    /// The dominant pole pair's frequency, Hz.
    Frequency,
}

/// The fit form as the page keeps it: the unknowns ticked and the targets typed (either may be
/// empty while the user is still filling it in).
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct FitView {
    #[serde(default)]
    pub unknowns: Vec<ParamName>,
    #[serde(default)]
    pub targets: Targets,
    /// One standard deviation of each target typed, for the fit's intervals.
    #[serde(default)]
    pub uncertainties: Option<Uncertainties>,
}

/// A configuration checked and normalized (every parameter filled in from the preset).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct CheckedConfig {
    pub name: String,
    pub note: Option<String>,
    pub preset: PresetId,
    pub params: ParamValues,
    /// The view as sent.
    #[cfg_attr(feature = "openapi", schema(value_type = Option<Object>))]
    pub view: Option<Value>,
}

/// The body of a save (or an exported file), checked field by field: every problem at once.
pub fn check(body: Value) -> Result<CheckedConfig, ApiError> {
    let view_sent = body.get("view").filter(|v| !v.is_null()).cloned();
    let (req, mut problems) = super::decode::read::<SaveRequest>(body);
    let Some(req) = req else {
        return Err(ApiError::Invalid(problems));
    };
    let name = match req.name {
        Some(s) if !s.trim().is_empty() && s.chars().count() <= NAME_MAX_CHARS => Some(s),
        Some(s) => {
            problems.push(Problem::new(
                "name",
                Value::String(s),
                format!("must be 1 to {NAME_MAX_CHARS} characters, not only spaces"),
            ));
            None
        }
        None if problems.iter().any(|p| p.field == "name") => None,
        None => {
            problems.push(Problem::new("name", Value::Null, "is required"));
            None
        }
    };
    let note = match req.note {
        Some(s) if s.chars().count() > NOTE_MAX_CHARS => {
            problems.push(Problem::new(
                "note",
                Value::from(format!("({} characters)", s.chars().count())),
                format!("must be at most {NOTE_MAX_CHARS} characters"),
            ));
            None
        }
        Some(s) => (!s.is_empty()).then_some(s),
        None => None,
    };
    let (preset, params) = engine_and_view(
        req.preset,
        req.params,
        req.view.as_ref(),
        design_of(view_sent.as_ref()),
        &mut problems,
    );
    match (name, params) {
        (Some(name), Some(params)) if problems.is_empty() => Ok(CheckedConfig {
            name,
            note,
            preset,
            params,
            view: view_sent,
        }),
        _ => Err(ApiError::Invalid(problems)),
    }
}

/// The design problem of a view as sent (`view.design`), if it has one.
pub(crate) fn design_of(view: Option<&Value>) -> Option<&Value> {
    view.and_then(|v| v.get("design")).filter(|d| !d.is_null())
}

/// The engine and the view of a configuration (saved, exported or published live), checked:
/// `params` is required, every parameter and every view field is checked against the engine, and
/// every problem is added to `problems`. The preset and the full parameters, when the engine is valid.
pub(crate) fn engine_and_view(
    preset: Option<PresetId>,
    overrides: Option<Overrides>,
    view: Option<&View>,
    design: Option<&Value>,
    problems: &mut Vec<Problem>,
) -> (PresetId, Option<ParamValues>) {
    if overrides.is_none() && !problems.iter().any(|p| p.field == "params") {
        problems.push(Problem::new("params", Value::Null, "is required"));
    }
    let overrides = overrides.unwrap_or_default();
    let (preset, params) = engine::resolve(preset, &overrides, problems);
    if let Some(view) = view {
        // The pinned engine is an engine like any other: every problem named, under view.compare.
        if let Some(a) = &view.compare {
            let before = problems.len();
            engine::resolve(a.preset, &a.params, problems);
            for f in &mut problems[before..] {
                f.field = format!("view.compare.params.{}", f.field);
            }
            let before = problems.len();
            problems.extend(
                a.load
                    .unwrap_or_default()
                    .problems()
                    .into_iter()
                    .map(Problem::from),
            );
            for f in &mut problems[before..] {
                f.field = format!("view.compare.{}", f.field);
            }
        }
        engine::positive("view.lin_y_m", view.lin_y_m, "metres", problems);
        if let Some(mc) = &view.monte_carlo {
            let samples = mc.samples.unwrap_or(monte_carlo::DEFAULT_SAMPLES);
            let (tolerances, load_tolerances) = mc.tolerances.split();
            let view_load = view.load.unwrap_or_default();
            for f in monte_carlo::check(&tolerances, samples)
                .into_iter()
                .chain(monte_carlo::check_load(&view_load, &load_tolerances))
            {
                let mut f = Problem::from(f);
                f.field = format!("view.monte_carlo.{}", f.field);
                problems.push(f);
            }
        }
        // The view's simulation options against the engine saved with it (stops scale with it).
        let load = view.load.unwrap_or_default();
        if let Some(spec) = design {
            super::design::check_view(spec, params.as_ref(), &load, problems);
        }
        let before = problems.len();
        for (name, f) in [
            ("locus", view.locus),
            ("map_x", view.map_x),
            ("map_y", view.map_y),
        ] {
            if let Some(f) = f
                && !f.is_of(&load)
            {
                problems.push(Problem::new(
                    name,
                    Value::from(f.to_string()),
                    format!("is not a field of the view's {} load", load.kind().kind),
                ));
            }
        }
        match &view.sim {
            Some(sim) => {
                sim_engine(params.as_ref(), preset, sim, &load, problems);
            }
            None => problems.extend(load.problems().into_iter().map(Problem::from)),
        }
        for f in &mut problems[before..] {
            f.field = format!("view.{}", f.field);
        }
    }
    (preset.id, params.map(|p| p.values()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// The fields and reasons of a refused configuration.
    fn refused(body: Value) -> Vec<(String, String)> {
        match check(body) {
            Err(ApiError::Invalid(p)) => p.into_iter().map(|p| (p.field, p.reason)).collect(),
            other => panic!("not refused: {other:?}"),
        }
    }

    #[test]
    fn a_name_of_the_wrong_type_is_one_problem_and_a_note_may_be_its_longest() {
        let f = refused(json!({"name": 5, "params": {}}));
        assert_eq!(
            f.iter().filter(|(field, _)| field == "name").count(),
            1,
            "{f:?}"
        );
        let longest = "x".repeat(NOTE_MAX_CHARS);
        let ok = check(json!({"name": "n", "params": {}, "note": longest})).unwrap();
        assert_eq!(ok.note.map(|n| n.chars().count()), Some(NOTE_MAX_CHARS));
        let f = refused(json!({"name": "n", "params": {}, "note": "x".repeat(NOTE_MAX_CHARS + 1)}));
        assert_eq!(
            f,
            [(
                "note".to_string(),
                format!("must be at most {NOTE_MAX_CHARS} characters")
            )]
        );
    }

    #[test]
    fn a_view_s_design_is_checked_and_a_null_one_is_none() {
        let f = refused(json!({"name": "n", "params": {}, "view": {"design": 5}}));
        assert!(f.iter().any(|(field, _)| field == "view.design"), "{f:?}");
        let ok = check(json!({"name": "n", "params": {}, "view": {"design": null}}));
        assert!(ok.is_ok(), "{ok:?}");
    }
}
