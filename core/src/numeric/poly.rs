//! Real polynomials and rational functions in s: the algebra behind eqs. (14)-(17).
//!
//! Coefficients are stored in ascending powers: `coef[k]` multiplies `s^k`.

use nalgebra::{Complex, DMatrix};
use std::ops::{Add, Mul, Sub};

use crate::numeric::tolerance;

pub type C64 = Complex<f64>;

#[derive(Debug, Clone, PartialEq)]
pub struct Poly {
    coef: Vec<f64>,
}

impl Poly {
    /// A polynomial from ascending coefficients; trailing zeros are dropped.
    pub fn new(coef: impl Into<Vec<f64>>) -> Self {
        let mut coef = coef.into();
        while coef.len() > 1 && coef.last() == Some(&0.0) {
            coef.pop();
        }
        if coef.is_empty() {
            coef.push(0.0);
        }
        Poly { coef }
    }

    pub fn constant(c: f64) -> Self {
        Poly::new(vec![c])
    }

    /// `c2 s^2 + c1 s + c0`
    pub fn quadratic(c2: f64, c1: f64, c0: f64) -> Self {
        Poly::new(vec![c0, c1, c2])
    }

    /// Ascending coefficients.
    pub fn coef(&self) -> &[f64] {
        &self.coef
    }

    pub fn degree(&self) -> usize {
        self.coef.len() - 1
    }

    pub fn is_zero(&self) -> bool {
        self.coef.iter().all(|&c| c == 0.0)
    }

    pub fn leading(&self) -> f64 {
        *self.coef.last().expect("never empty")
    }

    pub fn scale(&self, k: f64) -> Self {
        Poly::new(self.coef.iter().map(|c| c * k).collect::<Vec<_>>())
    }

    /// p(s) evaluated at a complex point (Horner).
    pub fn eval(&self, s: C64) -> C64 {
        self.coef
            .iter()
            .rev()
            .fold(C64::new(0.0, 0.0), |acc, &c| acc * s + c)
    }

    /// p(jw) split into real and imaginary parts without complex arithmetic.
    pub fn eval_jw(&self, w: f64) -> C64 {
        // (jw)^k cycles through 1, j, -1, -j.
        let (mut re, mut im, mut wk) = (0.0, 0.0, 1.0);
        for (k, &c) in self.coef.iter().enumerate() {
            let t = c * wk;
            match k % 4 {
                0 => re += t,
                1 => im += t,
                2 => re -= t,
                _ => im -= t,
            }
            wk *= w;
        }
        C64::new(re, im)
    }

    pub fn eval_real(&self, x: f64) -> f64 {
        self.coef.iter().rev().fold(0.0, |acc, &c| acc * x + c)
    }

