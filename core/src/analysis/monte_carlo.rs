//! Monte Carlo "will it start?": the engine's parameters drawn around their nominal values with
//! relative standard deviations (manufacturing tolerances), and for each draw whether it runs at
//! its T_h, its onset T_h and the frequency it runs at. Reproducible for a seed on every host: a
//! ChaCha8 stream per sample and normal deviates from libm's log and sqrt.

use chacha20::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::critical::{critical_value, critical_value_loaded};
use super::error::AnalysisError;
use super::poles::{
    closed_loop, dominant, hurwitz, leading_pole, linear, rhp_count, running_by_routh,
};
use crate::impl_finite;
use crate::model::linear::characteristic;
use crate::model::params::Constraint;
use crate::model::{FieldError, Linear, Load, ParamName, Params, ranges};
use crate::numeric::math::libm;
use crate::numeric::poly::aberth;
use crate::numeric::{C64, Stop, roots, tolerance};

pub const DEFAULT_SAMPLES: usize = 2000;
pub const MAX_SAMPLES: usize = 20_000;
pub const DEFAULT_SEED: u64 = 1;
/// Normal deviates beyond this many standard deviations are drawn again.
pub const TRUNCATE_SIGMA: f64 = 4.0;
/// Dominant poles returned for the pole cloud: those of the first samples (the samples are
/// independent, so the first are a random subset).
pub const MAX_CLOUD: usize = 1000;
/// Bins of the onset histogram.
pub const HISTOGRAM_BINS: usize = 40;
/// Draws of one sample before the tolerances are called too wide for valid engines.
const MAX_ATTEMPTS: usize = 1000;
/// z of a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// Relative standard deviations by parameter (0.05: five per cent); parameters left out are
/// exact.
pub type Tolerances = BTreeMap<ParamName, f64>;

/// Relative standard deviations of the load's fields, by field name (`load_resistance_ohm`).
pub type LoadTolerances = BTreeMap<&'static str, f64>;

/// The 5th, 50th and 95th percentiles of a figure over the samples that have it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Percentiles {
    pub p05: f64,
    pub p50: f64,
    pub p95: f64,
    /// Samples that have the figure.
    pub count: usize,
}
impl_finite!(Percentiles { p05, p50, p95 });

/// Counts of the onset samples in equal bins from `from_k` to `to_k` (one bin when all are equal).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Histogram {
    pub from_k: f64,
    pub to_k: f64,
    pub counts: Vec<usize>,
}
impl_finite!(Histogram { from_k, to_k });

/// The dominant pole of each of the first `MAX_CLOUD` samples, and whether that sample runs.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct PoleCloud {
    pub re: Vec<f64>,
    pub im: Vec<f64>,
    pub running: Vec<bool>,
}
impl_finite!(PoleCloud { re, im });

/// The nominal engine's figures, for reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Nominal {
    pub running: bool,
    pub onset_t_h_k: Option<f64>,
    pub frequency_hz: f64,
}
impl_finite!(Nominal {
    onset_t_h_k,
    frequency_hz
});

/// The outcome of a Monte Carlo run.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct MonteCarlo {
    pub samples: usize,
    pub seed: u64,
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<String, f64>))]
    pub tolerances: Tolerances,
    /// Samples that run at their T_h.
    pub running: usize,
    /// running / samples.
    pub p_running: f64,
    /// Wilson score interval, 95 %.
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<f64>))]
    pub p_running_ci95: (f64, f64),
    /// Over the samples with an onset in the searched range (null when none has one).
    pub onset_t_h_k: Option<Percentiles>,
    /// Over the samples that run: the frequency they run at (null when none runs).
    pub frequency_hz: Option<Percentiles>,
    pub onset_histogram: Option<Histogram>,
    /// Samples without an onset in the searched range.
    pub no_onset: usize,
    pub poles: PoleCloud,
    /// Draws refused because the engine they made was invalid (a value out of its range, the rod
    /// area not below the displacer's), drawn again.
    pub rejected_draws: usize,
    pub nominal: Nominal,
    /// Why a figure is null, by its key.
    pub undefined: BTreeMap<String, String>,
    /// With a load: the tolerances of its fields, keyed `load.<field>` (left out without one).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub load_tolerances: BTreeMap<String, f64>,
}
impl_finite!(MonteCarlo {
    p_running,
    p_running_ci95,
    onset_t_h_k,
    frequency_hz,
    onset_histogram,
    poles,
    nominal
});

