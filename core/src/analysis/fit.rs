//! Fitting to measurements: the parameters a user does not know, solved by Levenberg–Marquardt
//! (the `levenberg-marquardt` crate) so that the linear model gives the measured onset
//! temperature, frequency and, optionally, margins — and a plain statement when the targets cannot
//! identify the unknowns (a rank-deficient Jacobian).

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::critical::{critical_value, critical_value_loaded};
use super::error::AnalysisError;
use super::frequency::LoopRoots;
use super::margins::margins;
use super::poles::{closed_loop, dominant, linear, linear_loaded, machine_closed_loop, rhp_count};
use crate::impl_finite;
use crate::model::{FieldError, Load, ParamName, ParamValues, Params};
use crate::numeric::{Stop, tolerance};

/// What was measured. At least one target; each left out is not fitted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct Targets {
    /// The hot-side temperature at which the engine starts, K.
    pub onset_t_h_k: Option<f64>,
    /// The running frequency at the parameters' T_h, Hz.
    pub frequency_hz: Option<f64>,
    /// The headline gain margin, dB (negative while running, as the paper reads it).
    pub gain_margin_db: Option<f64>,
    /// The headline phase margin, degrees.
    pub phase_margin_deg: Option<f64>,
}

/// The four figures a fit can aim at, in the order of `Targets::wanted`: name, label, unit.
pub const TARGETS: [(&str, &str, &str); 4] = [
    ("onset_t_h_k", "Onset T_h", "K"),
    ("frequency_hz", "Frequency", "Hz"),
    ("gain_margin_db", "Gain margin", "dB"),
    ("phase_margin_deg", "Phase margin", "°"),
];

impl Targets {
    fn wanted(&self) -> [Option<f64>; 4] {
        [
            self.onset_t_h_k,
            self.frequency_hz,
            self.gain_margin_db,
            self.phase_margin_deg,
        ]
    }
}

/// One standard deviation of each measured target, in the target's unit: with them the fit also
/// says how sure it is (`Fit::uncertainty`). Each target given needs one; none for a target not
/// given.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct Uncertainties {
    /// K.
    pub onset_t_h_k: Option<f64>,
    /// Hz.
    pub frequency_hz: Option<f64>,
    /// dB.
    pub gain_margin_db: Option<f64>,
    /// Degrees.
    pub phase_margin_deg: Option<f64>,
}

impl Uncertainties {
    fn given(&self) -> [Option<f64>; 4] {
        [
            self.onset_t_h_k,
            self.frequency_hz,
            self.gain_margin_db,
            self.phase_margin_deg,
        ]
    }
}

/// How sure a fit is, from the linearised covariance (JᵀWJ)⁻¹ at the solution, J the Jacobian of
/// the targets against ln(parameter) (the fit's own variables) and W = diag(1/σ²) of the targets'
/// standard deviations. A direction the targets do not see has no bound: each parameter and figure
/// along it is null, with the reason in `unbounded`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct FitUncertainty {
    /// Standard deviation of each fitted parameter in its SI unit: value × sd(ln value), to first
    /// order.
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<String, Option<f64>>))]
    pub sd: BTreeMap<ParamName, Option<f64>>,
    /// Standard deviation of ln(value): the relative uncertainty.
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<String, Option<f64>>))]
    pub sd_ln: BTreeMap<ParamName, Option<f64>>,
    /// 95 % interval, formed where the fit works, in ln(value): value·exp(∓1.96 sd(ln value)),
    /// so it stays positive and is not symmetric.
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<String, Option<Vec<f64>>>))]
    pub ci95: BTreeMap<ParamName, Option<(f64, f64)>>,
    /// Correlations of the fitted ln(values), rows and columns in the order of `fitted`; null
    /// where a parameter is unbounded.
    pub correlation: Vec<Vec<Option<f64>>>,
    /// The four figures of the fitted model, ± 1.96 standard deviations (linearised); null where
    /// a figure is unbounded or does not exist.
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<String, Option<Vec<f64>>>))]
    pub figures_ci95: BTreeMap<String, Option<(f64, f64)>>,
    /// Why a parameter or figure has no bound, by its name.
    pub unbounded: BTreeMap<String, String>,
}
impl_finite!(FitUncertainty {
    sd,
    sd_ln,
    ci95,
    correlation,
    figures_ci95
});

