//! Closed-loop poles of eqs. (5), (6), (12) and what each says: running (right half-plane) or
//! decaying, its frequency, damping ratio and natural frequency.

use serde::Serialize;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::error::AnalysisError;
use crate::impl_finite;
use crate::numeric::tolerance;
use nalgebra::{Dim, Matrix, Storage};

use crate::model::linear::{
    characteristic, eigenvalues, loaded_characteristic, loaded_state_matrix, state_matrix,
};
use crate::model::{Field, Linear, Load, ParamName, Params};
use crate::numeric::poly::{aberth, aberth_pairs};
use crate::numeric::{C64, Real};

/// One closed-loop pole.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Pole {
    pub re: f64,
    pub im: f64,
    /// ζ = −Re/|s|: negative for a growing (running) mode.
    pub damping_ratio: f64,
    /// |s|, rad/s.
    pub natural_frequency_rad_s: f64,
    /// |Im s| / 2π, Hz.
    pub frequency_hz: f64,
}
impl_finite!(Pole {
    re,
    im,
    damping_ratio,
    natural_frequency_rad_s,
    frequency_hz
});

impl Pole {
    pub fn new(z: C64) -> Self {
        let wn = z.norm();
        Pole {
            re: z.re,
            im: z.im,
            damping_ratio: if wn > 0.0 { -z.re / wn } else { 1.0 },
            natural_frequency_rad_s: wn,
            frequency_hz: z.im.abs() / (2.0 * PI),
        }
    }
}

/// A model whose coefficients are finite and of a size double precision resolves.
pub fn linear(p: &Params) -> Result<Linear, AnalysisError> {
    check_state(&state_matrix(p))?;
    Ok(Linear::new(p))
}

/// The loaded machine's model, checked as `linear` on its whole state matrix; the bare engine's
/// without a load.
pub fn linear_loaded(p: &Params, load: &Load) -> Result<Linear, AnalysisError> {
    if load.is_none() {
        return linear(p);
    }
    check_state(&loaded_state_matrix(p, load))?;
    Ok(Linear::loaded(p, load))
}

/// The poles' order everywhere: largest real part first, the positive imaginary part first within
/// a conjugate pair (one comparator, so one sort in each module's code).
pub fn dominant_first(a: &C64, b: &C64) -> std::cmp::Ordering {
    b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im))
}

/// Every closed-loop pole of the machine (the load's included), sorted as `closed_loop`.
pub fn machine_closed_loop(lin: &Linear) -> Result<Vec<C64>, AnalysisError> {
    let mut poles = lin
        .machine_poles()
        .ok_or_else(|| AnalysisError::ill("the eigenvalue iteration did not converge"))?;
    poles.sort_by(dominant_first);
    Ok(poles)
}

/// The loaded machine's leading pole (largest real part), from its state matrix alone: what a
/// search over a parameter or a load field asks at each value.
pub fn leading_pole(p: &Params, load: &Load) -> Result<C64, AnalysisError> {
    let m = loaded_state_matrix(p, load);
    check_state(&m)?;
    Ok(rightmost(&cold_poles(m, &loaded_characteristic(p, load))?))
}

/// Every pole from the checked state matrix `m`, the characteristic polynomial's roots `c` where
/// the eigenvalue iteration does not converge.
fn cold_poles(
    m: nalgebra::DMatrix<f64>,
    c: &crate::numeric::Poly,
) -> Result<Vec<C64>, AnalysisError> {
    eigenvalues(m)
        .or_else(|| c.roots())
        .filter(|z| !z.is_empty())
        .ok_or_else(|| AnalysisError::ill("the eigenvalue iteration did not converge"))
}

/// The pole of largest real part (the first of equals).
fn rightmost(z: &[C64]) -> C64 {
    z.iter()
        .copied()
        .fold(z[0], |m, z| if z.re > m.re { z } else { m })
}