/// Every bad tolerance and sample count at once (field names as the API writes them).
pub fn check(tolerances: &Tolerances, samples: usize) -> Vec<FieldError> {
    let mut bad = Vec::new();
    for (name, &s) in tolerances {
        if !(s.is_finite() && (0.0..1.0).contains(&s)) {
            bad.push(FieldError::new(
                format!("tolerances.{name}"),
                s,
                "a relative standard deviation must be at least 0 and below 1",
            ));
        }
    }
    if !(1..=MAX_SAMPLES).contains(&samples) {
        bad.push(FieldError::new(
            "samples",
            samples as f64,
            format!("must be a whole number from 1 to {MAX_SAMPLES}"),
        ));
    }
    bad
}

/// Every bad load tolerance: a field the load does not have, or a value as `check` refuses it
/// (named `tolerances.load.<field>`).
pub fn check_load(load: &Load, tolerances: &LoadTolerances) -> Vec<FieldError> {
    tolerances
        .iter()
        .filter_map(|(name, &s)| {
            let field = format!("tolerances.load.{name}");
            if load.get(name).is_none() {
                Some(FieldError::new(
                    field,
                    s,
                    format!("is not a field of the {} load", load.kind().kind),
                ))
            } else if !(s.is_finite() && (0.0..1.0).contains(&s)) {
                Some(FieldError::new(
                    field,
                    s,
                    "a relative standard deviation must be at least 0 and below 1",
                ))
            } else {
                None
            }
        })
        .collect()
}

/// The generator of sample `index`: its own ChaCha8 stream under the seed's key.
pub(crate) fn generator(seed: u64, index: usize) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let mut rng = ChaCha8Rng::from_seed(key);
    rng.set_stream(index as u64);
    rng
}

/// A uniform deviate in [0, 1) with 53 random bits.
pub(crate) fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal deviate by Marsaglia's polar method (libm's log and sqrt: the same bits on
/// every host).
pub fn normal(rng: &mut ChaCha8Rng) -> f64 {
    loop {
        let u = 2.0 * uniform(rng) - 1.0;
        let v = 2.0 * uniform(rng) - 1.0;
        let s = u * u + v * v;
        if s > 0.0 && s < 1.0 {
            return u * libm::sqrt(-2.0 * libm::log(s) / s);
        }
    }
}

/// One engine drawn around `p`: each toleranced parameter p·(1 + σz), z standard normal
/// truncated at ±`TRUNCATE_SIGMA` and drawn again while the value is out of the parameter's
/// range; the whole set drawn again while it is not a valid engine. Also the number of draws
/// refused.
fn draw(
    p: &Params,
    tolerances: &[(ParamName, f64)],
    rng: &mut ChaCha8Rng,
) -> Result<(Params, usize), AnalysisError> {
    let mut refused = 0;
    for _ in 0..MAX_ATTEMPTS {
        let mut v = p.values();
        for &(name, sigma) in tolerances {
            let nominal = p.get(name);
            let value = loop {
                let z = normal(rng);
                if z.abs() > TRUNCATE_SIGMA {
                    continue;
                }
                let x = nominal * (1.0 + sigma * z);
                let ok = match name.constraint() {
                    Constraint::Positive => x > 0.0,
                    Constraint::NonNegative => x >= 0.0,
                };
                if ok {
                    break x;
                }
                refused += 1;
            };
            v.set(name, value);
        }
        match Params::new(v) {
            Ok(q) => return Ok((q, refused)),
            Err(_) => refused += 1,
        }
    }
    Err(AnalysisError::field(
        "tolerances",
        MAX_ATTEMPTS as f64,
        format!(
            "{MAX_ATTEMPTS} draws in a row made no valid engine (the rod area must stay below the \
             displacer's): narrow the tolerances"
        ),
    ))
}

