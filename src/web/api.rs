//! The JSON API's handlers: take the bytes (a body or a query string), hand them to the core,
//! send its answer. The core owns the contract — the request types, their checks, the responses —
//! so a handler here is a route, its OpenAPI description and a call.

use axum::Json;
use axum::body::Bytes;
use axum::extract::{RawQuery, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

use stirling_lab::analysis::design_map::DesignMap;
use stirling_lab::analysis::fit::Fit;
use stirling_lab::api::analysis::{
    AnalysisRequest, AnalysisResponse, DesignMapRequest, LocusResponse,
};
use stirling_lab::api::design::{
    DesignRequest, DesignResponse, StartHereRequest, StartHereResponse,
};
use stirling_lab::api::meta::Meta;
use stirling_lab::api::nonlinear::{
    FitRequest, LoadSweepRequest, SimulateRequest, SimulateResponse,
};
use stirling_lab::api::uncertainty::{
    HarmonicBalanceRequest, HarmonicBalanceResponse, MonteCarloRequest, MonteCarloResponse,
    SensitivityRequest, SensitivityResponse,
};
use stirling_lab::api::{self, ErrorBody, Op, Reply, Stop};
use stirling_lab::model::Preset;
use stirling_lab::nonlinear::LoadSweep;

use super::AppState;
use super::guard::JsonBody;

/// `GET /api/health`
#[derive(Serialize, ToSchema)]
pub struct Health {
    status: &'static str,
    version: &'static str,
}

#[utoipa::path(get, path = "/api/health", tag = "service",
    responses((status = 200, description = "Liveness: the process serves requests (it never asks the store)", body = Health)))]
pub async fn health() -> Json<Health> {
    Json(Health {
        status: "ok",
        version: env!("CARGO_PKG_VERSION"),
    })
}

/// `GET /api/ready`
#[derive(Serialize, ToSchema)]
pub struct Ready {
    status: &'static str,
    /// sqlite or postgres.
    store: &'static str,
}

#[utoipa::path(get, path = "/api/ready", tag = "service",
    responses(
        (status = 200, description = "Readiness: the store takes a write now", body = Ready),
        (status = 503, description = "Not ready: the store cannot answer (down, unreachable, or its disk full); named in the error", body = ErrorBody),
    ))]
pub async fn ready(State(state): State<AppState>) -> Response {
    let store = state.store.kind();
    let check = tokio::time::timeout(crate::store::STORE_WAIT, state.store.ready()).await;
    let reason = match check {
        Ok(Ok(())) => {
            return Json(Ready {
                status: "ready",
                store,
            })
            .into_response();
        }
        Ok(Err(e)) => e.to_string(),
        Err(_) => format!("no answer within {} s", crate::store::STORE_WAIT.as_secs()),
    };
    tracing::warn!(store, %reason, "not ready");
    super::error::unavailable(format!(
        "not ready: the store ({store}) cannot take a write: {reason}"
    ))
}

/// The core's answer as an HTTP response.
fn respond(r: Reply) -> Response {
    let status = StatusCode::from_u16(r.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
    (status, [(header::CONTENT_TYPE, "application/json")], r.body).into_response()
}

/// Runs the core's CPU-bound work for `op` in its lane (`work.rs`), on the blocking pool; a panic
/// there is re-raised here, where the catch-panic layer answers it like any other.
async fn blocking(
    state: &AppState,
    op: Op,
    work: impl FnOnce(&api::Context, &Stop) -> Reply + Send + 'static,
) -> Response {
    // Dropped with this future when the request's time runs out: the work then gives up.
    let stop = StopOnDrop(Stop::armed());
    let Some(turn) = state.work.for_op(op).enter().await else {
        return busy();
    };
    let cx = state.core.clone();
    let flag = stop.0.clone();
    let run = move || {
        let reply = work(&cx, &flag);
        drop(turn);
        reply
    };
    match tokio::task::spawn_blocking(run).await {
        Ok(r) => respond(r),
        Err(e) => std::panic::resume_unwind(e.into_panic()),
    }
}

/// More heavy work waits than the server takes on: try again in a second.
fn busy() -> Response {
    super::error::unavailable("the server is busy with other computations; try again in a moment")
}

/// Requests the stop when dropped.
struct StopOnDrop(Stop);

impl Drop for StopOnDrop {
    fn drop(&mut self) {
        self.0.request();
    }
}

async fn post(state: &AppState, op: Op, body: Bytes) -> Response {
    blocking(state, op, move |cx, stop| api::call(op, &body, cx, stop)).await
}

async fn get(state: &AppState, op: Op, query: Option<String>) -> Response {
    let q = query.unwrap_or_default();
    blocking(state, op, move |cx, stop| api::call_query(op, &q, cx, stop)).await
}

#[utoipa::path(get, path = "/api/meta", tag = "model",
    responses((status = 200, description = "What the page shows of the model: parameters with their symbols, labels and units, the choices of each view, the simulation's fields, the fit's targets, the limits", body = Meta)))]
