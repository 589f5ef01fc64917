//! Design to requirements over the API: `POST /api/design`.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::Resolved;
use super::engine::{self, Overrides, PresetRef};
use super::error::{ApiError, Problem};
use super::nonlinear::LinearOptions;
use crate::analysis::design::{
    Band, Design, Figure, Objective, Pareto, Problem as DesignProblem, StartHere, Variable,
    shown_bounds, start_here,
};
use crate::analysis::monte_carlo::DEFAULT_SEED;
use crate::model::{Field, Load, ParamValues, Params, PresetId};
use crate::numeric::Stop;

/// Variables a design may have at most.
pub const MAX_VARIABLES: usize = 8;
/// Starts of the search when none are asked, and at most.
pub const DEFAULT_STARTS: usize = 16;
pub const MAX_STARTS: usize = 64;
/// Designs on a Pareto front when none are asked, and the most.
pub const DEFAULT_FRONT_POINTS: usize = 20;
pub const MAX_FRONT_POINTS: usize = 50;

/// A two-objective front: `x` and `y` each `{"minimize" | "maximize": figure}`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct ParetoRequest {
    pub x: Objective,
    pub y: Objective,
    /// Designs along the front, 3 to 50 (default 20).
    #[cfg_attr(feature = "openapi", schema(minimum = 3, maximum = 50))]
    pub points: Option<usize>,
}

/// A variable's bounds (default: its shown range, a load field's range).
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    pub from: Option<f64>,
    pub to: Option<f64>,
}

/// The problem a design solves, without the engine: what a saved view keeps (`view.design`, the
/// page's Design panel as filled in) and a request sends beside the engine.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// One to eight parameters or load fields (`k_d`, `load.load_resistance_ohm`) with bounds.
    #[cfg_attr(
        feature = "openapi",
        schema(value_type = BTreeMap<Field, Bounds>)
    )]
    #[serde(default)]
    pub variables: BTreeMap<Field, Bounds>,
    /// Bands on the loaded machine's figures, each with a min, a max or both.
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<Figure, Band>))]
    #[serde(default)]
    pub requirements: BTreeMap<Figure, Band>,
    /// `{"minimize": figure}` or `{"maximize": figure}`; without it, the design nearest the
    /// current one that meets the requirements.
    #[serde(default)]
    pub objective: Option<Objective>,
    /// A front between two objectives instead of one (not with `objective`).
    #[serde(default)]
    pub pareto: Option<ParetoRequest>,
    /// The seed of the starting points (default 1).
    #[cfg_attr(
        feature = "openapi",
        schema(minimum = 0, maximum = 9223372036854775807_u64)
    )]
    #[serde(default)]
    pub seed: Option<u64>,
    /// Starts of the search, 1 to 64 (default 16): the current design, then seeded points.
    #[cfg_attr(feature = "openapi", schema(minimum = 1, maximum = 64))]
    #[serde(default)]
    pub starts: Option<usize>,
}

/// `POST /api/design`: the engine, its load and stroke, and the problem (`DesignSpec`'s fields,
/// side by side with the engine's).
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct DesignRequest {
    #[serde(default)]
    pub preset: Option<PresetId>,
    #[serde(default)]
    pub params: Overrides,
    /// What the piston drives (default none): its fields may be variables.
    #[serde(default)]
    pub load: Load,
    /// The stroke the load's power is figured at (default: each design's piston stop).
    #[serde(default)]
    pub linear: LinearOptions,
    /// As `DesignSpec.variables` (here at least one).
    #[cfg_attr(
        feature = "openapi",
        schema(value_type = BTreeMap<Field, Bounds>, required = true)
    )]
    #[serde(default)]
    pub variables: BTreeMap<Field, Bounds>,
    /// As `DesignSpec.requirements`.
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<Figure, Band>))]
    #[serde(default)]
    pub requirements: BTreeMap<Figure, Band>,
    /// As `DesignSpec.objective`.
    #[serde(default)]
    pub objective: Option<Objective>,
    /// As `DesignSpec.pareto`.
    #[serde(default)]
    pub pareto: Option<ParetoRequest>,
    /// As `DesignSpec.seed`.
    #[cfg_attr(
        feature = "openapi",
        schema(minimum = 0, maximum = 9223372036854775807_u64)
    )]
    #[serde(default)]
    pub seed: Option<u64>,
    /// As `DesignSpec.starts`.
    #[cfg_attr(feature = "openapi", schema(minimum = 1, maximum = 64))]
    #[serde(default)]
    pub starts: Option<usize>,
}

impl DesignRequest {
    /// The problem, apart from the engine.
    fn spec(&self) -> DesignSpec {
        DesignSpec {
            variables: self.variables.clone(),
            requirements: self.requirements.clone(),
            objective: self.objective,
            pareto: self.pareto,
            seed: self.seed,
            starts: self.starts,
        }
    }
}

