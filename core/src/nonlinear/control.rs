//! Stroke control: a PI controller on one field of the load that holds the piston's amplitude at
//! a set point, as real free-piston generators hold theirs (the stroke is then set by the
//! controller, not by where the end stops are).
//!
//! The amplitude is estimated in the run from the piston's variance about its mean (the gas
//! law's nonlinearity moves the mean: by a third of the stroke at 3 mm in b10b): the mean m
//! through two first-order filters of `MEAN_CYCLES` cycles each, then A² = 2·⟨(y − m)²⟩ through
//! two of half `FILTER_CYCLES` each (time constant τ in all; the ripple at 2ω is then 0.3 % of A). The actuator works on the logarithm of the field, u = u*·e^v with
//! v = kp·e + ki·∫e and e = (A_set − A)/A_set, so its gains are the same for a resistance, a
//! damping or a mass, and the field stays positive; u* is the value at which the linear loaded
//! engine neither grows nor decays, and the controller starts from it.
//!
//! The amplitude dynamics the gains are proposed from: dA/dt = σ(u)·A, σ the real part of the
//! loaded machine's leading pole, linearized at u* as σ ≈ g·ln(u/u*). With the filter the loop's
//! characteristic polynomial is τs³ + s² + g·kp·s + g·ki; it is stable when g·kp > 0, g·ki ≥ 0
//! and kp > τ·ki (Routh), and the proposal puts its slow pair at −ω_b/2 with ω_b = 1/(2τ).

use serde::{Deserialize, Serialize};
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use crate::analysis::critical::{Crossing, crossing_loaded};
use crate::analysis::poles::leading_pole;
use crate::impl_finite;
use crate::model::{FieldError, Load, ParamName, Params};
use crate::numeric::tolerance::{self, SETTLED_REL, STEADY_REL, STEADY_WINDOW_S};

/// The amplitude filter's time constant, in cycles of the operating frequency (two poles of half
/// of it each).
pub const FILTER_CYCLES: f64 = 2.0;
/// Each of the mean's two filters, in cycles (its ripple at ω is then 0.06 % of A).
pub const MEAN_CYCLES: f64 = 4.0;
/// The proposed loop's bandwidth ω_b times the filter's time constant.
const BANDWIDTH_TIMES_TAU: f64 = 0.5;
/// Where the field has no positive lower end (zero is allowed), the actuator's floor is this
/// fraction of its upper end.
const FLOOR_OF_TOP: f64 = 1e-4;

/// What the request asks of a controller. Read through a flat struct (`Written`), not serde's
/// internally tagged enum, whose buffering reader would be compiled twice into each module that
/// reads a simulation's options (as the load is read).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    deny_unknown_fields,
    from = "Written"
)]
pub enum ControllerOptions {
    /// Hold the piston's amplitude at `y_amplitude_m` by moving one load field.
    Stroke {
        /// The set point, m.
        #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
        y_amplitude_m: f64,
        /// `load.<field>` (default the load's main field).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        acts_on: Option<String>,
        /// Proportional gain on the relative amplitude error, in ln(field) per unit error
        /// (default: proposed from the linear model).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        kp: Option<f64>,
        /// Integral gain, ln(field) per unit error and second (default: proposed).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        ki: Option<f64>,
    },
}

/// A controller as a request writes it: its kind and every field a kind has.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Written {
    kind: Kind,
    y_amplitude_m: f64,
    #[serde(default)]
    acts_on: Option<String>,
    #[serde(default)]
    kp: Option<f64>,
    #[serde(default)]
    ki: Option<f64>,
}

/// The controllers there are.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Kind {
    Stroke,
}

impl From<Written> for ControllerOptions {
    fn from(w: Written) -> Self {
        match w.kind {
            Kind::Stroke => ControllerOptions::Stroke {
                y_amplitude_m: w.y_amplitude_m,
                acts_on: w.acts_on,
                kp: w.kp,
                ki: w.ki,
            },
        }
    }
}

