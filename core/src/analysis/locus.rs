//! Root locus over any parameter: the closed-loop poles along a sweep, ordered into continuous
//! branches, refined where they move fast, with every imaginary-axis crossing located.
//!
//! Branch order between consecutive steps is an optimal assignment (least total squared
//! displacement over all pairings), not a greedy nearest neighbour, so branches never swap
//! where two poles pass close to each other.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::error::AnalysisError;
use super::poles::Tracker;
use crate::impl_finite;
use crate::model::{Field, Load, ParamName, Params, Spacing, ranges};
use crate::numeric::{C64, LogScale};
use crate::numeric::{roots, tolerance};

/// Which parameter to sweep, over what range, with how many points: a root locus, or one axis of
/// a design map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    pub param: Field,
    pub from: f64,
    pub to: f64,
    pub points: usize,
    #[serde(default)]
    pub spacing: Spacing,
    /// The ends asked for that `within_domain` moved (from, to).
    #[serde(skip)]
    pub asked: [Option<f64>; 2],
}

/// A sweep's end moved inside the model's domain: the field, the value asked, the value used.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Clipped {
    pub field: String,
    pub asked: f64,
    pub used: f64,
    pub reason: String,
}

/// Most points a root locus may ask for.
pub const MAX_POINTS: usize = 5000;
/// Points of a root locus when none are asked for.
pub const DEFAULT_POINTS: usize = 400;

impl Sweep {
    pub fn new(param: ParamName, from: f64, to: f64, points: usize) -> Self {
        Sweep {
            param: param.into(),
            from,
            to,
            points,
            spacing: Spacing::Linear,
            asked: [None; 2],
        }
    }

    /// `param` over its shown range (`model::ranges::shown`), with that range's spacing.
    pub fn shown(p: &Params, param: ParamName, points: usize) -> Self {
        let r = ranges::shown(p, param);
        Sweep {
            param: param.into(),
            from: r.from,
            to: r.to,
            points,
            spacing: r.spacing,
            asked: [None; 2],
        }
    }

    /// `field` over its shown range: a parameter's (`shown`), or a load field's slider range
    /// (log-spaced where it starts above zero).
    pub fn shown_of(p: &Params, field: Field, points: usize) -> Self {
        let Field::Load(name) = field else {
            return Sweep::shown(p, field.param().expect("a parameter"), points);
        };
        let f = crate::model::load::KINDS
            .iter()
            .flat_map(|k| k.fields.iter())
            .find(|f| f.name == name)
            .expect("a load field is one of some kind's");
        Sweep {
            param: field,
            from: f.from,
            to: f.to,
            points,
            spacing: if f.from > 0.0 {
                Spacing::Log
            } else {
                Spacing::Linear
            },
            asked: [None; 2],
        }
    }

    /// The sweep with an end that crosses to the wrong side of the other temperature (T_h at or
    /// below T_k, T_k at or above T_h) moved just inside (`ranges::hottest_cold_side`,
    /// `coldest_hot_side`), the value asked kept. A range wholly outside is left for `check`.
    pub fn within_domain(mut self, p: &Params) -> Self {
        let (outside, edge): (fn(f64, &Params) -> bool, f64) = match self.param {
            Field::Param(ParamName::TH) => (|v, p| v <= p.t_k, ranges::hottest_cold_side(p)),
            Field::Param(ParamName::TK) => (|v, p| v >= p.t_h, ranges::coldest_hot_side(p)),
            _ => return self,
        };
        let out = |v: f64| v.is_finite() && outside(v, p);
        if out(self.from) != out(self.to) && self.from.is_finite() && self.to.is_finite() {
            for (asked, end) in self.asked.iter_mut().zip([&mut self.from, &mut self.to]) {
                if out(*end) {
                    *asked = Some(*end);
                    *end = edge;
                }
            }
        }
        self
    }

