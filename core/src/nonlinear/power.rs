//! Load and power: the limit cycle's power into the load over a sweep of the load damping (the
//! paper's "impedance matching": too little load takes no power, too much stalls the engine), and
//! what the linear model alone says about the load an engine can carry.

use serde::Serialize;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::engine::{Engine, SimConfig, State};
use super::engine::{linearize, reference_w};
use super::simulate::{Cycle, Outcome, integrate, last_cycle};
use crate::analysis::AnalysisError;
use crate::analysis::critical::critical_value;
use crate::analysis::poles::{closed_loop, dominant, linear};
use crate::impl_finite;
use crate::model::{FieldError, ParamName, Params};
use crate::numeric::Stop;
use crate::numeric::tolerance;

pub const MAX_SWEEP_POINTS: usize = 100;
/// Engine time allowed for one load to settle on its limit cycle, s.
pub const SETTLE_MAX_S: f64 = 30.0;
/// Settling runs in chunks of this many periods.
const CHUNK_PERIODS: f64 = 20.0;

/// One load of a sweep, on its limit cycle (or as far as it got).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct LoadPoint {
    pub b_load: f64,
    pub outcome: Outcome,
    /// Zero unless the motion keeps going.
    pub load_power_w: f64,
    pub indicated_power_w: f64,
    pub x_amplitude_m: f64,
    pub y_amplitude_m: f64,
    pub frequency_hz: f64,
    /// Engine time simulated to get here, s.
    pub simulated_s: f64,
}
impl_finite!(LoadPoint {
    b_load,
    outcome,
    load_power_w,
    indicated_power_w,
    x_amplitude_m,
    y_amplitude_m,
    frequency_hz,
    simulated_s
});

/// The linear model's answer: what load keeps the engine running, and the power it then takes at
/// a given piston amplitude (dead volumes and the coil's inductance are not in the linear model).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct LinearLoad {
    /// b_load + K²/R: the load as the linear model sees it, N·s/m.
    pub effective_b_load: f64,
    /// Critical b_p minus b_p: the largest load damping at which the engine still runs, N·s/m;
    /// null when no load stalls it in the searched range, 0 when it is stalled without load.
    pub b_load_max: Option<f64>,
    /// The oscillation frequency at that largest load (poles on the axis), Hz.
    pub frequency_hz_at_max: Option<f64>,
    /// The piston amplitude the powers are given for, m.
    pub y_amplitude_m: f64,
    /// ½ b_load_max ω² Y²: steady power into the largest load at that amplitude, W.
    pub power_at_max_w: Option<f64>,
    /// ½ b_eff ω² Y² with the configured load and its dominant frequency, W.
    pub power_at_load_w: f64,
    /// Whether the engine runs with the configured load.
    pub running_with_load: bool,
}
impl_finite!(LinearLoad {
    effective_b_load,
    b_load_max,
    frequency_hz_at_max,
    y_amplitude_m,
    power_at_max_w,
    power_at_load_w
});

/// The linear model with the load folded into the piston's damping.
pub fn linear_load(
    p: &Params,
    c: &SimConfig,
    y_amplitude_m: f64,
) -> Result<LinearLoad, AnalysisError> {
    let alt = c
        .alternator
        .map_or(0.0, |a| a.motor_constant_n_per_a.powi(2) / a.resistance_ohm);
    let b_eff = c.b_load + alt;
    let loaded = p.with(ParamName::BP, p.b_p + b_eff)?;
    let poles = closed_loop(&linear(&loaded)?)?;
    let top = dominant(&poles);
    let crit = critical_value(p, ParamName::BP, None)?;
    let (b_max, f_max) = match (crit.value, crit.runs_above) {
        (Some(v), Some(false)) => {
            let at = p.with(ParamName::BP, v)?;
            let f = dominant(&closed_loop(&linear(&at)?)?).im / (2.0 * PI);
            ((v - p.b_p).max(0.0).into(), Some(f))
        }
        (Some(_), Some(true)) => (Some(0.0), None),
        _ if top.re > 0.0 => (None, None),
        _ => (Some(0.0), None),
    };
    let power = |b: f64, f_hz: f64| 0.5 * b * (2.0 * PI * f_hz).powi(2) * y_amplitude_m.powi(2);
    Ok(LinearLoad {
        effective_b_load: b_eff,
        b_load_max: b_max,
        frequency_hz_at_max: f_max,
        y_amplitude_m,
        power_at_max_w: b_max.zip(f_max).map(|(b, f)| power(b, f)),
        power_at_load_w: power(b_eff, top.im / (2.0 * PI)),
        running_with_load: top.re > 0.0,
    })
}

