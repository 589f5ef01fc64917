//! Integrating the nonlinear engine from a small displacement (Dormand–Prince 5(4) with error
//! control, from `ode_solvers`), and reading the run: the start-up growth against the
//! linearization, and the limit cycle with its energies.

use nalgebra::SVector;
use ode_solvers::Dopri5;
use ode_solvers::dop_shared::{IntegrationError, OutputType, System};
use serde::Serialize;
use std::cell::Cell;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::control::{self, ControlReport};
pub use super::engine::reference_w;
use super::engine::{Engine, Linearized, N, SimConfig, State, ix, linearize, scales};
use crate::analysis::AnalysisError;
use crate::impl_finite;
use crate::model::FieldError;
use crate::numeric::C64;
use crate::numeric::finite::Finite;
use crate::numeric::tolerance;

/// A run as the integrator left it: dense samples at a fixed step.
pub struct Trajectory {
    pub t: Vec<f64>,
    pub s: Vec<State>,
    pub steps: Steps,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Steps {
    pub accepted: u64,
    pub rejected: u64,
    pub evaluations: u64,
}
impl_finite!(Steps {});

struct Scaled<'a> {
    e: &'a Engine,
    d: State,
    /// Set when an accepted sample has a closed gas space: the run stops there.
    closed_at: &'a Cell<Option<f64>>,
}

impl System<f64, SVector<f64, N>> for Scaled<'_> {
    fn system(&self, _t: f64, u: &SVector<f64, N>, du: &mut SVector<f64, N>) {
        let s: State = std::array::from_fn(|k| u[k] * self.d[k]);
        let f = self.e.rhs(&s);
        for k in 0..N {
            du[k] = f[k] / self.d[k];
        }
    }

    fn solout(&mut self, t: f64, u: &SVector<f64, N>, _du: &SVector<f64, N>) -> bool {
        if self.e.stop.requested() {
            return true;
        }
        let pt = self
            .e
            .point(u[ix::X] * self.d[ix::X], u[ix::Y] * self.d[ix::Y]);
        if !pt.volumes_open {
            self.closed_at.set(Some(t));
            return true;
        }
        false
    }
}

/// Integrates from `s0` at `t0` for `duration` seconds, sampling every `dx`.
pub fn integrate(
    e: &Engine,
    s0: State,
    t0: f64,
    duration: f64,
    dx: f64,
) -> Result<Trajectory, AnalysisError> {
    let w0 = reference_w(e);
    let d = scales(e, w0);
    if d.iter().any(|v| !v.is_finite() || *v <= 0.0) || s0.iter().any(|v| !v.is_finite()) {
        return Err(AnalysisError::ill("the simulation's scales are not finite"));
    }
    let u0 = SVector::<f64, N>::from_fn(|k, _| s0[k] / d[k]);
    let closed_at = Cell::new(None);
    let system = Scaled {
        e,
        d,
        closed_at: &closed_at,
    };
    // Run half a sample past the end: ode_solvers adds an "endpoint" sample by extrapolating
    // the step before the last when the sample grid lands on the end time, which the stops can
    // make wild. The extra half sample is dropped below.
    let mut stepper = Dopri5::from_param(
        system,
        t0,
        t0 + duration + 0.5 * dx,
        dx,
        u0,
        tolerance::SIM_RTOL,
        tolerance::SIM_ATOL,
        0.9,
        0.04,
        0.2,
        10.0,
        duration,
        0.0,
        tolerance::SIM_MAX_STEPS,
        u32::MAX, // no stiffness test: the stops are stiff by design and the steps follow them
        OutputType::Dense,
    );
    let stats = stepper.integrate().map_err(|err| match err {
        IntegrationError::MaxNumStepReached { x, .. } => AnalysisError::ill(format!(
            "the integrator needed more than {} steps by t = {x:.4} s; soften the stops or shorten the run",
            tolerance::SIM_MAX_STEPS
        )),
        IntegrationError::StepSizeUnderflow { x } => {
            AnalysisError::ill(format!(
                "the integrator's step vanished at t = {x:.6} s: the model is too stiff there (very stiff stops, a very heavy load or a tiny coil inductance)"
            ))
        }
        IntegrationError::StiffnessDetected { x } => {
            AnalysisError::ill(format!("the model became stiff at t = {x:.6} s"))
        }
    })?;
    AnalysisError::unless_stopped(&e.stop)?;
    if let Some(t) = closed_at.get() {
        return Err(AnalysisError::Invalid {
            fields: vec![FieldError::new(
                "sim.stop_stiffness_n_per_m",
                e.c.stop_stiffness_n_per_m,
                format!(
                    "a gas space closed at t = {t:.4} s: the stops do not hold the motion; \
                     stiffen them or move them in (sim.x_stop_m, sim.y_stop_m)"
                ),
            )],
        });
    }
    let (t, u) = stepper.results().get();
    let keep = t.partition_point(|&tk| tk <= t0 + duration + 0.25 * dx);
    let s: Vec<State> = u[..keep]
        .iter()
        .map(|u| std::array::from_fn(|k| u[k] * d[k]))
        .collect();
    let t = &t[..keep];
    if s.iter().flatten().any(|v| !v.is_finite()) {
        return Err(AnalysisError::ill("the simulation left the finite numbers"));
    }
    Ok(Trajectory {
        t: t.to_vec(),
        s,
        steps: Steps {
            accepted: stats.accepted_steps as u64,
            rejected: stats.rejected_steps as u64,
            evaluations: stats.num_eval as u64,
        },
    })
}