fn check_state<R: Dim, C: Dim, S: Storage<f64, R, C>>(
    state: &Matrix<f64, R, C, S>,
) -> Result<(), AnalysisError> {
    if state.iter().any(|v| v.is_nan()) {
        return Err(AnalysisError::ill(
            "a state-matrix entry is not a number; rescale the parameters",
        ));
    }
    let worst = state.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if !worst.is_finite() || worst > tolerance::ILL_CONDITIONED {
        return Err(AnalysisError::ill(format!(
            "a state-matrix entry reaches {worst:e}; rescale the parameters"
        )));
    }
    let tiny = state
        .iter()
        .filter(|v| **v != 0.0)
        .fold(f64::INFINITY, |m, v| m.min(v.abs()));
    if tiny < 1.0 / tolerance::ILL_CONDITIONED {
        return Err(AnalysisError::ill(format!(
            "a state-matrix entry is as small as {tiny:e}; rescale the parameters"
        )));
    }
    Ok(())
}

/// Closed-loop poles along a sweep of one parameter, each step started from the last step's
/// poles (Aberth–Ehrlich on the characteristic polynomial, a few hundred nanoseconds), falling
/// back to the state matrix's eigenvalues at the first step or when the iteration does not
/// converge. The order of the poles returned is arbitrary. `N` is the machine's order: 4 for
/// the bare engine (and a load that adds no state), 4 + the load's states otherwise.
pub struct Tracker<'a, const N: usize = 4> {
    base: &'a Params,
    name: Field,
    load: Load,
    last: Option<[C64; N]>,
}

impl<'a> Tracker<'a, 4> {
    /// Along `name` for the bare engine.
    pub fn new(base: &'a Params, name: ParamName) -> Self {
        Tracker::loaded(base, name.into(), Load::None)
    }
}

impl<'a, const N: usize> Tracker<'a, N> {
    /// Along `name` (a parameter or a field of the load) for the engine with `load`; the
    /// machine's order along it must be `N`.
    pub fn loaded(base: &'a Params, name: Field, load: Load) -> Self {
        Tracker {
            base,
            name,
            load,
            last: None,
        }
    }

    pub fn poles(&mut self, v: f64) -> Result<[C64; N], AnalysisError> {
        let (p, load) = self.name.apply(self.base, &self.load, v)?;
        let (bare, loaded);
        let c: &[f64] = if load.is_none() {
            check_state(&state_matrix(&p))?;
            bare = characteristic(&p);
            &bare
        } else {
            check_state(&loaded_state_matrix(&p, &load))?;
            loaded = loaded_characteristic(&p, &load);
            loaded.coef()
        };
        if let Some(mut z) = self.last {
            // Conjugate pairs only (the usual case): iterate only the upper members.
            if let Some(mut u) = upper_pairs(&z)
                && aberth_pairs(c, &mut u)
            {
                let z = std::array::from_fn(|k| {
                    if k % 2 == 0 {
                        u[k / 2]
                    } else {
                        u[k / 2].conj()
                    }
                });
                self.last = Some(z);
                return Ok(z);
            }
            if aberth(c, &mut z) {
                self.last = Some(z);
                return Ok(z);
            }
        }
        let z: [C64; N] = machine_closed_loop(&Linear::loaded(&p, &load))?
            .try_into()
            .map_err(|_| AnalysisError::ill("the machine's order changed along the sweep"))?;
        self.last = Some(z);
        Ok(z)
    }
}

/// The leading pole (largest real part) of the machine along one quantity, each value's poles
/// started from the last value's by Aberth–Ehrlich on the characteristic polynomial (the state
/// matrix's eigenvalues first, and where the iteration does not converge): for a scan that asks
/// many nearby values (the matched load's). One code for every order, unlike `Tracker`: the
/// nonlinear module carries it too, and three copies of it would cost 17 kB there.
pub struct Along<'a> {
    base: &'a Params,
    name: Field,
    load: Load,
    last: Option<Vec<C64>>,
}

impl<'a> Along<'a> {
    /// Along `name` for the engine with `load`.
    pub fn new(base: &'a Params, name: Field, load: Load) -> Self {
        Along {
            base,
            name,
            load,
            last: None,
        }
    }

