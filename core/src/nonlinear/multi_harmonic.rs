//! The limit cycle by harmonic balance with H harmonics and the mean, evaluated by alternating
//! frequency/time (AFT). The motion is x = Σ_{k≤H} Re(X_k e^{jkθ}), y likewise, θ = ωt; the
//! Schmidt pressure of eq. (7) is sampled on an even grid over one period and projected back
//! onto the harmonics (a DFT); the end stops' forces are integrated on their contact arcs, whose
//! ends (touching, and where the push falls to zero) are located on the series to rounding, so
//! the balance stays smooth in its unknowns and Newton converges. Eqs. (5), (6) at the mean and
//! at every harmonic, with the phase fixed by Im Y₁ = 0, are 4H + 2 real equations for ω and the
//! coefficients, solved by damped Newton from the first-harmonic solution.
//!
//! One harmonic overestimates how much stiff stops stiffen the cycle (it sees the contact's force
//! only through its fundamental); the higher harmonics carry the short, sharp contact and bring
//! the frequency down to the simulated one.

use nalgebra::{DMatrix, DVector};
use std::cell::Cell;
use std::f64::consts::PI;

use super::contact::StopLaw;
use super::engine::Engine;
use crate::analysis::AnalysisError;
use crate::numeric::fourier::{Grid, Series, derivative_matrix, gauss_legendre};
use crate::numeric::roots::{NewtonFailure, NewtonOptions, damped_newton};
use crate::numeric::{C64, Stop, tolerance};

/// Harmonics balanced when the request does not say (1: the first-harmonic describing function
/// alone). On the b10b cycles without load, at b_load 2 and at the maximum-power load, 32 put the
/// frequency within 0.03 % of the simulation's and ∮P dV and the load power within 0.06 %
/// (12 harmonics: frequency within 1.2 %, ∮P dV within 7.5 %; 24: 0.12 %, 0.74 %).
pub const DEFAULT_HARMONICS: usize = 32;

/// Harmonics a request may ask for at most (the solve's cost grows about as their square).
pub const MAX_HARMONICS: usize = 64;

/// A periodic motion of the engine: frequency and the series of x and y in θ = ωt.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicMotion {
    pub w_rad_s: f64,
    pub x: Series,
    pub y: Series,
}

/// The multi-harmonic solution and what it carries.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiHarmonic {
    pub motion: PeriodicMotion,
    /// Half the peak-to-peak excursions of x and y, m (as the simulation measures its strokes).
    pub x_stroke_m: f64,
    pub y_stroke_m: f64,
    /// ∮P dV over the cycle, J.
    pub pv_work_j: f64,
    /// Mean power into the load (its damper, the alternator's load resistance), W.
    pub load_power_w: f64,
    pub iterations: usize,
}

/// The balance of one engine at H harmonics.
struct Aft<'a> {
    e: &'a Engine,
    h: usize,
    grid: Grid,
    gl: (Vec<f64>, Vec<f64>),
    /// Positions in stop widths, ω in the first-harmonic solution's, residual forces in `force`.
    d: f64,
    w0: f64,
    force: f64,
    /// d/dθ on real coefficients.
    derivative: DMatrix<f64>,
    /// The harmonics above `from` have their nonlinear forces scaled by `blend` (1: the engine;
    /// from 0 to 1: the homotopy that adds them to a solution at `from` harmonics).
    from: usize,
    blend: Cell<f64>,
}

impl<'a> Aft<'a> {
    fn new(e: &'a Engine, h: usize, from: usize, w0: f64) -> Self {
        let p = &e.p;
        let n = (tolerance::HB_AFT_SAMPLES_PER_HARMONIC * h).max(tolerance::HB_AFT_MIN_SAMPLES);
        let d = e.c.y_stop_m;
        let stiff = [p.k_d, p.k_p, p.m_d * w0 * w0, p.m_p * w0 * w0]
            .into_iter()
            .fold(f64::MIN_POSITIVE, f64::max);
        Aft {
            e,
            h,
            grid: Grid::new(n, h),
            gl: gauss_legendre(tolerance::HB_CONTACT_NODES),
            d,
            w0,
            force: stiff * d,
            derivative: derivative_matrix(h),
            from,
            blend: Cell::new(1.0),
        }
    }

