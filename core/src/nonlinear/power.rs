//! Load and power: the limit cycle's power into the load over a sweep of the load's main field
//! (the paper's "impedance matching": too little load takes no power, too much stalls the
//! engine), and what the loaded linear model says about the same field.

use serde::Serialize;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::engine::{Engine, SimConfig, State};
use super::engine::{linearize, reference_w};
use super::simulate::{Cycle, Outcome, integrate, last_cycle};
use crate::analysis::AnalysisError;
use crate::analysis::critical::{Crossing, crossing_loaded};
use crate::analysis::poles::leading_pole;
use crate::analysis::transfer::{Matched, matched};
use crate::impl_finite;
use crate::model::{FieldError, Load, Params};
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
    /// The swept field's value, SI.
    pub value: f64,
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
    value,
    outcome,
    load_power_w,
    indicated_power_w,
    x_amplitude_m,
    y_amplitude_m,
    frequency_hz,
    simulated_s
});

/// The load a sweep and the linear figures move: the configured one, or for the bare engine a
/// damper (the load one would add).
pub fn swept(load: &Load) -> Load {
    if load.is_none() {
        Load::Damper { b_load: 0.0 }
    } else {
        *load
    }
}

/// The loaded linear model's answer about the load's main field: where the engine stops (or
/// starts) running along it, the power at the configured value and at a given piston amplitude,
/// and the matched value (dead volumes and the stops are not in the linear model).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct LinearLoad {
    /// `load.<main field>` (a damper's `load.b_load` for the bare engine).
    pub field: String,
    /// Its configured value, SI.
    pub value: f64,
    /// The value nearest the configured one at which the leading pole crosses the axis; null
    /// when the engine runs (or is stalled) for every value in the field's range.
    pub critical: Option<f64>,
    /// Whether the engine runs above `critical` (null with no crossing).
    pub runs_above: Option<bool>,
    /// Whether it runs at the configured value.
    pub running_with_load: bool,
    /// The operating frequency with the configured load, Hz.
    pub frequency_hz: f64,
    /// The piston amplitude the powers are given for, m.
    pub y_amplitude_m: f64,
    /// Steady power into the configured load at that amplitude and frequency, W.
    pub power_at_load_w: f64,
    pub matched: Matched,
}
impl_finite!(LinearLoad {
    value,
    critical,
    frequency_hz,
    y_amplitude_m,
    power_at_load_w,
    matched
});

/// The loaded linear model's figures for the load of `c` at piston amplitude `y_amplitude_m`.
pub fn linear_load(
    p: &Params,
    c: &SimConfig,
    y_amplitude_m: f64,
) -> Result<LinearLoad, AnalysisError> {
    let load = swept(&c.load);
    let (name, lo, hi) = load.main_range().expect("a swept load has a main field");
    let value = load.get(name).unwrap_or(0.0);
    let field = format!("load.{name}");
    let top = leading_pole(p, &load)?;
    let w = top.im.abs();
    let found = crossing_loaded(&field, value.clamp(lo, hi), (lo, hi), |v| {
        Some((*p, load.with(name, v).ok()?))
    })?;
    let (critical, runs_above) = match found {
        Crossing::At { value, runs_above } => (Some(value), Some(runs_above)),
        Crossing::Never { .. } => (None, None),
    };
    Ok(LinearLoad {
        field,
        value,
        critical,
        runs_above,
        running_with_load: top.re > 0.0,
        frequency_hz: w / (2.0 * PI),
        y_amplitude_m,
        power_at_load_w: load.power(w, y_amplitude_m).load_w,
        matched: matched(p, &load, y_amplitude_m)?,
    })
}

impl LinearLoad {
    /// The range a sweep covers by default: from the field's lower end to a fifth past the
    /// value where the engine stalls when it stalls above it, else the field's range.
    pub fn default_sweep(&self, load: &Load) -> (f64, f64) {
        let (_, lo, hi) = swept(load)
            .main_range()
            .expect("a swept load has a main field");
        match (self.critical, self.runs_above) {
            (Some(v), Some(false)) => (lo, (1.2 * v).min(hi)),
            _ => (lo, hi),
        }
    }
}

