//! The alternating frequency/time machinery behind the multi-harmonic balance (Fourier series on
//! a grid, their DFT, the stops' contact arcs, damped Newton) on oscillators whose periodic
//! solutions are known exactly.

use nalgebra::DVector;
use std::f64::consts::PI;
use stirling_lab::nonlinear::contact::StopLaw;
use stirling_lab::numeric::C64;
use stirling_lab::numeric::fourier::{Grid, Series, gauss_legendre};
use stirling_lab::numeric::roots::{NewtonOptions, damped_newton, forward_jacobian};
use stirling_lab::numeric::{Stop, tolerance};

fn opts() -> NewtonOptions {
    NewtonOptions {
        residual: 1e-12,
        max_iter: 60,
        max_halvings: tolerance::HB_LINE_SEARCH_HALVINGS,
    }
}

/// q̈ + (q² + q̇²/ω₀² − 1)·q̇ + ω₀²·q = 0 has the limit cycle q = cos ω₀t exactly (on it the
/// bracket vanishes), stable (negative damping inside it, positive outside). Balanced with H
/// harmonics and the phase fixed by Im Q₁ = 0, from a guess 30 % off in frequency with a third
/// harmonic, it must come back to ω₀, Q₁ = 1 and nothing else.
#[test]
fn an_autonomous_balance_finds_a_limit_cycle_known_exactly() {
    let (w0, h) = (3.0, 5);
    let grid = Grid::new(64, h);
    // Unknowns: ω, Q₀, Re Q₁, then Re, Im Q_k for k ≥ 2.
    let unpack = |u: &DVector<f64>| {
        let mut q = Series::zeros(h);
        q.0[0] = C64::new(u[1], 0.0);
        q.0[1] = C64::new(u[2], 0.0);
        for k in 2..=h {
            q.0[k] = C64::new(u[2 * k - 1], u[2 * k]);
        }
        (u[0], q)
    };
    let residual = |u: &DVector<f64>| {
        let (w, q) = unpack(u);
        let (v, d) = grid.sample(&q);
        // The nonlinear damping force on the grid, q̇ = ω dq/dθ, projected back.
        let f: Vec<f64> = v
            .iter()
            .zip(&d)
            .map(|(q, dq)| {
                let qd = w * dq;
                (q * q + qd * qd / (w0 * w0) - 1.0) * qd
            })
            .collect();
        let fh = grid.project(&f);
        let mut r = vec![w0 * w0 * q.mean() + fh.mean()];
        for k in 1..=h {
            let z = q.0[k] * (w0 * w0 - (k as f64 * w).powi(2)) + fh.0[k];
            r.extend([z.re, z.im]);
        }
        DVector::from_vec(r)
    };
    let mut u0 = vec![1.3 * w0, 0.1, 0.6];
    u0.extend(std::iter::repeat_n(0.0, 2 * (h - 1)));
    u0[5] = 0.1; // Re Q₃
    let s = damped_newton(
        DVector::from_vec(u0),
        residual,
        |u, r| forward_jacobian(residual, u, r, 1e-8),
        &opts(),
        &Stop::never(),
    )
    .unwrap();
    let (w, q) = unpack(&s.u);
    assert!((w - w0).abs() < 1e-10 * w0, "ω = {w}");
    assert!((q.0[1].re - 1.0).abs() < 1e-10, "Q₁ = {}", q.0[1]);
    let rest: f64 =
        q.0.iter()
            .enumerate()
            .filter(|(k, _)| *k != 1)
            .map(|(_, c)| c.norm())
            .sum();
    assert!(rest < 1e-10, "{q:?}");
}

