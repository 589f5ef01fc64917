//! Sensitivities from dual numbers against central differences of the library's own figures (the
//! onset and critical b_p searches, the eigenvalues), on the presets and on random engines; and
//! the exact identities the model's homogeneity implies.

mod common;
use common::engine;

use proptest::prelude::*;
use std::f64::consts::PI;
use stirling_lab::analysis::critical::critical_value;
use stirling_lab::analysis::poles::{closed_loop, dominant, linear};
use stirling_lab::analysis::sensitivity::{Sensitivity, sensitivity};
use stirling_lab::model::{ParamName, Params, PresetId, presets};

/// The four figures as the library computes them: onset, frequency, critical b_p, growth rate.
fn figures(p: &Params) -> [Option<f64>; 4] {
    let poles = closed_loop(&linear(p).unwrap()).unwrap();
    let top = dominant(&poles);
    [
        critical_value(p, ParamName::TH, None).unwrap().value,
        Some(top.im / (2.0 * PI)),
        critical_value(p, ParamName::BP, None).unwrap().value,
        Some(top.re),
    ]
}

/// d figure / d ln p by central differences with Richardson extrapolation (steps h and h/2): the
/// truncation error is O(h⁴). `None` where a figure is missing at a perturbed point.
fn log_derivatives(p: &Params, name: ParamName, h: f64) -> Option<[Option<f64>; 4]> {
    let v = p.get(name);
    let at = |f: f64| p.with(name, v * f).ok().map(|q| figures(&q));
    let (up, down, up2, down2) = (
        at(1.0 + h)?,
        at(1.0 - h)?,
        at(1.0 + h / 2.0)?,
        at(1.0 - h / 2.0)?,
    );
    // With x = ln p the points are ln(1 ± h): divide by their exact spacing.
    let (s1, s2) = (
        (1.0 + h).ln() - (1.0 - h).ln(),
        (1.0 + h / 2.0).ln() - (1.0 - h / 2.0).ln(),
    );
    Some(std::array::from_fn(|k| {
        let d1 = (up[k]? - down[k]?) / s1;
        let d2 = (up2[k]? - down2[k]?) / s2;
        Some((4.0 * d2 - d1) / 3.0)
    }))
}

/// Every sensitivity of `p` against the differences, to `rel` of each figure's largest.
fn check_against_differences(p: &Params, rel: f64) -> Result<(), String> {
    let s: Sensitivity = sensitivity(p).map_err(|e| e.to_string())?;
    let f = [
        s.figures.onset_t_h_k,
        s.figures.frequency_hz,
        s.figures.critical_b_p,
        Some(s.figures.growth_rate_per_s),
    ];
    // Analytic d y / d ln p: elasticity × y (growth: given directly).
    let analytic = |k: usize, n: ParamName| -> Option<f64> {
        match k {
            0 => s
                .elasticities
                .onset_t_h_k
                .as_ref()
                .map(|e| e[&n] * f[0].unwrap()),
            1 => s
                .elasticities
                .frequency_hz
                .as_ref()
                .map(|e| e[&n] * f[1].unwrap()),
            2 => s
                .elasticities
                .critical_b_p
                .as_ref()
                .map(|e| e[&n] * f[2].unwrap()),
            _ => s.growth_per_log_param.as_ref().map(|g| g[&n]),
        }
    };
    // Differences at three steps: where a figure curves sharply (an onset near a fold of the
    // running region, where it moves 10⁵ K per unit ln p) the truncation error of the widest step
    // is too large, where it is flat the rounding of the narrowest; the claim is that one step of
    // the ladder agrees.
    let steps = [1e-3, 1e-4, 1e-5];
    let mut table = vec![vec![[None; 4]; 14]; steps.len()];
    for n in ParamName::ALL {
        if p.get(n) == 0.0 {
            // d/d ln p at p = 0 is p·dy/dp = 0.
            for k in 0..4 {
                if let Some(a) = analytic(k, n)
                    && a != 0.0
                {
                    return Err(format!("{n} = 0 but figure {k} moves by {a}"));
                }
            }
            continue;
        }
        for (j, &h) in steps.iter().enumerate() {
            if let Some(d) = log_derivatives(p, n, h) {
                table[j][n as usize] = d;
            }
        }
    }
    for k in 0..4 {
        let mut scale = 0.0_f64;
        for n in ParamName::ALL {
            if let Some(a) = analytic(k, n) {
                scale = scale.max(a.abs());
            }
        }
        for n in ParamName::ALL {
            let Some(a) = analytic(k, n) else { continue };
            let fds: Vec<f64> = table.iter().filter_map(|t| t[n as usize][k]).collect();
            let Some(fd) = fds
                .iter()
                .copied()
                .min_by(|x, y| (x - a).abs().total_cmp(&(y - a).abs()))
            else {
                continue;
            };
            if (a - fd).abs() > rel * scale.max(a.abs()) {
                return Err(format!(
                    "figure {k}, {n}: analytic {a:e} against differences {fd:e} (scale {scale:e})"
                ));
            }
        }
    }
    Ok(())
}

