//! The range each parameter is shown over when none is given — a slider's track, a root locus's
//! sweep, a design map's axis — and the wider range a critical value is searched in. One rule per
//! parameter, here only: the page, the API's defaults and the searches all read it.

use serde::{Deserialize, Serialize};
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::params::{ParamName, Params};
use crate::numeric::tolerance;

/// How the points of a sweep are spaced between its ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    #[default]
    Linear,
    Log,
}

/// A parameter's default range, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Range {
    pub from: f64,
    pub to: f64,
    pub spacing: Spacing,
    /// A slider's step over this range (a power of ten, about a thousandth of the span); values
    /// picked on a plot are rounded to it.
    pub step: f64,
}

/// The hottest T_h shown by default, K (the paper's figures stay below it).
pub const T_H_SHOWN_MAX_K: f64 = 1500.0;
/// The rod–piston damping b shown by default, N·s/m (the engine stalls near 280).
pub const B_SHOWN_MAX: f64 = 300.0;
/// The piston–wall damping b_p shown by default, N·s/m (the critical value is 6.70).
pub const B_P_SHOWN_MAX: f64 = 20.0;

/// The range `name` is shown over for the engine `p`: T_h from a kelvin above T_k to 1500 K, b to
/// 300 and b_p to 20 N·s/m (the onset and both critical frictions of the B-10B inside), T_k from a
/// third of it to three times it but below T_h, the other
/// dampings and stiffnesses from zero to three times their value, everything else from a third to
/// three times its value on a log scale (the rod area kept below the displacer's).
pub fn shown(p: &Params, name: ParamName) -> Range {
    let v = p.get(name);
    let (from, to, spacing) = match name {
        ParamName::TH => (
            (p.t_k + 1.0).ceil(),
            T_H_SHOWN_MAX_K.max((2.0 * p.t_k).ceil()),
            Spacing::Linear,
        ),
        ParamName::B => (0.0, B_SHOWN_MAX, Spacing::Linear),
        ParamName::BP => (0.0, B_P_SHOWN_MAX, Spacing::Linear),
        ParamName::TK => (v / 3.0, (3.0 * v).min(coldest_hot_side(p)), Spacing::Log),
        ParamName::AR => (
            p.a_r / 3.0,
            p.a_r.max(p.a * 0.9).min(3.0 * p.a_r),
            Spacing::Log,
        ),
        _ if name.may_be_zero() => (0.0, (3.0 * v).max(1.0), Spacing::Linear),
        _ => (v / 3.0, 3.0 * v, Spacing::Log),
    };
    Range {
        from,
        to,
        spacing,
        step: step(to - from),
    }
}

/// The lowest T_h the model takes for `p`'s T_k: just above it (`tolerance::SIDES_MARGIN_REL`).
pub fn hottest_cold_side(p: &Params) -> f64 {
    p.t_k * (1.0 + tolerance::SIDES_MARGIN_REL)
}

/// The highest T_k the model takes for `p`'s T_h: just below it.
pub fn coldest_hot_side(p: &Params) -> f64 {
    p.t_h * (1.0 - tolerance::SIDES_MARGIN_REL)
}

/// A power of ten near a thousandth of `span`.
fn step(span: f64) -> f64 {
    10f64.powi((span / 1000.0).log10().floor() as i32)
}

/// Where a critical value of `name` is searched: T_h from just above T_k up to twenty times T_k
/// (or ten times T_h), T_k from a thousandth of it to just below T_h, dampings and stiffnesses
/// from zero, other parameters three decades either side of their value. Wider than `shown`, so a
/// critical value off the slider's track is still found.
pub fn searched(p: &Params, name: ParamName) -> (f64, f64) {
    let v = p.get(name);
    match name {
        ParamName::TH => (hottest_cold_side(p), (20.0 * p.t_k).max(10.0 * p.t_h)),
        ParamName::TK => (v * 1e-3, coldest_hot_side(p)),
        _ if name.may_be_zero() => (0.0, (v * 1e4).max(1e4)),
        _ => (v * 1e-3, v * 1e3),
    }
}

