//! Design under uncertainty: the Monte Carlo (10,000 samples, every parameter at 5 %) on one
//! thread (as the WebAssembly module runs it) and on the host's cores (as the server does), the
//! sensitivities, and the harmonic-balance prediction.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stirling_lab::analysis::monte_carlo::monte_carlo_on;
use stirling_lab::analysis::sensitivity::sensitivity;
use stirling_lab::api::{Context, Op, Stop};
use stirling_lab::model::{ParamName, presets};

// As the server binary runs: the elementary functions from the libm crate.
stirling_lab::one_libm!();

fn bench(c: &mut Criterion) {
    let p = presets::b10b().params;
    let tol = ParamName::ALL.iter().map(|n| (*n, 0.05)).collect();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut g = c.benchmark_group("monte_carlo");
    g.sample_size(10);
    g.bench_function("monte_carlo_10000_one_thread", |b| {
        b.iter(|| monte_carlo_on(black_box(&p), &tol, 10_000, 1, &Stop::never(), 1).unwrap())
    });
    g.bench_function("monte_carlo_10000_all_cores", |b| {
        b.iter(|| monte_carlo_on(black_box(&p), &tol, 10_000, 1, &Stop::never(), cores).unwrap())
    });
    g.finish();
    c.bench_function("sensitivity_b10b", |b| {
        b.iter(|| sensitivity(black_box(&p)).unwrap())
    });
    let cx = Context::default();
    let mc = br#"{"tolerances":{"a":0.05,"a_r":0.05,"b":0.05,"b_d":0.05,"b_p":0.05,"k_d":0.05,"k_p":0.05,"m_d":0.05,"m_p":0.05,"p0":0.05,"t_h":0.05,"t_k":0.05,"v_h0":0.05,"v_k0":0.05},"samples":10000}"#;
    let e = stirling_lab::nonlinear::Engine::new(
        &p,
        stirling_lab::nonlinear::SimOptions::default()
            .resolve(&p, &stirling_lab::model::Load::Damper { b_load: 2.0 })
            .unwrap(),
    );
    c.bench_function("harmonic_balance_b10b_b_load_2", |b| {
        b.iter(|| stirling_lab::nonlinear::harmonic_balance(black_box(&e), &Stop::never()).unwrap())
    });
    let mut g = c.benchmark_group("api");
    g.sample_size(10);
    g.bench_function("api_monte_carlo_10000", |b| {
        b.iter(|| stirling_lab::api::call(Op::MonteCarlo, black_box(mc), &cx, &Stop::never()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
