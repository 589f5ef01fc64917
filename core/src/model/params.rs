//! The engine's 14 parameters (SI units) and their validation.
//!
//! `ParamValues` is plain data as a user sends it; `Params` is the validated form every model and
//! analysis function takes. Once a `Params` exists it is valid.

use serde::{Deserialize, Serialize, Serializer};
use std::fmt;
use std::ops::Deref;
use std::str::FromStr;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

/// The 14 parameters of eqs. (5), (6), (12), (13), in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct ParamValues {
    /// Displacer area A, m².
    pub a: f64,
    /// Displacer rod area A_r, m².
    pub a_r: f64,
    /// Damping between displacer rod and piston, N·s/m.
    pub b: f64,
    /// Damping between displacer and wall, N·s/m.
    pub b_d: f64,
    /// Damping between piston and wall, N·s/m.
    pub b_p: f64,
    /// Displacer spring constant, N/m.
    pub k_d: f64,
    /// Piston spring constant, N/m.
    pub k_p: f64,
    /// Displacer mass, kg.
    pub m_d: f64,
    /// Piston mass, kg.
    pub m_p: f64,
    /// Mean (initial) working-gas pressure P_0, Pa.
    pub p0: f64,
    /// Hot-side temperature T_h, K.
    pub t_h: f64,
    /// Cold-side temperature T_k, K.
    pub t_k: f64,
    /// Hot-side volume at equilibrium V_h0, m³.
    pub v_h0: f64,
    /// Cold-side volume at equilibrium V_k0, m³.
    pub v_k0: f64,
}

/// What a parameter must satisfy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Constraint {
    /// Strictly positive (masses, areas, volumes, pressure, temperatures).
    Positive,
    /// Zero or positive (dampings, stiffnesses).
    NonNegative,
}

/// A parameter's name, exactly as in the API and the CLI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(into = "&'static str", try_from = "String")]
pub enum ParamName {
    A,
    AR,
    B,
    BD,
    BP,
    KD,
    KP,
    MD,
    MP,
    P0,
    TH,
    TK,
    VH0,
    VK0,
}

/// One row of the parameter table: everything the library and the page know about a parameter
/// besides its value.
struct Row {
    name: ParamName,
    key: &'static str,
    /// The symbol as the paper writes it.
    symbol: &'static str,
    /// SI unit: the API's and the model's.
    unit: &'static str,
    constraint: Constraint,
    label: &'static str,
    /// The unit the page shows it in, and the factor from SI to that unit.
    display_unit: &'static str,
    display_scale: f64,
}

