//! Beyond the linear paper over the API: the nonlinear simulation, the load sweep and the fit.

use serde::{Deserialize, Serialize};
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::Resolved;
use super::engine::{self, Overrides, PresetRef};
use super::error::{ApiError, Problem};
use crate::analysis::fit::{Fit, Targets, Uncertainties, fit_loaded};
use crate::model::{Load, ParamName, ParamValues, Params, Preset, PresetId};
use crate::nonlinear::power::load_sweep_until;
use crate::nonlinear::{
    Engine, LinearLoad, LoadSweep, SimConfig, SimOptions, Simulation, linear_load, simulate,
};
use crate::numeric::Stop;

/// What the linear model's power figures are given for.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct LinearOptions {
    /// Piston amplitude for the linear power, m (default: the simulated last cycle's, or the
    /// piston's stop when there is no cycle).
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
    pub y_amplitude_m: Option<f64>,
}

/// `POST /api/simulate`.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct SimulateRequest {
    #[serde(default)]
    pub preset: Option<PresetId>,
    #[serde(default)]
    pub params: Overrides,
    /// What the piston drives (default none: the bare engine).
    #[serde(default)]
    pub load: Load,
    #[serde(default)]
    pub sim: SimOptions,
    #[serde(default)]
    pub linear: LinearOptions,
}

/// The engine and options of a nonlinear request: the load migrated from an old request's
/// `sim.b_load` and `sim.alternator` (`SimOptions::migrate`, which may fold a damper beside an
/// alternator into b_p), the options resolved against it; every problem named.
pub fn sim_engine(
    params: Option<&Params>,
    preset: &Preset,
    sim: &SimOptions,
    load: &Load,
    problems: &mut Vec<Problem>,
) -> Option<(Params, SimConfig)> {
    let valid = params.is_some();
    let both = engine::check(params, preset, problems, |p| sim.resolve_with(p, load));
    both.filter(|_| valid)
}

/// A simulated start-up with what the linear model says about its load.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct SimulateResponse {
    pub params: ParamValues,
    pub preset: PresetRef,
    pub simulation: Simulation,
    /// At `linear.y_amplitude_m`, or the piston amplitude of the last cycle (or the stop, when
    /// there is none).
    pub linear_load: LinearLoad,
}

pub fn resolve_simulate(
    req: SimulateRequest,
    problems: &mut Vec<Problem>,
) -> Option<Resolved<(SimConfig, Option<f64>)>> {
    let (preset, params) = engine::resolve(req.preset, &req.params, problems);
    let both = sim_engine(params.as_ref(), preset, &req.sim, &req.load, problems);
    let y = req.linear.y_amplitude_m;
    engine::positive("linear.y_amplitude_m", y, "metres", problems);
    let (params, config) = both?;
    Some(Resolved {
        preset,
        params,
        part: (config, y),
    })
}

pub fn simulate_run(
    r: Resolved<(SimConfig, Option<f64>)>,
    stop: &Stop,
) -> Result<SimulateResponse, ApiError> {
    let (config, chosen) = r.part;
    let sim = simulate(&Engine::new(&r.params, config.clone()).until(stop))?;
    let from_run = sim
        .cycle
        .as_ref()
        .map_or(config.y_stop_m, |c| c.y_amplitude_m);
    let linear_load = linear_load(&r.params, &config, chosen.unwrap_or(from_run))?;
    Ok(SimulateResponse {
        params: r.params.values(),
        preset: r.preset.into(),
        simulation: sim,
        linear_load,
    })
}

/// The values of the load's main field a sweep covers (a damper's b_load for the bare engine):
/// every field may be left out (from the field's lower end to 1.2 × the value where the linear
/// model says the engine stalls, or the field's whole range; 25 points, log-spaced when the range
/// starts above 0).
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct SweepRange {
    /// SI, in the swept field's unit.
    #[cfg_attr(feature = "openapi", schema(minimum = 0))]
    pub from: Option<f64>,
    pub to: Option<f64>,
    /// 3 to 100 (default 25).
    #[cfg_attr(feature = "openapi", schema(minimum = 3, maximum = 100))]
    pub points: Option<usize>,
}

/// `POST /api/load-sweep`.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct LoadSweepRequest {
    #[serde(default)]
    pub preset: Option<PresetId>,
    #[serde(default)]
    pub params: Overrides,
    /// The load whose main field is swept (default none: a damper is swept).
    #[serde(default)]
    pub load: Load,
    /// The simulation's options (a controller and T_h steps are left out of the sweep).
    #[serde(default)]
    pub sim: SimOptions,
    #[serde(default)]
    pub sweep: SweepRange,
}

/// Loads of a sweep when none are asked for.
pub const DEFAULT_SWEEP_POINTS: usize = 25;

pub fn resolve_load_sweep(
    req: LoadSweepRequest,
    problems: &mut Vec<Problem>,
) -> Option<Resolved<(SimConfig, SweepRange)>> {
    let (preset, params) = engine::resolve(req.preset, &req.params, problems);
    let (params, config) = sim_engine(params.as_ref(), preset, &req.sim, &req.load, problems)?;
    Some(Resolved {
        preset,
        params,
        part: (config, req.sweep),
    })
}

pub fn load_sweep_run(
    r: Resolved<(SimConfig, SweepRange)>,
    stop: &Stop,
) -> Result<LoadSweep, ApiError> {
    let (config, range) = r.part;
    Ok(load_sweep_until(
        &r.params,
        &config,
        range.from,
        range.to,
        range.points.unwrap_or(DEFAULT_SWEEP_POINTS),
        stop,
    )?)
}

/// The unknowns and targets of a fit.
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct FitFields {
    /// Parameters to fit (1 to 8, each once), starting from their values in `params`.
    #[cfg_attr(feature = "openapi", schema(min_items = 1, max_items = 8))]
    pub unknowns: Vec<ParamName>,
    pub targets: Targets,
    /// One standard deviation per target, in its unit: the answer then says how sure the fit is.
    #[serde(default)]
    pub uncertainties: Option<Uncertainties>,
}

/// `POST /api/fit`.
#[derive(Debug, Clone, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct FitRequest {
    #[serde(default)]
    pub preset: Option<PresetId>,
    /// The starting point: the known parameters and the unknowns' first guesses.
    #[serde(default)]
    pub params: Overrides,
    /// What the piston drives (default none): the targets are the loaded machine's figures.
    #[serde(default)]
    pub load: Load,
    pub fit: FitFields,
}

pub fn resolve_fit(
    req: FitRequest,
    problems: &mut Vec<Problem>,
) -> Option<Resolved<(Load, FitFields)>> {
    let (preset, params) = engine::resolve(req.preset, &req.params, problems);
    let load = engine::load(req.load, problems);
    Some(Resolved {
        preset,
        params: params?,
        part: (load?, req.fit),
    })
}

pub fn fit_run(r: Resolved<(Load, FitFields)>, stop: &Stop) -> Result<Fit, ApiError> {
    let (load, fit) = &r.part;
    Ok(fit_loaded(
        &r.params,
        load,
        &fit.unknowns,
        &fit.targets,
        fit.uncertainties.as_ref(),
        stop,
    )?)
}