    /// The ends `within_domain` moved, each named `<prefix>.from` or `<prefix>.to`.
    pub fn clipped(&self, prefix: &str, p: &Params) -> Vec<Clipped> {
        let reason = match self.param {
            Field::Param(ParamName::TK) => format!("T_k must stay below T_h = {} K", p.t_h),
            _ => format!("T_h must stay above T_k = {} K", p.t_k),
        };
        [("from", self.from), ("to", self.to)]
            .into_iter()
            .zip(self.asked)
            .filter_map(|((end, used), asked)| {
                Some(Clipped {
                    field: format!("{prefix}.{end}"),
                    asked: asked?,
                    used,
                    reason: reason.clone(),
                })
            })
            .collect()
    }

    /// Every problem of the sweep, given the machine it sweeps, each named `<prefix>.<field>`;
    /// at most `max_points` points. A load field must be one of the load's, and the load's
    /// states the same at both ends (an inductance of 0 takes the current's state away).
    pub fn check(
        &self,
        p: &Params,
        load: &Load,
        prefix: &str,
        max_points: usize,
    ) -> Result<(), AnalysisError> {
        let mut fields = Vec::new();
        let mut bad = |field: &str, value: f64, reason: String| {
            fields.push(crate::model::FieldError::new(
                format!("{prefix}.{field}"),
                value,
                reason,
            ))
        };
        if !self.param.is_of(load) {
            bad(
                "param",
                f64::NAN,
                format!(
                    "{} is not a field of the {} load",
                    self.param,
                    load.kind().kind
                ),
            );
            return AnalysisError::unless_any(fields);
        }
        let mut states = Vec::new();
        for (field, v) in [("from", self.from), ("to", self.to)] {
            if !v.is_finite() {
                bad(field, v, "must be a finite number".into());
            } else if let Err(e) = self.param.apply(p, load, v) {
                if let Some(r) = self.param.reason_in(&e) {
                    bad(field, v, format!("{} {}", self.param, r.reason));
                }
            } else if self.spacing == Spacing::Log && v <= 0.0 {
                bad(field, v, "must be greater than 0 for log spacing".into());
            }
        }
        for v in [self.from, self.to] {
            if let Ok((_, l)) = self.param.apply(p, load, v) {
                states.push(l.states());
            }
        }
        if states.len() == 2 && states[0] != states[1] {
            bad(
                "from",
                self.from,
                format!(
                    "the load has {} states at one end and {} at the other: sweep from above 0",
                    states[0], states[1]
                ),
            );
        }
        if self.from.is_finite() && self.from == self.to {
            bad("to", self.to, "must differ from `from`".into());
        }
        if !(2..=max_points).contains(&self.points) {
            bad(
                "points",
                self.points as f64,
                format!("must be between 2 and {max_points}"),
            );
        }
        AnalysisError::unless_any(fields)
    }

    /// The swept value at fraction `t` of the range (0 = from, 1 = to), by the spacing.
    pub fn value(&self, t: f64) -> f64 {
        match self.spacing {
            Spacing::Linear => self.from + (self.to - self.from) * t,
            Spacing::Log => LogScale::new(self.from, self.to).at(t),
        }
    }

    /// The requested grid: `points` values from `from` to `to`.
    pub fn values(&self) -> Vec<f64> {
        let n = self.points;
        (0..n)
            .map(|i| {
                if i + 1 == n {
                    self.to
                } else {
                    self.value(i as f64 / (n - 1) as f64)
                }
            })
            .collect()
    }
}

/// A branch of the locus: one pole's path, aligned with `Locus::values`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Branch {
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub re: Vec<f64>,
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub im: Vec<f64>,
}
impl_finite!(Branch { re, im });

/// Where a branch crosses the imaginary axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct AxisCrossing {
    /// The swept parameter's value at the crossing.
    pub value: f64,
    pub w_rad_s: f64,
    pub frequency_hz: f64,
    /// True when the pole moves into the right half-plane as the parameter increases.
    pub into_rhp: bool,
}
impl_finite!(AxisCrossing {
    value,
    w_rad_s,
    frequency_hz
});

