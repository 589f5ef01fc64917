//! The harmonic-balance prediction of the limit cycle against the nonlinear simulation it
//! approximates (the integrator run until the cycle settles), with the default number of
//! harmonics and with the first-harmonic describing functions alone, and a stalled engine.

use std::f64::consts::PI;
use stirling_lab::api::{self, Context, Op, Stop};
use stirling_lab::model::{Load, PresetId, presets};
use stirling_lab::nonlinear::harmonic::{HarmonicBalance, harmonic_balance_with, loop_at};
use stirling_lab::nonlinear::multi_harmonic::DEFAULT_HARMONICS;
use stirling_lab::nonlinear::{Cycle, Engine, SimOptions, harmonic_balance, load_sweep, simulate};
use stirling_lab::numeric::C64;

/// The simulated last cycle (a limit cycle) and the engine for b10b with load `b_load`.
fn simulated(b_load: f64) -> (Cycle, Engine) {
    let p = presets::b10b().params;
    let load = Load::Damper { b_load };
    let e = Engine::new(&p, SimOptions::default().resolve(&p, &load).unwrap());
    let sim = simulate(&e).unwrap();
    assert_eq!(
        sim.outcome,
        stirling_lab::nonlinear::Outcome::LimitCycle,
        "b_load {b_load}"
    );
    (sim.cycle.unwrap(), e)
}

/// The maximum-power load of a 12-point sweep (about 5.76 N·s/m).
fn best_load() -> f64 {
    let p = presets::b10b().params;
    let c = SimOptions::default().resolve(&p, &Load::None).unwrap();
    let best = load_sweep(&p, &c, None, None, 12)
        .unwrap()
        .best
        .unwrap()
        .value;
    eprintln!("maximum-power load {best:.4} N·s/m");
    best
}

/// The relative differences of frequency, strokes, ∮P dV and load power, printed for the record.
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
        "{what}, {} harmonics: frequency {:+.3} %, x stroke {:+.3} %, y stroke {:+.3} %, ∮P dV \
         {:+.3} %, load power {:+.3} %; phase {:.2}° against {:.2}°",
        hb.harmonics,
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

/// The aim: frequency within 3 %, strokes within 5 %. Measured with the default 32 harmonics:
/// frequency +0.03, +0.02, +0.02 %; strokes within 0.05 %; ∮P dV +0.03, +0.06, +0.03 %; load
/// power +0.03, −0.05 %. Asserted besides the aim: a tenth of it, and ∮P dV and the load power
/// within 1 %, so that a change for the worse shows long before the aim is lost.
fn meets_the_aim(what: &str, d: [f64; 5]) {
    let names = ["frequency", "x stroke", "y stroke", "∮P dV", "load power"];
    let aim = [0.03, 0.05, 0.05, f64::INFINITY, f64::INFINITY];
    let held = [0.003, 0.005, 0.005, 0.01, 0.01];
    for i in 0..5 {
        assert!(
            d[i].abs() < aim[i] && d[i].abs() < held[i],
            "{what}: {} off by {:.3} %",
            names[i],
            100.0 * d[i]
        );
    }
}

