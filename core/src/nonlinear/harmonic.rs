//! The limit cycle predicted without integrating: first-harmonic balance of the nonlinear engine.
//! The motion is assumed harmonic, x = x₀ + Re(X e^{jθ}), y = y₀ + Y cos θ with θ = ωt; the
//! Schmidt pressure of eq. (7) and the end stops are replaced by their describing functions (the
//! mean and first harmonic of the force over one period of that motion, by quadrature), the load
//! damper and the alternator are linear impedances. Eqs. (5), (6) balanced at the first harmonic
//! and at the mean give six real equations for ω, X, Y, x₀, y₀, solved by Newton.
//!
//! The start is the linear model's crossing: at a tiny amplitude the engine balances only with its
//! pressure feedback scaled by a gain g < 1 (where the linear loop g·L crosses −1). A continuation
//! in the piston amplitude A follows g(A) until it reaches 1, the real engine's feedback: there is
//! the limit cycle. On the paper's Nyquist plot this is the describing-function picture: with
//! N(A) the nonlinearity's gain relative to the linear loop, the balance at amplitude A reads
//! 1 + N(A)·L(jω_A) = 0 with −1/N(A) = g(A)·L(jω_A), a curve from −1 (A → 0) to the intersection
//! with L(jω) at the predicted limit cycle (g = 1).

use nalgebra::{DMatrix, DVector, SVector};
use serde::Serialize;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::engine::{Engine, linearize};
use super::multi_harmonic::{self, PeriodicMotion};
use crate::analysis::AnalysisError;
use crate::impl_finite;
use crate::numeric::fourier::{Series, gauss_legendre};
use crate::numeric::{C64, Stop, roots, tolerance};

type V6 = SVector<f64, 6>;

/// The smallest step of the continuation, decades.
const MIN_STEP: f64 = tolerance::HB_STEP_DECADES / 1024.0;

/// Points of the describing-function curve returned at most.
pub const MAX_CURVE_POINTS: usize = 100;

/// The assumed motion.
#[derive(Debug, Clone, Copy)]
struct Motion {
    w: f64,
    x: C64,
    y: f64,
    x0: f64,
    y0: f64,
}

/// Means and first harmonics of the nonlinear forces over one period, and the gas's work.
struct Harmonics {
    p_mean: f64,
    p1: C64,
    sx_mean: f64,
    sx1: C64,
    sy_mean: f64,
    sy1: C64,
    /// ∮P dV over the period, J.
    work: f64,
}

/// What the continuation holds fixed: the piston amplitude (g free) or the feedback gain (Y free).
#[derive(Debug, Clone, Copy)]
enum Mode {
    Amplitude(f64),
    Gain(f64),
}

struct Balance<'a> {
    e: &'a Engine,
    /// Positions in stop widths, ω in the linear model's, residual forces in `force`.
    d: f64,
    w0: f64,
    force: f64,
    cos: Vec<f64>,
    sin: Vec<f64>,
    gl_nodes: Vec<f64>,
    gl_weights: Vec<f64>,
    /// Newton solves so far: the continuation is bounded by `tolerance::HB_MAX_SOLVES`.
    solves: std::cell::Cell<usize>,
}

impl<'a> Balance<'a> {
    fn new(e: &'a Engine, w0: f64) -> Self {
        let p = &e.p;
        let n = tolerance::HB_QUADRATURE;
        let (gl_nodes, gl_weights) = gauss_legendre(tolerance::HB_CONTACT_NODES);
        let d = e.c.y_stop_m;
        let stiff = [p.k_d, p.k_p, p.m_d * w0 * w0, p.m_p * w0 * w0]
            .into_iter()
            .fold(f64::MIN_POSITIVE, f64::max);
        Balance {
            e,
            d,
            w0,
            force: stiff * d,
            cos: (0..n)
                .map(|k| (2.0 * PI * k as f64 / n as f64).cos())
                .collect(),
            sin: (0..n)
                .map(|k| (2.0 * PI * k as f64 / n as f64).sin())
                .collect(),
            gl_nodes,
            gl_weights,
            solves: std::cell::Cell::new(0),
        }
    }

