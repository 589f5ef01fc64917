//! Invariants over random parameter sets: what must hold for every engine, not just the paper's.

mod common;
use common::engine;

use proptest::prelude::*;
use stirling_lab::analysis::locus::{Sweep, assign, locus};
use stirling_lab::analysis::poles::{closed_loop, linear};
use stirling_lab::analysis::{AnalysisError, analyze, redraw, summary::default_loci};
use stirling_lab::model::{Linear, ParamName, ParamValues, Params, presets};
use stirling_lab::numeric::finite::Finite;
use stirling_lab::numeric::{C64, tolerance};

/// `cases` per property, or `PROPTEST_CASES` when set (for long soak runs). The failures of past
/// runs, committed in `properties.proptest-regressions`, are replayed first on every run.
fn config(cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(cases);
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::SourceParallel("proptest-regressions"),
        )),
        ..ProptestConfig::default()
    }
}

fn has_conjugate(z: C64, all: &[C64]) -> bool {
    all.iter()
        .any(|w| (w.conj() - z).norm() <= 1e-9 * z.norm().max(1.0))
}

proptest! {
    #![proptest_config(config(96))]

    #[test]
    fn poles_come_in_conjugate_pairs(p in engine()) {
        let poles = closed_loop(&linear(&p).unwrap()).unwrap();
        for z in poles {
            prop_assert!(has_conjugate(z, &poles), "{z} has no conjugate in {poles:?}");
        }
    }

    #[test]
    fn state_space_poles_are_the_roots_of_one_plus_loop_with_the_displacer_factor_divided_out(p in engine()) {
        let lin = Linear::new(&p);
        let eig = lin.poles().unwrap();
        let numerator = &lin.open_loop.den + &lin.open_loop.num;
        let mut roots = numerator.roots().unwrap();
        // Divide out D_d: drop the roots nearest its two roots.
        for d in lin.d_d.roots().unwrap() {
            let (i, _) = roots.iter().enumerate()
                .min_by(|a, b| (a.1 - d).norm().total_cmp(&(b.1 - d).norm())).unwrap();
            roots.remove(i);
        }
        let roots: [C64; 4] = roots.try_into().unwrap();
        let matched = assign(&eig, &roots);
        let scale = eig.iter().fold(0.0_f64, |m, z| m.max(z.norm()));
        for (a, b) in eig.iter().zip(matched.iter()) {
            prop_assert!((a - b).norm() <= 1e-5 * scale, "{a} vs {b}");
        }
    }

    #[test]
    fn nyquist_count_agrees_with_the_eigenvalues(p in engine()) {
        let s = analyze(&p).unwrap();
        let n = &s.nyquist;
        prop_assert!(n.consistent || n.note.is_some());
        if n.note.is_none() {
            prop_assert_eq!(n.encirclements_cw + n.open_loop_rhp_poles as i64, s.rhp_poles as i64);
        }
        // The criterion is a theorem: where the count is defined it never disagrees.
        prop_assert!(
            n.note.as_deref().is_none_or(|t| !t.starts_with("Z = N + P")),
            "{:?}", n.note
        );
        // P, counted here by Routh on the open loop's denominator (where the count is defined:
        // an open-loop pole on the axis is noted).
        let lin = Linear::new(&p);
        if let (None, Some(rhp)) = (&n.note, common::routh(lin.open_loop.den.coef())) {
            prop_assert_eq!(n.open_loop_rhp_poles, rhp);
        }
    }

    #[test]
    fn every_reported_crossover_is_a_crossover(p in engine()) {
        let s = analyze(&p).unwrap();
        let lin = Linear::new(&p);
        for c in &s.margins.phase_crossovers {
            let l = lin.loop_at(c.w_rad_s);
            prop_assert!(l.im.abs() / l.norm() <= tolerance::CROSSOVER_RESIDUAL, "Im L / |L| = {} at {}", l.im / l.norm(), c.w_rad_s);
            prop_assert!(l.re < 0.0);
        }
        for c in &s.margins.gain_crossovers {
            let m = lin.loop_at(c.w_rad_s).norm();
            prop_assert!((m - 1.0).abs() <= tolerance::CROSSOVER_RESIDUAL, "|L| - 1 = {} at {}", m - 1.0, c.w_rad_s);
        }
    }

    #[test]
    fn locus_branches_are_continuous(p in engine()) {
        let req = Sweep::new(ParamName::TH, p.t_k * 1.001, 1500.0, 200);
        let l = locus(&p, &req).unwrap();
        for w in 1..l.values.len() {
            let prev: [C64; 4] = std::array::from_fn(|k| C64::new(l.branches[k].re[w - 1], l.branches[k].im[w - 1]));
            let next: [C64; 4] = std::array::from_fn(|k| C64::new(l.branches[k].re[w], l.branches[k].im[w]));
            // Each step continues every branch by the optimal pairing.
            prop_assert_eq!(assign(&prev, &next), next);
        }
        // Against what the tests compute: the requested grid is all there, in order, the extra
        // samples between its points; every sample's poles are the roots found here of its
        // characteristic polynomial; and no step jumps by more than the documented 4 % of the
        // poles' size, unless the refinement reached its depth (a step of 1/2¹² of the grid's)
        // or its budget (three extra samples per point).
        let grid = req.values();
        let mut at = 0;
        for g in &grid {
            let found = l.values[at..].iter().position(|v| v == g);
            prop_assert!(found.is_some(), "grid value {} missing", g);
            at += found.unwrap();
        }
        prop_assert!(l.values.windows(2).all(|w| w[0] < w[1]), "values ascending");
        let gap = (req.to - req.from) / 199.0;
        let exhausted = l.values.len() >= 200 + tolerance::LOCUS_REFINE_BUDGET * 200;
        for (i, &v) in l.values.iter().enumerate() {
            let roots = common::durand_kerner(&stirling_lab::model::linear::characteristic(&p.with(ParamName::TH, v).unwrap()));
            let scale = roots.iter().fold(0.0f64, |m, z| m.max(z.norm()));
            for k in 0..4 {
                let z = C64::new(l.branches[k].re[i], l.branches[k].im[i]);
                let near = roots.iter().fold(f64::INFINITY, |m, r| m.min((r - z).norm()));
                prop_assert!(near <= 1e-7 * scale, "at {}: pole {} is not a root ({:?})", v, z, roots);
            }
            if i > 0 && !exhausted && l.values[i] - l.values[i - 1] > gap / 4096.0 * 1.001 {
                let (a, b) = (i - 1, i);
                let size = (0..4).flat_map(|k| [a, b].map(|j| C64::new(l.branches[k].re[j], l.branches[k].im[j]).norm())).fold(0.0f64, f64::max);
                let jump = (0..4).map(|k| C64::new(l.branches[k].re[b] - l.branches[k].re[a], l.branches[k].im[b] - l.branches[k].im[a]).norm()).fold(0.0f64, f64::max);
                prop_assert!(jump <= tolerance::LOCUS_MAX_STEP_REL * size * (1.0 + 1e-12), "step {} → {}: jump {} of {}", l.values[a], l.values[b], jump, size);
            }
        }
    }
}

