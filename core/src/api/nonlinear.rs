//! Beyond the linear paper over the API: the nonlinear simulation, the load sweep and the fit.

use serde::{Deserialize, Serialize};
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::Resolved;
use super::engine::{self, Overrides, PresetRef};
use super::error::{ApiError, Problem};
use crate::analysis::fit::{Fit, Targets, Uncertainties, fit_with};
use crate::model::{ParamName, ParamValues, PresetId};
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
    #[serde(default)]
    pub sim: SimOptions,
    #[serde(default)]
    pub linear: LinearOptions,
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
    let config = engine::check(params.as_ref(), preset, problems, |p| req.sim.resolve(p));
    let y = req.linear.y_amplitude_m;
    engine::positive("linear.y_amplitude_m", y, "metres", problems);
    Some(Resolved {
        preset,
        params: params?,
        part: (config?, y),
    })
}

pub fn simulate_run(
    r: Resolved<(SimConfig, Option<f64>)>,
    stop: &Stop,
) -> Result<SimulateResponse, ApiError> {
    let (config, chosen) = r.part;
    let sim = simulate(&Engine::new(&r.params, config).until(stop))?;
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

/// The loads of a sweep: every field may be left out (from 0 to 1.2 × the linear model's largest
/// carriable load, 25 points).
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct SweepRange {
    /// N·s/m (default 0).
    #[cfg_attr(feature = "openapi", schema(minimum = 0))]
    pub from: Option<f64>,
    /// N·s/m (default 1.2 × the linear model's largest carriable load).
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
    /// The simulation's options (its b_load is replaced by each load of the sweep).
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
    let config = engine::check(params.as_ref(), preset, problems, |p| req.sim.resolve(p));
    Some(Resolved {
        preset,
        params: params?,
        part: (config?, req.sweep),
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
        range.from.unwrap_or(0.0),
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
    /// Parameters to fit (1 to 8), starting from their values in `params`.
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
    pub fit: FitFields,
}

pub fn resolve_fit(req: FitRequest, problems: &mut Vec<Problem>) -> Option<Resolved<FitFields>> {
    let (preset, params) = engine::resolve(req.preset, &req.params, problems);
    Some(Resolved {
        preset,
        params: params?,
        part: req.fit,
    })
}

pub fn fit_run(r: Resolved<FitFields>, stop: &Stop) -> Result<Fit, ApiError> {
    Ok(fit_with(
        &r.params,
        &r.part.unknowns,
        &r.part.targets,
        r.part.uncertainties.as_ref(),
        stop,
    )?)
}