/// The start-up as measured from the run, against the linearization.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Startup {
    /// Slope of ln|extremum of x| against time, 1/s.
    pub growth_rate_per_s: f64,
    /// From the spacing of the zero crossings of x, Hz.
    pub frequency_hz: f64,
    pub linear_growth_rate_per_s: f64,
    pub linear_frequency_hz: f64,
    /// |measured − linear| / |linear|.
    pub growth_error_rel: f64,
    pub frequency_error_rel: f64,
    /// The window measured, s: after the faster modes died out, before the displacer reached
    /// `STARTUP_LINEAR_FRACTION` of its stop (or the run ended, or the motion died out).
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<f64>))]
    pub window_s: (f64, f64),
    pub half_cycles: usize,
}
impl_finite!(Startup {
    growth_rate_per_s,
    frequency_hz,
    linear_growth_rate_per_s,
    linear_frequency_hz,
    growth_error_rel,
    frequency_error_rel,
    window_s,
    half_cycles
});

/// Extrema (parabolic interpolation) and zero crossings (linear) of one sampled signal.
fn extrema(t: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for k in 1..v.len().saturating_sub(1) {
        let (a, b, c) = (v[k - 1], v[k], v[k + 1]);
        if (b > a && b >= c) || (b < a && b <= c) {
            let den = a - 2.0 * b + c;
            let off = if den != 0.0 { 0.5 * (a - c) / den } else { 0.0 };
            let h = t[k + 1] - t[k];
            out.push((t[k] + off * h, b - 0.25 * (a - c) * off));
        }
    }
    out
}

fn crossings(t: &[f64], v: &[f64], level: f64) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 1..v.len() {
        let (a, b) = (v[k - 1] - level, v[k] - level);
        if (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0) {
            out.push(t[k - 1] + (t[k] - t[k - 1]) * a / (a - b));
        }
    }
    out
}

