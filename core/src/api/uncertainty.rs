//! Design under uncertainty over the API: sensitivities, the Monte Carlo "will it start?" and the
//! harmonic-balance prediction of the limit cycle.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;
#[cfg(feature = "openapi")]
use utoipa::openapi::RefOr;
#[cfg(feature = "openapi")]
use utoipa::openapi::schema::{AdditionalProperties, ObjectBuilder, Schema, Type};

use super::Resolved;
use super::engine::{self, Overrides, PresetRef};
use super::error::{ApiError, Problem};
use super::nonlinear::{LinearOptions, SimulateRequest, resolve_simulate};
use crate::analysis::critical::{CriticalValue, flips};
use crate::analysis::monte_carlo::{
    DEFAULT_SAMPLES, DEFAULT_SEED, LoadTolerances, MonteCarlo, Tolerances, monte_carlo_loaded,
};
use crate::analysis::sensitivity::{Sensitivity, sensitivity_loaded};
use crate::model::{Field, Load, ParamName, ParamValues, PresetId};
use crate::nonlinear::harmonic::{HarmonicBalance, harmonic_balance_with};
use crate::nonlinear::multi_harmonic::{DEFAULT_HARMONICS, MAX_HARMONICS};
use crate::nonlinear::{Engine, SimConfig, SimOptions};
use crate::numeric::Stop;

/// `POST /api/sensitivity`.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct SensitivityRequest {
    #[serde(default)]
    pub preset: Option<PresetId>,
    #[serde(default)]
    pub params: Overrides,
    /// What the piston drives (default none): its fields are differentiated too.
    #[serde(default)]
    pub load: Load,
}

/// Every figure's sensitivity to every parameter.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct SensitivityResponse {
    pub params: ParamValues,
    pub preset: PresetRef,
    #[serde(flatten)]
    pub sensitivity: Sensitivity,
    /// For every parameter, the value nearest its own at which the engine at its T_h starts (or,
    /// running, stalls), within the parameter's shown range; none, with why, where it never does
    /// there (`analysis::critical::flips`).
    pub flips: Vec<CriticalValue>,
}

pub fn resolve_sensitivity(
    req: SensitivityRequest,
    problems: &mut Vec<Problem>,
) -> Option<Resolved<Load>> {
    let (preset, params) = engine::resolve(req.preset, &req.params, problems);
    let load = engine::load(req.load, problems);
    Some(Resolved {
        preset,
        params: params?,
        part: load?,
    })
}

pub fn sensitivity_run(r: Resolved<Load>) -> Result<SensitivityResponse, ApiError> {
    Ok(SensitivityResponse {
        params: r.params.values(),
        preset: r.preset.into(),
        sensitivity: sensitivity_loaded(&r.params, &r.part)?,
        flips: flips(&r.params, &r.part)?,
    })
}

/// Relative standard deviations by parameter name, or by a field of the load as
/// `load.<field>`: 0.05 is five per cent.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ToleranceMap(pub BTreeMap<Field, f64>);

impl ToleranceMap {
    /// The parameters' tolerances and the load's fields'.
    pub fn split(&self) -> (Tolerances, LoadTolerances) {
        let mut params = Tolerances::new();
        let mut load = LoadTolerances::new();
        for (f, s) in &self.0 {
            match f {
                Field::Param(n) => {
                    params.insert(*n, *s);
                }
                Field::Load(n) => {
                    load.insert(n, *s);
                }
            }
        }
        (params, load)
    }
}

#[cfg(feature = "openapi")]
impl utoipa::PartialSchema for ToleranceMap {
    fn schema() -> RefOr<Schema> {
        let mut o = ObjectBuilder::new()
            .schema_type(Type::Object)
            .description(Some(
                "Relative standard deviations (0.05: five per cent) by parameter name or load field \
                 (`load.<field>`, a field of the request's load), each at least 0 and below 1, at \
                 least one above 0; parameters left out are exact.",
            ))
            .additional_properties(Some(AdditionalProperties::<Schema>::FreeForm(false)));
        for name in ParamName::ALL {
            let prop = ObjectBuilder::new()
                .schema_type(Type::Number)
                .description(Some(format!(
                    "Relative standard deviation of {}",
                    name.label()
                )))
                .minimum(Some(0.0))
                .exclusive_maximum(Some(1.0));
            o = o.property(name.as_str(), prop);
        }
        for name in crate::model::load::KEYS.iter().skip(1) {
            let prop = ObjectBuilder::new()
                .schema_type(Type::Number)
                .description(Some(format!(
                    "Relative standard deviation of the load's {name}"
                )))
                .minimum(Some(0.0))
                .exclusive_maximum(Some(1.0));
            o = o.property(format!("load.{name}"), prop);
        }
        o.into()
    }
}

#[cfg(feature = "openapi")]
impl ToSchema for ToleranceMap {}

/// `POST /api/monte-carlo`.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct MonteCarloRequest {
    #[serde(default)]
    pub preset: Option<PresetId>,
    /// The nominal engine.
    #[serde(default)]
    pub params: Overrides,
    /// What the piston drives (default none); its fields may have tolerances too.
    #[serde(default)]
    pub load: Load,
    /// Normal, truncated at ±4 standard deviations and at each parameter's valid range.
    pub tolerances: ToleranceMap,
    /// Engines drawn (default 2000, at most 20000).
    #[cfg_attr(feature = "openapi", schema(minimum = 1, maximum = 20000))]
    pub samples: Option<usize>,
    /// The generator's seed (default 1): the same seed gives the same answer on every host.
    #[cfg_attr(
        feature = "openapi",
        schema(minimum = 0, maximum = 9223372036854775807_u64)
    )]
    pub seed: Option<u64>,
}

