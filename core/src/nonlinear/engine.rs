//! The nonlinear engine: eqs. (5), (6) with the isothermal Schmidt pressure of eq. (7) (eq. (8)
//! when the dead volumes are zero), stiff damped end stops, and the load on the piston — the
//! same `Load` the linear model takes (a damper, a linear alternator with its coil and an
//! optional tuning capacitor, a spring-coupled mass) with its own states — optionally moved by a
//! stroke controller, and steps of the hot side's temperature during the run.

use serde::{Deserialize, Serialize};
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use nalgebra::DMatrix;
use std::f64::consts::PI;

use super::control::{Action, Controller, ControllerOptions, Estimator};
use crate::analysis::{AnalysisError, Pole, poles};
use crate::impl_finite;
use crate::model::load::{Circuit, Coupled, Parts};
use crate::model::{FieldError, Load, ParamName, Params};
use crate::numeric::{C64, Stop, tolerance};

/// Default stop position as a fraction of the travel that would close a gas space.
const STOP_FRACTION: f64 = 0.45;
/// Default stop stiffness as a multiple of the stiffer mechanical spring.
const STOP_STIFFNESS_FACTOR: f64 = 100.0;
/// Default damping ratio of the stops (each mass against its stop spring).
const STOP_DAMPING_RATIO: f64 = 0.2;
/// Default initial displacer displacement as a fraction of its stop.
const X0_FRACTION: f64 = 1e-3;
/// The shortest default run, s.
pub const DEFAULT_DURATION_S: f64 = 2.0;
/// The longest default run, s.
const DEFAULT_DURATION_MAX_S: f64 = 20.0;
/// Cycles a default run adds after the linear model says the stops are reached, or growth
/// e-folding times where those are longer (near the stall the cycle settles as slowly as it grew).
const SETTLE_CYCLES: f64 = 15.0;
const SETTLE_EFOLDS: f64 = 5.0;
pub const MAX_DURATION_S: f64 = 60.0;
pub const DEFAULT_SAMPLES: usize = 2000;
pub const MIN_SAMPLES: usize = 2;
pub const MAX_SAMPLES: usize = 20_000;
/// The most steps of T_h one run takes.
pub const MAX_T_H_STEPS: usize = 16;

/// The simulation options as the page shows them: field, label, SI unit, the unit shown and the
/// factor from SI to it (the load's fields come with its kinds).
pub const SIM_FIELDS: [(&str, &str, &str, &str, f64); 9] = [
    ("duration_s", "Engine time", "s", "s", 1.0),
    ("x_stop_m", "Displacer stop |x|", "m", "mm", 1e3),
    ("y_stop_m", "Piston stop |y|", "m", "mm", 1e3),
    (
        "stop_stiffness_n_per_m",
        "Stop stiffness",
        "N/m",
        "kN/m",
        1e-3,
    ),
    ("stop_damping_ratio", "Stop damping ratio", "", "", 1.0),
    ("x0_m", "Initial displacer offset", "m", "mm", 1e3),
    ("v_c", "Cold dead volume V_c", "m³", "cm³", 1e6),
    ("v_r", "Regenerator volume V_r", "m³", "cm³", 1e6),
    ("v_e", "Hot dead volume V_e", "m³", "cm³", 1e6),
];

/// The alternator as requests before the shared load wrote it (`sim.alternator`): read so that
/// old saved views and links keep opening, and turned into a `Load::Alternator` with the whole
/// resistance as the load (R_c = 0, R_l = R).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct LegacyAlternator {
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
    pub motor_constant_n_per_a: f64,
    #[cfg_attr(feature = "openapi", schema(minimum = 0))]
    pub resistance_ohm: f64,
    #[cfg_attr(feature = "openapi", schema(minimum = 0))]
    #[serde(default)]
    pub inductance_h: f64,
}

/// A step of the hot side's temperature during a run: from `at_s` on, T_h is `t_h` (the gas
/// inventory stays: the mean pressure moves with it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct ThStep {
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
    pub at_s: f64,
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
    pub t_h: f64,
}
impl_finite!(ThStep { at_s, t_h });

