//! The load the engine drives, as the linear model sees it: "matching the power output of the
//! device with any given load ... is subsumed as simply including more dynamics in the loop"
//! (the paper's conclusion). Every kind acts on the piston alone, with a force that is a linear
//! function of the piston's motion, F = −(N(s)/D(s))·Y: its dynamic stiffness. The loaded
//! machine's characteristic polynomial is then D·det₀ + N·(D_d + A_r·∂P/∂x) (the piston's
//! diagonal entry D_p grows by N/D), of degree 4 + deg D: one state for an alternator's current,
//! one more for its tuning capacitor's charge, two for a coupled load mass.

use serde::{Deserialize, Serialize};
#[cfg(feature = "openapi")]
use utoipa::ToSchema;
#[cfg(feature = "openapi")]
use utoipa::openapi::schema::Schema;

use super::params::FieldError;
use crate::numeric::C64;
use crate::numeric::poly::Poly;

/// What the piston drives. Absent or `{"kind": "none"}`: the bare engine of the paper. Read
/// through `Written` (a flat struct: a fraction of the code serde writes for an internally tagged
/// enum, in every module that reads a load).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", try_from = "Written")]
pub enum Load {
    #[default]
    None,
    /// A dashpot on the piston: force −b_load·ẏ.
    Damper {
        /// N·s/m.
        b_load: f64,
    },
    /// A linear alternator: force −K·i on the piston, and its circuit
    /// L di/dt + (R_c + R_l)·i + q/C = K·ẏ, dq/dt = i (no capacitor: no q/C term).
    Alternator {
        /// Motor constant K, N/A (= V·s/m).
        motor_constant_n_per_a: f64,
        /// The coil's own resistance R_c, Ω: a loss, not the load.
        coil_resistance_ohm: f64,
        /// The coil's inductance L, H.
        inductance_h: f64,
        /// The load resistance R_l, Ω: where the power goes.
        load_resistance_ohm: f64,
        /// A series tuning capacitor C, F (left out: none).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        capacitance_f: Option<f64>,
    },
    /// A load mass coupled to the piston by a spring and damped to ground (a pump, a
    /// flexure-coupled load): its damper takes the load's power.
    SpringMassDamper {
        mass_kg: f64,
        stiffness_n_per_m: f64,
        damping_n_s_per_m: f64,
    },
}

/// The kinds by name, as `"kind"` writes them.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum KindName {
    None,
    Damper,
    Alternator,
    SpringMassDamper,
}

/// A load as a request writes it: its kind and every field any kind has.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct Written {
    kind: KindName,
    b_load: Option<f64>,
    motor_constant_n_per_a: Option<f64>,
    coil_resistance_ohm: Option<f64>,
    inductance_h: Option<f64>,
    load_resistance_ohm: Option<f64>,
    capacitance_f: Option<f64>,
    mass_kg: Option<f64>,
    stiffness_n_per_m: Option<f64>,
    damping_n_s_per_m: Option<f64>,
}

impl TryFrom<Written> for Load {
    type Error = String;

    /// The kind's fields, each required but an optional one; a field of another kind refused.
    fn try_from(w: Written) -> Result<Load, String> {
        let given = [
            ("b_load", w.b_load),
            ("motor_constant_n_per_a", w.motor_constant_n_per_a),
            ("coil_resistance_ohm", w.coil_resistance_ohm),
            ("inductance_h", w.inductance_h),
            ("load_resistance_ohm", w.load_resistance_ohm),
            ("capacitance_f", w.capacitance_f),
            ("mass_kg", w.mass_kg),
            ("stiffness_n_per_m", w.stiffness_n_per_m),
            ("damping_n_s_per_m", w.damping_n_s_per_m),
        ];
        let kind = &KINDS[w.kind as usize];
        let names: Vec<&str> = kind.fields.iter().map(|f| f.name).collect();
        if let Some((extra, _)) = given
            .iter()
            .find(|(n, v)| v.is_some() && !names.contains(n))
        {
            return Err(format!(
                "unknown field `{extra}` for the {} load, expected {}",
                kind.kind,
                if names.is_empty() {
                    "no other field".to_string()
                } else {
                    names
                        .iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                }
            ));
        }
        let need = |n: &str| -> Result<f64, String> {
            given
                .iter()
                .find(|(g, _)| *g == n)
                .and_then(|(_, v)| *v)
                .ok_or_else(|| format!("missing field `{n}` of the {} load", kind.kind))
        };
        Ok(match w.kind {
            KindName::None => Load::None,
            KindName::Damper => Load::Damper {
                b_load: need("b_load")?,
            },
            KindName::Alternator => Load::Alternator {
                motor_constant_n_per_a: need("motor_constant_n_per_a")?,
                coil_resistance_ohm: need("coil_resistance_ohm")?,
                inductance_h: need("inductance_h")?,
                load_resistance_ohm: need("load_resistance_ohm")?,
                capacitance_f: w.capacitance_f,
            },
            KindName::SpringMassDamper => Load::SpringMassDamper {
                mass_kg: need("mass_kg")?,
                stiffness_n_per_m: need("stiffness_n_per_m")?,
                damping_n_s_per_m: need("damping_n_s_per_m")?,
            },
        })
    }
}

