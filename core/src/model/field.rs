//! What a root locus or a search varies: one of the 14 parameters (`t_h`), or a field of the
//! load (`load.load_resistance_ohm`), written in a request exactly so.

use serde::{Deserialize, Deserializer, Serialize};
use std::fmt;

use super::load::{KEYS, Load};
use super::params::{FieldError, InvalidParams, ParamName, Params};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(into = "String")]
pub enum Field {
    Param(ParamName),
    /// One of `load::KEYS` but `kind`.
    Load(&'static str),
}

impl From<ParamName> for Field {
    fn from(n: ParamName) -> Self {
        Field::Param(n)
    }
}

impl Field {
    /// The parameter, if it is one.
    pub fn param(self) -> Option<ParamName> {
        match self {
            Field::Param(n) => Some(n),
            Field::Load(_) => None,
        }
    }

    /// Its value in the machine (`None` for a load field the load does not have).
    pub fn value(self, p: &Params, load: &Load) -> Option<f64> {
        match self {
            Field::Param(n) => Some(p.get(n)),
            Field::Load(name) => load.get(name),
        }
    }

    /// The machine with this field at `v`, checked: a parameter as `Params::with` checks it, a
    /// load field as `Load::with`.
    pub fn apply(self, p: &Params, load: &Load, v: f64) -> Result<(Params, Load), InvalidParams> {
        match self {
            Field::Param(n) => Ok((p.with(n, v)?, *load)),
            Field::Load(name) => Ok((*p, load.with(name, v).map_err(|e| InvalidParams(vec![e]))?)),
        }
    }

    /// Whether the load has this field (a parameter always is one).
    pub fn is_of(self, load: &Load) -> bool {
        match self {
            Field::Param(_) => true,
            Field::Load(name) => load.kind().fields.iter().any(|f| f.name == name),
        }
    }

    /// Its SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Field::Param(n) => n.unit(),
            Field::Load(name) => super::load::KINDS
                .iter()
                .flat_map(|k| k.fields.iter())
                .find(|f| f.name == name)
                .map_or("", |f| f.unit),
        }
    }

    /// The reason a value of this field is refused, from a check's errors (`None` if none names it).
    pub fn reason_in(self, e: &InvalidParams) -> Option<&FieldError> {
        let name = self.to_string();
        e.0.iter().find(|f| f.field == name)
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Field::Param(n) => write!(f, "{}", n.as_str()),
            Field::Load(name) => write!(f, "load.{name}"),
        }
    }
}

impl From<Field> for String {
    fn from(f: Field) -> String {
        f.to_string()
    }
}

impl TryFrom<String> for Field {
    type Error = String;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        if let Some(rest) = s.strip_prefix("load.") {
            return KEYS
                .iter()
                .skip(1)
                .find(|k| **k == rest)
                .map(|k| Field::Load(k))
                .ok_or_else(|| {
                    format!(
                        "unknown load field '{rest}' (known: {})",
                        KEYS[1..].join(", ")
                    )
                });
        }
        s.parse::<ParamName>()
            .map(Field::Param)
            .map_err(|e| format!("{e}, or load.<field>"))
    }
}

// By hand: a derived `Deserialize` would take the `&'static str` for a borrow of the input.
impl<'de> Deserialize<'de> for Field {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Field::try_from(String::deserialize(d)?).map_err(serde::de::Error::custom)
    }
}

/// In the OpenAPI schema a field is a string: a parameter name or `load.<field>`.
#[cfg(feature = "openapi")]
impl utoipa::PartialSchema for Field {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        let names = ParamName::ALL
            .iter()
            .map(|p| p.as_str().to_string())
            .chain(KEYS[1..].iter().map(|k| format!("load.{k}")));
        utoipa::openapi::ObjectBuilder::new()
            .schema_type(utoipa::openapi::Type::String)
            .enum_values(Some(names))
            .description(Some(
                "a parameter name, or a field of the load as load.<field>",
            ))
            .into()
    }
}
#[cfg(feature = "openapi")]
impl utoipa::ToSchema for Field {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_reads_and_writes_as_the_request_names_it() {
        for s in [
            "t_h",
            "b_p",
            "load.load_resistance_ohm",
            "load.b_load",
            "load.capacitance_f",
        ] {
            let f: Field = serde_json::from_value(serde_json::json!(s)).unwrap();
            assert_eq!(serde_json::to_value(f).unwrap(), s);
        }
        for bad in ["load.kind", "load.nothing", "q", "load."] {
            assert!(
                serde_json::from_value::<Field>(serde_json::json!(bad)).is_err(),
                "{bad}"
            );
        }
        let damper = Load::Damper { b_load: 2.0 };
        assert!(Field::Load("b_load").is_of(&damper));
        assert!(!Field::Load("mass_kg").is_of(&damper));
        assert_eq!(Field::Load("b_load").unit(), "N·s/m");
    }

    #[cfg(feature = "openapi")]
    #[test]
    fn the_schema_is_a_string_of_every_parameter_and_load_field() {
        use utoipa::PartialSchema;
        let v = serde_json::to_value(Field::schema()).unwrap();
        assert_eq!(v["type"], "string", "{v}");
        let names: Vec<&str> = v["enum"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap())
            .collect();
        assert_eq!(names.len(), ParamName::ALL.len() + KEYS.len() - 1);
        for n in [
            "t_h",
            "k_d",
            "load.load_resistance_ohm",
            "load.b_load",
            "load.capacitance_f",
        ] {
            assert!(names.contains(&n), "{n}: {names:?}");
        }
        assert!(!names.contains(&"load.kind"));
        assert!(v["description"].as_str().unwrap().contains("load.<field>"));
    }
}