/// What the nonlinear model adds to the 14 parameters and the load. Every field may be left out.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct SimOptions {
    /// Cold-side dead volume V_c of eq. (7), m³ (default 0).
    #[cfg_attr(feature = "openapi", schema(minimum = 0))]
    pub v_c: f64,
    /// Regenerator volume V_r of eq. (7), m³ (default 0).
    #[cfg_attr(feature = "openapi", schema(minimum = 0))]
    pub v_r: f64,
    /// Hot-side dead volume V_e of eq. (7), m³ (default 0).
    #[cfg_attr(feature = "openapi", schema(minimum = 0))]
    pub v_e: f64,
    /// Deprecated: the load damping before the shared `load` (read as `{"kind": "damper"}`).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "openapi", schema(minimum = 0))]
    pub b_load: Option<f64>,
    /// Deprecated: the alternator before the shared `load` (read as `{"kind": "alternator"}`
    /// with R_c = 0 and R_l = its resistance).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alternator: Option<LegacyAlternator>,
    /// Displacer end stop |x| at which contact starts, m (default 0.45 of the travel that would
    /// close a gas space).
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
    pub x_stop_m: Option<f64>,
    /// Piston end stop |y|, m (same default).
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
    pub y_stop_m: Option<f64>,
    /// Stiffness of the stops, N/m (default 100 × the stiffer of k_d, k_p).
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
    pub stop_stiffness_n_per_m: Option<f64>,
    /// Damping ratio of each mass on its stop (default 0.2).
    #[cfg_attr(feature = "openapi", schema(minimum = 0, maximum = 10))]
    pub stop_damping_ratio: Option<f64>,
    /// Initial displacer displacement, m (default 0.001 of its stop).
    pub x0_m: Option<f64>,
    /// Engine time simulated, s (at most 60; default: long enough for the linear model's growth
    /// to reach the stops, plus 15 cycles or 5 growth times, from 2 to 20 s, and past the last
    /// T_h step by as much again).
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0, maximum = 60))]
    pub duration_s: Option<f64>,
    /// Output samples, evenly spaced (default 2000, 2 to 20000).
    #[cfg_attr(feature = "openapi", schema(minimum = 2, maximum = 20000))]
    pub samples: Option<usize>,
    /// A stroke controller on a load field.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controller: Option<ControllerOptions>,
    /// Steps of T_h during the run, in time order (at most 16).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    #[cfg_attr(feature = "openapi", schema(max_items = 16))]
    pub t_h_steps: Vec<ThStep>,
}

/// The options with every default filled in and every value checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct SimConfig {
    pub v_c: f64,
    pub v_r: f64,
    pub v_e: f64,
    pub load: Load,
    pub x_stop_m: f64,
    pub y_stop_m: f64,
    pub stop_stiffness_n_per_m: f64,
    pub stop_damping_ratio: f64,
    pub x0_m: f64,
    pub duration_s: f64,
    pub samples: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controller: Option<Controller>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub t_h_steps: Vec<ThStep>,
}

impl_finite!(SimConfig {
    v_c,
    v_r,
    v_e,
    x_stop_m,
    y_stop_m,
    stop_stiffness_n_per_m,
    stop_damping_ratio,
    x0_m,
    duration_s,
    samples,
    controller,
    t_h_steps
});

/// The end stops' default |x| and |y|: 0.45 of the travel that would close a gas space, m (the
/// stroke the linear model's power is given for when none is asked).
pub fn default_stop_m(p: &Params) -> f64 {
    let hot_travel = p.v_h0 / p.a;
    let cold_travel = p.v_k0 / (p.a - p.a_r);
    STOP_FRACTION * hot_travel.min(cold_travel)
}

impl SimOptions {
    /// The load the request means: `load` itself, or — for a request written before the load
    /// was shared — its `sim.b_load` (a damper) or `sim.alternator` (R_c = 0, R_l = R). With
    /// both old fields the alternator is the load and the damper joins the piston's own damping
    /// b_p (the same machine; its power then counts as friction): the parameters to use are
    /// returned beside it. Old fields beside a `load` are refused, naming them.
    pub fn migrate(&self, p: &Params, load: &Load) -> Result<(Params, Load), AnalysisError> {
        let old_damper = self.b_load.filter(|b| *b != 0.0);
        let old = |name: &str, v: f64| {
            AnalysisError::invalid(vec![FieldError::new(
                format!("sim.{name}"),
                v,
                "is where requests before the shared load put it: give the load as `load` alone",
            )])
        };
        if !load.is_none() {
            if let Some(b) = self.b_load {
                return Err(old("b_load", b));
            }
            if let Some(a) = self.alternator {
                return Err(old("alternator", a.resistance_ohm));
            }
            return Ok((*p, *load));
        }
        let check = |l: Load, field: &str| -> Result<Load, AnalysisError> {
            match l.problems().into_iter().next() {
                Some(e) => Err(AnalysisError::invalid(vec![FieldError::new(
                    format!("sim.{field}"),
                    e.value,
                    e.reason,
                )])),
                None => Ok(l),
            }
        };
        let damper = |b: f64| check(Load::Damper { b_load: b }, "b_load");
        Ok(match (old_damper, self.alternator) {
            (None, None) => (*p, Load::None),
            (Some(b), None) => (*p, damper(b)?),
            (b, Some(a)) => {
                if let Some(b) = b {
                    damper(b)?;
                }
                let alt = check(
                    Load::Alternator {
                        motor_constant_n_per_a: a.motor_constant_n_per_a,
                        coil_resistance_ohm: 0.0,
                        inductance_h: a.inductance_h,
                        load_resistance_ohm: a.resistance_ohm,
                        capacitance_f: None,
                    },
                    "alternator",
                )?;
                let p = match b {
                    Some(b) => p.with(ParamName::BP, p.b_p + b)?,
                    None => *p,
                };
                (p, alt)
            }
        })
    }

