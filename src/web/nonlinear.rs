//! JSON handlers beyond the linear paper: the nonlinear simulation, the load sweep and the fit.
//! Each body is `{preset?, params?, <parts>}`; a part is read by serde with the path of a bad field
//! kept, so every error names its field. The work runs off the async threads.

use axum::Json;
use axum::body::Bytes;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use utoipa::ToSchema;

use stirling_lab::analysis::fit::{Fit, Targets, fit};
use stirling_lab::model::{ParamName, ParamValues};
use stirling_lab::nonlinear::{
    Engine, LinearLoad, LoadSweep, SimOptions, Simulation, linear_load, load_sweep, simulate,
};

use super::api::{Body, PresetRef, preset_ref};
use super::error::{ApiError, ApiFieldError};

/// Runs CPU-bound work on the blocking pool; a panic there is re-raised here, where the
/// catch-panic layer answers it like any other.
async fn blocking<T: Send + 'static>(
    f: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    match tokio::task::spawn_blocking(f).await {
        Ok(r) => r,
        Err(e) => std::panic::resume_unwind(e.into_panic()),
    }
}

/// The body of `POST /api/simulate`.
#[derive(ToSchema)]
#[allow(dead_code)] // documents the body for OpenAPI; the handler reads it part by part
pub struct SimulateRequest {
    /// Preset id to start from (default `b10b`).
    preset: Option<String>,
    /// Parameter overrides in SI units.
    params: Option<Map<String, Value>>,
    sim: Option<SimOptions>,
    linear: Option<LinearOptions>,
}

/// What the linear model's power figures are given for.
#[derive(Debug, Clone, Copy, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields, default)]
pub struct LinearOptions {
    /// Piston amplitude for the linear power, m (default: the simulated last cycle's, or the
    /// piston's stop when there is no cycle).
    pub y_amplitude_m: Option<f64>,
}

/// A simulated start-up with what the linear model says about its load.
#[derive(Debug, Serialize, ToSchema)]
pub struct SimulateResponse {
    pub params: ParamValues,
    pub preset: PresetRef,
    pub simulation: Simulation,
    /// At `linear.y_amplitude_m`, or the piston amplitude of the last cycle (or the stop, when
    /// there is none).
    pub linear_load: LinearLoad,
}

#[utoipa::path(post, path = "/api/simulate", tag = "nonlinear",
    request_body = SimulateRequest,
    responses(
        (status = 200, description = "x(t), y(t), P(t), the start-up against the linearization, the last cycle with its PV loop and powers", body = SimulateResponse),
        (status = 400, description = "Malformed JSON", body = super::error::ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named; or a run the integrator cannot finish", body = super::error::ErrorBody),
    ))]
pub async fn post_simulate(body: Bytes) -> Result<Json<SimulateResponse>, ApiError> {
    let mut b = Body::read(&body, &["sim", "linear"])?;
    let opts: Option<SimOptions> = b.part("sim");
    let linear: Option<LinearOptions> = b.part("linear");
    let chosen = linear.and_then(|l| l.y_amplitude_m);
    if let Some(y) = chosen
        && !(y.is_finite() && y > 0.0)
    {
        b.errors.push(ApiFieldError::new(
            "linear.y_amplitude_m",
            Value::from(y),
            "must be a positive number of metres",
        ));
    }
    let config = opts.and_then(|o| b.check(|p| o.resolve(p)));
    let (preset, params) = b.finish()?;
    let config = config.ok_or(ApiError::Invalid(Vec::new()))?;
    blocking(move || {
        let sim = simulate(&Engine::new(&params, config))?;
        let from_run = sim
            .cycle
            .as_ref()
            .map_or(config.y_stop_m, |c| c.y_amplitude_m);
        let amplitude = chosen.unwrap_or(from_run);
        let linear_load = linear_load(&params, &config, amplitude)?;
        Ok(Json(SimulateResponse {
            params: params.values(),
            preset: preset_ref(preset),
            simulation: sim,
            linear_load,
        }))
    })
    .await
}

/// The loads of a sweep: every field may be left out (from 0 to 1.2 × the linear model's largest
/// carriable load, 25 points).
#[derive(Debug, Clone, Copy, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SweepRange {
    pub from: Option<f64>,
    pub to: Option<f64>,
    /// 3 to 100.
    pub points: Option<usize>,
}

/// The body of `POST /api/load-sweep`.
#[derive(ToSchema)]
#[allow(dead_code)] // documents the body for OpenAPI; the handler reads it part by part
pub struct LoadSweepRequest {
    preset: Option<String>,
    params: Option<Map<String, Value>>,
    /// The simulation's options (its b_load is replaced by each load of the sweep).
    sim: Option<SimOptions>,
    sweep: Option<SweepRange>,
}

#[utoipa::path(post, path = "/api/load-sweep", tag = "nonlinear",
    request_body = LoadSweepRequest,
    responses(
        (status = 200, description = "Limit-cycle power against load damping with the maximum-power point, and the linear model's carriable load", body = LoadSweep),
        (status = 400, description = "Malformed JSON", body = super::error::ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named; or a run the integrator cannot finish", body = super::error::ErrorBody),
    ))]
pub async fn post_load_sweep(body: Bytes) -> Result<Json<LoadSweep>, ApiError> {
    let mut b = Body::read(&body, &["sim", "sweep"])?;
    let opts: Option<SimOptions> = b.part("sim");
    let range: Option<SweepRange> = b.part("sweep");
    let config = opts.and_then(|o| b.check(|p| o.resolve(p)));
    let (_, params) = b.finish()?;
    let (config, range) = match (config, range) {
        (Some(c), Some(r)) => (c, r),
        _ => return Err(ApiError::Invalid(Vec::new())),
    };
    blocking(move || {
        let from = range.from.unwrap_or(0.0);
        let points = range.points.unwrap_or(25);
        Ok(Json(load_sweep(&params, &config, from, range.to, points)?))
    })
    .await
}

/// The unknowns and targets of a fit.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FitFields {
    /// Parameters to fit (1 to 8), starting from their values in `params`.
    pub unknowns: Vec<ParamName>,
    pub targets: Targets,
}

/// The body of `POST /api/fit`.
#[derive(ToSchema)]
#[allow(dead_code)] // documents the body for OpenAPI; the handler reads it part by part
pub struct FitRequest {
    preset: Option<String>,
    /// The starting point: the known parameters and the unknowns' first guesses.
    params: Option<Map<String, Value>>,
    fit: FitFields,
}

#[utoipa::path(post, path = "/api/fit", tag = "analysis",
    request_body = FitRequest,
    responses(
        (status = 200, description = "Fitted values, residuals, and whether the targets identify the unknowns", body = Fit),
        (status = 400, description = "Malformed JSON", body = super::error::ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = super::error::ErrorBody),
    ))]
pub async fn post_fit(body: Bytes) -> Result<Json<Fit>, ApiError> {
    let mut b = Body::read(&body, &["fit"])?;
    if !b.parts.contains_key("fit") {
        b.errors.push(ApiFieldError::new(
            "fit",
            Value::Null,
            "required: {unknowns: [...], targets: {...}}",
        ));
    }
    let fields: Option<FitFields> = b.part("fit");
    let (_, params) = b.finish()?;
    let fields = fields.unwrap_or_default();
    blocking(move || Ok(Json(fit(&params, &fields.unknowns, &fields.targets)?))).await
}
