//! The engine a request is about: a preset and parameter overrides, shared by every request.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;
#[cfg(feature = "openapi")]
use utoipa::openapi::RefOr;
#[cfg(feature = "openapi")]
use utoipa::openapi::schema::{AdditionalProperties, ObjectBuilder, Schema, Type};

use super::error::Problem;
#[cfg(feature = "openapi")]
use crate::model::params::Constraint;
use crate::model::{ParamName, Params, Preset, PresetId};

/// Parameter overrides in SI units by parameter name; any left out comes from the preset.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Overrides(pub BTreeMap<ParamName, f64>);

/// Every parameter with its unit and bound, from the parameter table.
#[cfg(feature = "openapi")]
impl utoipa::PartialSchema for Overrides {
    fn schema() -> RefOr<Schema> {
        let mut o = ObjectBuilder::new()
            .schema_type(Type::Object)
            .description(Some(
                "Parameter overrides in SI units; any parameter left out comes from the preset. \
                 The rod area a_r must stay below the displacer area a.",
            ))
            .additional_properties(Some(AdditionalProperties::<Schema>::FreeForm(false)));
        for name in ParamName::ALL {
            let desc = format!("{}, {}", name.label(), name.unit());
            let prop = ObjectBuilder::new()
                .schema_type(Type::Number)
                .description(Some(desc));
            let prop = match name.constraint() {
                Constraint::Positive => prop.exclusive_minimum(Some(0.0)),
                Constraint::NonNegative => prop.minimum(Some(0.0)),
            };
            o = o.property(name.as_str(), prop);
        }
        o.into()
    }
}

#[cfg(feature = "openapi")]
impl ToSchema for Overrides {}

/// The preset a request started from, as a response names it.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct PresetRef {
    pub id: PresetId,
    pub name: String,
    pub provenance: String,
    /// Measured on the real engine, where known (12.82 Hz for the B-10B).
    pub measured_frequency_hz: Option<f64>,
}

impl From<&Preset> for PresetRef {
    fn from(p: &Preset) -> Self {
        PresetRef {
            id: p.id,
            name: p.name.clone(),
            provenance: p.provenance.to_string(),
            measured_frequency_hz: p.measured_frequency_hz,
        }
    }
}

/// The preset (default b10b) with the overrides applied and validated; every problem goes to
/// `problems`, and the parameters are `None` when there is one.
pub fn resolve(
    preset: Option<PresetId>,
    overrides: &Overrides,
    problems: &mut Vec<Problem>,
) -> (&'static Preset, Option<Params>) {
    let preset = preset.unwrap_or_default().preset();
    let mut values = preset.params.values();
    for (&name, &v) in &overrides.0 {
        values.set(name, v);
    }
    // A hot side not above the cold one is named by the temperature the request set.
    let set = |n| overrides.0.contains_key(&n);
    let sides = if set(ParamName::TK) && !set(ParamName::TH) {
        ParamName::TK
    } else {
        ParamName::TH
    };
    match Params::new_naming(values, sides) {
        Ok(p) => (preset, Some(p)),
        Err(e) => {
            problems.extend(e.0.into_iter().map(Problem::from));
            (preset, None)
        }
    }
}

/// A check of something that depends on the engine (defaults scale with it), run against the
/// parameters or, where those are bad, the preset's, so that every problem is named at once.
pub fn check<T>(
    params: Option<&Params>,
    preset: &Preset,
    problems: &mut Vec<Problem>,
    f: impl FnOnce(&Params) -> Result<T, crate::analysis::AnalysisError>,
) -> Option<T> {
    match f(params.unwrap_or(&preset.params)) {
        Ok(t) => Some(t),
        Err(e) => {
            problems.extend(super::error::problems_of(e, "params"));
            None
        }
    }
}

/// The load checked: its problems go to `problems`, and it is `None` when it has one.
pub fn load(load: crate::model::Load, problems: &mut Vec<Problem>) -> Option<crate::model::Load> {
    let bad = load.problems();
    let ok = bad.is_empty();
    problems.extend(bad.into_iter().map(Problem::from));
    ok.then_some(load)
}

/// The largest seed: the OpenAPI document gives every integer as int64, so a seed is one too.
pub const SEED_MAX: u64 = i64::MAX as u64;

/// A problem for a seed past `SEED_MAX`.
pub fn seed(field: &str, v: Option<u64>, problems: &mut Vec<Problem>) {
    if let Some(s) = v
        && s > SEED_MAX
    {
        problems.push(Problem::new(
            field,
            Value::from(s),
            format!("must be a whole number from 0 to {SEED_MAX}"),
        ));
    }
}

/// A problem for a value of `field` that is not a positive number.
pub fn positive(field: &str, v: Option<f64>, unit: &str, problems: &mut Vec<Problem>) {
    if let Some(y) = v
        && !(y.is_finite() && y > 0.0)
    {
        problems.push(Problem::new(
            field,
            Value::from(y),
            format!("must be a positive number of {unit}"),
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_seed_past_int64_is_named_and_the_largest_is_taken() {
        let mut problems = Vec::new();
        seed("seed", None, &mut problems);
        seed("seed", Some(0), &mut problems);
        seed("seed", Some(9_223_372_036_854_775_807), &mut problems);
        assert!(problems.is_empty(), "{problems:?}");
        seed("seed", Some(9_223_372_036_854_775_808), &mut problems);
        assert_eq!(problems.len(), 1);
        assert_eq!(problems[0].field, "seed");
        assert_eq!(
            problems[0].value,
            Value::from(9_223_372_036_854_775_808_u64)
        );
    }

    #[test]
    fn only_a_finite_number_above_zero_is_positive() {
        let refused = |v: f64| {
            let mut problems = Vec::new();
            positive("a.b", Some(v), "metres", &mut problems);
            problems.len() == 1 && problems[0].field == "a.b"
        };
        for bad in [0.0, -0.0, -1.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            assert!(refused(bad), "{bad}");
        }
        for good in [f64::MIN_POSITIVE, 1e-300, 1.0, f64::MAX] {
            assert!(!refused(good), "{good}");
        }
        let mut problems = Vec::new();
        positive("a.b", None, "metres", &mut problems);
        assert!(problems.is_empty());
    }
}