impl crate::numeric::finite::Finite for BTreeMap<ParamName, Option<f64>> {
    fn is_finite(&self) -> bool {
        self.values().all(|v| v.is_finite())
    }
}
impl crate::numeric::finite::Finite for BTreeMap<ParamName, Option<(f64, f64)>> {
    fn is_finite(&self) -> bool {
        self.values().all(|v| v.is_finite())
    }
}
impl crate::numeric::finite::Finite for BTreeMap<String, Option<(f64, f64)>> {
    fn is_finite(&self) -> bool {
        self.values().all(|v| v.is_finite())
    }
}

/// z of a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The covariance of the fitted ln(values) at `fitted` from the targets' standard deviations.
fn uncertainty(
    fitted: &Params,
    load: &Load,
    unknowns: &[ParamName],
    sigma: &[Option<f64>; 4],
    stop: &Stop,
) -> Result<FitUncertainty, AnalysisError> {
    let n = unknowns.len();
    let h = tolerance::FIT_DIFF_STEP;
    let at = |k: usize, d: f64| -> Result<[Option<f64>; 4], AnalysisError> {
        AnalysisError::unless_stopped(stop)?;
        let name = unknowns[k];
        let q = fitted.with(name, fitted.get(name) * d.exp())?;
        figures_loaded(&q, load)
    };
    let f0 = figures_loaded(fitted, load)?;
    // Jacobian of the four figures against ln(value), central differences; None where a figure is
    // missing at either side.
    let mut jac = [[None; MAX_UNKNOWNS]; 4];
    for k in 0..n {
        let (up, down) = (at(k, h)?, at(k, -h)?);
        for (i, row) in jac.iter_mut().enumerate() {
            row[k] = up[i].zip(down[i]).map(|(a, b)| (a - b) / (2.0 * h));
        }
    }
    let rows: Vec<usize> = (0..4).filter(|&i| sigma[i].is_some()).collect();
    let mut jw = DMatrix::zeros(rows.len(), n);
    for (r, &i) in rows.iter().enumerate() {
        for k in 0..n {
            let d = jac[i][k].ok_or_else(|| {
                AnalysisError::ill(format!(
                    "the target {} does not exist next to the fit: its uncertainty cannot be propagated",
                    TARGETS[i].0
                ))
            })?;
            jw[(r, k)] = d / sigma[i].expect("rows have a sigma");
        }
    }
    let info = jw.transpose() * &jw;
    let eig = info.symmetric_eigen();
    let top = eig.eigenvalues.iter().fold(0.0_f64, |m, l| m.max(*l));
    let floor = tolerance::FIT_RANK_REL * tolerance::FIT_RANK_REL * top;
    let mut cov = DMatrix::<f64>::zeros(n, n);
    let mut null = DMatrix::<f64>::zeros(n, n);
    for k in 0..n {
        let v = eig.eigenvectors.column(k);
        let l = eig.eigenvalues[k];
        if l > floor && l > 0.0 {
            cov += v * v.transpose() / l;
        } else {
            null += v * v.transpose();
        }
    }
    let mut unbounded = BTreeMap::new();
    let bounded: Vec<bool> = (0..n)
        .map(|k| null[(k, k)] <= tolerance::FIT_UNBOUNDED_COMPONENT)
        .collect();
    let names: Vec<&str> = unknowns.iter().map(|u| u.as_str()).collect();
    let why = format!(
        "the targets cannot identify all of {}: along a combination of them the targets do not \
         change, so nothing bounds it; fix one of them or add a target",
        names.join(", ")
    );
    let mut sd = BTreeMap::new();
    let mut sd_ln = BTreeMap::new();
    let mut ci95 = BTreeMap::new();
    for (k, name) in unknowns.iter().enumerate() {
        let v = fitted.get(*name);
        if bounded[k] {
            let s = cov[(k, k)].max(0.0).sqrt();
            sd_ln.insert(*name, Some(s));
            sd.insert(*name, Some(v * s));
            ci95.insert(*name, Some((v * (-Z95 * s).exp(), v * (Z95 * s).exp())));
        } else {
            sd_ln.insert(*name, None);
            sd.insert(*name, None);
            ci95.insert(*name, None);
            unbounded.insert(name.as_str().to_string(), why.clone());
        }
    }
    let correlation = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    (bounded[i] && bounded[j]).then(|| {
                        let d = (cov[(i, i)] * cov[(j, j)]).sqrt();
                        if i == j {
                            1.0
                        } else if d > 0.0 {
                            cov[(i, j)] / d
                        } else {
                            0.0
                        }
                    })
                })
                .collect()
        })
        .collect();
    let mut figures_ci95 = BTreeMap::new();
    for i in 0..4 {
        let key = TARGETS[i].0;
        let grad: Option<Vec<f64>> = (0..n).map(|k| jac[i][k]).collect();
        let (Some(f), Some(g)) = (f0[i], grad) else {
            figures_ci95.insert(key.to_string(), None);
            unbounded.insert(
                key.to_string(),
                "the fitted model has no such figure, or it does not exist next to the fit".into(),
            );
            continue;
        };
        let g = DVector::from_vec(g);
        let along_null = (g.transpose() * &null * &g)[(0, 0)];
        let size = g.norm_squared();
        if size > 0.0 && along_null > tolerance::FIT_UNBOUNDED_COMPONENT * size {
            figures_ci95.insert(key.to_string(), None);
            unbounded.insert(key.to_string(), why.clone());
            continue;
        }
        let s = (g.transpose() * &cov * &g)[(0, 0)].max(0.0).sqrt();
        figures_ci95.insert(key.to_string(), Some((f - Z95 * s, f + Z95 * s)));
    }
    Ok(FitUncertainty {
        sd,
        sd_ln,
        ci95,
        correlation,
        figures_ci95,
        unbounded,
    })
}

