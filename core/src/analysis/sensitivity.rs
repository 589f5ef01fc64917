//! Sensitivities: how much the onset temperature, the running frequency, the critical piston
//! friction and the growth rate move with each of the 14 parameters, from exact derivatives of
//! the model's own formulas (forward-mode dual numbers through eqs. (12)-(16)), not differences.
//!
//! For a simple root λ of the characteristic polynomial c(s; p), c(λ(p); p) = 0 gives
//! dλ/dp = −(∂c/∂p)(λ) / c′(λ). For a critical value v* of a parameter v, where the crossing
//! condition C(v, p) vanishes (the Hurwitz determinant Δ3 for a pole pair crossing the axis, the
//! constant coefficient a0 for a real pole through zero), dv*/dp = −(∂C/∂p) / (∂C/∂v).
//!
//! With a load the machine's polynomial is the loaded one (`model::linear::loaded_characteristic`)
//! and the load's fields are differentiated too: ∂c/∂p by central differences of its
//! coefficients in ln p (`tolerance::LOADED_SENSITIVITY_STEP_REL`), and a critical value's by the
//! crossing pole's real part, dv*/dp = −(∂σ/∂p) / (∂σ/∂v).

use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::critical::{CriticalValue, critical_value, critical_value_loaded};
use super::error::AnalysisError;
use super::poles::{closed_loop, dominant, hurwitz_of, leading_pole, linear};
use crate::model::linear::{characteristic_of, loaded_characteristic};
use crate::model::{Field, Load, ParamName, Params};
use crate::numeric::finite::Finite;
use crate::numeric::{C64, Dual, Real, tolerance};

/// Elasticities (∂y/∂p)·(p/y) of one figure, by parameter: dimensionless, "per cent per per cent".
pub type Elasticity = BTreeMap<ParamName, f64>;

/// The three figures' elasticities; each null where its figure is undefined (the reason is in
/// `Sensitivity::undefined` under the same key).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Elasticities {
    #[cfg_attr(feature = "openapi", schema(value_type = Option<BTreeMap<String, f64>>))]
    pub onset_t_h_k: Option<Elasticity>,
    #[cfg_attr(feature = "openapi", schema(value_type = Option<BTreeMap<String, f64>>))]
    pub frequency_hz: Option<Elasticity>,
    #[cfg_attr(feature = "openapi", schema(value_type = Option<BTreeMap<String, f64>>))]
    pub critical_b_p: Option<Elasticity>,
}

/// The figures differentiated, at the parameters given.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Figures {
    /// The onset T_h nearest the current one, K (null: none in the searched range).
    pub onset_t_h_k: Option<f64>,
    /// Frequency of the dominant pole pair, Hz (null: the dominant pole is real).
    pub frequency_hz: Option<f64>,
    /// The critical b_p nearest the current one, N·s/m (null: none in the searched range).
    pub critical_b_p: Option<f64>,
    /// Real part of the dominant pole, 1/s.
    pub growth_rate_per_s: f64,
}

/// Every sensitivity of one parameter set.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Sensitivity {
    pub figures: Figures,
    pub elasticities: Elasticities,
    /// ∂σ/∂ln p = p·∂σ/∂p of the dominant pole's real part σ, 1/s: the change of the growth rate
    /// per unit relative change of each parameter (σ passes through zero, so no elasticity).
    /// Null when the dominant pole is not simple (reason under `growth_rate_per_s`).
    #[cfg_attr(feature = "openapi", schema(value_type = Option<BTreeMap<String, f64>>))]
    pub growth_per_log_param: Option<BTreeMap<ParamName, f64>>,
    /// Why a figure has no sensitivities, by the figure's key.
    pub undefined: BTreeMap<String, String>,
    /// With a load: the same figures' sensitivities to each of its fields (left out without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load: Option<LoadSensitivity>,
}

/// The sensitivities to the load's fields, keyed `load.<field>`, as `Sensitivity` gives them for
/// the parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct LoadSensitivity {
    pub onset_t_h_k: Option<BTreeMap<String, f64>>,
    pub frequency_hz: Option<BTreeMap<String, f64>>,
    pub critical_b_p: Option<BTreeMap<String, f64>>,
    pub growth_per_log_field: Option<BTreeMap<String, f64>>,
}

crate::impl_finite!(LoadSensitivity {
    onset_t_h_k,
    frequency_hz,
    critical_b_p,
    growth_per_log_field
});

crate::impl_finite!(Elasticities {
    onset_t_h_k,
    frequency_hz,
    critical_b_p
});
crate::impl_finite!(Figures {
    onset_t_h_k,
    frequency_hz,
    critical_b_p,
    growth_rate_per_s
});
crate::impl_finite!(Sensitivity {
    figures,
    elasticities,
    growth_per_log_param,
    load
});