    pub fn leading(&mut self, v: f64) -> Result<C64, AnalysisError> {
        let (p, load) = self.name.apply(self.base, &self.load, v)?;
        let m = loaded_state_matrix(&p, &load);
        check_state(&m)?;
        let c = loaded_characteristic(&p, &load);
        let warm = self
            .last
            .take()
            .filter(|z| z.len() == c.degree())
            .and_then(|mut z| aberth(c.coef(), &mut z).then_some(z));
        let z = match warm {
            Some(z) => z,
            None => cold_poles(m, &c)?,
        };
        let top = rightmost(&z);
        self.last = Some(z);
        Ok(top)
    }
}

/// The closed-loop poles sorted dominant first (largest real part; positive imaginary part first
/// within a conjugate pair).
pub fn closed_loop(lin: &Linear) -> Result<[C64; 4], AnalysisError> {
    let mut poles = lin
        .poles()
        .ok_or_else(|| AnalysisError::ill("the eigenvalue iteration did not converge"))?;
    poles.sort_by(dominant_first);
    Ok(poles)
}

/// Poles in the right half-plane (beyond the axis tolerance).
pub fn rhp_count(poles: &[C64]) -> usize {
    poles
        .iter()
        .filter(|z| z.re > tolerance::AXIS_REL * z.norm())
        .count()
}

/// Whether some pole sits on the imaginary axis to within the axis tolerance.
pub fn marginal(poles: &[C64]) -> bool {
    poles
        .iter()
        .any(|z| z.re.abs() <= tolerance::AXIS_REL * z.norm())
}

/// The dominant pole: the largest real part, the upper one of a conjugate pair.
pub fn dominant(poles: &[C64]) -> C64 {
    let top = poles[0];
    // Sorted by real part then imaginary part, so a pair's upper member comes first.
    C64::new(top.re, top.im.abs())
}

/// The upper members of the conjugate pairs, by real part, if the roots are all such pairs.
fn upper_pairs(z: &[C64]) -> Option<Vec<C64>> {
    let mut up: Vec<C64> = z.iter().copied().filter(|r| r.im > 0.0).collect();
    if 2 * up.len() != z.len() {
        return None;
    }
    // Each upper root must have its mirror among the lower ones.
    for u in &up {
        let mirrored = z.iter().any(|r| {
            r.im < 0.0
                && (r.conj() - u).norm_sqr()
                    <= tolerance::CONJUGATE_REL * tolerance::CONJUGATE_REL * u.norm_sqr()
        });
        if !mirrored {
            return None;
        }
    }
    up.sort_by(|a, b| a.re.total_cmp(&b.re));
    Some(up)
}

/// The Hurwitz determinant Δ3 = a1·a2·a3 − a0·a3² − a4·a1² of the characteristic quartic: zero
/// exactly where a pole pair sits on the imaginary axis (the Routh array's last pivot times its
/// nonzero predecessors).
pub fn hurwitz(p: &Params) -> f64 {
    hurwitz_of(&characteristic(p))
}

/// Δ3 of characteristic coefficients in any `Real` (with `Dual`s, its exact derivative).
pub fn hurwitz_of<R: Real>(c: &[R; 5]) -> R {
    let [a0, a1, a2, a3, a4] = *c;
    a1 * a2 * a3 - a0 * a3 * a3 - a4 * a1 * a1
}

/// The Hurwitz determinant Δ_{n−1} of a real polynomial of degree n ≥ 2 (ascending coefficients
/// `c`): the determinant of the leading (n−1)×(n−1) block of its Hurwitz matrix
/// H_ij = a_{n−2j+i} (1-based, a_k = 0 outside 0..=n). By Orlando's formula it is
/// (−1)^{n(n−1)/2}·a_n^{n−1}·Π_{i<j}(s_i + s_j) over the roots s: zero where a pole pair sits on
/// the imaginary axis (and where two real roots are ±r), of opposite signs on the two sides of a
/// pair's crossing. For the quartic it is `hurwitz_of`'s Δ3. NaN below degree 2.
pub fn hurwitz_penultimate(c: &[f64]) -> f64 {
    let Some(n) = c.len().checked_sub(1).filter(|&n| n >= 2) else {
        return f64::NAN;
    };
    let a = |k: usize| if k <= n { c[k] } else { 0.0 };
    // Entry (i, j) = a_{n−2j+i−1} (0-based); below a_0 is zero.
    nalgebra::DMatrix::from_fn(n - 1, n - 1, |i, j| {
        (n + i).checked_sub(2 * j + 1).map_or(0.0, a)
    })
    .determinant()
}

