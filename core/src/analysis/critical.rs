//! Critical values: where a parameter turns the engine between running and stalled (onset T_h,
//! critical b_p, critical b, or any parameter). The spectral abscissa (largest real part of the
//! poles) is continuous in every parameter and positive exactly while the engine runs, so a sign
//! change on a sampled range brackets the critical value and Brent's method refines it.

use serde::Serialize;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::error::AnalysisError;
use super::poles::{
    Tracker, hurwitz, hurwitz_penultimate, leading_pole, running_by_routh, running_by_routh_loaded,
};
use crate::impl_finite;
use crate::model::linear::loaded_characteristic;
use crate::model::{Load, ParamName, Params, ranges};
use crate::numeric::{C64, LogScale, roots, tolerance};

/// The outcome of a search for one parameter's critical value.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct CriticalValue {
    pub param: ParamName,
    /// The critical value, or `None` when the running state does not change in the range.
    pub value: Option<f64>,
    /// True when the engine runs above the critical value, false when it runs below it.
    pub runs_above: Option<bool>,
    /// Why there is no value.
    pub reason: Option<String>,
    /// The range searched, [from, to].
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<f64>))]
    pub range: (f64, f64),
}
impl_finite!(CriticalValue { value, range });

impl Default for CriticalValue {
    fn default() -> Self {
        CriticalValue {
            param: ParamName::TH,
            value: None,
            runs_above: None,
            reason: None,
            range: (0.0, 0.0),
        }
    }
}

/// The paper's three critical values.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Critical {
    pub t_h: Option<f64>,
    pub b: Option<f64>,
    pub b_p: Option<f64>,
    pub details: Vec<CriticalValue>,
}
impl_finite!(Critical {
    t_h,
    b,
    b_p,
    details
});

/// The grid of the search: log-spaced (with 0 first when the range starts there), with the
/// current value included so the nearest change is bracketed next to it.
fn grid(lo: f64, hi: f64, current: f64) -> Vec<f64> {
    let n = tolerance::CRITICAL_GRID;
    let mut g = Vec::with_capacity(n + 2);
    let start = if lo > 0.0 {
        lo
    } else {
        g.push(0.0);
        (hi * tolerance::CRITICAL_GRID_FLOOR_REL).max(f64::MIN_POSITIVE)
    };
    g.extend(LogScale::new(start, hi).grid(n));
    if current > lo && current < hi {
        g.push(current);
    }
    g.sort_by(f64::total_cmp);
    g.dedup();
    g
}

/// The critical value of `name` nearest to its current value, within `range` (default:
/// `model::ranges::searched`).
pub fn critical_value(
    p: &Params,
    name: ParamName,
    range: Option<(f64, f64)>,
) -> Result<CriticalValue, AnalysisError> {
    let (lo, hi) = range.unwrap_or_else(|| ranges::searched(p, name));
    let current = p.get(name);
    let mut tracker = Tracker::new(p, name);
    // The spectral abscissa: the largest real part of the poles.
    let mut abscissa = |v: f64| -> Result<C64, AnalysisError> {
        let z = tracker.poles(v)?;
        Ok(z.iter().fold(z[0], |m, z| if z.re > m.re { *z } else { m }))
    };
    // Only values that make a valid engine (a above a_r, a_r below a) are searched.
    let mut g = grid(lo, hi, current);
    g.retain(|&v| p.with(name, v).is_ok());
    if g.len() < 2 {
        return Err(no_valid(name.as_str(), (lo, hi)));
    }
    // Running or stalled at each grid point: the Routh array where it is clear, the poles where not.
    let mut s = Vec::with_capacity(g.len());
    for &v in &g {
        s.push(match running_by_routh(&p.with(name, v)?)? {
            Some(true) => 1.0,
            Some(false) => -1.0,
            None => snapped(abscissa(v)?),
        });
    }
    let Some(i) = nearest_change(&g, &s, current) else {
        return Ok(no_change(name, s[0] > 0.0, (lo, hi), ""));
    };
    let (a, b) = (g[i], g[i + 1]);
    let value = refine(&mut abscissa, (a, b), (s[i], s[i + 1]));
    let value = polish(p, name, value, (a, b)).unwrap_or(value);
    Ok(CriticalValue {
        param: name,
        value: Some(value),
        runs_above: Some(s[i + 1] > 0.0),
        reason: None,
        range: (lo, hi),
    })
}

