//! The paper's published figures, reproduced by the reconstructed B-10B (preset `b10b`).
//!
//! Two kinds of numbers are pinned here, and neither is an independent result of the paper's:
//! - the published figures (12.87 Hz at 600 K, onset at 360 K, gain margin −15.88 dB, phase margin
//!   −17°, two clockwise encirclements): the reconstruction's unknowns were solved so that the
//!   model's equations give them, so these tests say the equations are still the ones the
//!   reconstruction was solved with;
//! - what this parameter set gives beyond them (the second phase crossover's +9.15 dB, the
//!   critical b_p of 6.704, the growth rate 5.481451/s): regression pins, recorded in the
//!   reference file's `this_parameter_set_gives`.
//!
//! Each is also checked against a calculation written in the tests (`common`): Routh counts of the
//! closed loop, Durand–Kerner roots of the characteristic polynomial, L(jω) evaluated by Horner —
//! so a wrong number in the margins, root or critical-value code cannot pass by agreeing with itself.

mod common;
use common::{durand_kerner, eval_at, routh_rhp_roots};
use stirling_lab::model::{Linear, Params};
use stirling_lab::numeric::C64;

use stirling_lab::analysis::locus::{Sweep, locus};
use stirling_lab::analysis::{analyze, critical, redraw, summary::default_loci};
use stirling_lab::model::{ParamName, presets};

fn b10b() -> stirling_lab::analysis::Summary {
    analyze(&presets::b10b().params).unwrap()
}

/// The closed loop 1 + k·L of `p` (ascending), L's own numerator and denominator added here.
fn closed_loop_with_gain(p: &Params, k: f64) -> Vec<f64> {
    common::closed_loop_with_gain(&Linear::new(p), k)
}

fn with(name: ParamName, value: f64) -> Params {
    presets::b10b().params.with(name, value).unwrap()
}

#[test]
fn b10b_runs_at_the_published_12_870_hz_growing_at_5_481451_per_s() {
    let s = b10b();
    assert!(s.running);
    assert_eq!(s.rhp_poles, 2);
    assert!(
        (s.frequency_hz - 12.870).abs() < 0.001,
        "{}",
        s.frequency_hz
    );
    // A regression pin: the rate this parameter set gives (the paper publishes none).
    assert!(
        (s.growth_rate_per_s - 5.481451).abs() < 1e-6,
        "{}",
        s.growth_rate_per_s
    );
}

#[test]
fn the_closed_loop_poles_are_the_roots_found_here() {
    let lin = Linear::new(&presets::b10b().params);
    let roots = durand_kerner(lin.characteristic.coef());
    let nearest = |to: C64, among: &[C64]| {
        among
            .iter()
            .copied()
            .min_by(|a, b| (a - to).norm().total_cmp(&(b - to).norm()))
            .unwrap()
    };
    // The reference file's closed-loop poles, 1/s.
    let expected = [
        C64::new(5.481450896, 80.864617763),
        C64::new(5.481450896, -80.864617763),
        C64::new(-84.718532617, 40.114420111),
        C64::new(-84.718532617, -40.114420111),
    ];
    for e in expected {
        let r = nearest(e, &roots);
        assert!((r - e).norm() < 1e-6, "{r} against {e}");
    }
    let s = b10b();
    let lead = nearest(expected[0], &roots);
    assert!((s.growth_rate_per_s - lead.re).abs() < 1e-9 * lead.norm());
    assert!((s.frequency_hz - lead.im / std::f64::consts::TAU).abs() < 1e-9 * lead.norm());
    let poles = lin.poles().unwrap();
    for r in &roots {
        let p = nearest(*r, &poles);
        assert!((p - r).norm() < 1e-9 * r.norm(), "{p} against {r}");
    }
}

#[test]
fn the_measured_frequency_is_attached_to_the_preset() {
    let p = presets::b10b();
    assert_eq!(p.measured_frequency_hz, Some(12.82));
    assert_eq!(p.provenance, "reconstructed");
    assert_eq!(p.notes.len(), 2);
}

#[test]
fn engine_starts_running_above_360_k() {
    let s = b10b();
    let onset = s.onset_t_h_k.unwrap();
    assert!((onset - 360.0).abs() < 0.01, "{onset}");
    let c = &s.critical.details[0];
    assert_eq!(c.runs_above, Some(true));
    // Routh, here: stalled 0.01 K below the onset found, running 0.01 K above.
    let count =
        |t: f64| routh_rhp_roots(Linear::new(&with(ParamName::TH, t)).characteristic.coef());
    assert_eq!(count(onset - 0.01), 0);
    assert_eq!(count(onset + 0.01), 2);
}