/// The answer: the designs, with the engine they started from.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct DesignResponse {
    /// The current design's parameters.
    pub params: ParamValues,
    pub preset: PresetRef,
    #[serde(flatten)]
    pub design: Design,
}

fn number(v: f64) -> Value {
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

/// `{a: x, b: y}`, a missing or non-finite end as null: a band or a pair of bounds as refused.
fn ends(a: &str, x: Option<f64>, b: &str, y: Option<f64>) -> Value {
    let at = |v: Option<f64>| v.map_or(Value::Null, number);
    Value::Object(
        [(a.to_string(), at(x)), (b.to_string(), at(y))]
            .into_iter()
            .collect(),
    )
}

fn check_variables(
    spec: &DesignSpec,
    p: &Params,
    load: &Load,
    complete: bool,
    problems: &mut Vec<Problem>,
) -> Option<Vec<Variable>> {
    let n = spec.variables.len();
    if n > MAX_VARIABLES || (complete && n == 0) {
        problems.push(Problem::new(
            "variables",
            Value::from(n),
            format!("give 1 to {MAX_VARIABLES} variables (parameters or load fields), not {n}"),
        ));
        return None;
    }
    let mut out = Vec::new();
    let before = problems.len();
    for (&field, b) in &spec.variables {
        let key = format!("variables.{field}");
        if !field.is_of(load) {
            problems.push(Problem::new(
                key,
                Value::Null,
                format!("the load ({}) has no field {field}", load.kind().kind),
            ));
            continue;
        }
        let (lo, hi) = shown_bounds(p, load, field);
        let (from, to) = (b.from.unwrap_or(lo), b.to.unwrap_or(hi));
        if !(from.is_finite() && to.is_finite() && from < to) {
            problems.push(Problem::new(
                key,
                ends("from", Some(from), "to", Some(to)),
                "from must be below to, both finite",
            ));
            continue;
        }
        let mut ok = true;
        for (end, v) in [("from", from), ("to", to)] {
            if let Err(e) = field.apply(p, load, v) {
                let why = field
                    .reason_in(&e)
                    .map_or_else(|| e.to_string(), |f| f.reason.clone());
                problems.push(Problem::new(format!("{key}.{end}"), number(v), why));
                ok = false;
            }
        }
        if ok {
            out.push(Variable { field, from, to });
        }
    }
    (problems.len() == before).then_some(out)
}

fn check_requirements(
    spec: &DesignSpec,
    load: &Load,
    problems: &mut Vec<Problem>,
) -> Vec<(Figure, Band)> {
    let bare = load.is_none();
    let mut out = Vec::new();
    for (&f, band) in &spec.requirements {
        let key = format!("requirements.{}", f.as_str());
        let shown = ends("min", band.min, "max", band.max);
        if band.min.is_none() && band.max.is_none() {
            problems.push(Problem::new(key, shown, "give a min, a max or both"));
        } else if band.min.into_iter().chain(band.max).any(|v| !v.is_finite()) {
            problems.push(Problem::new(
                key,
                shown,
                "the bounds must be finite numbers",
            ));
        } else if band.min.zip(band.max).is_some_and(|(lo, hi)| lo > hi) {
            problems.push(Problem::new(key, shown, "min must not be above max"));
        } else if bare && f.needs_load() {
            problems.push(Problem::new(
                key,
                shown,
                "the bare engine drives nothing: give a load to require its power",
            ));
        } else {
            out.push((f, *band));
        }
    }
    out
}

/// The objective, the front and the starts: each problem named.
fn check_aims(spec: &DesignSpec, load: &Load, complete: bool, problems: &mut Vec<Problem>) {
    let aims = spec.objective.map(|o| ("objective", o)).into_iter().chain(
        spec.pareto
            .into_iter()
            .flat_map(|p| [("pareto.x", p.x), ("pareto.y", p.y)]),
    );
    for (key, o) in aims {
        if load.is_none() && o.figure().needs_load() {
            problems.push(Problem::new(
                key,
                Value::from(o.figure().as_str()),
                "the bare engine drives nothing: give a load to optimise its power",
            ));
        }
    }
    if let Some(p) = spec.pareto {
        if spec.objective.is_some() {
            problems.push(Problem::new(
                "pareto",
                Value::Null,
                "give an objective or a Pareto front, not both",
            ));
        }
        if p.x.figure() == p.y.figure() {
            problems.push(Problem::new(
                "pareto.y",
                Value::from(p.y.figure().as_str()),
                "a front needs two different figures",
            ));
        }
        if let Some(n) = p.points
            && !(3..=MAX_FRONT_POINTS).contains(&n)
        {
            problems.push(Problem::new(
                "pareto.points",
                Value::from(n),
                format!("points must be a whole number from 3 to {MAX_FRONT_POINTS}"),
            ));
        }
    }
    if complete && spec.requirements.is_empty() && spec.objective.is_none() && spec.pareto.is_none()
    {
        problems.push(Problem::new(
            "requirements",
            Value::Object(Default::default()),
            "give at least one requirement, an objective or a Pareto front",
        ));
    }
    engine::seed("seed", spec.seed, problems);
    let starts = spec.starts.unwrap_or(DEFAULT_STARTS);
    if !(1..=MAX_STARTS).contains(&starts) {
        problems.push(Problem::new(
            "starts",
            Value::from(starts),
            format!("starts must be a whole number from 1 to {MAX_STARTS}"),
        ));
    }
}

/// A saved view's design problem (`view.design`), checked against the view's engine and load:
/// every value it holds is named where it is wrong, but a problem still being filled in (no
/// variable, no requirement yet) is not wrong.
pub(crate) fn check_view(
    raw: &Value,
    p: Option<&Params>,
    load: &Load,
    problems: &mut Vec<Problem>,
) {
    let spec = match super::decode::read_plain::<DesignSpec>(raw) {
        Ok(spec) => spec,
        Err(why) => return problems.push(Problem::new("view.design", raw.clone(), why)),
    };
    let spec = &spec;
    let before = problems.len();
    check_requirements(spec, load, problems);
    check_aims(spec, load, false, problems);
    if let Some(p) = p {
        check_variables(spec, p, load, false, problems);
    }
    for f in &mut problems[before..] {
        f.field = format!("view.design.{}", f.field);
    }
}

pub fn resolve_design(
    req: DesignRequest,
    problems: &mut Vec<Problem>,
) -> Option<Resolved<DesignProblem>> {
    let spec = req.spec();
    let (preset, params) = engine::resolve(req.preset, &req.params, problems);
    let load = engine::load(req.load, problems);
    let requirements = check_requirements(&spec, &req.load, problems);
    check_aims(&spec, &req.load, true, problems);
    engine::positive(
        "linear.y_amplitude_m",
        req.linear.y_amplitude_m,
        "metres",
        problems,
    );
    let params = params?;
    load?;
    let variables = check_variables(&spec, &params, &req.load, true, problems)?;
    Some(Resolved {
        preset,
        params,
        part: DesignProblem {
            base: params,
            load: req.load,
            y_amplitude_m: req.linear.y_amplitude_m,
            variables,
            requirements,
            objective: spec.objective,
            pareto: spec.pareto.map(|p| Pareto { x: p.x, y: p.y }),
            front_points: spec
                .pareto
                .and_then(|p| p.points)
                .unwrap_or(DEFAULT_FRONT_POINTS),
            seed: spec.seed.unwrap_or(DEFAULT_SEED),
            starts: spec.starts.unwrap_or(DEFAULT_STARTS),
        },
    })
}

pub fn design_run(r: Resolved<DesignProblem>, stop: &Stop) -> Result<DesignResponse, ApiError> {
    let design = crate::analysis::design::design(&r.part, stop)?;
    if stop.requested() {
        return Err(ApiError::Stopped);
    }
    Ok(DesignResponse {
        params: r.params.values(),
        preset: r.preset.into(),
        design,
    })
}

/// `POST /api/start-here`: the smallest changes that start the engine where it is (or stall it).
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct StartHereRequest {
    #[serde(default)]
    pub preset: Option<PresetId>,
    #[serde(default)]
    pub params: Overrides,
    #[serde(default)]
    pub load: Load,
    /// The growth rate a change must reach, 1/s (default 0.5): a stalled engine is started to
    /// +margin, a running one stalled to −margin.
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
    #[serde(default)]
    pub margin_per_s: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct StartHereResponse {
    pub params: ParamValues,
    pub preset: PresetRef,
    #[serde(flatten)]
    pub start_here: StartHere,
}

pub fn resolve_start_here(
    req: StartHereRequest,
    problems: &mut Vec<Problem>,
) -> Option<Resolved<(Load, f64)>> {
    let (preset, params) = engine::resolve(req.preset, &req.params, problems);
    let load = engine::load(req.load, problems);
    let margin = req
        .margin_per_s
        .unwrap_or(crate::numeric::tolerance::START_HERE_MARGIN_PER_S);
    if !(margin.is_finite() && margin > 0.0) {
        problems.push(Problem::new(
            "margin_per_s",
            number(margin),
            "the margin must be a positive growth rate, 1/s",
        ));
        return None;
    }
    Some(Resolved {
        preset,
        params: params?,
        part: (load?, margin),
    })
}

pub fn start_here_run(
    r: Resolved<(Load, f64)>,
    stop: &Stop,
) -> Result<StartHereResponse, ApiError> {
    let (load, margin) = r.part;
    let start_here = start_here(&r.params, &load, margin, stop)?;
    if stop.requested() {
        return Err(ApiError::Stopped);
    }
    Ok(StartHereResponse {
        params: r.params.values(),
        preset: r.preset.into(),
        start_here,
    })
}