/// Least-squares slope of y against x.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// Measures growth and frequency of the displacer in the run's linear regime.
pub fn startup(e: &Engine, run: &Trajectory, lin: &Linearized) -> Option<Startup> {
    let dominant = lin.growth_rate_per_s;
    // The next-slowest mode with another real part sets how long to wait.
    let gap = lin
        .poles
        .iter()
        .map(|p| dominant - p.re)
        .filter(|g| *g > tolerance::MODE_GAP_REL * dominant.abs().max(1.0))
        .fold(f64::INFINITY, f64::min);
    let settle = if gap.is_finite() {
        tolerance::STARTUP_SETTLE_EFOLDS / gap
    } else {
        0.0
    };
    let x: Vec<f64> = run.s.iter().map(|s| s[ix::X]).collect();
    let limit = tolerance::STARTUP_LINEAR_FRACTION * e.c.x_stop_m;
    let floor = tolerance::STALLED_AMPLITUDE_REL * e.c.x0_m.abs();
    let all = extrema(&run.t, &x);
    let end = all
        .iter()
        .find(|(t, v)| *t > settle && (v.abs() > limit || v.abs() < floor))
        .map_or(*run.t.last()?, |(t, _)| *t);
    let in_window = |t: f64| t >= settle && t <= end;
    let ext: Vec<(f64, f64)> = all.into_iter().filter(|(t, _)| in_window(*t)).collect();
    let zc: Vec<f64> = crossings(&run.t, &x, 0.0)
        .into_iter()
        .filter(|t| in_window(*t))
        .collect();
    if ext.len() < 3 || zc.len() < 3 {
        return None;
    }
    let (te, le): (Vec<f64>, Vec<f64>) = ext.iter().map(|(t, v)| (*t, v.abs().ln())).unzip();
    let growth = slope(&te, &le);
    let idx: Vec<f64> = (0..zc.len()).map(|k| k as f64).collect();
    let half_period = slope(&idx, &zc);
    let frequency = 1.0 / (2.0 * half_period);
    let rel = |m: f64, l: f64| (m - l).abs() / l.abs().max(f64::MIN_POSITIVE);
    Some(Startup {
        growth_rate_per_s: growth,
        frequency_hz: frequency,
        linear_growth_rate_per_s: lin.growth_rate_per_s,
        linear_frequency_hz: lin.frequency_hz,
        growth_error_rel: rel(growth, lin.growth_rate_per_s),
        frequency_error_rel: rel(frequency, lin.frequency_hz),
        window_s: (settle, end),
        half_cycles: zc.len() - 1,
    })
}

/// How the run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// It settled on a periodic orbit: cycle to cycle, amplitude and period agree to
    /// `LIMIT_CYCLE_REL`.
    LimitCycle,
    /// Still growing when the run ended: run longer.
    Growing,
    /// The motion shrinks (the engine is stalled).
    Decaying,
    /// The motion died out below `STALLED_AMPLITUDE_REL` of the stop.
    Stopped,
    /// Neither settled nor clearly growing or shrinking.
    Unsettled,
}
impl_finite!(Outcome {});

/// The last full cycle of the piston and what it carries.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Cycle {
    /// The cycle runs between two successive maxima of the piston, s.
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<f64>))]
    pub span_s: (f64, f64),
    pub period_s: f64,
    pub frequency_hz: f64,
    /// Half the peak-to-peak excursion, m.
    pub x_amplitude_m: f64,
    pub y_amplitude_m: f64,
    /// Phase by which the displacer leads the piston (fundamental harmonics), degrees.
    pub phase_lead_deg: f64,
    /// Half the peak-to-peak pressure swing, Pa.
    pub pressure_amplitude_pa: f64,
    /// ∮P dV over the cycle (work done by the gas), J.
    pub indicated_work_j: f64,
    pub indicated_power_w: f64,
    /// Power into the load (its damper, the alternator's load resistance), W.
    pub load_power_w: f64,
    /// Power lost to the dampers b, b_d, b_p, the coil's own resistance and the stops, W.
    pub loss_power_w: f64,
    /// Stored energy (kinetic, springs, coil) at the end minus at the start of the cycle, J.
    pub stored_change_j: f64,
    /// (∮P dV − load − loss − stored change) over the largest of those four: the integrator's
    /// energy error (on a settled cycle the largest is ∮P dV).
    pub energy_balance_rel: f64,
    /// Relative change of amplitude and period from the cycle before.
    pub change_rel: f64,
    /// The PV diagram: total gas volume and pressure over the cycle.
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub pv_volume_m3: Vec<f64>,
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub pv_pressure_pa: Vec<f64>,
}
impl_finite!(Cycle {
    span_s,
    period_s,
    frequency_hz,
    x_amplitude_m,
    y_amplitude_m,
    phase_lead_deg,
    pressure_amplitude_pa,
    indicated_work_j,
    indicated_power_w,
    load_power_w,
    loss_power_w,
    stored_change_j,
    energy_balance_rel,
    change_rel,
    pv_volume_m3,
    pv_pressure_pa
});