/// Every parameter, in `ParamName::ALL` order.
const TABLE: [Row; 14] = {
    use Constraint::*;
    use ParamName::*;
    const fn row(
        name: ParamName,
        key: &'static str,
        symbol: &'static str,
        unit: &'static str,
        constraint: Constraint,
        label: &'static str,
        display: (&'static str, f64),
    ) -> Row {
        Row {
            name,
            key,
            symbol,
            unit,
            constraint,
            label,
            display_unit: display.0,
            display_scale: display.1,
        }
    }
    [
        row(A, "a", "A", "m²", Positive, "Displacer area", ("cm²", 1e4)),
        row(
            AR,
            "a_r",
            "A_r",
            "m²",
            Positive,
            "Displacer rod area",
            ("cm²", 1e4),
        ),
        row(
            B,
            "b",
            "b",
            "N·s/m",
            NonNegative,
            "Rod–piston damping",
            ("N·s/m", 1.0),
        ),
        row(
            BD,
            "b_d",
            "b_d",
            "N·s/m",
            NonNegative,
            "Displacer–wall damping",
            ("N·s/m", 1.0),
        ),
        row(
            BP,
            "b_p",
            "b_p",
            "N·s/m",
            NonNegative,
            "Piston–wall damping",
            ("N·s/m", 1.0),
        ),
        row(
            KD,
            "k_d",
            "k_d",
            "N/m",
            NonNegative,
            "Displacer spring constant",
            ("N/m", 1.0),
        ),
        row(
            KP,
            "k_p",
            "k_p",
            "N/m",
            NonNegative,
            "Piston spring constant",
            ("N/m", 1.0),
        ),
        row(
            MD,
            "m_d",
            "m_d",
            "kg",
            Positive,
            "Displacer mass",
            ("g", 1e3),
        ),
        row(MP, "m_p", "m_p", "kg", Positive, "Piston mass", ("g", 1e3)),
        row(
            P0,
            "p0",
            "P_0",
            "Pa",
            Positive,
            "Mean working-gas pressure",
            ("kPa", 1e-3),
        ),
        row(
            TH,
            "t_h",
            "T_h",
            "K",
            Positive,
            "Hot-side temperature",
            ("K", 1.0),
        ),
        row(
            TK,
            "t_k",
            "T_k",
            "K",
            Positive,
            "Cold-side temperature",
            ("K", 1.0),
        ),
        row(
            VH0,
            "v_h0",
            "V_h0",
            "m³",
            Positive,
            "Hot-side volume at equilibrium",
            ("cm³", 1e6),
        ),
        row(
            VK0,
            "v_k0",
            "V_k0",
            "m³",
            Positive,
            "Cold-side volume at equilibrium",
            ("cm³", 1e6),
        ),
    ]
};

impl ParamName {
    pub const ALL: [ParamName; 14] = {
        let mut all = [ParamName::A; 14];
        let mut i = 0;
        while i < 14 {
            all[i] = TABLE[i].name;
            i += 1;
        }
        all
    };

    fn row(self) -> &'static Row {
        &TABLE[self as usize]
    }

    pub fn as_str(self) -> &'static str {
        self.row().key
    }

    /// The symbol as the paper writes it (T_h, A_r, P_0).
    pub fn symbol(self) -> &'static str {
        self.row().symbol
    }

    /// SI unit.
    pub fn unit(self) -> &'static str {
        self.row().unit
    }

    pub fn constraint(self) -> Constraint {
        self.row().constraint
    }

    /// What it is, in a few words, with its symbol: "Hot-side temperature T_h".
    pub fn label(self) -> String {
        format!("{} {}", self.row().label, self.row().symbol)
    }

    /// The unit the page shows it in and the factor from SI to that unit (cm² and 1e4 for an area).
    pub fn display(self) -> (&'static str, f64) {
        (self.row().display_unit, self.row().display_scale)
    }

    /// Dampings and stiffnesses: a sweep of these starts at zero.
    pub fn may_be_zero(self) -> bool {
        self.constraint() == Constraint::NonNegative
    }
}

impl fmt::Display for ParamName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An unknown parameter name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownParam(pub String);

impl fmt::Display for UnknownParam {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = ParamName::ALL.iter().map(|p| p.as_str()).collect();
        write!(
            f,
            "unknown parameter '{}' (known: {})",
            self.0,
            names.join(", ")
        )
    }
}

impl std::error::Error for UnknownParam {}

/// In the OpenAPI schema a parameter name is a string from the fixed list.
#[cfg(feature = "openapi")]
impl utoipa::PartialSchema for ParamName {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        utoipa::openapi::ObjectBuilder::new()
            .schema_type(utoipa::openapi::Type::String)
            .enum_values(Some(ParamName::ALL.iter().map(|p| p.as_str())))
            .description(Some("a parameter name"))
            .into()
    }
}

#[cfg(feature = "openapi")]
impl utoipa::ToSchema for ParamName {}

impl From<ParamName> for &'static str {
    fn from(p: ParamName) -> Self {
        p.as_str()
    }
}

impl TryFrom<String> for ParamName {
    type Error = UnknownParam;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

impl FromStr for ParamName {
    type Err = UnknownParam;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TABLE
            .iter()
            .find(|row| row.key == s)
            .map(|row| row.name)
            .ok_or_else(|| UnknownParam(s.to_string()))
    }
}

impl ParamValues {
    /// Every value, in `ParamName::ALL` order (index `name as usize`).
    pub fn array(&self) -> [f64; 14] {
        // In the order of the enum (the table's), which `params_array_is_in_table_order` checks.
        [
            self.a, self.a_r, self.b, self.b_d, self.b_p, self.k_d, self.k_p, self.m_d, self.m_p,
            self.p0, self.t_h, self.t_k, self.v_h0, self.v_k0,
        ]
    }

    pub fn get(&self, name: ParamName) -> f64 {
        let mut copy = *self;
        *copy.slot_mut(name)
    }

    pub fn set(&mut self, name: ParamName, value: f64) {
        *self.slot_mut(name) = value;
    }

