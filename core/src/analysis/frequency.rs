//! The open loop's frequency response L(jw) (Fig. 6) and its Nyquist curve and encirclement
//! count (Fig. 7), checked against the closed-loop eigenvalues.

use serde::Serialize;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::error::AnalysisError;
use super::poles::rhp_count;
use crate::impl_finite;
use crate::model::Linear;
use crate::numeric::tolerance;
use crate::numeric::{C64, LogScale};

/// Poles and zeros of the open loop, from its factors G1 = N1/D1 and G2 = N2/D2 (each of low
/// degree, so their roots are accurate).
#[derive(Debug, Clone)]
pub struct LoopRoots {
    pub zeros: Vec<C64>,
    pub poles: Vec<C64>,
    /// Sign of the ratio of leading coefficients: the phase of L at high frequency starts from it.
    pub gain_negative: bool,
}

impl LoopRoots {
    pub fn new(lin: &Linear) -> Result<Self, AnalysisError> {
        let roots = |p: &crate::numeric::Poly| {
            p.roots()
                .ok_or_else(|| AnalysisError::ill("the roots of the open loop did not converge"))
        };
        let mut zeros = roots(&lin.g1.num)?;
        zeros.extend(roots(&lin.g2.num)?);
        let mut poles = roots(&lin.g1.den)?;
        poles.extend(roots(&lin.g2.den)?);
        let lead = lin.open_loop.num.leading() / lin.open_loop.den.leading();
        Ok(LoopRoots {
            zeros,
            poles,
            gain_negative: lead < 0.0,
        })
    }

    /// The band that holds every pole and zero, with a decade to spare either side.
    pub fn band(&self) -> (f64, f64) {
        let mags = self
            .zeros
            .iter()
            .chain(self.poles.iter())
            .map(|z| z.norm())
            .filter(|m| *m > 0.0);
        let (lo, hi) = mags.fold((f64::INFINITY, 0.0_f64), |(lo, hi), m| {
            (lo.min(m), hi.max(m))
        });
        if !lo.is_finite() || hi <= 0.0 {
            return tolerance::DEFAULT_BAND_RAD_S;
        }
        let margin = 10f64.powf(tolerance::BODE_DECADES_MARGIN);
        (lo / margin, hi * margin)
    }

    /// Phase of L(jw) in radians, continuous in w: the sum of each factor's angle, each of which is
    /// continuous, so no unwrapping heuristics are needed however sharp a resonance is.
    pub fn phase(&self, w: f64) -> f64 {
        let s = C64::new(0.0, w);
        let z: f64 = self.zeros.iter().map(|z| (s - z).arg()).sum();
        let p: f64 = self.poles.iter().map(|p| (s - p).arg()).sum();
        z - p + if self.gain_negative { PI } else { 0.0 }
    }

    /// Open-loop poles strictly in the right half-plane.
    pub fn rhp_poles(&self) -> usize {
        rhp_count(&self.poles)
    }

    /// Whether an open-loop pole lies on the imaginary axis, where the Nyquist contour would need
    /// an indentation.
    pub fn pole_on_axis(&self) -> bool {
        self.poles
            .iter()
            .any(|p| p.re.abs() <= tolerance::AXIS_REL * p.norm().max(f64::MIN_POSITIVE))
    }
}

/// A log-spaced frequency grid of `n` points across `band`.
pub fn log_grid((lo, hi): (f64, f64), n: usize) -> Vec<f64> {
    LogScale::new(lo, hi).grid(n)
}

/// Bode data of the open loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Bode {
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub w_rad_s: Vec<f64>,
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub mag_db: Vec<f64>,
    /// Degrees, continuous from w → 0, where it lies in (−180, 180].
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub phase_deg: Vec<f64>,
}
impl_finite!(Bode {
    w_rad_s,
    mag_db,
    phase_deg
});