/// The state at time `t` inside the run: integrated from the sample before it with the same error
/// control (near a stop the motion has a kink that no interpolation between samples resolves).
/// Falls back to cubic Hermite interpolation if that short run fails.
fn state_at(e: &Engine, run: &Trajectory, t: f64) -> State {
    let k = run
        .t
        .partition_point(|&tk| tk <= t)
        .clamp(1, run.t.len() - 1);
    let (t0, s0) = (run.t[k - 1], run.s[k - 1]);
    let h = t - t0;
    if h <= 0.0 {
        return s0;
    }
    if let Ok(short) = integrate(e, s0, t0, h, h)
        && let Some(end) = short.s.last()
        && (short.t.last().copied().unwrap_or(t0) - t).abs()
            <= tolerance::CYCLE_END_REL * h.max(t.abs() * tolerance::CYCLE_END_STEP_FLOOR_REL)
    {
        return *end;
    }
    let (t1, s1) = (run.t[k], run.s[k]);
    let (f0, f1) = (e.rhs(&s0), e.rhs(&s1));
    let dt = t1 - t0;
    let u = h / dt;
    let (h00, h10, h01, h11) = (
        (1.0 + 2.0 * u) * (1.0 - u).powi(2),
        u * (1.0 - u).powi(2),
        u * u * (3.0 - 2.0 * u),
        u * u * (u - 1.0),
    );
    std::array::from_fn(|i| h00 * s0[i] + h10 * dt * f0[i] + h01 * s1[i] + h11 * dt * f1[i])
}

/// The position `pos` where its velocity `vel` changes sign next to sample `k` of a cycle (the
/// extreme sample `k`): the crossing of the velocity between the samples, by the secant method on
/// states integrated from the sample before (each an exact state of the run). The sample itself
/// where the velocity does not change sign beside it (an end of the cycle).
fn turning_point(
    e: &Engine,
    ts: &[f64],
    states: &[State],
    k: usize,
    pos: usize,
    vel: usize,
) -> f64 {
    let side = [k.checked_sub(1), Some(k + 1).filter(|&j| j < states.len())]
        .into_iter()
        .flatten()
        .find(|&j| (states[j][vel] > 0.0) != (states[k][vel] > 0.0));
    let Some(j) = side else {
        return states[k][pos];
    };
    let (from, to) = if j < k { (j, k) } else { (k, j) };
    let (t0, s0) = (ts[from], states[from]);
    let state = |t: f64| -> Option<State> {
        if t <= t0 {
            return Some(s0);
        }
        integrate(e, s0, t0, t - t0, t - t0).ok()?.s.last().copied()
    };
    let (mut a, mut b) = ((ts[from], states[from][vel]), (ts[to], states[to][vel]));
    let mut best = states[k];
    for _ in 0..tolerance::TURNING_POINT_ITER {
        if a.1 == b.1 {
            break;
        }
        let t = a.0 - a.1 * (b.0 - a.0) / (b.1 - a.1);
        let Some(s) = state(t.clamp(ts[from], ts[to])) else {
            break;
        };
        best = s;
        // Keep the bracket around the sign change (regula falsi).
        if (s[vel] > 0.0) == (a.1 > 0.0) {
            a = (t, s[vel]);
        } else {
            b = (t, s[vel]);
        }
    }
    best[pos]
}