pub async fn meta(State(state): State<AppState>) -> Response {
    respond(api::call(Op::Meta, b"", &state.core, &Stop::never()))
}

#[utoipa::path(get, path = "/api/presets", tag = "model",
    responses((status = 200, description = "Every preset with its parameters and provenance", body = [Preset])))]
pub async fn presets(State(state): State<AppState>) -> Response {
    respond(api::call(Op::Presets, b"", &state.core, &Stop::never()))
}

#[utoipa::path(get, path = "/api/analysis", tag = "analysis",
    responses(
        (status = 200, description = "The redraw bundle, as POST gives it", body = AnalysisResponse),
        (status = 400, description = "A malformed query string", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named by its query key", body = ErrorBody),
    ))]
pub async fn get_analysis(State(state): State<AppState>, RawQuery(q): RawQuery) -> Response {
    get(&state, Op::Analysis, q).await
}

#[utoipa::path(post, path = "/api/analysis", tag = "analysis",
    request_body = AnalysisRequest,
    responses(
        (status = 200, description = "The redraw bundle: summary, poles, margins, Nyquist, Bode, the locus, the parameters' shown ranges", body = AnalysisResponse),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = ErrorBody),
    ))]
pub async fn post_analysis(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    post(&state, Op::Analysis, body).await
}

#[utoipa::path(get, path = "/api/locus", tag = "analysis",
    responses(
        (status = 200, description = "The root locus with its axis crossings and operating point", body = LocusResponse),
        (status = 422, description = "Unknown or invalid fields, each named by its query key", body = ErrorBody),
    ))]
pub async fn get_locus(State(state): State<AppState>, RawQuery(q): RawQuery) -> Response {
    get(&state, Op::Locus, q).await
}

#[utoipa::path(post, path = "/api/locus", tag = "analysis",
    request_body = AnalysisRequest,
    responses(
        (status = 200, description = "The root locus with its axis crossings and operating point", body = LocusResponse),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = ErrorBody),
    ))]
pub async fn post_locus(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    post(&state, Op::Locus, body).await
}

#[utoipa::path(get, path = "/api/design-map", tag = "analysis",
    responses(
        (status = 200, description = "Growth rate and frequency of the dominant pole over the grid", body = DesignMap),
        (status = 422, description = "Unknown or invalid fields, each named by its query key", body = ErrorBody),
    ))]
pub async fn get_design_map(State(state): State<AppState>, RawQuery(q): RawQuery) -> Response {
    get(&state, Op::DesignMap, q).await
}

#[utoipa::path(post, path = "/api/design-map", tag = "analysis",
    request_body = DesignMapRequest,
    responses(
        (status = 200, description = "Growth rate and frequency of the dominant pole over the grid", body = DesignMap),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = ErrorBody),
    ))]
pub async fn post_design_map(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    post(&state, Op::DesignMap, body).await
}

#[utoipa::path(post, path = "/api/simulate", tag = "nonlinear",
    request_body = SimulateRequest,
    responses(
        (status = 200, description = "x(t), y(t), P(t), the start-up against the linearization, the last cycle with its PV loop and powers", body = SimulateResponse),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named; or a run the integrator cannot finish", body = ErrorBody),
    ))]
pub async fn post_simulate(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    post(&state, Op::Simulate, body).await
}

