//! How sure a fit is, against an independent computation of the covariance: the Jacobian from the
//! exact sensitivities (dual numbers, not the fit's differences) and nalgebra's inverse, here.

use nalgebra::{DMatrix, Matrix2};
use stirling_lab::analysis::fit::{Fit, Targets, Uncertainties, fit_with};
use stirling_lab::analysis::sensitivity::sensitivity;
use stirling_lab::model::{ParamName, Params, presets};
use stirling_lab::numeric::Stop;

const Z95: f64 = 1.959_963_984_540_054;

fn run(start: &Params, unknowns: &[ParamName], t: Targets, u: Option<Uncertainties>) -> Fit {
    fit_with(start, unknowns, &t, u.as_ref(), &Stop::never()).unwrap()
}

/// d figure / d ln p at `p` for the onset (row 0) and the frequency (row 1), from the
/// elasticities.
fn jacobian(p: &Params, unknowns: &[ParamName]) -> DMatrix<f64> {
    let s = sensitivity(p).unwrap();
    let (on, fr) = (
        s.elasticities.onset_t_h_k.unwrap(),
        s.elasticities.frequency_hz.unwrap(),
    );
    let (t, f) = (
        s.figures.onset_t_h_k.unwrap(),
        s.figures.frequency_hz.unwrap(),
    );
    DMatrix::from_fn(2, unknowns.len(), |i, k| {
        let n = unknowns[k];
        if i == 0 { on[&n] * t } else { fr[&n] * f }
    })
}

#[test]
fn one_unknown_and_one_target_give_sigma_over_the_slope() {
    // sd(ln k_d) = σ / |dT*/d ln k_d|, exactly in the linearisation.
    let start = presets::b10b().params.with(ParamName::KD, 700.0).unwrap();
    let t = Targets {
        onset_t_h_k: Some(360.0),
        ..Default::default()
    };
    let u = Uncertainties {
        onset_t_h_k: Some(2.0),
        ..Default::default()
    };
    let f = run(&start, &[ParamName::KD], t, Some(u));
    assert!(f.converged);
    let fitted = Params::new(f.params).unwrap();
    let slope = jacobian(&fitted, &[ParamName::KD])[(0, 0)];
    let want = 2.0 / slope.abs();
    let unc = f.uncertainty.unwrap();
    let got = unc.sd_ln[&ParamName::KD].unwrap();
    assert!((got - want).abs() < 1e-5 * want, "{got} against {want}");
    let k = fitted.k_d;
    assert!((unc.sd[&ParamName::KD].unwrap() - k * want).abs() < 1e-5 * k * want);
    let (lo, hi) = unc.ci95[&ParamName::KD].unwrap();
    assert!((lo - k * (-Z95 * want).exp()).abs() < 1e-5 * k);
    assert!((hi - k * (Z95 * want).exp()).abs() < 1e-5 * k);
    // The onset it was fitted to is known as well as it was measured: ± 1.96 σ.
    let (olo, ohi) = unc.figures_ci95["onset_t_h_k"].unwrap();
    assert!((olo - (360.0 - Z95 * 2.0)).abs() < 1e-4 && (ohi - (360.0 + Z95 * 2.0)).abs() < 1e-4);
    assert_eq!(unc.correlation, vec![vec![Some(1.0)]]);
}

#[test]
fn two_unknowns_and_two_targets_give_the_inverse_of_jt_w_j() {
    let unknowns = [ParamName::KD, ParamName::KP];
    let start = presets::b10b()
        .params
        .with(ParamName::KD, 650.0)
        .unwrap()
        .with(ParamName::KP, 1000.0)
        .unwrap();
    let t = Targets {
        onset_t_h_k: Some(360.0),
        frequency_hz: Some(12.87),
        ..Default::default()
    };
    let (s_on, s_fr) = (3.0, 0.05);
    let u = Uncertainties {
        onset_t_h_k: Some(s_on),
        frequency_hz: Some(s_fr),
        ..Default::default()
    };
    let f = run(&start, &unknowns, t, Some(u));
    assert!(f.converged && f.identifiable, "{f:#?}");
    let fitted = Params::new(f.params).unwrap();
    let j = jacobian(&fitted, &unknowns);
    let w = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        1.0 / (s_on * s_on),
        1.0 / (s_fr * s_fr),
    ]));
    let info = j.transpose() * w * &j;
    let cov: Matrix2<f64> = Matrix2::new(info[(0, 0)], info[(0, 1)], info[(1, 0)], info[(1, 1)])
        .try_inverse()
        .unwrap();
    let unc = f.uncertainty.unwrap();
    for (k, n) in unknowns.iter().enumerate() {
        let want = cov[(k, k)].sqrt();
        let got = unc.sd_ln[n].unwrap();
        assert!(
            (got - want).abs() < 1e-4 * want,
            "{n}: {got} against {want}"
        );
    }
    let rho = cov[(0, 1)] / (cov[(0, 0)] * cov[(1, 1)]).sqrt();
    let got = unc.correlation[0][1].unwrap();
    assert!((got - rho).abs() < 1e-4, "{got} against {rho}");
    assert_eq!(unc.correlation[1][0], unc.correlation[0][1]);
    // Both targets are reproduced as well as they were measured.
    let (lo, hi) = unc.figures_ci95["frequency_hz"].unwrap();
    assert!(
        ((hi - lo) / 2.0 - Z95 * s_fr).abs() < 1e-4 * s_fr,
        "{lo} {hi}"
    );
    assert!(unc.unbounded.is_empty(), "{:?}", unc.unbounded);
}