#[test]
fn gain_margin_is_the_negative_crossing_not_the_one_nearest_0_db() {
    let m = b10b().margins;
    let gm = m.gain_margin_db.unwrap();
    assert!((gm + 15.88).abs() < 0.005, "{gm}");
    assert_eq!(m.phase_crossovers.len(), 2);
    let second = m.phase_crossovers[1].gain_margin_db;
    assert!((second - 9.15).abs() < 0.005, "{second}");
    assert!(m.phase_crossovers.iter().all(|c| c.stabilizing));
    let r = m.running_gain_interval_db.unwrap();
    assert!((r.lower_db.unwrap() + 15.88).abs() < 0.005);
    assert!((r.upper_db.unwrap() - 9.15).abs() < 0.005);
    // Routh, here: the loop scaled by a gain between the two margins runs (two roots on the
    // right), and just outside either it stalls — at both, the margins are where it changes.
    let p = presets::b10b().params;
    let count = |db: f64| routh_rhp_roots(&closed_loop_with_gain(&p, 10f64.powf(db / 20.0)));
    for c in &m.phase_crossovers {
        let g = c.gain_margin_db;
        let (inside, outside) = if g < 0.0 {
            (g + 0.01, g - 0.01)
        } else {
            (g - 0.01, g + 0.01)
        };
        assert_eq!(count(inside), 2, "{g} dB");
        assert_eq!(count(outside), 0, "{g} dB");
    }
}