    fn harmonics(&self, m: &Motion) -> Harmonics {
        let p = &self.e.p;
        let n = self.cos.len();
        let a_p = p.a - p.a_r;
        let mut h = Harmonics {
            p_mean: 0.0,
            p1: C64::new(0.0, 0.0),
            sx_mean: 0.0,
            sx1: C64::new(0.0, 0.0),
            sy_mean: 0.0,
            sy1: C64::new(0.0, 0.0),
            work: 0.0,
        };
        for k in 0..n {
            let (c, s) = (self.cos[k], self.sin[k]);
            let x = m.x0 + m.x.re * c - m.x.im * s;
            let vx = -m.w * (m.x.re * s + m.x.im * c);
            let y = m.y0 + m.y * c;
            let vy = -m.w * m.y * s;
            let dp = self.e.point(x, y).pressure_pa - p.p0;
            let e1 = C64::new(c, -s);
            h.p_mean += dp;
            h.p1 += e1 * dp;
            h.work += dp * (-p.a_r * vx - a_p * vy);
        }
        let (mean, first) = (1.0 / n as f64, 2.0 / n as f64);
        h.p_mean *= mean;
        h.p1 *= first;
        // The stops on their contact arcs, located exactly: a force that starts and ends within a
        // sample would make the sums jump as the motion changes, and Newton could not converge.
        let (k, cx, cy) = self.e.stop_constants();
        (h.sx_mean, h.sx1) = self.stop(m.x0, m.x, m.w, self.e.c.x_stop_m, k, cx);
        (h.sy_mean, h.sy1) = self.stop(m.y0, C64::new(m.y, 0.0), m.w, self.e.c.y_stop_m, k, cy);
        // Σ over the samples × the time step T/N.
        h.work *= 2.0 * PI / (m.w * n as f64);
        h
    }

    /// Mean and first harmonic of the force of the stops at ±`limit` (stiffness `k`, damping `c`,
    /// pushing only: `Engine::stop_forces`) on the motion q = q₀ + Re(Q e^{jθ}). Each contact is
    /// an arc of the angle, from touching to where the push falls to zero, found in closed form;
    /// the force on it is smooth and is integrated by Gauss–Legendre.
    fn stop(&self, q0: f64, q: C64, w: f64, limit: f64, k: f64, c: f64) -> (f64, C64) {
        let (r, phi) = (q.norm(), q.arg());
        let (mut mean, mut first) = (0.0, C64::new(0.0, 0.0));
        if r == 0.0 {
            return (mean, first);
        }
        // Upper stop (side +1) and lower (side −1): with χ the angle from the deepest point,
        // push(χ) = k (side·q₀ − limit + R cos χ) − c ω R sin χ, force −side·push.
        for (side, offset) in [(1.0, 0.0), (-1.0, PI)] {
            let base = side * q0 - limit;
            let cos_touch = -base / r;
            if cos_touch >= 1.0 {
                continue;
            }
            let a = if cos_touch <= -1.0 {
                PI
            } else {
                cos_touch.acos()
            };
            // push = 0 ⇔ R·√(k² + c²ω²)·cos(χ + δ) = −k·base, δ = atan2(cω, k).
            let amp = r * (k * k + c * c * w * w).sqrt();
            let end = if c == 0.0 || amp == 0.0 {
                a
            } else {
                let delta = (c * w).atan2(k);
                let cz = (-k * base / amp).clamp(-1.0, 1.0);
                (cz.acos() - delta).clamp(0.0, a)
            };
            let (lo, hi) = (-a, end);
            if hi <= lo {
                continue;
            }
            let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            for (&x, &wt) in self.gl_nodes.iter().zip(&self.gl_weights) {
                let chi = mid + half * x;
                let push = k * (base + r * chi.cos()) - c * w * r * chi.sin();
                let f = -side * push.max(0.0);
                let theta = chi + offset - phi;
                mean += wt * half * f;
                first += C64::new(theta.cos(), -theta.sin()) * (wt * half * f);
            }
        }
        (mean / (2.0 * PI), first / PI)
    }