    /// Unknowns, scaled: ω/ω₀; x₀, then Re X_k, Im X_k; y₀, Re Y₁, then Re Y_k, Im Y_k from k = 2
    /// (Im Y₁ = 0 fixes the phase).
    fn pack(&self, m: &PeriodicMotion) -> DVector<f64> {
        let mut u = Vec::with_capacity(4 * self.h + 2);
        u.push(m.w_rad_s / self.w0);
        let coef = |s: &Series, k: usize| s.0.get(k).copied().unwrap_or_default() / self.d;
        u.push(coef(&m.x, 0).re);
        for k in 1..=self.h {
            let c = coef(&m.x, k);
            u.extend([c.re, c.im]);
        }
        u.push(coef(&m.y, 0).re);
        u.push(coef(&m.y, 1).re);
        for k in 2..=self.h {
            let c = coef(&m.y, k);
            u.extend([c.re, c.im]);
        }
        DVector::from_vec(u)
    }

    fn unpack(&self, u: &DVector<f64>) -> PeriodicMotion {
        let h = self.h;
        let (mut x, mut y) = (Series::zeros(h), Series::zeros(h));
        x.0[0] = C64::new(u[1], 0.0) * self.d;
        for k in 1..=h {
            x.0[k] = C64::new(u[2 * k], u[2 * k + 1]) * self.d;
        }
        let o = 2 * h + 2;
        y.0[0] = C64::new(u[o], 0.0) * self.d;
        y.0[1] = C64::new(u[o + 1], 0.0) * self.d;
        for k in 2..=h {
            y.0[k] = C64::new(u[o + 2 * k - 2], u[o + 2 * k - 1]) * self.d;
        }
        PeriodicMotion {
            w_rad_s: u[0] * self.w0,
            x,
            y,
        }
    }

    /// The harmonics of the gas's pressure deviation P − P₀ from x and y sampled on the grid.
    fn pressure(&self, x: &[f64], y: &[f64]) -> Series {
        let p0 = self.e.p.p0;
        let dp: Vec<f64> = x
            .iter()
            .zip(y)
            .map(|(&x, &y)| self.e.point(x, y).pressure_pa - p0)
            .collect();
        self.grid.project(&dp)
    }

    /// ∮P dV = ∫ (P − P₀) dV/dθ dθ over the period, by the trapezoidal rule on the grid.
    fn work(&self, m: &PeriodicMotion) -> f64 {
        let p = &self.e.p;
        let a_p = p.a - p.a_r;
        let (x, dx) = self.grid.sample(&m.x);
        let (y, dy) = self.grid.sample(&m.y);
        let sum: f64 = (0..self.grid.len())
            .map(|i| (self.e.point(x[i], y[i]).pressure_pa - p.p0) * (-p.a_r * dx[i] - a_p * dy[i]))
            .sum();
        sum * 2.0 * PI / self.grid.len() as f64
    }

    fn stop_laws(&self) -> (StopLaw, StopLaw) {
        let (k, cx, cy) = self.e.stop_constants();
        (
            StopLaw {
                limit: self.e.c.x_stop_m,
                k,
                c: cx,
            },
            StopLaw {
                limit: self.e.c.y_stop_m,
                k,
                c: cy,
            },
        )
    }

    /// The stops' harmonics on the displacer and the piston.
    fn stops(
        &self,
        m: &PeriodicMotion,
        x: (&[f64], &[f64]),
        y: (&[f64], &[f64]),
    ) -> (Series, Series) {
        let (lx, ly) = self.stop_laws();
        let w = m.w_rad_s;
        let cx = lx.contacts(&self.grid, &m.x, x, w);
        let cy = ly.contacts(&self.grid, &m.y, y, w);
        (
            lx.force(&cx, &m.x, w, &self.gl),
            ly.force(&cy, &m.y, w, &self.gl),
        )
    }

