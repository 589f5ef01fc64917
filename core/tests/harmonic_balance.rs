//! The harmonic-balance prediction of the limit cycle against the nonlinear simulation it
//! approximates (the integrator run until the cycle settles), and a stalled engine.

use stirling_lab::model::{PresetId, presets};
use stirling_lab::nonlinear::harmonic::{HarmonicBalance, loop_at};
use stirling_lab::nonlinear::{Cycle, Engine, SimOptions, harmonic_balance, load_sweep, simulate};
use stirling_lab::numeric::Stop;

/// The prediction and the simulated last cycle (a limit cycle) for b10b with load `b_load`.
fn both(b_load: f64) -> (HarmonicBalance, Cycle, Engine) {
    let p = presets::b10b().params;
    let opts = SimOptions {
        b_load,
        ..Default::default()
    };
    let c = opts.resolve(&p).unwrap();
    let e = Engine::new(&p, c);
    let hb = harmonic_balance(&e, &Stop::never()).unwrap();
    let sim = simulate(&e).unwrap();
    assert_eq!(
        sim.outcome,
        stirling_lab::nonlinear::Outcome::LimitCycle,
        "b_load {b_load}"
    );
    (hb, sim.cycle.unwrap(), e)
}

/// The relative differences of frequency, strokes, work and load power, printed for the record.
fn compare(what: &str, hb: &HarmonicBalance, c: &Cycle) -> [f64; 5] {
    assert!(hb.converged, "{what}: {:?}", hb.reason);
    let rel = |a: Option<f64>, b: f64| (a.unwrap() - b) / b;
    let d = [
        rel(hb.frequency_hz, c.frequency_hz),
        rel(hb.x_amplitude_m, c.x_amplitude_m),
        rel(hb.y_amplitude_m, c.y_amplitude_m),
        rel(hb.pv_work_j, c.indicated_work_j),
        if c.load_power_w > 0.0 {
            rel(hb.load_power_w, c.load_power_w)
        } else {
            0.0
        },
    ];
    eprintln!(
        "{what}: frequency {:+.3} %, x stroke {:+.3} %, y stroke {:+.3} %, ∮P dV {:+.3} %, load power \
         {:+.3} %; phase {:.2}° against {:.2}°",
        100.0 * d[0],
        100.0 * d[1],
        100.0 * d[2],
        100.0 * d[3],
        100.0 * d[4],
        hb.phase_deg.unwrap(),
        c.phase_lead_deg
    );
    d
}

/// Strokes within 5 %, as aimed. The frequency is not within the 3 % aimed at: the limit cycle
/// runs into the stiff stops (strokes 1–7 % past them), where a first-harmonic describing function
/// is known to overestimate the stops' stiffening (a single mass on the same stops, 7 % past them:
/// the describing function's frequency is 13.5 % above the exact period's). Measured: +20 %
/// without load, +15 % at b_load 2, +7 % at the maximum-power load; asserted above the
/// simulation and within 25 %, so that a change for the better or the worse shows.
fn within(what: &str, d: [f64; 5]) {
    assert!(
        d[0] > 0.0 && d[0] < 0.25,
        "{what}: frequency off by {:.3} %",
        100.0 * d[0]
    );
    assert!(
        d[1].abs() < 0.05,
        "{what}: x stroke off by {:.3} %",
        100.0 * d[1]
    );
    assert!(
        d[2].abs() < 0.05,
        "{what}: y stroke off by {:.3} %",
        100.0 * d[2]
    );
}

#[test]
fn without_load_the_prediction_matches_the_simulated_limit_cycle() {
    let (hb, c, _) = both(0.0);
    within("no load", compare("no load", &hb, &c));
}

#[test]
fn with_a_load_of_2_the_prediction_matches_the_simulated_limit_cycle() {
    let (hb, c, _) = both(2.0);
    within("b_load 2", compare("b_load 2", &hb, &c));
}

#[test]
fn at_the_maximum_power_load_the_prediction_matches_the_simulated_limit_cycle() {
    let p = presets::b10b().params;
    let c = SimOptions::default().resolve(&p).unwrap();
    let sweep = load_sweep(&p, &c, 0.0, None, 12).unwrap();
    let best = sweep.best.unwrap().b_load;
    eprintln!("maximum-power load {best:.4} N·s/m");
    let (hb, c, _) = both(best);
    within("maximum-power load", compare("maximum-power load", &hb, &c));
}

#[test]
fn the_describing_curve_runs_from_minus_one_to_the_intersection_with_the_loop() {
    let (hb, _, e) = both(0.0);
    let d = &hb.describing_function;
    // At the smallest amplitude the engine balances where g·L(jω) = −1, the linear crossing.
    let (re, im) = (d.minus_inverse_n_re[0], d.minus_inverse_n_im[0]);
    assert!((re + 1.0).abs() < 1e-4 && im.abs() < 1e-4, "{re} {im}");
    assert!(d.feedback_gain[0] < 1.0);
    let n = d.y_amplitude_m.len();
    assert!((10..=100).contains(&n), "{n}");
    assert_eq!(d.feedback_gain[n - 1], 1.0);
    let i = hb.intersection.unwrap();
    let l = loop_at(&e, i.w_rad_s);
    assert_eq!((i.re, i.im), (l.re, l.im));
    let (re, im) = (d.minus_inverse_n_re[n - 1], d.minus_inverse_n_im[n - 1]);
    assert!(
        (re - i.re).abs() < 1e-9 && (im - i.im).abs() < 1e-9,
        "{re} {im} against {i:?}"
    );
    assert!((i.w_rad_s / (2.0 * std::f64::consts::PI) - hb.frequency_hz.unwrap()).abs() < 1e-12);
}

#[test]
fn a_stalled_engine_has_no_limit_cycle_and_says_so() {
    for id in [PresetId::B10bCold, PresetId::B10bFriction] {
        let p = id.preset().params;
        let e = Engine::new(&p, SimOptions::default().resolve(&p).unwrap());
        let hb = harmonic_balance(&e, &Stop::never()).unwrap();
        assert!(!hb.converged);
        assert!(
            hb.reason.as_ref().unwrap().contains("stalls"),
            "{:?}",
            hb.reason
        );
        assert_eq!(hb.frequency_hz, None);
        assert_eq!(hb.y_amplitude_m, None);
    }
}