    /// `migrate`, then `resolve`: the parameters to simulate and the configuration.
    pub fn resolve_with(
        &self,
        p: &Params,
        load: &Load,
    ) -> Result<(Params, SimConfig), AnalysisError> {
        let (p, load) = self.migrate(p, load)?;
        Ok((p, self.resolve(&p, &load)?))
    }

    /// Fills in the defaults for `p` with `load` (already migrated) and checks everything,
    /// naming each bad field as `sim.<name>`.
    pub fn resolve(&self, p: &Params, load: &Load) -> Result<SimConfig, AnalysisError> {
        let mut bad = Vec::new();
        fn check(bad: &mut Vec<FieldError>, name: &str, v: f64, ok: bool, reason: &str) {
            if !v.is_finite() {
                bad.push(FieldError::new(format!("sim.{name}"), v, "must be finite"));
            } else if !ok {
                bad.push(FieldError::new(format!("sim.{name}"), v, reason));
            }
        }
        for (name, v) in [("v_c", self.v_c), ("v_r", self.v_r), ("v_e", self.v_e)] {
            check(&mut bad, name, v, v >= 0.0, "must be zero or positive");
        }
        let hot_travel = p.v_h0 / p.a;
        let cold_travel = p.v_k0 / (p.a - p.a_r);
        let default_stop = default_stop_m(p);
        let x_stop = self.x_stop_m.unwrap_or(default_stop);
        check(
            &mut bad,
            "x_stop_m",
            x_stop,
            x_stop > 0.0 && x_stop < hot_travel,
            &format!(
                "must lie between 0 and V_h0/A = {hot_travel:.6} m, where the hot space closes"
            ),
        );
        let y_stop = self.y_stop_m.unwrap_or(default_stop);
        check(
            &mut bad,
            "y_stop_m",
            y_stop,
            y_stop > 0.0 && x_stop + y_stop < cold_travel,
            &format!(
                "must be positive with x_stop_m + y_stop_m below V_k0/(A − A_r) = {cold_travel:.6} m, \
                 where the cold space closes"
            ),
        );
        let k_stop = match self.stop_stiffness_n_per_m {
            Some(k) => {
                check(
                    &mut bad,
                    "stop_stiffness_n_per_m",
                    k,
                    k > 0.0,
                    "must be positive",
                );
                k
            }
            None => {
                // A multiple of the engine's springs, which overflows for springs near the
                // largest double: named as the default it is, not "must be finite" of a value
                // nobody sent.
                let k = STOP_STIFFNESS_FACTOR * p.k_d.max(p.k_p).max(1.0);
                if !k.is_finite() {
                    bad.push(FieldError::new(
                        "sim.stop_stiffness_n_per_m",
                        k,
                        format!(
                            "is by default {STOP_STIFFNESS_FACTOR} × the larger of k_d and k_p, \
                             which overflows for these springs: give it"
                        ),
                    ));
                }
                k
            }
        };
        let zeta = self.stop_damping_ratio.unwrap_or(STOP_DAMPING_RATIO);
        check(
            &mut bad,
            "stop_damping_ratio",
            zeta,
            (0.0..=10.0).contains(&zeta),
            "must be from 0 to 10",
        );
        let x0 = self.x0_m.unwrap_or(X0_FRACTION * x_stop);
        check(
            &mut bad,
            "x0_m",
            x0,
            x0 != 0.0 && x0.abs() <= x_stop,
            "must be non-zero and within the displacer's stop",
        );
        // Given, or sized once everything else is known (below): a placeholder to check.
        let duration = self.duration_s.unwrap_or(DEFAULT_DURATION_S);
        check(
            &mut bad,
            "duration_s",
            duration,
            duration > 0.0 && duration <= MAX_DURATION_S,
            &format!("must be above 0 and at most {MAX_DURATION_S} s"),
        );
        let samples = self.samples.unwrap_or(DEFAULT_SAMPLES);
        if !(MIN_SAMPLES..=MAX_SAMPLES).contains(&samples) {
            bad.push(FieldError::new(
                "sim.samples",
                samples as f64,
                format!("must be a whole number from {MIN_SAMPLES} to {MAX_SAMPLES}"),
            ));
        }
        bad.extend(load.problems());
        bad.extend(self.step_problems(p, duration));
        if bad.is_empty()
            && let Some(c) = &self.controller
            && let Err(errs) = c.resolve(p, load, y_stop)
        {
            bad.extend(errs);
        }
        AnalysisError::unless_any(bad)?;
        let controller = match &self.controller {
            Some(c) => Some(c.resolve(p, load, y_stop).map_err(AnalysisError::invalid)?),
            None => None,
        };
        let mut config = SimConfig {
            v_c: self.v_c,
            v_r: self.v_r,
            v_e: self.v_e,
            load: *load,
            x_stop_m: x_stop,
            y_stop_m: y_stop,
            stop_stiffness_n_per_m: k_stop,
            stop_damping_ratio: zeta,
            x0_m: x0,
            duration_s: duration,
            samples,
            controller,
            t_h_steps: self.t_h_steps.clone(),
        };
        if self.duration_s.is_none() {
            let own = default_duration(&Engine::new(p, config.clone()));
            config.duration_s = match self.t_h_steps.last() {
                Some(last) => (last.at_s + own).min(MAX_DURATION_S),
                None => own,
            };
        }
        Ok(config)
    }