    fn slot_mut(&mut self, name: ParamName) -> &mut f64 {
        use ParamName::*;
        match name {
            A => &mut self.a,
            AR => &mut self.a_r,
            B => &mut self.b,
            BD => &mut self.b_d,
            BP => &mut self.b_p,
            KD => &mut self.k_d,
            KP => &mut self.k_p,
            MD => &mut self.m_d,
            MP => &mut self.m_p,
            P0 => &mut self.p0,
            TH => &mut self.t_h,
            TK => &mut self.t_k,
            VH0 => &mut self.v_h0,
            VK0 => &mut self.v_k0,
        }
    }

    /// Every problem at once, each naming the field, its value and the reason; a hot side not
    /// hotter than the cold side is named as `t_h`.
    pub fn problems(&self) -> Vec<FieldError> {
        self.problems_naming(ParamName::TH)
    }

    /// Every problem at once, a hot side not hotter than the cold side named as `sides` (t_h, or
    /// t_k where that is the temperature a request set).
    pub fn problems_naming(&self, sides: ParamName) -> Vec<FieldError> {
        let mut out: Vec<FieldError> = ParamName::ALL
            .into_iter()
            .filter_map(|name| self.problem(name))
            .collect();
        out.extend(self.rod_problem());
        out.extend(self.sides_problem(sides));
        out.sort_by_key(|e| e.field.parse::<ParamName>().ok());
        out
    }

    /// What is wrong with `name`'s value on its own, if anything.
    fn problem(&self, name: ParamName) -> Option<FieldError> {
        let v = self.get(name);
        let reason = if !v.is_finite() {
            "must be a finite number"
        } else {
            match name.constraint() {
                Constraint::Positive if v <= 0.0 => "must be greater than 0",
                Constraint::NonNegative if v < 0.0 => "must not be negative",
                _ => return None,
            }
        };
        Some(FieldError::new(name.as_str(), v, reason))
    }

    /// The rod area against the displacer's: one of the two checks across fields.
    fn rod_problem(&self) -> Option<FieldError> {
        (self.a.is_finite() && self.a_r.is_finite() && self.a_r >= self.a && self.a_r > 0.0).then(
            || {
                FieldError::new(
                    "a_r",
                    self.a_r,
                    format!(
                        "the rod area must be smaller than the displacer area a = {}",
                        self.a
                    ),
                )
            },
        )
    }
    /// The model's domain: heat flows from the hot side to the cold one, so T_h must be above
    /// T_k (eq. (12)'s gain (T_h − T_k) changes sign otherwise). Named as `name`, t_h or t_k.
    fn sides_problem(&self, name: ParamName) -> Option<FieldError> {
        let (t_h, t_k) = (self.t_h, self.t_k);
        let checkable = t_h.is_finite() && t_k.is_finite() && t_h > 0.0 && t_k > 0.0;
        (checkable && t_h <= t_k).then(|| {
            if name == ParamName::TK {
                FieldError::new(
                    "t_k",
                    t_k,
                    format!("the cold side must be colder than the hot side T_h = {t_h} K"),
                )
            } else {
                FieldError::new(
                    "t_h",
                    t_h,
                    format!("the hot side must be hotter than the cold side T_k = {t_k} K"),
                )
            }
        })
    }
}

/// One invalid field: its name, the value given, and why it is refused.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldError {
    pub field: String,
    #[serde(serialize_with = "finite_or_text")]
    pub value: f64,
    pub reason: String,
}

impl FieldError {
    pub fn new(field: impl Into<String>, value: f64, reason: impl Into<String>) -> Self {
        FieldError {
            field: field.into(),
            value,
            reason: reason.into(),
        }
    }
}

/// JSON has no NaN or infinity: such values are written as the strings "NaN", "inf", "-inf".
fn finite_or_text<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_str(&v.to_string())
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.field, self.value, self.reason)
    }
}

/// All the problems of a parameter set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InvalidParams(pub Vec<FieldError>);

impl fmt::Display for InvalidParams {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self.0.iter().map(|e| e.to_string()).collect();
        write!(f, "invalid parameters: {}", parts.join("; "))
    }
}

impl std::error::Error for InvalidParams {}

/// A validated parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ParamValues", into = "ParamValues")]
pub struct Params(ParamValues);

impl Params {
    pub fn new(values: ParamValues) -> Result<Self, InvalidParams> {
        Params::new_naming(values, ParamName::TH)
    }

