//! Gain and phase margins of the open loop, read as the paper reads them for an engine that must be
//! unstable: every crossover, whether scaling the loop gain across it stalls the engine, and the
//! interval of loop-gain scalings over which the engine runs.
//!
//! Crossovers are roots of real polynomials in w², so none is missed between samples:
//! Im L(jw) = 0 ⇔ Im(N(jw)·conj D(jw)) = 0, and |L(jw)| = 1 ⇔ |N(jw)|² − |D(jw)|² = 0.

use serde::Serialize;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::error::AnalysisError;
use super::frequency::{LoopRoots, log_grid};
use crate::impl_finite;
use crate::model::Linear;
use crate::numeric::{C64, Poly};
use crate::numeric::{roots, tolerance};

/// A phase crossover: L(jw) on the negative real axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct PhaseCrossover {
    pub w_rad_s: f64,
    /// −20·log10 |L(jw)|: the loop-gain change in dB that puts a closed-loop pole pair on the axis.
    pub gain_margin_db: f64,
    /// Scaling the loop gain past this crossover (away from 0 dB) leaves no right-half-plane pole.
    pub stabilizing: bool,
}
impl_finite!(PhaseCrossover {
    w_rad_s,
    gain_margin_db,
    stabilizing
});

/// A gain crossover: |L(jw)| = 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct GainCrossover {
    pub w_rad_s: f64,
    /// 180° + arg L(jw), wrapped to (−180°, 180°].
    pub phase_margin_deg: f64,
}
impl_finite!(GainCrossover {
    w_rad_s,
    phase_margin_deg
});

/// An interval of loop-gain scaling in dB; `None` is unbounded (−∞ or +∞ dB).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct GainInterval {
    pub lower_db: Option<f64>,
    pub upper_db: Option<f64>,
    /// Closed-loop right-half-plane poles of 1 + K·L for K in this interval.
    pub rhp_poles: usize,
}
impl_finite!(GainInterval {
    lower_db,
    upper_db,
    rhp_poles
});

#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Margins {
    /// The headline gain margin, dB. For a running engine: the loop-gain reduction that stalls it
    /// (negative, as the paper reads it), or the increase where no reduction does. For a stalled
    /// engine: the increase that starts it, or the reduction where no increase does.
    pub gain_margin_db: Option<f64>,
    /// The headline phase margin, degrees: for a running engine the negative one nearest zero, for a
    /// stalled engine the positive one nearest zero.
    pub phase_margin_deg: Option<f64>,
    /// The loop-gain scalings (dB) over which the engine keeps running; `None` when stalled.
    pub running_gain_interval_db: Option<GainInterval>,
    pub phase_crossovers: Vec<PhaseCrossover>,
    pub gain_crossovers: Vec<GainCrossover>,
    /// Every interval of loop-gain scaling with its right-half-plane pole count, −∞ to +∞ dB.
    pub gain_intervals: Vec<GainInterval>,
    /// min over w of |1 + L(jw)|: the distance of the Nyquist curve from −1.
    pub vector_margin: f64,
    pub vector_margin_w_rad_s: f64,
    /// What could not be determined, when something could not.
    pub note: Option<String>,
}
impl_finite!(Margins {
    gain_margin_db,
    phase_margin_deg,
    running_gain_interval_db,
    phase_crossovers,
    gain_crossovers,
    gain_intervals,
    vector_margin,
    vector_margin_w_rad_s,
    note
});

