//! The dashboard's full redraw bundle on one core: three 400-point loci (T_h from just above T_k
//! to 1500 K, b 0–300, b_p 0–20), a 1000-point Bode, the Nyquist count, all margins, onset T_h
//! and the critical b and b_p; and its parts.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stirling_lab::analysis::locus::locus;
use stirling_lab::analysis::{analyze, critical, redraw, summary::default_loci};
use stirling_lab::model::{ParamName, presets};

fn bench(c: &mut Criterion) {
    let p = presets::b10b().params;
    let loci = default_loci(&p, 400);
    c.bench_function("redraw_bundle_b10b", |b| {
        b.iter(|| redraw(black_box(&p), black_box(&loci), 1000).unwrap())
    });
    let one = [loci[0]];
    c.bench_function("api_redraw_one_locus_json", |b| {
        b.iter(|| serde_json::to_vec(&redraw(black_box(&p), &one, 1000).unwrap()).unwrap())
    });
    let a = redraw(&p, &one, 1000).unwrap();
    c.bench_function("json_of_one_redraw", |b| {
        b.iter(|| serde_json::to_vec(black_box(&a)).unwrap())
    });
    let (x, y) = stirling_lab::analysis::design_map::default_axes(&p, 200);
    c.bench_function("design_map_200x200_both_cores", |b| {
        b.iter(|| stirling_lab::analysis::design_map::design_map(black_box(&p), &x, &y).unwrap())
    });
    c.bench_function("summary_b10b", |b| {
        b.iter(|| analyze(black_box(&p)).unwrap())
    });
    c.bench_function("locus_t_h_400", |b| {
        b.iter(|| locus(black_box(&p), black_box(&loci[0])).unwrap())
    });
    c.bench_function("critical_b_p", |b| {
        b.iter(|| critical::critical_value(black_box(&p), ParamName::BP, None).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