/// The critical value `v` found on the poles, polished on the exact condition for a pole pair on
/// the imaginary axis (the Hurwitz determinant Δ3 of the characteristic quartic, zero there): the
/// growth rate near zero is known to rounding times the poles' size, Δ3 to rounding of its five
/// coefficients, so the crossing is located to `tolerance::CRITICAL_ABS_K` in T_h and
/// `tolerance::ROOT_REL` elsewhere. `None` where Δ3 does not change sign next to `v` (a real
/// pole crossing through zero, a double root): `v` stands.
fn polish(p: &Params, name: ParamName, v: f64, (a, b): (f64, f64)) -> Option<f64> {
    let delta = |x: f64| p.with(name, x).ok().map(|q| hurwitz(&q));
    let mut half = (v.abs() * tolerance::ROOT_REL).max(f64::MIN_POSITIVE);
    while half < (b - a) {
        let (lo, hi) = ((v - half).max(a), (v + half).min(b));
        let (f_lo, f_hi) = (delta(lo)?, delta(hi)?);
        if f_lo == 0.0 && f_hi == 0.0 {
            return None; // Δ3 ≡ 0 (no damping anywhere): it says nothing here
        }
        if f_lo == 0.0 {
            return Some(lo);
        }
        if f_lo.signum() != f_hi.signum() {
            // Brent to the bracket's own scale: as far as double precision goes.
            return roots::brent(|x| delta(x).unwrap_or(f64::NAN), lo, hi, hi - lo);
        }
        half *= 10.0;
    }
    None
}

/// The leading pole's real part for the running/stalled test, snapped to exactly 0 when the pole
/// is on the axis to within rounding (a lossless engine), so that marginal points neither run nor
/// stall.
fn snapped(lead: C64) -> f64 {
    if lead.re.abs() <= tolerance::AXIS_REL * lead.norm() {
        0.0
    } else {
        lead.re
    }
}

/// The bracket of grid `g` where the sign `s` (running > 0) changes nearest `current` (in
/// decades, or linearly for a bracket at zero): the index of its lower end.
fn nearest_change(g: &[f64], s: &[f64], current: f64) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for i in 0..g.len() - 1 {
        if (s[i] > 0.0) != (s[i + 1] > 0.0) {
            let mid = 0.5 * (g[i] + g[i + 1]);
            let d = if current > 0.0 && mid > 0.0 {
                (mid / current).ln().abs()
            } else {
                (mid - current).abs()
            };
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((i, d));
            }
        }
    }
    best.map(|(i, _)| i)
}

/// The refusal of a search range in which no value makes a valid machine.
fn no_valid(what: &str, (lo, hi): (f64, f64)) -> AnalysisError {
    AnalysisError::field(
        "range",
        lo,
        format!(
            "no valid value of {what} between {} and {}",
            plain(lo),
            plain(hi)
        ),
    )
}

/// The answer where the running state does not change over the range searched.
fn no_change(name: ParamName, runs: bool, (lo, hi): (f64, f64), with: &str) -> CriticalValue {
    let state = if runs { "runs" } else { "is stalled" };
    CriticalValue {
        param: name,
        reason: Some(format!(
            "the engine {state}{with} for every {name} from {} to {} {}",
            plain(lo),
            plain(hi),
            name.unit()
        )),
        range: (lo, hi),
        ..Default::default()
    }
}

/// The change of the running state inside the bracket (a, b), whose ends have the signs
/// `(sa, sb)` (one of them running): refined on the abscissa itself, not snapped — a snapped zero
/// would stop Brent's method as soon as the growth rate is below the axis tolerance, short of the
/// root. Where an end is marginal (a lossless engine's poles on the axis), the abscissa there is
/// zero to rounding and Brent would take that end for the root: bisection on running/stalled
/// instead.
fn refine(
    abscissa: &mut dyn FnMut(f64) -> Result<C64, AnalysisError>,
    (a, b): (f64, f64),
    (sa, sb): (f64, f64),
) -> f64 {
    let running_at_a = sa > 0.0;
    let bisect = |abscissa: &mut dyn FnMut(f64) -> Result<C64, AnalysisError>| {
        roots::bisect(
            |v| abscissa(v).is_ok_and(|z| (snapped(z) > 0.0) == running_at_a),
            a,
            b,
        )
    };
    if sa == 0.0 || sb == 0.0 {
        return bisect(abscissa);
    }
    match roots::brent(|v| abscissa(v).map_or(f64::NAN, |z| z.re), a, b, b) {
        Some(v) => v,
        None => bisect(abscissa),
    }
}