pub fn margins(lin: &Linear, roots: &LoopRoots, running: bool) -> Result<Margins, AnalysisError> {
    let l = &lin.open_loop;
    // Work in u = w / w0 so that the polynomials' coefficients are of comparable size.
    let (lo, hi) = roots.band();
    let w0 = (lo * hi).sqrt();
    let num = l.num.rescaled(w0);
    let den = l.den.rescaled(w0);
    let (nr, ni) = num.split_jw();
    let (dr, di) = den.split_jw();
    let im_poly = &(&ni * &dr) - &(&nr * &di); // odd in u
    let mag_poly = &(&(&nr * &nr) + &(&ni * &ni)) - &(&(&dr * &dr) + &(&di * &di)); // even in u

    let im_rel = |w: f64| {
        let v = lin.loop_at(w);
        v.im / v.norm()
    };
    let mag_rel = |w: f64| lin.loop_at(w).norm() - 1.0;

    // A root of the polynomials where D(jw) = 0 is an open-loop pole on the axis, not a crossover;
    // a root that does not meet the residual after polishing is not reported either, and says so.
    let mut dropped = 0;
    let mut keep = |residual: f64| {
        let ok = residual.abs() <= tolerance::CROSSOVER_RESIDUAL;
        if !ok {
            dropped += 1;
        }
        ok
    };
    let mut pc_w: Vec<f64> = positive_roots_in_w2(&im_poly, 1)?
        .into_iter()
        .map(|v| polish(&im_rel, w0 * v.sqrt()))
        .filter(|&w| lin.loop_at(w).re < 0.0 && keep(im_rel(w)))
        .collect();
    if l.eval_jw(0.0).re < 0.0 {
        pc_w.push(0.0);
    }
    let mut gc_w: Vec<f64> = positive_roots_in_w2(&mag_poly, 0)?
        .into_iter()
        .map(|v| polish(&mag_rel, w0 * v.sqrt()))
        .filter(|&w| keep(mag_rel(w)))
        .collect();
    let note = if roots.pole_on_axis() {
        Some("an open-loop pole lies on the imaginary axis (an undamped mass-spring): margins next to it are not defined".to_string())
    } else if dropped > 0 {
        Some(format!(
            "{dropped} crossover(s) could not be located to the required accuracy and are not reported"
        ))
    } else {
        None
    };
    for v in [&mut pc_w, &mut gc_w] {
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| {
            (*a - *b).abs() <= tolerance::CROSSOVER_DEDUP_REL * b.abs().max(f64::MIN_POSITIVE)
        });
    }

    // The loop-gain scalings K at which a closed-loop pole pair sits on the axis, and the
    // right-half-plane count of D + K·N between them.
    let mut ks: Vec<f64> = pc_w.iter().map(|&w| 1.0 / lin.loop_at(w).norm()).collect();
    ks.sort_by(f64::total_cmp);
    ks.dedup_by(|a, b| (*a - *b).abs() <= tolerance::GAIN_DEDUP_REL * b.abs());
    let count = |k: f64| -> Result<usize, AnalysisError> {
        (&l.den + &l.num.scale(k))
            .rescaled(w0)
            .rhp_roots()
            .ok_or_else(|| AnalysisError::ill("the roots of 1 + K·L did not converge"))
    };
    let db = |k: f64| 20.0 * k.log10();
    let mut intervals = Vec::with_capacity(ks.len() + 1);
    for i in 0..=ks.len() {
        let lower = if i == 0 { None } else { Some(ks[i - 1]) };
        let upper = ks.get(i).copied();
        let probe = match (lower, upper) {
            (None, None) => 1.0,
            (None, Some(u)) => u / 10.0,
            (Some(l), None) => l * 10.0,
            (Some(l), Some(u)) => (l * u).sqrt(),
        };
        intervals.push(GainInterval {
            lower_db: lower.map(db),
            upper_db: upper.map(db),
            rhp_poles: count(probe)?,
        });
    }
    // The interval holding K = 1 (0 dB), and its unions with neighbours of the same running state.
    let contains_unity = |g: &GainInterval| {
        g.lower_db.is_none_or(|l| l < 0.0) && g.upper_db.is_none_or(|u| u >= 0.0)
    };
    let here = intervals.iter().position(contains_unity).unwrap_or(0);
    let same = |g: &GainInterval| (g.rhp_poles > 0) == running;
    let mut a = here;
    while a > 0 && same(&intervals[a - 1]) {
        a -= 1;
    }
    let mut b = here;
    while b + 1 < intervals.len() && same(&intervals[b + 1]) {
        b += 1;
    }
    let around = GainInterval {
        lower_db: intervals[a].lower_db,
        upper_db: intervals[b].upper_db,
        rhp_poles: intervals[here].rhp_poles,
    };

    let phase_crossovers: Vec<PhaseCrossover> = pc_w
        .iter()
        .map(|&w| {
            let k = 1.0 / lin.loop_at(w).norm();
            let gm = -20.0 * lin.loop_at(w).norm().log10();
            // The interval on the far side of this crossover from K = 1.
            let far = if k >= 1.0 {
                intervals.iter().find(|g| {
                    g.lower_db
                        .is_some_and(|l| (l - db(k)).abs() < tolerance::INTERVAL_MATCH_DB)
                })
            } else {
                intervals.iter().find(|g| {
                    g.upper_db
                        .is_some_and(|u| (u - db(k)).abs() < tolerance::INTERVAL_MATCH_DB)
                })
            };
            PhaseCrossover {
                w_rad_s: w,
                gain_margin_db: gm,
                stabilizing: far.is_some_and(|g| g.rhp_poles == 0),
            }
        })
        .collect();

    let gain_crossovers: Vec<GainCrossover> = gc_w
        .iter()
        .map(|&w| GainCrossover {
            w_rad_s: w,
            phase_margin_deg: wrap_deg(lin.loop_at(w).arg().to_degrees() + 180.0),
        })
        .collect();

    let (toward, away) = if running {
        (around.lower_db, around.upper_db)
    } else {
        (around.upper_db, around.lower_db)
    };
    let gain_margin_db = toward.or(away);
    let phase_margin_deg = headline_phase(&gain_crossovers, running);
    let seeds: Vec<f64> = pc_w.iter().chain(&gc_w).copied().collect();
    let (vector_margin, vector_margin_w_rad_s) = vector_margin(lin, (lo, hi), &seeds);

    Ok(Margins {
        gain_margin_db,
        phase_margin_deg,
        running_gain_interval_db: running.then_some(around),
        phase_crossovers,
        gain_crossovers,
        gain_intervals: intervals,
        vector_margin,
        vector_margin_w_rad_s,
        note,
    })
}