    /// Eqs. (5), (6) at the mean and at each harmonic, scaled by `force`, given the harmonics of
    /// the pressure and of the stops' forces.
    fn balance(&self, m: &PeriodicMotion, pr: &Series, sx: &Series, sy: &Series) -> DVector<f64> {
        let p = &self.e.p;
        let a_p = p.a - p.a_r;
        let w = m.w_rad_s;
        let mut r = DVector::zeros(4 * self.h + 2);
        let o = 2 * self.h + 1;
        r[0] = p.k_d * m.x.mean() + p.a_r * pr.mean() - sx.mean();
        r[o] = p.k_p * m.y.mean() + a_p * pr.mean() - sy.mean();
        let j = C64::new(0.0, 1.0);
        for k in 1..=self.h {
            let wk = k as f64 * w;
            let dd = C64::new(p.k_d - p.m_d * wk * wk, wk * (p.b + p.b_d));
            let dp = C64::new(p.k_p - p.m_p * wk * wk, wk * (p.b + p.b_p))
                + self.e.c.load.stiffness_at(C64::new(0.0, wk));
            let (xk, yk) = (m.x.0[k], m.y.0[k]);
            let g = self.weight(k);
            let a = dd * xk - j * wk * p.b * yk + (pr.0[k] * p.a_r - sx.0[k]) * g;
            let b = dp * yk - j * wk * p.b * xk + (pr.0[k] * a_p - sy.0[k]) * g;
            (r[2 * k - 1], r[2 * k]) = (a.re, a.im);
            (r[o + 2 * k - 1], r[o + 2 * k]) = (b.re, b.im);
        }
        r / self.force
    }

    /// The factor on the nonlinear forces at harmonic `k`.
    fn weight(&self, k: usize) -> f64 {
        if k > self.from { self.blend.get() } else { 1.0 }
    }

    fn residual(&self, u: &DVector<f64>) -> DVector<f64> {
        let m = self.unpack(u);
        let (x, dx) = self.grid.sample(&m.x);
        let (y, dy) = self.grid.sample(&m.y);
        let pr = self.pressure(&x, &y);
        let (sx, sy) = self.stops(&m, (&x, &dx), (&y, &dy));
        self.balance(&m, &pr, &sx, &sy)
    }

    /// Which coefficient unknown `c` (from 1) is: of x or of y, and its index in the real layout
    /// of that series (`fourier::to_real`).
    fn coefficient(&self, c: usize) -> (bool, usize) {
        let o = 2 * self.h + 2;
        if c < o {
            (true, c - 1)
        } else {
            // y₀, Re Y₁, then Re Y_k, Im Y_k from k = 2 (Im Y₁, index 2, is held at 0).
            (false, if c - o < 2 { c - o } else { c - o + 1 })
        }
    }