/// Piston maxima with their cycle's peak-to-peak amplitude.
fn piston_peaks(run: &Trajectory) -> Vec<(f64, f64)> {
    let y: Vec<f64> = run.s.iter().map(|s| s[ix::Y]).collect();
    let ext = extrema(&run.t, &y);
    // Keep maxima only: an extremum above both neighbours in the extremum sequence.
    let mut out = Vec::new();
    for w in ext.windows(3) {
        let (prev, cur, next) = (w[0].1, w[1].1, w[2].1);
        if cur > prev && cur > next {
            out.push((w[1].0, 0.5 * (cur - prev.min(next))));
        }
    }
    out
}

/// Reads the last cycle of a run and classifies how it ended.
pub fn last_cycle(e: &Engine, run: &Trajectory) -> (Outcome, Option<Cycle>) {
    let scale = e.c.x_stop_m;
    let tail = run.s.len() - run.s.len() / 10;
    let amp_end = run.s[tail..]
        .iter()
        .map(|s| s[ix::X].abs().max(s[ix::Y].abs()))
        .fold(0.0, f64::max);
    if amp_end < tolerance::STALLED_AMPLITUDE_REL * scale {
        return (Outcome::Stopped, None);
    }
    let peaks = piston_peaks(run);
    if peaks.len() < 3 {
        return (Outcome::Unsettled, None);
    }
    let n = peaks.len();
    let (a, b, c) = (peaks[n - 3], peaks[n - 2], peaks[n - 1]);
    let (p0, p1) = (b.0 - a.0, c.0 - b.0);
    let amp_change = (c.1 - b.1) / c.1;
    let change = amp_change.abs().max(((p1 - p0) / p1).abs());
    let outcome = if change < tolerance::LIMIT_CYCLE_REL {
        Outcome::LimitCycle
    } else if amp_change > 0.0 {
        Outcome::Growing
    } else {
        Outcome::Decaying
    };
    (outcome, Some(cycle(e, run, b.0, c.0, change)))
}