/// Largest number of unknowns.
pub const MAX_UNKNOWNS: usize = 8;

/// The model's four figures for `p`; each `None` where it does not exist (no onset in range, no
/// crossover).
/// The four figures of the machine `p` drives `load` with (the bare engine's, `figures`, for no
/// load): the onset under load, the loaded machine's frequency and its loop's margins.
pub fn figures_loaded(p: &Params, load: &Load) -> Result<[Option<f64>; 4], AnalysisError> {
    if load.is_none() {
        return figures(p);
    }
    let lin = linear_loaded(p, load)?;
    let poles = machine_closed_loop(&lin)?;
    let running = rhp_count(&poles) > 0;
    let freq = dominant(&poles).im / (2.0 * PI);
    let onset = critical_value_loaded(p, load, ParamName::TH)?.value;
    let m = margins(&lin, &LoopRoots::new(&lin)?, running)?;
    Ok([onset, Some(freq), m.gain_margin_db, m.phase_margin_deg])
}

pub fn figures(p: &Params) -> Result<[Option<f64>; 4], AnalysisError> {
    let lin = linear(p)?;
    let poles = closed_loop(&lin)?;
    let running = rhp_count(&poles) > 0;
    let freq = dominant(&poles).im / (2.0 * PI);
    let onset = critical_value(p, ParamName::TH, None)?.value;
    let m = margins(&lin, &LoopRoots::new(&lin)?, running)?;
    Ok([onset, Some(freq), m.gain_margin_db, m.phase_margin_deg])
}

/// One fitted unknown.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Fitted {
    pub param: ParamName,
    pub start: f64,
    pub value: f64,
}
impl_finite!(Fitted { start, value });

/// One target, as wanted and as the fitted model gives it.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct TargetFit {
    pub target: String,
    pub wanted: f64,
    /// Null when the fitted model has no such figure.
    pub achieved: Option<f64>,
    /// achieved − wanted, in the target's unit.
    pub residual: Option<f64>,
    /// Within `FIT_RESIDUAL_REL`.
    pub met: bool,
}
impl_finite!(TargetFit {
    wanted,
    achieved,
    residual,
    met
});

/// The outcome of a fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Fit {
    pub fitted: Vec<Fitted>,
    /// The whole parameter set with the fitted values.
    pub params: ParamValues,
    pub targets: Vec<TargetFit>,
    /// Every target met.
    pub converged: bool,
    /// The targets determine the unknowns (full column rank of the scaled Jacobian).
    pub identifiable: bool,
    pub rank: usize,
    /// Singular values of the Jacobian of relative residuals against log-parameters, largest first.
    pub singular_values: Vec<f64>,
    /// Where not identifiable: the combination of unknowns (relative changes) the targets cannot see.
    pub unidentified_direction: Vec<(ParamName, f64)>,
    /// The optimizer's own word on how it stopped.
    pub termination: String,
    pub evaluations: usize,
    /// A sentence for the user.
    pub message: String,
    /// How sure the fit is, when the targets' uncertainties were given (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<FitUncertainty>,
}
impl_finite!(Fit {
    fitted,
    targets,
    converged,
    identifiable,
    rank,
    singular_values,
    termination,
    evaluations,
    message,
    uncertainty
});

impl crate::numeric::finite::Finite for (ParamName, f64) {
    fn is_finite(&self) -> bool {
        self.1.is_finite()
    }
}

