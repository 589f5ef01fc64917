//! What the page needs to know about the model to show it: every parameter's symbol, label and
//! units, the choices each view offers, the simulation's fields, the fit's targets and the limits
//! the checks enforce. Served to the page by both hosts; the page keeps no copy of its own.

use super::design;
use crate::analysis::design::{FIGURES, Figure};
use serde::Serialize;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::analysis::{DEFAULT_LOCUS_PARAM, DEFAULT_MAP_AXES};
use super::configs::{
    FreqUnit, MapColor, NAME_MAX_CHARS, NOTE_MAX_CHARS, NyquistView, SensitivityFigure,
};
use crate::analysis::design_map::MAX_SIDE;
use crate::analysis::fit::{MAX_UNKNOWNS, TARGETS};
use crate::analysis::locus::MAX_POINTS;
use crate::analysis::monte_carlo;
use crate::model::ParamName;
use crate::model::load::{self, LoadKind};
use crate::model::params::Constraint;
use crate::nonlinear::engine::{MAX_DURATION_S, MAX_SAMPLES, SIM_FIELDS};
use crate::nonlinear::multi_harmonic::{DEFAULT_HARMONICS, MAX_HARMONICS};
use crate::nonlinear::power::MAX_SWEEP_POINTS;
use std::collections::BTreeMap;

/// One parameter.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct ParamInfo {
    pub name: ParamName,
    /// As the paper writes it: T_h, A_r, P_0.
    pub symbol: &'static str,
    /// "Hot-side temperature T_h".
    pub label: String,
    /// SI unit, as the API takes it.
    pub unit: &'static str,
    /// The unit the page shows, and the factor from SI to it.
    pub display_unit: &'static str,
    pub display_scale: f64,
    pub constraint: Constraint,
}

/// A field of the simulation's options, the alternator's or a fit's targets.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct FieldInfo {
    pub name: &'static str,
    pub label: &'static str,
    pub unit: &'static str,
    pub display_unit: &'static str,
    pub display_scale: f64,
}

/// One value of a choice: its label on a button, and what it means.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Choice<T> {
    pub id: T,
    pub label: &'static str,
    pub description: &'static str,
}

/// The limits the checks enforce, for the page's inputs.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Limits {
    pub locus_points_max: usize,
    pub map_side_max: usize,
    pub sweep_points_max: usize,
    pub sim_samples_max: usize,
    pub sim_duration_max_s: f64,
    pub fit_unknowns_max: usize,
    pub name_max_chars: usize,
    pub note_max_chars: usize,
    pub monte_carlo_samples_max: usize,
    pub monte_carlo_samples_default: usize,
    /// Relative standard deviations must be below this.
    pub tolerance_below: f64,
    pub harmonics_max: usize,
    pub harmonics_default: usize,
    pub design_variables_max: usize,
    pub design_starts_max: usize,
    pub design_starts_default: usize,
    pub design_front_points_max: usize,
    pub design_front_points_default: usize,
}

/// A figure a design requirement bounds or an objective optimises (`analysis::design::FIGURES`).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct DesignFigure {
    pub id: Figure,
    pub label: &'static str,
    pub unit: &'static str,
    /// Only a machine with a load has it (its power).
    pub needs_load: bool,
}

/// The view a page opens with when nothing else is asked for.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct DefaultView {
    pub freq_unit: FreqUnit,
    pub locus: ParamName,
    pub nyquist: NyquistView,
    pub map_x: ParamName,
    pub map_y: ParamName,
    pub map_color: MapColor,
    pub sensitivity: SensitivityFigure,
}

/// `GET /api/meta`.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Meta {
    pub version: &'static str,
    pub params: Vec<ParamInfo>,
    /// The parameters with a slider of their own, in order; the root locus offers them first.
    pub main_params: Vec<ParamName>,
    pub sim_fields: Vec<FieldInfo>,
    /// The loads the linear views and the analysis take (`load`), each with its fields.
    pub load_kinds: Vec<LoadKind>,
    pub fit_targets: Vec<FieldInfo>,
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<Object>))]
    pub map_colors: Vec<Choice<MapColor>>,
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<Object>))]
    pub nyquist_views: Vec<Choice<NyquistView>>,
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<Object>))]
    pub freq_units: Vec<Choice<FreqUnit>>,
    /// The figures a tornado chart can rank the parameters by.
    #[cfg_attr(feature = "openapi", schema(value_type = Vec<Object>))]
    pub sensitivity_figures: Vec<Choice<SensitivityFigure>>,
    /// The tolerances the Monte Carlo form starts with (relative standard deviations).
    #[cfg_attr(feature = "openapi", schema(value_type = Object))]
    pub monte_carlo_tolerances: BTreeMap<ParamName, f64>,
    /// The figures design requirements and objectives name, in order.
    pub design_figures: Vec<DesignFigure>,
    pub default_view: DefaultView,
    pub limits: Limits,
}

/// The parameters with a slider: the paper's three design levers.
pub const MAIN_PARAMS: [ParamName; 3] = [ParamName::TH, ParamName::B, ParamName::BP];

fn fields(
    table: &[(&'static str, &'static str, &'static str, &'static str, f64)],
) -> Vec<FieldInfo> {
    table
        .iter()
        .map(
            |&(name, label, unit, display_unit, display_scale)| FieldInfo {
                name,
                label,
                unit,
                display_unit,
                display_scale,
            },
        )
        .collect()
}