pub fn bode(lin: &Linear, roots: &LoopRoots, points: usize) -> Bode {
    let w = log_grid(roots.band(), points);
    let mag_db = w
        .iter()
        .map(|&w| 20.0 * lin.loop_at(w).norm().log10())
        .collect();
    // One offset of whole turns for the whole curve puts its start in (−180, 180].
    let start = roots.phase(w[0]).to_degrees();
    let offset = 360.0 * ((start - 180.0) / 360.0).ceil();
    let phase_deg = continuous_phase(lin, roots, &w)
        .into_iter()
        .map(|ph| ph.to_degrees() - offset)
        .collect();
    Bode {
        w_rad_s: w,
        mag_db,
        phase_deg,
    }
}

/// The continuous phase (radians) on a grid: each step's turn arg(L(w_i)/L(w_i−1)) added up, with
/// the exact factor-by-factor phase checked every `tolerance::PHASE_ANCHOR_EVERY` samples; a
/// segment whose sum disagrees with its anchor (a resonance sharper than the grid turned by more
/// than half a turn in one step) is recomputed factor by factor. One atan2 per sample instead of
/// one per pole and zero, with no heuristic left in the result.
fn continuous_phase(lin: &Linear, roots: &LoopRoots, w: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(w.len());
    out.push(roots.phase(w[0]));
    let mut prev = lin.loop_at(w[0]);
    let mut anchor = 0;
    for i in 1..w.len() {
        let l = lin.loop_at(w[i]);
        let step = (l / prev).arg();
        out.push(out[i - 1] + if step.is_finite() { step } else { 0.0 });
        prev = l;
        if i % tolerance::PHASE_ANCHOR_EVERY == 0 || i == w.len() - 1 {
            let exact = roots.phase(w[i]);
            if (out[i] - exact).abs() > tolerance::PHASE_ANCHOR_TOL_RAD {
                for (k, wk) in w.iter().enumerate().take(i + 1).skip(anchor + 1) {
                    out[k] = roots.phase(*wk);
                }
            }
            anchor = i;
        }
    }
    out
}

/// The Nyquist curve of L(jw) for w from −∞ to ∞ and what it says.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Nyquist {
    /// Clockwise encirclements of −1 (N).
    pub encirclements_cw: i64,
    /// Open-loop poles in the right half-plane (P).
    pub open_loop_rhp_poles: usize,
    /// Z = N + P, the closed-loop right-half-plane poles the criterion predicts.
    pub predicted_rhp_poles: i64,
    /// The closed-loop right-half-plane poles the eigenvalues give (the displacer factor D_d of
    /// 1 + L counted in, as it never is in the right half-plane for valid parameters).
    pub closed_loop_rhp_poles: usize,
    /// Z = N + P agrees with the eigenvalues.
    pub consistent: bool,
    /// Why the count could not be trusted, when it could not.
    pub note: Option<String>,
    /// The curve, w ascending from the most negative frequency; re/im of L(jw).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub w_rad_s: Vec<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub re: Vec<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub im: Vec<f64>,
}
impl_finite!(Nyquist {
    encirclements_cw,
    open_loop_rhp_poles,
    predicted_rhp_poles,
    closed_loop_rhp_poles,
    consistent,
    note,
    w_rad_s,
    re,
    im
});