    /// The load's dynamic stiffness at ω: its force on the piston per piston displacement.
    fn load(&self, w: f64) -> C64 {
        self.e.c.load.stiffness_at(C64::new(0.0, w))
    }

    /// Eqs. (5), (6) at the mean and the first harmonic, the pressure scaled by `g`.
    fn residual(&self, m: &Motion, g: f64) -> V6 {
        let p = &self.e.p;
        let h = self.harmonics(m);
        let j = C64::new(0.0, 1.0);
        let w = m.w;
        let a_p = p.a - p.a_r;
        let dd = C64::new(p.k_d - p.m_d * w * w, w * (p.b + p.b_d));
        let dp = C64::new(p.k_p - p.m_p * w * w, w * (p.b + p.b_p)) + self.load(w);
        let rd = dd * m.x - j * (w * p.b * m.y) + h.p1 * (p.a_r * g) - h.sx1;
        let rp = dp * m.y - j * w * p.b * m.x + h.p1 * (a_p * g) - h.sy1;
        let dcx = p.k_d * m.x0 + p.a_r * g * h.p_mean - h.sx_mean;
        let dcy = p.k_p * m.y0 + a_p * g * h.p_mean - h.sy_mean;
        V6::from([rd.re, rd.im, rp.re, rp.im, dcx, dcy]) / self.force
    }

    /// Scaled unknowns → motion and feedback gain: with the amplitude Y given the fourth unknown
    /// is g, with g given it is Y.
    fn unpack(&self, u: &V6, mode: Mode) -> (Motion, f64) {
        let (y, g) = match mode {
            Mode::Amplitude(a) => (a, u[3]),
            Mode::Gain(g) => (u[3] * self.d, g),
        };
        (
            Motion {
                w: u[0] * self.w0,
                x: C64::new(u[1], u[2]) * self.d,
                y,
                x0: u[4] * self.d,
                y0: u[5] * self.d,
            },
            g,
        )
    }

    fn pack(&self, m: &Motion, g: f64, mode: Mode) -> V6 {
        V6::from([
            m.w / self.w0,
            m.x.re / self.d,
            m.x.im / self.d,
            match mode {
                Mode::Amplitude(_) => g,
                Mode::Gain(_) => m.y / self.d,
            },
            m.x0 / self.d,
            m.y0 / self.d,
        ])
    }

    /// Damped Newton from `u` (`roots::damped_newton`, central-difference Jacobian); the solution
    /// and its iterations, or `None`.
    fn newton(
        &self,
        u: V6,
        fixed: Mode,
        stop: &Stop,
    ) -> Result<Option<(V6, usize)>, AnalysisError> {
        self.solves.set(self.solves.get() + 1);
        if self.solves.get() > tolerance::HB_MAX_SOLVES {
            return Err(AnalysisError::ill(format!(
                "the harmonic balance's continuation needed more than {} balances without reaching \
                 the limit cycle",
                tolerance::HB_MAX_SOLVES
            )));
        }
        let f = |u: &DVector<f64>| {
            let (m, g) = self.unpack(&V6::from_column_slice(u.as_slice()), fixed);
            DVector::from_column_slice(self.residual(&m, g).as_slice())
        };
        let central = |u: &DVector<f64>, r: &DVector<f64>| {
            let h = tolerance::HB_DIFF_STEP;
            let mut jac = DMatrix::<f64>::zeros(r.len(), u.len());
            for c in 0..u.len() {
                let (mut up, mut down) = (u.clone(), u.clone());
                up[c] += h;
                down[c] -= h;
                jac.set_column(c, &((f(&up) - f(&down)) / (2.0 * h)));
            }
            jac
        };
        let opts = roots::NewtonOptions {
            residual: tolerance::HB_RESIDUAL_REL,
            max_iter: tolerance::HB_NEWTON_MAX_ITER,
            max_halvings: 29, // 30 step lengths: 1, 1/2, … 2⁻²⁹
        };
        let start = DVector::from_column_slice(u.as_slice());
        match roots::damped_newton(start, f, central, &opts, stop) {
            Ok(sol) => Ok(Some((
                V6::from_column_slice(sol.u.as_slice()),
                sol.iterations,
            ))),
            Err(roots::NewtonFailure::Stopped) => Err(AnalysisError::Stopped),
            Err(_) => Ok(None),
        }
    }
}