    /// The T_h steps' problems: in time order inside the run (`duration`; a run of default
    /// length grows past the last step), each temperature one the parameters accept.
    fn step_problems(&self, p: &Params, duration: f64) -> Vec<FieldError> {
        let mut bad = Vec::new();
        if self.t_h_steps.len() > MAX_T_H_STEPS {
            bad.push(FieldError::new(
                "sim.t_h_steps",
                self.t_h_steps.len() as f64,
                format!("at most {MAX_T_H_STEPS} steps"),
            ));
        }
        let end = if self.duration_s.is_some() {
            duration
        } else {
            MAX_DURATION_S
        };
        let mut after = 0.0;
        for (k, step) in self.t_h_steps.iter().enumerate() {
            if !(step.at_s.is_finite() && step.at_s > after && step.at_s < end) {
                bad.push(FieldError::new(
                    format!("sim.t_h_steps[{k}].at_s"),
                    step.at_s,
                    format!(
                        "must lie after the step before it (or 0) and before the run's end, {end} s"
                    ),
                ));
            }
            after = if step.at_s.is_finite() {
                step.at_s
            } else {
                after
            };
            if let Err(e) = p.with(ParamName::TH, step.t_h) {
                bad.extend(e.0.into_iter().map(|e| {
                    FieldError::new(format!("sim.t_h_steps[{k}].t_h"), step.t_h, e.reason)
                }));
            }
        }
        bad
    }
}

/// How long a run needs by default: the time for the engine's own linearization (dead volumes,
/// load and alternator included: the model that is simulated) to grow from `x0` to the stop, plus
/// `SETTLE_CYCLES` cycles or `SETTLE_EFOLDS` growth times, within [DEFAULT_DURATION_S,
/// DEFAULT_DURATION_MAX_S]; a stalled or unresolvable engine gets the minimum.
fn default_duration(e: &Engine) -> f64 {
    let c = &e.c;
    let estimate = linearize(e).ok().and_then(|lin| {
        let (g, f) = (lin.growth_rate_per_s, lin.frequency_hz);
        (g > 0.0 && f > 0.0 && c.x0_m != 0.0).then(|| {
            (c.x_stop_m / c.x0_m.abs()).ln() / g + (SETTLE_CYCLES / f).max(SETTLE_EFOLDS / g)
        })
    });
    estimate
        .filter(|t| t.is_finite())
        .unwrap_or(DEFAULT_DURATION_S)
        .clamp(DEFAULT_DURATION_S, DEFAULT_DURATION_MAX_S)
}

