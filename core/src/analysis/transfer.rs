//! Power transfer from the linear model: what the load takes at a given stroke and the operating
//! frequency, and the value of the load's main field that takes the most while the engine still
//! runs (the paper's "impedance matching", its maximum power transfer theorem: an alternator's
//! load resistance matched to its coil's impedance, |R_c + jωL + 1/(jωC)|, a tuning capacitor
//! cancelling the coil's reactance at the operating frequency).

use serde::Serialize;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::critical::{Crossing, crossing_loaded};
use super::error::AnalysisError;
use super::poles::Along;
use crate::impl_finite;
use crate::model::linear::Coefficients;
use crate::model::{Field, Load, Params};
use crate::numeric::{C64, LogScale, roots, tolerance};
use std::cell::RefCell;

/// The loaded machine's power at a stroke.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Power {
    /// The piston amplitude the figures are for, m.
    pub y_amplitude_m: f64,
    /// The operating frequency: of the dominant pole pair, Hz.
    pub frequency_hz: f64,
    /// Time-averaged power into the load with the piston at that amplitude and frequency, W.
    pub load_power_w: f64,
    /// The load's power over everything the piston's motion dissipates: the load, the coil's
    /// own resistance, the piston's friction b_p and the rod's b on the displacer–piston
    /// motion (with the displacer's amplitude and phase from eqs. (14), (16)).
    pub efficiency: f64,
    pub matched: Matched,
}
impl_finite!(Power {
    y_amplitude_m,
    frequency_hz,
    load_power_w,
    efficiency,
    matched
});

/// The value of the load's main field that delivers the most power at the stroke while the
/// engine runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Matched {
    /// `load.<main field>`.
    pub field: String,
    /// Null when the engine runs for no value in the field's range.
    pub value: Option<f64>,
    pub load_power_w: Option<f64>,
    /// The operating frequency there, Hz.
    pub frequency_hz: Option<f64>,
    /// Set when the best lies where the engine stalls (the power would still grow past the edge
    /// where it stops) or when it runs for no value.
    pub reason: Option<String>,
}
impl_finite!(Matched {
    value,
    load_power_w,
    frequency_hz
});

/// The power figures of the machine `p` with `load` (not `Load::None`), its dominant pole
/// `dominant` (upper member) and its pressure coefficients (eq. (12), from the summary), at
/// piston amplitude `y`.
pub fn power(
    p: &Params,
    load: &Load,
    dominant: C64,
    pressure: &Coefficients,
    y: f64,
) -> Result<Power, AnalysisError> {
    let w = dominant.im.abs();
    let at = load.power(w, y);
    // The displacer's motion per piston motion at s = jω: (D_d + A_r ∂P/∂x) X = (b s − A_r ∂P/∂y) Y.
    let (dp_dx, dp_dy) = (pressure.dp_dx_pa_per_m, pressure.dp_dy_pa_per_m);
    let s = C64::new(0.0, w);
    let d_d = s * s * p.m_d + s * (p.b + p.b_d) + p.k_d;
    let x_per_y = (s * p.b - dp_dy * p.a_r) / (d_d + dp_dx * p.a_r);
    let v = w * y;
    let friction = 0.5 * p.b_p * v * v + 0.5 * p.b * v * v * (x_per_y - 1.0).norm_sqr();
    let spent = at.load_w + at.lost_w + friction;
    Ok(Power {
        y_amplitude_m: y,
        frequency_hz: w / (2.0 * PI),
        load_power_w: at.load_w,
        efficiency: if spent > 0.0 { at.load_w / spent } else { 0.0 },
        matched: matched(p, load, y)?,
    })
}