/// The paper's loop L = G1·G2 of eq. (17) for the engine as simulated: the piston's damping with
/// the load's dynamic stiffness, the pressure slopes of eq. (7) with its dead volumes.
pub fn loop_at(e: &Engine, w: f64) -> C64 {
    let p = &e.p;
    let s = C64::new(0.0, w);
    let (dpx, dpy) = e.pressure_slopes();
    let a_p = p.a - p.a_r;
    let dd = s * s * p.m_d + s * (p.b + p.b_d) + p.k_d;
    let dp = s * s * p.m_p + s * (p.b + p.b_p) + p.k_p + e.c.load.stiffness_at(s);
    let bs = s * p.b;
    let g1 = (dd * a_p + bs * p.a_r) / (dd * dp - bs * bs);
    let g2 = (bs * dpx + dd * dpy) / (dd + dpx * p.a_r);
    g1 * g2
}

/// The loop L_A(jω) of the equivalent linear engine at the motion `m`: the pressure slopes scaled
/// by the gas law's describing gain N_p = P₁ / (∂P/∂x·X + ∂P/∂y·Y), each stop a complex stiffness
/// (its first-harmonic force over the first-harmonic motion). With g = 1 the motion balances this
/// engine exactly, so 1 + L_A(jω) = 0 there; as the amplitude vanishes L_A → L.
fn equivalent_loop(b: &Balance, m: &Motion) -> C64 {
    let e = b.e;
    let p = &e.p;
    let h = b.harmonics(m);
    let (dpx, dpy) = e.pressure_slopes();
    let lin = m.x * dpx + dpy * m.y;
    let np = if lin.norm() > 0.0 {
        h.p1 / lin
    } else {
        C64::new(1.0, 0.0)
    };
    let kx = if m.x.norm() > 0.0 {
        h.sx1 / m.x
    } else {
        C64::new(0.0, 0.0)
    };
    let ky = h.sy1 / m.y;
    let (dpx, dpy) = (np * dpx, np * dpy);
    let s = C64::new(0.0, m.w);
    let a_p = p.a - p.a_r;
    let dd = s * s * p.m_d + s * (p.b + p.b_d) + p.k_d - kx;
    let dp = s * s * p.m_p + s * (p.b + p.b_p) + p.k_p + b.load(m.w) - ky;
    let bs = s * p.b;
    let g1 = (dd * a_p + bs * p.a_r) / (dd * dp - bs * bs);
    let g2 = (bs * dpx + dd * dpy) / (dd + dpx * p.a_r);
    g1 * g2
}

/// −1/N(A) over the piston amplitudes of the continuation, with the feedback gain g(A) and the
/// frequency at which the engine balances at that amplitude.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct DescribingCurve {
    pub y_amplitude_m: Vec<f64>,
    /// g(A): the factor on the pressure feedback with which the engine balances at amplitude A
    /// (the limit cycle where it is 1).
    pub feedback_gain: Vec<f64>,
    pub frequency_hz: Vec<f64>,
    /// −1/N(A) = −L(jω_A)/L_A(jω_A), N(A) the describing gain of the nonlinearities relative to
    /// the linear loop (L_A: the loop of the engine linearised by its describing functions at the
    /// motion of amplitude A), to draw on the Nyquist plot of L: from −1 at small amplitude to the
    /// intersection with L(jω) at the predicted limit cycle.
    pub minus_inverse_n_re: Vec<f64>,
    pub minus_inverse_n_im: Vec<f64>,
}
impl_finite!(DescribingCurve {
    y_amplitude_m,
    feedback_gain,
    frequency_hz,
    minus_inverse_n_re,
    minus_inverse_n_im
});