/// Whether the engine runs, from the Routh array of its characteristic polynomial: exact for a
/// clear case at a few dozen flops, no roots needed. `None` when a first-column entry is zero to
/// within rounding (a pole on or near the axis): ask the poles instead.
pub fn running_by_routh(p: &Params) -> Result<Option<bool>, AnalysisError> {
    check_state(&state_matrix(p))?;
    let [a0, a1, a2, a3, a4] = characteristic(p);
    let near_zero = |v: f64, scale: f64| v.abs() <= tolerance::ROUTH_REL * scale;
    if near_zero(a3, a4.abs() + a2.abs()) || near_zero(a0, a1.abs() + a2.abs()) {
        return Ok(None);
    }
    let b1 = (a3 * a2 - a4 * a1) / a3;
    if near_zero(b1, a2.abs() + (a4 * a1 / a3).abs()) {
        return Ok(None);
    }
    let c1 = (b1 * a1 - a3 * a0) / b1;
    if near_zero(c1, a1.abs() + (a3 * a0 / b1).abs()) {
        return Ok(None);
    }
    let col = [a4, a3, b1, c1, a0];
    if col.iter().any(|v| !v.is_finite()) {
        return Ok(None);
    }
    let changes = col
        .windows(2)
        .filter(|w| (w[0] > 0.0) != (w[1] > 0.0))
        .count();
    Ok(Some(changes > 0))
}

/// Whether the machine with `load` runs, from the Routh array of its characteristic polynomial
/// (`routh_running`), the whole state matrix checked as `leading_pole` checks it; the bare
/// engine's quartic as `running_by_routh`. `None` where the array cannot tell: ask the poles.
pub fn running_by_routh_loaded(p: &Params, load: &Load) -> Result<Option<bool>, AnalysisError> {
    if load.is_none() {
        return running_by_routh(p);
    }
    check_state(&loaded_state_matrix(p, load))?;
    Ok(routh_running(loaded_characteristic(p, load).coef()))
}

/// Whether a real polynomial (ascending coefficients `c`, any degree) has a root in the open
/// right half-plane, from the first column of its Routh array: a sign change there is a root
/// there. `None` when an entry of that column is zero to within rounding — below
/// `tolerance::ROUTH_REL` of the terms it is the difference of (the second coefficient and the
/// constant term against their neighbours) — a root on or near the axis, or when a coefficient
/// is not finite or the leading one is zero.
pub fn routh_running(c: &[f64]) -> Option<bool> {
    let n = c.len().checked_sub(1)?;
    let near_zero = |v: f64, scale: f64| v.abs() <= tolerance::ROUTH_REL * scale;
    let at = |k: usize| if k <= n { c[k] } else { 0.0 };
    if n == 0
        || c[n] == 0.0
        || c.iter().any(|v| !v.is_finite())
        || near_zero(c[0], at(1).abs() + at(2).abs())
    {
        return None;
    }
    // The first two rows: the coefficients of every other power, from the highest down.
    let width = n / 2 + 1;
    let row = |first: usize| -> Vec<f64> {
        (0..width)
            .map(|j| first.checked_sub(2 * j).map_or(0.0, at))
            .collect()
    };
    let (mut upper, mut lower) = (row(n), row(n - 1));
    if near_zero(lower[0], upper[0].abs() + at_row(&upper, 1).abs()) {
        return None;
    }
    // The first column's sign changes, counted as each row is made; the next row is written over
    // the upper one (entry j reads only the entries after it), then the two swap.
    let mut changes = usize::from((upper[0] > 0.0) != (lower[0] > 0.0));
    for _ in 2..=n {
        let f = upper[0] / lower[0];
        let scale = at_row(&upper, 1).abs() + (f * at_row(&lower, 1)).abs();
        for j in 0..width {
            upper[j] = at_row(&upper, j + 1) - f * at_row(&lower, j + 1);
        }
        if !upper[0].is_finite() || near_zero(upper[0], scale) {
            return None;
        }
        changes += usize::from((upper[0] > 0.0) != (lower[0] > 0.0));
        std::mem::swap(&mut upper, &mut lower);
    }
    Some(changes > 0)
}