#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Locus {
    pub param: Field,
    pub spacing: Spacing,
    /// Parameter values of the samples: the requested grid plus refinements, in sweep order.
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub values: Vec<f64>,
    pub branches: Vec<Branch>,
    /// Each crossing once (the upper member of a conjugate pair), in sweep order.
    pub crossings: Vec<AxisCrossing>,
}
impl_finite!(Locus {
    values,
    branches,
    crossings
});

type Sample<const N: usize> = (f64, [C64; N]);

/// The root locus of `p` as `req.param` sweeps `req.from..req.to`.
pub fn locus(p: &Params, req: &Sweep) -> Result<Locus, AnalysisError> {
    locus_loaded(p, &Load::None, req)
}

/// The root locus of the engine with `load`: a branch for each of the machine's poles, the
/// load's included.
pub fn locus_loaded(p: &Params, load: &Load, req: &Sweep) -> Result<Locus, AnalysisError> {
    req.check(p, load, "locus", MAX_POINTS)?;
    // The order along the sweep: `check` made it the same at both ends.
    match req.param.apply(p, load, req.from)?.1.states() {
        0 => locus_of(Tracker::<4>::loaded(p, req.param, *load), req),
        1 => locus_of(Tracker::<5>::loaded(p, req.param, *load), req),
        2 => locus_of(Tracker::<6>::loaded(p, req.param, *load), req),
        n => unreachable!("no load adds {n} states"),
    }
}

fn locus_of<const N: usize>(mut tracker: Tracker<N>, req: &Sweep) -> Result<Locus, AnalysisError> {
    let perms = permutations::<N>();
    let n = req.points;
    let budget = tolerance::LOCUS_REFINE_BUDGET * n;
    let mut samples: Vec<Sample<N>> = Vec::with_capacity(n + budget / 4);
    let first = tracker.poles(req.from)?;
    samples.push((req.from, first));
    let mut extra = 0usize;
    for i in 1..n {
        let t1 = i as f64 / (n - 1) as f64;
        let v1 = if i == n - 1 { req.to } else { req.value(t1) };
        let raw = tracker.poles(v1)?;
        let t0 = (i - 1) as f64 / (n - 1) as f64;
        extend(
            &mut samples,
            req,
            (t0, t1),
            v1,
            raw,
            0,
            &mut extra,
            (budget, &perms),
            &mut tracker,
        )?;
    }

    let values: Vec<f64> = samples.iter().map(|s| s.0).collect();
    let branches = (0..N)
        .map(|k| Branch {
            re: samples.iter().map(|s| s.1[k].re).collect(),
            im: samples.iter().map(|s| s.1[k].im).collect(),
        })
        .collect();
    let crossings = crossings(&samples, &mut tracker);
    Ok(Locus {
        param: req.param,
        spacing: req.spacing,
        values,
        branches,
        crossings,
    })
}

/// Appends the sample at `v1` (poles `raw`, in any order) after the last one, bisecting the step
/// while some pole would jump too far.
#[allow(clippy::too_many_arguments)]
fn extend<const N: usize>(
    samples: &mut Vec<Sample<N>>,
    req: &Sweep,
    (t0, t1): (f64, f64),
    v1: f64,
    raw: [C64; N],
    depth: u32,
    extra: &mut usize,
    (budget, perms): (usize, &[[usize; N]]),
    tracker: &mut Tracker<N>,
) -> Result<(), AnalysisError> {
    let prev = samples.last().expect("the first sample is pushed before").1;
    let next = assign_by(&prev, &raw, perms);
    let scale_sq = prev
        .iter()
        .chain(next.iter())
        .fold(0.0_f64, |m, z| m.max(z.norm_sqr()));
    let jump_sq = prev
        .iter()
        .zip(next.iter())
        .map(|(a, b)| (a - b).norm_sqr())
        .fold(0.0, f64::max);
    let limit = tolerance::LOCUS_MAX_STEP_REL;
    if jump_sq > limit * limit * scale_sq && depth < tolerance::LOCUS_MAX_DEPTH && *extra < budget {
        *extra += 1;
        let tm = 0.5 * (t0 + t1);
        let vm = req.value(tm);
        let mid = tracker.poles(vm)?;
        extend(
            samples,
            req,
            (t0, tm),
            vm,
            mid,
            depth + 1,
            extra,
            (budget, perms),
            tracker,
        )?;
        extend(
            samples,
            req,
            (tm, t1),
            v1,
            raw,
            depth + 1,
            extra,
            (budget, perms),
            tracker,
        )?;
    } else {
        samples.push((v1, next));
    }
    Ok(())
}