/// Where −1/N(A) meets L(jω): L at the predicted frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Intersection {
    pub re: f64,
    pub im: f64,
    pub w_rad_s: f64,
}
impl_finite!(Intersection { re, im, w_rad_s });

/// What the first-harmonic describing functions alone predict.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct FirstHarmonic {
    pub frequency_hz: f64,
    /// |X|, |Y|, m.
    pub x_amplitude_m: f64,
    pub y_amplitude_m: f64,
    /// Phase by which the displacer leads the piston, degrees.
    pub phase_deg: f64,
    /// ∮P dV over the predicted cycle, J.
    pub pv_work_j: f64,
    /// Mean power into the load (its damper, the alternator's load resistance), W.
    pub load_power_w: f64,
}
impl_finite!(FirstHarmonic {
    frequency_hz,
    x_amplitude_m,
    y_amplitude_m,
    phase_deg,
    pv_work_j,
    load_power_w
});

/// The harmonic-balance prediction of the limit cycle. The figures are null, and `reason` says
/// why, when there is no limit cycle (the engine stalls) or none was found.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct HarmonicBalance {
    pub converged: bool,
    pub reason: Option<String>,
    /// Harmonics balanced besides the mean (1: the first-harmonic describing functions alone).
    pub harmonics: usize,
    pub frequency_hz: Option<f64>,
    /// Half the peak-to-peak excursions of x and y, m (with one harmonic |X|, |Y|).
    pub x_amplitude_m: Option<f64>,
    pub y_amplitude_m: Option<f64>,
    /// Mean positions x₀, y₀ (the gas law's asymmetry shifts them), m.
    pub x_offset_m: Option<f64>,
    pub y_offset_m: Option<f64>,
    /// Phase by which the displacer's fundamental leads the piston's, degrees.
    pub phase_deg: Option<f64>,
    /// ∮P dV over the predicted cycle, J.
    pub pv_work_j: Option<f64>,
    /// Mean power into the load (its damper, the alternator's load resistance), W.
    pub load_power_w: Option<f64>,
    /// Growth rate and frequency of the engine's linearization (the start).
    pub linear_growth_rate_per_s: f64,
    pub linear_frequency_hz: f64,
    /// The first-harmonic describing functions' curve −1/N(A) over the continuation …
    pub describing_function: DescribingCurve,
    /// … and where it meets L(jω): at the first-harmonic prediction.
    pub intersection: Option<Intersection>,
    /// The first-harmonic prediction the balance with more harmonics starts from (null where
    /// that did not converge).
    pub first_harmonic: Option<FirstHarmonic>,
    /// Newton iterations over the continuation and the final solves.
    pub iterations: usize,
}
impl_finite!(HarmonicBalance {
    frequency_hz,
    x_amplitude_m,
    y_amplitude_m,
    x_offset_m,
    y_offset_m,
    phase_deg,
    pv_work_j,
    load_power_w,
    linear_growth_rate_per_s,
    linear_frequency_hz,
    describing_function,
    intersection,
    first_harmonic
});

impl HarmonicBalance {
    fn none(reason: String, growth: f64, freq: f64, curve: DescribingCurve, its: usize) -> Self {
        HarmonicBalance {
            converged: false,
            reason: Some(reason),
            frequency_hz: None,
            x_amplitude_m: None,
            y_amplitude_m: None,
            x_offset_m: None,
            y_offset_m: None,
            phase_deg: None,
            pv_work_j: None,
            load_power_w: None,
            linear_growth_rate_per_s: growth,
            linear_frequency_hz: freq,
            describing_function: curve,
            intersection: None,
            first_harmonic: None,
            iterations: its,
            harmonics: 1,
        }
    }
}