    pub fn derivative(&self) -> Self {
        if self.coef.len() == 1 {
            return Poly::constant(0.0);
        }
        Poly::new(
            self.coef
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, &c)| c * k as f64)
                .collect::<Vec<_>>(),
        )
    }

    /// p(w s): the same polynomial in a rescaled variable.
    pub fn rescaled(&self, w: f64) -> Self {
        let mut wk = 1.0;
        let coef: Vec<f64> = self
            .coef
            .iter()
            .map(|&c| {
                let v = c * wk;
                wk *= w;
                v
            })
            .collect();
        Poly::new(coef)
    }

    /// The real polynomials q_r, q_i with p(jw) = q_r(w) + j q_i(w).
    pub fn split_jw(&self) -> (Poly, Poly) {
        let mut re = vec![0.0; self.coef.len()];
        let mut im = vec![0.0; self.coef.len()];
        for (k, &c) in self.coef.iter().enumerate() {
            match k % 4 {
                0 => re[k] = c,
                1 => im[k] = c,
                2 => re[k] = -c,
                _ => im[k] = -c,
            }
        }
        (Poly::new(re), Poly::new(im))
    }

    /// A scale w0 with |roots| ~ w0: the geometric mean of the root magnitudes,
    /// |c0 / cn|^(1/n), ignoring roots at zero.
    pub fn root_scale(&self) -> f64 {
        let lo = self.coef.iter().position(|&c| c != 0.0).unwrap_or(0);
        let n = self.degree().saturating_sub(lo);
        if n == 0 {
            return 1.0;
        }
        let w = (self.coef[lo] / self.leading()).abs().powf(1.0 / n as f64);
        if w.is_finite() && w > 0.0 { w } else { 1.0 }
    }

    /// All complex roots, from the eigenvalues of the companion matrix of the polynomial in a
    /// rescaled variable (so that its coefficients are of comparable size), then polished by Newton
    /// steps on the original polynomial. `None` if the QR iteration does not converge or the input is
    /// not finite.
    pub fn roots(&self) -> Option<Vec<C64>> {
        if self.coef.iter().any(|c| !c.is_finite()) {
            return None;
        }
        let n = self.degree();
        if n == 0 {
            return Some(Vec::new());
        }
        // Roots at the origin are exact: strip them.
        let zeros = self.coef.iter().position(|&c| c != 0.0)?;
        let mut out = vec![C64::new(0.0, 0.0); zeros];
        let reduced = Poly::new(self.coef[zeros..].to_vec());
        let m = reduced.degree();
        if m == 0 {
            return Some(out);
        }
        let w0 = reduced.root_scale();
        let scaled = reduced.rescaled(w0);
        let lead = scaled.leading();
        let comp = DMatrix::from_fn(m, m, |i, j| {
            if i == 0 {
                -scaled.coef[m - 1 - j] / lead
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        let eig: Vec<C64> =
            match nalgebra::linalg::Schur::try_new(comp, f64::EPSILON, tolerance::EIGEN_MAX_ITER) {
                Some(schur) => schur.complex_eigenvalues().iter().copied().collect(),
                None => aberth_cold(&scaled)?,
            };
        let d = reduced.derivative();
        out.extend(eig.iter().map(|z| reduced.polish(&d, *z * w0)));
        if out.iter().any(|r| !r.re.is_finite() || !r.im.is_finite()) {
            return None;
        }
        Some(out)
    }

    /// Two Newton steps on `r`, a root of this polynomial as the companion matrix gives it (`d`
    /// its derivative), each kept only if it lowers the residual: a multiple root, or a guess in
    /// a Newton cycle, would otherwise wander.
    fn polish(&self, d: &Poly, mut r: C64) -> C64 {
        for _ in 0..2 {
            let p = self.eval(r);
            let dp = d.eval(r);
            if dp.norm() == 0.0 {
                break;
            }
            let cand = r - p / dp;
            // A step to a point that is not finite has no finite residual either, so the
            // residual's test alone would refuse it; the finiteness test says so first.
            if cand.re.is_finite() && cand.im.is_finite() && self.eval(cand).norm() < p.norm() {
                r = cand;
            } else {
                break;
            }
        }
        r
    }

    /// Number of roots with positive real part (beyond the axis tolerance).
    pub fn rhp_roots(&self) -> Option<usize> {
        Some(
            self.roots()?
                .iter()
                .filter(|r| r.re > tolerance::AXIS_REL * r.norm())
                .count(),
        )
    }
}

/// Refines approximations `z` of all roots of the polynomial with ascending coefficients `c` by
/// the Aberth–Ehrlich simultaneous iteration. From good guesses (the roots one step back along a
/// sweep) it converges cubically in two or three sweeps. Returns false, leaving `z` unusable,
/// when it does not converge within the iteration cap.
pub fn aberth(c: &[f64], z: &mut [C64]) -> bool {
    aberth_iter(c, z, tolerance::ABERTH_MAX_ITER)
}

/// p(s) and p'(s) together by Horner's scheme, for ascending coefficients `c`.
fn value_and_slope(c: &[f64], s: C64) -> (C64, C64) {
    let n = c.len() - 1;
    let (mut p, mut dp) = (C64::new(c[n], 0.0), C64::new(0.0, 0.0));
    for &ck in c[..n].iter().rev() {
        dp = dp * s + p;
        p = p * s + ck;
    }
    (p, dp)
}

/// Aberth–Ehrlich for a real polynomial whose roots are all complex-conjugate pairs: only the
/// upper members `u` are iterated, each conjugate standing in for itself in the correction sum,
/// which halves the work of a sweep. Returns false (leaving `u` unusable) when it does not
/// converge or a pair comes within `tolerance::PAIR_SPLIT_REL` of the real axis, where a pair
/// may split into two real roots and the full iteration must take over.
pub fn aberth_pairs(c: &[f64], u: &mut [C64]) -> bool {
    aberth_pairs_iter(c, u, tolerance::ABERTH_MAX_ITER)
}

fn aberth_pairs_iter(c: &[f64], u: &mut [C64], max_iter: usize) -> bool {
    let n = c.len() - 1;
    debug_assert_eq!(2 * u.len(), n);
    let horner = |s: C64| value_and_slope(c, s);
    let tol_sq = tolerance::ABERTH_REL * tolerance::ABERTH_REL;
    for _ in 0..max_iter {
        let mut done = true;
        for i in 0..u.len() {
            let z = u[i];
            let split_sq = tolerance::PAIR_SPLIT_REL * tolerance::PAIR_SPLIT_REL;
            if z.im <= 0.0 || z.im * z.im <= split_sq * z.norm_sqr() {
                return false;
            }
            let (p, dp) = horner(z);
            if p.norm_sqr() == 0.0 {
                continue;
            }
            let ratio = p / dp;
            let mut sum = (z - z.conj()).inv();
            for (j, w) in u.iter().enumerate() {
                if j != i {
                    sum += (z - w).inv() + (z - w.conj()).inv();
                }
            }
            let step = ratio / (C64::new(1.0, 0.0) - ratio * sum);
            if !(step.re.is_finite() && step.im.is_finite()) {
                return false;
            }
            u[i] -= step;
            if step.norm_sqr() > tol_sq * u[i].norm_sqr() {
                done = false;
            }
        }
        if done {
            return u
                .iter()
                .all(|z| z.im > tolerance::PAIR_SPLIT_REL * z.norm());
        }
    }
    false
}

/// All roots by Aberth–Ehrlich from guesses spread on a circle of the roots' geometric-mean
/// radius (off the real axis, so conjugate pairs separate): the fallback for the rare matrices on
/// which the QR iteration stalls (an undamped engine's ±σ ± jω quadruple).
pub fn aberth_cold(p: &Poly) -> Option<Vec<C64>> {
    let n = p.degree();
    let r = p.root_scale();
    let mut z: Vec<C64> = (0..n)
        .map(|k| C64::from_polar(r, 0.4 + 2.0 * std::f64::consts::PI * k as f64 / n as f64))
        .collect();
    aberth_iter(p.coef(), &mut z, tolerance::ABERTH_COLD_MAX_ITER).then_some(z)
}

fn aberth_iter(c: &[f64], z: &mut [C64], max_iter: usize) -> bool {
    let n = c.len() - 1;
    debug_assert_eq!(z.len(), n);
    let horner = |s: C64| value_and_slope(c, s);
    for _ in 0..max_iter {
        let mut done = true;
        for i in 0..n {
            let (p, dp) = horner(z[i]);
            if p.norm_sqr() == 0.0 {
                continue;
            }
            let ratio = p / dp;
            let mut sum = C64::new(0.0, 0.0);
            for (j, zj) in z.iter().enumerate() {
                if j != i {
                    sum += (z[i] - zj).inv();
                }
            }
            let step = ratio / (C64::new(1.0, 0.0) - ratio * sum);
            if !(step.re.is_finite() && step.im.is_finite()) {
                return false;
            }
            z[i] -= step;
            if step.norm_sqr() > tolerance::ABERTH_REL * tolerance::ABERTH_REL * z[i].norm_sqr() {
                done = false;
            }
        }
        if done {
            return true;
        }
    }
    false
}

impl Add for &Poly {
    type Output = Poly;
    fn add(self, o: &Poly) -> Poly {
        let n = self.coef.len().max(o.coef.len());
        Poly::new(
            (0..n)
                .map(|k| self.coef.get(k).unwrap_or(&0.0) + o.coef.get(k).unwrap_or(&0.0))
                .collect::<Vec<_>>(),
        )
    }
}

impl Sub for &Poly {
    type Output = Poly;
    fn sub(self, o: &Poly) -> Poly {
        self + &o.scale(-1.0)
    }
}

impl Mul for &Poly {
    type Output = Poly;
    fn mul(self, o: &Poly) -> Poly {
        let mut c = vec![0.0; self.coef.len() + o.coef.len() - 1];
        for (i, a) in self.coef.iter().enumerate() {
            for (j, b) in o.coef.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(c)
    }
}

/// A ratio of polynomials N(s)/D(s).
#[derive(Debug, Clone, PartialEq)]
pub struct Rational {
    pub num: Poly,
    pub den: Poly,
}

impl Rational {
    pub fn new(num: Poly, den: Poly) -> Self {
        Rational { num, den }
    }

    pub fn eval(&self, s: C64) -> C64 {
        self.num.eval(s) / self.den.eval(s)
    }

    pub fn eval_jw(&self, w: f64) -> C64 {
        self.num.eval_jw(w) / self.den.eval_jw(w)
    }
}

impl Mul for &Rational {
    type Output = Rational;
    fn mul(self, o: &Rational) -> Rational {
        Rational::new(&self.num * &o.num, &self.den * &o.den)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: C64, b: C64) -> bool {
        (a - b).norm() <= 1e-9 * (1.0 + b.norm())
    }

    #[test]
    fn roots_of_a_product_are_the_factors_roots() {
        // (s + 1)(s^2 + 2 s + 5)(s - 3) s
        let p = &(&Poly::new(vec![1.0, 1.0]) * &Poly::quadratic(1.0, 2.0, 5.0))
            * &(&Poly::new(vec![-3.0, 1.0]) * &Poly::new(vec![0.0, 1.0]));
        let r = p.roots().unwrap();
        for want in [
            C64::new(0.0, 0.0),
            C64::new(-1.0, 0.0),
            C64::new(-1.0, 2.0),
            C64::new(-1.0, -2.0),
            C64::new(3.0, 0.0),
        ] {
            assert!(r.iter().any(|&z| close(z, want)), "{want} not in {r:?}");
        }
        assert_eq!(p.rhp_roots(), Some(1));
    }

    #[test]
    fn eval_jw_agrees_with_complex_horner_and_split() {
        let p = Poly::new(vec![2.0, -1.0, 0.5, 3.0, -0.25, 1.5]);
        let (re, im) = p.split_jw();
        for w in [0.0, 0.3, 1.0, 7.5] {
            let a = p.eval(C64::new(0.0, w));
            assert!(close(p.eval_jw(w), a));
            assert!(close(C64::new(re.eval_real(w), im.eval_real(w)), a));
        }
    }

    #[test]
    fn aberth_polishes_rough_guesses_to_the_companion_roots() {
        let p = &Poly::quadratic(1.0, 2.0, 5.0) * &Poly::quadratic(2.0, 30.0, 400.0);
        let exact = p.roots().unwrap();
        let mut z: Vec<C64> = exact.iter().map(|r| r * C64::new(1.05, 0.03)).collect();
        assert!(aberth(p.coef(), &mut z));
        for (a, b) in z.iter().zip(&exact) {
            assert!(close(*a, *b), "{a} vs {b}");
        }
    }

    #[test]
    fn pair_iteration_finds_conjugate_roots_and_refuses_near_real_ones() {
        let p = &Poly::quadratic(1.0, 2.0, 5.0) * &Poly::quadratic(1.0, 30.0, 400.0);
        let exact = p.roots().unwrap();
        let mut u: Vec<C64> = exact
            .iter()
            .filter(|z| z.im > 0.0)
            .map(|z| z * C64::new(1.03, 0.02))
            .collect();
        assert!(aberth_pairs(p.coef(), &mut u));
        for z in &u {
            assert!(exact.iter().any(|e| close(*z, *e)), "{z}");
        }
        // (s + 1)(s + 2)(s² + 2s + 5): a real pair cannot be found as a conjugate pair.
        let q = &(&Poly::new(vec![1.0, 1.0]) * &Poly::new(vec![2.0, 1.0]))
            * &Poly::quadratic(1.0, 2.0, 5.0);
        let mut u = vec![C64::new(-1.5, 0.1), C64::new(-1.0, 2.0)];
        assert!(!aberth_pairs(q.coef(), &mut u));
    }

    #[test]
    fn badly_scaled_roots_are_found_accurately() {
        // (s + 1e-3)(s + 1e4): coefficients span seven decades.
        let p = Poly::new(vec![10.0, 1e4 + 1e-3, 1.0]);
        let mut r: Vec<f64> = p.roots().unwrap().iter().map(|z| z.re).collect();
        r.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert!((r[0] + 1e4).abs() < 1e-8 * 1e4);
        assert!((r[1] + 1e-3).abs() < 1e-9 * 1e-3 * 1e3);
    }

    #[test]
    fn a_polynomial_s_derivative_zero_test_and_root_scale() {
        // 3 + 2s + 5s²: 2 + 10s; a constant's derivative is 0.
        assert_eq!(
            Poly::new(vec![3.0, 2.0, 5.0]).derivative().coef(),
            &[2.0, 10.0]
        );
        assert_eq!(Poly::new(vec![3.0, 2.0]).derivative().coef(), &[2.0]);
        assert_eq!(Poly::constant(4.0).derivative().coef(), &[0.0]);
        assert!(Poly::constant(0.0).is_zero() && Poly::new(vec![0.0, 0.0]).is_zero());
        assert!(!Poly::new(vec![0.0, 1.0]).is_zero() && !Poly::constant(-2.0).is_zero());
        // The geometric mean of the roots' magnitudes: (s − 10)(s − 1000) → 100; roots at 0 left
        // out, s²(s + 4)(s + 9) → 6; no root but at 0 → 1; a constant → 1.
        let scale = |c: Vec<f64>| Poly::new(c).root_scale();
        let near = |x: f64, want: f64| assert!((x - want).abs() < 1e-12 * want, "{x} vs {want}");
        near(scale(vec![10_000.0, -1010.0, 1.0]), 100.0);
        near(scale(vec![0.0, 0.0, 36.0, 13.0, 1.0]), 6.0);
        assert_eq!(scale(vec![0.0, 0.0, 5.0]), 1.0);
        assert_eq!(scale(vec![7.0]), 1.0);
        // A negative ratio is a magnitude: (s − 2)(s + 8) = s² + 6s − 16 → 4.
        near(scale(vec![-16.0, 6.0, 1.0]), 4.0);
        // A ratio that overflows (1e300 / 1e-300): no scale, 1.
        assert_eq!(scale(vec![1e300, 0.0, 1e-300]), 1.0);
        // One that underflows to 0 (1e-300 / 1e300, square root 0): 1, not 0.
        assert_eq!(scale(vec![1e-300, 0.0, 0.0, 1e300]), 1.0);
    }

    #[test]
    fn polishing_takes_newton_steps_that_lower_the_residual_and_no_other() {
        // s² − 2 from 1.4: the two Newton steps worked out here.
        let p = Poly::new(vec![-2.0, 0.0, 1.0]);
        let d = p.derivative();
        let mut want = 1.4_f64;
        for _ in 0..2 {
            want -= (want * want - 2.0) / (2.0 * want);
        }
        let r = p.polish(&d, C64::new(1.4, 0.0));
        assert!((r.re - want).abs() < 1e-15 && r.im == 0.0, "{r}");
        assert!(
            (r.re - 2f64.sqrt()).abs() < 2e-9,
            "two quadratic steps from 1.4e-2 off"
        );
        // At a zero of the derivative (s = 0) no step is taken.
        assert_eq!(p.polish(&d, C64::new(0.0, 0.0)), C64::new(0.0, 0.0));
        // s³ − 2s + 2 from 1.1 (|p| = 1.131): Newton's step goes to 0.406, where |p| = 1.255 is
        // higher, so it is refused and the guess kept.
        let q = Poly::new(vec![2.0, -2.0, 0.0, 1.0]);
        assert_eq!(
            q.polish(&q.derivative(), C64::new(1.1, 0.0)),
            C64::new(1.1, 0.0)
        );
        // A step that leaves the residual as it was is no better: a flat |p| = 5 (and a slope of
        // 1 given for it, so that Newton steps) keeps the guess.
        let flat = Poly::constant(5.0);
        let z = flat.polish(&Poly::constant(1.0), C64::new(0.0, 0.0));
        assert_eq!(z, C64::new(0.0, 0.0));
        // A complex pair polished on s² + 2s + 5 (roots −1 ± 2j).
        let c = Poly::quadratic(1.0, 2.0, 5.0);
        let z = c.polish(&c.derivative(), C64::new(-1.001, 2.001));
        assert!((z - C64::new(-1.0, 2.0)).norm() < 1e-10, "{z}");
    }

    #[test]
    fn a_pair_within_the_split_tolerance_of_the_axis_is_refused() {
        // s² + 20s + 500: −10 ± 20j. A guess −10 + yj is refused where y ≤ PAIR_SPLIT_REL·|z|
        // (|z| ≈ 10 here), taken and iterated to the pair where y is ten times that.
        let c = [500.0, 20.0, 1.0];
        let rel = tolerance::PAIR_SPLIT_REL;
        for (y, found) in [
            (0.5 * rel * 10.0, false),
            (10.0 * rel * 10.0, true),
            (0.0, false),
        ] {
            let mut u = [C64::new(-10.0, y)];
            assert_eq!(aberth_pairs(&c, &mut u), found, "from −10 + {y}j");
            if found {
                assert!((u[0] - C64::new(-10.0, 20.0)).norm() < 1e-12, "{}", u[0]);
            }
        }
        let mut below = [C64::new(-10.0, -20.0)];
        assert!(
            !aberth_pairs(&c, &mut below),
            "the lower member is not a pair's upper one"
        );
    }

    #[test]
    fn a_root_counts_in_the_right_half_plane_beyond_the_axis_tolerance_of_its_size() {
        // σ ± 100j: on the axis while σ ≤ AXIS_REL·100 = 1e-8, in the right half-plane above.
        let pair = |sigma: f64| Poly::quadratic(1.0, -2.0 * sigma, sigma * sigma + 1e4);
        assert_eq!(pair(1e-9).rhp_roots(), Some(0));
        assert_eq!(pair(1e-7).rhp_roots(), Some(2));
        assert_eq!(pair(-1e-7).rhp_roots(), Some(0));
    }

    #[test]
    fn aberth_converges_cubically_from_guesses_near_the_roots() {
        // From guesses 1 % off, a cubic iteration has its error at 1e-6 after one sweep and at
        // rounding after two; the third sees a step below ABERTH_REL and ends. Newton's method
        // (a wrong or missing correction sum) needs a sweep more.
        let p = &Poly::quadratic(1.0, 2.0, 5.0) * &Poly::quadratic(1.0, 6.0, 25.0);
        let exact = [C64::new(-1.0, 2.0), C64::new(-3.0, 4.0)];
        let near = |z: &C64| z * C64::new(1.01, 0.0);
        let mut u: Vec<C64> = exact.iter().map(near).collect();
        assert!(aberth_pairs_iter(p.coef(), &mut u, 3));
        for (z, e) in u.iter().zip(&exact) {
            assert!((z - e).norm() < 1e-13 * e.norm(), "{z}");
        }
        let mut z: Vec<C64> = exact
            .iter()
            .flat_map(|e| [near(e), near(&e.conj())])
            .collect();
        assert!(aberth_iter(p.coef(), &mut z, 3));
        for e in exact.iter().flat_map(|e| [*e, e.conj()]) {
            assert!(
                z.iter().any(|r| (r - e).norm() < 1e-13 * e.norm()),
                "{e} not in {z:?}"
            );
        }
    }

    #[test]
    fn the_cold_start_finds_every_root_from_a_circle() {
        // (s + 1)(s + 2)(s² + 2s + 5)(s² + 0.2s + 100): real roots, a slow pair, a fast one.
        let p = &(&(&Poly::new(vec![1.0, 1.0]) * &Poly::new(vec![2.0, 1.0]))
            * &Poly::quadratic(1.0, 2.0, 5.0))
            * &Poly::quadratic(1.0, 0.2, 100.0);
        let z = aberth_cold(&p).unwrap();
        let root_100 = (100.0_f64 - 0.01).sqrt();
        for want in [
            C64::new(-1.0, 0.0),
            C64::new(-2.0, 0.0),
            C64::new(-1.0, 2.0),
            C64::new(-1.0, -2.0),
            C64::new(-0.1, root_100),
            C64::new(-0.1, -root_100),
        ] {
            assert!(z.iter().any(|&r| close(r, want)), "{want} not in {z:?}");
        }
    }

    #[test]
    fn pairs_converge_at_any_scale_of_the_roots() {
        // Two pairs of some 2.6e4 and 3.1e4 that no double holds exactly, so that p's rounding
        // is not exactly 0 at them: the convergence test is relative to the roots' size.
        let pair = |b: f64, c: f64| C64::new(-b / 2.0, (c - b * b / 4.0).sqrt());
        let (b1, c1, b2, c2) = (
            2.2e4 + 1.0 / 3.0,
            7.77e8 + 0.1,
            1.3e4 + 1.0 / 7.0,
            9.9e8 + 0.3,
        );
        let p = &Poly::quadratic(1.0, b1, c1) * &Poly::quadratic(1.0, b2, c2);
        let exact = [pair(b1, c1), pair(b2, c2)];
        let mut u: Vec<C64> = exact.iter().map(|r| r * C64::new(1.02, 0.01)).collect();
        assert!(aberth_pairs(p.coef(), &mut u));
        for (z, e) in u.iter().zip(&exact) {
            assert!((z - e).norm() < 1e-12 * e.norm(), "{z} vs {e}");
        }
        let mut z: Vec<C64> = exact
            .iter()
            .flat_map(|e| [e * 1.02, e.conj() * 0.99])
            .collect();
        assert!(aberth(p.coef(), &mut z));
    }

    #[test]
    fn a_rational_function_is_its_numerator_over_its_denominator() {
        // (1 + s) / (2 + s²) at s = 1 + j: (2 + j) / (2 + 2j) = (6 − 2j) / 8.
        let r = Rational::new(Poly::new(vec![1.0, 1.0]), Poly::new(vec![2.0, 0.0, 1.0]));
        let v = r.eval(C64::new(1.0, 1.0));
        assert!((v - C64::new(0.75, -0.25)).norm() < 1e-15, "{v}");
    }
}