/// `next` reordered so that `next[k]` continues branch `k` of `prev`: the permutation of least total
/// squared displacement (all N! pairings are compared: exact, and cheap for the machine's four to
/// six poles).
pub fn assign<const N: usize>(prev: &[C64; N], next: &[C64; N]) -> [C64; N] {
    assign_by(prev, next, &permutations::<N>())
}

/// `assign` over the permutations `perms` (`permutations::<N>()`, made once per locus).
fn assign_by<const N: usize>(prev: &[C64; N], next: &[C64; N], perms: &[[usize; N]]) -> [C64; N] {
    let mut cost = [[0.0; N]; N];
    for (i, row) in cost.iter_mut().enumerate() {
        for (j, c) in row.iter_mut().enumerate() {
            *c = (prev[i] - next[j]).norm_sqr();
        }
    }
    let mut best = (f64::INFINITY, 0);
    for (k, p) in perms.iter().enumerate() {
        let c = (1..N).fold(cost[0][p[0]], |sum, i| sum + cost[i][p[i]]);
        if c < best.0 {
            best = (c, k);
        }
    }
    let p = perms[best.1];
    std::array::from_fn(|k| next[p[k]])
}

/// The N! permutations of N in lexicographic order, identity first (so ties keep the order).
fn permutations<const N: usize>() -> Vec<[usize; N]> {
    let mut p: [usize; N] = std::array::from_fn(|k| k);
    let mut out = vec![p];
    // The next permutation in lexicographic order, until the last (descending) one.
    while let Some(i) = (0..N.saturating_sub(1)).rev().find(|&i| p[i] < p[i + 1]) {
        let j = (i + 1..N)
            .rev()
            .find(|&j| p[j] > p[i])
            .expect("p[i + 1] is one");
        p.swap(i, j);
        p[i + 1..].reverse();
        out.push(p);
    }
    out
}