impl LinearLoad {
    /// The same figures at another piston amplitude (the powers go with its square).
    pub fn at_amplitude(&self, y_amplitude_m: f64) -> LinearLoad {
        let k = (y_amplitude_m / self.y_amplitude_m).powi(2);
        LinearLoad {
            y_amplitude_m,
            power_at_max_w: self.power_at_max_w.map(|w| w * k),
            power_at_load_w: self.power_at_load_w * k,
            ..self.clone()
        }
    }

    /// The top of a load sweep by default: a fifth past the largest load the linear model says
    /// the engine carries, or 10 N·s/m when it names none.
    pub fn default_sweep_to(&self) -> f64 {
        self.b_load_max
            .filter(|m| *m > 0.0)
            .map_or(10.0, |m| 1.2 * m)
    }
}

/// A sweep of b_load with the maximum-power point.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct LoadSweep {
    pub points: Vec<LoadPoint>,
    /// The maximum of load power, refined between the grid's best neighbours; null when no load
    /// of the sweep keeps the engine running.
    pub best: Option<LoadPoint>,
    pub linear: LinearLoad,
}
impl_finite!(LoadSweep {
    points,
    best,
    linear
});

/// Runs the engine with load `b_load` from `s0` until it settles on a limit cycle, dies out, or
/// `SETTLE_MAX_S` of engine time has passed.
fn settle(
    p: &Params,
    c: &SimConfig,
    b_load: f64,
    s0: State,
    steps: &mut u64,
    stop: &Stop,
) -> Result<(LoadPoint, State), AnalysisError> {
    let e = Engine::new(p, SimConfig { b_load, ..*c }).until(stop);
    let lin = linearize(&e)?;
    let f = lin.frequency_hz.max(reference_w(&e) / (2.0 * PI * 10.0));
    let (chunk, dx) = (CHUNK_PERIODS / f, 1.0 / (64.0 * f));
    let (mut s, mut t) = (s0, 0.0);
    loop {
        let run = integrate(&e, s, t, chunk, dx)?;
        *steps += run.steps.accepted;
        if *steps > tolerance::SWEEP_MAX_STEPS {
            return Err(AnalysisError::ill(format!(
                "the sweep needs more than {} integrator steps; use fewer points or softer stops",
                tolerance::SWEEP_MAX_STEPS
            )));
        }
        let (outcome, cycle) = last_cycle(&e, &run);
        s = *run.s.last().expect("a run has samples");
        t += chunk;
        let done = matches!(outcome, Outcome::LimitCycle | Outcome::Stopped) || t >= SETTLE_MAX_S;
        if done {
            return Ok((load_point(b_load, outcome, cycle.as_ref(), t), s));
        }
    }
}

fn load_point(b_load: f64, outcome: Outcome, cycle: Option<&Cycle>, t: f64) -> LoadPoint {
    let moving = !matches!(outcome, Outcome::Stopped | Outcome::Decaying);
    let c = cycle.filter(|_| moving);
    LoadPoint {
        b_load,
        outcome,
        load_power_w: c.map_or(0.0, |c| c.load_power_w),
        indicated_power_w: c.map_or(0.0, |c| c.indicated_power_w),
        x_amplitude_m: c.map_or(0.0, |c| c.x_amplitude_m),
        y_amplitude_m: c.map_or(0.0, |c| c.y_amplitude_m),
        frequency_hz: c.map_or(0.0, |c| c.frequency_hz),
        simulated_s: t,
    }
}

