//! The Monte Carlo "will it start?" against what can be computed otherwise: an exact probability
//! where only T_h is uncertain, the onset's proportionality to T_k, and an independent sampler
//! written here (its own generator and normal deviates, the running test by the eigenvalues).

use std::collections::BTreeMap;
use stirling_lab::analysis::critical::critical_value;
use stirling_lab::analysis::monte_carlo::{MonteCarlo, monte_carlo, monte_carlo_on};
use stirling_lab::analysis::poles::{closed_loop, linear, rhp_count};
use stirling_lab::model::{ParamName, Params, presets};
use stirling_lab::numeric::Stop;
use stirling_lab::numeric::math::libm;

fn tol(list: &[(ParamName, f64)]) -> BTreeMap<ParamName, f64> {
    list.iter().copied().collect()
}

/// Standard normal distribution function.
fn phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

fn b10b_at(t_h: f64) -> Params {
    presets::b10b().params.with(ParamName::TH, t_h).unwrap()
}

#[test]
fn a_seed_gives_the_same_answer_on_one_thread_and_on_two() {
    let p = presets::b10b().params;
    let t = tol(&[
        (ParamName::KD, 0.05),
        (ParamName::BP, 0.3),
        (ParamName::TH, 0.1),
    ]);
    let one = monte_carlo_on(&p, &t, 500, 9, &Stop::never(), 1).unwrap();
    let two = monte_carlo_on(&p, &t, 500, 9, &Stop::never(), 2).unwrap();
    let json = |m: &MonteCarlo| serde_json::to_string(m).unwrap();
    assert_eq!(json(&one), json(&two));
    let other = monte_carlo_on(&p, &t, 500, 10, &Stop::never(), 2).unwrap();
    assert_ne!(json(&one), json(&other));
}

#[test]
fn with_only_t_h_uncertain_p_running_is_the_normal_tail_above_the_onset() {
    // The onset does not depend on T_h: the engine runs exactly when T_h > T* (it runs above).
    // With T_h = T0 (1 + σ z), z normal truncated at ±4: P = (Φ(4) − Φ(z*)) / (Φ(4) − Φ(−4)),
    // z* = (T*/T0 − 1)/σ.
    let (t0, sigma) = (370.0, 0.03);
    let p = b10b_at(t0);
    let onset = critical_value(&p, ParamName::TH, None)
        .unwrap()
        .value
        .unwrap();
    let z_star = (onset / t0 - 1.0) / sigma;
    let exact = (phi(4.0) - phi(z_star)) / (phi(4.0) - phi(-4.0));
    let n = 20_000;
    let m = monte_carlo(&p, &tol(&[(ParamName::TH, sigma)]), n, 1).unwrap();
    let (lo, hi) = m.p_running_ci95;
    assert!(lo <= exact && exact <= hi, "{exact} outside [{lo}, {hi}]");
    let sd = (exact * (1.0 - exact) / n as f64).sqrt();
    assert!(
        (m.p_running - exact).abs() < 4.0 * sd,
        "{} against {exact}",
        m.p_running
    );
    // Ten seeds of 2,000: the 95 % interval holds the exact value in at least 8 (a miss of 3 or
    // more happens by chance once in about a hundred runs).
    let covered = (1..=10)
        .filter(|&seed| {
            let (lo, hi) = monte_carlo(&p, &tol(&[(ParamName::TH, sigma)]), 2000, seed)
                .unwrap()
                .p_running_ci95;
            lo <= exact && exact <= hi
        })
        .count();
    assert!(covered >= 8, "{covered} of 10");
    // Every sample has the same onset.
    let o = m.onset_t_h_k.unwrap();
    assert_eq!(o.p05, o.p95);
    assert!((o.p50 - onset).abs() < 1e-6, "{} against {onset}", o.p50);
    assert_eq!(o.count, n);
    assert_eq!(m.onset_histogram.unwrap().counts, vec![n]);
}