    /// The Jacobian at `u`. The coefficients' columns are exact: the linear parts (the balance
    /// of a unit coefficient alone), the pressure's (the AFT product rule,
    /// `fourier::product_matrix`, on the gradient of eq. (7) sampled on the grid) and the stops'
    /// (`StopLaw::jacobian`). ω's column by a forward difference (it moves the linear parts and the
    /// stops' damping, not the pressure).
    fn jacobian(&self, u: &DVector<f64>, r: &DVector<f64>) -> DMatrix<f64> {
        let p = &self.e.p;
        let a_p = p.a - p.a_r;
        let h = self.h;
        let n = u.len();
        let mut jac = DMatrix::zeros(n, n);
        let m = self.unpack(u);
        let w = m.w_rad_s;
        let (x, dx) = self.grid.sample(&m.x);
        let (y, dy) = self.grid.sample(&m.y);
        let (mut gx, mut gy) = (Vec::with_capacity(x.len()), Vec::with_capacity(x.len()));
        let dp: Vec<f64> = x
            .iter()
            .zip(&y)
            .map(|(&x, &y)| {
                let (pr, px, py) = self.e.pressure_gradient(x, y);
                gx.push(px);
                gy.push(py);
                pr - p.p0
            })
            .collect();
        let pr = self.grid.project(&dp);
        let (lx, ly) = self.stop_laws();
        let cx = lx.contacts(&self.grid, &m.x, (&x, &dx), w);
        let cy = ly.contacts(&self.grid, &m.y, (&y, &dy), w);
        {
            let step = tolerance::HB_AFT_DIFF_STEP;
            let mut mw = m.clone();
            mw.w_rad_s += step * self.w0;
            let (sx, sy) = self.stops(&mw, (&x, &dx), (&y, &dy));
            let b = self.balance(&mw, &pr, &sx, &sy);
            jac.set_column(0, &((b - r) / step));
        }
        // Per unit of a coefficient (m), the nonlinear forces' harmonics move by these.
        let mx = self.grid.product_matrix(&gx);
        let my = self.grid.product_matrix(&gy);
        let kx = lx.jacobian(&cx, w, h, &self.derivative);
        let ky = ly.jacobian(&cy, w, h, &self.derivative);
        let zero = Series::zeros(h);
        let rows = 2 * h + 1;
        for c in 1..n {
            let (of_x, rc) = self.coefficient(c);
            // The linear parts: the balance of the unit coefficient alone, forces held at zero.
            let mut unit = PeriodicMotion {
                w_rad_s: w,
                x: zero.clone(),
                y: zero.clone(),
            };
            // Index 0 the mean, then Re and Im of each harmonic.
            let z = if rc > 0 && rc % 2 == 0 {
                C64::new(0.0, 1.0)
            } else {
                C64::new(1.0, 0.0)
            };
            let k = rc.div_ceil(2);
            if of_x {
                unit.x.0[k] = z;
            } else {
                unit.y.0[k] = z;
            }
            let mut col = self.balance(&unit, &zero, &zero, &zero) * self.force;
            let (pm, sm, off) = if of_x {
                (&mx, &kx, 0)
            } else {
                (&my, &ky, rows)
            };
            for row in 0..rows {
                let g = self.weight(row.div_ceil(2));
                let v = pm[(row, rc)] * g;
                col[row] += p.a_r * v;
                col[rows + row] += a_p * v;
                col[off + row] -= sm[(row, rc)] * g;
            }
            // Per unit of the scaled unknown: `d` metres, residuals over `force`.
            jac.set_column(c, &(col * (self.d / self.force)));
        }
        jac
    }

    /// The figures of a solved motion.
    fn figures(&self, m: PeriodicMotion, iterations: usize) -> MultiHarmonic {
        let work = self.work(&m);
        let (xh, xl) = m.x.extremes(&self.grid);
        let (yh, yl) = m.y.extremes(&self.grid);
        // Parseval: the load's mean power harmonic by harmonic.
        let load = (1..=self.h)
            .map(|k| {
                let wk = k as f64 * m.w_rad_s;
                self.e.c.load.power(wk, m.y.0[k].norm()).load_w
            })
            .sum();
        MultiHarmonic {
            x_stroke_m: 0.5 * (xh - xl),
            y_stroke_m: 0.5 * (yh - yl),
            pv_work_j: work,
            load_power_w: load,
            motion: m,
            iterations,
        }
    }
}

