//! The nonlinear model against the linear paper and against itself (energy), the load sweep, and
//! the linear model's load figures.

use stirling_lab::analysis::poles::{closed_loop, linear};
use stirling_lab::model::{Load, ParamName, Params, presets};
use stirling_lab::nonlinear::engine::LegacyAlternator as Alternator;
use stirling_lab::nonlinear::linearize;
use stirling_lab::nonlinear::simulate::integrate;
use stirling_lab::nonlinear::{
    Engine, Outcome, SimConfig, SimOptions, linear_load, load_sweep, simulate,
};
use stirling_lab::numeric::tolerance;

fn b10b() -> Params {
    presets::b10b().params
}

/// The configuration of options written as requests before the shared load wrote them
/// (`sim.b_load`, `sim.alternator`): read through `SimOptions::migrate`.
fn resolved(p: &Params, o: SimOptions) -> SimConfig {
    o.resolve_with(p, &Load::None).expect("valid options").1
}

fn engine(p: &Params, o: SimOptions) -> Engine {
    Engine::new(p, resolved(p, o))
}

#[test]
fn linearization_is_the_papers_linear_model() {
    let p = b10b();
    let sim = simulate(&engine(&p, SimOptions::default())).unwrap();
    let mut paper = closed_loop(&linear(&p).unwrap()).unwrap().to_vec();
    paper.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    for (n, l) in sim.linearized.poles.iter().zip(&paper) {
        let d = ((n.re - l.re).powi(2) + (n.im - l.im).powi(2)).sqrt();
        assert!(d <= 1e-7 * l.norm(), "{n:?} vs {l}");
    }
}

#[test]
fn start_up_grows_at_the_linear_rate_and_frequency() {
    let p = b10b();
    let sim = simulate(&engine(&p, SimOptions::default())).unwrap();
    let s = sim.startup.expect("a start-up window");
    eprintln!("{s:?} outcome {:?} steps {:?}", sim.outcome, sim.steps);
    assert!(s.growth_error_rel < 0.02, "{s:?}");
    assert!(s.frequency_error_rel < 0.01, "{s:?}");
    // The linear model's pole (a regression pin, checked by Durand–Kerner in tests/paper.rs).
    assert!((s.linear_growth_rate_per_s - 5.481451).abs() < 1e-5);
    assert!((s.linear_frequency_hz - 12.870004).abs() < 1e-5);
    assert!(s.half_cycles >= 10, "{s:?}");
}

#[test]
fn b10b_settles_on_a_limit_cycle_that_balances_its_energy() {
    let p = b10b();
    let sim = simulate(&engine(
        &p,
        SimOptions {
            b_load: Some(2.0),
            duration_s: Some(4.0),
            ..Default::default()
        },
    ))
    .unwrap();
    let c = sim.cycle.expect("a cycle");
    eprintln!(
        "{:?} {:?}",
        sim.outcome,
        (
            c.frequency_hz,
            c.x_amplitude_m,
            c.y_amplitude_m,
            c.indicated_power_w,
            c.load_power_w,
            c.loss_power_w,
            c.energy_balance_rel,
            c.change_rel,
            c.phase_lead_deg
        )
    );
    assert_eq!(sim.outcome, Outcome::LimitCycle);
    assert!(
        c.energy_balance_rel.abs() < tolerance::ENERGY_BALANCE_REL,
        "{c:?}"
    );
    assert!(c.indicated_power_w > 0.0 && c.load_power_w > 0.0);
}

#[test]
fn stalled_engine_decays() {
    let p = presets::find("b10b-cold").unwrap().params;
    let sim = simulate(&engine(&p, SimOptions::default())).unwrap();
    eprintln!("{:?} {:?}", sim.outcome, sim.startup);
    assert!(!sim.linearized.running);
    assert!(matches!(sim.outcome, Outcome::Decaying | Outcome::Stopped));
    let first = sim.x_m[..100].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let last = sim.x_m[sim.x_m.len() - 100..]
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(last < 0.1 * first, "{first} -> {last}");
}