/// The limit cycle of `e` by harmonic balance with `multi_harmonic::DEFAULT_HARMONICS`
/// harmonics, given up once `stop` is requested.
pub fn harmonic_balance(e: &Engine, stop: &Stop) -> Result<HarmonicBalance, AnalysisError> {
    harmonic_balance_with(e, multi_harmonic::DEFAULT_HARMONICS, stop)
}

/// The limit cycle of `e` by harmonic balance with `harmonics` harmonics (1 to
/// `multi_harmonic::MAX_HARMONICS`): the first-harmonic balance (see the module's note), then,
/// with more than one, the multi-harmonic balance from it (`multi_harmonic`). The describing
/// curve and its intersection are the first harmonic's in either case.
pub fn harmonic_balance_with(
    e: &Engine,
    harmonics: usize,
    stop: &Stop,
) -> Result<HarmonicBalance, AnalysisError> {
    if !(1..=multi_harmonic::MAX_HARMONICS).contains(&harmonics) {
        return Err(AnalysisError::field(
            "harmonics",
            harmonics as f64,
            format!(
                "must be a whole number from 1 to {}",
                multi_harmonic::MAX_HARMONICS
            ),
        ));
    }
    let (mut hb, solution) = first_harmonic(e, stop)?;
    let Some(m) = solution else {
        hb.harmonics = harmonics;
        return Ok(hb);
    };
    hb.harmonics = harmonics;
    if harmonics == 1 {
        return Ok(hb);
    }
    let mut x = Series::zeros(1);
    x.0 = vec![C64::new(m.x0, 0.0), m.x];
    let y = Series(vec![C64::new(m.y0, 0.0), C64::new(m.y, 0.0)]);
    let start = PeriodicMotion { w_rad_s: m.w, x, y };
    match multi_harmonic::refine(e, &start, harmonics, stop)? {
        Ok(s) => {
            let (x1, y1) = (s.motion.x.0[1], s.motion.y.0[1]);
            hb.frequency_hz = Some(s.motion.w_rad_s / (2.0 * PI));
            hb.x_amplitude_m = Some(s.x_stroke_m);
            hb.y_amplitude_m = Some(s.y_stroke_m);
            hb.x_offset_m = Some(s.motion.x.mean());
            hb.y_offset_m = Some(s.motion.y.mean());
            hb.phase_deg = Some((x1 / y1).arg().to_degrees());
            hb.pv_work_j = Some(s.pv_work_j);
            hb.load_power_w = Some(s.load_power_w);
            hb.iterations += s.iterations;
        }
        Err(reason) => {
            hb.converged = false;
            hb.reason = Some(reason);
            hb.frequency_hz = None;
            hb.x_amplitude_m = None;
            hb.y_amplitude_m = None;
            hb.x_offset_m = None;
            hb.y_offset_m = None;
            hb.phase_deg = None;
            hb.pv_work_j = None;
            hb.load_power_w = None;
        }
    }
    if !crate::numeric::finite::Finite::is_finite(&hb) {
        return Err(AnalysisError::ill(
            "the harmonic balance produced a non-finite number",
        ));
    }
    Ok(hb)
}