/// The limit cycle at `h` harmonics from the motion `start` (the first-harmonic solution, its
/// Y₁ real): the solution, or why there is none; given up once `stop` is requested. The
/// harmonics are added in stages (3, 5, 7, 10, 15, 22, … each half as many again, then `h`),
/// each solved from the one before: from one harmonic to many at once Newton starts too far
/// from the cycle (adding harmonics lowers the frequency by up to a sixth on b10b's stops).
pub fn refine(
    e: &Engine,
    start: &PeriodicMotion,
    h: usize,
    stop: &Stop,
) -> Result<Result<MultiHarmonic, String>, AnalysisError> {
    let mut stages = Vec::new();
    let mut k = tolerance::HB_AFT_FIRST_STAGE;
    while k < h {
        stages.push(k);
        k += (k / 2).max(2);
    }
    stages.push(h);
    let solves = Cell::new(0);
    let mut m = start.clone();
    let mut iterations = 0;
    let mut from = 1;
    for &k in &stages {
        match stage(e, &m, k, from, &solves, stop)? {
            Ok((next, its)) => {
                m = next;
                iterations += its;
            }
            Err(why) => {
                let after = if from == 1 {
                    "the first-harmonic solution".to_string()
                } else {
                    format!("the solution at {from}")
                };
                return Ok(Err(format!(
                    "no limit cycle found at {h} harmonics: the balance at {k} from {after} did \
                     not converge ({why})"
                )));
            }
        }
        from = k;
    }
    let aft = Aft::new(e, h, h, start.w_rad_s);
    Ok(Ok(aft.figures(m, iterations)))
}

/// The balance at `h` harmonics from `start`, a solution at `from`: Newton directly, and where
/// that fails (the start lies outside its basin), a homotopy that brings the new harmonics'
/// nonlinear forces in from 0 (where `start` is the solution, the new harmonics zero) to their
/// full size, the step halved where Newton fails and grown where it succeeds.
fn stage(
    e: &Engine,
    start: &PeriodicMotion,
    h: usize,
    from: usize,
    solves: &Cell<usize>,
    stop: &Stop,
) -> Result<Result<(PeriodicMotion, usize), String>, AnalysisError> {
    let aft = Aft::new(e, h, from, start.w_rad_s);
    let u0 = aft.pack(start);
    if let Ok((u, its)) = solve(&aft, u0.clone(), solves, stop)? {
        return Ok(Ok((aft.unpack(&u), its)));
    }
    let (mut u, mut blend, mut its) = (u0, 0.0, 0);
    let mut step = tolerance::HB_AFT_BLEND_STEP;
    while blend < 1.0 {
        let next = (blend + step).min(1.0);
        aft.blend.set(next);
        match solve(&aft, u.clone(), solves, stop)? {
            Ok((v, n)) => {
                (u, blend) = (v, next);
                its += n;
                step = (step * 1.5).min(tolerance::HB_AFT_BLEND_STEP);
            }
            Err(why) => {
                step *= 0.5;
                if step < tolerance::HB_AFT_BLEND_MIN_STEP {
                    return Ok(Err(format!(
                        "the harmonics above {from} came in to {:.0} % of their forces only; {why}",
                        100.0 * blend
                    )));
                }
            }
        }
    }
    Ok(Ok((aft.unpack(&u), its)))
}

