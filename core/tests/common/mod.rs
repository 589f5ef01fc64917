//! Calculations the tests make for themselves, written apart from the library's, and the random
//! engines the property tests draw.

use proptest::prelude::*;
use stirling_lab::model::{ParamName, Params, presets};

/// Roots with a positive real part of the polynomial with ascending coefficients `c`: the sign
/// changes down the first column of its Routh array; `None` when a zero in that column makes the
/// plain array fail (a root on the axis, or a degenerate case).
pub fn routh(c: &[f64]) -> Option<usize> {
    let desc: Vec<f64> = c.iter().rev().copied().collect();
    let mut rows: Vec<Vec<f64>> = vec![
        desc.iter().step_by(2).copied().collect(),
        desc.iter().skip(1).step_by(2).copied().collect(),
    ];
    while rows.len() < desc.len() {
        let (a, b) = (&rows[rows.len() - 2], &rows[rows.len() - 1]);
        if b[0] == 0.0 {
            return None;
        }
        let next: Vec<f64> = (0..a.len().saturating_sub(1))
            .map(|j| {
                let b1 = b.get(j + 1).copied().unwrap_or(0.0);
                (b[0] * a[j + 1] - a[0] * b1) / b[0]
            })
            .collect();
        rows.push(if next.is_empty() { vec![0.0] } else { next });
    }
    let first: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    if !first.iter().all(|v| *v != 0.0 && v.is_finite()) {
        return None;
    }
    Some(
        first
            .windows(2)
            .filter(|w| w[0].signum() != w[1].signum())
            .count(),
    )
}

/// [`routh`], where the plain array is expected to work.
#[allow(dead_code)]
pub fn routh_rhp_roots(c: &[f64]) -> usize {
    routh(c).unwrap_or_else(|| panic!("a zero in the Routh array of {c:?}"))
}

/// A valid engine near the B-10B: every parameter within half a decade of the preset's, rod area a
/// fraction of the displacer's, T_h from just above T_k to five times it, dampings sometimes zero.
#[allow(dead_code)]
pub fn engine() -> impl Strategy<Value = Params> {
    let base = presets::b10b().params.values();
    (
        prop::collection::vec(-0.5f64..0.5, 14),
        0.02f64..0.9,
        1.0001f64..5.0,
        prop::collection::vec(prop::bool::weighted(0.1), 3),
    )
        .prop_map(move |(decades, rod, th, zero)| {
            let mut v = base;
            for (name, d) in ParamName::ALL.iter().zip(decades) {
                v.set(*name, base.get(*name) * 10f64.powf(d));
            }
            v.a_r = v.a * rod;
            v.t_h = v.t_k * th;
            for (name, z) in [ParamName::B, ParamName::BD, ParamName::BP]
                .iter()
                .zip(zero)
            {
                if z {
                    v.set(*name, 0.0);
                }
            }
            // b = b_d = 0 puts an open-loop pole on the axis; keep one of them.
            if v.b == 0.0 && v.b_d == 0.0 {
                v.b_d = base.b_d;
            }
            Params::new(v).expect("generated engines are valid")
        })
}

/// Every root of the polynomial with ascending coefficients `c` (leading coefficient not zero), by
/// the Durand–Kerner (Weierstrass) iteration from a circle of the roots' geometric mean radius:
/// written here, apart from the library's eigenvalue and Aberth solvers.
#[allow(dead_code)]
pub fn durand_kerner(c: &[f64]) -> Vec<stirling_lab::numeric::C64> {
    use stirling_lab::numeric::C64;
    let n = c.len() - 1;
    let monic: Vec<f64> = c.iter().map(|v| v / c[n]).collect();
    let eval = |z: C64| {
        monic
            .iter()
            .rev()
            .fold(C64::new(0.0, 0.0), |acc, &k| acc * z + k)
    };
    let radius = if monic[0] != 0.0 {
        monic[0].abs().powf(1.0 / n as f64)
    } else {
        1.0
    };
    let mut z: Vec<C64> = (0..n)
        .map(|k| C64::from_polar(radius, 0.4 + std::f64::consts::TAU * k as f64 / n as f64))
        .collect();
    for _ in 0..5000 {
        let mut largest = 0.0f64;
        for i in 0..n {
            let others = (0..n)
                .filter(|&j| j != i)
                .fold(C64::new(1.0, 0.0), |d, j| d * (z[i] - z[j]));
            let step = eval(z[i]) / others;
            z[i] -= step;
            largest = largest.max(step.norm() / z[i].norm().max(f64::MIN_POSITIVE));
        }
        if largest < 1e-14 {
            break;
        }
    }
    z
}

/// The value at s of the polynomial with ascending coefficients `c` (Horner, here).
#[allow(dead_code)]
pub fn eval_at(c: &[f64], s: stirling_lab::numeric::C64) -> stirling_lab::numeric::C64 {
    c.iter()
        .rev()
        .fold(stirling_lab::numeric::C64::new(0.0, 0.0), |acc, &k| {
            acc * s + k
        })
}

/// The numerator of 1 + k·L, ascending: L's denominator plus k times its numerator (the closed
/// loop's characteristic polynomial times the displacer factor D_d).
#[allow(dead_code)]
pub fn closed_loop_with_gain(lin: &stirling_lab::model::Linear, k: f64) -> Vec<f64> {
    let (num, den) = (lin.open_loop.num.coef(), lin.open_loop.den.coef());
    (0..num.len().max(den.len()))
        .map(|i| den.get(i).copied().unwrap_or(0.0) + k * num.get(i).copied().unwrap_or(0.0))
        .collect()
}