/// One load drawn around `load` as `draw` draws parameters: each toleranced field
/// v·(1 + σz), drawn again while it is out of the field's range (negative, or zero where zero is
/// not allowed).
fn draw_load(
    load: &Load,
    tolerances: &[(&'static str, f64)],
    rng: &mut ChaCha8Rng,
    refused: &mut usize,
) -> Load {
    let mut out = *load;
    for &(name, sigma) in tolerances {
        let Some(nominal) = load.get(name) else {
            continue;
        };
        let zero_ok = load
            .kind()
            .fields
            .iter()
            .find(|f| f.name == name)
            .is_some_and(|f| f.zero_allowed);
        loop {
            let z = normal(rng);
            if z.abs() > TRUNCATE_SIGMA {
                continue;
            }
            let x = nominal * (1.0 + sigma * z);
            if (x > 0.0 || (zero_ok && x == 0.0))
                && let Ok(l) = out.with(name, x)
            {
                out = l;
                break;
            }
            *refused += 1;
        }
    }
    out
}

/// The active tolerances: the parameters' and the load's fields'.
type Active<'a> = (&'a [(ParamName, f64)], &'a [(&'static str, f64)]);

/// One sample of the engine with a load: whether it runs (its leading pole), its onset
/// (`critical_value_loaded`) and its dominant pole.
fn sample_loaded(
    p: &Params,
    load: &Load,
    tolerances: Active,
    seed: u64,
    index: usize,
) -> Result<Sample, AnalysisError> {
    let mut rng = generator(seed, index);
    let (q, mut refused) = draw(p, tolerances.0, &mut rng)?;
    let l = draw_load(load, tolerances.1, &mut rng, &mut refused);
    let top = leading_pole(&q, &l)?;
    Ok(Sample {
        running: top.re > tolerance::AXIS_REL * top.norm(),
        onset: critical_value_loaded(&q, &l, ParamName::TH)?.value,
        dominant: C64::new(top.re, top.im.abs()),
        refused,
    })
}

/// What one sample gives.
#[derive(Debug, Clone, Copy)]
struct Sample {
    running: bool,
    onset: Option<f64>,
    dominant: C64,
    refused: usize,
}

/// The poles of `q`, by Aberth–Ehrlich from the nominal ones (the samples are near them), or from
/// the state matrix where that does not converge.
fn poles_near(q: &Params, warm: &[C64; 4]) -> Result<[C64; 4], AnalysisError> {
    let mut z = *warm;
    if aberth(&characteristic(q), &mut z) {
        Ok(z)
    } else {
        closed_loop(&Linear::new(q))
    }
}

/// The onset of `q` nearest `guess` (the nominal onset): a sign change of Δ3 in a bracket grown
/// around it, refined by Brent's method and accepted when the engine's running state differs on
/// its two sides; else the full search of `critical_value`.
fn onset_near(q: &Params, guess: Option<f64>) -> Result<Option<f64>, AnalysisError> {
    if let Some(g) = guess {
        let (lo, hi) = ranges::searched(q, ParamName::TH);
        let delta = |t: f64| q.with(ParamName::TH, t).map_or(f64::NAN, |r| hurwitz(&r));
        let runs = |t: f64| {
            q.with(ParamName::TH, t)
                .ok()
                .and_then(|r| running_by_routh(&r).ok().flatten())
        };
        let mut w = tolerance::MC_ONSET_BRACKET_REL;
        loop {
            let (a, b) = ((g / (1.0 + w)).max(lo), (g * (1.0 + w)).min(hi));
            let (fa, fb) = (delta(a), delta(b));
            if fa.is_finite() && fb.is_finite() && (fa > 0.0) != (fb > 0.0) {
                if let Some(t) = roots::brent(delta, a, b, b) {
                    let d = tolerance::MC_ONSET_CONFIRM_REL;
                    if let (Some(below), Some(above)) = (runs(t * (1.0 - d)), runs(t * (1.0 + d)))
                        && below != above
                    {
                        return Ok(Some(t));
                    }
                }
                break;
            }
            if a <= lo && b >= hi {
                break;
            }
            w *= 2.0;
            if w > 1e3 {
                break;
            }
        }
    }
    Ok(critical_value(q, ParamName::TH, None)?.value)
}