    /// As `new`, a hot side not hotter than the cold side named as `sides` (t_h or t_k).
    pub fn new_naming(values: ParamValues, sides: ParamName) -> Result<Self, InvalidParams> {
        let problems = values.problems_naming(sides);
        if problems.is_empty() {
            Ok(Params(values))
        } else {
            Err(InvalidParams(problems))
        }
    }

    /// The same parameters with one changed, validated again: the others were valid, so only the
    /// changed field, and its check across fields (the rod area against the displacer's, the hot
    /// side against the cold), can be wrong (sweeps call this at every point). The checks give
    /// different reasons, in table order (a before a_r); the temperature is named as the one changed.
    pub fn with(&self, name: ParamName, value: f64) -> Result<Self, InvalidParams> {
        let mut v = self.0;
        v.set(name, value);
        let mut problems: Vec<FieldError> = v.problem(name).into_iter().collect();
        match name {
            ParamName::A | ParamName::AR => problems.extend(v.rod_problem()),
            ParamName::TH | ParamName::TK => problems.extend(v.sides_problem(name)),
            _ => {}
        }
        if problems.is_empty() {
            Ok(Params(v))
        } else {
            Err(InvalidParams(problems))
        }
    }

    pub fn values(&self) -> ParamValues {
        self.0
    }
}

impl Deref for Params {
    type Target = ParamValues;
    fn deref(&self) -> &ParamValues {
        &self.0
    }
}

impl TryFrom<ParamValues> for Params {
    type Error = InvalidParams;
    fn try_from(v: ParamValues) -> Result<Self, Self::Error> {
        Params::new(v)
    }
}

impl From<Params> for ParamValues {
    fn from(p: Params) -> Self {
        p.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;

    #[test]
    fn names_round_trip_through_strings_and_serde() {
        for name in ParamName::ALL {
            assert_eq!(name.as_str().parse::<ParamName>().unwrap(), name);
            let json = serde_json::to_string(&name).unwrap();
            assert_eq!(json, format!("\"{}\"", name.as_str()));
        }
        assert!("T_h".parse::<ParamName>().is_err());
    }

    #[test]
    fn each_name_carries_its_symbol_unit_label_and_display_unit() {
        use ParamName::*;
        for (name, symbol, unit, label, display) in [
            (A, "A", "m²", "Displacer area A", ("cm²", 1e4)),
            (
                P0,
                "P_0",
                "Pa",
                "Mean working-gas pressure P_0",
                ("kPa", 1e-3),
            ),
            (TH, "T_h", "K", "Hot-side temperature T_h", ("K", 1.0)),
            (MD, "m_d", "kg", "Displacer mass m_d", ("g", 1e3)),
            (
                VK0,
                "V_k0",
                "m³",
                "Cold-side volume at equilibrium V_k0",
                ("cm³", 1e6),
            ),
            (
                BP,
                "b_p",
                "N·s/m",
                "Piston–wall damping b_p",
                ("N·s/m", 1.0),
            ),
        ] {
            assert_eq!(
                (name.symbol(), name.unit(), name.label(), name.display()),
                (symbol, unit, label.to_string(), display),
                "{name}"
            );
        }
        // A display unit is the SI unit exactly where the factor is 1.
        for name in ParamName::ALL {
            let (shown, factor) = name.display();
            assert_eq!(shown == name.unit(), factor == 1.0, "{name}");
        }
        let unknown = "t_hot".parse::<ParamName>().unwrap_err().to_string();
        assert_eq!(
            unknown,
            "unknown parameter 't_hot' (known: a, a_r, b, b_d, b_p, k_d, k_p, m_d, m_p, p0, t_h, t_k, v_h0, v_k0)"
        );
    }

    #[test]
    fn changing_one_field_finds_what_checking_them_all_finds() {
        let p = presets::b10b().params;
        for (name, v) in [
            (ParamName::A, 1e-4),
            (ParamName::A, 0.0),
            (ParamName::A, f64::NAN),
            (ParamName::AR, 2e-3),
            (ParamName::AR, 1e-3),
            (ParamName::AR, -1.0),
            (ParamName::TH, 0.0),
            (ParamName::KD, -1.0),
            (ParamName::KD, 0.0),
        ] {
            let mut all = p.values();
            all.set(name, v);
            let want = all.problems();
            match p.with(name, v) {
                Ok(_) => assert!(want.is_empty(), "{name} = {v}: {want:?}"),
                // (Compared as text: a NaN value is not equal to itself.)
                Err(e) => assert_eq!(
                    e.to_string(),
                    InvalidParams(want).to_string(),
                    "{name} = {v}"
                ),
            }
        }
        let e = p.with(ParamName::A, 1e-4).unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid parameters: a_r = 0.000158: the rod area must be smaller than the displacer area a = 0.0001"
        );
        // No area at all: each is named once, for being zero, not also for their order.
        let mut v = p.values();
        v.a = 0.0;
        v.a_r = 0.0;
        let names: Vec<String> = v.problems().iter().map(|e| e.to_string()).collect();
        assert_eq!(
            names,
            [
                "a = 0: must be greater than 0",
                "a_r = 0: must be greater than 0"
            ]
        );
    }