/// Where the loaded machine's running state changes along one quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crossing {
    /// At `value`; the machine runs above it when `runs_above`.
    At { value: f64, runs_above: bool },
    /// Nowhere in the range: the machine runs throughout, or is stalled throughout.
    Never { runs: bool },
}

/// Where the leading pole of the loaded machine (the load's states included) crosses the
/// imaginary axis as one quantity — a parameter, or a field of the load — goes over `(lo, hi)`,
/// nearest its current value. `at(v)` is the machine with the quantity at `v`, or `None` where
/// that value is not valid. The grid's running states from the loaded polynomial's Routh array
/// (the poles where it cannot tell); the crossing is located to `tolerance::ROOT_REL` on the
/// loaded polynomial's Hurwitz determinant Δ_{n−1} (`on_hurwitz`), or on the leading pole's real
/// part where that determinant cannot tell.
pub fn crossing_loaded(
    what: &str,
    current: f64,
    (lo, hi): (f64, f64),
    at: impl Fn(f64) -> Option<(Params, Load)>,
) -> Result<Crossing, AnalysisError> {
    let mut g = grid(lo, hi, current);
    g.retain(|&v| at(v).is_some());
    if g.len() < 2 {
        return Err(no_valid(what, (lo, hi)));
    }
    let mut abscissa = |v: f64| -> Result<C64, AnalysisError> {
        let (p, load) =
            at(v).ok_or_else(|| AnalysisError::ill("a value outside the model's domain"))?;
        leading_pole(&p, &load)
    };
    // Running or stalled at each grid point: the Routh array where it is clear, the poles where not.
    let mut s = Vec::with_capacity(g.len());
    for &v in &g {
        let (p, load) =
            at(v).ok_or_else(|| AnalysisError::ill("a value outside the model's domain"))?;
        s.push(match running_by_routh_loaded(&p, &load)? {
            Some(true) => 1.0,
            Some(false) => -1.0,
            None => snapped(abscissa(v)?),
        });
    }
    let Some(i) = nearest_change(&g, &s, current) else {
        return Ok(Crossing::Never { runs: s[0] > 0.0 });
    };
    let (bracket, signs) = ((g[i], g[i + 1]), (s[i], s[i + 1]));
    let delta = |v: f64| {
        at(v).map_or(f64::NAN, |(p, load)| {
            hurwitz_penultimate(loaded_characteristic(&p, &load).coef())
        })
    };
    let value = on_hurwitz(delta, &mut abscissa, bracket, signs)
        .unwrap_or_else(|| refine(&mut abscissa, bracket, signs));
    Ok(Crossing::At {
        value,
        runs_above: s[i + 1] > 0.0,
    })
}

/// The crossing inside the bracket (a, b) located on the loaded polynomial's Hurwitz determinant
/// Δ_{n−1} there, `delta(v)` (zero where a pole pair is on the axis; a small determinant against
/// the eigenvalues of the state matrix at each step) by Brent's method, and taken when the leading pole there is on
/// the axis (`tolerance::CROSSING_CHECK_REL`). `None` where an end is marginal, where Δ_{n−1}
/// does not change sign (a real pole crossing through zero) or where its root is not the
/// crossing (two real poles ±r): the caller refines on the poles then.
fn on_hurwitz(
    delta: impl FnMut(f64) -> f64,
    abscissa: &mut dyn FnMut(f64) -> Result<C64, AnalysisError>,
    (a, b): (f64, f64),
    (sa, sb): (f64, f64),
) -> Option<f64> {
    if sa == 0.0 || sb == 0.0 {
        return None;
    }
    let v = roots::brent(delta, a, b, b)?;
    let z = abscissa(v).ok()?;
    (z.re.abs() <= tolerance::CROSSING_CHECK_REL * z.norm()).then_some(v)
}