/// A sweep of the load's main field with the maximum-power point.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct LoadSweep {
    /// `load.<main field>`: the field swept.
    pub field: String,
    /// Whether the points are spaced evenly in the field's logarithm (a range from above 0) or
    /// in the field itself.
    pub log_spaced: bool,
    pub points: Vec<LoadPoint>,
    /// The maximum of load power, refined between the grid's best neighbours; null when no load
    /// of the sweep keeps the engine running.
    pub best: Option<LoadPoint>,
    /// At the best point's piston amplitude (or the stop without one).
    pub linear: LinearLoad,
}
impl_finite!(LoadSweep {
    points,
    best,
    linear
});

/// Runs the engine with the swept field at `v` from `s0` until it settles on a limit cycle, dies
/// out, or `SETTLE_MAX_S` of engine time has passed.
fn settle(
    p: &Params,
    c: &SimConfig,
    v: f64,
    s0: State,
    steps: &mut u64,
    stop: &Stop,
) -> Result<(LoadPoint, State), AnalysisError> {
    let load = swept(&c.load);
    let (name, _, _) = load.main_range().expect("a swept load has a main field");
    let load = load
        .with(name, v)
        .map_err(|e| AnalysisError::invalid(vec![e]))?;
    let e = Engine::new(
        p,
        SimConfig {
            load,
            controller: None,
            t_h_steps: vec![],
            ..c.clone()
        },
    )
    .until(stop);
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
            return Ok((load_point(v, outcome, cycle.as_ref(), t), s));
        }
    }
}

fn load_point(value: f64, outcome: Outcome, cycle: Option<&Cycle>, t: f64) -> LoadPoint {
    let moving = !matches!(outcome, Outcome::Stopped | Outcome::Decaying);
    let c = cycle.filter(|_| moving);
    LoadPoint {
        value,
        outcome,
        load_power_w: c.map_or(0.0, |c| c.load_power_w),
        indicated_power_w: c.map_or(0.0, |c| c.indicated_power_w),
        x_amplitude_m: c.map_or(0.0, |c| c.x_amplitude_m),
        y_amplitude_m: c.map_or(0.0, |c| c.y_amplitude_m),
        frequency_hz: c.map_or(0.0, |c| c.frequency_hz),
        simulated_s: t,
    }
}

/// Power against the load's main field for `points` values from `from` to `to` (defaults:
/// `LinearLoad::default_sweep`), each started from the limit cycle of the one before (a
/// continuation: the first starts from the configured displacement).
pub fn load_sweep(
    p: &Params,
    c: &SimConfig,
    from: Option<f64>,
    to: Option<f64>,
    points: usize,
) -> Result<LoadSweep, AnalysisError> {
    load_sweep_until(p, c, from, to, points, &Stop::never())
}

/// `load_sweep`, given up once `stop` is requested.
pub fn load_sweep_until(
    p: &Params,
    c: &SimConfig,
    from: Option<f64>,
    to: Option<f64>,
    points: usize,
    stop: &Stop,
) -> Result<LoadSweep, AnalysisError> {
    let linear = linear_load(p, c, c.y_stop_m)?;
    let (lo, hi) = linear.default_sweep(&c.load);
    let (from, to) = (from.unwrap_or(lo), to.unwrap_or(hi));
    let zero_ok = swept(&c.load)
        .kind()
        .fields
        .iter()
        .find(|f| format!("load.{}", f.name) == linear.field)
        .is_some_and(|f| f.zero_allowed);
    let mut bad = Vec::new();
    if !(from.is_finite() && (from > 0.0 || (zero_ok && from == 0.0))) {
        bad.push(FieldError::new(
            "sweep.from",
            from,
            if zero_ok {
                "must be zero or positive"
            } else {
                "must be positive"
            },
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
    let start = Engine::new(p, c.clone()).initial_state();
    let log_spaced = from > 0.0;
    let mut s = start;
    let mut out: Vec<LoadPoint> = Vec::with_capacity(points);
    let mut ends: Vec<State> = Vec::with_capacity(points);
    let mut steps = 0;
    for k in 0..points {
        let u = k as f64 / (points - 1) as f64;
        let b = if log_spaced {
            from * (to / from).powf(u)
        } else {
            from + (to - from) * u
        };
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
        Some(b) if b.y_amplitude_m > 0.0 => linear_load(p, c, b.y_amplitude_m)?,
        _ => linear,
    };
    Ok(LoadSweep {
        field: linear.field.clone(),
        log_spaced,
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
    let (x0, x1, x2) = (pts[k - 1].value, pts[k].value, pts[k + 1].value);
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