#[test]
fn load_sweep_finds_an_interior_maximum() {
    let p = b10b();
    let c = resolved(&p, SimOptions::default());
    let t = std::time::Instant::now();
    let sweep = load_sweep(&p, &c, Some(0.0), Some(8.0), 17).unwrap();
    assert_eq!(sweep.field, "load.b_load");
    assert!(!sweep.log_spaced);
    eprintln!("{:?}", t.elapsed());
    for pt in &sweep.points {
        eprintln!(
            "{:.2} {:?} {:.4} W y {:.4}",
            pt.value, pt.outcome, pt.load_power_w, pt.y_amplitude_m
        );
    }
    eprintln!("best {:?}\nlinear {:?}", sweep.best, sweep.linear);
    let best = sweep.best.unwrap();
    assert!(best.value > 0.0 && best.value < 8.0);
    let values: Vec<f64> = sweep.points.iter().map(|pt| pt.value).collect();
    let evenly: Vec<f64> = (0..17).map(|k| 0.5 * k as f64).collect();
    assert_eq!(values, evenly);
    // The best is the vertex of the parabola through the best grid point and its neighbours
    // (written here in the textbook's form, not the sweep's), simulated there: it beats them.
    let k = (1..16)
        .max_by(|&i, &j| {
            sweep.points[i]
                .load_power_w
                .total_cmp(&sweep.points[j].load_power_w)
        })
        .unwrap();
    let at = |i: usize| (sweep.points[i].value, sweep.points[i].load_power_w);
    let ((x0, y0), (x1, y1), (x2, y2)) = (at(k - 1), at(k), at(k + 1));
    let vertex = x1
        - 0.5 * ((x1 - x0).powi(2) * (y1 - y2) - (x1 - x2).powi(2) * (y1 - y0))
            / ((x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0));
    assert!(
        (best.value - vertex).abs() < 1e-9 * vertex,
        "{} {vertex}",
        best.value
    );
    assert!(best.load_power_w >= y1);
}

#[test]
fn a_sweep_from_above_zero_is_spaced_in_the_logarithm() {
    let p = b10b();
    let c = resolved(&p, SimOptions::default());
    let sweep = load_sweep(&p, &c, Some(2.0), Some(8.0), 3).unwrap();
    assert!(sweep.log_spaced);
    let values: Vec<f64> = sweep.points.iter().map(|pt| pt.value).collect();
    assert!((values[1] - 4.0).abs() < 1e-12, "{values:?}");
    assert_eq!((values[0], values[2]), (2.0, 8.0));
    // Still climbing at the sweep's end: the best is its last point, not a vertex past it.
    let rising = load_sweep(&p, &c, Some(0.5), Some(2.0), 3).unwrap();
    let power: Vec<f64> = rising.points.iter().map(|pt| pt.load_power_w).collect();
    assert!(power[0] < power[1] && power[1] < power[2], "{power:?}");
    assert_eq!(rising.best.as_ref(), rising.points.last());
    for (from, to, field) in [(-1.0, 8.0, "sweep.from"), (2.0, 2.0, "sweep.to")] {
        let e = load_sweep(&p, &c, Some(from), Some(to), 3).unwrap_err();
        assert!(e.to_string().contains(field), "{e}");
    }
}

mod fitting {
    use super::*;
    use stirling_lab::analysis::fit::{Targets, figures, fit};

    fn paper_targets() -> Targets {
        Targets {
            onset_t_h_k: Some(360.0),
            frequency_hz: Some(12.87),
            gain_margin_db: Some(-15.88),
            phase_margin_deg: Some(-17.0),
        }
    }

    #[test]
    fn recovers_the_paper_from_a_perturbed_b10b() {
        let p = b10b();
        let unknowns = [ParamName::KD, ParamName::KP, ParamName::BD, ParamName::VH0];
        let mut v = p.values();
        for (n, f) in unknowns.iter().zip([1.1, 0.92, 1.15, 0.9]) {
            v.set(*n, v.get(*n) * f);
        }
        let start = Params::new(v).unwrap();
        let t = std::time::Instant::now();
        let f = fit(&start, &unknowns, &paper_targets()).unwrap();
        eprintln!("{:?} {f:#?}", t.elapsed());
        assert!(f.converged && f.identifiable, "{f:#?}");
        let got = figures(&Params::new(f.params).unwrap()).unwrap();
        for (g, w) in got.iter().zip([360.0, 12.87, -15.88, -17.0]) {
            assert!((g.unwrap() - w).abs() <= 1e-6 * w.abs(), "{got:?}");
        }
        for x in &f.fitted {
            let truth = p.get(x.param);
            assert!((x.value - truth).abs() <= 1e-3 * truth, "{x:?} vs {truth}");
        }
    }