/// Power against load for `points` loads from `from` to `to` N·s/m (default: `default_sweep_to`),
/// each started from the limit cycle of the one before (a continuation: the first starts from the
/// configured displacement).
pub fn load_sweep(
    p: &Params,
    c: &SimConfig,
    from: f64,
    to: Option<f64>,
    points: usize,
) -> Result<LoadSweep, AnalysisError> {
    load_sweep_until(p, c, from, to, points, &Stop::never())
}

/// `load_sweep`, given up once `stop` is requested.
pub fn load_sweep_until(
    p: &Params,
    c: &SimConfig,
    from: f64,
    to: Option<f64>,
    points: usize,
    stop: &Stop,
) -> Result<LoadSweep, AnalysisError> {
    let linear = linear_load(p, c, c.y_stop_m)?;
    let to = to.unwrap_or_else(|| linear.default_sweep_to());
    let mut bad = Vec::new();
    if !(from.is_finite() && from >= 0.0) {
        bad.push(FieldError::new(
            "sweep.from",
            from,
            "must be zero or positive",
        ));
    }
    if !(to.is_finite() && to > from) {
        bad.push(FieldError::new(
            "sweep.to",
            to,
            "must be finite and above sweep.from",
        ));
    }
    if !(3..=MAX_SWEEP_POINTS).contains(&points) {
        bad.push(FieldError::new(
            "sweep.points",
            points as f64,
            format!("must be a whole number from 3 to {MAX_SWEEP_POINTS}"),
        ));
    }
    AnalysisError::unless_any(bad)?;
    let start = Engine::new(p, *c).initial_state();
    let mut s = start;
    let mut out: Vec<LoadPoint> = Vec::with_capacity(points);
    let mut ends: Vec<State> = Vec::with_capacity(points);
    let mut steps = 0;
    for k in 0..points {
        let b = from + (to - from) * k as f64 / (points - 1) as f64;
        // A stalled load leaves nothing to continue from: restart from the small displacement.
        let (pt, end) = settle(p, c, b, s, &mut steps, stop)?;
        s = if pt.outcome == Outcome::Stopped {
            start
        } else {
            end
        };
        out.push(pt);
        ends.push(end);
    }
    let best = best_load(p, c, &out, &ends, &mut steps, stop)?;
    let linear = match &best {
        Some(b) => linear.at_amplitude(b.y_amplitude_m),
        None => linear,
    };
    Ok(LoadSweep {
        points: out,
        best,
        linear,
    })
}

/// The vertex of the parabola through the best grid point and its neighbours, simulated.
fn best_load(
    p: &Params,
    c: &SimConfig,
    pts: &[LoadPoint],
    ends: &[State],
    steps: &mut u64,
    stop: &Stop,
) -> Result<Option<LoadPoint>, AnalysisError> {
    let k = (0..pts.len())
        .max_by(|&i, &j| pts[i].load_power_w.total_cmp(&pts[j].load_power_w))
        .expect("a sweep has points");
    if pts[k].load_power_w <= 0.0 {
        return Ok(None);
    }
    if k == 0 || k == pts.len() - 1 {
        return Ok(Some(pts[k].clone()));
    }
    let (x0, x1, x2) = (pts[k - 1].b_load, pts[k].b_load, pts[k + 1].b_load);
    let (y0, y1, y2) = (
        pts[k - 1].load_power_w,
        pts[k].load_power_w,
        pts[k + 1].load_power_w,
    );
    let den = (x0 - x1) * (x0 - x2) * (x1 - x2);
    let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den;
    let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / den;
    let vertex = -b / (2.0 * a);
    if !(a < 0.0 && vertex > x0 && vertex < x2) {
        return Ok(Some(pts[k].clone()));
    }
    let (refined, _) = settle(p, c, vertex, ends[k], steps, stop)?;
    Ok(Some(if refined.load_power_w >= pts[k].load_power_w {
        refined
    } else {
        pts[k].clone()
    }))
}