pub fn meta() -> Meta {
    Meta {
        version: env!("CARGO_PKG_VERSION"),
        params: ParamName::ALL
            .iter()
            .map(|&name| {
                let (display_unit, display_scale) = name.display();
                ParamInfo {
                    name,
                    symbol: name.symbol(),
                    label: name.label(),
                    unit: name.unit(),
                    display_unit,
                    display_scale,
                    constraint: name.constraint(),
                }
            })
            .collect(),
        main_params: MAIN_PARAMS.to_vec(),
        sim_fields: fields(&SIM_FIELDS),
        load_kinds: load::KINDS.to_vec(),
        fit_targets: TARGETS
            .iter()
            .map(|&(name, label, unit)| FieldInfo {
                name,
                label,
                unit,
                display_unit: unit,
                display_scale: 1.0,
            })
            .collect(),
        map_colors: vec![
            Choice {
                id: MapColor::Growth,
                label: "growth",
                description: "the dominant pole's real part, 1/s: orange where the engine runs, blue where it stalls",
            },
            Choice {
                id: MapColor::Frequency,
                label: "frequency",
                description: "the dominant pole pair's frequency, Hz",
            },
        ],
        nyquist_views: vec![
            Choice {
                id: NyquistView::Near,
                label: "around −1",
                description: "the curve near −1, where the encirclements are read",
            },
            Choice {
                id: NyquistView::Full,
                label: "full",
                description: "the whole curve",
            },
        ],
        freq_units: vec![
            Choice {
                id: FreqUnit::Hz,
                label: "Hz",
                description: "cycles per second",
            },
            Choice {
                id: FreqUnit::RadS,
                label: "rad/s",
                description: "radians per second, as ω and the s-plane use them",
            },
        ],
        sensitivity_figures: vec![
            Choice {
                id: SensitivityFigure::OnsetTHK,
                label: "onset T_h",
                description: "elasticity of the onset temperature: its relative change per relative change of each parameter",
            },
            Choice {
                id: SensitivityFigure::FrequencyHz,
                label: "frequency",
                description: "elasticity of the dominant pole pair's frequency",
            },
            Choice {
                id: SensitivityFigure::CriticalBP,
                label: "critical b_p",
                description: "elasticity of the critical piston damping, above which the engine stalls",
            },
            Choice {
                id: SensitivityFigure::Growth,
                label: "growth",
                description: "change of the growth rate, 1/s, per relative change of each parameter (it passes through zero, so no elasticity)",
            },
        ],
        // Machined and sprung parts a few per cent, the friction and the hot end wider.
        monte_carlo_tolerances: BTreeMap::from([
            (ParamName::KD, 0.05),
            (ParamName::KP, 0.05),
            (ParamName::BP, 0.1),
            (ParamName::BD, 0.1),
            (ParamName::TH, 0.02),
        ]),
        design_figures: FIGURES
            .iter()
            .map(|f| DesignFigure {
                id: f.id,
                label: f.label,
                unit: f.unit,
                needs_load: f.id.needs_load(),
            })
            .collect(),
        default_view: DefaultView {
            freq_unit: FreqUnit::Hz,
            locus: DEFAULT_LOCUS_PARAM,
            nyquist: NyquistView::Near,
            map_x: DEFAULT_MAP_AXES.0,
            map_y: DEFAULT_MAP_AXES.1,
            map_color: MapColor::Growth,
            sensitivity: SensitivityFigure::OnsetTHK,
        },
        limits: Limits {
            locus_points_max: MAX_POINTS,
            map_side_max: MAX_SIDE,
            sweep_points_max: MAX_SWEEP_POINTS,
            sim_samples_max: MAX_SAMPLES,
            sim_duration_max_s: MAX_DURATION_S,
            fit_unknowns_max: MAX_UNKNOWNS,
            name_max_chars: NAME_MAX_CHARS,
            note_max_chars: NOTE_MAX_CHARS,
            monte_carlo_samples_max: monte_carlo::MAX_SAMPLES,
            monte_carlo_samples_default: 10_000,
            tolerance_below: 1.0,
            harmonics_max: MAX_HARMONICS,
            harmonics_default: DEFAULT_HARMONICS,
            design_variables_max: design::MAX_VARIABLES,
            design_starts_max: design::MAX_STARTS,
            design_starts_default: design::DEFAULT_STARTS,
            design_front_points_max: design::MAX_FRONT_POINTS,
            design_front_points_default: design::DEFAULT_FRONT_POINTS,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nonlinear::SimOptions;

    #[test]
    fn every_simulation_field_the_page_is_given_is_one_the_simulation_reads() {
        let fields = meta().sim_fields;
        assert_eq!(fields.len(), 9);
        for f in &fields {
            let body = serde_json::json!({ (f.name): 0.001 });
            let read: Result<SimOptions, _> = serde_json::from_value(body);
            assert!(read.is_ok(), "{}: {read:?}", f.name);
            assert!(!f.label.is_empty(), "{}", f.name);
        }
        let stop = fields.iter().find(|f| f.name == "x_stop_m").unwrap();
        assert_eq!(
            (stop.unit, stop.display_unit, stop.display_scale),
            ("m", "mm", 1e3)
        );
        assert!(serde_json::from_value::<SimOptions>(serde_json::json!({"zz": 1.0})).is_err());
    }
}
