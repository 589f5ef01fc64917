//! The core's answers as both hosts give them (request JSON in, response JSON out), for the same
//! requests `scripts/bench-browser.mjs` sends to the WebAssembly module in Chromium: the redraw
//! while T_h is dragged (the T_h locus from the memo) and while b_p is dragged (everything
//! computed), the 200 × 200 design map (on both cores), and 2 s of the nonlinear engine.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stirling_lab::api::{Context, Op, Stop};

fn call(op: Op, body: &[u8], cx: &Context) -> stirling_lab::api::Reply {
    stirling_lab::api::call(op, body, cx, &Stop::never())
}

// As the server binary runs: the elementary functions from the libm crate.
stirling_lab::one_libm!();

fn bench(c: &mut Criterion) {
    let cx = Context::default();
    let mut i = 0u32;
    let mut next = |name: &str, lo: f64, span: f64| {
        i = (i + 1) % 997;
        let v = lo + span * f64::from(i) / 997.0;
        format!(r#"{{"preset":"b10b","params":{{"{name}":{v}}},"locus":{{"param":"t_h"}}}}"#)
    };
    c.bench_function("api_analysis_t_h_drag", |b| {
        b.iter(|| {
            call(
                Op::Analysis,
                next("t_h", 400.0, 800.0).as_bytes(),
                black_box(&cx),
            )
        })
    });
    c.bench_function("api_analysis_b_p_drag", |b| {
        b.iter(|| {
            call(
                Op::Analysis,
                next("b_p", 0.05, 5.0).as_bytes(),
                black_box(&cx),
            )
        })
    });
    // The same drag of T_h with the issue's alternator on the piston: a 5th-order machine, its
    // critical values, its power and the matched load computed at every step.
    let alternator = r#""load":{"kind":"alternator","motor_constant_n_per_a":2,"coil_resistance_ohm":0.5,"inductance_h":0.01,"load_resistance_ohm":4}"#;
    c.bench_function("api_analysis_t_h_drag_alternator", |b| {
        b.iter(|| {
            let body = next("t_h", 400.0, 800.0).replacen('{', &format!("{{{alternator},"), 1);
            call(Op::Analysis, body.as_bytes(), black_box(&cx))
        })
    });
    let map = br#"{"x":{"param":"t_h","points":200},"y":{"param":"b_p","points":200}}"#;
    c.bench_function("api_design_map_200x200", |b| {
        b.iter(|| call(Op::DesignMap, black_box(map), &cx))
    });
    // Design to requirements, the issue's figure: three variables, two requirements, 16 starts
    // (the alternator on the piston; the design nearest b10b that starts below 400 K and runs at
    // 13 to 14 Hz).
    let problem = format!(
        r#"{{{alternator},"variables":{{"k_d":{{}},"m_d":{{}},"a":{{}}}},"requirements":{{"onset_t_h_k":{{"max":400}},"frequency_hz":{{"min":13,"max":14}}}},"starts":16}}"#
    );
    c.bench_function("api_design_3_variables_2_requirements", |b| {
        b.iter(|| call(Op::Design, black_box(problem.as_bytes()), &cx))
    });
    // A 20-point front over three variables: the load power at 4 mm against the onset, over
    // k_d, m_d and the load resistance, the frequency held between 12 and 15 Hz.
    let front = format!(
        r#"{{{alternator},"linear":{{"y_amplitude_m":0.004}},"variables":{{"k_d":{{}},"m_d":{{}},"load.load_resistance_ohm":{{}}}},"requirements":{{"frequency_hz":{{"min":12,"max":15}}}},"pareto":{{"x":{{"maximize":"load_power_w"}},"y":{{"minimize":"onset_t_h_k"}},"points":20}}}}"#
    );
    c.bench_function("api_design_pareto_20_points", |b| {
        b.iter(|| call(Op::Design, black_box(front.as_bytes()), &cx))
    });
    // "Start it here" for b10b stalled at 340 K: 13 single fields and 78 pairs.
    c.bench_function("api_start_here_b10b_340_k", |b| {
        b.iter(|| call(Op::StartHere, black_box(br#"{"params":{"t_h":340}}"#), &cx))
    });
    let sim = br#"{"sim":{"duration_s":2}}"#;
    c.bench_function("api_simulate_2s", |b| {
        b.iter(|| call(Op::Simulate, black_box(sim), &cx))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