/// The first harmonic alone: strokes within 5 %, the frequency not within the 3 % aimed at. The
/// cycles run into the stiff stops (strokes 1–7 % past them), where one harmonic overestimates
/// the stops' stiffening (a single mass 7 % past such stops: 14.7 % high, `tests/aft.rs`).
/// Measured: +20 % without load, +15 % at b_load 2, +7 % at the maximum-power load; asserted
/// above the simulation and within 25 %, as before the balance had more harmonics.
fn first_harmonic_as_before(what: &str, d: [f64; 5]) {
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

/// Both predictions for one load, checked; the default one's `first_harmonic` is the
/// first-harmonic answer itself.
fn check(what: &str, b_load: f64) {
    let (c, e) = simulated(b_load);
    let hb = harmonic_balance(&e, &Stop::never()).unwrap();
    assert_eq!(hb.harmonics, DEFAULT_HARMONICS);
    meets_the_aim(what, compare(what, &hb, &c));
    // The displacer's lead over the piston as the simulation's (measured: within 0.02–0.06°).
    let lead = (hb.phase_deg.unwrap() - c.phase_lead_deg + 180.0).rem_euclid(360.0) - 180.0;
    assert!(lead.abs() < 0.2, "{what}: the phase off by {lead}°");
    let one = harmonic_balance_with(&e, 1, &Stop::never()).unwrap();
    assert_eq!(one.harmonics, 1);
    first_harmonic_as_before(what, compare(what, &one, &c));
    // The default answer is refined from the first harmonic's: its Newton steps and more.
    assert!(
        hb.iterations > one.iterations,
        "{} {}",
        hb.iterations,
        one.iterations
    );
    let f = hb.first_harmonic.unwrap();
    assert_eq!(
        (
            Some(f.frequency_hz),
            Some(f.x_amplitude_m),
            Some(f.y_amplitude_m),
            Some(f.pv_work_j),
            Some(f.load_power_w)
        ),
        (
            one.frequency_hz,
            one.x_amplitude_m,
            one.y_amplitude_m,
            one.pv_work_j,
            one.load_power_w
        )
    );
    assert_eq!(one.first_harmonic, Some(f));
    // The describing curve and its intersection are the first harmonic's in both.
    assert_eq!(hb.describing_function, one.describing_function);
    assert_eq!(hb.intersection, one.intersection);
}

#[test]
fn without_load_the_prediction_matches_the_simulated_limit_cycle() {
    check("no load", 0.0);
}

#[test]
fn with_a_load_of_2_the_prediction_matches_the_simulated_limit_cycle() {
    check("b_load 2", 2.0);
}

#[test]
fn at_the_maximum_power_load_the_prediction_matches_the_simulated_limit_cycle() {
    check("maximum-power load", best_load());
}

#[test]
fn the_describing_curve_runs_from_minus_one_to_the_intersection_with_the_loop() {
    let (_, e) = simulated(0.0);
    let hb = harmonic_balance(&e, &Stop::never()).unwrap();
    runs_from_minus_one_to_the_loop(&e, &hb);
    let i = hb.intersection.unwrap();
    // At the first-harmonic prediction, which the higher harmonics move down.
    let f1 = hb.first_harmonic.unwrap().frequency_hz;
    assert!((i.w_rad_s / (2.0 * std::f64::consts::PI) - f1).abs() < 1e-12);
    assert!(hb.frequency_hz.unwrap() < 0.9 * f1);
}

#[test]
fn a_stalled_engine_has_no_limit_cycle_and_says_so() {
    for id in [PresetId::B10bCold, PresetId::B10bFriction] {
        let p = id.preset().params;
        let e = Engine::new(&p, SimOptions::default().resolve(&p, &Load::None).unwrap());
        for h in [1, DEFAULT_HARMONICS] {
            let hb = harmonic_balance_with(&e, h, &Stop::never()).unwrap();
            assert!(!hb.converged);
            assert!(
                hb.reason.as_ref().unwrap().contains("stalls"),
                "{:?}",
                hb.reason
            );
            assert_eq!(hb.harmonics, h);
            assert_eq!(hb.frequency_hz, None);
            assert_eq!(hb.y_amplitude_m, None);
            assert_eq!(hb.first_harmonic, None);
        }
    }
}

#[test]
fn the_request_takes_a_number_of_harmonics_and_names_one_out_of_bounds() {
    let cx = Context::default();
    let call = |body: &str| {
        let r = api::call(Op::HarmonicBalance, body.as_bytes(), &cx, &Stop::never());
        let v: serde_json::Value = serde_json::from_slice(&r.body).unwrap();
        (r.status, v)
    };
    let (status, v) = call(r#"{"sim": {"b_load": 2}, "harmonics": 1}"#);
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["harmonics"], 1);
    assert_eq!(v["frequency_hz"], v["first_harmonic"]["frequency_hz"]);
    let (status, v) = call(r#"{"sim": {"b_load": 2}}"#);
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["harmonics"], DEFAULT_HARMONICS);
    let (f, f1) = (
        v["frequency_hz"].as_f64().unwrap(),
        v["first_harmonic"]["frequency_hz"].as_f64().unwrap(),
    );
    assert!(f < 0.9 * f1, "{f} {f1}");
    for (body, value) in [
        (r#"{"harmonics": 0}"#, serde_json::json!(0)),
        (r#"{"harmonics": 65}"#, serde_json::json!(65)),
        (r#"{"harmonics": 2.5}"#, serde_json::json!(2.5)),
        (r#"{"harmonics": -3}"#, serde_json::json!(-3)),
    ] {
        let (status, v) = call(body);
        assert_eq!(status, 422, "{body}: {v}");
        assert_eq!(v["fields"][0]["field"], "harmonics", "{v}");
        assert_eq!(v["fields"][0]["value"], value, "{v}");
    }
    let (_, v) = call(r#"{"harmonics": 65}"#);
    assert!(
        v["fields"][0]["reason"]
            .as_str()
            .unwrap()
            .contains("from 1 to 64"),
        "{v}"
    );
}

/// On the first-harmonic balance the gas's work over a cycle is what the dampers and the load take
/// over it: ∮P dV = π ω [b_d |X|² + (b_p + b_load) |Y|² + b |X − Y|²], with the stops undamped (an
/// undamped stop's force depends on the position alone, so its first harmonic is in phase with the
/// motion and takes no work). The load's mean power is ½ b_load ω² |Y|².
#[test]
fn the_first_harmonic_s_work_is_what_its_dampers_and_its_load_take() {
    let p = presets::b10b().params;
    let b_load = 2.0;
    let undamped = SimOptions {
        stop_damping_ratio: Some(0.0),
        ..Default::default()
    };
    let e = Engine::new(&p, undamped.resolve(&p, &Load::Damper { b_load }).unwrap());
    let one = harmonic_balance_with(&e, 1, &Stop::never()).unwrap();
    assert!(one.converged, "{:?}", one.reason);
    let w = 2.0 * PI * one.frequency_hz.unwrap();
    let (x, y) = (one.x_amplitude_m.unwrap(), one.y_amplitude_m.unwrap());
    let lead = one.phase_deg.unwrap().to_radians();
    let relative = x * x + y * y - 2.0 * x * y * lead.cos();
    let taken = PI * w * (p.b_d * x * x + (p.b_p + b_load) * y * y + p.b * relative);
    let work = one.pv_work_j.unwrap();
    // Measured: within 3e-11 of each other (the balance is solved to 1e-10 of its forces).
    assert!(
        (work - taken).abs() < 1e-8 * taken,
        "∮P dV {work} J, taken {taken} J"
    );
    let power = one.load_power_w.unwrap();
    let expected = 0.5 * b_load * w * w * y * y;
    assert!(
        (power - expected).abs() < 1e-12 * expected,
        "{power} W, {expected} W"
    );
}

/// The first-harmonic answer solves the balance it states, checked here by sums of the model's
/// own forces over one period of the motion it predicts: the gas law's pressure (eq. 7,
/// `Engine::point`) and the stops' push, k·(penetration) + c·(its rate) while pushing
/// (`Engine::stop_forces`, the law the simulation integrates; the balance uses its closed form).
/// With x = x₀ + Re(X e^{jθ}), y = y₀ + Y cos θ, at the mean k_d x₀ + A_r P̄ = S̄x and
/// k_p y₀ + (A − A_r) P̄ = S̄y, and at the first harmonic (the damper load in D_p)
/// D_d X − jωbY + A_r P₁ = Sx₁ and D_p Y − jωbX + (A − A_r) P₁ = Sy₁.
#[test]
fn the_first_harmonic_answer_balances_the_forces_summed_over_its_cycle() {
    let p = presets::b10b().params;
    let b_load = 2.0;
    let e = Engine::new(
        &p,
        SimOptions::default()
            .resolve(&p, &Load::Damper { b_load })
            .unwrap(),
    );
    let one = harmonic_balance_with(&e, 1, &Stop::never()).unwrap();
    assert!(one.converged, "{:?}", one.reason);
    let w = 2.0 * PI * one.frequency_hz.unwrap();
    let x1 = C64::from_polar(
        one.x_amplitude_m.unwrap(),
        one.phase_deg.unwrap().to_radians(),
    );
    let (y1, x0, y0) = (
        one.y_amplitude_m.unwrap(),
        one.x_offset_m.unwrap(),
        one.y_offset_m.unwrap(),
    );
    let n = 1 << 16;
    let (mut p_mean, mut p1, mut sx_mean, mut sx1, mut sy_mean, mut sy1) = (
        0.0,
        C64::new(0.0, 0.0),
        0.0,
        C64::new(0.0, 0.0),
        0.0,
        C64::new(0.0, 0.0),
    );
    for i in 0..n {
        let theta = 2.0 * PI * i as f64 / n as f64;
        let turn = C64::from_polar(1.0, theta);
        let x = x0 + (x1 * turn).re;
        let vx = (C64::new(0.0, w) * x1 * turn).re;
        let y = y0 + y1 * theta.cos();
        let vy = -w * y1 * theta.sin();
        let dp = e.point(x, y).pressure_pa - p.p0;
        let (fx, fy) = e.stop_forces(x, vx, y, vy);
        let back = turn.conj();
        p_mean += dp;
        p1 += back * dp;
        sx_mean += fx;
        sx1 += back * fx;
        sy_mean += fy;
        sy1 += back * fy;
    }
    let (mean, first) = (1.0 / n as f64, 2.0 / n as f64);
    let (p_mean, sx_mean, sy_mean) = (p_mean * mean, sx_mean * mean, sy_mean * mean);
    let (p1, sx1, sy1) = (p1 * first, sx1 * first, sy1 * first);
    let j = C64::new(0.0, 1.0);
    let a_p = p.a - p.a_r;
    let dd = C64::new(p.k_d - p.m_d * w * w, w * (p.b + p.b_d));
    let dp = C64::new(p.k_p - p.m_p * w * w, w * (p.b + p.b_p + b_load));
    let terms = [
        (
            "displacer, first harmonic",
            vec![dd * x1, -j * w * p.b * y1, p1 * p.a_r, -sx1],
        ),
        (
            "piston, first harmonic",
            vec![dp * y1, -j * w * p.b * x1, p1 * a_p, -sy1],
        ),
        (
            "displacer, mean",
            vec![
                (p.k_d * x0).into(),
                (p.a_r * p_mean).into(),
                (-sx_mean).into(),
            ],
        ),
        (
            "piston, mean",
            vec![
                (p.k_p * y0).into(),
                (a_p * p_mean).into(),
                (-sy_mean).into(),
            ],
        ),
    ];
    // The balance's force scale: its stiffest spring over a stop's width.
    let scale = p.k_d.max(p.k_p).max(p.m_d * w * w).max(p.m_p * w * w) * e.c.y_stop_m;
    for (what, t) in terms {
        let sum: C64 = t.iter().sum();
        // Measured: at most 7e-6 of the scale, from the sums' rectangle rule across the
        // damped stop's step in force at touch (the balance itself is solved to 1e-10).
        assert!(sum.norm() < 2e-5 * scale, "{what}: {sum} N left of {t:?}");
    }
    // And the damped stops are in contact: the test reaches them.
    assert!(sy1.norm() > 0.0 || sx1.norm() > 0.0);
}

/// `loop_at` is the paper's L = G1·G2 (eq. 17) of the linearised engine: with the dynamic
/// stiffnesses D = [[D_d, −sb], [−sb, D_p]] (the load's own in D_p), the areas a = (A_r, A − A_r)
/// and the pressure's slopes ∇P at rest, the engine's equations are (D + a ∇Pᵀ)·(X, Y) = 0, and
/// 1 + L = det(D + a ∇Pᵀ) / det D · D_d / (D_d + A_r ∂P/∂x). Checked here with the slopes by
/// central differences of eq. (7)'s pressure (`Engine::point`), for a damper and an alternator
/// (force K·i with the current i = K·sY / (R_c + R_l + sL): a stiffness s K² / (R_c + R_l + sL)).
#[test]
fn the_engine_s_loop_is_its_determinant_over_the_unpressurised_one() {
    let p = presets::b10b().params;
    let (k, rc, l, rl) = (2.0, 0.5, 0.01, 4.0);
    let damper = |s: C64| s * 3.0;
    let alternator = |s: C64| s * k * k / (C64::new(rc + rl, 0.0) + s * l);
    let loads: [(Load, &dyn Fn(C64) -> C64); 2] = [
        (Load::Damper { b_load: 3.0 }, &damper),
        (
            Load::Alternator {
                motor_constant_n_per_a: k,
                coil_resistance_ohm: rc,
                inductance_h: l,
                load_resistance_ohm: rl,
                capacitance_f: None,
            },
            &alternator,
        ),
    ];
    for (load, stiffness) in loads {
        let e = Engine::new(&p, SimOptions::default().resolve(&p, &load).unwrap());
        let h = 1e-7;
        let pr = |x: f64, y: f64| e.point(x, y).pressure_pa;
        let dpx = (pr(h, 0.0) - pr(-h, 0.0)) / (2.0 * h);
        let dpy = (pr(0.0, h) - pr(0.0, -h)) / (2.0 * h);
        let a_p = p.a - p.a_r;
        for w in [5.0, 40.0, 80.9, 300.0, 2000.0] {
            let s = C64::new(0.0, w);
            let dd = s * s * p.m_d + s * (p.b + p.b_d) + p.k_d;
            let dp = s * s * p.m_p + s * (p.b + p.b_p) + p.k_p + stiffness(s);
            let sb = s * p.b;
            let bare = dd * dp - sb * sb;
            let pressurised =
                (dd + p.a_r * dpx) * (dp + a_p * dpy) - (-sb + p.a_r * dpy) * (-sb + a_p * dpx);
            let want = pressurised / bare * dd / (dd + p.a_r * dpx) - 1.0;
            let got = loop_at(&e, w);
            assert!(
                (got - want).norm() < 1e-7 * want.norm().max(1.0),
                "{load:?} at {w} rad/s: {got} against {want}"
            );
        }
    }
}

/// With a load the describing curve still starts at −1 (where the loaded engine's loop crosses,
/// scaled by the gain that balances it) and ends on the loop at the limit cycle: the load's
/// stiffness is in both the loop and the equivalent engine.
#[test]
fn with_a_load_the_describing_curve_runs_from_minus_one_to_the_loop() {
    let p = presets::b10b().params;
    let e = Engine::new(
        &p,
        SimOptions::default()
            .resolve(&p, &Load::Damper { b_load: 2.0 })
            .unwrap(),
    );
    let hb = harmonic_balance(&e, &Stop::never()).unwrap();
    assert!(hb.converged, "{:?}", hb.reason);
    runs_from_minus_one_to_the_loop(&e, &hb);
}

/// The describing curve of `hb` (for the engine `e`) starts at −1, at a gain below the real
/// engine's 1, and ends at g = 1 on the loop L(jω) at the intersection, its frequency there
/// the intersection's.
fn runs_from_minus_one_to_the_loop(e: &Engine, hb: &HarmonicBalance) {
    let d = &hb.describing_function;
    // At the smallest amplitude the engine balances where g·L(jω) = −1, the linear crossing.
    let (re, im) = (d.minus_inverse_n_re[0], d.minus_inverse_n_im[0]);
    assert!((re + 1.0).abs() < 1e-4 && im.abs() < 1e-4, "{re} {im}");
    assert!(d.feedback_gain[0] < 1.0);
    let n = d.y_amplitude_m.len();
    assert!((10..=100).contains(&n), "{n}");
    assert_eq!(d.feedback_gain[n - 1], 1.0);
    let i = hb.intersection.unwrap();
    let l = loop_at(e, i.w_rad_s);
    assert_eq!((i.re, i.im), (l.re, l.im));
    let (re, im) = (d.minus_inverse_n_re[n - 1], d.minus_inverse_n_im[n - 1]);
    assert!(
        (re - i.re).abs() < 1e-9 && (im - i.im).abs() < 1e-9,
        "{re} {im} against {i:?}"
    );
    let last = d.frequency_hz[n - 1];
    assert!(
        (last - i.w_rad_s / (2.0 * PI)).abs() < 1e-12 * last,
        "{last} Hz, {i:?}"
    );
}