/// The critical value of parameter `name` for the engine with its load, searched as
/// `critical_value` searches it (its default range); the bare engine's without a load.
pub fn critical_value_loaded(
    p: &Params,
    load: &Load,
    name: ParamName,
) -> Result<CriticalValue, AnalysisError> {
    critical_within(p, load, name, ranges::searched(p, name))
}

/// The critical value of `name` nearest its value within `range`, for the engine with its load.
fn critical_within(
    p: &Params,
    load: &Load,
    name: ParamName,
    range: (f64, f64),
) -> Result<CriticalValue, AnalysisError> {
    if load.is_none() {
        return critical_value(p, name, Some(range));
    }
    let found = crossing_loaded(name.as_str(), p.get(name), range, |v| {
        Some((p.with(name, v).ok()?, *load))
    })?;
    Ok(match found {
        Crossing::At { value, runs_above } => CriticalValue {
            param: name,
            value: Some(value),
            runs_above: Some(runs_above),
            reason: None,
            range,
        },
        Crossing::Never { runs } => no_change(name, runs, range, " with its load"),
    })
}

/// For every parameter, the value nearest its own at which the engine `p` with `load`, at its T_h,
/// changes state — a stalled engine starts, a running one stalls — searched over the parameter's
/// shown range (`ranges::shown`: a slider's track, the range a user changes it in), the others
/// held. T_h's is the onset on its track. Where the state does not change in that range the
/// value is `None` with the reason ("never in its range"). The engineer's question "which change
/// starts it, and by how much", answered one parameter at a time.
pub fn flips(p: &Params, load: &Load) -> Result<Vec<CriticalValue>, AnalysisError> {
    ParamName::ALL
        .into_iter()
        .map(|name| {
            let r = ranges::shown(p, name);
            critical_within(p, load, name, (r.from, r.to))
        })
        .collect()
}

/// Onset T_h, critical b and critical b_p of the engine with its load.
pub fn critical_values_loaded(p: &Params, load: &Load) -> Result<Critical, AnalysisError> {
    if load.is_none() {
        return paper_critical_values(p);
    }
    let [t_h, b, b_p] =
        [ParamName::TH, ParamName::B, ParamName::BP].map(|n| critical_value_loaded(p, load, n));
    let (t_h, b, b_p) = (t_h?, b?, b_p?);
    Ok(Critical {
        t_h: t_h.value,
        b: b.value,
        b_p: b_p.value,
        details: vec![t_h, b, b_p],
    })
}

/// Onset T_h, critical b and critical b_p.
pub fn paper_critical_values(p: &Params) -> Result<Critical, AnalysisError> {
    let t_h = critical_value(p, ParamName::TH, None)?;
    let b = critical_value(p, ParamName::B, None)?;
    let b_p = critical_value(p, ParamName::BP, None)?;
    Ok(Critical {
        t_h: t_h.value,
        b: b.value,
        b_p: b_p.value,
        details: vec![t_h, b, b_p],
    })
}

/// A bound as a reader wants it in a sentence: four decimals at most, trailing zeros dropped, an
/// exponent only for tiny values (0, 10000, 288.15, 6.556e-6).
fn plain(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        return format!("{x:.3e}");
    }
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod plain_tests {
    #[test]
    fn bounds_read_as_numbers_in_a_sentence() {
        for (x, s) in [
            (0.0, "0"),
            (1e4, "10000"),
            (288.15000028815, "288.15"),
            (6.5564e-6, "6.556e-6"),
            (0.25, "0.25"),
            // The smallest written without an exponent, and the largest written with one.
            (0.001, "0.001"),
            (-0.000999, "-9.990e-4"),
        ] {
            assert_eq!(super::plain(x), s);
        }
    }
}

/// Which change of state is nearest the current value: in decades between positive values,
/// linearly where either is not, each measured to the bracket's middle.
#[cfg(test)]
mod nearest_tests {
    use super::nearest_change;