/// Residual of a figure that does not exist at a trial point: large, so the step is refused.
const MISSING: f64 = 1e3;

struct Problem {
    /// The host's request to stop: an evaluation then fails, and the optimizer ends.
    stop: Stop,
    base: ParamValues,
    /// What the piston drives: the figures are the loaded machine's.
    load: Load,
    unknowns: Vec<ParamName>,
    /// (index into the four figures, wanted value, scale).
    targets: Vec<(usize, f64, f64)>,
    /// ln of each unknown.
    x: DVector<f64>,
    /// ln of each unknown's starting value.
    x0: DVector<f64>,
}

impl Problem {
    fn params_at(&self, x: &DVector<f64>) -> Option<Params> {
        let mut v = self.base;
        for (k, name) in self.unknowns.iter().enumerate() {
            v.set(*name, x[k].exp());
        }
        Params::new(v).ok()
    }

    fn residuals_at(&self, x: &DVector<f64>) -> Option<DVector<f64>> {
        if self.stop.requested() {
            return None;
        }
        let f = self
            .params_at(x)
            .and_then(|p| figures_loaded(&p, &self.load).ok());
        let r = self.targets.iter().map(|&(i, want, scale)| {
            f.and_then(|f| f[i])
                .map_or(MISSING, |got| (got - want) / scale)
        });
        let prior = (x - &self.x0) * tolerance::FIT_PRIOR_WEIGHT;
        Some(DVector::from_iterator(
            self.targets.len() + x.len(),
            r.chain(prior.iter().copied()),
        ))
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.residuals_at(&self.x)
    }

    /// Central differences in ln(parameter).
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let h = tolerance::FIT_DIFF_STEP;
        let mut j = DMatrix::zeros(self.targets.len() + self.x.len(), self.unknowns.len());
        for c in 0..self.unknowns.len() {
            let (mut up, mut down) = (self.x.clone(), self.x.clone());
            up[c] += h;
            down[c] -= h;
            let col = (self.residuals_at(&up)? - self.residuals_at(&down)?) / (2.0 * h);
            j.set_column(c, &col);
        }
        Some(j)
    }
}

/// Reads and checks a fit request, naming every bad field.
fn check(
    p: &Params,
    unknowns: &[ParamName],
    targets: &Targets,
    uncertainties: Option<&Uncertainties>,
) -> Result<(), AnalysisError> {
    let mut bad = Vec::new();
    if let Some(u) = uncertainties {
        for ((name, w), s) in TARGETS
            .iter()
            .map(|t| t.0)
            .zip(targets.wanted())
            .zip(u.given())
        {
            let field = format!("fit.uncertainties.{name}");
            match (w, s) {
                (Some(_), None) => bad.push(FieldError::new(
                    field,
                    f64::NAN,
                    "give a standard deviation for every target, or no uncertainties at all",
                )),
                (None, Some(s)) => bad.push(FieldError::new(
                    field,
                    s,
                    format!("there is no target {name} to be uncertain about"),
                )),
                (Some(_), Some(s)) if !(s.is_finite() && s > 0.0) => bad.push(FieldError::new(
                    field,
                    s,
                    "a standard deviation must be a positive number",
                )),
                _ => {}
            }
        }
    }
    if unknowns.is_empty() || unknowns.len() > MAX_UNKNOWNS {
        bad.push(FieldError::new(
            "fit.unknowns",
            unknowns.len() as f64,
            format!("choose from 1 to {MAX_UNKNOWNS} parameters to fit"),
        ));
    }
    for (k, name) in unknowns.iter().enumerate() {
        if unknowns[..k].contains(name) {
            bad.push(FieldError::new(
                format!("fit.unknowns[{k}]"),
                k as f64,
                format!("{name} is listed twice"),
            ));
        }
        if p.get(*name) <= 0.0 {
            bad.push(FieldError::new(
                format!("params.{name}"),
                p.get(*name),
                "an unknown is fitted in log scale: give it a positive starting value",
            ));
        }
    }
    let wanted = targets.wanted();
    if wanted.iter().all(Option::is_none) {
        bad.push(FieldError::new(
            "fit.targets",
            0.0,
            format!("give at least one of {}", TARGETS.map(|t| t.0).join(", ")),
        ));
    }
    for (name, w) in TARGETS.iter().map(|t| &t.0).zip(wanted) {
        let Some(w) = w else { continue };
        let positive = matches!(*name, "onset_t_h_k" | "frequency_hz");
        if !w.is_finite() {
            bad.push(FieldError::new(
                format!("fit.targets.{name}"),
                w,
                "must be finite",
            ));
        } else if positive && w <= 0.0 {
            bad.push(FieldError::new(
                format!("fit.targets.{name}"),
                w,
                "must be positive",
            ));
        }
    }
    AnalysisError::unless_any(bad)
}