/// Sign changes of each branch's real part, refined by Brent's method on the real part of the pole
/// nearest the branch.
fn crossings<const N: usize>(samples: &[Sample<N>], tracker: &mut Tracker<N>) -> Vec<AxisCrossing> {
    let mut out = Vec::new();
    for k in 0..N {
        for w in samples.windows(2) {
            let (v0, z0) = (w[0].0, w[0].1[k]);
            let (v1, z1) = (w[1].0, w[1].1[k]);
            if (z0.re > 0.0) == (z1.re > 0.0) {
                continue;
            }
            // Report a conjugate pair once, by its upper member. A real pole is reported too,
            // whatever the sign of the rounding left in its imaginary part (−1e-35 is real).
            let lower = |z: C64| z.im < -tolerance::REAL_ROOT_IMAG_REL * z.norm();
            if lower(z0) && lower(z1) {
                continue;
            }
            // The pole nearest the branch's straight-line interpolation at v.
            let mut near = |v: f64| -> Option<C64> {
                let t = if v1 != v0 { (v - v0) / (v1 - v0) } else { 0.0 };
                let guess = z0 + (z1 - z0) * t;
                let poles = tracker.poles(v).ok()?;
                poles
                    .into_iter()
                    .min_by(|a, b| (a - guess).norm().total_cmp(&(b - guess).norm()))
            };
            let found = roots::brent(
                |v| near(v).map_or(f64::NAN, |z| z.re),
                v0,
                v1,
                v0.abs().max(v1.abs()),
            );
            let Some(v) = found else { continue };
            let Some(z) = near(v) else { continue };
            let w_rad_s = z.im.abs();
            out.push(AxisCrossing {
                value: v,
                w_rad_s,
                frequency_hz: w_rad_s / (2.0 * PI),
                into_rhp: (z1.re > 0.0) == (v1 > v0),
            });
        }
    }
    out.sort_by(|a, b| a.value.total_cmp(&b.value));
    if samples.first().map(|s| s.0) > samples.last().map(|s| s.0) {
        out.reverse();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;

    #[test]
    fn a_temperature_sweep_is_clipped_to_the_domain_only_where_it_crosses() {
        let p = presets::b10b().params; // T_h 600 K, T_k 288.15 K
        let floor = 288.15 * (1.0 + 1e-9);
        let ceiling = 600.0 * (1.0 - 1e-9);
        let ends = |param, from, to| {
            let s = Sweep::new(param, from, to, 10).within_domain(&p);
            (s.from, s.to, s.asked)
        };
        use ParamName::{KD, TH, TK};
        assert_eq!(ends(TH, 200.0, 700.0), (floor, 700.0, [Some(200.0), None]));
        assert_eq!(
            ends(TH, 700.0, 288.15),
            (700.0, floor, [None, Some(288.15)])
        );
        assert_eq!(
            ends(TK, 100.0, 600.0),
            (100.0, ceiling, [None, Some(600.0)])
        );
        assert_eq!(
            ends(TK, 900.0, 100.0),
            (ceiling, 100.0, [Some(900.0), None])
        );
        // Inside, wholly outside, not a temperature, or not a number: left as asked.
        for (param, from, to) in [
            (TH, 300.0, 700.0),
            (TH, 288.15 * (1.0 + 1e-12), 700.0),
            (TH, 100.0, 200.0),
            (TK, 700.0, 900.0),
            (KD, -5.0, 100.0),
            (TH, f64::NAN, 700.0),
            (TH, 100.0, f64::INFINITY),
        ] {
            let (f, t, asked) = ends(param, from, to);
            assert!(
                (f == from || f.is_nan()) && t == to && asked == [None, None],
                "{param} {from}..{to}"
            );
        }
        let s = Sweep::new(TH, 200.0, 700.0, 10).within_domain(&p);
        assert_eq!(
            s.clipped("x", &p),
            [Clipped {
                field: "x.from".into(),
                asked: 200.0,
                used: floor,
                reason: "T_h must stay above T_k = 288.15 K".into(),
            }]
        );
        let s = Sweep::new(TK, 100.0, 650.0, 10).within_domain(&p);
        assert_eq!(s.clipped("locus", &p)[0].field, "locus.to");
        assert_eq!(
            s.clipped("locus", &p)[0].reason,
            "T_k must stay below T_h = 600 K"
        );
        assert!(Sweep::new(TH, 300.0, 700.0, 10).clipped("x", &p).is_empty());
        assert!(s.check(&p, &Load::None, "locus", MAX_POINTS).is_ok());
    }

    #[test]
    fn assignment_is_optimal_where_greedy_would_swap() {
        // Greedy from prev[0] grabs next[1] (distance 0.9) and leaves prev[1] a long jump.
        let prev = [
            C64::new(0.0, 0.0),
            C64::new(1.0, 0.0),
            C64::new(10.0, 0.0),
            C64::new(20.0, 0.0),
        ];
        let next = [
            C64::new(1.9, 0.0),
            C64::new(0.9, 0.0),
            C64::new(10.0, 0.0),
            C64::new(20.0, 0.0),
        ];
        let got = assign(&prev, &next);
        // Total squared cost: 0→0.9, 1→1.9 = 0.81 + 0.81 beats 0→1.9, 1→0.9 = 3.61 + 0.01.
        assert_eq!(got[0], C64::new(0.9, 0.0));
        assert_eq!(got[1], C64::new(1.9, 0.0));
        // Every pole counts in the sum: 1 → 1.1 and 1.1 → 1.3 (0.01 + 0.04) beat 1 → 1.3 with 1.1
        // staying put (0.09 + 0), though the latter leaves one pole exactly where it was.
        let prev = [0.0, 1.0, 1.1, 10.0].map(|x| C64::new(x, 0.0));
        let next = [0.0, 1.1, 1.3, 10.0].map(|x| C64::new(x, 0.0));
        assert_eq!(assign(&prev, &next), next);
        let next = [0.0, 1.3, 1.1, 10.0].map(|x| C64::new(x, 0.0));
        assert_eq!(
            assign(&prev, &next),
            [0.0, 1.1, 1.3, 10.0].map(|x| C64::new(x, 0.0))
        );
    }

    #[test]
    fn refinement_stops_when_its_budget_is_spent() {
        // Two points over the whole k_d range: every half of the step still jumps, so exactly
        // `LOCUS_REFINE_BUDGET` points per requested point are added, not one more.
        let p = presets::b10b().params;
        let l = locus(&p, &Sweep::new(ParamName::KD, 10.0, 5000.0, 2)).unwrap();
        assert_eq!(l.values.len(), 2 * (1 + tolerance::LOCUS_REFINE_BUDGET));
        assert_eq!(l.values.first(), Some(&10.0));
        assert_eq!(l.values.last(), Some(&5000.0));
    }

    #[test]
    fn the_locus_ends_at_its_last_value_exactly() {
        // 0.2 + (0.9 − 0.2)·1 is 0.8999999999999999: the last point is `to` itself.
        let p = presets::b10b().params;
        let req = Sweep::new(ParamName::BP, 0.2, 0.9, 3);
        assert_ne!(req.value(1.0), 0.9);
        let l = locus(&p, &req).unwrap();
        assert_eq!(l.values.last(), Some(&0.9));
    }

    #[test]
    fn t_h_locus_crosses_into_the_rhp_at_the_onset_temperature() {
        let p = presets::b10b().params;
        let l = locus(&p, &Sweep::new(ParamName::TH, 290.0, 1500.0, 400)).unwrap();
        assert_eq!(l.crossings.len(), 1);
        let c = l.crossings[0];
        assert!((c.value - 360.0).abs() < 0.01, "{c:?}");
        assert!(c.into_rhp);
    }

    #[test]
    fn bad_requests_name_every_field() {
        let p = presets::b10b().params;
        let mut r = Sweep::new(ParamName::MD, -1.0, f64::NAN, 1);
        r.spacing = Spacing::Log;
        let AnalysisError::Invalid { fields } = locus(&p, &r).unwrap_err() else {
            panic!()
        };
        let names: Vec<&str> = fields.iter().map(|f| f.field.as_str()).collect();
        assert_eq!(names, ["locus.from", "locus.to", "locus.points"]);
    }

    #[test]
    fn the_grid_is_evenly_spaced_by_its_spacing_ends_included() {
        let linear = Sweep::new(ParamName::TH, 300.0, 400.0, 5);
        assert_eq!(linear.values(), [300.0, 325.0, 350.0, 375.0, 400.0]);
        let mut log = Sweep::new(ParamName::KD, 1.0, 1e4, 5);
        log.spacing = Spacing::Log;
        let v = log.values();
        for (got, want) in v.iter().zip([1.0, 10.0, 100.0, 1e3, 1e4]) {
            assert!((got / want - 1.0).abs() < 1e-12, "{v:?}");
        }
        assert_eq!(v[4], 1e4, "the last point is `to` exactly");
        // Even where from + (to − from) rounds short of it: 0.2 + 0.7 is 0.8999999999999999.
        assert_eq!(Sweep::new(ParamName::BP, 0.2, 0.9, 3).values()[2], 0.9);
    }

    #[test]
    fn samples_are_added_only_where_a_step_jumps_and_until_it_no_longer_does() {
        // The k_d locus of b10b, 40 points over 10..5000 N/m (no budget or depth limit reached).
        let p = presets::b10b().params;
        let req = Sweep::new(ParamName::KD, 10.0, 5000.0, 40);
        let l = locus(&p, &req).unwrap();
        let grid = req.values();
        assert!(l.values.len() > grid.len(), "some steps are refined");
        assert!(l.values.len() < grid.len() * (1 + tolerance::LOCUS_REFINE_BUDGET));
        let poles = |i: usize| -> [C64; 4] {
            std::array::from_fn(|k| C64::new(l.branches[k].re[i], l.branches[k].im[i]))
        };
        let limit = tolerance::LOCUS_MAX_STEP_REL;
        let too_far = |a: &[C64; 4], b: &[C64; 4]| {
            let size = a.iter().chain(b).fold(0.0f64, |m, z| m.max(z.norm()));
            let jump = a
                .iter()
                .zip(b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).norm()));
            jump > limit * size
        };
        // Every step taken is within the limit.
        for i in 1..l.values.len() {
            assert!(
                !too_far(&poles(i - 1), &poles(i)),
                "step to {}",
                l.values[i]
            );
        }
        // Between two grid points, samples were added exactly where the direct step jumped.
        let at: Vec<usize> = grid
            .iter()
            .map(|g| l.values.iter().position(|v| v == g).unwrap())
            .collect();
        for w in at.windows(2) {
            let direct = assign(&poles(w[0]), &poles(w[1]));
            assert_eq!(
                w[1] - w[0] > 1,
                too_far(&poles(w[0]), &direct),
                "between {} and {}",
                l.values[w[0]],
                l.values[w[1]]
            );
        }
    }

    #[test]
    fn crossings_come_in_sweep_order_either_way() {
        // The displacer spring from soft to stiff crosses the axis more than once for b10b.
        let p = presets::b10b().params;
        let up = locus(&p, &Sweep::new(ParamName::KD, 10.0, 5000.0, 400)).unwrap();
        let down = locus(&p, &Sweep::new(ParamName::KD, 5000.0, 10.0, 400)).unwrap();
        assert!(up.crossings.len() >= 2, "{:?}", up.crossings);
        assert!(up.crossings.windows(2).all(|w| w[0].value < w[1].value));
        assert!(down.crossings.windows(2).all(|w| w[0].value > w[1].value));
        assert_eq!(up.crossings.len(), down.crossings.len());
        for (u, d) in up.crossings.iter().zip(down.crossings.iter().rev()) {
            assert!((u.value / d.value - 1.0).abs() < 1e-9, "{u:?} {d:?}");
            assert_eq!(
                u.into_rhp, d.into_rhp,
                "into_rhp is said of the parameter increasing"
            );
        }
    }

    #[test]
    fn a_log_sweep_cannot_start_at_a_valid_zero() {
        // b_p may be 0, but not on a log scale; from 0.1 it may.
        let p = presets::b10b().params;
        let mut r = Sweep::new(ParamName::BP, 0.0, 20.0, 10);
        r.spacing = Spacing::Log;
        let AnalysisError::Invalid { fields } =
            r.check(&p, &Load::None, "locus", MAX_POINTS).unwrap_err()
        else {
            panic!()
        };
        assert_eq!(fields.len(), 1);
        assert_eq!(
            (fields[0].field.as_str(), fields[0].reason.as_str()),
            ("locus.from", "must be greater than 0 for log spacing")
        );
        r.from = 0.1;
        assert!(r.check(&p, &Load::None, "locus", MAX_POINTS).is_ok());
    }
}