fn sample(
    p: &Params,
    tolerances: &[(ParamName, f64)],
    seed: u64,
    index: usize,
    warm: &[C64; 4],
    nominal_onset: Option<f64>,
) -> Result<Sample, AnalysisError> {
    let mut rng = generator(seed, index);
    let (q, refused) = draw(p, tolerances, &mut rng)?;
    let poles = poles_near(&q, warm)?;
    let top = poles
        .iter()
        .copied()
        .fold(poles[0], |m, z| if z.re > m.re { z } else { m });
    let running = match running_by_routh(&q)? {
        Some(r) => r,
        None => rhp_count(&poles) > 0,
    };
    Ok(Sample {
        running,
        onset: onset_near(&q, nominal_onset)?,
        dominant: C64::new(top.re, top.im.abs()),
        refused,
    })
}

/// Linear-interpolated percentile `q` of sorted values.
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

fn percentiles(mut v: Vec<f64>) -> Option<Percentiles> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(Percentiles {
        p05: percentile(&v, 0.05),
        p50: percentile(&v, 0.5),
        p95: percentile(&v, 0.95),
        count: v.len(),
    })
}

fn histogram(v: &[f64]) -> Option<Histogram> {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if v.is_empty() {
        return None;
    }
    if lo == hi {
        return Some(Histogram {
            from_k: lo,
            to_k: hi,
            counts: vec![v.len()],
        });
    }
    let mut counts = vec![0; HISTOGRAM_BINS];
    for &x in v {
        let k = (((x - lo) / (hi - lo)) * HISTOGRAM_BINS as f64) as usize;
        counts[k.min(HISTOGRAM_BINS - 1)] += 1;
    }
    Some(Histogram {
        from_k: lo,
        to_k: hi,
        counts,
    })
}

/// The Wilson score interval of `k` successes in `n` trials at 95 %.
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    let (kf, nf) = (k as f64, n as f64);
    let p = kf / nf;
    let z2 = Z95 * Z95;
    let den = 1.0 + z2 / nf;
    let center = (p + z2 / (2.0 * nf)) / den;
    let half = Z95 / den * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
    let lo = if k == 0 {
        0.0
    } else {
        (center - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (center + half).min(1.0)
    };
    (lo, hi)
}

/// `samples` engines drawn around `p` with `tolerances` from `seed`.
pub fn monte_carlo(
    p: &Params,
    tolerances: &Tolerances,
    samples: usize,
    seed: u64,
) -> Result<MonteCarlo, AnalysisError> {
    monte_carlo_until(p, tolerances, samples, seed, &Stop::never())
}

/// `monte_carlo`, given up between samples once `stop` is requested. The samples are split over
/// the host's cores (one thread where there is one, as in the browser's WebAssembly); each has its
/// own generator stream, so the result does not depend on the split.
pub fn monte_carlo_until(
    p: &Params,
    tolerances: &Tolerances,
    samples: usize,
    seed: u64,
    stop: &Stop,
) -> Result<MonteCarlo, AnalysisError> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    monte_carlo_on(p, tolerances, samples, seed, stop, threads)
}

/// `monte_carlo_until` on at most `threads` threads (1: on the caller's, as in WebAssembly).
pub fn monte_carlo_on(
    p: &Params,
    tolerances: &Tolerances,
    samples: usize,
    seed: u64,
    stop: &Stop,
    threads: usize,
) -> Result<MonteCarlo, AnalysisError> {
    monte_carlo_loaded(
        p,
        (&Load::None, &LoadTolerances::new()),
        tolerances,
        samples,
        seed,
        stop,
        threads,
    )
}