/// Entry `j` of a Routh row, 0 past its end.
fn at_row(row: &[f64], j: usize) -> f64 {
    row.get(j).copied().unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;

    fn c(re: f64, im: f64) -> C64 {
        C64::new(re, im)
    }

    #[test]
    fn a_state_matrix_double_precision_cannot_resolve_is_refused_naming_the_entry() {
        let b10b = state_matrix(&presets::b10b().params);
        assert!(check_state(&b10b).is_ok());
        let with = |v: f64| {
            let mut m = b10b;
            m[(1, 0)] = v;
            m
        };
        let big = tolerance::ILL_CONDITIONED;
        // The bounds themselves are taken; zeros are the matrix's structure, not small entries.
        for v in [big, -big, 1.0 / big, 0.0] {
            assert!(check_state(&with(v)).is_ok(), "{v:e}");
        }
        for (v, says) in [
            (2.0 * big, "reaches 2e150"),
            (-2.0 * big, "reaches 2e150"),
            (f64::INFINITY, "reaches inf"),
            (0.5 / big, "as small as"),
            (f64::NAN, "not a number"),
        ] {
            let e = check_state(&with(v)).unwrap_err().to_string();
            assert!(e.contains(says), "{v:e}: {e}");
        }
    }

    #[test]
    fn the_routh_array_leaves_roots_on_or_near_the_axis_to_the_poles() {
        // (s + 1)(s² + ε s + 1): its pair on the left, on the right, on the axis or too near it.
        let with = |e: f64| [1.0, 1.0 + e, 1.0 + e, 1.0];
        assert_eq!(routh_running(&with(1e-3)), Some(false));
        assert_eq!(routh_running(&with(-1e-3)), Some(true));
        assert_eq!(routh_running(&with(0.0)), None);
        assert_eq!(routh_running(&with(1e-12)), None);
        assert_eq!(routh_running(&with(-1e-12)), None);
        // A root at or next to zero: the constant term vanishes against its neighbours.
        assert_eq!(routh_running(&[0.0, 2.0, 3.0, 1.0]), None);
        assert_eq!(routh_running(&[1e-12, 2.0, 3.0, 1.0]), None);
        assert_eq!(routh_running(&[1e-6, 2.0, 3.0, 1.0]), Some(false));
        assert_eq!(routh_running(&[-1e-6, 2.0, 3.0, 1.0]), Some(true));
        // s² + 1: the second row starts at zero; s² + 1e-12 s + 1 next to it.
        assert_eq!(routh_running(&[1.0, 0.0, 1.0]), None);
        assert_eq!(routh_running(&[1.0, 1e-12, 1.0]), None);
        assert_eq!(routh_running(&[1.0, 1e-6, 1.0]), Some(false));
        // Against the sum of the terms, not their product: s² + 5e-10 s + 1e-8.
        assert_eq!(routh_running(&[1e-8, 5e-10, 1.0]), None);
        // The constant term against a1 + a2 (2e-3), not a1·a2 (1e-6).
        assert_eq!(routh_running(&[1e-13, 1e-3, 1e-3, 1.0]), None);
        // A later row's entry against its two terms' sum: 3e-15 of 2e-3 is zero, of their
        // product 1e-6 it would not be; 1e-8 of a1 + f·a0 = 2e-3 is not zero, of a1 + f + a0 it
        // would be.
        assert_eq!(routh_running(&[1e-3, 1e-3 + 3e-15, 1.0, 1.0]), None);
        assert_eq!(routh_running(&[1e-6, 1e-3 + 1e-8, 1e-3, 1.0]), Some(false));
        // First degree; a constant, a zero leading coefficient, a non-finite coefficient.
        assert_eq!(routh_running(&[2.0, 1.0]), Some(false));
        assert_eq!(routh_running(&[-2.0, 1.0]), Some(true));
        assert_eq!(routh_running(&[-2.0, -1.0]), Some(false));
        assert_eq!(routh_running(&[3.0]), None);
        assert_eq!(routh_running(&[]), None);
        assert_eq!(routh_running(&[1.0, 2.0, 0.0]), None);
        assert_eq!(routh_running(&[1.0, f64::NAN, 1.0]), None);
        assert_eq!(routh_running(&[1.0, 2.0, f64::INFINITY]), None);
    }

    /// The ascending coefficients of a_n·Π(s − r) over `roots`, multiplied out in complex
    /// arithmetic (the roots come in conjugate pairs, so the imaginary parts cancel).
    fn from_roots(a_n: f64, roots: &[C64]) -> Vec<f64> {
        let mut c = vec![C64::new(a_n, 0.0)];
        for &r in roots {
            let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
            for (k, &ck) in c.iter().enumerate() {
                next[k + 1] += ck;
                next[k] -= ck * r;
            }
            c = next;
        }
        c.iter().map(|z| z.re).collect()
    }

    /// Orlando's formula: Δ_{n−1} = (−1)^{n(n−1)/2}·a_n^{n−1}·Π_{i<j}(s_i + s_j).
    fn orlando(a_n: f64, roots: &[C64]) -> f64 {
        let n = roots.len();
        let mut prod = C64::new(1.0, 0.0);
        for i in 0..n {
            for j in i + 1..n {
                prod *= roots[i] + roots[j];
            }
        }
        let sign = if (n * (n - 1) / 2).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        sign * a_n.powi(n as i32 - 1) * prod.re
    }

    #[test]
    fn the_hurwitz_determinant_of_any_degree_is_orlando_s_product_of_root_sums() {
        let cases: [(f64, Vec<C64>); 4] = [
            (2.0, vec![c(-1.0, 3.0), c(-1.0, -3.0), c(-0.5, 0.0)]),
            (
                1.5,
                vec![
                    c(-0.2, 5.0),
                    c(-0.2, -5.0),
                    c(-3.0, 1.0),
                    c(-3.0, -1.0),
                    c(-7.0, 0.0),
                ],
            ),
            (
                0.5,
                vec![
                    c(0.3, 2.0),
                    c(0.3, -2.0),
                    c(-1.0, 4.0),
                    c(-1.0, -4.0),
                    c(-2.0, 0.0),
                    c(-9.0, 0.0),
                ],
            ),
            (
                3.0,
                vec![
                    c(-0.1, 80.0),
                    c(-0.1, -80.0),
                    c(-40.0, 9.0),
                    c(-40.0, -9.0),
                    c(-250.0, 0.0),
                ],
            ),
        ];
        for (a_n, roots) in &cases {
            let (got, want) = (
                hurwitz_penultimate(&from_roots(*a_n, roots)),
                orlando(*a_n, roots),
            );
            assert!(
                (got - want).abs() <= 1e-9 * want.abs(),
                "{roots:?}: {got} vs {want}"
            );
        }
        // The quartic's is Δ3 = a1·a2·a3 − a0·a3² − a4·a1².
        let q = [7.0, 3.0, 11.0, 2.0, 0.5];
        let delta3 = q[1] * q[2] * q[3] - q[0] * q[3] * q[3] - q[4] * q[1] * q[1];
        assert!((hurwitz_penultimate(&q) - delta3).abs() <= 1e-12 * delta3.abs());
        // a3 = 0 puts a zero in the first pivot's place (the rows swap): Δ3 = −a4·a1².
        assert_eq!(hurwitz_penultimate(&[7.0, 3.0, 11.0, 0.0, 0.5]), -0.5 * 9.0);
        // No odd terms (s⁴ + 2s² + 1, all on the axis): a zero column, Δ3 = 0.
        assert_eq!(hurwitz_penultimate(&[1.0, 0.0, 2.0, 0.0, 1.0]), 0.0);
        // A pair crossing the axis turns its sign; on the axis it is zero.
        let fifth = |re: f64| {
            from_roots(
                1.0,
                &[
                    c(re, 2.0),
                    c(re, -2.0),
                    c(-1.0, 1.0),
                    c(-1.0, -1.0),
                    c(-3.0, 0.0),
                ],
            )
        };
        let (left, right) = (
            hurwitz_penultimate(&fifth(-1e-3)),
            hurwitz_penultimate(&fifth(1e-3)),
        );
        assert!(left * right < 0.0, "{left} {right}");
        assert!(hurwitz_penultimate(&fifth(0.0)).abs() <= 1e-12 * left.abs() * 1e3);
        // Two real roots ±r zero it too, off the axis: why the crossing is checked on the poles.
        let mirrored = from_roots(
            1.0,
            &[c(2.0, 0.0), c(-2.0, 0.0), c(-1.0, 1.0), c(-1.0, -1.0)],
        );
        assert!(hurwitz_penultimate(&mirrored).abs() <= 1e-12);
        assert!(hurwitz_penultimate(&[1.0, 2.0]).is_nan());
        assert!(hurwitz_penultimate(&[1.0]).is_nan());
        assert!(hurwitz_penultimate(&[]).is_nan());
    }

    #[test]
    fn the_axis_is_the_axis_tolerance_of_each_pole_s_size() {
        // |z| = 100: within 1e-8 of the axis is on it.
        let (inside, outside) = (5e-9, 2e-8);
        assert_eq!(rhp_count(&[c(inside, 100.0), c(-outside, 100.0)]), 0);
        assert_eq!(
            rhp_count(&[c(outside, 100.0), c(outside, -100.0), c(-1.0, 0.0)]),
            2
        );
        assert_eq!(
            rhp_count(&[c(0.0, 0.0)]),
            0,
            "a pole at the origin is not on the right"
        );
        assert!(marginal(&[c(-1.0, 0.0), c(inside, 100.0)]));
        assert!(marginal(&[c(-inside, 100.0)]));
        assert!(!marginal(&[c(outside, 100.0), c(-outside, 100.0)]));
    }

    #[test]
    fn two_conjugate_pairs_give_their_upper_members_by_real_part() {
        let pairs = [c(3.0, 5.0), c(-1.0, -2.0), c(3.0, -5.0), c(-1.0, 2.0)];
        assert_eq!(upper_pairs(&pairs), Some(vec![c(-1.0, 2.0), c(3.0, 5.0)]));
        // A mirror within the conjugate tolerance (1e-6 of the root's size) is a mirror.
        let size = 5f64.sqrt(); // |−1 + 2j|
        let near = |rel: f64| {
            [
                c(-1.0, 2.0),
                c(-1.0, -2.0 - rel * size),
                c(3.0, 5.0),
                c(3.0, -5.0),
            ]
        };
        assert_eq!(
            upper_pairs(&near(5e-7)),
            Some(vec![c(-1.0, 2.0), c(3.0, 5.0)])
        );
        assert_eq!(upper_pairs(&near(1e-4)), None);
        for (what, z) in [
            (
                "no mirror",
                [c(-1.0, 2.0), c(-1.0, -2.1), c(3.0, 5.0), c(3.0, -5.0)],
            ),
            (
                "two real roots",
                [c(-1.0, 0.0), c(-2.0, 0.0), c(3.0, 5.0), c(3.0, -5.0)],
            ),
            // A nearly real root's mirror is not the real root beside it.
            (
                "a real root below",
                [c(1.0, 1e-8), c(1.0, 0.0), c(3.0, 5.0), c(3.0, -5.0)],
            ),
            (
                "four upper",
                [c(1.0, 1.0), c(2.0, 1.0), c(3.0, 1.0), c(4.0, 1.0)],
            ),
        ] {
            assert_eq!(upper_pairs(&z), None, "{what}");
        }
    }
}