/// The matched load: the main field's value of most load power at the stroke `y` among those at
/// which the engine runs. A scan of the field's range (log-spaced, with 0 where it starts there)
/// finds the best running point; Brent's method on the power's slope refines an interior best,
/// and where the best scanned point neighbours a stalled one, the edge between them (where the
/// machine stops) is located and taken if the power still grows toward it.
pub fn matched(p: &Params, load: &Load, y: f64) -> Result<Matched, AnalysisError> {
    let (name, lo, hi) = load
        .main_range()
        .expect("a load other than none has a main field");
    let field = format!("load.{name}");
    let along = RefCell::new(Along::new(p, Field::Load(name), *load));
    let eval = |v: f64| -> Option<Point> {
        let l = load.with(name, v).ok()?;
        let z = along.borrow_mut().leading(v).ok()?;
        let w = z.im.abs();
        Some(Point {
            runs: z.re > tolerance::AXIS_REL * z.norm(),
            load_w: l.power(w, y).load_w,
            w,
        })
    };
    let grid = scan_grid(lo, hi);
    let scanned: Vec<Option<Point>> = grid.iter().map(|&v| eval(v)).collect();
    let runs_at = |i: usize| scanned[i].is_some_and(|pt| pt.runs);
    let power_of = |i: usize| scanned[i].map_or(f64::NEG_INFINITY, |pt| pt.load_w);
    let best = (0..scanned.len())
        .filter(|&i| runs_at(i))
        .max_by(|&i, &j| power_of(i).total_cmp(&power_of(j)));
    let Some(i) = best else {
        return Ok(Matched {
            field,
            value: None,
            load_power_w: None,
            frequency_hz: None,
            reason: Some(format!(
                "the engine is stalled for every {name} from {lo} to {hi} {}",
                load.kind()
                    .fields
                    .iter()
                    .find(|f| f.name == name)
                    .map_or("", |f| f.unit)
            )),
        });
    };
    let power_at = |v: f64| eval(v).map_or(f64::NAN, |pt| pt.load_w);
    // The bracket around the best scanned point, each side cut at the stall edge where the
    // neighbour there does not run.
    let edge = |j: usize| -> Result<f64, AnalysisError> {
        let (a, b) = (grid[i], grid[j]);
        let (lo, hi) = (a.min(b), a.max(b));
        Ok(
            match crossing_loaded(&field, a, (lo, hi), |v| {
                Some((*p, load.with(name, v).ok()?))
            })? {
                Crossing::At { value, .. } => value,
                Crossing::Never { .. } => b,
            },
        )
    };
    let left = match i.checked_sub(1) {
        Some(j) if runs_at(j) => (grid[j], false),
        Some(j) => (edge(j)?, true),
        None => (grid[i], false),
    };
    let right = match (i + 1 < grid.len()).then_some(i + 1) {
        Some(j) if runs_at(j) => (grid[j], false),
        Some(j) => (edge(j)?, true),
        None => (grid[i], false),
    };
    let (value, at_edge) = best_in(power_at, left, grid[i], right);
    let Point { load_w, w, .. } = eval(value)
        .ok_or_else(|| AnalysisError::ill("the matched load's poles did not converge"))?;
    Ok(Matched {
        field: field.clone(),
        value: Some(value),
        load_power_w: Some(load_w),
        frequency_hz: Some(w / (2.0 * PI)),
        reason: at_edge.then(|| {
            format!(
                "the power still grows where the engine stalls: past {field} = {value:.4} it stops, so the most it delivers running is at that edge"
            )
        }),
    })
}

/// One value of the main field: whether the machine runs, the load's power and the frequency.
#[derive(Debug, Clone, Copy)]
struct Point {
    runs: bool,
    load_w: f64,
    w: f64,
}

/// The scan of a field's range: log-spaced, with 0 first where the range starts there.
fn scan_grid(lo: f64, hi: f64) -> Vec<f64> {
    let n = tolerance::MATCH_SCAN_POINTS;
    if lo > 0.0 {
        return LogScale::new(lo, hi).grid(n);
    }
    let mut g = vec![0.0];
    g.extend(LogScale::new(hi * tolerance::CRITICAL_GRID_FLOOR_REL, hi).grid(n));
    g
}

/// The maximum of `f` on [left, right] around `mid` (the best scanned point): the golden-section
/// search, to `tolerance::MATCH_REL` of the bracket. An end that is a stall edge (flagged) is
/// returned, flagged, when the power is largest there.
fn best_in(f: impl Fn(f64) -> f64, left: (f64, bool), mid: f64, right: (f64, bool)) -> (f64, bool) {
    let (a, b) = (left.0, right.0);
    if a == b {
        return (mid, false);
    }
    let x = roots::golden_max(&f, a, b, tolerance::MATCH_REL * (b - a).abs());
    // The search's answer against the ends themselves: it cannot land exactly on an end.
    let mut best = (x, false, f(x));
    for (end, is_edge) in [left, right] {
        let fe = f(end);
        if fe > best.2 {
            best = (end, is_edge, fe);
        }
    }
    if f(mid) > best.2 {
        best = (mid, false, f(mid));
    }
    (best.0, best.1)
}