#[utoipa::path(post, path = "/api/load-sweep", tag = "nonlinear",
    request_body = LoadSweepRequest,
    responses(
        (status = 200, description = "Limit-cycle power against load damping with the maximum-power point, and the linear model's carriable load", body = LoadSweep),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named; or a run the integrator cannot finish", body = ErrorBody),
    ))]
pub async fn post_load_sweep(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    post(&state, Op::LoadSweep, body).await
}

#[utoipa::path(post, path = "/api/fit", tag = "analysis",
    request_body = FitRequest,
    responses(
        (status = 200, description = "Fitted values, residuals, and whether the targets identify the unknowns", body = Fit),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = ErrorBody),
    ))]
pub async fn post_fit(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    post(&state, Op::Fit, body).await
}

#[utoipa::path(post, path = "/api/sensitivity", tag = "analysis",
    request_body = SensitivityRequest,
    responses(
        (status = 200, description = "Elasticities (∂y/∂p)·(p/y) of the onset T_h, the frequency and the critical b_p to each parameter, and the growth rate's ∂σ/∂ln p, from exact derivatives; null with a reason where a figure is undefined", body = SensitivityResponse),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = ErrorBody),
    ))]
pub async fn post_sensitivity(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    post(&state, Op::Sensitivity, body).await
}

#[utoipa::path(post, path = "/api/monte-carlo", tag = "analysis",
    request_body = MonteCarloRequest,
    responses(
        (status = 200, description = "Will it start? The share of engines drawn within the tolerances that run, with its Wilson 95 % interval, the onset and frequency percentiles, the onset histogram and the dominant poles of the first 1000 samples", body = MonteCarloResponse),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named (a tolerance must be at least 0 and below 1, one at least above 0)", body = ErrorBody),
    ))]
pub async fn post_monte_carlo(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    post(&state, Op::MonteCarlo, body).await
}

#[utoipa::path(post, path = "/api/design", tag = "analysis",
    request_body = DesignRequest,
    responses(
        (status = 200, description = "Design to requirements: the loaded machine's parameters (1 to 8 variables, parameters or load fields, within their bounds) that meet bands on its figures (onset T_h, frequency, growth rate, margins, critical b_p, load power, power density, moving mass), optimising one figure or, without an objective, nearest the current design; COBYLA from seeded starts, every design checked by the full analysis; up to ten distinct candidates, the binding requirements, and where none meets them, which fall short and by how much", body = DesignResponse),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named (a variable the load lacks, bounds out of order or outside the parameter's domain, a band without bounds, a power requirement without a load, starts outside 1 to 64)", body = ErrorBody),
    ))]
pub async fn post_design(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    post(&state, Op::Design, body).await
}

#[utoipa::path(post, path = "/api/start-here", tag = "analysis",
    request_body = StartHereRequest,
    responses(
        (status = 200, description = "Start it here: for a stalled engine the smallest single-field and two-field changes (every parameter but T_h, and the load's fields, each over its shown range; log distance) that start it at its current T_h with growth rate margin_per_s, ranked; for a running one the changes that stall it to −margin_per_s; each checked by the full analysis", body = StartHereResponse),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named (the margin must be positive)", body = ErrorBody),
    ))]
pub async fn post_start_here(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    post(&state, Op::StartHere, body).await
}

#[utoipa::path(post, path = "/api/harmonic-balance", tag = "nonlinear",
    request_body = HarmonicBalanceRequest,
    responses(
        (status = 200, description = "The limit cycle predicted by harmonic balance with `harmonics` harmonics (default 32; 1: the first-harmonic describing functions alone), evaluated by alternating frequency/time from the first-harmonic solution: frequency, strokes (half the peak-to-peak excursions), phase, ∮P dV, load power; the first-harmonic figures alongside, with the describing-function curve −1/N(A) and its intersection with L(jω); converged false with a reason where the engine stalls or no cycle is found", body = HarmonicBalanceResponse),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named (harmonics must be a whole number from 1 to 64)", body = ErrorBody),
    ))]
pub async fn post_harmonic_balance(
    State(state): State<AppState>,
    JsonBody(body): JsonBody,
) -> Response {
    post(&state, Op::HarmonicBalance, body).await
}
