//! The nonlinear engine: eqs. (5), (6) with the isothermal Schmidt pressure of eq. (7) (eq. (8)
//! when the dead volumes are zero), stiff damped end stops, and the load — a damper b_load on the
//! piston and optionally a linear alternator (motor constant K into R in series with L).

use serde::{Deserialize, Serialize};
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use nalgebra::DMatrix;
use std::f64::consts::PI;

use crate::analysis::{AnalysisError, Pole};
use crate::impl_finite;
use crate::model::{FieldError, Params};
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
pub const MAX_SAMPLES: usize = 20_000;

/// The simulation options as the page shows them: field, label, SI unit, the unit shown and the
/// factor from SI to it.
pub const SIM_FIELDS: [(&str, &str, &str, &str, f64); 10] = [
    ("b_load", "Load damping b_load", "N·s/m", "N·s/m", 1.0),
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

/// The alternator's fields, as `SIM_FIELDS`.
pub const ALTERNATOR_FIELDS: [(&str, &str, &str, &str, f64); 3] = [
    (
        "motor_constant_n_per_a",
        "Motor constant K",
        "N/A",
        "N/A",
        1.0,
    ),
    ("resistance_ohm", "Resistance R", "Ω", "Ω", 1.0),
    ("inductance_h", "Inductance L", "H", "mH", 1e3),
];

/// A linear alternator on the piston: force −K·i, circuit L di/dt + R i = K ẏ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Alternator {
    /// Motor constant K, N/A (= V·s/m).
    pub motor_constant_n_per_a: f64,
    /// Load resistance R (coil included), Ω.
    pub resistance_ohm: f64,
    /// Coil inductance L, H (0: the current follows the velocity, a damper of K²/R).
    #[serde(default)]
    pub inductance_h: f64,
}

/// What the nonlinear model adds to the 14 parameters. Every field may be left out.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct SimOptions {
    /// Cold-side dead volume V_c of eq. (7), m³ (default 0).
    pub v_c: f64,
    /// Regenerator volume V_r of eq. (7), m³ (default 0).
    pub v_r: f64,
    /// Hot-side dead volume V_e of eq. (7), m³ (default 0).
    pub v_e: f64,
    /// Load damping on the piston, N·s/m (default 0).
    pub b_load: f64,
    pub alternator: Option<Alternator>,
    /// Displacer end stop |x| at which contact starts, m (default 0.45 of the travel that would
    /// close a gas space).
    pub x_stop_m: Option<f64>,
    /// Piston end stop |y|, m (same default).
    pub y_stop_m: Option<f64>,
    /// Stiffness of the stops, N/m (default 100 × the stiffer of k_d, k_p).
    pub stop_stiffness_n_per_m: Option<f64>,
    /// Damping ratio of each mass on its stop (default 0.2).
    pub stop_damping_ratio: Option<f64>,
    /// Initial displacer displacement, m (default 0.001 of its stop).
    pub x0_m: Option<f64>,
    /// Engine time simulated, s (at most 60; default: long enough for the linear model's growth
    /// to reach the stops, plus 15 cycles or 5 growth times, from 2 to 20 s).
    pub duration_s: Option<f64>,
    /// Output samples, evenly spaced (default 2000, 2 to 20000).
    pub samples: Option<usize>,
}

/// The options with every default filled in and every value checked.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct SimConfig {
    pub v_c: f64,
    pub v_r: f64,
    pub v_e: f64,
    pub b_load: f64,
    pub alternator: Option<Alternator>,
    pub x_stop_m: f64,
    pub y_stop_m: f64,
    pub stop_stiffness_n_per_m: f64,
    pub stop_damping_ratio: f64,
    pub x0_m: f64,
    pub duration_s: f64,
    pub samples: usize,
}

impl_finite!(Alternator {
    motor_constant_n_per_a,
    resistance_ohm,
    inductance_h
});
impl_finite!(SimConfig {
    v_c,
    v_r,
    v_e,
    b_load,
    alternator,
    x_stop_m,
    y_stop_m,
    stop_stiffness_n_per_m,
    stop_damping_ratio,
    x0_m,
    duration_s,
    samples
});

/// The end stops' default |x| and |y|: 0.45 of the travel that would close a gas space, m (the
/// stroke the linear model's power is given for when none is asked).
pub fn default_stop_m(p: &Params) -> f64 {
    let hot_travel = p.v_h0 / p.a;
    let cold_travel = p.v_k0 / (p.a - p.a_r);
    STOP_FRACTION * hot_travel.min(cold_travel)
}