/// Index of each state in the integrated vector: positions and velocities; the load's two states
/// (an alternator's current and its capacitor's charge, a coupled mass's position and velocity);
/// the stroke controller's error integral and amplitude estimator; and three energy
/// accumulators (work done by the gas, energy into the load, energy lost to friction, the coil's
/// resistance and the stops), so that per-cycle energies come out of the integrator itself.
pub mod ix {
    pub const X: usize = 0;
    pub const VX: usize = 1;
    pub const Y: usize = 2;
    pub const VY: usize = 3;
    pub const L1: usize = 4;
    pub const L2: usize = 5;
    /// The controller's error integral, the piston's mean through two filters and its squared
    /// deviation through two.
    pub const CI: usize = 6;
    pub const CM: [usize; 2] = [7, 8];
    pub const CS: [usize; 2] = [9, 10];
    pub const W_GAS: usize = 11;
    pub const E_LOAD: usize = 12;
    pub const E_LOSS: usize = 13;
}
pub const N: usize = 14;
pub type State = [f64; N];

/// The load's part of the derivatives at one state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LoadTerms {
    /// The load's force on the piston, N.
    pub force: f64,
    pub d1: f64,
    pub d2: f64,
    /// Power into the load and lost on the way (the coil's resistance), W.
    pub load_w: f64,
    pub lost_w: f64,
}

/// What one evaluation of the model gives besides the derivatives.
#[derive(Debug, Clone, Copy)]
pub struct Point {
    pub pressure_pa: f64,
    /// Total gas volume, m³.
    pub volume_m3: f64,
    /// Both gas spaces are open (the stops held).
    pub volumes_open: bool,
}

/// The nonlinear model of one parameter set and configuration.
#[derive(Debug, Clone)]
pub struct Engine {
    pub p: Params,
    pub c: SimConfig,
    /// Gas inventory mR from eq. (7) at x = y = 0 and P = P0.
    mr: f64,
    /// The regenerator's term of eq. (7), V_r ln(T_h/T_k) / (T_h − T_k), m³/K.
    regen: f64,
    c_stop_x: f64,
    c_stop_y: f64,
    /// The load by its symbols.
    parts: Parts,
    /// The host's request to stop: the integrator checks it at every sample.
    pub stop: Stop,
}

impl Engine {
    pub fn new(p: &Params, c: SimConfig) -> Self {
        // ln(T_h/T_k)/(T_h − T_k) = ln(1+u)/(u T_k), u = (T_h − T_k)/T_k, which is 1/T_k at u = 0.
        let u = (p.t_h - p.t_k) / p.t_k;
        let log_mean = if u.abs() < tolerance::LOG_MEAN_LIMIT_BELOW {
            1.0
        } else {
            u.ln_1p() / u
        };
        let regen = c.v_r * log_mean / p.t_k;
        let s0 = (c.v_c + p.v_k0) / p.t_k + regen + (p.v_h0 + c.v_e) / p.t_h;
        let k = c.stop_stiffness_n_per_m;
        let z = c.stop_damping_ratio;
        Engine {
            p: *p,
            parts: c.load.parts(),
            c,
            mr: p.p0 * s0,
            regen,
            c_stop_x: 2.0 * z * (k * p.m_d).sqrt(),
            c_stop_y: 2.0 * z * (k * p.m_p).sqrt(),
            stop: Stop::never(),
        }
    }

    /// The same engine (its gas inventory kept) with the hot side at `t_h`: a step of T_h
    /// during a run.
    pub fn stepped(&self, t_h: f64) -> Result<Engine, AnalysisError> {
        let p = self.p.with(ParamName::TH, t_h)?;
        let mut e = Engine::new(&p, self.c.clone());
        e.mr = self.mr;
        e.stop = self.stop.clone();
        Ok(e)
    }

    /// The engine of each stretch of the run between T_h steps, with the time it starts.
    pub fn stretches(&self) -> Result<Vec<(f64, Engine)>, AnalysisError> {
        let mut out = vec![(0.0, self.clone())];
        for step in &self.c.t_h_steps {
            out.push((step.at_s, self.stepped(step.t_h)?));
        }
        Ok(out)
    }

    /// The same engine, its runs given up once `stop` is requested.
    pub fn until(mut self, stop: &Stop) -> Self {
        self.stop = stop.clone();
        self
    }