fn cycle(e: &Engine, run: &Trajectory, t0: f64, t1: f64, change: f64) -> Cycle {
    let (s0, s1) = (state_at(e, run, t0), state_at(e, run, t1));
    let mut inside: Vec<State> = run
        .t
        .iter()
        .zip(&run.s)
        .filter(|(t, _)| **t > t0 && **t < t1)
        .map(|(_, s)| *s)
        .collect();
    inside.insert(0, s0);
    inside.push(s1);
    let ts: Vec<f64> = std::iter::once(t0)
        .chain(run.t.iter().copied().filter(|t| *t > t0 && *t < t1))
        .chain(std::iter::once(t1))
        .collect();
    let period = t1 - t0;
    // Half the distance between the turning points, located on the integrator (not read off the
    // samples, which miss a turn-around on a stop by up to 0.7 % of the stroke).
    let span = |pos: usize, vel: usize| {
        let at = |k: usize| turning_point(e, &ts, &inside, k, pos, vel);
        let (lo, hi) = (0..inside.len()).fold((0, 0), |(lo, hi), k| {
            (
                if inside[k][pos] < inside[lo][pos] {
                    k
                } else {
                    lo
                },
                if inside[k][pos] > inside[hi][pos] {
                    k
                } else {
                    hi
                },
            )
        });
        0.5 * (at(hi) - at(lo))
    };
    let points: Vec<_> = inside.iter().map(|s| e.point(s[ix::X], s[ix::Y])).collect();
    let (p_lo, p_hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.pressure_pa), hi.max(p.pressure_pa))
        });
    // Fundamental of x and y over the cycle (trapezoidal sums over the samples).
    let w = 2.0 * PI / period;
    let fundamental = |k: usize| {
        let mut z = C64::new(0.0, 0.0);
        for j in 1..ts.len() {
            let dt = ts[j] - ts[j - 1];
            let term = |m: usize| inside[m][k] * C64::from_polar(1.0, -w * ts[m]);
            z += (term(j) + term(j - 1)) * (0.5 * dt);
        }
        z
    };
    let lead = (fundamental(ix::X) / fundamental(ix::Y)).arg().to_degrees();
    let work = s1[ix::W_GAS] - s0[ix::W_GAS];
    let load = s1[ix::E_LOAD] - s0[ix::E_LOAD];
    let loss = s1[ix::E_LOSS] - s0[ix::E_LOSS];
    let stored = e.stored_energy(&s1) - e.stored_energy(&s0);
    let scale = [work, load, loss, stored]
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let balance = if scale > 0.0 {
        (work - load - loss - stored) / scale
    } else {
        0.0
    };
    Cycle {
        span_s: (t0, t1),
        period_s: period,
        frequency_hz: 1.0 / period,
        x_amplitude_m: span(ix::X, ix::VX),
        y_amplitude_m: span(ix::Y, ix::VY),
        phase_lead_deg: lead,
        pressure_amplitude_pa: 0.5 * (p_hi - p_lo),
        indicated_work_j: work,
        indicated_power_w: work / period,
        load_power_w: load / period,
        loss_power_w: loss / period,
        stored_change_j: stored,
        energy_balance_rel: balance,
        change_rel: change,
        pv_volume_m3: points.iter().map(|p| p.volume_m3).collect(),
        pv_pressure_pa: points.iter().map(|p| p.pressure_pa).collect(),
    }
}

/// A simulated start-up, as the API returns it.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Simulation {
    pub config: SimConfig,
    pub linearized: Linearized,
    pub startup: Option<Startup>,
    pub outcome: Outcome,
    /// The last full cycle (converged when `outcome` is `limit_cycle`).
    pub cycle: Option<Cycle>,
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub t_s: Vec<f64>,
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub x_m: Vec<f64>,
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub y_m: Vec<f64>,
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub p_pa: Vec<f64>,
    /// Power into the load at each sample, W.
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub load_power_w: Vec<f64>,
    /// With a stroke controller: how it held the stroke, its estimate of the piston's amplitude
    /// and the actuator's field at each sample (SI).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controller: Option<ControlReport>,
    #[serde(
        skip_serializing_if = "Option::is_none",
        serialize_with = "some_plot_samples"
    )]
    pub stroke_m: Option<Vec<f64>>,
    #[serde(
        skip_serializing_if = "Option::is_none",
        serialize_with = "some_plot_samples"
    )]
    pub actuator: Option<Vec<f64>>,
    pub steps: Steps,
}

fn some_plot_samples<S: serde::Serializer>(v: &Option<Vec<f64>>, s: S) -> Result<S::Ok, S::Error> {
    crate::numeric::finite::plot_samples(v.as_deref().unwrap_or(&[]), s)
}
impl_finite!(Simulation {
    config,
    linearized,
    startup,
    outcome,
    cycle,
    t_s,
    x_m,
    y_m,
    p_pa,
    load_power_w,
    controller,
    stroke_m,
    actuator,
    steps
});

/// The internal sampling step: the user's grid, subdivided so that every cycle of the fastest
/// relevant oscillation gets at least 64 samples, within `tolerance::SIM_MAX_SAMPLES` in all.
fn sampling(e: &Engine, lin: &Linearized) -> (f64, usize) {
    let c = &e.c;
    let user_dx = c.duration_s / (c.samples - 1) as f64;
    let f = lin.frequency_hz.max(reference_w(e) / (2.0 * PI));
    let want = 1.0 / (64.0 * f);
    let cap = (tolerance::SIM_MAX_SAMPLES / c.samples).max(1);
    let sub = ((user_dx / want).ceil().max(1.0) as usize).min(cap);
    (user_dx / sub as f64, sub)
}