/// Fits `unknowns` of `start` to `targets`.
pub fn fit(
    start: &Params,
    unknowns: &[ParamName],
    targets: &Targets,
) -> Result<Fit, AnalysisError> {
    fit_until(start, unknowns, targets, &Stop::never())
}

/// `fit`, given up once `stop` is requested.
pub fn fit_until(
    start: &Params,
    unknowns: &[ParamName],
    targets: &Targets,
    stop: &Stop,
) -> Result<Fit, AnalysisError> {
    fit_with(start, unknowns, targets, None, stop)
}

/// `fit_until`, and with the targets' standard deviations, how sure the fit is.
pub fn fit_with(
    start: &Params,
    unknowns: &[ParamName],
    targets: &Targets,
    uncertainties: Option<&Uncertainties>,
    stop: &Stop,
) -> Result<Fit, AnalysisError> {
    fit_loaded(start, &Load::None, unknowns, targets, uncertainties, stop)
}

/// `fit_with` for the engine driving `load`: the targets are the loaded machine's figures (the
/// load's fields stay as given).
pub fn fit_loaded(
    start: &Params,
    load: &Load,
    unknowns: &[ParamName],
    targets: &Targets,
    uncertainties: Option<&Uncertainties>,
    stop: &Stop,
) -> Result<Fit, AnalysisError> {
    check(start, unknowns, targets, uncertainties)?;
    let wanted = targets.wanted();
    let targets_ix: Vec<(usize, f64, f64)> = wanted
        .iter()
        .enumerate()
        .filter_map(|(i, w)| {
            w.map(|w| {
                // Temperatures and frequencies relative to themselves; dB and degrees in units
                // of at least one.
                let scale = if i < 2 { w.abs() } else { w.abs().max(1.0) };
                (i, w, scale)
            })
        })
        .collect();
    let x0 = DVector::from_iterator(unknowns.len(), unknowns.iter().map(|n| start.get(*n).ln()));
    let problem = Problem {
        stop: stop.clone(),
        base: start.values(),
        load: *load,
        unknowns: unknowns.to_vec(),
        targets: targets_ix.clone(),
        x: x0.clone(),
        x0,
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(200)
        .minimize(problem);
    AnalysisError::unless_stopped(stop)?;
    let fitted_params = problem
        .params_at(&problem.x)
        .ok_or_else(|| AnalysisError::ill("the fit left the valid parameters"))?;
    let got = figures_loaded(&fitted_params, load)?;

    // Identifiability from the Jacobian at the solution.
    let jac = problem
        .jacobian()
        .ok_or_else(|| AnalysisError::ill("the Jacobian could not be evaluated at the fit"))?;
    let jac = jac.rows(0, targets_ix.len()).into_owned();
    if jac.iter().any(|v| !v.is_finite()) {
        return Err(AnalysisError::ill(
            "the targets' derivatives are not finite at the fit",
        ));
    }
    let (rank, singular, direction) = rank_of(&jac, unknowns);
    let identifiable = rank == unknowns.len();

    let targets_out: Vec<TargetFit> = targets_ix
        .iter()
        .map(|&(i, want, scale)| {
            let achieved = got[i];
            let residual = achieved.map(|a| a - want);
            TargetFit {
                target: TARGETS[i].0.to_string(),
                wanted: want,
                achieved,
                residual,
                met: residual.is_some_and(|r| r.abs() <= tolerance::FIT_RESIDUAL_REL * scale),
            }
        })
        .collect();
    let converged = targets_out.iter().all(|t| t.met);
    let message = message(
        converged,
        identifiable,
        unknowns,
        targets_ix.len(),
        &direction,
    );
    Ok(Fit {
        fitted: unknowns
            .iter()
            .map(|n| Fitted {
                param: *n,
                start: start.get(*n),
                value: fitted_params.get(*n),
            })
            .collect(),
        params: fitted_params.values(),
        targets: targets_out,
        converged,
        identifiable,
        rank,
        singular_values: singular,
        unidentified_direction: direction,
        termination: format!("{:?}", report.termination),
        evaluations: report.number_of_evaluations,
        message,
        uncertainty: uncertainties
            .map(|u| uncertainty(&fitted_params, load, unknowns, &u.given(), stop))
            .transpose()?,
    })
}

/// Numerical rank of the Jacobian (columns: unknowns), its singular values, and the weakest
/// direction when the rank is short.
fn rank_of(jac: &DMatrix<f64>, unknowns: &[ParamName]) -> (usize, Vec<f64>, Vec<(ParamName, f64)>) {
    let n = unknowns.len();
    // JᵀJ is n×n whatever the number of targets: its eigenvectors are J's right singular vectors.
    let jtj = jac.transpose() * jac;
    let eig = jtj.symmetric_eigen();
    let mut pairs: Vec<(f64, usize)> = eig
        .eigenvalues
        .iter()
        .enumerate()
        .map(|(k, l)| (l.max(0.0).sqrt(), k))
        .collect();
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let top = pairs.first().map_or(0.0, |p| p.0);
    let rank = pairs
        .iter()
        .filter(|(s, _)| *s > tolerance::FIT_RANK_REL * top && *s > 0.0)
        .count()
        .min(jac.nrows());
    let direction = if rank < n {
        let k = pairs.last().expect("one unknown at least").1;
        let v: Vec<f64> = eig.eigenvectors.column(k).iter().copied().collect();
        // JᵀJ = 0 (the targets move with no unknown) can leave the eigenvectors undefined; then
        // every direction is one the targets cannot see, the first unknown's alone among them.
        let v = if v.iter().all(|x| x.is_finite()) {
            v
        } else {
            (0..n).map(|i| if i == 0 { 1.0 } else { 0.0 }).collect()
        };
        let sign = if v
            .iter()
            .fold(0.0_f64, |m, x| if x.abs() > m.abs() { *x } else { m })
            < 0.0
        {
            -1.0
        } else {
            1.0
        };
        unknowns
            .iter()
            .zip(v.iter())
            .map(|(n, x)| (*n, sign * x))
            .collect()
    } else {
        Vec::new()
    };
    (rank, pairs.into_iter().map(|p| p.0).collect(), direction)
}

fn message(
    converged: bool,
    identifiable: bool,
    unknowns: &[ParamName],
    n_targets: usize,
    direction: &[(ParamName, f64)],
) -> String {
    let names: Vec<&str> = unknowns.iter().map(|n| n.as_str()).collect();
    let mut m = if converged {
        "Every target is met.".to_string()
    } else {
        "Not every target could be met: see each residual.".to_string()
    };
    if !identifiable {
        let together: Vec<String> = direction
            .iter()
            .filter(|(_, x)| x.abs() > 0.1)
            .map(|(n, x)| format!("{n} {}", if *x > 0.0 { "up" } else { "down" }))
            .collect();
        m.push_str(&format!(
            " The targets cannot identify all of {} ({} unknowns, {} targets): moving {} together \
             leaves the targets unchanged, so the fitted values are one solution of many. Fix one of \
             them or add a target.",
            names.join(", "),
            unknowns.len(),
            n_targets,
            together.join(", "),
        ));
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::finite::Finite;

    #[test]
    fn targets_that_move_with_no_unknown_give_a_finite_direction() {
        // Found by the fuzzer: JᵀJ = 0 left a NaN in the direction (written as null).
        let unknowns = [ParamName::VK0, ParamName::MP];
        let unit = |d: &[(ParamName, f64)]| {
            d.iter().all(|(_, x)| x.is_finite())
                && (d.iter().map(|(_, x)| x * x).sum::<f64>() - 1.0).abs() < 1e-12
        };
        let (rank, singular, direction) = rank_of(&DMatrix::zeros(2, 2), &unknowns);
        assert_eq!(rank, 0);
        assert_eq!(singular, vec![0.0, 0.0]);
        assert!(unit(&direction), "{direction:?}");
        // JᵀJ overflowing to infinity leaves no eigenvector: the first unknown alone.
        let j = DMatrix::from_row_slice(2, 2, &[1e200, 0.0, 0.0, 0.0]);
        let (_, _, direction) = rank_of(&j, &unknowns);
        assert!(unit(&direction), "{direction:?}");
        // One the targets see and one they do not: the direction is the unseen one.
        let j = DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 4.0, 0.0]);
        let (rank, _, direction) = rank_of(&j, &unknowns);
        assert_eq!(rank, 1);
        assert_eq!(direction[0].1.abs(), 0.0);
        assert_eq!(direction[1], (ParamName::MP, 1.0));
    }

    #[test]
    fn the_uncertainty_maps_are_finite_only_with_every_number_finite() {
        let sd = BTreeMap::from([(ParamName::KD, Some(1.0)), (ParamName::BD, None)]);
        assert!(
            sd.is_finite(),
            "a null is an answer, not a non-finite number"
        );
        let ci = BTreeMap::from([(ParamName::KD, Some((1.0, 2.0))), (ParamName::BD, None)]);
        assert!(ci.is_finite());
        let figures = BTreeMap::from([("frequency_hz".to_string(), Some((12.0, 13.0)))]);
        assert!(figures.is_finite());
        for bad in [f64::NAN, f64::INFINITY] {
            let mut sd = sd.clone();
            sd.insert(ParamName::KP, Some(bad));
            assert!(!sd.is_finite(), "{bad}");
            let mut ci = ci.clone();
            ci.insert(ParamName::KP, Some((1.0, bad)));
            assert!(!ci.is_finite(), "{bad}");
            let mut figures = figures.clone();
            figures.insert("onset_t_h_k".to_string(), Some((bad, 1.0)));
            assert!(!figures.is_finite(), "{bad}");
            assert!(!(ParamName::KD, bad).is_finite());
        }
        assert!((ParamName::KD, 618.7).is_finite());
    }

    #[test]
    fn a_zero_deviation_and_too_few_or_too_many_unknowns_are_refused() {
        let p = crate::model::presets::b10b().params;
        let t = Targets {
            frequency_hz: Some(12.8),
            ..Default::default()
        };
        let named =
            |unknowns: &[ParamName], u: Option<&Uncertainties>| match check(&p, unknowns, &t, u) {
                Ok(()) => Vec::new(),
                Err(AnalysisError::Invalid { fields }) => {
                    fields.into_iter().map(|f| f.field).collect()
                }
                Err(e) => panic!("{e}"),
            };
        let zero = Uncertainties {
            frequency_hz: Some(0.0),
            ..Default::default()
        };
        assert_eq!(
            named(&[ParamName::KD], Some(&zero)),
            ["fit.uncertainties.frequency_hz"]
        );
        let tiny = Uncertainties {
            frequency_hz: Some(1e-9),
            ..Default::default()
        };
        assert!(named(&[ParamName::KD], Some(&tiny)).is_empty());
        let eight = &ParamName::ALL[..MAX_UNKNOWNS];
        assert!(named(eight, None).is_empty());
        for unknowns in [&ParamName::ALL[..0], &ParamName::ALL[..MAX_UNKNOWNS + 1]] {
            assert_eq!(
                named(unknowns, None),
                ["fit.unknowns"],
                "{}",
                unknowns.len()
            );
        }
    }

    #[test]
    fn the_rank_counts_singular_values_above_the_relative_floor_and_names_the_weak_direction() {
        use ParamName::{KD, KP};
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        // Singular values 3 and 2e-6·3 (above FIT_RANK_REL of the largest): full rank.
        let j = DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 0.0, 6e-6]);
        let (rank, s, dir) = rank_of(&j, &[KD, KP]);
        assert_eq!(rank, 2);
        assert!(close(s[0], 3.0) && close(s[1], 6e-6), "{s:?}");
        assert!(dir.is_empty());
        // 5e-7·3 is below it: rank 1, the weak direction is k_p's, its largest part positive.
        let j = DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 0.0, -1.5e-6]);
        let (rank, _, dir) = rank_of(&j, &[KD, KP]);
        assert_eq!(rank, 1);
        assert_eq!(dir.len(), 2);
        assert!(
            dir[0].0 == KD && close(dir[0].1, 0.0) && dir[1].0 == KP && close(dir[1].1, 1.0),
            "{dir:?}"
        );
        // One target, two unknowns: the rank is at most the number of rows; the direction along
        // which the target does not change is (1, −1)/√2 with the larger part made positive.
        let j = DMatrix::from_row_slice(1, 2, &[2.0, 2.0]);
        let (rank, _, dir) = rank_of(&j, &[KD, KP]);
        assert_eq!(rank, 1);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (dir[0].1.abs() - h).abs() < 1e-12 && (dir[0].1 + dir[1].1).abs() < 1e-12,
            "{dir:?}"
        );
        assert!(dir.iter().map(|d| d.1).fold(f64::NEG_INFINITY, f64::max) > 0.0);
        // No information at all: rank 0.
        let (rank, _, _) = rank_of(&DMatrix::zeros(1, 2), &[KD, KP]);
        assert_eq!(rank, 0);
    }

    #[test]
    fn the_message_says_whether_every_target_is_met_and_what_moves_together() {
        use ParamName::{KD, KP, TK};
        assert_eq!(message(true, true, &[KD], 1, &[]), "Every target is met.");
        assert_eq!(
            message(false, true, &[KD], 1, &[]),
            "Not every target could be met: see each residual."
        );
        assert_eq!(
            message(
                true,
                false,
                &[KD, KP, TK],
                1,
                &[(KD, 0.7), (KP, -0.7), (TK, 0.05)]
            ),
            "Every target is met. The targets cannot identify all of k_d, k_p, t_k (3 unknowns, \
             1 targets): moving k_d up, k_p down together leaves the targets unchanged, so the \
             fitted values are one solution of many. Fix one of them or add a target."
        );
    }

    #[test]
    fn the_figures_are_the_analysis_s_running_or_stalled() {
        for preset in crate::model::presets::all() {
            let s = crate::analysis::analyze(&preset.params).unwrap();
            let [onset, freq, gm, pm] = figures(&preset.params).unwrap();
            assert_eq!(onset, s.onset_t_h_k, "{}", preset.id);
            assert_eq!(freq, Some(s.frequency_hz), "{}", preset.id);
            assert_eq!(gm, s.margins.gain_margin_db, "{}", preset.id);
            assert_eq!(pm, s.margins.phase_margin_deg, "{}", preset.id);
        }
    }

    fn fit_one(start: &Params, unknown: ParamName, targets: Targets) -> Fit {
        fit_with(start, &[unknown], &targets, None, &Stop::never()).unwrap()
    }

    #[test]
    fn a_zero_margin_is_the_onset() {
        // At the onset the loop passes through −1: both margins are 0. Fitting T_h to either,
        // from 400 K, finds the onset the critical search gives (a margin target's scale is one
        // unit, so a target of 0 divides by nothing).
        let b10b = crate::model::presets::b10b().params;
        let onset = critical_value(&b10b, ParamName::TH, None)
            .unwrap()
            .value
            .unwrap();
        let start = b10b.with(ParamName::TH, 400.0).unwrap();
        for targets in [
            Targets {
                gain_margin_db: Some(0.0),
                ..Default::default()
            },
            Targets {
                phase_margin_deg: Some(0.0),
                ..Default::default()
            },
        ] {
            let f = fit_one(&start, ParamName::TH, targets);
            assert!(f.converged, "{f:#?}");
            // Met to 1e-6 dB or degree: 0.18 dB and 0.07° per kelvin, so within 2e-5 K.
            let t = f.params.t_h;
            assert!((t - onset).abs() < 2e-5, "{t} against {onset}");
        }
    }

    #[test]
    fn targets_that_disagree_are_weighed_relative_to_themselves() {
        // k_d alone cannot give an onset of 360 K and 14 Hz: the fit is the least squares of
        // (T − 360)/360 and (f − 14)/14, so at its answer neither a step of k_d up nor down
        // lowers that sum, and neither target is met.
        let b10b = crate::model::presets::b10b().params;
        let (t_want, f_want) = (360.0, 14.0);
        let targets = Targets {
            onset_t_h_k: Some(t_want),
            frequency_hz: Some(f_want),
            ..Default::default()
        };
        let f = fit_one(&b10b, ParamName::KD, targets);
        assert!(!f.converged && f.targets.iter().all(|t| !t.met), "{f:#?}");
        let sum = |k: f64| {
            let [t, fr, _, _] = figures(&b10b.with(ParamName::KD, k).unwrap()).unwrap();
            ((t.unwrap() - t_want) / t_want).powi(2) + ((fr.unwrap() - f_want) / f_want).powi(2)
        };
        let k = f.params.k_d;
        for step in [1e-3, -1e-3] {
            assert!(sum(k) <= sum(k * f64::exp(step)), "k_d {k}, step {step}");
        }
    }

    #[test]
    fn a_target_is_met_within_its_relative_tolerance() {
        // b10b's own onset and frequency agree with k_d alone only to a few parts in 10⁷: the least
        // squares leave 7e-5 K and 4e-6 Hz, both within 1e-6 of the target, so met.
        let b10b = crate::model::presets::b10b().params;
        let targets = Targets {
            onset_t_h_k: Some(360.0),
            frequency_hz: Some(12.87),
            ..Default::default()
        };
        let f = fit_one(&b10b, ParamName::KD, targets);
        assert!(f.converged, "{f:#?}");
        for t in &f.targets {
            let r = t.residual.unwrap().abs();
            assert!(r <= 1e-6 * t.wanted, "{t:?}");
            assert!(r > 1e-6, "the compromise is visible: {t:?}");
        }
    }
}