/// Values that break naive code: NaN, infinities, zero, negatives, huge and tiny.
fn nasty() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-1.0),
        Just(1e300),
        Just(1e-300),
        Just(f64::MIN_POSITIVE),
        Just(f64::MAX),
        (-12.0f64..12.0).prop_map(|e| 10f64.powf(e)),
    ]
}

proptest! {
    #![proptest_config(config(200))]

    #[test]
    fn no_input_panics_or_yields_a_non_finite_number(
        overrides in prop::collection::vec((0usize..14, nasty()), 1..5)
    ) {
        let mut v: ParamValues = presets::b10b().params.values();
        for (i, x) in overrides {
            v.set(ParamName::ALL[i], x);
        }
        // Most of these are refused before any analysis: then exactly the fields that break
        // their rule (worked out here) are named, each once.
        let p = match Params::new(v) {
            Ok(p) => p,
            Err(e) => {
                use stirling_lab::model::params::Constraint;
                let mut want: Vec<&str> = ParamName::ALL
                    .iter()
                    .filter(|n| {
                        let x = v.get(**n);
                        !x.is_finite() || match n.constraint() {
                            Constraint::Positive => x <= 0.0,
                            Constraint::NonNegative => x < 0.0,
                        }
                    })
                    .map(|n| n.as_str())
                    .collect();
                if v.a.is_finite() && v.a_r.is_finite() && v.a_r > 0.0 && v.a_r >= v.a {
                    want.push("a_r");
                }
                // The hot side not above the cold one (both valid temperatures): named t_h.
                let temperature = |x: f64| x.is_finite() && x > 0.0;
                if temperature(v.t_h) && temperature(v.t_k) && v.t_h <= v.t_k {
                    want.push("t_h");
                }
                want.sort();
                let mut got: Vec<&str> = e.0.iter().map(|f| f.field.as_str()).collect();
                got.sort();
                prop_assert_eq!(got, want);
                return Ok(());
            }
        };
        match redraw(&p, &default_loci(&p, 40), 100) {
            Ok(a) => {
                prop_assert!(a.summary.is_finite());
                prop_assert!(a.bode.is_finite() && a.loci.is_finite());
                // serde_json would write NaN as null: none may be hiding there.
                let json = serde_json::to_string(&a).unwrap();
                prop_assert!(!json.contains("NaN") && !json.contains("inf"));
            }
            Err(AnalysisError::IllConditioned { reason }) => prop_assert!(!reason.is_empty()),
            Err(AnalysisError::Invalid { fields }) => prop_assert!(!fields.is_empty()),
            Err(AnalysisError::Stopped) => prop_assert!(false, "nothing asked it to stop"),
        }
    }
}

