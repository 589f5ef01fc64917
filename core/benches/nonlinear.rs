//! Beyond the paper: the nonlinear start-up (2 s and 10 s of engine time, default tolerances), the
//! load sweep with its maximum-power point, and the four-target fit from a perturbed b10b.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stirling_lab::analysis::fit::{Targets, fit};
use stirling_lab::model::{Load, ParamName, Params, presets};
use stirling_lab::nonlinear::{
    ControllerOptions, Engine, SimOptions, ThStep, load_sweep, simulate,
};

fn bench(c: &mut Criterion) {
    let p = presets::b10b().params;
    let engine = |o: SimOptions, load: Load| Engine::new(&p, o.resolve(&p, &load).unwrap());
    let two = engine(
        SimOptions {
            duration_s: Some(2.0),
            ..Default::default()
        },
        Load::None,
    );
    c.bench_function("simulate_2s_b10b", |b| {
        b.iter(|| simulate(black_box(&two)).unwrap())
    });
    let ten = engine(
        SimOptions {
            duration_s: Some(10.0),
            ..Default::default()
        },
        Load::Damper { b_load: 2.0 },
    );
    c.bench_function("simulate_10s_b10b_loaded", |b| {
        b.iter(|| simulate(black_box(&ten)).unwrap())
    });
    // The controlled run: the alternator held at a 3 mm stroke through a 600 → 700 K
    // step at 8 s of 20 s.
    let held = engine(
        SimOptions {
            duration_s: Some(20.0),
            controller: Some(ControllerOptions::Stroke {
                y_amplitude_m: 0.003,
                acts_on: Some("load.motor_constant_n_per_a".into()),
                kp: None,
                ki: None,
            }),
            t_h_steps: vec![ThStep {
                at_s: 8.0,
                t_h: 700.0,
            }],
            ..Default::default()
        },
        Load::Alternator {
            motor_constant_n_per_a: 2.0,
            coil_resistance_ohm: 0.5,
            inductance_h: 0.01,
            load_resistance_ohm: 4.0,
            capacitance_f: None,
        },
    );
    let mut slow = c.benchmark_group("slow");
    slow.sample_size(10);
    slow.bench_function("simulate_20s_b10b_stroke_controlled", |b| {
        b.iter(|| simulate(black_box(&held)).unwrap())
    });
    let cfg = SimOptions::default().resolve(&p, &Load::None).unwrap();
    slow.bench_function("load_sweep_25_points", |b| {
        b.iter(|| load_sweep(black_box(&p), &cfg, None, None, 25).unwrap())
    });
    slow.finish();
    let unknowns = [ParamName::KD, ParamName::KP, ParamName::BD, ParamName::VH0];
    let mut v = p.values();
    for (n, f) in unknowns.iter().zip([1.1, 0.92, 1.15, 0.9]) {
        v.set(*n, v.get(*n) * f);
    }
    let start = Params::new(v).unwrap();
    let targets = Targets {
        onset_t_h_k: Some(360.0),
        frequency_hz: Some(12.87),
        gain_margin_db: Some(-15.88),
        phase_margin_deg: Some(-17.0),
    };
    c.bench_function("fit_4_unknowns_4_targets", |b| {
        b.iter(|| fit(black_box(&start), &unknowns, &targets).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
