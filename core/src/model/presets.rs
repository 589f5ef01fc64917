//! Ready-made parameter sets: the reconstructed Sunpower B-10B of the paper, and two teaching
//! variants that show the paper's two ways for an engine to stall.

use serde::{Deserialize, Serialize};
use std::sync::LazyLock;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::params::{ParamName, ParamValues, Params};

/// The reconstructed B-10B parameter set with its provenance, as shipped in `shared/reference`.
const B10B_JSON: &str = include_str!("b10b-reconstructed.json");

/// The presets, by id as the API and the URL write them.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize,
)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub enum PresetId {
    #[default]
    #[serde(rename = "b10b")]
    B10b,
    #[serde(rename = "b10b-cold")]
    B10bCold,
    #[serde(rename = "b10b-friction")]
    B10bFriction,
}

impl PresetId {
    pub const ALL: [PresetId; 3] = [PresetId::B10b, PresetId::B10bCold, PresetId::B10bFriction];

    pub fn as_str(self) -> &'static str {
        match self {
            PresetId::B10b => "b10b",
            PresetId::B10bCold => "b10b-cold",
            PresetId::B10bFriction => "b10b-friction",
        }
    }

    pub fn preset(self) -> &'static Preset {
        &PRESETS[self as usize]
    }
}

impl std::fmt::Display for PresetId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for PresetId {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        PresetId::ALL
            .into_iter()
            .find(|p| p.as_str() == s)
            .ok_or_else(|| {
                let ids: Vec<&str> = PresetId::ALL.iter().map(|p| p.as_str()).collect();
                format!("unknown preset '{s}' (known: {})", ids.join(", "))
            })
    }
}

#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Preset {
    pub id: PresetId,
    pub name: String,
    /// A few words for a selector: "B-10B at 600 K".
    pub short_name: String,
    /// Why it is here, in one line.
    pub summary: String,
    pub description: String,
    /// "reconstructed" where parameters the paper does not publish were solved for.
    #[cfg_attr(feature = "openapi", schema(value_type = String))]
    pub provenance: &'static str,
    #[cfg_attr(feature = "openapi", schema(value_type = ParamValues))]
    pub params: Params,
    /// Parameters the paper publishes; the others are reconstructed.
    pub given_in_paper: Vec<ParamName>,
    pub reconstructed: Vec<ParamName>,
    /// The oscillation frequency measured on the real device, where known.
    pub measured_frequency_hz: Option<f64>,
    pub notes: Vec<String>,
}

#[derive(Deserialize)]
struct ReferenceFile {
    name: String,
    params: ParamValues,
    given_in_paper: Vec<ParamName>,
    reconstructed: Reconstructed,
    published_figures: Published,
    notes: Vec<String>,
}

#[derive(Deserialize)]
struct Reconstructed {
    which: Vec<ParamName>,
    how: String,
}

#[derive(Deserialize)]
struct Published {
    measured_frequency_hz: f64,
}

/// Below the paper's 360 K onset temperature.
pub const COLD_T_H_K: f64 = 340.0;
/// Above the critical piston friction of about 6.70 N·s/m.
pub const FRICTION_B_P: f64 = 8.0;