/// In the OpenAPI document a load is one object per kind of `KINDS`: its `kind`, its fields (each
/// required but an optional one, each positive or zero-or-positive as the field allows) and
/// nothing else, as `Written` reads it.
#[cfg(feature = "openapi")]
impl utoipa::PartialSchema for Load {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{AdditionalProperties, OneOfBuilder};
        use utoipa::openapi::{ObjectBuilder, Type};
        let mut one_of = OneOfBuilder::new().description(Some(
            "What the piston drives: one object per kind of `GET /api/meta`'s `load_kinds`.",
        ));
        for kind in KINDS {
            let mut o = ObjectBuilder::new()
                .schema_type(Type::Object)
                .description(Some(kind.label))
                .property(
                    "kind",
                    ObjectBuilder::new()
                        .schema_type(Type::String)
                        .enum_values(Some([kind.kind])),
                )
                .required("kind")
                .additional_properties(Some(AdditionalProperties::<Schema>::FreeForm(false)));
            for f in kind.fields {
                let prop = ObjectBuilder::new()
                    .schema_type(Type::Number)
                    .description(Some(format!("{}, {}", f.label, f.unit)));
                let prop = if f.zero_allowed {
                    prop.minimum(Some(0.0))
                } else {
                    prop.exclusive_minimum(Some(0.0))
                };
                o = o.property(f.name, prop);
                if !f.optional {
                    o = o.required(f.name);
                }
            }
            one_of = one_of.item(o);
        }
        one_of.into()
    }
}
#[cfg(feature = "openapi")]
impl ToSchema for Load {}

/// One field of a load kind as a request names it and the page shows it: name, label, SI unit,
/// the unit shown and the factor from SI to it, the range a slider spans (SI), and whether zero
/// is allowed (else the value must be positive).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct LoadField {
    pub name: &'static str,
    pub label: &'static str,
    /// Its symbol, as the page writes it beside a value ("R_l = 4 Ω").
    pub symbol: &'static str,
    pub unit: &'static str,
    pub shown_unit: &'static str,
    pub shown_factor: f64,
    /// The range a slider spans and a search covers, SI.
    pub from: f64,
    pub to: f64,
    /// Zero is a valid value (else only positive values are).
    pub zero_allowed: bool,
    /// May be left out (the tuning capacitor).
    pub optional: bool,
    /// The value a load of this kind starts from when the page picks it (null: left out).
    pub initial: Option<f64>,
}

/// One kind of load: its name in `"kind"`, a label, its fields, and the field whose value
/// decides how much power the load takes (the one the matched load is given for).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct LoadKind {
    pub kind: &'static str,
    pub label: &'static str,
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<LoadField>))]
    pub fields: &'static [LoadField],
    pub main_field: Option<&'static str>,
}