    #[test]
    fn the_nearest_change_is_measured_to_each_bracket_s_middle() {
        // Changes in [1, 9] (middle 5) and [10, 10.5] (middle 10.25). From 7, in decades:
        // |ln(5/7)| = 0.34 against |ln(10.25/7)| = 0.38; measured from the lower ends the
        // second would win (0.36 against 1.95).
        let (g, s) = ([1.0, 9.0, 10.0, 10.5], [1.0, -1.0, -1.0, 1.0]);
        assert_eq!(nearest_change(&g, &s, 7.0), Some(0));
        // From 9.8 the second: |ln(10.25/9.8)| = 0.045 against |ln(5/9.8)| = 0.67.
        assert_eq!(nearest_change(&g, &s, 9.8), Some(2));
        // From 0, linearly: 1.25 against 2.
        let g = [-3.0, -1.0, 0.5, 2.0];
        assert_eq!(nearest_change(&g, &s, 0.0), Some(2));
        // From 1, a middle below zero is measured linearly too: |−2 − 1| = 3 against
        // |ln(1.25)| = 0.22.
        assert_eq!(nearest_change(&g, &s, 1.0), Some(2));
        // A tie (middles −2 and 2 from 0) keeps the first; marginal (0) counts as not running;
        // no change, none.
        let ends = [-3.0, -1.0, 1.0, 3.0];
        assert_eq!(nearest_change(&ends, &s, 0.0), Some(0));
        assert_eq!(nearest_change(&[1.0, 2.0], &[0.0, -1.0], 1.5), None);
        assert_eq!(nearest_change(&[1.0, 2.0], &[0.0, 1.0], 1.5), Some(0));
    }
}

/// The search itself: its grid, which of several critical values it gives, the no-change answer
/// and the smallest valid range, each against values computed here.
#[cfg(test)]
mod search_tests {
    use super::*;
    use crate::model::presets;

    const N: usize = tolerance::CRITICAL_GRID;

    fn increasing(g: &[f64]) -> bool {
        g.windows(2).all(|w| w[0] < w[1])
    }

    #[test]
    fn the_hurwitz_crossing_is_taken_only_where_the_leading_pole_is_on_the_axis() {
        // A pair σ(v) ± 10j with σ = v − 2 (crossing at v = 2) beside a real pole at −3: its Δ is
        // a multiple of the pair's 2σ times the sums with the real pole.
        let pair = |v: f64| C64::new(v - 2.0, 10.0);
        let delta = |v: f64| {
            let (z, r) = (pair(v), C64::new(-3.0, 0.0));
            ((z + z.conj()) * (z + r) * (z.conj() + r)).re
        };
        let mut lead = |v: f64| Ok(pair(v));
        let v = on_hurwitz(delta, &mut lead, (1.0, 3.5), (-1.0, 1.0)).unwrap();
        assert!((v - 2.0).abs() < 1e-12, "{v}");
        // A marginal end: left to the poles.
        for signs in [(0.0, 1.0), (-1.0, 0.0)] {
            assert_eq!(on_hurwitz(delta, &mut lead, (1.0, 3.5), signs), None);
        }
        // No sign change of Δ in the bracket.
        assert_eq!(on_hurwitz(delta, &mut lead, (2.5, 3.5), (-1.0, 1.0)), None);
        // Two real poles ±r at v = 0 (r = 1 + v, −1 − 3v): Δ changes sign there, but the leading
        // pole is r = 1, far from the axis, so the root is not the crossing.
        let mirrored = |v: f64| (1.0 + v) + (-1.0 - 3.0 * v);
        let mut real_lead = |v: f64| Ok(C64::new(1.0 + v, 0.0));
        assert_eq!(
            on_hurwitz(mirrored, &mut real_lead, (-0.5, 0.5), (-1.0, 1.0)),
            None
        );
        // Just off the axis by the check's tolerance: taken; past it: not.
        let near =
            |rel: f64| move |_: f64| Ok(C64::new(rel * 10.0, 10.0) / (1.0 + rel * rel).sqrt());
        let inside = tolerance::CROSSING_CHECK_REL * 0.5;
        let outside = tolerance::CROSSING_CHECK_REL * 2.0;
        assert!(on_hurwitz(delta, &mut near(inside), (1.0, 3.5), (-1.0, 1.0)).is_some());
        assert_eq!(
            on_hurwitz(delta, &mut near(outside), (1.0, 3.5), (-1.0, 1.0)),
            None
        );
    }