/// The parameters as duals, differentiated along `name`.
fn seeded(p: &Params, name: ParamName) -> [Dual; 14] {
    let v = p.array();
    std::array::from_fn(|i| {
        if i == name as usize {
            Dual::var(v[i])
        } else {
            Dual::cst(v[i])
        }
    })
}

/// The characteristic coefficients and their derivatives along each parameter.
fn coefficient_derivatives(p: &Params) -> ([f64; 5], [[f64; 5]; 14]) {
    let c = characteristic_of(&p.array());
    let dc = ParamName::ALL.map(|n| characteristic_of(&seeded(p, n)).map(|x| x.d));
    (c, dc)
}

fn eval(c: &[f64; 5], s: C64) -> C64 {
    c.iter()
        .rev()
        .fold(C64::new(0.0, 0.0), |acc, &k| acc * s + k)
}

/// dλ/dp for each parameter at the simple root λ, or why not.
pub fn root_derivatives(p: &Params, lambda: C64) -> Result<[C64; 14], String> {
    let (c, dc) = coefficient_derivatives(p);
    let mut dpoly = C64::new(0.0, 0.0);
    let mut size = 0.0;
    let mut pw = C64::new(1.0, 0.0);
    for (k, &ck) in c.iter().enumerate().skip(1) {
        dpoly += pw * (k as f64 * ck);
        size += (k as f64 * ck).abs() * pw.norm();
        pw *= lambda;
    }
    if dpoly.norm() <= tolerance::SIMPLE_ROOT_REL * size {
        return Err(format!(
            "the dominant pole {lambda} is a double root of the characteristic polynomial: it moves \
             with the square root of a change, not in proportion"
        ));
    }
    Ok(std::array::from_fn(|i| -eval(&dc[i], lambda) / dpoly))
}

/// The crossing condition at a critical point: Δ3 when the poles on the axis are a pair, a0 when
/// a real pole sits at zero.
fn condition<R: Real>(q: &[R; 14], pair: bool) -> R {
    let c = characteristic_of(q);
    if pair { hurwitz_of(&c) } else { c[0] }
}

/// Elasticities of the critical value of `name` (at `value`), or why they are undefined. The
/// critical value does not depend on the current value of `name` itself (it replaces it): that
/// elasticity is exactly 0.
fn critical_elasticities(p: &Params, name: ParamName, value: f64) -> Result<Elasticity, String> {
    let q = p.with(name, value).map_err(|e| e.to_string())?;
    let poles = closed_loop(&linear(&q).map_err(|e| e.to_string())?).map_err(|e| e.to_string())?;
    let top = dominant(&poles);
    let pair = top.im > tolerance::REAL_ROOT_IMAG_REL * top.norm();
    let along = |n: ParamName| condition(&seeded(&q, n), pair);
    let dv = along(name);
    // The size of the condition's terms: its derivative in ln v against its largest part.
    let c = characteristic_of(&q.array());
    let size = if pair {
        let [a0, a1, a2, a3, a4] = c.map(f64::abs);
        a1 * a2 * a3 + a0 * a3 * a3 + a4 * a1 * a1
    } else {
        c[0].abs() + c[1].abs()
    };
    let transversal = dv.d.abs() * value.abs() > tolerance::TRANSVERSAL_REL * size;
    if !transversal {
        return Err(format!(
            "the poles touch the axis at {name} = {value:.6e} without crossing it: the critical value \
             moves with the square root of a change, not in proportion"
        ));
    }
    Ok(ParamName::ALL
        .into_iter()
        .map(|n| {
            let e = if n == name {
                0.0
            } else {
                -along(n).d / dv.d * q.get(n) / value
            };
            (n, e)
        })
        .collect())
}