/// The controller as it runs: the request's values with every default filled in.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Controller {
    pub y_amplitude_set_m: f64,
    /// `load.<field>`.
    pub acts_on: String,
    #[serde(skip)]
    pub field: &'static str,
    pub kp: f64,
    pub ki: f64,
    /// Whether kp and ki are the core's proposal.
    pub gains_proposed: bool,
    /// u*: the field's value at which the linear loaded engine neither grows nor decays (at the
    /// run's first T_h), where the actuator starts.
    pub reference: f64,
    /// The actuator's limits, SI.
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<f64>))]
    pub range: (f64, f64),
    /// g = dσ/d ln(field) at u*, 1/s.
    pub growth_slope_per_s: f64,
    /// The amplitude filter's time constant τ, s.
    pub filter_s: f64,
    /// The frequency the amplitude estimate uses (the leading pole's at u*), Hz.
    pub frequency_hz: f64,
    /// Whether the amplitude loop τs³ + s² + g·kp·s + g·ki is stable.
    pub loop_stable: bool,
    /// Why it is not, when it is not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loop_note: Option<String>,
}
impl_finite!(Controller {
    y_amplitude_set_m,
    kp,
    ki,
    reference,
    range,
    growth_slope_per_s,
    filter_s,
    frequency_hz
});

/// Whether τs³ + s² + a·s + b (a = g·kp, b = g·ki) has every root in the left half-plane: Routh's
/// first column τ, 1, a − τb, b all positive; with b = 0 the integral state is absent and the
/// loop is τs² + s + a, stable for τ > 0 and a > 0 — the same condition.
pub fn amplitude_loop_stable(tau: f64, a: f64, b: f64) -> bool {
    tau > 0.0 && b >= 0.0 && a > tau * b
}