    #[test]
    fn the_grid_is_log_spaced_between_the_ends_with_the_current_value_added() {
        let g = grid(1.0, 1e4, 50.0);
        assert_eq!(g.len(), N + 1);
        assert!(increasing(&g));
        assert_eq!((g[0], g[N]), (1.0, 1e4));
        assert!(g.contains(&50.0));
        let ratio = 1e4f64.powf(1.0 / (N - 1) as f64);
        let spaced: Vec<f64> = g.iter().copied().filter(|&v| v != 50.0).collect();
        for w in spaced.windows(2) {
            assert!((w[1] / w[0] - ratio).abs() < 1e-12, "{w:?}");
        }
        // The current value outside the range, or at an end, adds nothing.
        for current in [0.5, 1.0, 1e4, 2e4] {
            assert_eq!(grid(1.0, 1e4, current).len(), N, "{current}");
        }
    }

    #[test]
    fn a_range_from_zero_starts_at_zero_then_at_the_floor() {
        let g = grid(0.0, 100.0, 5.0);
        assert!(increasing(&g));
        assert_eq!(g[0], 0.0);
        assert_eq!(g[1], 100.0 * tolerance::CRITICAL_GRID_FLOOR_REL);
        assert_eq!(*g.last().unwrap(), 100.0);
        assert!(g.contains(&5.0));
        assert_eq!(g.len(), N + 2);
    }

    /// Running by the poles of the state matrix (eigenvalues, not the search's tracker or Routh).
    fn grows(p: &Params, name: ParamName, v: f64) -> bool {
        let lin = crate::model::Linear::new(&p.with(name, v).unwrap());
        lin.poles().unwrap().iter().any(|z| z.re > 0.0)
    }

