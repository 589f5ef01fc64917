//! The operating summary: everything the paper reports for one parameter set, in one struct, and
//! the redraw bundle the dashboard asks for on every slider move.

use serde::Serialize;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::critical::{Critical, critical_values_loaded};
use super::error::AnalysisError;
use super::frequency::{Bode, LoopRoots, Nyquist, bode, nyquist};
use super::locus::{Locus, Sweep, locus};
use super::margins::{Margins, margins};
use super::poles::{Pole, dominant, linear_loaded, machine_closed_loop, marginal, rhp_count};
use crate::impl_finite;
use crate::model::linear::Coefficients;
use crate::model::{Load, ParamName, Params};
use crate::numeric::finite::Finite;
use crate::numeric::tolerance;

#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Summary {
    /// Right-half-plane poles: the engine runs (the linear model's oscillation grows until the real
    /// device's limits bound it).
    pub running: bool,
    /// A pole sits on the imaginary axis to within the axis tolerance: exactly at a critical value.
    pub marginal: bool,
    pub rhp_poles: usize,
    /// Frequency of the dominant pole pair, Hz (of the growing oscillation if running, of the
    /// least-damped decaying one if stalled).
    pub frequency_hz: f64,
    pub w_rad_s: f64,
    /// Real part of the dominant pole, 1/s: positive while running.
    pub growth_rate_per_s: f64,
    /// The hot-side temperature above (or below) which the engine runs, K.
    pub onset_t_h_k: Option<f64>,
    /// Dominant first.
    pub poles: Vec<Pole>,
    pub margins: Margins,
    /// The count and, in a redraw, the curve (left out of a bare summary).
    pub nyquist: Nyquist,
    pub critical: Critical,
    /// Eqs. (12), (13).
    pub coefficients: Coefficients,
}
impl_finite!(Summary {
    running,
    marginal,
    rhp_poles,
    frequency_hz,
    w_rad_s,
    growth_rate_per_s,
    onset_t_h_k,
    poles,
    margins,
    nyquist,
    critical,
    coefficients
});

impl Finite for Coefficients {
    fn is_finite(&self) -> bool {
        [
            self.c1_pa_per_m3,
            self.c2_pa_per_m3,
            self.dp_dx_pa_per_m,
            self.dp_dy_pa_per_m,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

/// Everything one redraw of the dashboard shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    #[serde(flatten)]
    pub summary: Summary,
    pub params: Params,
    pub bode: Bode,
    pub loci: Vec<Locus>,
}

/// The operating summary (with the Nyquist curve) and the Bode data of one parameter set.
pub fn summarize(p: &Params, bode_points: usize) -> Result<(Summary, Bode), AnalysisError> {
    summarize_loaded(p, &Load::None, bode_points)
}

/// The same of the machine with its load: every figure of the loaded machine — its poles (the
/// load's included), the open loop with the load inside the piston block, the critical values
/// with the load on.
pub fn summarize_loaded(
    p: &Params,
    load: &Load,
    bode_points: usize,
) -> Result<(Summary, Bode), AnalysisError> {
    let lin = linear_loaded(p, load)?;
    let poles = machine_closed_loop(&lin)?;
    let rhp_poles = rhp_count(&poles);
    let running = rhp_poles > 0;
    let dom = dominant(&poles);
    let roots = LoopRoots::new(&lin)?;
    let margins = margins(&lin, &roots, running)?;
    let nyq = nyquist(&lin, &roots, &poles, tolerance::NYQUIST_POINTS);
    let bode = bode(&lin, &roots, bode_points);
    let critical = critical_values_loaded(p, load)?;
    let summary = Summary {
        running,
        marginal: marginal(&poles),
        rhp_poles,
        frequency_hz: dom.im / (2.0 * std::f64::consts::PI),
        w_rad_s: dom.im,
        growth_rate_per_s: dom.re,
        onset_t_h_k: critical.t_h,
        poles: poles.iter().map(|&z| Pole::new(z)).collect(),
        margins,
        nyquist: nyq,
        critical,
        coefficients: lin.coefficients(),
    };
    if !(summary.is_finite() && bode.is_finite()) {
        return Err(AnalysisError::ill(
            "the analysis produced a non-finite number; the parameters span too many orders of magnitude",
        ));
    }
    Ok((summary, bode))
}

/// The summary alone: the Nyquist count without its curve.
pub fn analyze(p: &Params) -> Result<Summary, AnalysisError> {
    let (mut s, _) = summarize(p, 2)?;
    s.nyquist.w_rad_s.clear();
    s.nyquist.re.clear();
    s.nyquist.im.clear();
    Ok(s)
}

/// The three loci the dashboard offers first, T_h, b and b_p, each over its shown range.
pub fn default_loci(p: &Params, points: usize) -> Vec<Sweep> {
    [ParamName::TH, ParamName::B, ParamName::BP]
        .into_iter()
        .map(|name| Sweep::shown(p, name, points))
        .collect()
}

/// The full redraw bundle: summary, Bode, Nyquist and the requested loci.
pub fn redraw(p: &Params, loci: &[Sweep], bode_points: usize) -> Result<Analysis, AnalysisError> {
    let (summary, bode) = summarize(p, bode_points)?;
    let loci = loci
        .iter()
        .map(|r| locus(p, r))
        .collect::<Result<Vec<_>, _>>()?;
    if !loci.is_finite() {
        return Err(AnalysisError::ill(
            "the root locus produced a non-finite pole",
        ));
    }
    Ok(Analysis {
        summary,
        params: *p,
        bode,
        loci,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Linear, presets};

    #[test]
    fn a_summary_is_finite_only_with_every_coefficient_finite() {
        let p = presets::b10b().params;
        let c = Linear::new(&p).coefficients();
        assert!(c.is_finite());
        for k in 0..4 {
            let mut bad = c;
            let v = [
                &mut bad.c1_pa_per_m3,
                &mut bad.c2_pa_per_m3,
                &mut bad.dp_dx_pa_per_m,
                &mut bad.dp_dy_pa_per_m,
            ];
            *v.into_iter().nth(k).unwrap() = f64::NAN;
            assert!(!bad.is_finite(), "coefficient {k}");
            let mut s = crate::analysis::analyze(&p).unwrap();
            s.coefficients = bad;
            assert!(!s.is_finite(), "coefficient {k} in the summary");
        }
    }
}