/// Counts the encirclements of −1 by following arg(1 + L(jw)) over w ∈ [0, ∞): every step is
/// bisected until the angle moves by less than `tolerance::NYQUIST_MAX_STEP_RAD`, so no turn is
/// missed between samples. The half from −∞ to 0 is the mirror image and winds the same.
pub fn nyquist(
    lin: &Linear,
    roots: &LoopRoots,
    closed_loop_poles: &[C64],
    points: usize,
) -> Nyquist {
    let open_loop_rhp_poles = roots.rhp_poles();
    let d_d_rhp = lin.d_d.rhp_roots().unwrap_or(0);
    let closed_loop_rhp_poles = rhp_count(closed_loop_poles) + d_d_rhp;
    let one_plus = |w: f64| C64::new(1.0, 0.0) + lin.loop_at(w);

    let (lo, hi) = roots.band();
    let mut grid = vec![0.0];
    grid.extend(log_grid((lo, hi), points));
    // Beyond the band L decays like 1/w² (two more poles than zeros): extend until it is negligible.
    let mut top = hi;
    while lin.loop_at(top).norm() > tolerance::NYQUIST_TAIL_MAG
        && top < hi * 10f64.powi(tolerance::NYQUIST_TAIL_DECADES)
    {
        top *= 10.0;
        grid.push(top);
    }

    let mut note = None;
    if roots.pole_on_axis() {
        note = Some("an open-loop pole lies on the imaginary axis (b + b_d = 0 or b = b_p = b_d = 0): the Nyquist contour would need an indentation, and the count is not defined".to_string());
    }
    let mut curve_w = Vec::with_capacity(grid.len() * 2);
    let mut winding = 0.0;
    let mut lost = false;
    let mut budget = tolerance::NYQUIST_MAX_BISECTIONS;
    for pair in grid.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        match angle_walk(&one_plus, a, b, &mut budget) {
            Some(step) => winding += step,
            None => lost = true,
        }
        curve_w.push(a);
    }
    curve_w.push(*grid.last().expect("grid is never empty"));
    // From the last sample to w = ∞, where 1 + L = 1.
    winding += (C64::new(1.0, 0.0) / one_plus(top)).arg();
    if lost && note.is_none() {
        note = Some("the curve passes through −1 (a closed-loop pole on the imaginary axis): the engine is exactly marginal and the count is not defined".to_string());
    }
    let turns_ccw = winding / PI; // both halves together: 2·winding / 2π
    let n_cw = (-turns_ccw).round();
    if (turns_ccw + n_cw).abs() > tolerance::WINDING_INTEGER_TOL && note.is_none() {
        note = Some(format!(
            "the winding number {:.4} is not an integer: the curve passes too close to −1",
            -turns_ccw
        ));
    }
    let encirclements_cw = if n_cw.is_finite() { n_cw as i64 } else { 0 };
    let predicted = encirclements_cw + open_loop_rhp_poles as i64;
    let consistent = note.is_none() && predicted == closed_loop_rhp_poles as i64;
    if note.is_none() && !consistent {
        note = Some(format!(
            "Z = N + P = {predicted} but the eigenvalues give {closed_loop_rhp_poles} right-half-plane poles"
        ));
    }

    let mut w_rad_s = Vec::with_capacity(2 * curve_w.len());
    let (mut re, mut im) = (Vec::new(), Vec::new());
    // Mirror image first (w < 0, L(−jw) = conj L(jw)), then w ≥ 0; a point at an open-loop pole on
    // the axis is left out rather than drawn at infinity.
    let mirrored = curve_w.iter().rev().map(|&w| (-w, lin.loop_at(w).conj()));
    let direct = curve_w.iter().skip(1).map(|&w| (w, lin.loop_at(w)));
    for (w, l) in mirrored.chain(direct) {
        if l.re.is_finite() && l.im.is_finite() {
            w_rad_s.push(w);
            re.push(l.re);
            im.push(l.im);
        }
    }
    Nyquist {
        encirclements_cw,
        open_loop_rhp_poles,
        predicted_rhp_poles: predicted,
        closed_loop_rhp_poles,
        consistent,
        note,
        w_rad_s,
        re,
        im,
    }
}