static PRESETS: LazyLock<Vec<Preset>> = LazyLock::new(|| {
    let file: ReferenceFile =
        serde_json::from_str(B10B_JSON).expect("the shipped reference file parses");
    let params = Params::new(file.params).expect("the shipped reference parameters are valid");
    let b10b = Preset {
        id: PresetId::B10b,
        name: file.name.clone(),
        short_name: "B-10B at 600 K".into(),
        summary: "The paper's engine at its operating point: runs at 12.87 Hz.".into(),
        description: format!(
            "The paper's engine at its 600 K operating point. Parameters {} are reconstructed: {}",
            names(&file.reconstructed.which),
            file.reconstructed.how
        ),
        provenance: "reconstructed",
        params,
        given_in_paper: file.given_in_paper.clone(),
        reconstructed: file.reconstructed.which.clone(),
        measured_frequency_hz: Some(file.published_figures.measured_frequency_hz),
        notes: file.notes.clone(),
    };
    let variant = |id,
                   name: &str,
                   short: String,
                   summary: String,
                   description: String,
                   p: ParamName,
                   v: f64| Preset {
        id,
        name: format!("{} — {name}", file.name),
        short_name: short,
        summary,
        description,
        params: params.with(p, v).expect("teaching variants are valid"),
        measured_frequency_hz: None,
        notes: Vec::new(),
        ..b10b.clone()
    };
    let cold = variant(
        PresetId::B10bCold,
        "too cold",
        format!("B-10B too cold ({COLD_T_H_K} K)"),
        "Below the 360 K onset: the heater is not hot enough, the engine stalls.".into(),
        format!(
            "T_h = {COLD_T_H_K} K, below the 360 K onset: the heater is not hot enough, \
             every pole stays in the left half-plane and the engine stalls."
        ),
        ParamName::TH,
        COLD_T_H_K,
    );
    let friction = variant(
        PresetId::B10bFriction,
        "too much piston friction",
        format!("B-10B, piston friction {FRICTION_B_P} N·s/m"),
        "Above the critical 6.70 N·s/m: the seal eats the power, the engine stalls.".into(),
        format!(
            "b_p = {FRICTION_B_P} N·s/m, above the critical 6.70 N·s/m: the piston seal \
             dissipates more than the gas feeds in, and the engine stalls at 600 K."
        ),
        ParamName::BP,
        FRICTION_B_P,
    );
    vec![b10b, cold, friction]
});

fn names(list: &[ParamName]) -> String {
    list.iter()
        .map(|p| p.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

pub fn all() -> &'static [Preset] {
    &PRESETS
}

pub fn find(id: &str) -> Option<&'static Preset> {
    id.parse::<PresetId>().ok().map(PresetId::preset)
}

/// The default preset.
pub fn b10b() -> &'static Preset {
    &PRESETS[0]
}

/// The B-10B with no damping anywhere (b = b_d = b_p = 0): its poles sit on the imaginary axis
/// wherever it does not run, the marginal case the tests of the searches need.
#[cfg(test)]
pub(crate) fn b10b_lossless() -> Params {
    let mut v = b10b().params.values();
    (v.b, v.b_d, v.b_p) = (0.0, 0.0, 0.0);
    Params::new(v).expect("a lossless engine is valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_preset_has_its_own_id_names_and_texts_in_the_order_of_its_ids() {
        let all = all();
        let ids: Vec<PresetId> = all.iter().map(|p| p.id).collect();
        assert_eq!(ids, PresetId::ALL);
        for (i, p) in all.iter().enumerate() {
            assert_eq!(p.id.to_string(), p.id.as_str());
            assert_eq!(find(p.id.as_str()).unwrap().id, p.id);
            for q in &all[i + 1..] {
                assert_ne!(p.name, q.name);
                assert_ne!(p.short_name, q.short_name);
                assert_ne!(p.summary, q.summary);
                assert_ne!(p.description, q.description);
            }
        }
        let [b10b, cold, friction] = [&all[0], &all[1], &all[2]];
        assert!(b10b.description.contains(
            "Parameters k_d, k_p, b_d, v_h0, v_k0, p0, t_k are reconstructed: The paper does not"
        ));
        assert_eq!(b10b.measured_frequency_hz, Some(12.82));
        assert_eq!(b10b.notes.len(), 2);
        for variant in [cold, friction] {
            assert!(variant.name.starts_with(&b10b.name), "{}", variant.name);
            assert_eq!(
                (variant.measured_frequency_hz, variant.notes.len()),
                (None, 0)
            );
            assert_eq!(variant.provenance, "reconstructed");
        }
        assert_eq!(cold.params.t_h, COLD_T_H_K);
        assert_eq!(friction.params.b_p, FRICTION_B_P);
        assert_eq!(
            "b10b-hot".parse::<PresetId>().unwrap_err(),
            "unknown preset 'b10b-hot' (known: b10b, b10b-cold, b10b-friction)"
        );
    }
}