/// The first-harmonic balance by continuation from the linear crossing, with its solution's
/// motion where it converged.
fn first_harmonic(
    e: &Engine,
    stop: &Stop,
) -> Result<(HarmonicBalance, Option<Motion>), AnalysisError> {
    let lin = linearize(e)?;
    let (growth, f_lin) = (lin.growth_rate_per_s, lin.frequency_hz);
    let empty = DescribingCurve::default();
    if !lin.running {
        return Ok((
            HarmonicBalance::none(
                format!(
                    "no limit cycle: the engine stalls (its linearization's dominant pole decays at \
                 {:.4} 1/s), so every motion dies out",
                    -growth
                ),
                growth,
                f_lin,
                empty,
                0,
            ),
            None,
        ));
    }
    if f_lin <= 0.0 {
        return Ok((HarmonicBalance::none(
            "no limit cycle predicted: the linearization's dominant pole is real, the engine does \
             not oscillate as it starts"
                .into(),
            growth,
            f_lin,
            empty,
            0,
        ), None));
    }
    let w0 = 2.0 * PI * f_lin;
    let b = Balance::new(e, w0);
    let p = &e.p;
    let (dpx, dpy) = e.pressure_slopes();
    let mut iterations = 0;
    // The linear start at a tiny amplitude: X from the displacer's equation with g = 1.
    let a0 = tolerance::HB_START_AMPLITUDE_REL * e.c.y_stop_m;
    let j = C64::new(0.0, 1.0);
    let dd = C64::new(p.k_d - p.m_d * w0 * w0, w0 * (p.b + p.b_d));
    let x_lin = (j * w0 * p.b - p.a_r * dpy) * a0 / (dd + p.a_r * dpx);
    let start = Motion {
        w: w0,
        x: x_lin,
        y: a0,
        x0: 0.0,
        y0: 0.0,
    };
    let Some((u, its)) = b.newton(
        b.pack(&start, 1.0, Mode::Amplitude(a0)),
        Mode::Amplitude(a0),
        stop,
    )?
    else {
        return Ok((HarmonicBalance::none(
            "no limit cycle found: the balance at small amplitude (the linear model's crossing) \
             did not converge"
                .into(),
            growth,
            f_lin,
            empty,
            0,
        ), None));
    };
    iterations += its;
    // Phase 1: continuation in ln A while the motion is nearly linear and the step holds.
    let cold_travel = p.v_k0 / (p.a - p.a_r);
    // Each point: its motion and gain.
    let mut pts: Vec<(Motion, f64)> = vec![b.unpack(&u, Mode::Amplitude(a0))];
    let mut step = tolerance::HB_STEP_DECADES;
    while step >= MIN_STEP {
        let (m, g) = *pts.last().expect("one point at least");
        if g >= 1.0 {
            break;
        }
        let next = m.y * 10f64.powf(step);
        if next > cold_travel {
            let curve = curve(&b, &pts);
            return Ok((
                HarmonicBalance::none(
                    format!(
                        "no limit cycle found: up to a piston amplitude of {cold_travel:.4e} m, where \
                     the cold space would close, the nonlinearities do not take up the linear \
                     model's excess gain (the feedback gain reaches only {g:.4} of the 1 needed)"
                    ),
                    growth,
                    f_lin,
                    curve,
                    iterations,
                ),
                None,
            ));
        }
        let mode = Mode::Amplitude(next);
        let guess = extrapolate(&b, &pts, mode, next.ln(), |m, _| m.y.ln());
        match b
            .newton(guess, mode, stop)?
            .filter(|(v, _)| (v[3] - g).abs() <= tolerance::HB_GAIN_STEP)
        {
            Some((v, its)) => {
                iterations += its;
                pts.push(b.unpack(&v, mode));
                step = (step * 1.5).min(tolerance::HB_STEP_DECADES);
            }
            None => step *= 0.5,
        }
    }
    // Phase 2: where the stops engage g rises steeply and may fold back in A; continue in g up to
    // the real engine's 1, the amplitude free.
    let mut dg = tolerance::HB_GAIN_STEP;
    loop {
        let (m, g) = *pts.last().expect("one point at least");
        if g == 1.0 {
            break;
        }
        let next = (g + dg).min(1.0);
        let mode = Mode::Gain(next);
        let guess = extrapolate(&b, &pts, mode, next, |_, g| g);
        match b.newton(guess, mode, stop)?.filter(|(v, _)| v[3] > 0.0) {
            Some((v, its)) => {
                iterations += its;
                pts.push(b.unpack(&v, mode));
                dg = (dg * 1.5).min(tolerance::HB_GAIN_STEP);
            }
            None => {
                dg *= 0.5;
                if dg < tolerance::HB_GAIN_STEP / 1024.0 {
                    let curve = curve(&b, &pts);
                    return Ok((
                        HarmonicBalance::none(
                            format!(
                                "no limit cycle found: the balance was lost at a piston amplitude of \
                             {:.4e} m (feedback gain {g:.4})",
                                m.y
                            ),
                            growth,
                            f_lin,
                            curve,
                            iterations,
                        ),
                        None,
                    ));
                }
            }
        }
    }
    let (m, _) = *pts.last().expect("the solution");
    let h = b.harmonics(&m);
    let load = e.c.load.power(m.w, m.y.abs()).load_w;
    let l = loop_at(e, m.w);
    let out = HarmonicBalance {
        converged: true,
        reason: None,
        frequency_hz: Some(m.w / (2.0 * PI)),
        x_amplitude_m: Some(m.x.norm()),
        y_amplitude_m: Some(m.y),
        x_offset_m: Some(m.x0),
        y_offset_m: Some(m.y0),
        phase_deg: Some(m.x.arg().to_degrees()),
        pv_work_j: Some(h.work),
        load_power_w: Some(load),
        linear_growth_rate_per_s: growth,
        linear_frequency_hz: f_lin,
        describing_function: curve(&b, &pts),
        intersection: Some(Intersection {
            re: l.re,
            im: l.im,
            w_rad_s: m.w,
        }),
        first_harmonic: Some(FirstHarmonic {
            frequency_hz: m.w / (2.0 * PI),
            x_amplitude_m: m.x.norm(),
            y_amplitude_m: m.y,
            phase_deg: m.x.arg().to_degrees(),
            pv_work_j: h.work,
            load_power_w: load,
        }),
        iterations,
        harmonics: 1,
    };
    if !crate::numeric::finite::Finite::is_finite(&out) {
        return Err(AnalysisError::ill(
            "the harmonic balance produced a non-finite number",
        ));
    }
    Ok((out, Some(m)))
}