    #[test]
    fn says_when_targets_cannot_identify_the_unknowns() {
        let p = b10b();
        let targets = Targets {
            frequency_hz: Some(12.5),
            ..Default::default()
        };
        let f = fit(&p, &[ParamName::KD, ParamName::KP], &targets).unwrap();
        eprintln!("{f:#?}");
        assert!(!f.identifiable && f.rank == 1, "{f:#?}");
        assert!(f.message.contains("cannot identify"), "{}", f.message);
        // p0 and the volumes enter only as p0/V: a fit of both is rank-deficient however many targets.
        let f = fit(
            &p,
            &[ParamName::P0, ParamName::VH0, ParamName::VK0],
            &paper_targets(),
        )
        .unwrap();
        eprintln!("{f:#?}");
        assert!(!f.identifiable, "{f:#?}");
    }
}

#[test]
fn an_alternator_without_inductance_is_a_damper_of_k2_over_r() {
    let p = b10b();
    let alt = Alternator {
        motor_constant_n_per_a: 2.0,
        resistance_ohm: 2.0,
        inductance_h: 0.0,
    };
    let opts = |b_load, alternator| SimOptions {
        b_load: Some(b_load),
        alternator,
        duration_s: Some(4.0),
        ..Default::default()
    };
    let damper = simulate(&engine(&p, opts(2.0, None)))
        .unwrap()
        .cycle
        .unwrap();
    let coil = simulate(&engine(&p, opts(0.0, Some(alt))))
        .unwrap()
        .cycle
        .unwrap();
    assert!((damper.load_power_w - coil.load_power_w).abs() < 1e-9 * damper.load_power_w);
    // A coil's inductance is a fifth state; the start-up still follows the linearization.
    let with_l = Alternator {
        inductance_h: 0.05,
        ..alt
    };
    let sim = simulate(&engine(&p, opts(0.0, Some(with_l)))).unwrap();
    assert_eq!(sim.linearized.poles.len(), 5);
    let s = sim.startup.unwrap();
    assert!(
        s.growth_error_rel < 0.02 && s.frequency_error_rel < 0.01,
        "{s:?}"
    );
    let c = sim.cycle.unwrap();
    assert!(
        c.energy_balance_rel.abs() < tolerance::ENERGY_BALANCE_REL,
        "{c:?}"
    );
}

#[test]
fn dead_volumes_of_eq_7_weaken_the_engine_and_the_start_up_follows_its_linearization() {
    let p = b10b();
    let plain = simulate(&engine(&p, SimOptions::default())).unwrap();
    let dead = SimOptions {
        v_c: 2e-6,
        v_r: 4e-6,
        v_e: 2e-6,
        duration_s: Some(3.0),
        ..Default::default()
    };
    let sim = simulate(&engine(&p, dead)).unwrap();
    assert!(sim.linearized.growth_rate_per_s < plain.linearized.growth_rate_per_s);
    let s = sim.startup.unwrap();
    assert!(
        s.growth_error_rel < 0.02 && s.frequency_error_rel < 0.01,
        "{s:?}"
    );
}

#[test]
fn linear_model_carries_up_to_the_critical_b_p() {
    let p = b10b();
    let c = resolved(&p, SimOptions::default());
    let l = linear_load(&p, &c, 0.008).unwrap();
    // The bare engine's figures are for a damper one would add: it stalls past critical b_p.
    assert_eq!(l.field, "load.b_load");
    assert_eq!((l.value, l.runs_above), (0.0, Some(false)));
    let b_max = l.critical.unwrap();
    // The critical b_p (a regression pin, checked by Routh in tests/paper.rs) less b10b's own 0.1.
    assert!((b_max - (6.704252 - 0.1)).abs() < 1e-5, "{l:?}");
    assert_eq!(l.power_at_load_w, 0.0);
    // With no load it is the paper's engine: running, at the published 12.870 Hz.
    assert!(l.running_with_load);
    assert!((l.frequency_hz - 12.870).abs() < 0.001, "{l:?}");
    // A sweep by default runs a fifth past where the engine stalls.
    let (_, _, hi) = Load::Damper { b_load: 0.0 }.main_range().unwrap();
    assert!(1.2 * b_max < hi);
    assert_eq!(l.default_sweep(&c.load), (0.0, 1.2 * b_max));
    // Past it the engine stalls.
    let c = resolved(
        &p,
        SimOptions {
            b_load: Some(b_max * 1.01),
            ..Default::default()
        },
    );
    assert!(!linear_load(&p, &c, 0.008).unwrap().running_with_load);
    let stalled = p.with(ParamName::TH, 340.0).unwrap();
    let l = linear_load(&stalled, &resolved(&stalled, SimOptions::default()), 0.008).unwrap();
    assert_eq!((l.critical, l.running_with_load), (None, false));
    assert_eq!(l.matched.value, None);
}