    /// Every change of `runs` in `(lo, hi)`, by a scan 8 times finer than the search's and
    /// bisection to the last bit.
    fn changes(
        p: &Params,
        name: ParamName,
        (lo, hi): (f64, f64),
        runs: &dyn Fn(f64) -> bool,
    ) -> Vec<f64> {
        let start = if lo > 0.0 { lo } else { hi * 1e-9 };
        let g: Vec<f64> = LogScale::new(start, hi)
            .grid(8 * N)
            .into_iter()
            .filter(|&v| p.with(name, v).is_ok())
            .collect();
        let mut out = Vec::new();
        for w in g.windows(2) {
            let (mut a, mut b) = (w[0], w[1]);
            let at_a = runs(a);
            if at_a == runs(b) {
                continue;
            }
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if m <= a || m >= b {
                    break;
                }
                if runs(m) == at_a { a = m } else { b = m }
            }
            out.push(0.5 * (a + b));
        }
        out
    }

    #[test]
    fn of_several_critical_values_the_nearest_in_decades_is_given() {
        let b10b = presets::b10b().params;
        let engines = [
            b10b,
            b10b.with(ParamName::KD, 70.0).unwrap(),
            b10b.with(ParamName::KD, 1500.0).unwrap(),
            presets::find("b10b-cold").unwrap().params,
        ];
        let mut several = 0;
        for p in &engines {
            for name in [
                ParamName::KD,
                ParamName::KP,
                ParamName::A,
                ParamName::MD,
                ParamName::MP,
                ParamName::TK,
                ParamName::B,
                ParamName::BP,
                ParamName::TH,
            ] {
                let range = ranges::searched(p, name);
                let found = changes(p, name, range, &|v| grows(p, name, v));
                let c = critical_value(p, name, None).unwrap();
                assert_eq!((c.param, c.range), (name, range));
                let current = p.get(name);
                let Some(want) = found.iter().copied().min_by(|a, b| {
                    (a / current)
                        .ln()
                        .abs()
                        .total_cmp(&(b / current).ln().abs())
                }) else {
                    assert_eq!(c.value, None, "{name}: {c:?}");
                    continue;
                };
                several += usize::from(found.len() > 1);
                let v = c
                    .value
                    .unwrap_or_else(|| panic!("{name}: none found, {found:?} expected"));
                assert!(
                    (v / want - 1.0).abs() < 1e-6,
                    "{name} from {current}: {v}, not the nearest of {found:?}"
                );
                let above = grows(p, name, v * (1.0 + 1e-6));
                assert_eq!(c.runs_above, Some(above), "{name} at {v}");
                assert_ne!(grows(p, name, v * (1.0 - 1e-6)), above, "{name} at {v}");
            }
        }
        assert!(
            several >= 3,
            "only {several} cases with several critical values"
        );
    }

    /// A lossless engine (no damping anywhere) has an even characteristic polynomial
    /// a4 s⁴ + a2 s² + a0: where it does not run, its poles are on the axis, so every stalled grid
    /// point is a marginal one — what the snapping, the bisection fallback and `runs_above` at a
    /// marginal end are for. It runs where the two roots in s² are not both negative and real:
    /// a2² < 4 a4 a0 (a quadruple off the axis), or a0 < 0, or a2 < 0 — decided here on the
    /// coefficients, the change found by bisection to the last bit.
    #[test]
    fn a_lossless_engine_is_marginal_until_its_poles_leave_the_axis() {
        use crate::model::linear::characteristic;
        let p = presets::b10b_lossless();
        let runs = |name: ParamName, v: f64| {
            let [a0, _, a2, _, a4] = characteristic(&p.with(name, v).unwrap());
            a2 * a2 < 4.0 * a4 * a0 || a0 < 0.0 || a2 < 0.0
        };
        let mut found = 0;
        for name in [
            ParamName::TH,
            ParamName::KD,
            ParamName::KP,
            ParamName::MD,
            ParamName::MP,
            ParamName::A,
        ] {
            let c = critical_value(&p, name, None).unwrap();
            let current = p.get(name);
            let changes = changes(&p, name, c.range, &|v| runs(name, v));
            let nearest = changes.iter().copied().min_by(|a, b| {
                (a / current)
                    .ln()
                    .abs()
                    .total_cmp(&(b / current).ln().abs())
            });
            let Some(want) = nearest else {
                assert_eq!(c.value, None, "{name}: {c:?}");
                continue;
            };
            found += 1;
            let v = c
                .value
                .unwrap_or_else(|| panic!("{name}: none, {want} expected"));
            assert!(
                (v / want - 1.0).abs() < 1e-6,
                "{name}: {v}, {want} expected ({changes:?})"
            );
            let above = runs(name, v * (1.0 + 1e-6));
            assert_eq!(c.runs_above, Some(above), "{name} at {v}");
        }
        assert!(found >= 3, "only {found} parameters with a change");
    }

    #[test]
    fn no_change_in_the_range_names_the_parameter_and_the_state() {
        let p = presets::b10b().params;
        let c = critical_value(&p, ParamName::KP, Some((1000.0, 1200.0))).unwrap();
        assert_eq!(
            (c.param, c.value, c.runs_above),
            (ParamName::KP, None, None)
        );
        assert_eq!(c.range, (1000.0, 1200.0));
        assert_eq!(
            c.reason.unwrap(),
            "the engine runs for every k_p from 1000 to 1200 N/m"
        );
        let cold = presets::find("b10b-cold").unwrap().params;
        let c = critical_value(&cold, ParamName::KP, Some((1000.0, 1200.0))).unwrap();
        assert_eq!(
            c.reason.unwrap(),
            "the engine is stalled for every k_p from 1000 to 1200 N/m"
        );
    }

    #[test]
    fn two_valid_values_are_enough_to_search_and_one_is_not() {
        // a must exceed a_r: a range whose grid has only its top two (or top one) points above it.
        let p = presets::b10b().params;
        let r: f64 = 1.5;
        for (above, ok) in [(1.5, true), (0.5, false)] {
            let hi = p.a_r * r.powf(above);
            let lo = hi / r.powi(N as i32 - 1);
            let valid = grid(lo, hi, p.a)
                .into_iter()
                .filter(|&v| p.with(ParamName::A, v).is_ok())
                .count();
            assert_eq!(valid, if ok { 2 } else { 1 });
            let c = critical_value(&p, ParamName::A, Some((lo, hi)));
            assert_eq!(c.is_ok(), ok, "{c:?}");
        }
    }
}