const fn field(
    (name, symbol, label): (&'static str, &'static str, &'static str),
    unit: &'static str,
    shown: (&'static str, f64),
    range: (f64, f64),
    zero_allowed: bool,
    initial: f64,
) -> LoadField {
    LoadField {
        name,
        label,
        symbol,
        unit,
        shown_unit: shown.0,
        shown_factor: shown.1,
        from: range.0,
        to: range.1,
        zero_allowed,
        optional: false,
        initial: Some(initial),
    }
}

const DAMPER_FIELDS: [LoadField; 1] = [field(
    ("b_load", "b_load", "Load damping b_load"),
    "N·s/m",
    ("N·s/m", 1.0),
    (0.0, 50.0),
    true,
    2.0,
)];

const ALTERNATOR_FIELDS: [LoadField; 5] = [
    field(
        ("motor_constant_n_per_a", "K", "Motor constant K"),
        "N/A",
        ("N/A", 1.0),
        (0.1, 20.0),
        false,
        2.0,
    ),
    field(
        ("coil_resistance_ohm", "R_c", "Coil resistance R_c"),
        "Ω",
        ("Ω", 1.0),
        (0.0, 10.0),
        true,
        0.5,
    ),
    field(
        ("inductance_h", "L", "Coil inductance L"),
        "H",
        ("mH", 1e3),
        (0.0, 0.1),
        true,
        0.01,
    ),
    field(
        ("load_resistance_ohm", "R_l", "Load resistance R_l"),
        "Ω",
        ("Ω", 1.0),
        (0.01, 100.0),
        true,
        4.0,
    ),
    LoadField {
        optional: true,
        initial: None,
        ..field(
            ("capacitance_f", "C", "Tuning capacitor C"),
            "F",
            ("mF", 1e3),
            (1e-4, 1.0),
            false,
            0.0,
        )
    },
];

const SPRING_MASS_DAMPER_FIELDS: [LoadField; 3] = [
    field(
        ("mass_kg", "m_l", "Load mass m_l"),
        "kg",
        ("kg", 1.0),
        (0.01, 50.0),
        false,
        0.5,
    ),
    field(
        ("stiffness_n_per_m", "k_l", "Coupling stiffness k_l"),
        "N/m",
        ("kN/m", 1e-3),
        (10.0, 1e5),
        false,
        2000.0,
    ),
    field(
        ("damping_n_s_per_m", "c_l", "Load damping c_l"),
        "N·s/m",
        ("N·s/m", 1.0),
        (0.0, 200.0),
        true,
        5.0,
    ),
];

/// Every kind, in the order the page offers them.
pub const KINDS: [LoadKind; 4] = [
    LoadKind {
        kind: "none",
        label: "No load (the bare engine)",
        fields: &[],
        main_field: None,
    },
    LoadKind {
        kind: "damper",
        label: "Damper",
        fields: &DAMPER_FIELDS,
        main_field: Some("b_load"),
    },
    LoadKind {
        kind: "alternator",
        label: "Linear alternator",
        fields: &ALTERNATOR_FIELDS,
        main_field: Some("load_resistance_ohm"),
    },
    LoadKind {
        kind: "spring_mass_damper",
        label: "Spring-coupled mass with damper",
        fields: &SPRING_MASS_DAMPER_FIELDS,
        main_field: Some("damping_n_s_per_m"),
    },
];

/// Every key a load may carry, its kind's and every kind's fields: a GET query writes each as
/// `load_<key>`.
pub const KEYS: [&str; 10] = [
    "kind",
    "b_load",
    "motor_constant_n_per_a",
    "coil_resistance_ohm",
    "inductance_h",
    "load_resistance_ohm",
    "capacitance_f",
    "mass_kg",
    "stiffness_n_per_m",
    "damping_n_s_per_m",
];

/// A load by its symbols, for the formulas: the alternator's K, R_c, L, R_l, C and the coupled
/// mass's m, k, c.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Parts {
    None,
    Damper(f64),
    Alternator(Circuit),
    Coupled(Coupled),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circuit {
    pub k: f64,
    pub r_c: f64,
    pub l: f64,
    pub r_l: f64,
    pub c: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupled {
    pub m: f64,
    pub k: f64,
    pub c: f64,
}

impl Parts {
    /// The same load with the field `name` at `v` (unchecked: the stroke controller moves one
    /// field within its range on every step); an unknown name leaves it as it is.
    pub fn with(self, name: &str, v: f64) -> Parts {
        match (self, name) {
            (Parts::Damper(_), "b_load") => Parts::Damper(v),
            (Parts::Alternator(c), _) => Parts::Alternator(match name {
                "motor_constant_n_per_a" => Circuit { k: v, ..c },
                "coil_resistance_ohm" => Circuit { r_c: v, ..c },
                "inductance_h" => Circuit { l: v, ..c },
                "load_resistance_ohm" => Circuit { r_l: v, ..c },
                "capacitance_f" => Circuit { c: Some(v), ..c },
                _ => c,
            }),
            (Parts::Coupled(c), _) => Parts::Coupled(match name {
                "mass_kg" => Coupled { m: v, ..c },
                "stiffness_n_per_m" => Coupled { k: v, ..c },
                "damping_n_s_per_m" => Coupled { c: v, ..c },
                _ => c,
            }),
            (other, _) => other,
        }
    }
}

/// The power at one operating point: into the load, and lost on the way (the coil's resistance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadPower {
    pub load_w: f64,
    pub lost_w: f64,
}

impl Load {
    /// The kind's description in `KINDS`.
    pub fn kind(&self) -> &'static LoadKind {
        let i = match self {
            Load::None => 0,
            Load::Damper { .. } => 1,
            Load::Alternator { .. } => 2,
            Load::SpringMassDamper { .. } => 3,
        };
        &KINDS[i]
    }

    /// The load by its symbols.
    pub fn parts(&self) -> Parts {
        match *self {
            Load::None => Parts::None,
            Load::Damper { b_load } => Parts::Damper(b_load),
            Load::Alternator {
                motor_constant_n_per_a: k,
                coil_resistance_ohm: r_c,
                inductance_h: l,
                load_resistance_ohm: r_l,
                capacitance_f: c,
            } => Parts::Alternator(Circuit { k, r_c, l, r_l, c }),
            Load::SpringMassDamper {
                mass_kg: m,
                stiffness_n_per_m: k,
                damping_n_s_per_m: c,
            } => Parts::Coupled(Coupled { m, k, c }),
        }
    }

    pub fn is_none(&self) -> bool {
        matches!(self, Load::None)
    }

    /// Each field's value, in the kind's field order (`None` for a capacitor left out).
    pub fn values(&self) -> Vec<(&'static str, Option<f64>)> {
        let v: Vec<Option<f64>> = match self.parts() {
            Parts::None => vec![],
            Parts::Damper(b_load) => vec![Some(b_load)],
            Parts::Alternator(Circuit { k, r_c, l, r_l, c }) => {
                vec![Some(k), Some(r_c), Some(l), Some(r_l), c]
            }
            Parts::Coupled(Coupled { m, k, c }) => vec![Some(m), Some(k), Some(c)],
        };
        self.kind().fields.iter().map(|f| f.name).zip(v).collect()
    }

    /// The value of `name`, a field of this kind.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values()
            .into_iter()
            .find(|(n, _)| *n == name)
            .and_then(|(_, v)| v)
    }

    /// The same load with field `name` set to `v`, checked again; an unknown field or a bad value
    /// is refused naming `load.<name>`.
    pub fn with(&self, name: &str, v: f64) -> Result<Load, FieldError> {
        let mut out = *self;
        let slot: Option<&mut f64> = match &mut out {
            Load::None => None,
            Load::Damper { b_load } => (name == "b_load").then_some(b_load),
            Load::Alternator {
                motor_constant_n_per_a,
                coil_resistance_ohm,
                inductance_h,
                load_resistance_ohm,
                capacitance_f,
            } => match name {
                "motor_constant_n_per_a" => Some(motor_constant_n_per_a),
                "coil_resistance_ohm" => Some(coil_resistance_ohm),
                "inductance_h" => Some(inductance_h),
                "load_resistance_ohm" => Some(load_resistance_ohm),
                "capacitance_f" => Some(capacitance_f.insert(v)),
                _ => None,
            },
            Load::SpringMassDamper {
                mass_kg,
                stiffness_n_per_m,
                damping_n_s_per_m,
            } => match name {
                "mass_kg" => Some(mass_kg),
                "stiffness_n_per_m" => Some(stiffness_n_per_m),
                "damping_n_s_per_m" => Some(damping_n_s_per_m),
                _ => None,
            },
        };
        let Some(slot) = slot else {
            return Err(FieldError::new(
                format!("load.{name}"),
                v,
                format!("is not a field of the {} load", self.kind().kind),
            ));
        };
        *slot = v;
        match out.problems().into_iter().next() {
            Some(e) => Err(e),
            None => Ok(out),
        }
    }

    /// Every problem of the load, each named `load.<field>`: values must be finite, positive or
    /// (where the field says so) zero, and an alternator's circuit needs a resistance or an
    /// inductance to carry a current.
    pub fn problems(&self) -> Vec<FieldError> {
        let fields = self.kind().fields;
        let mut out: Vec<FieldError> = self
            .values()
            .into_iter()
            .zip(fields)
            .filter_map(|((name, v), f)| {
                let v = v?;
                let reason = if !v.is_finite() {
                    Some("must be a finite number")
                } else if f.zero_allowed && v < 0.0 {
                    Some("must be zero or positive")
                } else if !f.zero_allowed && v <= 0.0 {
                    Some("must be positive")
                } else {
                    None
                }?;
                Some(FieldError::new(format!("load.{name}"), v, reason))
            })
            .collect();
        if let Parts::Alternator(Circuit { r_c, l, r_l, .. }) = self.parts()
            && out.is_empty()
            && r_c + r_l == 0.0
            && l == 0.0
        {
            out.push(FieldError::new(
                "load.load_resistance_ohm",
                r_l,
                "a circuit with no resistance and no inductance carries no defined current",
            ));
        }
        out
    }

    /// The load's dynamic stiffness N(s)/D(s): the force on the piston is −(N/D)·Y. `None` for
    /// no load. D's degree is the number of states the load adds.
    pub fn stiffness(&self) -> Option<(Poly, Poly)> {
        match self.parts() {
            Parts::None => None,
            Parts::Damper(b_load) => Some((Poly::new(vec![0.0, b_load]), Poly::constant(1.0))),
            Parts::Alternator(Circuit { k, r_c, l, r_l, c }) => {
                // I = K s Y / Z(s), Z = L s + R + 1/(C s); the force K·I per Y.
                let r = r_c + r_l;
                Some(match c {
                    None => (Poly::new(vec![0.0, k * k]), Poly::new(vec![r, l])),
                    Some(c) => (
                        Poly::new(vec![0.0, 0.0, k * k * c]),
                        Poly::new(vec![1.0, r * c, l * c]),
                    ),
                })
            }
            Parts::Coupled(Coupled { m, k, c }) => {
                // The load mass's position Z = k Y / (m s² + c s + k); the spring's force on the
                // piston is −k (Y − Z) = −k (m s² + c s) / (m s² + c s + k) · Y.
                Some((Poly::new(vec![0.0, k * c, k * m]), Poly::new(vec![k, c, m])))
            }
        }
    }

    /// The dynamic stiffness N(s)/D(s) at one complex frequency: the force on the piston per
    /// unit of its displacement (0 for no load).
    pub fn stiffness_at(&self, s: C64) -> C64 {
        self.stiffness()
            .map_or(C64::new(0.0, 0.0), |(n, d)| n.eval(s) / d.eval(s))
    }

    /// States the load adds to the engine's four, as `loaded_state_matrix` writes them: an
    /// alternator's current (with an inductance) and charge (with a capacitor), a coupled mass's
    /// position and velocity. Counted from the parts, not from D(s)'s degree: a product such as
    /// L·C can underflow to 0 and drop a degree the matrix still has.
    pub fn states(&self) -> usize {
        match self.parts() {
            Parts::None | Parts::Damper(_) => 0,
            Parts::Alternator(Circuit { l, c, .. }) => {
                usize::from(l > 0.0) + usize::from(c.is_some())
            }
            Parts::Coupled(_) => 2,
        }
    }

    /// Power into the load and power lost on the way, with the piston in steady oscillation
    /// y = Y cos ωt (time averages, W).
    pub fn power(&self, w: f64, y_amplitude_m: f64) -> LoadPower {
        let v = w * y_amplitude_m; // the piston's velocity amplitude
        match self.parts() {
            Parts::None => LoadPower {
                load_w: 0.0,
                lost_w: 0.0,
            },
            Parts::Damper(b_load) => LoadPower {
                load_w: 0.5 * b_load * v * v,
                lost_w: 0.0,
            },
            Parts::Alternator(Circuit { k, r_c, l, r_l, c }) => {
                let reactance = w * l - c.map_or(0.0, |c| 1.0 / (w * c));
                let z = C64::new(r_c + r_l, reactance).norm();
                let i = if z > 0.0 { k * v / z } else { 0.0 };
                LoadPower {
                    load_w: 0.5 * r_l * i * i,
                    lost_w: 0.5 * r_c * i * i,
                }
            }
            Parts::Coupled(Coupled { m, k, c }) => {
                let z = k * y_amplitude_m / C64::new(k - m * w * w, c * w).norm();
                LoadPower {
                    load_w: 0.5 * c * (w * z).powi(2),
                    lost_w: 0.0,
                }
            }
        }
    }

    /// The load's main field's shown range, for the matched-load search.
    pub fn main_range(&self) -> Option<(&'static str, f64, f64)> {
        let kind = self.kind();
        let name = kind.main_field?;
        let f = kind.fields.iter().find(|f| f.name == name)?;
        Some((name, f.from, f.to))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn alternator(c: Option<f64>) -> Load {
        Load::Alternator {
            motor_constant_n_per_a: 2.0,
            coil_resistance_ohm: 0.5,
            inductance_h: 0.01,
            load_resistance_ohm: 4.0,
            capacitance_f: c,
        }
    }

    #[test]
    fn every_kind_reads_as_the_issue_writes_it_and_writes_back_the_same() {
        for (json, states) in [
            (r#"{"kind":"none"}"#, 0),
            (r#"{"kind":"damper","b_load":2.0}"#, 0),
            (
                r#"{"kind":"alternator","motor_constant_n_per_a":2.0,"coil_resistance_ohm":0.5,"inductance_h":0.01,"load_resistance_ohm":4.0}"#,
                1,
            ),
            (
                r#"{"kind":"alternator","motor_constant_n_per_a":2.0,"coil_resistance_ohm":0.5,"inductance_h":0.01,"load_resistance_ohm":4.0,"capacitance_f":0.01}"#,
                2,
            ),
            (
                r#"{"kind":"spring_mass_damper","mass_kg":1.0,"stiffness_n_per_m":1000.0,"damping_n_s_per_m":5.0}"#,
                2,
            ),
        ] {
            let load: Load = serde_json::from_str(json).unwrap();
            assert_eq!(serde_json::to_string(&load).unwrap(), json);
            assert_eq!(load.states(), states, "{json}");
            assert!(load.problems().is_empty(), "{json}");
        }
        for bad in [
            r#"{"kind":"damper"}"#,
            r#"{"kind":"damper","b_load":1,"extra":2}"#,
            r#"{"kind":"pump"}"#,
        ] {
            assert!(serde_json::from_str::<Load>(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_states_are_the_parts_even_where_a_product_underflows() {
        // Found by the fuzzer: L·C (and R·C) underflow to 0 and D(s) loses degrees the state
        // matrix still has; the matrix was then written past its size.
        let p = crate::model::presets::b10b().params;
        for (l, r, c, states) in [
            (0.0, 2.2e-308, 5e-324, 1),
            (3.1e-24, 7.5e16, 2.2e-311, 2),
            (0.0, 4.0, 0.01, 1),
            (0.01, 4.0, 0.0, 1),
            (0.0, 4.0, 0.0, 0),
        ] {
            let load = Load::Alternator {
                motor_constant_n_per_a: 2.0,
                coil_resistance_ohm: r,
                inductance_h: l,
                load_resistance_ohm: 0.0,
                capacitance_f: (c > 0.0).then_some(c),
            };
            assert_eq!(load.states(), states, "L {l}, R {r}, C {c}");
            let m = crate::model::linear::loaded_state_matrix(&p, &load);
            assert_eq!(m.nrows(), 4 + states);
        }
        let coupled = Load::SpringMassDamper {
            mass_kg: 1e-300,
            stiffness_n_per_m: 1e-300,
            damping_n_s_per_m: 0.0,
        };
        assert_eq!(coupled.states(), 2);
        assert_eq!(Load::Damper { b_load: 1.0 }.states(), 0);
        assert_eq!(Load::None.states(), 0);
    }

    #[test]
    fn the_query_keys_are_the_kinds_fields() {
        let mut from_kinds = vec!["kind"];
        for k in KINDS {
            from_kinds.extend(k.fields.iter().map(|f| f.name));
        }
        assert_eq!(from_kinds, KEYS);
        for k in KINDS {
            assert_eq!(
                k.main_field.is_some(),
                !k.fields.is_empty(),
                "{}: a load with fields has a main one",
                k.kind
            );
            assert!(
                k.main_field
                    .is_none_or(|m| k.fields.iter().any(|f| f.name == m))
            );
        }
    }

    #[test]
    fn each_kind_s_initial_load_is_valid_and_in_its_ranges() {
        for k in KINDS {
            let mut v = serde_json::json!({"kind": k.kind});
            for f in k.fields {
                assert_eq!(f.initial.is_none(), f.optional, "{}", f.name);
                if let Some(x) = f.initial {
                    assert!(x >= f.from && x <= f.to, "{}: {x}", f.name);
                    v[f.name] = x.into();
                }
            }
            let load: Load = serde_json::from_value(v).unwrap();
            assert!(load.problems().is_empty(), "{}", k.kind);
        }
    }

    #[test]
    fn bad_values_are_named_with_their_reason() {
        let named = |l: Load| {
            l.problems()
                .into_iter()
                .map(|e| (e.field, e.reason))
                .collect::<Vec<_>>()
        };
        assert_eq!(
            named(Load::Damper { b_load: -1.0 }),
            [("load.b_load".into(), "must be zero or positive".into())]
        );
        let bad = alternator(Some(0.0)).with("motor_constant_n_per_a", f64::NAN);
        assert_eq!(bad.unwrap_err().field, "load.motor_constant_n_per_a");
        assert_eq!(
            named(alternator(Some(0.0))),
            [("load.capacitance_f".into(), "must be positive".into())]
        );
        let open = Load::Alternator {
            motor_constant_n_per_a: 2.0,
            coil_resistance_ohm: 0.0,
            inductance_h: 0.0,
            load_resistance_ohm: 0.0,
            capacitance_f: None,
        };
        assert_eq!(named(open)[0].0, "load.load_resistance_ohm");
        let e = Load::Damper { b_load: 1.0 }
            .with("mass_kg", 1.0)
            .unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.reason.as_str()),
            ("load.mass_kg", "is not a field of the damper load")
        );
        assert_eq!(
            alternator(None).with("capacitance_f", 0.02).unwrap(),
            alternator(Some(0.02))
        );
    }

    #[test]
    fn the_alternator_takes_the_most_power_where_its_load_matches_the_coil() {
        // Written out: |I| = K ω Y / |R_c + R_l + jX|, P = ½ R_l |I|², X = ωL − 1/(ωC).
        let (w, y) = (2.0 * PI * 13.0, 0.004);
        let p = alternator(None).power(w, y);
        let x: f64 = w * 0.01;
        let i = 2.0 * w * y / (4.5f64.powi(2) + x * x).sqrt();
        assert!((p.load_w - 0.5 * 4.0 * i * i).abs() <= 1e-15);
        assert!((p.lost_w - 0.5 * 0.5 * i * i).abs() <= 1e-15);
        // A capacitor that cancels the reactance at ω: the current of the resistances alone.
        let tuned = alternator(Some(1.0 / (w * w * 0.01))).power(w, y);
        let i0 = 2.0 * w * y / 4.5;
        assert!((tuned.load_w - 0.5 * 4.0 * i0 * i0).abs() <= 1e-12 * tuned.load_w);
    }

    #[test]
    fn the_stiffness_is_the_force_per_displacement_each_kind_writes() {
        let s = C64::new(-3.0, 70.0);
        let at = |l: Load| {
            let (n, d) = l.stiffness().unwrap();
            n.eval(s) / d.eval(s)
        };
        assert_eq!(at(Load::Damper { b_load: 2.5 }), s * 2.5);
        let z = s * 0.01 + 4.5;
        assert!((at(alternator(None)) - s * 4.0 / z).norm() <= 1e-12 * (s * 4.0 / z).norm());
        let zc = s * 0.01 + 4.5 + 1.0 / (s * 0.02);
        let want = s * 4.0 / zc;
        assert!((at(alternator(Some(0.02))) - want).norm() <= 1e-12 * want.norm());
        let (m, k, c) = (1.5, 2000.0, 7.0);
        let smd = Load::SpringMassDamper {
            mass_kg: m,
            stiffness_n_per_m: k,
            damping_n_s_per_m: c,
        };
        let zl = k / (s * s * m + s * c + k);
        let want = (C64::new(1.0, 0.0) - zl) * k;
        assert!((at(smd) - want).norm() <= 1e-12 * want.norm());
        assert!(Load::None.stiffness().is_none());
        // stiffness_at is the same ratio, and 0 without a load.
        for l in [alternator(None), alternator(Some(0.02)), smd] {
            let want = at(l);
            assert!(
                (l.stiffness_at(s) - want).norm() <= 1e-12 * want.norm(),
                "{l:?}"
            );
        }
        assert_eq!(Load::None.stiffness_at(s), C64::new(0.0, 0.0));
    }

    #[test]
    fn each_kind_s_power_is_its_dissipation_written_out() {
        let (w, y) = (80.0, 0.004);
        let v = w * y;
        let damper = Load::Damper { b_load: 3.0 }.power(w, y);
        assert_eq!((damper.load_w, damper.lost_w), (0.5 * 3.0 * v * v, 0.0));
        // The alternator: i = K v / |R_c + R_l + j(ωL − 1/(ωC))|, ½ R i² in each resistance.
        for c in [None, Some(0.002)] {
            let x = 80.0 * 0.01 - c.map_or(0.0, |c| 1.0 / (80.0 * c));
            let i = 2.0 * v / (4.5f64 * 4.5 + x * x).sqrt();
            let got = alternator(c).power(w, y);
            assert!(
                (got.load_w - 0.5 * 4.0 * i * i).abs() <= 1e-12 * got.load_w,
                "{c:?}"
            );
            assert!(
                (got.lost_w - 0.5 * 0.5 * i * i).abs() <= 1e-12 * got.lost_w,
                "{c:?}"
            );
        }
        // A circuit with no impedance at all carries nothing (rather than dividing by zero).
        let short = Load::Alternator {
            motor_constant_n_per_a: 2.0,
            coil_resistance_ohm: 0.0,
            inductance_h: 0.0,
            load_resistance_ohm: 0.0,
            capacitance_f: None,
        };
        let p = short.power(w, y);
        assert_eq!((p.load_w, p.lost_w), (0.0, 0.0));
        // The coupled mass: Z = k Y / (k − m ω² + j c ω), its damper's ½ c (ω |Z|)².
        let (m, k, c) = (1.5, 2000.0, 7.0);
        let smd = Load::SpringMassDamper {
            mass_kg: m,
            stiffness_n_per_m: k,
            damping_n_s_per_m: c,
        };
        let (re, im) = (k - m * w * w, c * w);
        let z = k * y / (re * re + im * im).sqrt();
        let got = smd.power(w, y);
        let want = 0.5 * c * (w * z) * (w * z);
        assert!(
            (got.load_w - want).abs() <= 1e-12 * want,
            "{} vs {want}",
            got.load_w
        );
        assert_eq!(got.lost_w, 0.0);
        let none = Load::None.power(w, y);
        assert_eq!((none.load_w, none.lost_w), (0.0, 0.0));
    }

    #[test]
    fn a_field_set_changes_that_field_alone_checked_or_not() {
        let smd = Load::SpringMassDamper {
            mass_kg: 1.5,
            stiffness_n_per_m: 2000.0,
            damping_n_s_per_m: 7.0,
        };
        for (load, name, want) in [
            (
                alternator(None),
                "motor_constant_n_per_a",
                Load::Alternator {
                    motor_constant_n_per_a: 3.0,
                    coil_resistance_ohm: 0.5,
                    inductance_h: 0.01,
                    load_resistance_ohm: 4.0,
                    capacitance_f: None,
                },
            ),
            (
                alternator(None),
                "coil_resistance_ohm",
                Load::Alternator {
                    motor_constant_n_per_a: 2.0,
                    coil_resistance_ohm: 3.0,
                    inductance_h: 0.01,
                    load_resistance_ohm: 4.0,
                    capacitance_f: None,
                },
            ),
            (
                alternator(None),
                "inductance_h",
                Load::Alternator {
                    motor_constant_n_per_a: 2.0,
                    coil_resistance_ohm: 0.5,
                    inductance_h: 3.0,
                    load_resistance_ohm: 4.0,
                    capacitance_f: None,
                },
            ),
            (
                alternator(None),
                "load_resistance_ohm",
                Load::Alternator {
                    motor_constant_n_per_a: 2.0,
                    coil_resistance_ohm: 0.5,
                    inductance_h: 0.01,
                    load_resistance_ohm: 3.0,
                    capacitance_f: None,
                },
            ),
            (alternator(None), "capacitance_f", alternator(Some(3.0))),
            (
                smd,
                "mass_kg",
                Load::SpringMassDamper {
                    mass_kg: 3.0,
                    stiffness_n_per_m: 2000.0,
                    damping_n_s_per_m: 7.0,
                },
            ),
            (
                smd,
                "stiffness_n_per_m",
                Load::SpringMassDamper {
                    mass_kg: 1.5,
                    stiffness_n_per_m: 3.0,
                    damping_n_s_per_m: 7.0,
                },
            ),
            (
                smd,
                "damping_n_s_per_m",
                Load::SpringMassDamper {
                    mass_kg: 1.5,
                    stiffness_n_per_m: 2000.0,
                    damping_n_s_per_m: 3.0,
                },
            ),
            (
                Load::Damper { b_load: 2.0 },
                "b_load",
                Load::Damper { b_load: 3.0 },
            ),
        ] {
            assert_eq!(load.with(name, 3.0).unwrap(), want, "{name}");
            assert_eq!(load.parts().with(name, 3.0), want.parts(), "{name}");
        }
        // An unknown name leaves the unchecked parts as they are.
        assert_eq!(
            alternator(None).parts().with("mass_kg", 3.0),
            alternator(None).parts()
        );
        assert_eq!(smd.parts().with("b_load", 3.0), smd.parts());
    }

    #[test]
    fn only_a_circuit_with_no_resistance_and_no_coil_is_refused_as_undefined() {
        let circuit = |r_c: f64, l: f64, r_l: f64| Load::Alternator {
            motor_constant_n_per_a: 2.0,
            coil_resistance_ohm: r_c,
            inductance_h: l,
            load_resistance_ohm: r_l,
            capacitance_f: None,
        };
        assert_eq!(
            circuit(0.0, 0.0, 0.0).problems()[0].field,
            "load.load_resistance_ohm"
        );
        for (r_c, l, r_l) in [
            (1.0, 0.0, 1.0),
            (0.0, 0.0, 1.0),
            (1.0, 0.0, 0.0),
            (0.0, 0.01, 0.0),
        ] {
            assert!(
                circuit(r_c, l, r_l).problems().is_empty(),
                "{r_c} {l} {r_l}"
            );
        }
    }
}