#[test]
fn bad_options_are_named() {
    let p = b10b();
    let o = SimOptions {
        v_c: -1.0,
        x_stop_m: Some(0.05),
        duration_s: Some(100.0),
        samples: Some(1),
        ..Default::default()
    };
    let load = Load::Alternator {
        motor_constant_n_per_a: 0.0,
        coil_resistance_ohm: 0.5,
        inductance_h: -1.0,
        load_resistance_ohm: 1.0,
        capacitance_f: None,
    };
    let stirling_lab::analysis::AnalysisError::Invalid { fields } =
        o.resolve(&p, &load).unwrap_err()
    else {
        panic!("invalid expected")
    };
    let names: Vec<&str> = fields.iter().map(|f| f.field.as_str()).collect();
    for want in [
        "sim.v_c",
        "sim.x_stop_m",
        "sim.duration_s",
        "sim.samples",
        "load.motor_constant_n_per_a",
        "load.inductance_h",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    // An old request's fields, named where that request put them.
    let old = SimOptions {
        b_load: Some(f64::NAN),
        ..Default::default()
    };
    let err = old.resolve_with(&p, &Load::None).unwrap_err().to_string();
    assert!(err.contains("sim.b_load"), "{err}");
    let old = SimOptions {
        alternator: Some(Alternator {
            motor_constant_n_per_a: 0.0,
            resistance_ohm: 1.0,
            inductance_h: 0.0,
        }),
        ..Default::default()
    };
    let err = old.resolve_with(&p, &Load::None).unwrap_err().to_string();
    assert!(err.contains("sim.alternator"), "{err}");
}

#[test]
fn soft_stops_that_let_a_gas_space_close_are_an_error_not_a_panic() {
    let p = b10b();
    let o = SimOptions {
        stop_stiffness_n_per_m: Some(1.0),
        duration_s: Some(4.0),
        ..Default::default()
    };
    let err = simulate(&engine(&p, o)).unwrap_err();
    assert!(
        err.to_string().contains("sim.stop_stiffness_n_per_m"),
        "{err}"
    );
}

/// ode_solvers extrapolates an "endpoint" sample when the sample grid lands on the end time; with
/// stiff stops that sample was wild and read as a closed gas space. The run now ends half a sample
/// past the end and drops it.
#[test]
fn stiff_stops_and_a_grid_that_lands_on_the_end_time_are_fine() {
    let p = b10b();
    let c = resolved(
        &p,
        SimOptions {
            stop_stiffness_n_per_m: Some(1e7),
            duration_s: Some(2.0),
            ..Default::default()
        },
    );
    // Mid-cycle, in contact with a stop: where the 100-point sweep with these stops used to fail.
    let s0 = [
        -0.000859100381549056,
        0.8120899991518513,
        -0.0027215030412402414,
        0.7016514262814469,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        91.93232195285802,
        2.4227552622073127,
        108.12506959947201,
    ];
    let e = Engine::new(
        &p,
        SimConfig {
            load: Load::Damper {
                b_load: 8.0 * 3.0 / 99.0,
            },
            ..c.clone()
        },
    );
    let f = linearize(&e).unwrap().frequency_hz;
    let run = integrate(&e, s0, 0.0, 20.0 / f, 1.0 / (64.0 * f)).unwrap();
    assert_eq!(run.t.len(), 1281);
    let sim = simulate(&Engine::new(&p, c)).unwrap();
    assert_eq!(sim.t_s.len(), 2000);
    assert!(
        (sim.t_s.last().unwrap() - 2.0).abs() < 1e-9,
        "{:?}",
        sim.t_s.last()
    );
}

#[test]
fn the_default_run_is_long_enough_to_settle() {
    let p = b10b();
    for b_load in [0.0, 2.0, 4.0] {
        let o = SimOptions {
            b_load: Some(b_load),
            ..Default::default()
        };
        let sim = simulate(&engine(&p, o)).unwrap();
        assert_eq!(
            sim.outcome,
            Outcome::LimitCycle,
            "b_load {b_load}: {:?}",
            sim.config.duration_s
        );
    }
    // Issue 11: dead volumes weaken the engine (growth 2.9 1/s against 4.5 with the load alone);
    // the run was sized from the linear paper's model and ended still growing at 3.1 s.
    let o = SimOptions {
        b_load: Some(2.0),
        v_c: 2e-6,
        v_r: 4e-6,
        v_e: 1e-6,
        ..Default::default()
    };
    let sim = simulate(&engine(&p, o)).unwrap();
    assert_eq!(
        sim.outcome,
        Outcome::LimitCycle,
        "{:?}",
        sim.config.duration_s
    );
    assert!(sim.linearized.growth_rate_per_s < 3.0);
    let cold = presets::find("b10b-cold").unwrap().params;
    let c = resolved(&cold, SimOptions::default());
    assert_eq!(
        c.duration_s,
        stirling_lab::nonlinear::engine::DEFAULT_DURATION_S
    );
}

/// Issue 11: strokes were the extreme samples of the cycle, 0.14 % short for /api/simulate and up
/// to 0.7 % for the load sweep (the displacer turns around on its stop in about 2.5 ms). They are
/// now the turning points: the same run sampled 64 and 4096 times a period gives the same stroke.
#[test]
fn a_cycles_stroke_is_its_turning_points_not_its_samples() {
    use stirling_lab::nonlinear::simulate::last_cycle;
    for (b_load, what) in [(0.0, "on the stops"), (2.0, "loaded")] {
        let p = b10b();
        let e = engine(
            &p,
            SimOptions {
                b_load: Some(b_load),
                duration_s: Some(4.0),
                ..Default::default()
            },
        );
        let f = 16.7;
        let settled = integrate(&e, e.initial_state(), 0.0, 3.5, 1.0 / (64.0 * f)).unwrap();
        let s0 = *settled.s.last().unwrap();
        let cycles = 6.0 / f;
        let coarse = integrate(&e, s0, 3.5, cycles, 1.0 / (64.0 * f)).unwrap();
        let fine = integrate(&e, s0, 3.5, cycles, 1.0 / (4096.0 * f)).unwrap();
        let (_, a) = last_cycle(&e, &coarse);
        let (_, b) = last_cycle(&e, &fine);
        let (a, b) = (a.unwrap(), b.unwrap());
        // The fine run's extreme samples are within (2π/4096)²/2 ≈ 1.2e-6 of its turning points.
        for (name, x, y) in [
            ("x", a.x_amplitude_m, b.x_amplitude_m),
            ("y", a.y_amplitude_m, b.y_amplitude_m),
        ] {
            let rel = (x - y).abs() / y;
            assert!(
                rel < 2e-5,
                "{what}: the {name} stroke {x} m against {y} m ({rel:e})"
            );
        }
    }
}

#[test]
fn a_default_stop_stiffness_that_overflows_says_so_and_names_its_field() {
    // 100 × k_p for k_p = 1e307 is no double: the default is named as such, not "must be
    // finite" of a value the request never had; given, the stiffness is checked as sent.
    let p = b10b().with(ParamName::KP, 1e307).unwrap();
    let err = SimOptions::default()
        .resolve(&p, &Load::None)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("sim.stop_stiffness_n_per_m")
            && err.contains("by default 100 × the larger of k_d and k_p"),
        "{err}"
    );
    let given = SimOptions {
        stop_stiffness_n_per_m: Some(1e9),
        ..Default::default()
    };
    if let Err(e) = given.resolve(&p, &Load::None) {
        assert!(!e.to_string().contains("stop_stiffness"), "{e}");
    }
}