/// One Newton solve of `aft` from `u`: the unknowns and the iterations, or why not.
fn solve(
    aft: &Aft,
    u: DVector<f64>,
    solves: &Cell<usize>,
    stop: &Stop,
) -> Result<Result<(DVector<f64>, usize), String>, AnalysisError> {
    solves.set(solves.get() + 1);
    if solves.get() > tolerance::HB_AFT_MAX_SOLVES {
        return Ok(Err(format!(
            "more than {} Newton solves were needed",
            tolerance::HB_AFT_MAX_SOLVES
        )));
    }
    let opts = NewtonOptions {
        residual: tolerance::HB_RESIDUAL_REL,
        max_iter: tolerance::HB_AFT_MAX_ITER,
        max_halvings: tolerance::HB_LINE_SEARCH_HALVINGS,
    };
    let solved = damped_newton(
        u,
        |u| aft.residual(u),
        |u, r| aft.jacobian(u, r),
        &opts,
        stop,
    );
    Ok(match solved {
        Err(NewtonFailure::Stopped) => return Err(AnalysisError::Stopped),
        Err(NewtonFailure::NotFinite) => Err("the balance is not finite".into()),
        Err(NewtonFailure::Singular { residual }) => Err(format!(
            "Newton's Jacobian became singular at a residual of {residual:.3e}"
        )),
        Err(NewtonFailure::NoDescent { residual }) => Err(format!(
            "Newton's steps stopped lowering the residual at {residual:.3e}"
        )),
        Err(NewtonFailure::MaxIter { residual }) => Err(format!(
            "Newton did not converge in {} steps, residual {residual:.3e}",
            tolerance::HB_AFT_MAX_ITER
        )),
        Ok(s) => {
            let m = aft.unpack(&s.u);
            let a = m.y.0[1].norm();
            if a > tolerance::HB_START_AMPLITUDE_REL * aft.e.c.y_stop_m && m.w_rad_s > 0.0 {
                Ok((s.u, s.iterations))
            } else {
                Err(format!(
                    "the balance fell to rest (piston amplitude {a:.3e} m) rather than a cycle"
                ))
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;
    use crate::nonlinear::SimOptions;
    use crate::numeric::roots::forward_jacobian;

    /// b10b's default engine and a motion of a few harmonics past both pairs of stops.
    fn engine_and_motion(h: usize) -> (Engine, PeriodicMotion) {
        let p = presets::b10b().params;
        let e = Engine::new(
            &p,
            SimOptions::default()
                .resolve(&p, &crate::model::Load::None)
                .unwrap(),
        );
        let (mut x, mut y) = (Series::zeros(h), Series::zeros(h));
        x.0[0] = C64::new(5e-4, 0.0);
        x.0[1] = C64::new(7e-3, 6e-3);
        x.0[3] = C64::new(3e-4, 1e-4);
        y.0[1] = C64::new(9.6e-3, 0.0);
        y.0[2] = C64::new(3e-4, 1e-4);
        y.0[3] = C64::new(-2e-4, 1e-4);
        (
            e,
            PeriodicMotion {
                w_rad_s: 100.0,
                x,
                y,
            },
        )
    }

    #[test]
    fn the_balance_s_jacobian_is_the_derivative_of_its_residual() {
        let h = 4;
        let (e, m) = engine_and_motion(h);
        assert!(m.x.extremes(&Grid::new(256, h)).0 > e.c.x_stop_m);
        // Also partway through the homotopy that adds the harmonics above 2.
        for blend in [1.0, 0.3] {
            let aft = Aft::new(&e, h, 2, m.w_rad_s);
            aft.blend.set(blend);
            let u = aft.pack(&m);
            let r = aft.residual(&u);
            let exact = aft.jacobian(&u, &r);
            let fd = forward_jacobian(|u| aft.residual(u), &u, &r, 1e-7);
            for c in 0..u.len() {
                let (a, b) = (exact.column(c), fd.column(c));
                let err = (a - b).amax();
                assert!(
                    err < 1e-5 * (1.0 + b.amax()),
                    "column {c}: {err:.3e} of {:.3e}",
                    b.amax()
                );
            }
        }
    }

    #[test]
    fn a_motion_packed_and_unpacked_is_the_same_motion() {
        let (e, m) = engine_and_motion(4);
        let aft = Aft::new(&e, 4, 4, 90.0);
        let back = aft.unpack(&aft.pack(&m));
        assert!((back.w_rad_s - m.w_rad_s).abs() < 1e-12);
        for (a, b) in
            m.x.0
                .iter()
                .chain(&m.y.0)
                .zip(back.x.0.iter().chain(&back.y.0))
        {
            assert!((a - b).norm() < 1e-17);
        }
        for c in 1..aft.pack(&m).len() {
            let (of_x, rc) = aft.coefficient(c);
            let mut u = DVector::zeros(aft.pack(&m).len());
            u[c] = 1.0;
            let one = aft.unpack(&u);
            let s = if of_x { &one.x } else { &one.y };
            let real = crate::numeric::fourier::to_real(s);
            assert_eq!(real[rc], aft.d, "unknown {c}");
        }
    }
}