#[test]
fn with_only_t_k_uncertain_the_onset_percentiles_are_the_normals_scaled() {
    // The onset is proportional to T_k (eq. (13) sees T_h/T_k only), so its percentiles are
    // T*(1 + σ z_q) with z_q the normal's quantiles (the truncation at ±4σ moves them by < 1e-4 σ).
    let sigma = 0.02;
    let p = presets::b10b().params;
    let onset = critical_value(&p, ParamName::TH, None)
        .unwrap()
        .value
        .unwrap();
    let n = 20_000;
    let m = monte_carlo(&p, &tol(&[(ParamName::TK, sigma)]), n, 1).unwrap();
    let o = m.onset_t_h_k.unwrap();
    let z95 = 1.644_853_626_951_472_2;
    // A sample quantile's standard error at the 5 % tails: sqrt(0.05·0.95/n)/φ(z95) = 0.015 σ.
    let se = (0.05f64 * 0.95 / n as f64).sqrt() / (-(z95 * z95) / 2.0f64).exp()
        * (2.0 * std::f64::consts::PI).sqrt();
    let within =
        |got: f64, z: f64| (got - onset * (1.0 + sigma * z)).abs() < 4.0 * se * sigma * onset;
    assert!(within(o.p05, -z95), "{}", o.p05);
    assert!(within(o.p95, z95), "{}", o.p95);
    assert!(within(o.p50, 0.0), "{}", o.p50);
}

/// SplitMix64 (Steele, Lea, Flood 2014): the test's own generator.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Box–Muller, truncated at ±4 by rejection.
    fn normal(&mut self) -> f64 {
        loop {
            let (u, v) = (self.next(), self.next());
            let z = (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos();
            if z.abs() <= 4.0 {
                return z;
            }
        }
    }
}

#[test]
fn p_running_agrees_with_an_independent_sampler() {
    // Near the critical piston friction (6.70 N·s/m), with k_d and b_p uncertain: about half run.
    let p = presets::b10b().params.with(ParamName::BP, 6.5).unwrap();
    let t = tol(&[(ParamName::KD, 0.02), (ParamName::BP, 0.05)]);
    let n = 20_000;
    let m = monte_carlo(&p, &t, n, 1).unwrap();
    let mut g = SplitMix(20081124);
    let mut runs = 0;
    for _ in 0..n {
        let mut v = p.values();
        for (name, s) in &t {
            v.set(*name, p.get(*name) * (1.0 + s * g.normal()));
        }
        let q = Params::new(v).unwrap();
        if rhp_count(&closed_loop(&linear(&q).unwrap()).unwrap()) > 0 {
            runs += 1;
        }
    }
    let (a, b) = (m.p_running, runs as f64 / n as f64);
    let pooled = 0.5 * (a + b);
    let sd = (pooled * (1.0 - pooled) * 2.0 / n as f64).sqrt();
    assert!(pooled > 0.2 && pooled < 0.8, "{pooled}");
    assert!(
        (a - b).abs() < 4.0 * sd,
        "library {a}, independent {b}, sd {sd}"
    );
}

#[test]
fn exact_parameters_give_a_probability_of_exactly_zero_or_one() {
    for (id, want) in [("b10b", 1.0), ("b10b-cold", 0.0), ("b10b-friction", 0.0)] {
        let p = presets::find(id).unwrap().params;
        let m = monte_carlo(&p, &tol(&[(ParamName::KD, 0.0)]), 300, 1).unwrap();
        assert_eq!(m.p_running, want, "{id}");
        assert_eq!(m.running, if want == 1.0 { 300 } else { 0 });
        let (lo, hi) = m.p_running_ci95;
        assert!(if want == 1.0 {
            hi == 1.0 && lo > 0.98
        } else {
            lo == 0.0 && hi < 0.02
        });
    }
}

#[test]
fn the_answer_is_bounded_whatever_the_sample_count() {
    let p = presets::b10b().params;
    let m = monte_carlo(&p, &tol(&[(ParamName::KD, 0.05)]), 5000, 2).unwrap();
    assert_eq!(m.poles.re.len(), 1000);
    assert_eq!(m.poles.running.len(), 1000);
    assert_eq!(m.onset_histogram.unwrap().counts.len(), 40);
}

#[test]
fn bad_tolerances_and_sample_counts_are_named() {
    let p = presets::b10b().params;
    let e = monte_carlo(
        &p,
        &tol(&[(ParamName::KD, 1.0), (ParamName::B, -0.1)]),
        0,
        1,
    )
    .unwrap_err();
    let stirling_lab::analysis::AnalysisError::Invalid { fields } = e else {
        panic!()
    };
    let names: Vec<&str> = fields.iter().map(|f| f.field.as_str()).collect();
    assert_eq!(names, ["tolerances.b", "tolerances.k_d", "samples"]);
}