impl ControllerOptions {
    /// Checks the options for the engine `p` with `load` and the piston stop `y_stop`, and fills
    /// in the reference and the gains; every problem is named `sim.controller.<field>`.
    pub fn resolve(
        &self,
        p: &Params,
        load: &Load,
        y_stop: f64,
    ) -> Result<Controller, Vec<FieldError>> {
        let ControllerOptions::Stroke {
            y_amplitude_m,
            acts_on,
            kp,
            ki,
        } = self;
        let named =
            |f: &str, v: f64, why: String| FieldError::new(format!("sim.controller.{f}"), v, why);
        let mut bad = Vec::new();
        let y = *y_amplitude_m;
        if !(y.is_finite() && y > 0.0 && y < y_stop) {
            bad.push(named(
                "y_amplitude_m",
                y,
                format!("must be positive and below the piston's stop, {y_stop:.6} m"),
            ));
        }
        for (f, g) in [("kp", kp), ("ki", ki)] {
            if let Some(v) = g
                && !v.is_finite()
            {
                bad.push(named(f, *v, "must be a finite number".into()));
            }
        }
        let kind = load.kind();
        let Some(main) = kind.main_field else {
            bad.push(named(
                "acts_on",
                f64::NAN,
                "needs a load to act on: the load's kind is none".into(),
            ));
            return Err(bad);
        };
        let asked = acts_on.as_deref().unwrap_or("");
        let name = match acts_on {
            None => Some(main),
            Some(a) => a
                .strip_prefix("load.")
                .and_then(|n| kind.fields.iter().find(|f| f.name == n))
                .map(|f| f.name),
        };
        let Some(field) = name.and_then(|n| kind.fields.iter().find(|f| f.name == n)) else {
            bad.push(FieldError::new(
                "sim.controller.acts_on",
                f64::NAN,
                format!(
                    "{asked:?} is not a field of the {} load; give it as load.<field>, one of {}",
                    kind.kind,
                    kind.fields
                        .iter()
                        .map(|f| format!("load.{}", f.name))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
            return Err(bad);
        };
        let Some(current) = load.get(field.name) else {
            bad.push(named(
                "acts_on",
                f64::NAN,
                format!("the load has no {} to move", field.name),
            ));
            return Err(bad);
        };
        if !bad.is_empty() {
            return Err(bad);
        }
        let lo = if field.from > 0.0 {
            field.from
        } else {
            FLOOR_OF_TOP * field.to
        };
        let range = (lo, field.to);
        let at = |v: f64| Some((*p, load.with(field.name, v).ok()?));
        let what = format!("load.{}", field.name);
        let crossing = crossing_loaded(&what, current.clamp(lo, field.to), range, at)
            .map_err(|e| vec![named("acts_on", current, e.to_string())])?;
        let reference = match crossing {
            Crossing::At { value, .. } => value,
            Crossing::Never { runs } => {
                return Err(vec![named(
                    "acts_on",
                    current,
                    format!(
                        "the engine {} for every {} from {} to {} {} at T_h = {} K: this field cannot hold the stroke",
                        if runs { "runs" } else { "is stalled" },
                        field.name,
                        lo,
                        field.to,
                        field.unit,
                        p.get(ParamName::TH)
                    ),
                )]);
            }
        };
        let sigma = |v: f64| -> Result<(f64, f64), Vec<FieldError>> {
            let l = load
                .with(field.name, v)
                .map_err(|e| vec![FieldError::new("sim.controller.acts_on", v, e.reason)])?;
            let z = leading_pole(p, &l).map_err(|e| vec![named("acts_on", v, e.to_string())])?;
            Ok((z.re, z.im.abs()))
        };
        let h = tolerance::CONTROL_SLOPE_STEP_REL;
        let (up, down) = (sigma(reference * (1.0 + h))?, sigma(reference * (1.0 - h))?);
        let g = (up.0 - down.0) / ((1.0 + h).ln() - (1.0 - h).ln());
        let w = 0.5 * (up.1 + down.1);
        let f = w / (2.0 * std::f64::consts::PI);
        let tau = FILTER_CYCLES / f;
        let wb = BANDWIDTH_TIMES_TAU / tau;
        let proposed = (wb / g, wb * wb / (4.0 * g));
        let (kp, ki) = (kp.unwrap_or(proposed.0), ki.unwrap_or(proposed.1));
        let stable = g.is_finite() && g != 0.0 && amplitude_loop_stable(tau, g * kp, g * ki);
        let note = (!stable).then(|| {
            format!(
                "with kp = {kp:.4} and ki = {ki:.4} the amplitude loop τs³ + s² + g·kp·s + g·ki \
                 (τ = {tau:.4} s, g = {g:.4} 1/s) is unstable: it needs g·kp > 0, g·ki ≥ 0 and \
                 kp > τ·ki; the proposal is kp = {:.4}, ki = {:.4}",
                proposed.0, proposed.1
            )
        });
        Ok(Controller {
            y_amplitude_set_m: y,
            acts_on: what,
            field: field.name,
            kp,
            ki,
            gains_proposed: self.gains_given() == (false, false),
            reference,
            range,
            growth_slope_per_s: g,
            filter_s: tau,
            frequency_hz: f,
            loop_stable: stable,
            loop_note: note,
        })
    }

    fn gains_given(&self) -> (bool, bool) {
        let ControllerOptions::Stroke { kp, ki, .. } = self;
        (kp.is_some(), ki.is_some())
    }
}

/// The controller's own states: the error's integral, the piston's mean through two filters and
/// its squared deviation through two.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Estimator {
    pub integral: f64,
    pub mean: [f64; 2],
    pub square: [f64; 2],
}

/// What the controller does at one state: the actuator's value and its states' derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action {
    pub value: f64,
    pub d: Estimator,
}

impl Controller {
    /// The amplitude estimate from the estimator's states, m.
    pub fn amplitude(&self, s: &Estimator) -> f64 {
        (2.0 * s.square[1]).max(0.0).sqrt()
    }