#[test]
fn phase_margin_is_minus_17_degrees() {
    let m = b10b().margins;
    let pm = m.phase_margin_deg.unwrap();
    assert!((pm + 17.0).abs() < 0.01, "{pm}");
    // Here: |L(jω)| = 1 by bisection between 70 and 90 rad/s, where L's magnitude falls through
    // 1 once, and the phase margin 180° + arg L(jω) there.
    let lin = Linear::new(&presets::b10b().params);
    let (num, den) = (lin.open_loop.num.coef(), lin.open_loop.den.coef());
    let l = |w: f64| eval_at(num, C64::new(0.0, w)) / eval_at(den, C64::new(0.0, w));
    let (mut lo, mut hi) = (70.0, 90.0);
    assert!(l(lo).norm() > 1.0 && l(hi).norm() < 1.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if l(mid).norm() > 1.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let here = (l(lo).arg().to_degrees() + 360.0) % 360.0 - 180.0;
    assert!((pm - here).abs() < 1e-6, "{pm} against {here}");
    let c = &m.gain_crossovers[0];
    assert!(
        (c.w_rad_s - lo).abs() < 1e-6 * lo,
        "{} against {lo}",
        c.w_rad_s
    );
}

#[test]
fn nyquist_encircles_minus_one_twice_clockwise_with_no_open_loop_rhp_poles() {
    let n = b10b().nyquist;
    assert_eq!(n.encirclements_cw, 2);
    assert_eq!(n.open_loop_rhp_poles, 0);
    assert_eq!(n.closed_loop_rhp_poles, 2);
    assert!(n.consistent, "{:?}", n.note);
}

#[test]
fn piston_friction_above_6_704_stalls_the_engine() {
    let s = b10b();
    let b_p = s.critical.b_p.unwrap();
    // A regression pin (6.704252 in the reference file), and Routh here on either side of it.
    assert!((b_p - 6.704252).abs() < 1e-6, "{b_p}");
    assert_eq!(s.critical.details[2].runs_above, Some(false));
    let count =
        |b: f64| routh_rhp_roots(Linear::new(&with(ParamName::BP, b)).characteristic.coef());
    assert_eq!(count(b_p * (1.0 - 1e-6)), 2);
    assert_eq!(count(b_p * (1.0 + 1e-6)), 0);
}

#[test]
fn the_teaching_presets_are_stalled() {
    for id in ["b10b-cold", "b10b-friction"] {
        let s = analyze(&presets::find(id).unwrap().params).unwrap();
        assert!(!s.running, "{id}");
        assert_eq!(s.rhp_poles, 0);
        assert_eq!(s.nyquist.encirclements_cw, 0, "{id}");
        assert!(s.margins.running_gain_interval_db.is_none());
        // A stalled engine's headline gain margin is the increase that would start it: checked
        // against the closed loop 1 + k·L with k just below and just above 10^(GM/20), its
        // right-half-plane roots counted by a Routh array written here.
        let params = presets::find(id).unwrap().params;
        let closed = |k: f64| closed_loop_with_gain(&params, k);
        assert_eq!(routh_rhp_roots(&closed(1.0)), 0, "{id} is stalled");
        match s.margins.gain_margin_db {
            Some(gm) => {
                assert!(gm > 0.0, "{id}: {gm} dB");
                let k = 10f64.powf(gm / 20.0);
                assert_eq!(
                    routh_rhp_roots(&closed(k * 0.999)),
                    0,
                    "{id}: {gm} dB is not yet enough"
                );
                assert_eq!(
                    routh_rhp_roots(&closed(k * 1.001)),
                    2,
                    "{id}: {gm} dB starts it"
                );
            }
            // No phase crossover: no gain starts it (the friction preset), and indeed none does.
            None => {
                assert!(s.margins.phase_crossovers.is_empty(), "{id}");
                for k in [0.01, 0.5, 2.0, 10.0, 1e3, 1e6] {
                    assert_eq!(routh_rhp_roots(&closed(k)), 0, "{id} at k = {k}");
                }
            }
        }
    }
}

#[test]
fn the_routh_count_agrees_with_the_running_engine() {
    let lin = stirling_lab::model::Linear::new(&presets::b10b().params);
    assert_eq!(routh_rhp_roots(lin.characteristic.coef()), 2);
    // (s − 1)(s + 2)(s² + s + 1) and (s − 1)²(s + 3): one and two roots on the right.
    assert_eq!(routh_rhp_roots(&[-2.0, -1.0, 0.0, 2.0, 1.0]), 1);
    assert_eq!(routh_rhp_roots(&[3.0, -5.0, 1.0, 1.0]), 2);
}

#[test]
fn both_paper_loci_share_the_600_k_operating_point() {
    let p = presets::b10b().params;
    let th = locus(&p, &Sweep::new(ParamName::TH, 600.0, 1500.0, 10)).unwrap();
    let bp = locus(&p, &Sweep::new(ParamName::BP, 0.1, 20.0, 10)).unwrap();
    for k in 0..4 {
        assert_eq!(th.branches[k].re[0], bp.branches[k].re[0]);
        assert_eq!(th.branches[k].im[0], bp.branches[k].im[0]);
    }
}

#[test]
fn b_p_locus_crosses_the_axis_at_the_critical_friction() {
    let p = presets::b10b().params;
    let l = locus(&p, &Sweep::new(ParamName::BP, 0.0, 20.0, 400)).unwrap();
    assert_eq!(l.crossings.len(), 1);
    let c = l.crossings[0];
    let direct = critical::critical_value(&p, ParamName::BP, None).unwrap();
    let rel = (c.value - direct.value.unwrap()).abs() / c.value;
    assert!(
        rel < stirling_lab::numeric::tolerance::CROSSING_PARAM_REL,
        "{rel}"
    );
    assert!(!c.into_rhp);
    assert!((c.frequency_hz - 12.87).abs() < 1.5);
}

#[test]
fn any_parameter_can_be_swept_and_its_critical_value_found() {
    let p = presets::b10b().params;
    for name in ParamName::ALL {
        let c = critical::critical_value(&p, name, None).unwrap();
        assert!(c.value.is_some() || c.reason.is_some(), "{name}");
    }
    // The displacer spring: too stiff or too soft and the engine stalls.
    let k_d = critical::critical_value(&p, ParamName::KD, None).unwrap();
    assert!(k_d.value.is_some());
}

#[test]
fn no_change_in_range_gives_none_with_a_reason() {
    let p = presets::b10b().params;
    let c = critical::critical_value(&p, ParamName::BP, Some((0.0, 1.0))).unwrap();
    assert_eq!(c.value, None);
    assert!(c.reason.unwrap().contains("runs for every b_p"));
}

#[test]
fn the_redraw_bundle_has_three_loci_and_a_1000_point_bode() {
    let p = presets::b10b().params;
    let a = redraw(&p, &default_loci(&p, 400), 1000).unwrap();
    assert_eq!(a.loci.len(), 3);
    assert_eq!(a.bode.w_rad_s.len(), 1000);
    assert!(a.loci.iter().all(|l| l.values.len() >= 400));
    // The T_h locus starts with every pole in the left half-plane (the paper's Fig. 4).
    let th = &a.loci[0];
    assert!(th.branches.iter().all(|b| b.re[0] < 0.0));
    // Phase starts in (−180, 180] and is continuous.
    let ph = &a.bode.phase_deg;
    assert!(ph[0] > -180.0 && ph[0] <= 180.0);
    assert!(ph.windows(2).all(|w| (w[1] - w[0]).abs() < 90.0));
}