    /// Eq. (7) with eqs. (10), (11). A closed gas space is floored at a millionth of its
    /// equilibrium volume so a trial step that overshoots stays finite (the run reports it).
    pub fn point(&self, x: f64, y: f64) -> Point {
        let p = &self.p;
        let v_h = p.v_h0 - p.a * x;
        let v_k = p.v_k0 + (p.a - p.a_r) * (x - y);
        let open = v_h > 0.0 && v_k > 0.0;
        let floor = tolerance::CLOSED_VOLUME_FLOOR;
        let (v_h, v_k) = (v_h.max(floor * p.v_h0), v_k.max(floor * p.v_k0));
        let s = (self.c.v_c + v_k) / p.t_k + self.regen + (v_h + self.c.v_e) / p.t_h;
        Point {
            pressure_pa: self.mr / s,
            volume_m3: v_h + v_k + self.c.v_c + self.c.v_r + self.c.v_e,
            volumes_open: open,
        }
    }

    /// The end stops' forces on the displacer and the piston at positions and velocities.
    pub fn stop_forces(&self, x: f64, vx: f64, y: f64, vy: f64) -> (f64, f64) {
        let k = self.c.stop_stiffness_n_per_m;
        (
            stop_force(x, vx, self.c.x_stop_m, k, self.c_stop_x),
            stop_force(y, vy, self.c.y_stop_m, k, self.c_stop_y),
        )
    }

    /// The stops' stiffness and their dampings on the displacer and the piston (N/m, N·s/m).
    pub fn stop_constants(&self) -> (f64, f64, f64) {
        (self.c.stop_stiffness_n_per_m, self.c_stop_x, self.c_stop_y)
    }

    /// ∂P/∂x and ∂P/∂y of eq. (7) at rest (dead volumes included), Pa/m: eq. (12) for this gas.
    pub fn pressure_slopes(&self) -> (f64, f64) {
        let p = &self.p;
        // P = mR/S with S the bracket of eq. (7); S = mR/P0 at rest.
        let (ds_dx, ds_dy) = ((p.a - p.a_r) / p.t_k - p.a / p.t_h, -(p.a - p.a_r) / p.t_k);
        let k = -p.p0 * p.p0 / self.mr;
        (k * ds_dx, k * ds_dy)
    }

    /// The pressure of eq. (7) at (x, y) with its gradient ∂P/∂x, ∂P/∂y, Pa and Pa/m (a volume
    /// held at its floor, as `point` holds it, does not move with x or y).
    pub fn pressure_gradient(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let p = &self.p;
        let a_p = p.a - p.a_r;
        let v_h = p.v_h0 - p.a * x;
        let v_k = p.v_k0 + a_p * (x - y);
        let floor = tolerance::CLOSED_VOLUME_FLOOR;
        let (h_free, k_free) = (v_h > floor * p.v_h0, v_k > floor * p.v_k0);
        let (v_h, v_k) = (v_h.max(floor * p.v_h0), v_k.max(floor * p.v_k0));
        let s = (self.c.v_c + v_k) / p.t_k + self.regen + (v_h + self.c.v_e) / p.t_h;
        let pr = self.mr / s;
        // ∂S/∂x, ∂S/∂y of the bracket S; ∂P = −P²/mR · ∂S.
        let dk = if k_free { a_p / p.t_k } else { 0.0 };
        let dh = if h_free { -p.a / p.t_h } else { 0.0 };
        let k = -pr * pr / self.mr;
        (pr, k * (dk + dh), -k * dk)
    }

    /// The controller's action at state `s` (none without a controller).
    pub fn action(&self, s: &State) -> Option<Action> {
        let c = self.c.controller.as_ref()?;
        Some(c.act(s[ix::Y], &estimator(s)))
    }

    /// The controller's estimate of the piston's amplitude at state `s`, m.
    pub fn stroke_estimate(&self, s: &State) -> Option<f64> {
        Some(self.c.controller.as_ref()?.amplitude(&estimator(s)))
    }

    /// The load at state `s`: as configured, or with the controller's field where it moves it.
    pub fn load_at(&self, s: &State) -> Parts {
        match (&self.c.controller, self.action(s)) {
            (Some(c), Some(a)) => self.parts.with(c.field, a.value),
            _ => self.parts,
        }
    }