/// A guess for the next continuation point at `at` (in the coordinate `coord` of the points):
/// linear extrapolation from the last two points, or the last one.
fn extrapolate(
    b: &Balance,
    pts: &[(Motion, f64)],
    mode: Mode,
    at: f64,
    coord: impl Fn(&Motion, f64) -> f64,
) -> V6 {
    let n = pts.len();
    let (m2, g2) = pts[n - 1];
    let u2 = b.pack(&m2, g2, mode);
    if n < 2 {
        return u2;
    }
    let (m1, g1) = pts[n - 2];
    let u1 = b.pack(&m1, g1, mode);
    let (c1, c2) = (coord(&m1, g1), coord(&m2, g2));
    if c2 == c1 {
        return u2;
    }
    u2 + (u2 - u1) * ((at - c2) / (c2 - c1))
}

/// The describing-function curve of the continuation's points (thinned to `MAX_CURVE_POINTS`,
/// the last kept): ending at the solution when the last point has g = 1.
fn curve(b: &Balance, pts: &[(Motion, f64)]) -> DescribingCurve {
    let every = pts.len().div_ceil(MAX_CURVE_POINTS - 1).max(1);
    let mut c = DescribingCurve::default();
    let last = pts.len() - 1;
    for (k, (m, g)) in pts.iter().enumerate() {
        if k % every != 0 && k != last {
            continue;
        }
        let l = loop_at(b.e, m.w);
        let z = -l / equivalent_loop(b, m);
        c.y_amplitude_m.push(m.y);
        c.feedback_gain.push(*g);
        c.frequency_hz.push(m.w / (2.0 * PI));
        c.minus_inverse_n_re.push(z.re);
        c.minus_inverse_n_im.push(z.im);
    }
    c
}