/// Integrates the run stretch by stretch between its T_h steps (each step on a sample, the
/// state carried across), as one trajectory; with the engine of each sample's stretch.
fn run_through(
    stretches: &[(f64, Engine)],
    duration: f64,
    dx: f64,
) -> Result<(Trajectory, Vec<usize>), AnalysisError> {
    let mut run = Trajectory {
        t: vec![],
        s: vec![],
        steps: Steps::default(),
    };
    let mut which = vec![];
    let mut s0 = stretches[0].1.initial_state();
    for (k, (_, e)) in stretches.iter().enumerate() {
        let t0 = run.t.last().copied().unwrap_or(0.0);
        // Each stretch ends on the sample nearest the next step (the last at the run's end).
        let end = stretches
            .get(k + 1)
            .map_or(duration, |n| ((n.0 / dx).round() * dx).min(duration));
        let span = end - t0;
        if span <= 0.0 {
            continue;
        }
        let part = integrate(e, s0, t0, span, dx)?;
        let skip = usize::from(!run.t.is_empty());
        run.t.extend_from_slice(&part.t[skip..]);
        run.s.extend_from_slice(&part.s[skip..]);
        which.extend(std::iter::repeat_n(k, part.t.len() - skip));
        run.steps.accepted += part.steps.accepted;
        run.steps.rejected += part.steps.rejected;
        run.steps.evaluations += part.steps.evaluations;
        s0 = *run.s.last().expect("a run has samples");
    }
    Ok((run, which))
}

/// Simulates the engine from the configured small displacement.
pub fn simulate(e: &Engine) -> Result<Simulation, AnalysisError> {
    let lin = linearize(e)?;
    let (dx, sub) = sampling(e, &lin);
    let stretches = e.stretches()?;
    let (run, which) = run_through(&stretches, e.c.duration_s, dx)?;
    let last = &stretches.last().expect("a run has a stretch").1;
    let startup = startup(e, &run, &lin);
    let (outcome, cycle) = last_cycle(last, &run);
    let pick: Vec<usize> = (0..run.t.len()).step_by(sub).collect();
    let engine_of = |k: usize| &stretches[which[k]].1;
    let series = |f: &dyn Fn(&Engine, &State) -> f64| {
        pick.iter().map(|&k| f(engine_of(k), &run.s[k])).collect()
    };
    let controller = e.c.controller.as_ref().map(|c| {
        let act = |k: usize| e.action(&run.s[k]).map_or(0.0, |a| a.value);
        let disturbed = e.c.t_h_steps.last().map_or(0.0, |s| s.at_s);
        let end = *run.t.last().expect("a run has samples");
        control::report(
            c,
            &piston_peaks(&run),
            (act(0), act(run.t.len() - 1)),
            disturbed,
            end,
        )
    });
    let traced = |f: &dyn Fn(&Engine, &State) -> f64| controller.as_ref().map(|_| series(f));
    let sim = Simulation {
        config: e.c.clone(),
        linearized: lin,
        startup,
        outcome,
        cycle,
        t_s: pick.iter().map(|&k| run.t[k]).collect(),
        x_m: series(&|_, s| s[ix::X]),
        y_m: series(&|_, s| s[ix::Y]),
        p_pa: series(&|e, s| e.point(s[ix::X], s[ix::Y]).pressure_pa),
        load_power_w: series(&|e, s| e.load_power(s)),
        stroke_m: traced(&|e, s| e.stroke_estimate(s).unwrap_or(0.0)),
        actuator: traced(&|e, s| e.action(s).map_or(0.0, |a| a.value)),
        controller,
        steps: run.steps,
    };
    if !sim.is_finite() {
        return Err(AnalysisError::ill(
            "the simulation produced a non-finite number",
        ));
    }
    Ok(sim)
}