impl SimOptions {
    /// Fills in the defaults for `p` and checks everything, naming each bad field as `sim.<name>`.
    pub fn resolve(&self, p: &Params) -> Result<SimConfig, AnalysisError> {
        let mut bad = Vec::new();
        let mut check = |name: &str, v: f64, ok: bool, reason: &str| {
            if !v.is_finite() {
                bad.push(FieldError::new(format!("sim.{name}"), v, "must be finite"));
            } else if !ok {
                bad.push(FieldError::new(format!("sim.{name}"), v, reason));
            }
        };
        for (name, v) in [
            ("v_c", self.v_c),
            ("v_r", self.v_r),
            ("v_e", self.v_e),
            ("b_load", self.b_load),
        ] {
            check(name, v, v >= 0.0, "must be zero or positive");
        }
        if let Some(alt) = self.alternator {
            let k = alt.motor_constant_n_per_a;
            check(
                "alternator.motor_constant_n_per_a",
                k,
                k > 0.0,
                "must be positive",
            );
            let r = alt.resistance_ohm;
            check("alternator.resistance_ohm", r, r > 0.0, "must be positive");
            let l = alt.inductance_h;
            check(
                "alternator.inductance_h",
                l,
                l >= 0.0,
                "must be zero or positive",
            );
        }
        let hot_travel = p.v_h0 / p.a;
        let cold_travel = p.v_k0 / (p.a - p.a_r);
        let default_stop = default_stop_m(p);
        let x_stop = self.x_stop_m.unwrap_or(default_stop);
        check(
            "x_stop_m",
            x_stop,
            x_stop > 0.0 && x_stop < hot_travel,
            &format!(
                "must lie between 0 and V_h0/A = {hot_travel:.6} m, where the hot space closes"
            ),
        );
        let y_stop = self.y_stop_m.unwrap_or(default_stop);
        check(
            "y_stop_m",
            y_stop,
            y_stop > 0.0 && x_stop + y_stop < cold_travel,
            &format!(
                "must be positive with x_stop_m + y_stop_m below V_k0/(A − A_r) = {cold_travel:.6} m, \
                 where the cold space closes"
            ),
        );
        let k_stop = self
            .stop_stiffness_n_per_m
            .unwrap_or(STOP_STIFFNESS_FACTOR * p.k_d.max(p.k_p).max(1.0));
        check(
            "stop_stiffness_n_per_m",
            k_stop,
            k_stop > 0.0,
            "must be positive",
        );
        let zeta = self.stop_damping_ratio.unwrap_or(STOP_DAMPING_RATIO);
        check(
            "stop_damping_ratio",
            zeta,
            (0.0..=10.0).contains(&zeta),
            "must be from 0 to 10",
        );
        let x0 = self.x0_m.unwrap_or(X0_FRACTION * x_stop);
        check(
            "x0_m",
            x0,
            x0 != 0.0 && x0.abs() <= x_stop,
            "must be non-zero and within the displacer's stop",
        );
        // Given, or sized once everything else is known (below): a placeholder to check.
        let duration = self.duration_s.unwrap_or(DEFAULT_DURATION_S);
        check(
            "duration_s",
            duration,
            duration > 0.0 && duration <= MAX_DURATION_S,
            &format!("must be above 0 and at most {MAX_DURATION_S} s"),
        );
        let samples = self.samples.unwrap_or(DEFAULT_SAMPLES);
        if !(2..=MAX_SAMPLES).contains(&samples) {
            bad.push(FieldError::new(
                "sim.samples",
                samples as f64,
                format!("must be a whole number from 2 to {MAX_SAMPLES}"),
            ));
        }
        AnalysisError::unless_any(bad)?;
        let mut config = SimConfig {
            v_c: self.v_c,
            v_r: self.v_r,
            v_e: self.v_e,
            b_load: self.b_load,
            alternator: self.alternator,
            x_stop_m: x_stop,
            y_stop_m: y_stop,
            stop_stiffness_n_per_m: k_stop,
            stop_damping_ratio: zeta,
            x0_m: x0,
            duration_s: duration,
            samples,
        };
        if self.duration_s.is_none() {
            config.duration_s = default_duration(&Engine::new(p, config));
        }
        Ok(config)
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

/// Index of each state in the integrated vector: positions and velocities, the alternator's
/// current, and three energy accumulators (work done by the gas, energy into the load, energy lost
/// to friction and the stops), so that per-cycle energies come out of the integrator itself.
pub mod ix {
    pub const X: usize = 0;
    pub const VX: usize = 1;
    pub const Y: usize = 2;
    pub const VY: usize = 3;
    pub const I: usize = 4;
    pub const W_GAS: usize = 5;
    pub const E_LOAD: usize = 6;
    pub const E_LOSS: usize = 7;
}
pub const N: usize = 8;
pub type State = [f64; N];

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
            c,
            mr: p.p0 * s0,
            regen,
            c_stop_x: 2.0 * z * (k * p.m_d).sqrt(),
            c_stop_y: 2.0 * z * (k * p.m_p).sqrt(),
            stop: Stop::never(),
        }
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