/// The sensitivities of `p`'s onset T_h, frequency, critical b_p and growth rate.
pub fn sensitivity(p: &Params) -> Result<Sensitivity, AnalysisError> {
    let poles = closed_loop(&linear(p)?)?;
    let lambda = dominant(&poles);
    let mut undefined = BTreeMap::new();
    let real_pole = lambda.im <= tolerance::REAL_ROOT_IMAG_REL * lambda.norm();
    let frequency = (!real_pole).then(|| lambda.im / (2.0 * PI));
    let (frequency_e, growth) = match root_derivatives(p, lambda) {
        Ok(d) => {
            let values = p.array();
            let growth: BTreeMap<ParamName, f64> = ParamName::ALL
                .into_iter()
                .map(|n| (n, values[n as usize] * d[n as usize].re))
                .collect();
            let freq = frequency.map(|_| {
                ParamName::ALL
                    .into_iter()
                    .map(|n| (n, d[n as usize].im * values[n as usize] / lambda.im))
                    .collect()
            });
            (freq, Some(growth))
        }
        Err(why) => {
            undefined.insert("growth_rate_per_s".to_string(), why.clone());
            undefined.insert("frequency_hz".to_string(), why);
            (None, None)
        }
    };
    if real_pole {
        undefined.insert(
            "frequency_hz".to_string(),
            "the dominant pole is real: the engine does not oscillate, it has no frequency".into(),
        );
    }
    let mut critical = |name: ParamName, key: &str| -> Result<_, AnalysisError> {
        let cv = critical_value(p, name, None)?;
        Ok(with_elasticities(&mut undefined, key, cv, |v| {
            critical_elasticities(p, name, v)
        }))
    };
    let (onset, onset_e) = critical(ParamName::TH, "onset_t_h_k")?;
    let (crit_bp, crit_bp_e) = critical(ParamName::BP, "critical_b_p")?;
    let out = Sensitivity {
        figures: Figures {
            onset_t_h_k: onset,
            frequency_hz: frequency,
            critical_b_p: crit_bp,
            growth_rate_per_s: lambda.re,
        },
        elasticities: Elasticities {
            onset_t_h_k: onset_e,
            frequency_hz: frequency_e,
            critical_b_p: crit_bp_e,
        },
        growth_per_log_param: growth,
        undefined,
        load: None,
    };
    if !out.is_finite() {
        return Err(AnalysisError::ill(
            "a sensitivity is not finite; the parameters span too many orders of magnitude",
        ));
    }
    Ok(out)
}

/// dλ/d ln f of the loaded machine's simple root `lambda` along every parameter and load field
/// (in that order; 0 for a field at zero), from central differences of the loaded polynomial's
/// value at λ; `Err` when λ is not simple.
fn loaded_root_derivatives(
    p: &Params,
    load: &Load,
    lambda: C64,
) -> Result<Vec<(Field, C64)>, String> {
    let c = loaded_characteristic(p, load);
    let slope = c.derivative().eval(lambda);
    // Simple as `tolerance::SIMPLE_ROOT_REL` says: against Σ k·|c_k|·|λ|^(k−1).
    let size: f64 = c
        .coef()
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, ck)| k as f64 * ck.abs() * lambda.norm().powi(k as i32 - 1))
        .sum();
    if slope.norm() <= tolerance::SIMPLE_ROOT_REL * size {
        return Err(
            "the dominant pole is not simple: it moves with the square root of a change".into(),
        );
    }
    let h = tolerance::LOADED_SENSITIVITY_STEP_REL;
    fields_of(load)
        .into_iter()
        .map(|f| {
            let v = f.value(p, load).unwrap_or(0.0);
            if v == 0.0 {
                return Ok((f, C64::new(0.0, 0.0)));
            }
            let at = |x: f64| -> Result<C64, String> {
                let (q, l) = f.apply(p, load, x).map_err(|e| e.to_string())?;
                Ok(loaded_characteristic(&q, &l).eval(lambda))
            };
            let dc = (at(v * (1.0 + h))? - at(v * (1.0 - h))?) / ((1.0 + h).ln() - (1.0 - h).ln());
            Ok((f, -dc / slope))
        })
        .collect()
}

/// Every parameter, then every field the load has (a capacitor left out is none).
fn fields_of(load: &Load) -> Vec<Field> {
    ParamName::ALL
        .into_iter()
        .map(Field::Param)
        .chain(
            load.values()
                .into_iter()
                .filter(|(_, v)| v.is_some())
                .map(|(n, _)| Field::Load(n)),
        )
        .collect()
}

/// One figure's sensitivities, split: the parameters' and the load's fields'.
type Split = (BTreeMap<ParamName, f64>, BTreeMap<String, f64>);

/// Splits a map over fields into the parameters' and the load's.
fn split(all: Vec<(Field, f64)>) -> Split {
    let mut params = BTreeMap::new();
    let mut load = BTreeMap::new();
    for (f, v) in all {
        match f {
            Field::Param(n) => {
                params.insert(n, v);
            }
            Field::Load(_) => {
                load.insert(f.to_string(), v);
            }
        }
    }
    (params, load)
}

/// A critical value with its elasticities, or (noted in `undefined` under `key`) why there is no
/// value or no elasticities of it.
fn with_elasticities<E>(
    undefined: &mut BTreeMap<String, String>,
    key: &str,
    cv: CriticalValue,
    elasticities: impl FnOnce(f64) -> Result<E, String>,
) -> (Option<f64>, Option<E>) {
    let Some(v) = cv.value else {
        let name = cv.param;
        undefined.insert(
            key.to_string(),
            cv.reason
                .unwrap_or_else(|| format!("no critical {name} in the searched range")),
        );
        return (None, None);
    };
    match elasticities(v) {
        Ok(e) => (Some(v), Some(e)),
        Err(why) => {
            undefined.insert(key.to_string(), why);
            (Some(v), None)
        }
    }
}