/// The real positive roots v of p(u) written in v = u² (`parity` 1: p is odd, divide by u first).
fn positive_roots_in_w2(p: &Poly, parity: usize) -> Result<Vec<f64>, AnalysisError> {
    let c: Vec<f64> = p.coef().iter().skip(parity).step_by(2).copied().collect();
    let q = Poly::new(c);
    if q.is_zero() || q.degree() == 0 {
        return Ok(Vec::new());
    }
    let r = q
        .roots()
        .ok_or_else(|| AnalysisError::ill("the crossover polynomial's roots did not converge"))?;
    Ok(r.into_iter()
        .filter(|z| z.re > 0.0 && z.im.abs() <= tolerance::REAL_ROOT_IMAG_REL * z.norm())
        .map(|z| z.re)
        .collect())
}

/// Brent's method on f in a narrow bracket around a root estimate, when f changes sign there.
fn polish(f: &dyn Fn(f64) -> f64, w: f64) -> f64 {
    for rel in tolerance::POLISH_BRACKETS_REL {
        let (a, b) = (w * (1.0 - rel), w * (1.0 + rel));
        if f(a) * f(b) < 0.0
            && let Some(r) = roots::brent(f, a, b, w)
        {
            return r;
        }
    }
    w
}

/// Wraps degrees to (−180, 180].
pub fn wrap_deg(d: f64) -> f64 {
    let r = d - 360.0 * (d / 360.0).round();
    if r <= -180.0 { r + 360.0 } else { r }
}

fn headline_phase(gc: &[GainCrossover], running: bool) -> Option<f64> {
    let wanted = |pm: f64| if running { pm < 0.0 } else { pm > 0.0 };
    let nearest = |it: &mut dyn Iterator<Item = f64>| it.min_by(|a, b| a.abs().total_cmp(&b.abs()));
    nearest(&mut gc.iter().map(|g| g.phase_margin_deg).filter(|&p| wanted(p)))
        .or_else(|| nearest(&mut gc.iter().map(|g| g.phase_margin_deg)))
}

/// min |1 + L(jw)|: the smallest sample of a dense grid, refined by golden-section search between
/// its neighbours (in log w); and the same around each crossover in `seeds`, where the curve passes
/// closest to −1 and a sharp resonance's dip can fall between the grid's samples.
fn vector_margin(lin: &Linear, band: (f64, f64), seeds: &[f64]) -> (f64, f64) {
    let dist = |w: f64| (C64::new(1.0, 0.0) + lin.loop_at(w)).norm();
    let grid = log_grid(band, tolerance::VECTOR_MARGIN_GRID);
    let (i, _) = grid
        .iter()
        .map(|&w| dist(w))
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("grid is never empty");
    // Golden-section search for the minimum of dist on [e^a, e^b].
    let refine = |(mut a, mut b): (f64, f64)| {
        let g = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..tolerance::VECTOR_MARGIN_ITER {
            let c = b - g * (b - a);
            let d = a + g * (b - a);
            if dist(c.exp()) < dist(d.exp()) {
                b = d;
            } else {
                a = c;
            }
        }
        let w = (0.5 * (a + b)).exp();
        (dist(w), w)
    };
    let step = (grid[1] / grid[0]).ln();
    // Around a crossover only a minimum inside the bracket counts (one at its end is a slope).
    let around_seeds = seeds.iter().filter(|&&w| w > 0.0).filter_map(|&w| {
        let (lo, hi) = (w.ln() - step, w.ln() + step);
        let (d, at) = refine((lo, hi));
        let inside = at.ln() > lo + 1e-3 * step && at.ln() < hi - 1e-3 * step;
        inside.then_some((d, at))
    });
    let around_grid = refine((
        grid[i.saturating_sub(1)].ln(),
        grid[(i + 1).min(grid.len() - 1)].ln(),
    ));
    let at_zero = (dist(0.0), 0.0);
    std::iter::once(around_grid)
        .chain(around_seeds)
        .chain(std::iter::once(at_zero))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .expect("never empty")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_wrap_into_the_half_open_interval() {
        assert_eq!(wrap_deg(180.0), 180.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert!((wrap_deg(-17.0 - 360.0) + 17.0).abs() < 1e-12);
        assert!((wrap_deg(541.0) - 181.0 + 360.0).abs() < 1e-12);
    }
}