    /// The alternator's current: its state, or with no inductance K ẏ / R (0 without one), A.
    pub fn current(&self, s: &State) -> f64 {
        match self.c.alternator {
            Some(a) if a.inductance_h == 0.0 => {
                a.motor_constant_n_per_a * s[ix::VY] / a.resistance_ohm
            }
            Some(_) => s[ix::I],
            None => 0.0,
        }
    }

    /// Power into the load at state `s`: the damper's b_load ẏ² and the alternator's R i², W.
    pub fn load_power(&self, s: &State) -> f64 {
        let r = self.c.alternator.map_or(0.0, |a| a.resistance_ohm);
        let i = self.current(s);
        self.c.b_load * s[ix::VY].powi(2) + r * i * i
    }

    /// The time derivative of the state, eqs. (5), (6), (7).
    pub fn rhs(&self, s: &State) -> State {
        let p = &self.p;
        let (x, vx, y, vy) = (s[ix::X], s[ix::VX], s[ix::Y], s[ix::VY]);
        let dp = self.point(x, y).pressure_pa - p.p0;
        let k = self.c.stop_stiffness_n_per_m;
        let fsx = stop_force(x, vx, self.c.x_stop_m, k, self.c_stop_x);
        let fsy = stop_force(y, vy, self.c.y_stop_m, k, self.c_stop_y);
        let i = self.current(s);
        let (k_m, r, l) = self
            .c
            .alternator
            .map(|a| (a.motor_constant_n_per_a, a.resistance_ohm, a.inductance_h))
            .unwrap_or((0.0, 0.0, 0.0));
        let a_p = p.a - p.a_r;
        let ax = (-dp * p.a_r - p.k_d * x - p.b_d * vx - p.b * (vx - vy) + fsx) / p.m_d;
        let ay =
            (-dp * a_p - p.k_p * y - p.b_p * vy - p.b * (vy - vx) - self.c.b_load * vy - k_m * i
                + fsy)
                / p.m_p;
        let di = if l > 0.0 { (k_m * vy - r * i) / l } else { 0.0 };
        let dv = -p.a_r * vx - a_p * vy;
        let loss =
            p.b_d * vx * vx + p.b_p * vy * vy + p.b * (vx - vy) * (vx - vy) - fsx * vx - fsy * vy;
        [vx, ax, vy, ay, di, dp * dv, self.load_power(s), loss]
    }

    /// Kinetic energy, spring energy and the coil's magnetic energy, J (the stops' stored energy
    /// is counted in the loss accumulator, which gets it back when contact ends).
    pub fn stored_energy(&self, s: &State) -> f64 {
        let p = &self.p;
        let l = self.c.alternator.map_or(0.0, |a| a.inductance_h);
        0.5 * (p.m_d * s[ix::VX].powi(2)
            + p.m_p * s[ix::VY].powi(2)
            + p.k_d * s[ix::X].powi(2)
            + p.k_p * s[ix::Y].powi(2)
            + l * s[ix::I].powi(2))
    }

    pub fn initial_state(&self) -> State {
        let mut s = [0.0; N];
        s[ix::X] = self.c.x0_m;
        s
    }

    /// Whether the alternator's current is a state of its own.
    pub fn has_coil(&self) -> bool {
        self.c.alternator.is_some_and(|a| a.inductance_h > 0.0)
    }
}

/// Scales that make every integrated quantity of order one (positions in stop widths).
pub fn scales(e: &Engine, w0: f64) -> State {
    let l = e.c.x_stop_m;
    let v = l * w0;
    let i =
        e.c.alternator
            .map_or(1.0, |a| a.motor_constant_n_per_a * v / a.resistance_ohm);
    let en = e.p.m_p * v * v;
    [l, v, l, v, i, en, en, en]
}

/// A reference angular frequency: the fastest of the springs' and dampers' own rates.
pub fn reference_w(e: &Engine) -> f64 {
    let p = &e.p;
    [
        (p.k_d / p.m_d).sqrt(),
        (p.k_p / p.m_p).sqrt(),
        (p.b + p.b_d) / p.m_d,
        (p.b + p.b_p + e.c.b_load) / p.m_p,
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
    let states: Vec<usize> = if e.has_coil() {
        vec![ix::X, ix::VX, ix::Y, ix::VY, ix::I]
    } else {
        vec![ix::X, ix::VX, ix::Y, ix::VY]
    };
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
    z.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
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