/// The elasticities of the loaded machine's critical value of `name` (at `value`) to every
/// parameter and load field, through the crossing pole's real part: dv*/dln f = −(∂σ/∂ln f) /
/// (∂σ/∂ln v) (0 for `name` itself, which the critical value replaces).
fn loaded_critical_elasticities(
    p: &Params,
    load: &Load,
    name: ParamName,
    value: f64,
) -> Result<Split, String> {
    let q = p.with(name, value).map_err(|e| e.to_string())?;
    let top = leading_pole(&q, load).map_err(|e| e.to_string())?;
    let crossing = C64::new(top.re, top.im.abs());
    let d = loaded_root_derivatives(&q, load, crossing)?;
    let along = d
        .iter()
        .find(|(f, _)| *f == Field::Param(name))
        .map_or(0.0, |(_, x)| x.re);
    if along.abs() <= tolerance::TRANSVERSAL_REL * crossing.norm().max(1.0) {
        return Err(format!(
            "the poles touch the axis at {name} = {value:.6e} without crossing it: the critical \
             value moves with the square root of a change, not in proportion"
        ));
    }
    Ok(split(
        d.iter()
            .map(|(f, x)| {
                let e = if *f == Field::Param(name) {
                    0.0
                } else {
                    -x.re / along
                };
                (*f, e)
            })
            .collect(),
    ))
}

/// The sensitivities of `p` with `load`: the bare engine's (`sensitivity`) without one.
pub fn sensitivity_loaded(p: &Params, load: &Load) -> Result<Sensitivity, AnalysisError> {
    if load.is_none() {
        return sensitivity(p);
    }
    let z = leading_pole(p, load)?;
    let lambda = C64::new(z.re, z.im.abs());
    let mut undefined = BTreeMap::new();
    let real_pole = lambda.im <= tolerance::REAL_ROOT_IMAG_REL * lambda.norm();
    let frequency = (!real_pole).then(|| lambda.im / (2.0 * PI));
    if real_pole {
        undefined.insert(
            "frequency_hz".to_string(),
            "the dominant pole is real: the engine does not oscillate, it has no frequency".into(),
        );
    }
    let (mut growth, mut freq) = (None, None);
    match loaded_root_derivatives(p, load, lambda) {
        Ok(d) => {
            growth = Some(split(d.iter().map(|(f, x)| (*f, x.re)).collect()));
            if !real_pole {
                freq = Some(split(
                    d.iter().map(|(f, x)| (*f, x.im / lambda.im)).collect(),
                ));
            }
        }
        Err(why) => {
            undefined.insert("growth_rate_per_s".to_string(), why.clone());
            undefined.insert("frequency_hz".to_string(), why);
        }
    }
    let mut critical = |name: ParamName, key: &str| -> Result<_, AnalysisError> {
        let cv = critical_value_loaded(p, load, name)?;
        Ok(with_elasticities(&mut undefined, key, cv, |v| {
            loaded_critical_elasticities(p, load, name, v)
        }))
    };
    let (onset, onset_e) = critical(ParamName::TH, "onset_t_h_k")?;
    let (crit_bp, crit_bp_e) = critical(ParamName::BP, "critical_b_p")?;
    let params = |m: &Option<Split>| m.as_ref().map(|m| m.0.clone());
    let fields = |m: &Option<Split>| m.as_ref().map(|m| m.1.clone());
    let out = Sensitivity {
        figures: Figures {
            onset_t_h_k: onset,
            frequency_hz: frequency,
            critical_b_p: crit_bp,
            growth_rate_per_s: lambda.re,
        },
        elasticities: Elasticities {
            onset_t_h_k: params(&onset_e),
            frequency_hz: params(&freq),
            critical_b_p: params(&crit_bp_e),
        },
        growth_per_log_param: params(&growth),
        undefined,
        load: Some(LoadSensitivity {
            onset_t_h_k: fields(&onset_e),
            frequency_hz: fields(&freq),
            critical_b_p: fields(&crit_bp_e),
            growth_per_log_field: fields(&growth),
        }),
    };
    if !out.is_finite() {
        return Err(AnalysisError::ill(
            "a sensitivity is not finite; the parameters span too many orders of magnitude",
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_map_of_sensitivities_is_finite_only_with_every_value_finite() {
        let mut m = BTreeMap::from([(ParamName::TH, 1.0), (ParamName::BP, -2.5)]);
        assert!(m.is_finite());
        for bad in [f64::NAN, f64::INFINITY] {
            m.insert(ParamName::KD, bad);
            assert!(!m.is_finite(), "{bad}");
        }
    }
}