    #[test]
    fn params_array_is_in_table_order() {
        let v = presets::b10b().params.values();
        let a = v.array();
        for name in ParamName::ALL {
            assert_eq!(a[name as usize], v.get(name), "{name}");
        }
    }

    #[test]
    fn get_and_set_touch_the_named_field_only() {
        let base = presets::b10b().params.values();
        for name in ParamName::ALL {
            let mut v = base;
            v.set(name, 42.0);
            for other in ParamName::ALL {
                let want = if other == name { 42.0 } else { base.get(other) };
                assert_eq!(v.get(other), want);
            }
        }
    }

    #[test]
    fn validation_reports_every_problem_at_once() {
        let mut v = presets::b10b().params.values();
        v.m_d = 0.0;
        v.b = -1.0;
        v.t_h = f64::NAN;
        v.a_r = 2.0 * v.a;
        v.p0 = f64::INFINITY;
        let err = Params::new(v).unwrap_err();
        let fields: Vec<&str> = err.0.iter().map(|e| e.field.as_str()).collect();
        assert_eq!(fields, ["a_r", "b", "m_d", "p0", "t_h"]);
        let json = serde_json::to_value(&err.0).unwrap();
        assert_eq!(json[4]["value"], "NaN");
        assert_eq!(json[3]["value"], "inf");
    }

    #[test]
    fn the_hot_side_must_be_hotter_than_the_cold_side() {
        let p = presets::b10b().params;
        let t_k = p.t_k;
        for t_h in [t_k, t_k - 1e-9, 250.0, 1.0] {
            let e = p.with(ParamName::TH, t_h).unwrap_err();
            assert_eq!(e.0.len(), 1, "{t_h}");
            assert_eq!(e.0[0].field, "t_h");
            assert_eq!(e.0[0].value, t_h);
            assert_eq!(
                e.0[0].reason,
                "the hot side must be hotter than the cold side T_k = 288.15 K"
            );
            let mut v = p.values();
            v.t_h = t_h;
            assert_eq!(Params::new(v).unwrap_err(), e, "new and with agree");
        }
        // Just above T_k the engine is valid (and stalled); a changed T_k is named as t_k.
        assert!(p.with(ParamName::TH, t_k * (1.0 + 1e-12)).is_ok());
        let e = p.with(ParamName::TK, p.t_h).unwrap_err();
        assert_eq!((e.0[0].field.as_str(), e.0[0].value), ("t_k", p.t_h));
        assert_eq!(
            e.0[0].reason,
            format!(
                "the cold side must be colder than the hot side T_h = {} K",
                p.t_h
            )
        );
        let mut v = p.values();
        v.t_k = 2.0 * p.t_h;
        assert_eq!(
            Params::new_naming(v, ParamName::TK).unwrap_err().0[0].field,
            "t_k"
        );
        assert_eq!(Params::new(v).unwrap_err().0[0].field, "t_h");
        // A temperature that is itself refused is not also compared.
        let e = p.with(ParamName::TH, -5.0).unwrap_err();
        assert_eq!(e.0.len(), 1);
        assert_eq!(e.0[0].reason, "must be greater than 0");
        v.t_k = f64::NAN;
        assert_eq!(Params::new(v).unwrap_err().0.len(), 1);
    }

    #[test]
    fn unknown_fields_are_refused_by_serde() {
        let mut json = serde_json::to_value(presets::b10b().params).unwrap();
        json["x"] = 1.0.into();
        assert!(serde_json::from_value::<Params>(json).is_err());
    }
}