#[test]
fn an_unidentifiable_direction_is_unbounded_not_a_huge_number() {
    // One target cannot bound two unknowns, whichever they are and however precise the target:
    // the second eigenvalue of JᵀWJ is rounding (of either sign, and scaled by 1/σ²).
    let pairs = [
        [ParamName::KD, ParamName::KP],
        [ParamName::KD, ParamName::MD],
        [ParamName::BP, ParamName::KP],
        [ParamName::KD, ParamName::B],
        [ParamName::MP, ParamName::KP],
    ];
    for pair in pairs {
        for sigma in [0.05, 5e-4, 5.0] {
            unbounded_with_one_target(pair, sigma);
        }
    }
}

fn unbounded_with_one_target(pair: [ParamName; 2], sigma: f64) {
    let t = Targets {
        frequency_hz: Some(12.5),
        ..Default::default()
    };
    let u = Uncertainties {
        frequency_hz: Some(sigma),
        ..Default::default()
    };
    let f = run(&presets::b10b().params, &pair, t, Some(u));
    let case = format!("{pair:?}, σ {sigma}");
    assert!(!f.identifiable, "{case}");
    let unc = f.uncertainty.unwrap();
    for n in pair {
        assert_eq!(unc.sd[&n], None, "{case}");
        assert_eq!(unc.ci95[&n], None, "{case}");
        assert!(
            unc.unbounded[n.as_str()].contains("cannot identify"),
            "{case}"
        );
    }
    assert_eq!(unc.correlation[0][1], None, "{case}");
    // The one target is still known: it is what the fit sees.
    let (lo, hi) = unc.figures_ci95["frequency_hz"].unwrap();
    assert!(
        ((hi - lo) / 2.0 - Z95 * sigma).abs() < 1e-3 * sigma,
        "{case}: {lo} {hi}"
    );
    // The onset moves along the unseen direction: unbounded.
    assert_eq!(unc.figures_ci95["onset_t_h_k"], None, "{case}");
    let json = serde_json::to_value(&unc).unwrap();
    assert!(json["sd"][pair[0].as_str()].is_null(), "{case}");
}

#[test]
fn the_one_target_is_known_as_well_as_it_was_measured_whatever_its_scale() {
    // The onset's gradient in ln(k_d), ln(k_p) is hundreds of kelvin: the part of its square
    // along the unseen direction is rounding, far below 1e-6 of it, so the onset's interval is
    // ± 1.96 σ however small or large σ and the gradient are.
    for sigma in [3.0, 0.03] {
        let t = Targets {
            onset_t_h_k: Some(360.0),
            ..Default::default()
        };
        let u = Uncertainties {
            onset_t_h_k: Some(sigma),
            ..Default::default()
        };
        let f = run(
            &presets::b10b().params,
            &[ParamName::KD, ParamName::KP],
            t,
            Some(u),
        );
        assert!(!f.identifiable);
        let unc = f.uncertainty.unwrap();
        let (lo, hi) = unc.figures_ci95["onset_t_h_k"].unwrap();
        assert!(
            ((hi - lo) / 2.0 - Z95 * sigma).abs() < 1e-3 * sigma,
            "σ {sigma}: {lo} {hi}"
        );
    }
}

#[test]
fn without_uncertainties_the_answer_is_unchanged() {
    let t = Targets {
        onset_t_h_k: Some(360.0),
        ..Default::default()
    };
    let f = run(
        &presets::b10b().params.with(ParamName::KD, 700.0).unwrap(),
        &[ParamName::KD],
        t,
        None,
    );
    assert!(f.uncertainty.is_none());
    let json = serde_json::to_value(&f).unwrap();
    assert!(json.get("uncertainty").is_none());
}

#[test]
fn every_target_needs_a_positive_uncertainty_and_no_other_may_have_one() {
    let t = Targets {
        onset_t_h_k: Some(360.0),
        frequency_hz: Some(12.87),
        ..Default::default()
    };
    let u = Uncertainties {
        onset_t_h_k: Some(-1.0),
        gain_margin_db: Some(1.0),
        ..Default::default()
    };
    let e = fit_with(
        &presets::b10b().params,
        &[ParamName::KD],
        &t,
        Some(&u),
        &Stop::never(),
    )
    .unwrap_err();
    let stirling_lab::analysis::AnalysisError::Invalid { fields } = e else {
        panic!()
    };
    let names: Vec<&str> = fields.iter().map(|f| f.field.as_str()).collect();
    assert_eq!(
        names,
        [
            "fit.uncertainties.onset_t_h_k",
            "fit.uncertainties.frequency_hz",
            "fit.uncertainties.gain_margin_db"
        ]
    );
}