    /// The load's force, state derivatives and powers at state `s`.
    pub fn load_terms(&self, s: &State) -> LoadTerms {
        let (y, vy, l1, l2) = (s[ix::Y], s[ix::VY], s[ix::L1], s[ix::L2]);
        match self.load_at(s) {
            Parts::None => LoadTerms::default(),
            Parts::Damper(b) => LoadTerms {
                force: -b * vy,
                load_w: b * vy * vy,
                ..LoadTerms::default()
            },
            Parts::Alternator(Circuit { k, r_c, l, r_l, c }) => {
                // L di/dt + (R_c + R_l) i + q/C = K ẏ, dq/dt = i; without inductance the current
                // follows from the same equation at each instant.
                let r = r_c + r_l;
                let on_c = c.map_or(0.0, |c| l2 / c);
                let i = if l > 0.0 { l1 } else { (k * vy - on_c) / r };
                LoadTerms {
                    force: -k * i,
                    d1: if l > 0.0 {
                        (k * vy - r * i - on_c) / l
                    } else {
                        0.0
                    },
                    d2: if c.is_some() { i } else { 0.0 },
                    load_w: r_l * i * i,
                    lost_w: r_c * i * i,
                }
            }
            Parts::Coupled(Coupled { m, k, c }) => {
                // The load mass at z, moving at v_z: the spring k (y − z) pulls it, c damps it.
                let (z, vz) = (l1, l2);
                LoadTerms {
                    force: -k * (y - z),
                    d1: vz,
                    d2: (k * (y - z) - c * vz) / m,
                    load_w: c * vz * vz,
                    ..LoadTerms::default()
                }
            }
        }
    }

    /// Power into the load at state `s`, W.
    pub fn load_power(&self, s: &State) -> f64 {
        self.load_terms(s).load_w
    }

    /// The time derivative of the state, eqs. (5), (6), (7).
    pub fn rhs(&self, s: &State) -> State {
        let p = &self.p;
        let (x, vx, y, vy) = (s[ix::X], s[ix::VX], s[ix::Y], s[ix::VY]);
        let dp = self.point(x, y).pressure_pa - p.p0;
        let k = self.c.stop_stiffness_n_per_m;
        let fsx = stop_force(x, vx, self.c.x_stop_m, k, self.c_stop_x);
        let fsy = stop_force(y, vy, self.c.y_stop_m, k, self.c_stop_y);
        let load = self.load_terms(s);
        let a_p = p.a - p.a_r;
        let ax = (-dp * p.a_r - p.k_d * x - p.b_d * vx - p.b * (vx - vy) + fsx) / p.m_d;
        let ay = (-dp * a_p - p.k_p * y - p.b_p * vy - p.b * (vy - vx) + load.force + fsy) / p.m_p;
        let dv = -p.a_r * vx - a_p * vy;
        let loss =
            p.b_d * vx * vx + p.b_p * vy * vy + p.b * (vx - vy) * (vx - vy) - fsx * vx - fsy * vy
                + load.lost_w;
        let c = self.action(s).map(|a| a.d).unwrap_or_default();
        [
            vx,
            ax,
            vy,
            ay,
            load.d1,
            load.d2,
            c.integral,
            c.mean[0],
            c.mean[1],
            c.square[0],
            c.square[1],
            dp * dv,
            load.load_w,
            loss,
        ]
    }

    /// Kinetic energy, spring energy and the load's stored energy (the coil's magnetic, the
    /// capacitor's, the coupled mass's kinetic and its spring's), J (the stops' stored energy is
    /// counted in the loss accumulator, which gets it back when contact ends).
    pub fn stored_energy(&self, s: &State) -> f64 {
        let p = &self.p;
        let (l1, l2) = (s[ix::L1], s[ix::L2]);
        let load = match self.load_at(s) {
            Parts::Alternator(Circuit { l, c, .. }) => l * l1 * l1 + c.map_or(0.0, |c| l2 * l2 / c),
            Parts::Coupled(Coupled { m, k, .. }) => m * l2 * l2 + k * (s[ix::Y] - l1).powi(2),
            _ => 0.0,
        };
        0.5 * (p.m_d * s[ix::VX].powi(2)
            + p.m_p * s[ix::VY].powi(2)
            + p.k_d * s[ix::X].powi(2)
            + p.k_p * s[ix::Y].powi(2)
            + load)
    }

    pub fn initial_state(&self) -> State {
        let mut s = [0.0; N];
        s[ix::X] = self.c.x0_m;
        s
    }

    /// The load's states that are integrated (an alternator's current only with an inductance,
    /// its charge only with a capacitor).
    pub fn load_states(&self) -> Vec<usize> {
        match self.parts {
            Parts::Alternator(Circuit { l, c, .. }) => [(l > 0.0, ix::L1), (c.is_some(), ix::L2)]
                .into_iter()
                .filter_map(|(on, i)| on.then_some(i))
                .collect(),
            Parts::Coupled(_) => vec![ix::L1, ix::L2],
            _ => vec![],
        }
    }
}