    /// The actuator at piston position `y` with the estimator at `s`; the integral stops while
    /// the actuator is held at a limit and the error pushes it further (no wind-up).
    pub fn act(&self, y: f64, s: &Estimator) -> Action {
        let set = self.y_amplitude_set_m;
        let e = (set - self.amplitude(s)) / set;
        let raw = self.reference * (self.kp * e + self.ki * s.integral).exp();
        let (lo, hi) = self.range;
        let value = raw.clamp(lo, hi);
        let pushing_out = (raw >= hi && self.ki * e > 0.0) || (raw <= lo && self.ki * e < 0.0);
        let period = 1.0 / self.frequency_hz;
        let (t_mean, t_square) = (MEAN_CYCLES * period, 0.5 * self.filter_s);
        let dev = y - s.mean[1];
        Action {
            value,
            d: Estimator {
                integral: if pushing_out { 0.0 } else { e },
                mean: [(y - s.mean[0]) / t_mean, (s.mean[0] - s.mean[1]) / t_mean],
                square: [
                    (dev * dev - s.square[0]) / t_square,
                    (s.square[0] - s.square[1]) / t_square,
                ],
            },
        }
    }
}

/// How the run held its stroke.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct ControlReport {
    pub y_amplitude_set_m: f64,
    /// The last cycle within `SETTLED_REL` of the set point, its cycles over the last
    /// `STEADY_WINDOW_S` within `STEADY_REL` of each other.
    pub settled: bool,
    /// From the last T_h step (or the start) to the first cycle after which every cycle stays
    /// within `SETTLED_REL`, s; null when the run does not settle.
    pub settling_time_s: Option<f64>,
    /// (last cycle's amplitude − set point) / set point.
    pub error_rel: f64,
    /// (largest − smallest) / set point of the cycles over the last second.
    pub variation_rel: f64,
    pub actuator: Actuator,
}
impl_finite!(ControlReport {
    y_amplitude_set_m,
    settling_time_s,
    error_rel,
    variation_rel,
    actuator
});