/// `monte_carlo_on` for the engine with a load, its fields drawn with `load_tolerances` too (the
/// bare engine's, with its fast paths, for no load).
pub fn monte_carlo_loaded(
    p: &Params,
    (load, load_tolerances): (&Load, &LoadTolerances),
    tolerances: &Tolerances,
    samples: usize,
    seed: u64,
    stop: &Stop,
    threads: usize,
) -> Result<MonteCarlo, AnalysisError> {
    let mut bad = check(tolerances, samples);
    bad.extend(check_load(load, load_tolerances));
    AnalysisError::unless_any(bad)?;
    let active: Vec<(ParamName, f64)> = tolerances
        .iter()
        .filter(|(_, s)| **s > 0.0)
        .map(|(n, s)| (*n, *s))
        .collect();
    let active_load: Vec<(&'static str, f64)> = load_tolerances
        .iter()
        .filter(|(_, s)| **s > 0.0)
        .map(|(n, s)| (*n, *s))
        .collect();
    let (warm, nominal, nominal_onset) = if load.is_none() {
        let warm = closed_loop(&linear(p)?)?;
        let onset = critical_value(p, ParamName::TH, None)?.value;
        let nominal = Nominal {
            running: rhp_count(&warm) > 0,
            onset_t_h_k: onset,
            frequency_hz: dominant(&warm).im / (2.0 * PI),
        };
        (warm, nominal, onset)
    } else {
        let top = leading_pole(p, load)?;
        let onset = critical_value_loaded(p, load, ParamName::TH)?.value;
        let nominal = Nominal {
            running: top.re > tolerance::AXIS_REL * top.norm(),
            onset_t_h_k: onset,
            frequency_hz: top.im.abs() / (2.0 * PI),
        };
        ([top; 4], nominal, onset)
    };
    let run = |range: std::ops::Range<usize>| -> Result<Vec<Sample>, AnalysisError> {
        range
            .map(|i| {
                AnalysisError::unless_stopped(stop)?;
                if load.is_none() {
                    sample(p, &active, seed, i, &warm, nominal_onset)
                } else {
                    sample_loaded(p, load, (&active, &active_load), seed, i)
                }
            })
            .collect()
    };
    // A thread for fewer than 64 samples costs more than it saves.
    let threads = threads.clamp(1, samples.div_ceil(64).max(1));
    let results: Vec<Sample> = if threads == 1 {
        run(0..samples)?
    } else {
        let chunk = samples.div_ceil(threads);
        let run = &run;
        let parts: Vec<Result<Vec<Sample>, AnalysisError>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads)
                .map(|t| s.spawn(move || run(t * chunk..((t + 1) * chunk).min(samples))))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a Monte Carlo sample does not panic"))
                .collect()
        });
        let mut all = Vec::with_capacity(samples);
        for part in parts {
            all.extend(part?);
        }
        all
    };
    let running = results.iter().filter(|s| s.running).count();
    let onsets: Vec<f64> = results.iter().filter_map(|s| s.onset).collect();
    let freqs: Vec<f64> = results
        .iter()
        .filter(|s| s.running)
        .map(|s| s.dominant.im / (2.0 * PI))
        .collect();
    let mut undefined = BTreeMap::new();
    if onsets.is_empty() {
        undefined.insert(
            "onset_t_h_k".to_string(),
            "no sample has an onset T_h in the searched range".to_string(),
        );
    }
    if freqs.is_empty() {
        undefined.insert(
            "frequency_hz".to_string(),
            "no sample runs at its T_h: there is no running frequency".to_string(),
        );
    }
    let cloud = &results[..results.len().min(MAX_CLOUD)];
    let out = MonteCarlo {
        samples,
        seed,
        tolerances: tolerances.clone(),
        running,
        p_running: running as f64 / samples as f64,
        p_running_ci95: wilson(running, samples),
        onset_histogram: histogram(&onsets),
        no_onset: samples - onsets.len(),
        onset_t_h_k: percentiles(onsets),
        frequency_hz: percentiles(freqs),
        poles: PoleCloud {
            re: cloud.iter().map(|s| s.dominant.re).collect(),
            im: cloud.iter().map(|s| s.dominant.im).collect(),
            running: cloud.iter().map(|s| s.running).collect(),
        },
        rejected_draws: results.iter().map(|s| s.refused).sum(),
        nominal,
        undefined,
        load_tolerances: load_tolerances
            .iter()
            .map(|(n, s)| (format!("load.{n}"), *s))
            .collect(),
    };
    if !crate::numeric::finite::Finite::is_finite(&out) {
        return Err(AnalysisError::ill(
            "a Monte Carlo sample produced a non-finite number",
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;

    #[test]
    fn normal_deviates_have_mean_zero_and_variance_one() {
        let mut rng = generator(7, 0);
        let n = 200_000;
        let z: Vec<f64> = (0..n).map(|_| normal(&mut rng)).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance.
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.015, "{var}");
        let beyond = z.iter().filter(|x| x.abs() > 1.959_963_984_540_054).count();
        assert!((beyond as f64 / n as f64 - 0.05).abs() < 0.003, "{beyond}");
    }

    #[test]
    fn the_bracketed_onset_is_the_full_searchs_onset() {
        let p = presets::b10b().params;
        let tol: Vec<(ParamName, f64)> = ParamName::ALL.iter().map(|n| (*n, 0.08)).collect();
        let guess = critical_value(&p, ParamName::TH, None).unwrap().value;
        let mut compared = 0;
        for i in 0..300 {
            let (q, _) = draw(&p, &tol, &mut generator(3, i)).unwrap();
            let fast = onset_near(&q, guess).unwrap();
            let full = critical_value(&q, ParamName::TH, None).unwrap().value;
            match (fast, full) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() <= 1e-6 * b, "sample {i}: {a} against {b}");
                    compared += 1;
                }
                (a, b) => assert_eq!(a, b, "sample {i}"),
            }
        }
        assert!(compared > 250, "{compared}");
    }

    /// Φ(x), the standard normal distribution function.
    fn phi(x: f64) -> f64 {
        0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
    }

    /// P(z ≥ x) for z standard normal truncated at ±`TRUNCATE_SIGMA`.
    fn tail(x: f64) -> f64 {
        let t = phi(-TRUNCATE_SIGMA);
        (phi(-x) - t) / (1.0 - 2.0 * t)
    }

    /// The refusals of `n` samples, each refused with probability `q` (geometric), against
    /// their mean within 5 standard deviations.
    fn refusals_as_expected(refused: usize, n: usize, q: f64) {
        let (mean, var) = (q / (1.0 - q), q / (1.0 - q).powi(2));
        let (want, sd) = (n as f64 * mean, (n as f64 * var).sqrt());
        assert!(
            (refused as f64 - want).abs() < 5.0 * sd,
            "{refused} refused, {want:.1} ± {sd:.1} expected"
        );
    }

    #[test]
    fn draws_are_truncated_at_the_stated_deviation() {
        // Of 100,000 untruncated deviates some 6 would lie beyond ±4.
        let p = presets::b10b().params;
        let mut rng = generator(11, 0);
        let mut widest = 0.0f64;
        for _ in 0..100_000 {
            let (q, refused) = draw(&p, &[(ParamName::KD, 0.2)], &mut rng).unwrap();
            assert_eq!(refused, 0, "1 − 0.2·4 > 0: nothing out of range");
            widest = widest.max(((q.k_d / p.k_d - 1.0) / 0.2).abs());
        }
        assert!(widest <= TRUNCATE_SIGMA, "{widest}");
        assert!(widest > 3.5, "{widest}");
    }

    #[test]
    fn a_value_out_of_its_range_is_drawn_again_and_counted() {
        // k_d·(1 + 0.5 z) ≤ 0 for z ≤ −2: those deviates are refused and drawn again.
        let p = presets::b10b().params;
        let n = 4000;
        let mut rng = generator(12, 0);
        let mut refused = 0;
        for _ in 0..n {
            let (q, r) = draw(&p, &[(ParamName::KD, 0.5)], &mut rng).unwrap();
            assert!(q.k_d > 0.0);
            refused += r;
        }
        refusals_as_expected(refused, n, tail(2.0));
    }

    #[test]
    fn an_invalid_engine_is_drawn_again_and_counted() {
        // The rod area at 0.9 of the displacer's with a 20 % tolerance: a_r·(1 + 0.2 z) ≥ a for
        // z ≥ 1/9/0.2, an engine Params refuses; the set is drawn again.
        let b10b = presets::b10b().params;
        let p = b10b.with(ParamName::AR, 0.9 * b10b.a).unwrap();
        let n = 1000;
        let mut rng = generator(13, 0);
        let mut refused = 0;
        for _ in 0..n {
            let (q, r) = draw(&p, &[(ParamName::AR, 0.2)], &mut rng).unwrap();
            assert!(q.a_r < q.a);
            refused += r;
        }
        refusals_as_expected(refused, n, tail((1.0 / 0.9 - 1.0) / 0.2));
    }

    #[test]
    fn a_seed_draws_the_same_engines_in_every_version() {
        // A saved view's Monte Carlo must give the same numbers when opened later: the first
        // draws of seed 42 (a regression pin: the values this code gave when written).
        let p = presets::b10b().params;
        let tol = [(ParamName::KD, 0.05), (ParamName::BP, 0.1)];
        let got: Vec<(f64, f64)> = (0..3)
            .map(|i| {
                let (q, _) = draw(&p, &tol, &mut generator(42, i)).unwrap();
                (q.k_d, q.b_p)
            })
            .collect();
        let pinned = [
            (590.0289914789286, 0.09886182231021906),
            (637.8514665741206, 0.10277714958762652),
            (571.6328171261326, 0.11371022339684012),
        ];
        assert_eq!(got, pinned);
    }

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        // Hyndman and Fan's type 7 (numpy's default): numpy.percentile([1, 2, 3, 4], q).
        let v = [1.0, 2.0, 3.0, 4.0];
        for (q, want) in [
            (0.05, 1.15),
            (0.5, 2.5),
            (0.95, 3.85),
            (0.0, 1.0),
            (1.0, 4.0),
        ] {
            let got = percentile(&v, q);
            assert!((got - want).abs() < 1e-12, "q {q}: {got}");
        }
        let p = percentiles(vec![4.0, 1.0, 3.0, 2.0]).unwrap();
        assert_eq!((p.count, p.p50), (4, 2.5), "sorted first");
        assert!(percentiles(Vec::new()).is_none());
    }

    #[test]
    fn the_histogram_counts_each_value_in_its_bin() {
        // From 0 to 40 in 40 bins of 1: 0.5 in the first, 10 and 10.5 in the eleventh, 39.9 and
        // the end itself in the last.
        let h = histogram(&[0.0, 0.5, 10.0, 10.5, 39.9, 40.0]).unwrap();
        assert_eq!((h.from_k, h.to_k), (0.0, 40.0));
        let mut want = vec![0; HISTOGRAM_BINS];
        (want[0], want[10], want[39]) = (2, 2, 2);
        assert_eq!(h.counts, want);
        let one = histogram(&[5.0, 5.0]).unwrap();
        assert_eq!((one.from_k, one.to_k, one.counts), (5.0, 5.0, vec![2]));
        assert!(histogram(&[]).is_none());
    }

    #[test]
    fn a_sample_s_pole_and_state_are_the_engine_s() {
        // b10b, and b10b exactly at its onset, where the Routh fast path hands over to the
        // poles (on the axis: not running). A tolerance of 0 draws the engine itself.
        let b10b = presets::b10b().params;
        let onset = critical_value(&b10b, ParamName::TH, None)
            .unwrap()
            .value
            .unwrap();
        let at_onset = b10b.with(ParamName::TH, onset).unwrap();
        assert_eq!(running_by_routh(&at_onset).unwrap(), None);
        for (p, runs) in [(b10b, true), (at_onset, false)] {
            let poles = closed_loop(&Linear::new(&p)).unwrap();
            let s = sample(&p, &[(ParamName::KD, 0.0)], 1, 0, &poles, Some(onset)).unwrap();
            assert_eq!(s.running, runs);
            let lead = dominant(&poles);
            assert!(
                (s.dominant - lead).norm() < 1e-9 * lead.norm(),
                "{}",
                s.dominant
            );
            assert!(s.dominant.im > 0.0);
            assert_eq!(s.refused, 0);
        }
    }

    fn run_on(p: &Params, tolerances: &[(ParamName, f64)], samples: usize) -> MonteCarlo {
        let tol: Tolerances = tolerances.iter().copied().collect();
        monte_carlo_on(p, &tol, samples, 5, &Stop::never(), 1).unwrap()
    }

    #[test]
    fn the_nominal_and_the_figures_are_the_engine_s_where_nothing_varies() {
        // A tolerance of 1e-12 on k_d: every sample is the engine itself to rounding, so each
        // figure is the analysis's, the nominal exactly.
        for preset in presets::all() {
            let p = &preset.params;
            let a = crate::analysis::analyze(p).unwrap();
            let mc = run_on(p, &[(ParamName::KD, 1e-12)], 100);
            let id = preset.id;
            assert_eq!(mc.nominal.running, a.running, "{id}");
            assert_eq!(mc.nominal.onset_t_h_k, a.onset_t_h_k, "{id}");
            assert_eq!(mc.nominal.frequency_hz, a.frequency_hz, "{id}");
            assert_eq!(mc.running, if a.running { 100 } else { 0 }, "{id}");
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-6 * y.abs();
            match (mc.onset_t_h_k, a.onset_t_h_k) {
                (Some(o), Some(t)) => {
                    assert!(close(o.p05, t) && close(o.p95, t), "{id}: {o:?}");
                    assert_eq!((o.count, mc.no_onset), (100, 0), "{id}");
                    let h = mc.onset_histogram.unwrap();
                    assert_eq!(h.counts.iter().sum::<usize>(), 100, "{id}");
                }
                (None, None) => assert_eq!(mc.no_onset, 100, "{id}"),
                other => panic!("{id}: {other:?}"),
            }
            match mc.frequency_hz {
                Some(f) => {
                    assert!(a.running, "{id}");
                    assert!(
                        close(f.p05, a.frequency_hz) && close(f.p95, a.frequency_hz),
                        "{id}"
                    );
                }
                None => {
                    assert!(!a.running, "{id}");
                    assert!(mc.undefined.contains_key("frequency_hz"), "{id}");
                }
            }
        }
    }

    #[test]
    fn a_zero_tolerance_is_the_same_as_none() {
        // b is drawn before b_p and k_d: drawn at 0 it would still use deviates, and shift theirs.
        let p = presets::b10b().params;
        let with = run_on(
            &p,
            &[
                (ParamName::KD, 0.05),
                (ParamName::B, 0.0),
                (ParamName::BP, 0.3),
            ],
            200,
        );
        let without = run_on(&p, &[(ParamName::KD, 0.05), (ParamName::BP, 0.3)], 200);
        assert_eq!(with.poles, without.poles);
        assert_eq!(with.onset_t_h_k, without.onset_t_h_k);
    }

    #[test]
    fn the_wilson_interval_is_the_textbook_one() {
        // 8 of 10: 0.4902 to 0.9433 (Wilson 1927, as in Newcombe 1998's table).
        let (lo, hi) = wilson(8, 10);
        assert!(
            (lo - 0.4902).abs() < 1e-4 && (hi - 0.9433).abs() < 1e-4,
            "{lo} {hi}"
        );
        assert_eq!(wilson(0, 50).0, 0.0);
        assert_eq!(wilson(50, 50).1, 1.0);
    }
}