#[test]
fn the_presets_sensitivities_agree_with_central_differences_to_1e_6() {
    for id in PresetId::ALL {
        check_against_differences(&id.preset().params, 1e-6)
            .unwrap_or_else(|e| panic!("{id}: {e}"));
    }
}

#[test]
fn the_onset_does_not_depend_on_t_h_nor_the_critical_friction_on_b_p() {
    // Each critical value replaces the current value of its own parameter: exactly 0.
    let mut seen = (0, 0);
    for id in PresetId::ALL {
        let s = sensitivity(&id.preset().params).unwrap();
        if let Some(e) = &s.elasticities.onset_t_h_k {
            assert_eq!(e[&ParamName::TH], 0.0);
            seen.0 += 1;
        }
        if let Some(e) = &s.elasticities.critical_b_p {
            assert_eq!(e[&ParamName::BP], 0.0);
            seen.1 += 1;
        }
    }
    assert!(seen.0 >= 2 && seen.1 >= 2, "{seen:?}");
}

#[test]
fn temperatures_enter_only_as_their_ratio_and_the_gas_only_as_p0_over_volume() {
    // Eq. (13): C1, C2 depend on T_h/T_k and on P0/V only. So the onset is proportional to T_k
    // (elasticity 1), every other figure's T_h and T_k elasticities cancel, and P0's elasticity
    // is minus the volumes' together. And the characteristic polynomial is homogeneous of degree
    // 2 in masses, dampings, stiffnesses and P0 together: the poles do not move when all scale.
    let b10b = presets::b10b().params;
    let s = sensitivity(&b10b).unwrap();
    let on = s.elasticities.onset_t_h_k.as_ref().unwrap();
    assert!(
        (on[&ParamName::TK] - 1.0).abs() < 1e-12,
        "{}",
        on[&ParamName::TK]
    );
    let fr = s.elasticities.frequency_hz.as_ref().unwrap();
    let cb = s.elasticities.critical_b_p.as_ref().unwrap();
    let g = s.growth_per_log_param.as_ref().unwrap();
    use ParamName::*;
    let sum = |e: &std::collections::BTreeMap<ParamName, f64>, ns: &[ParamName]| -> f64 {
        ns.iter().map(|n| e[n]).sum()
    };
    for (what, e) in [("frequency", fr), ("critical b_p", cb), ("growth", g)] {
        assert!(
            sum(e, &[TH, TK]).abs() < 1e-12 * e[&TH].abs().max(1e-3),
            "{what}"
        );
    }
    for (what, e) in [
        ("onset", on),
        ("frequency", fr),
        ("critical b_p", cb),
        ("growth", g),
    ] {
        let scale = e.values().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!((e[&P0] + e[&VH0] + e[&VK0]).abs() < 1e-12 * scale, "{what}");
    }
    let mech = [MD, MP, B, BD, BP, KD, KP, P0];
    assert!(sum(on, &mech).abs() < 1e-12);
    assert!(sum(fr, &mech).abs() < 1e-12);
    assert!(sum(g, &mech).abs() < 1e-12 * g.values().fold(0.0_f64, |m, v| m.max(v.abs())));
    // Critical b_p scales with the others (its own elasticity is 0 by definition): they sum to 1.
    assert!((sum(cb, &mech) - 1.0).abs() < 1e-12);
}

#[test]
fn a_figure_that_does_not_exist_has_null_sensitivities_with_a_reason() {
    // So much piston friction that no T_h in the searched range starts the engine.
    let p = presets::b10b().params.with(ParamName::BP, 9000.0).unwrap();
    let s = sensitivity(&p).unwrap();
    assert!(s.figures.onset_t_h_k.is_none(), "{:?}", s.figures);
    assert!(s.elasticities.onset_t_h_k.is_none());
    assert!(
        s.undefined["onset_t_h_k"].contains("stalled"),
        "{:?}",
        s.undefined
    );
    let json = serde_json::to_value(&s).unwrap();
    assert!(json["elasticities"]["onset_t_h_k"].is_null());
    assert!(json["undefined"]["onset_t_h_k"].is_string());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_engines_sensitivities_agree_with_central_differences(p in engine()) {
        prop_assert!(check_against_differences(&p, 1e-6).is_ok(), "{:?}", check_against_differences(&p, 1e-6));
    }
}