/// The change of arg f(w) from a to b, bisecting while a step turns by more than the tolerance.
/// Returns `None` when the bisection would go past its depth or evaluation budget: the curve
/// passes through (or too near) the origin of f there.
fn angle_walk(f: &dyn Fn(f64) -> C64, a: f64, b: f64, budget: &mut usize) -> Option<f64> {
    let mut total = 0.0;
    let mut stack = vec![(a, f(a), b, f(b), 0u32)];
    while let Some((a, fa, b, fb, depth)) = stack.pop() {
        let step = (fb / fa).arg();
        let degenerate = !step.is_finite() || fa.norm() == 0.0 || fb.norm() == 0.0;
        if !degenerate && step.abs() <= tolerance::NYQUIST_MAX_STEP_RAD {
            total += step;
            continue;
        }
        if depth >= tolerance::NYQUIST_MAX_DEPTH || *budget == 0 {
            return None;
        }
        *budget -= 1;
        let m = 0.5 * (a + b);
        let fm = f(m);
        stack.push((m, fm, b, fb, depth + 1));
        stack.push((a, fa, m, fm, depth + 1));
    }
    Some(total)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn roots(zeros: &[C64], poles: &[C64]) -> LoopRoots {
        LoopRoots {
            zeros: zeros.to_vec(),
            poles: poles.to_vec(),
            gain_negative: false,
        }
    }

    #[test]
    fn the_band_spans_every_nonzero_pole_and_zero_with_a_decade_either_side() {
        let r = roots(
            &[C64::new(0.0, 0.0), C64::new(0.0, 2.0), C64::new(-3.0, 0.0)],
            &[C64::new(-0.6, 0.8), C64::new(-100.0, 0.0)],
        );
        // |−0.6 + 0.8j| = 1 is the smallest nonzero magnitude (the zero at the origin is left
        // out), 100 the largest.
        let (lo, hi) = r.band();
        assert!(
            (lo - 0.1).abs() < 1e-15 && (hi - 1000.0).abs() < 1e-12,
            "{lo} {hi}"
        );
    }

    #[test]
    fn without_a_nonzero_root_the_band_is_the_default() {
        let origin = [C64::new(0.0, 0.0)];
        for r in [roots(&[], &[]), roots(&origin, &origin)] {
            assert_eq!(r.band(), tolerance::DEFAULT_BAND_RAD_S);
        }
    }

    #[test]
    fn an_open_loop_pole_on_the_axis_is_named_and_the_count_left_undefined() {
        use crate::model::{ParamName, presets};
        let b10b = presets::b10b().params;
        assert!(!LoopRoots::new(&Linear::new(&b10b)).unwrap().pole_on_axis());
        // b = b_d = 0: the displacer's D_d = m_d s² + k_d has its poles at ±j√(k_d/m_d).
        let p = b10b.with(ParamName::B, 0.0).unwrap();
        let p = p.with(ParamName::BD, 0.0).unwrap();
        // Not consistent even where N + P happens to equal the eigenvalues' count (the lossless
        // engine at 290 K: 0 and 0; k_d = 100: 2 and 2).
        for p in [
            p,
            p.with(ParamName::KD, 100.0).unwrap(),
            presets::b10b_lossless().with(ParamName::TH, 290.0).unwrap(),
        ] {
            let lin = Linear::new(&p);
            let roots = LoopRoots::new(&lin).unwrap();
            assert!(roots.pole_on_axis());
            let n = nyquist(&lin, &roots, &lin.poles().unwrap(), 200);
            assert!(!n.consistent);
            assert!(n.note.unwrap().contains("indentation"));
        }
        // On the axis is within `AXIS_REL` of the pole's size (|p| ≈ 90.8 rad/s, re = −b_d/2m_d):
        // 4.5e-9 is inside it, 6.7e-7 is not.
        for (b_d, on_axis) in [(6.75e-10, true), (1e-7, false)] {
            let lin = Linear::new(&p.with(ParamName::BD, b_d).unwrap());
            let roots = LoopRoots::new(&lin).unwrap();
            assert_eq!(roots.pole_on_axis(), on_axis, "b_d = {b_d}");
        }
    }

    #[test]
    fn a_step_across_two_sharp_resonances_is_recomputed_from_its_anchor() {
        // Dampings a millionth of b10b's and a coarse grid: one step can turn the phase by more
        // than half a turn, which a step's own arg cannot see; the anchors must repair it.
        use crate::model::presets;
        let mut v = presets::b10b().params.values();
        v.b *= 1e-6;
        v.b_d *= 1e-6;
        v.b_p *= 1e-6;
        let lin = Linear::new(&crate::model::Params::new(v).unwrap());
        let roots = LoopRoots::new(&lin).unwrap();
        for points in [6, 9, 12, 16, 17, 20, 33, 40] {
            let b = bode(&lin, &roots, points);
            let offset = b.phase_deg[0] - roots.phase(b.w_rad_s[0]).to_degrees();
            assert_eq!(offset, (offset / 360.0).round() * 360.0, "whole turns");
            for (w, ph) in b.w_rad_s.iter().zip(&b.phase_deg) {
                let exact = roots.phase(*w).to_degrees() + offset;
                assert!(
                    (ph - exact).abs() < 1e-6,
                    "{points} points, at {w}: {ph} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn the_angle_walk_adds_small_steps_and_gives_up_at_its_depth_or_budget() {
        // e^{jw} from 0 to 10 turns by exactly 10 rad, in steps of at most 0.25 rad: 64 pieces.
        let turn = |w: f64| C64::from_polar(1.0, w);
        let mut b = tolerance::NYQUIST_MAX_BISECTIONS;
        let total = angle_walk(&turn, 0.0, 10.0, &mut b).unwrap();
        assert!((total - 10.0).abs() < 1e-12, "{total}");
        assert_eq!(
            tolerance::NYQUIST_MAX_BISECTIONS - b,
            63,
            "bisections spent"
        );
        // The same walk with 3 bisections to spend: lost.
        assert_eq!(angle_walk(&turn, 0.0, 10.0, &mut 3), None);
        // (w − 1) + 1e-14 j passes 1e-14 from the origin: resolving its half turn takes some 50
        // halvings of [0, 2], past the depth of 40, though the budget would last.
        let near = |w: f64| C64::new(w - 1.0, 1e-14);
        let mut b = tolerance::NYQUIST_MAX_BISECTIONS;
        assert_eq!(angle_walk(&near, 0.0, 2.0, &mut b), None);
        // The same with the near zero at either end: the depth counts on both sides.
        for (a, b) in [(0.0, 1.0), (1.0, 0.0)] {
            let mut budget = tolerance::NYQUIST_MAX_BISECTIONS;
            assert_eq!(angle_walk(&near, a, b, &mut budget), None, "{a} to {b}");
        }
        // 1e-9 from it: 35 halvings, within the depth; the half turn clockwise.
        let near = |w: f64| C64::new(w - 1.0, 1e-9);
        let mut b = tolerance::NYQUIST_MAX_BISECTIONS;
        let total = angle_walk(&near, 0.0, 2.0, &mut b).unwrap();
        assert!((total + PI).abs() < 1e-8, "{total}");
        // A walk ending on a zero of f is lost, though arg(0 / f(a)) = 0 looks like no turn.
        let through = |w: f64| C64::new(w - 1.0, 0.0);
        let mut b = tolerance::NYQUIST_MAX_BISECTIONS;
        assert_eq!(angle_walk(&through, 2.0, 1.0, &mut b), None);
    }

    #[test]
    fn at_the_onset_the_curve_passes_through_minus_one_and_the_count_is_not_given() {
        use crate::model::{ParamName, presets};
        let b10b = presets::b10b().params;
        let onset = crate::analysis::critical::critical_value(&b10b, ParamName::TH, None)
            .unwrap()
            .value
            .unwrap();
        let lin = Linear::new(&b10b.with(ParamName::TH, onset).unwrap());
        let roots = LoopRoots::new(&lin).unwrap();
        let n = nyquist(&lin, &roots, &lin.poles().unwrap(), 400);
        assert!(!n.consistent);
        let note = n.note.unwrap();
        assert!(note.contains("−1"), "{note}");
    }
}