/// Every parameter's shown range for `p`.
pub fn all_shown(p: &Params) -> std::collections::BTreeMap<ParamName, Range> {
    ParamName::ALL.iter().map(|&n| (n, shown(p, n))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;

    #[test]
    fn the_b10b_tracks_hold_the_onset_and_both_critical_frictions() {
        let p = presets::b10b().params;
        let t = shown(&p, ParamName::TH);
        assert_eq!((t.from, t.to, t.step), (290.0, 1500.0, 1.0));
        assert!(t.from < 360.0 && 360.0 < t.to);
        let b = shown(&p, ParamName::B);
        assert_eq!((b.from, b.to, b.step), (0.0, 300.0, 0.1));
        let bp = shown(&p, ParamName::BP);
        assert_eq!((bp.from, bp.to, bp.step), (0.0, 20.0, 0.01));
        assert!(bp.to > 6.70);
    }

    #[test]
    fn every_shown_range_is_a_valid_engine_at_both_ends() {
        let p = presets::b10b().params;
        for name in ParamName::ALL {
            let r = shown(&p, name);
            assert!(r.from < r.to, "{name}");
            for v in [r.from, r.to] {
                assert!(p.with(name, v).is_ok(), "{name} = {v}");
            }
            let (lo, hi) = searched(&p, name);
            assert!(lo <= r.from && hi >= r.to, "{name}: searched {lo}..{hi}");
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
    }

    #[test]
    fn each_rule_gives_the_documented_range_and_step() {
        let p = presets::b10b().params;
        let range = |p: &Params, name| {
            let r = shown(p, name);
            (r.from, r.to, r.spacing, r.step)
        };
        // The rod area: a third of it to three times it, below 0.9 of the displacer's.
        let (from, to, spacing, step) = range(&p, ParamName::AR);
        assert!(
            close(from, 1.58e-4 / 3.0) && close(to, 4.74e-4),
            "{from} {to}"
        );
        assert_eq!((spacing, step), (Spacing::Log, 1e-7));
        let wide_rod = p.with(ParamName::AR, 5e-4).unwrap();
        assert!(close(range(&wide_rod, ParamName::AR).1, 9e-4));
        // A stiffness: zero to three times it (at least to 1), linear.
        let (from, to, spacing, step) = range(&p, ParamName::KD);
        assert!(
            from == 0.0 && close(to, 3.0 * 618.723) && step == 1.0,
            "{to} {step}"
        );
        assert_eq!(spacing, Spacing::Linear);
        let soft = p.with(ParamName::KD, 0.2).unwrap();
        assert_eq!(range(&soft, ParamName::KD).1, 1.0);
        // A mass: a third to three times, log.
        let (from, to, spacing, step) = range(&p, ParamName::MD);
        assert!(
            close(from, 0.025) && close(to, 0.225) && step == 1e-4,
            "{from} {to} {step}"
        );
        assert_eq!(spacing, Spacing::Log);
        // T_k: a third to three times, log, but below T_h.
        let hot = p.with(ParamName::TH, 1000.0).unwrap();
        let (from, to, spacing, _) = range(&hot, ParamName::TK);
        assert!(close(from, 96.05) && close(to, 864.45), "{from} {to}");
        assert_eq!(spacing, Spacing::Log);
        let cool = p.with(ParamName::TH, 400.0).unwrap();
        let to = range(&cool, ParamName::TK).1;
        assert!(close(to, 400.0 * (1.0 - 1e-9)) && to < 400.0, "{to}");
        // T_h with a hot cold side: up to twice T_k.
        let hot = p
            .with(ParamName::TH, 1200.0)
            .unwrap()
            .with(ParamName::TK, 800.0)
            .unwrap();
        assert_eq!(
            range(&hot, ParamName::TH).0..range(&hot, ParamName::TH).1,
            801.0..1600.0
        );
        assert_eq!(
            range(&hot, ParamName::TH).3,
            0.1,
            "the step of a 799 K span"
        );
    }

    #[test]
    fn each_search_rule_gives_the_documented_range() {
        let p = presets::b10b().params;
        let (lo, hi) = searched(&p, ParamName::TH);
        assert!(
            close(lo, 288.15 * (1.0 + 1e-9)) && hi == 6000.0,
            "{lo} {hi}"
        );
        let cool = p.with(ParamName::TH, 300.0).unwrap();
        assert!(close(searched(&cool, ParamName::TH).1, 20.0 * 288.15));
        // T_k: a thousandth of it up to just below T_h, never onto it.
        let (lo, hi) = searched(&p, ParamName::TK);
        assert!(
            close(lo, 0.28815) && close(hi, 600.0 * (1.0 - 1e-9)),
            "{lo} {hi}"
        );
        assert!(hi < p.t_h && p.with(ParamName::TK, hi).is_ok());
        let (lo, hi) = searched(&p, ParamName::KD);
        assert!(lo == 0.0 && close(hi, 6_187_230.0), "{hi}");
        let soft = p.with(ParamName::KD, 0.2).unwrap();
        assert_eq!(searched(&soft, ParamName::KD), (0.0, 1e4));
        let (lo, hi) = searched(&p, ParamName::MD);
        assert!(close(lo, 7.5e-5) && close(hi, 75.0), "{lo} {hi}");
    }
}