/// The exact period of a unit mass on a unit spring between undamped stops at ±1 of stiffness
/// `ks`, swinging to ±`a`: a quarter period is the time from 0 to the stop on the free spring
/// (ω₁ = 1) plus the time from the stop to `a` on the stiffer one (ω₂² = 1 + ks, centred at
/// q_e = ks/(1 + ks)).
fn bouncing_period(a: f64, ks: f64) -> f64 {
    let w2 = (1.0 + ks).sqrt();
    let qe = ks / (1.0 + ks);
    let t2 = ((1.0 - qe) / (a - qe)).acos() / w2;
    let v = w2 * ((a - qe).powi(2) - (1.0 - qe).powi(2)).sqrt();
    let b = (1.0 + v * v).sqrt();
    let t1 = (1.0 / b).asin();
    4.0 * (t1 + t2)
}

/// The frequency by harmonic balance with `h` harmonics of that mass swinging to ±`a` (a
/// conservative oscillator: one periodic orbit per amplitude, even in θ, so a cosine series
/// with its turning point q(0) = Σ Q_k = `a` held), from the solution `start` with fewer.
fn bouncing_balance(a: f64, ks: f64, h: usize, start: Option<&(f64, Series)>) -> (f64, Series) {
    let law = StopLaw {
        limit: 1.0,
        k: ks,
        c: 0.0,
    };
    let grid = Grid::new((16 * h).max(64), h);
    let gl = gauss_legendre(48);
    // Unknowns: ω, then Q_k for k = 0..=h (real).
    let unpack = |u: &DVector<f64>| {
        let q = Series((0..=h).map(|k| C64::new(u[k + 1], 0.0)).collect());
        (u[0], q)
    };
    let residual = |u: &DVector<f64>| {
        let (w, q) = unpack(u);
        let (v, d) = grid.sample(&q);
        let c = law.contacts(&grid, &q, (&v, &d), w);
        let f = law.force(&c, &q, w, &gl);
        let mut r = vec![q.mean() - f.mean()];
        for k in 1..=h {
            r.push((q.0[k] * (1.0 - (k as f64 * w).powi(2)) - f.0[k]).re);
        }
        r.push(q.0.iter().map(|c| c.re).sum::<f64>() - a);
        DVector::from_vec(r)
    };
    // From the solution with fewer harmonics (its new ones zero), or the describing function's
    // start: a cosine of amplitude `a` near the free frequency.
    let mut u0 = vec![0.0; h + 2];
    (u0[0], u0[2]) = (1.5, a);
    if let Some((w, q)) = start {
        u0[0] = *w;
        for k in 0..=h.min(q.harmonics()) {
            u0[k + 1] = q.0[k].re;
        }
    }
    let s = damped_newton(
        DVector::from_vec(u0),
        residual,
        |u, r| forward_jacobian(residual, u, r, 1e-8),
        &opts(),
        &Stop::never(),
    )
    .unwrap();
    unpack(&s.u)
}

/// A mass swinging 7 % past stiff stops (100 times its spring): one harmonic (the describing
/// function) puts its frequency 14.7 % above the exact one; with the harmonics added in stages up
/// to 48, as the engine's balance adds them, within 0.005 % (asserted: 0.02 %).
#[test]
fn many_harmonics_find_the_exact_period_of_a_mass_between_stiff_stops() {
    let (a, ks) = (1.07, 100.0);
    let exact = 2.0 * PI / bouncing_period(a, ks);
    let mut at = bouncing_balance(a, ks, 1, None);
    let e1 = (at.0 - exact) / exact;
    for h in [3, 5, 7, 10, 15, 22, 33, 48] {
        at = bouncing_balance(a, ks, h, Some(&at));
    }
    // The turning point held is the largest excursion.
    let (hi, _) = at.1.extremes(&Grid::new(1024, 48));
    assert!((hi - a).abs() < 1e-9, "{hi}");
    let e48 = (at.0 - exact) / exact;
    eprintln!(
        "frequency error: 1 harmonic {:+.3} %, 48 harmonics {:+.4} %",
        100.0 * e1,
        100.0 * e48
    );
    assert!(e1 > 0.12, "{e1}");
    assert!(e48.abs() < 2e-4, "{e48}");
}
