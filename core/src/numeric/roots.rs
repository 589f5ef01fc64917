//! Root finding on a bracket: Brent's method (the `roots` crate) to `tolerance::ROOT_REL` of the
//! bracket's scale, and bisection on a predicate for brackets whose ends are not strict sign changes;
//! and for systems, a damped Newton iteration with a difference Jacobian.

use nalgebra::{DMatrix, DVector};

use super::{Stop, tolerance};

/// Brent's method stops when the bracket is below `tolerance::ROOT_REL` of the range's scale, or
/// the function is exactly zero.
struct RelConvergence {
    abs: f64,
}

impl roots::Convergency<f64> for RelConvergence {
    fn is_root_found(&mut self, y: f64) -> bool {
        y == 0.0
    }
    fn is_converged(&mut self, x1: f64, x2: f64) -> bool {
        (x1 - x2).abs() <= self.abs
    }
    fn is_iteration_limit_reached(&mut self, iter: usize) -> bool {
        iter >= tolerance::ROOT_MAX_ITER
    }
}

/// The root of `f` between `a` and `b` to `tolerance::ROOT_REL` of `scale` — or to a few units in
/// the last place of the ends, where that is coarser (a bracket cannot shrink below them, and
/// asking for less would only run out of iterations) — or `None` when `f` does not change sign
/// strictly between them (or the iteration fails).
pub fn brent(f: impl FnMut(f64) -> f64, a: f64, b: f64, scale: f64) -> Option<f64> {
    let ulps = 4.0 * f64::EPSILON * a.abs().max(b.abs());
    let mut conv = RelConvergence {
        abs: (tolerance::ROOT_REL * scale.abs())
            .max(ulps)
            .max(f64::MIN_POSITIVE),
    };
    roots::find_root_brent(a, b, f, &mut conv).ok()
}

/// The maximum of a unimodal `f` on [a, b] by golden-section search, to `tol` (at most
/// `tolerance::GOLDEN_MAX_ITER` steps): the middle of the last bracket. NaN counts as lowest.
pub fn golden_max(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let val = |x: f64| {
        let y = f(x);
        if y.is_nan() { f64::NEG_INFINITY } else { y }
    };
    let (mut a, mut b) = (a.min(b), a.max(b));
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (val(c), val(d));
    for _ in 0..tolerance::GOLDEN_MAX_ITER {
        if b - a <= tol {
            break;
        }
        if fc >= fd {
            (b, d, fd) = (d, c, fc);
            c = b - g * (b - a);
            fc = val(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + g * (b - a);
            fd = val(d);
        }
    }
    0.5 * (a + b)
}

/// Where `on_a_side` stops holding between `a` (where it is taken to hold, unevaluated: the end may
/// be marginal) and `b`, by bisection to `tolerance::ROOT_REL` of the larger end.
pub fn bisect(mut on_a_side: impl FnMut(f64) -> bool, mut a: f64, mut b: f64) -> f64 {
    for _ in 0..tolerance::ROOT_MAX_ITER {
        let m = 0.5 * (a + b);
        if on_a_side(m) {
            a = m;
        } else {
            b = m;
        }
        if (b - a).abs() <= tolerance::ROOT_REL * a.abs().max(b.abs()) {
            break;
        }
    }
    0.5 * (a + b)
}

/// How a damped Newton iteration on a system ended without a solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NewtonFailure {
    /// The host asked the work to stop.
    Stopped,
    /// The residual was not finite at the start.
    NotFinite,
    /// The Jacobian could not be solved.
    Singular { residual: f64 },
    /// No step along Newton's direction lowered the residual.
    NoDescent { residual: f64 },
    /// The iterations ran out; the largest residual left.
    MaxIter { residual: f64 },
}

/// A system solved: the unknowns, the Newton steps taken and the largest residual left.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonSolution {
    pub u: DVector<f64>,
    pub iterations: usize,
    pub residual: f64,
}

/// What a damped Newton iteration aims at and may spend.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions {
    /// Converged when every residual is below this.
    pub residual: f64,
    pub max_iter: usize,
    /// Halvings of the step tried before giving up on a direction.
    pub max_halvings: usize,
}