#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Actuator {
    pub field: String,
    pub initial: f64,
    pub r#final: f64,
}
impl_finite!(Actuator { initial, r#final });

/// The report of a run from its cycles' amplitudes `(time, amplitude)` (one per piston maximum),
/// the actuator's first and last values, and the time of the last disturbance.
pub fn report(
    c: &Controller,
    cycles: &[(f64, f64)],
    actuator: (f64, f64),
    disturbed_at: f64,
    ended_at: f64,
) -> ControlReport {
    let set = c.y_amplitude_set_m;
    let rel = |a: f64| (a - set) / set;
    let last = cycles.last().map_or(0.0, |c| c.1);
    let window: Vec<f64> = cycles
        .iter()
        .filter(|(t, _)| *t >= ended_at - STEADY_WINDOW_S)
        .map(|c| c.1)
        .collect();
    let variation = if window.len() >= 2 {
        let (lo, hi) = window
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), a| {
                (lo.min(*a), hi.max(*a))
            });
        (hi - lo) / set
    } else {
        f64::INFINITY
    };
    let error = rel(last);
    let settled = !cycles.is_empty() && error.abs() <= SETTLED_REL && variation <= STEADY_REL;
    // The first cycle after the disturbance from which on every cycle stays in the band.
    let after: Vec<&(f64, f64)> = cycles.iter().filter(|(t, _)| *t >= disturbed_at).collect();
    let entered = after
        .iter()
        .rposition(|(_, a)| rel(*a).abs() > SETTLED_REL)
        .map_or(0, |k| k + 1);
    // None when the last cycle is out of the band.
    let entered = after.get(entered);
    ControlReport {
        y_amplitude_set_m: set,
        settled,
        settling_time_s: entered
            .filter(|_| settled)
            .map(|(t, _)| (t - disturbed_at).max(0.0)),
        error_rel: error,
        variation_rel: if variation.is_finite() {
            variation
        } else {
            1.0
        },
        actuator: Actuator {
            field: c.acts_on.clone(),
            initial: actuator.0,
            r#final: actuator.1,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_amplitude_loop_is_stable_where_its_routh_column_is_positive() {
        // τs³ + s² + a·s + b with τ = 0.1, b = 10: a − τb = a − 1.
        assert!(amplitude_loop_stable(0.1, 2.0, 10.0));
        assert!(
            !amplitude_loop_stable(0.1, 1.0, 10.0),
            "a = τb: a pair on the axis"
        );
        assert!(!amplitude_loop_stable(0.1, 0.5, 10.0));
        assert!(!amplitude_loop_stable(0.0, 2.0, 10.0), "τ = 0");
        assert!(!amplitude_loop_stable(-0.1, 2.0, 10.0));
        assert!(
            !amplitude_loop_stable(0.1, 2.0, -10.0),
            "b < 0: a root on the right"
        );
        // Without the integral: τs² + s + a.
        assert!(amplitude_loop_stable(0.1, 1.0, 0.0));
        assert!(
            !amplitude_loop_stable(0.1, 0.0, 0.0),
            "a = 0: a root at zero"
        );
        assert!(!amplitude_loop_stable(0.1, -1.0, 0.0));
        assert!(!amplitude_loop_stable(0.0, 1.0, 0.0));
    }

    fn controller(reference: f64, range: (f64, f64)) -> Controller {
        Controller {
            y_amplitude_set_m: 0.003,
            acts_on: "load.motor_constant_n_per_a".into(),
            field: "motor_constant_n_per_a",
            kp: 2.0,
            ki: 0.5,
            gains_proposed: false,
            reference,
            range,
            growth_slope_per_s: 1.0,
            filter_s: 0.2,
            frequency_hz: 10.0,
            loop_stable: true,
            loop_note: None,
        }
    }

    /// The estimator with amplitude `a` (its filtered variance a²/2) and the integral `i`.
    fn estimator(a: f64, i: f64) -> Estimator {
        Estimator {
            integral: i,
            mean: [0.001, 0.0005],
            square: [3e-6, 0.5 * a * a],
        }
    }

    #[test]
    fn the_actuator_is_the_reference_times_the_exponential_of_the_pi_law_within_its_range() {
        let y = 0.0025;
        // A at 2 mm against 3 mm: e = 1/3.
        let c = controller(4.0, (0.1, 20.0));
        let act = c.act(y, &estimator(0.002, 0.1));
        let e = 1.0 / 3.0;
        let raw = 4.0 * (2.0 * e + 0.5 * 0.1_f64).exp();
        assert!((act.value / raw - 1.0).abs() < 1e-12, "{} {raw}", act.value);
        assert!((act.d.integral - e).abs() < 1e-12);
        // The filters: the mean's two of 4 cycles (0.4 s at 10 Hz), the square's two of τ/2.
        let (t_mean, t_square) = (0.4, 0.1);
        let dev = y - 0.0005;
        let want = [
            (y - 0.001) / t_mean,
            (0.001 - 0.0005) / t_mean,
            (dev * dev - 3e-6) / t_square,
            (3e-6 - 2e-6) / t_square,
        ];
        let got = [
            act.d.mean[0],
            act.d.mean[1],
            act.d.square[0],
            act.d.square[1],
        ];
        for (g, w) in got.iter().zip(want) {
            assert!((g / w - 1.0).abs() < 1e-12, "{got:?} against {want:?}");
        }
    }

    #[test]
    fn the_integral_stops_while_the_actuator_is_held_at_a_limit_the_error_pushes_past() {
        let y = 0.0;
        // Above the top (8.2 against 5) with the error pushing up: held, the integral stopped.
        let c = controller(4.0, (0.1, 5.0));
        let act = c.act(y, &estimator(0.002, 0.1));
        assert_eq!(act.value, 5.0);
        assert_eq!(act.d.integral, 0.0);
        // Above the top but the error pulling down (the integral holds it up): it integrates.
        let act = c.act(y, &estimator(0.0036, 2.0));
        let e = (0.003 - 0.0036) / 0.003;
        assert!(4.0 * (2.0 * e + 0.5 * 2.0_f64).exp() > 5.0);
        assert_eq!(act.value, 5.0);
        assert!((act.d.integral - e).abs() < 1e-12, "{}", act.d.integral);
        // Below the floor with the error pushing down: held, stopped.
        let c = controller(0.2, (0.1, 5.0));
        let act = c.act(y, &estimator(0.009, 0.1));
        assert_eq!(act.value, 0.1);
        assert_eq!(act.d.integral, 0.0);
        // Below the floor, the error pushing down less strongly than ki is large (ki·e < 0
        // although ki + e > 0): still held and stopped.
        let act = c.act(y, &estimator(0.0036, -2.0));
        assert!(0.2 * (2.0 * -0.2 + 0.5 * -2.0_f64).exp() < 0.1);
        assert_eq!(act.value, 0.1);
        assert_eq!(act.d.integral, 0.0);
        // Below the floor but the error pushing up (the integral holds it down): it integrates.
        let act = c.act(y, &estimator(0.002, -4.0));
        assert_eq!(act.value, 0.1);
        assert!((act.d.integral - 1.0 / 3.0).abs() < 1e-12);
    }

    /// Cycles every 0.1 s from 0 to 20 s: `a(t)` each.
    fn cycles(a: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
        (0..=200)
            .map(|k| (k as f64 * 0.1, a(k as f64 * 0.1)))
            .collect()
    }

    #[test]
    fn the_report_times_the_settling_from_the_step_and_judges_the_last_second() {
        let c = controller(4.0, (0.1, 20.0));
        let set = 0.003;
        // Knocked 10 % out at the step at 8 s, back in the band from 10.05 s on (the cycle at
        // 10.1 s), alternating 0.2 % apart over the last second.
        let run = cycles(|t| {
            set * if (8.0..10.05).contains(&t) {
                1.1
            } else if (t * 10.0).round() as i64 % 2 == 0 {
                1.0
            } else {
                1.002
            }
        });
        let r = report(&c, &run, (4.0, 6.0), 8.0, 20.0);
        assert!(r.settled);
        let settling = r.settling_time_s.unwrap();
        assert!((settling - 2.1).abs() < 1e-9, "{settling}");
        assert!(r.error_rel.abs() < 1e-12, "{}", r.error_rel);
        assert!(
            (r.variation_rel - 0.002).abs() < 1e-9,
            "{}",
            r.variation_rel
        );
        assert_eq!(r.actuator.field, "load.motor_constant_n_per_a");
        assert_eq!((r.actuator.initial, r.actuator.r#final), (4.0, 6.0));
        // Never disturbed (the step at 0): in the band from 10.1 s all the same.
        let r = report(&c, &run, (4.0, 6.0), 0.0, 20.0);
        assert!((r.settling_time_s.unwrap() - 10.1).abs() < 1e-9);
        // The last cycle 3 % out: not settled, and no settling time.
        let off = cycles(|t| set * if t > 19.95 { 1.03 } else { 1.0 });
        let r = report(&c, &off, (4.0, 6.0), 8.0, 20.0);
        assert!(!r.settled);
        assert!(r.settling_time_s.is_none());
        assert!((r.error_rel - 0.03).abs() < 1e-9);
        // In the band but varying 1.5 % over the last second: not steady, so not settled.
        let wobbly = cycles(|t| {
            set * if (t * 10.0).round() as i64 % 2 == 0 {
                0.99
            } else {
                1.005
            }
        });
        let r = report(&c, &wobbly, (4.0, 6.0), 8.0, 20.0);
        assert!(!r.settled);
        assert!(r.settling_time_s.is_none());
        assert!((r.variation_rel - 0.015).abs() < 1e-9);
        // Fewer than two cycles in the last second: the variation is unknown, reported as 1.
        let sparse = [(5.0, set), (19.5, set)];
        let r = report(&c, &sparse, (4.0, 6.0), 0.0, 20.0);
        assert!(!r.settled);
        assert_eq!(r.variation_rel, 1.0);
        // No cycle at all.
        let r = report(&c, &[], (4.0, 6.0), 0.0, 20.0);
        assert!(!r.settled);
        assert_eq!(r.error_rel, -1.0);
    }
}