/// The controller's states in `s`.
fn estimator(s: &State) -> Estimator {
    Estimator {
        integral: s[ix::CI],
        mean: ix::CM.map(|i| s[i]),
        square: ix::CS.map(|i| s[i]),
    }
}

/// Scales that make every integrated quantity of order one (positions in stop widths).
pub fn scales(e: &Engine, w0: f64) -> State {
    let l = e.c.x_stop_m;
    let v = l * w0;
    let (l1, l2) = match e.parts {
        Parts::Alternator(Circuit {
            k,
            r_c,
            l: ind,
            r_l,
            ..
        }) => {
            let i = k * v / (r_c + r_l).max(w0 * ind);
            (i, i / w0)
        }
        Parts::Coupled(_) => (l, v),
        _ => (1.0, 1.0),
    };
    let en = e.p.m_p * v * v;
    [l, v, l, v, l1, l2, 1.0, l, l, l * l, l * l, en, en, en]
}

/// A reference angular frequency: the fastest of the springs' and dampers' own rates (the
/// load's included).
pub fn reference_w(e: &Engine) -> f64 {
    let p = &e.p;
    let load = match e.parts {
        Parts::Damper(b) => b / p.m_p,
        Parts::Coupled(Coupled { m, k, c }) => (k / m).sqrt().max(c / m).max((k / p.m_p).sqrt()),
        _ => 0.0,
    };
    [
        (p.k_d / p.m_d).sqrt(),
        (p.k_p / p.m_p).sqrt(),
        (p.b + p.b_d) / p.m_d,
        (p.b + p.b_p) / p.m_p,
        load,
        1.0,
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// The linearization of the nonlinear model at rest: its poles.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Linearized {
    pub running: bool,
    pub growth_rate_per_s: f64,
    pub frequency_hz: f64,
    /// Dominant first.
    pub poles: Vec<Pole>,
}
impl_finite!(Linearized {
    growth_rate_per_s,
    frequency_hz,
    poles
});

/// Poles of the Jacobian at x = y = 0 (central differences in scaled units; exact to rounding for
/// the parts that are linear, to the step squared for the pressure).
pub fn linearize(e: &Engine) -> Result<Linearized, AnalysisError> {
    let d = scales(e, reference_w(e));
    let mut states = vec![ix::X, ix::VX, ix::Y, ix::VY];
    states.extend(e.load_states());
    let n = states.len();
    let h = tolerance::JACOBIAN_STEP;
    let mut jac = DMatrix::<f64>::zeros(n, n);
    for (col, &j) in states.iter().enumerate() {
        let mut plus = [0.0; N];
        let mut minus = [0.0; N];
        plus[j] = h * d[j];
        minus[j] = -h * d[j];
        let (fp, fm) = (e.rhs(&plus), e.rhs(&minus));
        for (row, &i) in states.iter().enumerate() {
            jac[(row, col)] = (fp[i] - fm[i]) / (2.0 * h * d[i]);
        }
    }
    if jac.iter().any(|v| !v.is_finite()) {
        return Err(AnalysisError::ill("the linearization is not finite"));
    }
    let eig = jac
        .clone()
        .try_schur(f64::EPSILON, tolerance::EIGEN_MAX_ITER)
        .ok_or_else(|| AnalysisError::ill("the linearization's eigenvalues did not converge"))?
        .complex_eigenvalues();
    // The scaled Jacobian is D⁻¹ J D: the same eigenvalues, in 1/s.
    let mut z: Vec<C64> = eig.iter().copied().collect();
    z.sort_by(poles::dominant_first);
    let top = z[0];
    Ok(Linearized {
        running: top.re > 0.0,
        growth_rate_per_s: top.re,
        frequency_hz: top.im.abs() / (2.0 * PI),
        poles: z.into_iter().map(Pole::new).collect(),
    })
}

/// A stop that pushes back only while touched: spring plus damper, never pulling.
fn stop_force(pos: f64, vel: f64, limit: f64, k: f64, c: f64) -> f64 {
    let depth = pos.abs() - limit;
    if depth <= 0.0 {
        return 0.0;
    }
    let side = pos.signum();
    let push = k * depth + c * vel * side;
    if push <= 0.0 { 0.0 } else { -side * push }
}