/// The Jacobian of `f` at `u` (where it is `r`) by forward differences of step `h` in the
/// unknowns' units (scale them to order one).
pub fn forward_jacobian(
    mut f: impl FnMut(&DVector<f64>) -> DVector<f64>,
    u: &DVector<f64>,
    r: &DVector<f64>,
    h: f64,
) -> DMatrix<f64> {
    let mut jac = DMatrix::<f64>::zeros(r.len(), u.len());
    for c in 0..u.len() {
        let mut up = u.clone();
        up[c] += h;
        jac.set_column(c, &((f(&up) - r) / h));
    }
    jac
}

/// Newton's method on F(u) = 0 from `u`, with the Jacobian `jac(u, F(u))` and a backtracking
/// line search on |F|: a full step where it lowers the residual, else the first of its halvings
/// that does. Checks `stop` before each step.
pub fn damped_newton(
    mut u: DVector<f64>,
    mut f: impl FnMut(&DVector<f64>) -> DVector<f64>,
    mut jac: impl FnMut(&DVector<f64>, &DVector<f64>) -> DMatrix<f64>,
    opts: &NewtonOptions,
    stop: &Stop,
) -> Result<NewtonSolution, NewtonFailure> {
    let finite = |r: &DVector<f64>| r.iter().all(|v| v.is_finite());
    let mut r = f(&u);
    if !finite(&r) {
        return Err(NewtonFailure::NotFinite);
    }
    for it in 0..=opts.max_iter {
        let residual = r.amax();
        if residual < opts.residual {
            return Ok(NewtonSolution {
                u,
                iterations: it,
                residual,
            });
        }
        if it == opts.max_iter {
            break;
        }
        if stop.requested() {
            return Err(NewtonFailure::Stopped);
        }
        let Some(step) = jac(&u, &r).lu().solve(&(-&r)) else {
            return Err(NewtonFailure::Singular { residual });
        };
        let norm = r.norm();
        let mut t = 1.0;
        let mut moved = false;
        for _ in 0..=opts.max_halvings {
            let cand = &u + &step * t;
            let rc = f(&cand);
            if finite(&rc) && rc.norm() < norm {
                u = cand;
                r = rc;
                moved = true;
                break;
            }
            t *= 0.5;
        }
        if !moved {
            return Err(NewtonFailure::NoDescent { residual });
        }
    }
    Err(NewtonFailure::MaxIter { residual: r.amax() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_a_root_to_the_relative_tolerance() {
        let r = brent(|x| x * x - 2.0, 1.0, 2.0, 2.0).unwrap();
        assert!((r - 2f64.sqrt()).abs() <= 2.0 * tolerance::ROOT_REL * 2.0);
        assert_eq!(brent(|x| x * x + 1.0, -1.0, 1.0, 1.0), None);
    }

    #[test]
    fn bisection_finds_where_a_predicate_flips() {
        let r = bisect(|x| x < 0.3, 0.0, 1.0);
        assert!((r - 0.3).abs() <= 2.0 * tolerance::ROOT_REL);
        let r = bisect(|x| x > 0.3, 1.0, 0.0);
        assert!((r - 0.3).abs() <= 2.0 * tolerance::ROOT_REL);
    }

    #[test]
    fn golden_section_finds_the_top_of_a_peak_to_its_tolerance() {
        // −(x − 0.3)² on [0, 1], its ends given either way round; a lopsided bracket; a peak
        // with NaN (counted lowest) on its left; a maximum at an end.
        let peak = |x: f64| -(x - 0.3) * (x - 0.3);
        for (a, b, tol) in [
            (0.0, 1.0, 1e-9),
            (1.0, 0.0, 1e-9),
            (-2.0, 5.0, 1e-7),
            (0.0, 1.0, 1e-3),
        ] {
            let x = golden_max(peak, a, b, tol);
            assert!((x - 0.3).abs() <= tol, "[{a}, {b}] to {tol}: {x}");
        }
        let nan_left = |x: f64| if x < 0.2 { f64::NAN } else { peak(x) };
        assert!((golden_max(nan_left, 0.0, 1.0, 1e-9) - 0.3).abs() <= 1e-9);
        assert!((golden_max(|x| x, 0.0, 1.0, 1e-9) - 1.0).abs() <= 1e-9);
        // Asked for nothing coarser than a double: the iteration limit ends it, at the peak.
        assert!((golden_max(peak, 0.0, 1.0, 0.0) - 0.3).abs() <= 1e-8);
    }

    #[test]
    fn a_search_stops_at_its_tolerance_not_at_its_iteration_limit() {
        use std::cell::Cell;
        // Golden section on [0, 1] to 0.1: the bracket shrinks by g = 0.618 a step, so 5 steps
        // (0.618⁵ = 0.09) and the 2 first points: 7 evaluations.
        let calls = Cell::new(0);
        let x = golden_max(
            |x| {
                calls.set(calls.get() + 1);
                -(x - 0.3) * (x - 0.3)
            },
            0.0,
            1.0,
            0.1,
        );
        assert!((x - 0.3).abs() <= 0.1);
        assert_eq!(calls.get(), 7);
        // Bisection on [1000, 2000] to ROOT_REL of the larger end, 1e-12 × ~1234.5: the first k
        // with 1000/2^k below it, worked out here (k = 50), one evaluation a step.
        let calls = Cell::new(0);
        let root = 1234.5;
        let r = bisect(
            |x| {
                calls.set(calls.get() + 1);
                x < root
            },
            1000.0,
            2000.0,
        );
        let mut width = 1000.0_f64;
        let mut k = 0;
        while width > tolerance::ROOT_REL * root {
            width /= 2.0;
            k += 1;
        }
        assert!((r - root).abs() <= width, "{r}");
        assert!(
            (k - 1..=k + 1).contains(&calls.get()),
            "{} steps, {k} expected",
            calls.get()
        );
    }

    #[test]
    fn damped_newton_takes_no_step_that_leaves_the_residual_as_it_was() {
        // A flat residual: every step along Newton's direction leaves |F| = 1 exactly, which
        // is no descent.
        let opts = NewtonOptions {
            residual: 1e-9,
            max_iter: 10,
            max_halvings: 5,
        };
        let flat = damped_newton(
            DVector::from_vec(vec![0.0]),
            |_| DVector::from_vec(vec![1.0]),
            |_, _| DMatrix::from_element(1, 1, 1.0),
            &opts,
            &Stop::never(),
        );
        assert_eq!(flat, Err(NewtonFailure::NoDescent { residual: 1.0 }));
    }

    #[test]
    fn damped_newton_halves_a_step_that_raises_the_residual() {
        // F(u) = u − 1 with a Jacobian ten times too small: every full step overshoots, and only
        // its halvings that lower |F| are taken.
        let opts = NewtonOptions {
            residual: 1e-9,
            max_iter: 200,
            max_halvings: 30,
        };
        let f = |u: &DVector<f64>| DVector::from_vec(vec![u[0] - 1.0]);
        let s = damped_newton(
            DVector::from_vec(vec![0.0]),
            f,
            |_, _| DMatrix::from_element(1, 1, 0.1),
            &opts,
            &Stop::never(),
        )
        .unwrap();
        assert!((s.u[0] - 1.0).abs() < 1e-9, "{}", s.u[0]);
        // A residual exactly at the threshold is not below it: one step more.
        let opts = NewtonOptions {
            residual: 0.5,
            ..opts
        };
        let s = damped_newton(
            DVector::from_vec(vec![1.5]),
            f,
            |_, _| DMatrix::from_element(1, 1, 1.0),
            &opts,
            &Stop::never(),
        )
        .unwrap();
        assert_eq!((s.u[0], s.iterations), (1.0, 1));
    }

    #[test]
    fn damped_newton_solves_a_circle_and_a_line_from_far_away() {
        // x² + y² = 4, x = y: (√2, √2) from (10, 1).
        let opts = NewtonOptions {
            residual: 1e-12,
            max_iter: 50,
            max_halvings: 30,
        };
        let f = |u: &DVector<f64>| {
            DVector::from_vec(vec![u[0] * u[0] + u[1] * u[1] - 4.0, u[0] - u[1]])
        };
        let s = damped_newton(
            DVector::from_vec(vec![10.0, 1.0]),
            f,
            |u, r| forward_jacobian(f, u, r, 1e-7),
            &opts,
            &Stop::never(),
        )
        .unwrap();
        assert!((s.u[0] - 2f64.sqrt()).abs() < 1e-12 && (s.u[1] - 2f64.sqrt()).abs() < 1e-12);
        // x² + 1 = 0 has no real root: no step lowers the residual at x = 0's neighbourhood.
        let g = |u: &DVector<f64>| DVector::from_vec(vec![u[0] * u[0] + 1.0]);
        let none = damped_newton(
            DVector::from_vec(vec![0.5]),
            g,
            |u, r| forward_jacobian(g, u, r, 1e-7),
            &opts,
            &Stop::never(),
        );
        assert!(none.is_err());
    }
}