#[test]
fn a_scale_of_1e300_is_refused_as_ill_conditioned() {
    let p = presets::b10b().params.with(ParamName::KD, 1e300).unwrap();
    let err = analyze(&p).unwrap_err();
    assert!(
        matches!(err, AnalysisError::IllConditioned { .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("ill-conditioned"));
}

proptest! {
    #![proptest_config(config(64))]

    /// The Bode phase, summed step by step with anchors, equals the exact factor-by-factor phase
    /// everywhere, even for resonances far sharper than the grid (dampings down to 1e-6 of b10b's).
    #[test]
    fn bode_phase_is_the_exact_continuous_phase(p in engine(), sharp in -6.0f64..0.0) {
        let mut v = p.values();
        v.b_d *= 10f64.powf(sharp);
        v.b_p *= 10f64.powf(sharp);
        v.b *= 10f64.powf(sharp);
        if v.b == 0.0 && v.b_d == 0.0 { v.b_d = 1e-9; }
        let p = Params::new(v).unwrap();
        let lin = Linear::new(&p);
        let roots = stirling_lab::analysis::frequency::LoopRoots::new(&lin).unwrap();
        let b = stirling_lab::analysis::frequency::bode(&lin, &roots, 300);
        let offset = b.phase_deg[0] - roots.phase(b.w_rad_s[0]).to_degrees();
        for (w, ph) in b.w_rad_s.iter().zip(&b.phase_deg) {
            let exact = roots.phase(*w).to_degrees() + offset;
            prop_assert!((ph - exact).abs() < 1e-4, "at w = {}: {} vs {}", w, ph, exact);
        }
        // And against L(jω) evaluated here: the magnitude in dB, the phase to whole turns, the
        // first in (−180°, 180°].
        let (num, den) = (lin.open_loop.num.coef(), lin.open_loop.den.coef());
        prop_assert_eq!((b.w_rad_s.len(), b.phase_deg.len(), b.mag_db.len()), (300, 300, 300));
        prop_assert!(b.phase_deg[0] > -180.0 && b.phase_deg[0] <= 180.0, "{}", b.phase_deg[0]);
        for ((w, ph), db) in b.w_rad_s.iter().zip(&b.phase_deg).zip(&b.mag_db) {
            let s = C64::new(0.0, *w);
            let l = common::eval_at(num, s) / common::eval_at(den, s);
            let here = 20.0 * l.norm().log10();
            prop_assert!((db - here).abs() <= 1e-6 * here.abs().max(1.0), "at w = {}: {} dB vs {}", w, db, here);
            let turns = (ph - l.arg().to_degrees()) / 360.0;
            prop_assert!((turns - turns.round()).abs() < 1e-6, "at w = {}: {}° vs arg {}°", w, ph, l.arg().to_degrees());
        }
    }
}

proptest! {
    #![proptest_config(config(64))]

    /// Every parameter scaled by its own factor from 1e-9 to 1e9: a finite analysis or a clear
    /// "numerically ill-conditioned" error, never a NaN and never a panic.
    #[test]
    fn extreme_but_valid_scales_give_finite_results_or_a_clear_error(
        exps in prop::collection::vec(-9.0f64..9.0, 14)
    ) {
        let base = presets::b10b().params.values();
        let mut v = base;
        for (name, e) in ParamName::ALL.iter().zip(exps) {
            v.set(*name, base.get(*name) * 10f64.powf(e));
        }
        v.a_r = v.a * 0.158; // keep a_r < a
        let Ok(p) = Params::new(v) else { return Ok(()) };
        match redraw(&p, &default_loci(&p, 30), 50) {
            Ok(a) => {
                prop_assert!(a.summary.is_finite() && a.bode.is_finite() && a.loci.is_finite());
            }
            Err(AnalysisError::IllConditioned { reason }) => prop_assert!(!reason.is_empty()),
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }
}

proptest! {
    #![proptest_config(config(24))]

    /// The nonlinear simulation over random engines, every kind of load, stops and dead volumes: a finite
    /// result or a named error, never a panic; where it settles, its energy balance closes.
    #[test]
    fn simulation_is_finite_or_a_named_error(
        p in engine(),
        kind in 0usize..5,
        b_load in 0.0f64..20.0,
        stiffness_decades in 2.0f64..6.0,
        zeta in 0.0f64..2.0,
        dead in prop::collection::vec(0.0f64..0.5, 3),
        coil in (0.5f64..5.0, 0.0f64..2.0, 0.0f64..0.05, 0.5f64..5.0, 1e-3f64..0.1),
        coupled in (0.05f64..2.0, 100.0f64..20_000.0, 0.0f64..20.0),
    ) {
        use stirling_lab::model::Load;
        use stirling_lab::nonlinear::{Engine, SimOptions, simulate};
        let (k, r_c, l, r_l, c) = coil;
        let load = match kind {
            0 => Load::None,
            1 => Load::Damper { b_load },
            2 | 3 => Load::Alternator {
                motor_constant_n_per_a: k,
                coil_resistance_ohm: r_c,
                inductance_h: l,
                load_resistance_ohm: r_l,
                capacitance_f: (kind == 3).then_some(c),
            },
            _ => Load::SpringMassDamper {
                mass_kg: coupled.0,
                stiffness_n_per_m: coupled.1,
                damping_n_s_per_m: coupled.2,
            },
        };
        let opts = SimOptions {
            v_c: dead[0] * p.v_k0,
            v_r: dead[1] * p.v_k0,
            v_e: dead[2] * p.v_h0,
            stop_stiffness_n_per_m: Some(p.k_p.max(1.0) * 10f64.powf(stiffness_decades)),
            stop_damping_ratio: Some(zeta),
            duration_s: Some(0.3),
            samples: Some(300),
            ..Default::default()
        };
        let c = opts.resolve(&p, &load).expect("options within range");
        match simulate(&Engine::new(&p, c)) {
            Ok(sim) => {
                let json = serde_json::to_string(&sim).unwrap();
                prop_assert!(!json.contains("NaN") && !json.contains("inf"));
                // Where it settles: a decaying motion of nanometres (a coupled mass far off its
                // resonance) has no balance to check below the integrator's absolute tolerance.
                if let (stirling_lab::nonlinear::Outcome::LimitCycle, Some(cy)) = (sim.outcome, sim.cycle) {
                    prop_assert!(cy.energy_balance_rel.abs() < stirling_lab::numeric::tolerance::ENERGY_BALANCE_REL, "{cy:?}");
                }
            }
            // What a random engine may rightly be refused for: a gas space closed by the stops
            // (named on the stop stiffness), or numbers beyond double precision.
            Err(AnalysisError::Invalid { fields }) => {
                prop_assert!(!fields.is_empty());
                for f in &fields {
                    prop_assert!(f.field.starts_with("sim."), "{f:?}");
                    prop_assert!(!f.reason.is_empty());
                }
            }
            Err(AnalysisError::IllConditioned { reason }) => prop_assert!(!reason.is_empty()),
            Err(AnalysisError::Stopped) => prop_assert!(false, "nothing asked it to stop"),
        }
    }
}

/// The Hurwitz determinant Δ3 = a1·a2·a3 − a0·a3² − a4·a1² of the characteristic quartic: zero
/// exactly where a pole pair sits on the imaginary axis (the Routh array's last pivot).
fn hurwitz(p: &Params) -> f64 {
    let [a0, a1, a2, a3, a4] = stirling_lab::model::linear::characteristic(p);
    a1 * a2 * a3 - a0 * a3 * a3 - a4 * a1 * a1
}

proptest! {
    #![proptest_config(config(200))]

    /// Issue 11: the onset was refined only until the growth rate fell below the axis tolerance
    /// (1–3e-6 K off). Here it is checked against the root of Δ3 found by bisection to the last
    /// bit, written independently of the library's pole tracking.
    #[test]
    fn the_onset_is_the_root_of_the_hurwitz_determinant_to_a_nanokelvin(p in engine()) {
        let c = stirling_lab::analysis::critical::critical_value(&p, ParamName::TH, None).unwrap();
        let Some(onset) = c.value else { return Ok(()) };
        let at = |t: f64| hurwitz(&p.with(ParamName::TH, t).unwrap());
        let (mut lo, mut hi) = (onset - 1e-4, onset + 1e-4);
        if lo <= p.t_k || at(lo).signum() == at(hi).signum() {
            return Ok(()); // no single crossing of Δ3 in the bracket (a double root, an edge)
        }
        let below = at(lo) > 0.0;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if (at(mid) > 0.0) == below { lo = mid } else { hi = mid }
        }
        let exact = 0.5 * (lo + hi);
        // Where double precision itself blurs the root: the rounding of Δ3's three terms over
        // its slope in T_h.
        let q = p.with(ParamName::TH, exact).unwrap();
        let [a0, a1, a2, a3, a4] = stirling_lab::model::linear::characteristic(&q);
        let terms = (a1 * a2 * a3).abs() + (a0 * a3 * a3).abs() + (a4 * a1 * a1).abs();
        let h = 1e-6 * exact;
        let slope = ((at(exact + h) - at(exact - h)) / (2.0 * h)).abs();
        let blur = 8.0 * f64::EPSILON * terms / slope;
        prop_assert!(
            (onset - exact).abs() <= tolerance::CRITICAL_ABS_K.max(blur),
            "onset {onset} K, Δ3 = 0 at {exact} K (double precision blurs it by {blur:e} K)"
        );
    }
}

/// `scan` and those of `got` the scan could not see: two roots closer than its step (a curve
/// grazing the level, as |L| near 1 at a resonance's flank) give no sign change between samples.
/// Each must be a sign change of `f` itself, within 1e-9 either side, with its partner in the
/// same scan step.
fn with_close_pairs(scan: Vec<f64>, got: &[f64], f: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let step = 10f64.powf(11.0 / 60_000.0);
    let unseen: Vec<f64> = got
        .iter()
        .copied()
        .filter(|w| !scan.iter().any(|s| (s - w).abs() <= 1e-6 * w))
        .filter(|w| f(w * (1.0 - 1e-9)).signum() != f(w * (1.0 + 1e-9)).signum())
        .collect();
    let mut out = scan;
    for w in &unseen {
        if unseen
            .iter()
            .any(|v| v != w && (v / w).max(w / v) <= step * step)
        {
            out.push(*w);
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

/// The roots of `f` on a log scan of w from 1e-4 to 1e7 rad/s (60,000 points), each bisected to
/// the last bit: where a sign change is.
fn scan_roots(f: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let n = 60_000;
    let w = |i: usize| 10f64.powf(-4.0 + 11.0 * i as f64 / (n - 1) as f64);
    let mut out = Vec::new();
    let mut prev = f(w(0));
    for i in 1..n {
        let here = f(w(i));
        if prev.signum() != here.signum() && prev != 0.0 {
            let (mut a, mut b, fa) = (w(i - 1), w(i), prev);
            for _ in 0..100 {
                let m = 0.5 * (a + b);
                if m <= a || m >= b {
                    break;
                }
                if f(m).signum() == fa.signum() {
                    a = m
                } else {
                    b = m
                }
            }
            out.push(0.5 * (a + b));
        }
        prev = here;
    }
    out
}

fn wrap(d: f64) -> f64 {
    let r = d - 360.0 * (d / 360.0).round();
    if r <= -180.0 { r + 360.0 } else { r }
}

/// `got` and `want` (both sorted) are the same frequencies, each to `rel`.
fn same_set(got: &[f64], want: &[f64], rel: f64) -> bool {
    got.len() == want.len()
        && got
            .iter()
            .zip(want)
            .all(|(g, w)| (g / w - 1.0).abs() <= rel)
}

proptest! {
    #![proptest_config(config(48))]

    /// The margins against the loop itself, computed here: every phase crossover (Im L = 0 with
    /// Re L < 0) and every gain crossover (|L| = 1) is found and nothing else; each crossover's
    /// margin; the gain intervals' bounds and their right-half-plane counts (a Routh array of
    /// D + K·N); the headline gain and phase margins as documented (several gain crossovers
    /// included); and the vector margin against the scan's minimum of |1 + L|.
    #[test]
    fn margins_agree_with_the_loop_scanned_here(p in engine()) {
        let s = analyze(&p).unwrap();
        let m = &s.margins;
        // Nothing is left undetermined but next to an undamped open-loop mass-spring (b_p = 0
        // with b_d or b zero), where margins are not defined.
        if let Some(note) = &m.note {
            prop_assert!(note.starts_with("an open-loop pole lies on the imaginary axis"), "{}", note);
            return Ok(());
        }
        let lin = Linear::new(&p);
        let l = |w: f64| lin.loop_at(w);
        // Phase crossovers.
        let mut pc: Vec<f64> = scan_roots(&|w| l(w).im).into_iter().filter(|&w| l(w).re < 0.0).collect();
        if lin.open_loop.num.coef()[0] / lin.open_loop.den.coef()[0] < 0.0 {
            pc.insert(0, 0.0);
        }
        let got: Vec<f64> = m.phase_crossovers.iter().map(|c| c.w_rad_s).collect();
        let (g0, w0) = (got.iter().filter(|w| **w == 0.0).count(), pc.iter().filter(|w| **w == 0.0).count());
        prop_assert_eq!(g0, w0, "a crossover at w = 0");
        let nz = |v: &[f64]| v.iter().copied().filter(|w| *w > 0.0).collect::<Vec<_>>();
        prop_assert!(same_set(&nz(&got), &nz(&pc), 1e-6), "phase crossovers {:?}, scan {:?}", got, pc);
        for c in &m.phase_crossovers {
            prop_assert!((c.gain_margin_db + 20.0 * l(c.w_rad_s).norm().log10()).abs() < 1e-9);
        }
        // Gain crossovers and their phase margins.
        let got: Vec<f64> = m.gain_crossovers.iter().map(|c| c.w_rad_s).collect();
        let gc = with_close_pairs(scan_roots(&|w| l(w).norm() - 1.0), &got, &|w| l(w).norm() - 1.0);
        prop_assert!(same_set(&got, &gc, 1e-6), "gain crossovers {:?}, scan {:?}", got, gc);
        let pms: Vec<f64> = gc.iter().map(|&w| wrap(l(w).arg().to_degrees() + 180.0)).collect();
        for (c, pm) in m.gain_crossovers.iter().zip(&pms) {
            prop_assert!((c.phase_margin_deg - pm).abs() < 1e-4, "{} vs {}", c.phase_margin_deg, pm);
        }
        // The gain intervals: bounded where a phase crossover puts a pole pair on the axis.
        let mut ks: Vec<f64> = pc.iter().map(|&w| -20.0 * l(w).norm().log10()).collect();
        ks.sort_by(f64::total_cmp);
        ks.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let iv = &m.gain_intervals;
        prop_assert_eq!(iv.len(), ks.len() + 1);
        for (i, g) in iv.iter().enumerate() {
            let lower = if i == 0 { None } else { Some(ks[i - 1]) };
            let upper = ks.get(i).copied();
            let close = |a: Option<f64>, b: Option<f64>| match (a, b) {
                (None, None) => true,
                (Some(a), Some(b)) => (a - b).abs() < 1e-6,
                _ => false,
            };
            prop_assert!(close(g.lower_db, lower) && close(g.upper_db, upper), "{:?} vs {:?}..{:?}", g, lower, upper);
            let probe_db = match (lower, upper) {
                (None, None) => 0.0,
                (None, Some(u)) => u - 20.0,
                (Some(lo), None) => lo + 20.0,
                (Some(lo), Some(u)) => 0.5 * (lo + u),
            };
            let k = 10f64.powf(probe_db / 20.0);
            if let Some(n) = common::routh(&common::closed_loop_with_gain(&lin, k)) {
                prop_assert_eq!(g.rhp_poles, n, "interval {:?} at K = {} dB", g, probe_db);
            }
        }
        // The headline gain margin: the interval holding 0 dB, widened over neighbours in the
        // same state; running, its lower end (the reduction that stalls it) or else its upper;
        // stalled, its upper end (the increase that starts it) or else its lower.
        let here = iv.iter().position(|g| g.lower_db.is_none_or(|l| l < 0.0) && g.upper_db.is_none_or(|u| u >= 0.0)).unwrap();
        prop_assert_eq!(iv[here].rhp_poles > 0, s.running);
        let (mut a, mut b) = (here, here);
        while a > 0 && (iv[a - 1].rhp_poles > 0) == s.running { a -= 1; }
        while b + 1 < iv.len() && (iv[b + 1].rhp_poles > 0) == s.running { b += 1; }
        let want = if s.running { iv[a].lower_db.or(iv[b].upper_db) } else { iv[b].upper_db.or(iv[a].lower_db) };
        prop_assert_eq!(m.gain_margin_db, want);
        prop_assert_eq!(m.running_gain_interval_db.map(|g| (g.lower_db, g.upper_db)), s.running.then_some((iv[a].lower_db, iv[b].upper_db)));
        // The headline phase margin: the wanted sign (negative running, positive stalled)
        // nearest zero, else the one nearest zero.
        let nearest = |v: &mut dyn Iterator<Item = f64>| v.min_by(|a, b| a.abs().total_cmp(&b.abs()));
        let wanted = nearest(&mut pms.iter().copied().filter(|&p| if s.running { p < 0.0 } else { p > 0.0 }))
            .or_else(|| nearest(&mut pms.iter().copied()));
        match (m.phase_margin_deg, wanted) {
            (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-4, "{} vs {}", a, b),
            (a, b) => prop_assert_eq!(a, b),
        }
        // The vector margin: |1 + L| where it says, and near the scan's minimum.
        let n = 60_000;
        let scan_min = (0..n)
            .map(|i| (C64::new(1.0, 0.0) + l(10f64.powf(-4.0 + 11.0 * i as f64 / (n - 1) as f64))).norm())
            .fold(f64::INFINITY, f64::min)
            .min((C64::new(1.0, 0.0) + l(0.0)).norm());
        // Near the scan's: a resonance sharper than the library's 400-point grid can dip between
        // its samples away from every crossover (3.8 % above the scan in 1 of 3,000 engines).
        prop_assert!(m.vector_margin <= scan_min * 1.1, "{} vs {}", m.vector_margin, scan_min);
        let dist = |w: f64| (C64::new(1.0, 0.0) + l(w)).norm();
        let w = m.vector_margin_w_rad_s;
        prop_assert!((dist(w) - m.vector_margin).abs() <= 1e-12 * scan_min.max(1.0));
    }
}

proptest! {
    #![proptest_config(config(24))]

    /// Every cell of the design map is the leading root of that cell's characteristic polynomial,
    /// found here by Durand–Kerner: its real part, its frequency, in the documented layout (y
    /// outer, x inner), and the running share counted from them.
    #[test]
    fn design_map_cells_are_the_leading_roots_found_here(p in engine()) {
        use stirling_lab::analysis::design_map::design_map;
        let (x, y) = (Sweep::shown(&p, ParamName::TH, 5), Sweep::shown(&p, ParamName::BP, 4));
        let m = design_map(&p, &x, &y);
        prop_assume!(m.is_ok(), "{:?}", m);
        let m = m.unwrap();
        prop_assert_eq!((m.x.len(), m.y.len(), m.growth_rate_per_s.len()), (5, 4, 20));
        let mut running = 0;
        for (j, &yv) in m.y.iter().enumerate() {
            for (i, &xv) in m.x.iter().enumerate() {
                let q = p.with(ParamName::BP, yv).unwrap().with(ParamName::TH, xv).unwrap();
                let roots = common::durand_kerner(&stirling_lab::model::linear::characteristic(&q));
                let scale = roots.iter().fold(0.0f64, |s, z| s.max(z.norm()));
                let lead = roots.iter().fold(f64::NEG_INFINITY, |g, z| g.max(z.re));
                let (g, f) = (m.growth_rate_per_s[j * 5 + i], m.frequency_hz[j * 5 + i]);
                prop_assert!((g - lead).abs() <= 1e-7 * scale, "cell ({i}, {j}): {g} against {lead}");
                // The frequency of a root as far right (a tie between pairs takes either).
                prop_assert!(
                    roots.iter().any(|z| z.re >= lead - 1e-7 * scale
                        && (f - z.im.abs() / std::f64::consts::TAU).abs() <= 1e-7 * scale),
                    "cell ({i}, {j}): {f} Hz, roots {roots:?}"
                );
                running += usize::from(g > 0.0);
            }
        }
        prop_assert_eq!(m.running_fraction, running as f64 / 20.0);
    }
}

proptest! {
    #![proptest_config(config(64))]

    /// The Nyquist answer against what the tests compute: N = Z − P with Z and P counted by Routh
    /// on the closed loop's and the open loop's polynomials (the criterion itself, not the
    /// library's winding), and the curve is L(jω) evaluated here — mirrored (conjugated) for
    /// ω < 0, ω ascending, out to where |L| is negligible.
    #[test]
    fn nyquist_agrees_with_routh_counts_and_the_loop_evaluated_here(p in engine()) {
        use stirling_lab::analysis::frequency::{LoopRoots, nyquist};
        let lin = Linear::new(&p);
        let roots = LoopRoots::new(&lin).unwrap();
        let n = &nyquist(&lin, &roots, &closed_loop(&lin).unwrap(), 400);
        let (num, den) = (lin.open_loop.num.coef(), lin.open_loop.den.coef());
        let closed = common::closed_loop_with_gain(&lin, 1.0);
        if let (None, Some(z), Some(p_rhp)) = (&n.note, common::routh(&closed), common::routh(den)) {
            prop_assert_eq!(n.encirclements_cw, z as i64 - p_rhp as i64);
            prop_assert_eq!(n.closed_loop_rhp_poles, z);
            prop_assert!(n.consistent);
        }
        // A note only for what makes the count undefined: an open-loop pole on the axis, or a
        // closed-loop pole on it (the curve through −1).
        if let Some(note) = &n.note {
            let closed_on_axis = closed_loop(&lin).unwrap().iter().any(|z| z.re.abs() <= 1e-6 * z.norm());
            prop_assert!(roots.pole_on_axis() || closed_on_axis, "{}", note);
        }
        let w = &n.w_rad_s;
        prop_assert!(w.len() > 400 && w.len() == n.re.len() && w.len() == n.im.len());
        prop_assert!(w.windows(2).all(|x| x[0] < x[1]), "ω ascending");
        let half = w.len() / 2;
        for (i, &wi) in w.iter().enumerate() {
            let (nv, dv) = (common::eval_at(num, C64::new(0.0, wi)), common::eval_at(den, C64::new(0.0, wi)));
            let l = nv / dv;
            // Rounding of the two polynomials' sums where their terms cancel (near a zero or a
            // resonance), on top of a relative 1e-9.
            let size = |c: &[f64]| c.iter().rev().fold(0.0, |acc, k| acc * wi.abs() + k.abs());
            let scale = l.norm() * (1e-9 + 1e-12 * size(den) / dv.norm()) + 1e-12 * size(num) / dv.norm();
            prop_assert!((n.re[i] - l.re).abs() <= scale && (n.im[i] - l.im).abs() <= scale,
                "at ω = {}: {} {} vs {}", wi, n.re[i], n.im[i], l);
            if i < half {
                prop_assert_eq!(wi, -w[w.len() - 1 - i], "mirrored");
            }
        }
        let top = *w.last().unwrap();
        let l_top = common::eval_at(num, C64::new(0.0, top)) / common::eval_at(den, C64::new(0.0, top));
        prop_assert!(l_top.norm() <= tolerance::NYQUIST_TAIL_MAG, "|L| = {} at the last ω {}", l_top.norm(), top);
        // And no further than that: beyond the band, the point before the last was not yet
        // negligible.
        if top > roots.band().1 {
            let before = w[w.len() - 2];
            let l = common::eval_at(num, C64::new(0.0, before)) / common::eval_at(den, C64::new(0.0, before));
            prop_assert!(l.norm() > tolerance::NYQUIST_TAIL_MAG, "extended past {} where |L| = {}", before, l.norm());
        }
    }
}

proptest! {
    #![proptest_config(config(200))]

    /// The Routh fast path against the Routh count written here: where it answers, the same
    /// answer; and where every pole is clear of the axis (beyond 1e-6 of its size), it answers.
    #[test]
    fn the_routh_fast_path_agrees_with_the_count_here_and_answers_clear_cases(p in engine()) {
        let fast = stirling_lab::analysis::poles::running_by_routh(&p).unwrap();
        let c = stirling_lab::model::linear::characteristic(&p);
        let here = common::routh(&c);
        if let (Some(fast), Some(here)) = (fast, here) {
            prop_assert_eq!(fast, here > 0, "{:?}", c);
        }
        let poles = closed_loop(&linear(&p).unwrap()).unwrap();
        if poles.iter().all(|z| z.re.abs() > 1e-6 * z.norm()) {
            prop_assert_eq!(fast, Some(poles.iter().any(|z| z.re > 0.0)), "{:?}", poles);
        }
    }
}

proptest! {
    #![proptest_config(config(48))]

    /// The locus's axis crossings against what the tests compute: where the right-half-plane
    /// count (Durand–Kerner roots here) changes between two samples there is a crossing between
    /// them, and only there; each is a root of the Hurwitz determinant Δ3 (a pair on the axis, at
    /// ω² = a1/a3) or of a0 (a real root through zero); `into_rhp` says which way the count goes.
    #[test]
    fn locus_crossings_are_where_the_count_here_changes(p in engine()) {
        let req = Sweep::new(ParamName::TH, p.t_k * 1.001, 1500.0, 200);
        let l = locus(&p, &req).unwrap();
        let at = |v: f64| stirling_lab::model::linear::characteristic(&p.with(ParamName::TH, v).unwrap());
        let rhp = |v: f64| common::durand_kerner(&at(v)).iter().filter(|z| z.re > 0.0).count();
        // Samples whose count differs from the next one's bracket a crossing.
        let counts: Vec<usize> = l.values.iter().map(|&v| rhp(v)).collect();
        for (i, w) in l.values.windows(2).enumerate() {
            let inside = l.crossings.iter().filter(|c| c.value >= w[0] && c.value <= w[1]).count();
            if counts[i] != counts[i + 1] {
                prop_assert!(inside >= 1, "{} → {}: count {} → {}, no crossing in {:?}", w[0], w[1], counts[i], counts[i + 1], l.crossings);
            }
        }
        for c in &l.crossings {
            let [a0, a1, a2, a3, a4] = at(c.value);
            let delta = a1 * a2 * a3 - a0 * a3 * a3 - a4 * a1 * a1;
            let terms = (a1 * a2 * a3).abs() + (a0 * a3 * a3).abs() + (a4 * a1 * a1).abs();
            let pair = delta.abs() <= 1e-6 * terms;
            let roots = common::durand_kerner(&[a0, a1, a2, a3, a4]);
            let scale = roots.iter().fold(0.0f64, |m, z| m.max(z.norm()));
            let real = roots.iter().any(|z| z.norm() <= 1e-6 * scale);
            prop_assert!(pair || real, "{:?}: Δ3 = {:e} of {:e}, a0 = {:e}", c, delta, terms, a0);
            if pair && a3 * a1 > 0.0 && !real {
                let w = (a1 / a3).sqrt();
                prop_assert!((c.w_rad_s - w).abs() <= 1e-5 * w, "{:?}: ω {} expected", c, w);
            }
            prop_assert!((c.frequency_hz - c.w_rad_s / std::f64::consts::TAU).abs() <= 1e-12 * c.w_rad_s);
            let h = 1e-6 * c.value;
            let (below, above) = (rhp(c.value - h), rhp(c.value + h));
            if below != above {
                prop_assert_eq!(c.into_rhp, above > below, "{:?}", c);
            }
        }
    }
}

/// Ascending coefficients of `scale`·∏(s − r) over real roots `reals` and conjugate pairs
/// `pairs` (each pair's upper member), expanded here.
fn from_roots(scale: f64, reals: &[f64], pairs: &[C64]) -> Vec<f64> {
    let mut c = vec![scale];
    let times = |c: &[f64], f: &[f64]| -> Vec<f64> {
        let mut out = vec![0.0; c.len() + f.len() - 1];
        for (i, a) in c.iter().enumerate() {
            for (j, b) in f.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        out
    };
    for r in reals {
        c = times(&c, &[-r, 1.0]);
    }
    for z in pairs {
        c = times(&c, &[z.norm_sqr(), -2.0 * z.re, 1.0]);
    }
    c
}

/// A root of size 10^[-1, 2] whose real part is at least 2 % of its size, either side.
fn clear_root() -> impl Strategy<Value = C64> {
    (-1.0f64..2.0, 0.02f64..1.0, any::<bool>(), 0.0f64..1.0).prop_map(|(mag, lean, right, turn)| {
        let r = 10f64.powf(mag);
        let re = if right { lean * r } else { -lean * r };
        C64::new(re, (r * r - re * re).max(0.0).sqrt() * turn)
    })
}

proptest! {
    #![proptest_config(config(400))]

    /// The Routh array of any degree (the loaded machine's polynomial, up to the alternator
    /// with its capacitor and beyond) against roots chosen here: where every root is clear of the
    /// axis it answers, and says whether one is in the right half-plane; where the count written
    /// here answers too, they agree.
    #[test]
    fn the_routh_array_of_any_degree_finds_a_right_half_plane_root_chosen_here(
        reals in proptest::collection::vec(clear_root(), 0..3),
        pairs in proptest::collection::vec(clear_root(), 1..4),
        scale in prop_oneof![0.5f64..2e3, -2e3f64..-0.5],
    ) {
        let reals: Vec<f64> = reals.iter().map(|z| z.re.signum() * z.norm()).collect();
        let c = from_roots(scale, &reals, &pairs);
        let right = reals.iter().any(|r| *r > 0.0) || pairs.iter().any(|z| z.re > 0.0);
        let got = stirling_lab::analysis::poles::routh_running(&c);
        prop_assert_eq!(got, Some(right), "{:?} {:?} {:?}", reals, pairs, c);
        if let Some(n) = common::routh(&c) {
            prop_assert_eq!(n > 0, right, "{:?}", c);
        }
    }
}