/// A Monte Carlo run over the engine's tolerances.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct MonteCarloResponse {
    pub params: ParamValues,
    pub preset: PresetRef,
    #[serde(flatten)]
    pub monte_carlo: MonteCarlo,
}

/// What a Monte Carlo request resolves to: tolerances, samples, seed.
pub struct MonteCarloRun {
    pub load: Load,
    pub tolerances: Tolerances,
    pub load_tolerances: LoadTolerances,
    pub samples: usize,
    pub seed: u64,
}

pub fn resolve_monte_carlo(
    req: MonteCarloRequest,
    problems: &mut Vec<Problem>,
) -> Option<Resolved<MonteCarloRun>> {
    let (preset, params) = engine::resolve(req.preset, &req.params, problems);
    let samples = req.samples.unwrap_or(DEFAULT_SAMPLES);
    let (tolerances, load_tolerances) = req.tolerances.split();
    problems.extend(
        crate::analysis::monte_carlo::check(&tolerances, samples)
            .into_iter()
            .chain(crate::analysis::monte_carlo::check_load(
                &req.load,
                &load_tolerances,
            ))
            .chain(req.load.problems())
            .map(Problem::from),
    );
    engine::seed("seed", req.seed, problems);
    if !req.tolerances.0.values().any(|s| *s > 0.0) {
        problems.push(Problem::new(
            "tolerances",
            serde_json::to_value(&req.tolerances).unwrap_or_default(),
            format!(
                "give at least one parameter a tolerance above 0 (known: {})",
                ParamName::ALL.map(|n| n.as_str()).join(", ")
            ),
        ));
    }
    Some(Resolved {
        preset,
        params: params?,
        part: MonteCarloRun {
            load: req.load,
            tolerances,
            load_tolerances,
            samples,
            seed: req.seed.unwrap_or(DEFAULT_SEED),
        },
    })
}

pub fn monte_carlo_run(
    r: Resolved<MonteCarloRun>,
    stop: &Stop,
) -> Result<MonteCarloResponse, ApiError> {
    let m = &r.part;
    Ok(MonteCarloResponse {
        params: r.params.values(),
        preset: r.preset.into(),
        monte_carlo: monte_carlo_loaded(
            &r.params,
            (&m.load, &m.load_tolerances),
            &m.tolerances,
            m.samples,
            m.seed,
            stop,
            std::thread::available_parallelism().map_or(1, |n| n.get()),
        )?,
    })
}

/// The limit cycle predicted by harmonic balance, for the engine and options of `/api/simulate`.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct HarmonicBalanceResponse {
    pub params: ParamValues,
    pub preset: PresetRef,
    /// The simulation's options with their defaults filled in (stops, load, dead volumes: the
    /// engine predicted).
    pub config: SimConfig,
    #[serde(flatten)]
    pub harmonic_balance: HarmonicBalance,
}

/// `POST /api/harmonic-balance`: the body of `/api/simulate` (its `linear` part and the run's
/// duration and samples do not matter here) and how many harmonics to balance.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct HarmonicBalanceRequest {
    #[serde(default)]
    pub preset: Option<PresetId>,
    #[serde(default)]
    pub params: Overrides,
    #[serde(default)]
    pub load: Load,
    #[serde(default)]
    pub sim: SimOptions,
    #[serde(default)]
    pub linear: LinearOptions,
    /// Harmonics balanced besides the mean (default 32, at most 64): 1 is the first-harmonic
    /// describing functions alone; more carry the short, sharp contact with the stops, which one
    /// harmonic sees as too stiff (b10b: the frequency 7–20 % high with 1, within 0.03 % of the
    /// simulation with 32).
    #[cfg_attr(feature = "openapi", schema(minimum = 1, maximum = 64))]
    pub harmonics: Option<usize>,
}

pub fn resolve_harmonic_balance(
    req: HarmonicBalanceRequest,
    problems: &mut Vec<Problem>,
) -> Option<Resolved<(SimConfig, usize)>> {
    let harmonics = req.harmonics.unwrap_or(DEFAULT_HARMONICS);
    if !(1..=MAX_HARMONICS).contains(&harmonics) {
        problems.push(Problem::new(
            "harmonics",
            serde_json::Value::from(harmonics),
            format!("must be a whole number from 1 to {MAX_HARMONICS}"),
        ));
    }
    let simulate = SimulateRequest {
        preset: req.preset,
        params: req.params,
        load: req.load,
        sim: req.sim,
        linear: req.linear,
    };
    let r = resolve_simulate(simulate, problems)?;
    Some(Resolved {
        preset: r.preset,
        params: r.params,
        part: (r.part.0, harmonics),
    })
}

/// The prediction with the harmonics asked for.
pub fn harmonic_balance_run(
    r: Resolved<(SimConfig, usize)>,
    stop: &Stop,
) -> Result<HarmonicBalanceResponse, ApiError> {
    let (config, harmonics) = r.part;
    let e = Engine::new(&r.params, config.clone());
    Ok(HarmonicBalanceResponse {
        params: r.params.values(),
        preset: r.preset.into(),
        config,
        harmonic_balance: harmonic_balance_with(&e, harmonics, stop)?,
    })
}
