//! The linear analysis over the API: the redraw bundle, a root locus, the design map.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::engine::{self, Overrides, PresetRef};
use super::error::{ApiError, Problem};
use super::nonlinear::LinearOptions;
use super::{Context, Resolved};
use crate::analysis::design_map::{DEFAULT_SIDE, DesignMap, MAX_SIDE, design_map_until};
use crate::analysis::locus::{Clipped, DEFAULT_POINTS, Locus, MAX_POINTS, Sweep};
use crate::analysis::poles::{linear_loaded, machine_closed_loop};
use crate::analysis::transfer::{Power, power};
use crate::analysis::{AnalysisError, Bode, Pole, Summary, summarize_loaded};
use crate::model::{Field, Load, ParamName, ParamValues, Params, PresetId, Range, Spacing, ranges};
use crate::nonlinear::engine::default_stop_m;
use crate::numeric::{C64, Stop, tolerance};

/// The parameter a root locus sweeps when none is named.
pub const DEFAULT_LOCUS_PARAM: ParamName = ParamName::TH;
/// A design map's axes when none are named: the onset temperature for each piston friction.
pub const DEFAULT_MAP_AXES: (ParamName, ParamName) = (ParamName::TH, ParamName::BP);

/// `POST /api/analysis` and `POST /api/locus` (a GET writes the same in its query string).
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct AnalysisRequest {
    /// Preset to start from (default b10b).
    #[serde(default)]
    pub preset: Option<PresetId>,
    #[serde(default)]
    pub params: Overrides,
    /// The root locus (default: T_h over its shown range).
    #[serde(default)]
    pub locus: LocusOptions,
    /// What the piston drives (default: nothing, the bare engine of the paper). Every figure is
    /// then of the machine with its load.
    #[serde(default)]
    pub load: Load,
    /// The stroke the load's power is given for (default: the piston's default end stop).
    #[serde(default)]
    pub linear: LinearOptions,
}

/// What an analysis or locus request asks beyond the engine: the sweep, the load, the stroke.
#[derive(Debug, Clone, Copy)]
pub struct Asked {
    pub locus: Sweep,
    pub load: Load,
    pub y_amplitude_m: Option<f64>,
}

/// A root locus: every field may be left out (T_h, over the parameter's shown range with its
/// spacing, 400 points).
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct LocusOptions {
    /// The parameter or load field swept (default t_h): `b_p`, `load.load_resistance_ohm`.
    pub param: Option<Field>,
    /// Start of the sweep, SI units.
    pub from: Option<f64>,
    /// End of the sweep, SI units.
    pub to: Option<f64>,
    /// Points of the sweep (default 400).
    #[cfg_attr(feature = "openapi", schema(minimum = 2, maximum = 5000))]
    pub points: Option<usize>,
    pub spacing: Option<Spacing>,
}

/// One axis of a design map: every field may be left out (the parameter's shown range with its
/// spacing, 200 cells).
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct AxisOptions {
    /// The parameter or load field along the axis (default t_h along x, b_p along y).
    pub param: Option<Field>,
    pub from: Option<f64>,
    pub to: Option<f64>,
    /// Cells along the axis (default 200).
    #[cfg_attr(feature = "openapi", schema(minimum = 2, maximum = 400))]
    pub points: Option<usize>,
    pub spacing: Option<Spacing>,
}

/// `POST /api/design-map` (a GET writes the same in its query string: `x_param=t_h&y_points=100`).
#[derive(Debug, Clone, Default, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct DesignMapRequest {
    #[serde(default)]
    pub preset: Option<PresetId>,
    #[serde(default)]
    pub params: Overrides,
    /// What the piston drives (default none).
    #[serde(default)]
    pub load: Load,
    #[serde(default)]
    pub x: AxisOptions,
    #[serde(default)]
    pub y: AxisOptions,
}

/// The sweep that options ask for, over `param`'s shown range where they leave its ends out.
#[allow(clippy::too_many_arguments)]
fn sweep(
    p: &Params,
    load: &Load,
    prefix: &str,
    max_points: usize,
    param: Field,
    from: Option<f64>,
    to: Option<f64>,
    points: usize,
    spacing: Option<Spacing>,
) -> Result<Sweep, AnalysisError> {
    let shown = Sweep::shown_of(p, param, points);
    let s = Sweep {
        from: from.unwrap_or(shown.from),
        to: to.unwrap_or(shown.to),
        spacing: spacing.unwrap_or(shown.spacing),
        ..shown
    }
    .within_domain(p);
    s.check(p, load, prefix, max_points)?;
    Ok(s)
}

impl LocusOptions {
    pub fn resolve(&self, p: &Params, load: &Load) -> Result<Sweep, AnalysisError> {
        sweep(
            p,
            load,
            "locus",
            MAX_POINTS,
            self.param.unwrap_or(DEFAULT_LOCUS_PARAM.into()),
            self.from,
            self.to,
            self.points.unwrap_or(DEFAULT_POINTS),
            self.spacing,
        )
    }
}

impl AxisOptions {
    pub fn resolve(
        &self,
        p: &Params,
        load: &Load,
        name: &str,
        default: ParamName,
    ) -> Result<Sweep, AnalysisError> {
        sweep(
            p,
            load,
            name,
            MAX_SIDE,
            self.param.unwrap_or(default.into()),
            self.from,
            self.to,
            self.points.unwrap_or(DEFAULT_SIDE),
            self.spacing,
        )
    }
}

/// Where the swept parameter's current value sits on the locus, and the poles there.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Operating {
    /// Null for a load field the load leaves out (a tuning capacitor swept onto a load without).
    pub value: Option<f64>,
    pub poles: Vec<Pole>,
}

/// A root locus with the operating point marked.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct LocusResponse {
    /// Shared with the memo: a drag of the swept parameter sends the same locus each time.
    #[serde(flatten)]
    pub locus: Arc<Locus>,
    pub operating: Operating,
    /// The sweep's ends moved inside the model's domain (T_h above T_k), if any.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub clipped: Vec<Clipped>,
}

/// Everything one redraw of the dashboard needs.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct AnalysisResponse {
    #[serde(flatten)]
    pub summary: Summary,
    pub params: ParamValues,
    pub preset: PresetRef,
    pub bode: Bode,
    pub locus: LocusResponse,
    /// Each parameter's shown range for this engine: the page's sliders and the default sweeps.
    pub ranges: BTreeMap<ParamName, Range>,
    /// The load the figures are of (left out for the bare engine).
    #[serde(skip_serializing_if = "Load::is_none")]
    pub load: Load,
    /// The load's power at the stroke, and the matched load (left out for the bare engine).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub power: Option<Power>,
}

pub fn resolve_analysis(
    req: AnalysisRequest,
    problems: &mut Vec<Problem>,
) -> Option<Resolved<Asked>> {
    let (preset, params) = engine::resolve(req.preset, &req.params, problems);
    let locus = engine::check(params.as_ref(), preset, problems, |p| {
        req.locus.resolve(p, &req.load)
    });
    let load = engine::load(req.load, problems);
    let y = req.linear.y_amplitude_m;
    engine::positive("linear.y_amplitude_m", y, "metres", problems);
    load?;
    Some(Resolved {
        preset,
        params: params?,
        part: Asked {
            locus: locus?,
            load: req.load,
            y_amplitude_m: y,
        },
    })
}

pub fn analysis(r: Resolved<Asked>, cx: &Context) -> Result<AnalysisResponse, ApiError> {
    let Asked {
        locus: sweep,
        load,
        y_amplitude_m,
    } = r.part;
    let (summary, bode) = summarize_loaded(&r.params, &load, tolerance::BODE_POINTS)?;
    let locus = cx.loci.locus(&r.params, &load, &sweep)?;
    let operating = Operating {
        value: sweep.param.value(&r.params, &load),
        poles: summary.poles.clone(),
    };
    let power = if load.is_none() {
        None
    } else {
        let y = y_amplitude_m.unwrap_or_else(|| default_stop_m(&r.params));
        let dominant = C64::new(summary.growth_rate_per_s, summary.w_rad_s);
        Some(power(&r.params, &load, dominant, &summary.coefficients, y)?)
    };
    Ok(AnalysisResponse {
        summary,
        params: r.params.values(),
        preset: r.preset.into(),
        bode,
        locus: LocusResponse {
            locus,
            operating,
            clipped: sweep.clipped("locus", &r.params),
        },
        ranges: ranges::all_shown(&r.params),
        load,
        power,
    })
}

pub fn locus(r: Resolved<Asked>, cx: &Context) -> Result<LocusResponse, ApiError> {
    let Asked {
        locus: sweep, load, ..
    } = r.part;
    let l = cx.loci.locus(&r.params, &load, &sweep)?;
    let poles = machine_closed_loop(&linear_loaded(&r.params, &load)?)?;
    Ok(LocusResponse {
        locus: l,
        operating: Operating {
            value: sweep.param.value(&r.params, &load),
            poles: poles.iter().map(|&z| Pole::new(z)).collect(),
        },
        clipped: sweep.clipped("locus", &r.params),
    })
}

pub fn resolve_design_map(
    req: DesignMapRequest,
    problems: &mut Vec<Problem>,
) -> Option<Resolved<(Load, Sweep, Sweep)>> {
    let (preset, params) = engine::resolve(req.preset, &req.params, problems);
    problems.extend(req.load.problems().into_iter().map(Problem::from));
    let load = req.load;
    let x = engine::check(params.as_ref(), preset, problems, |p| {
        req.x.resolve(p, &load, "x", DEFAULT_MAP_AXES.0)
    });
    let y = engine::check(params.as_ref(), preset, problems, |p| {
        req.y.resolve(p, &load, "y", DEFAULT_MAP_AXES.1)
    });
    Some(Resolved {
        preset,
        params: params?,
        part: (load, x?, y?),
    })
}

pub fn map(r: Resolved<(Load, Sweep, Sweep)>, stop: &Stop) -> Result<DesignMap, ApiError> {
    let (load, x, y) = r.part;
    let mut map = design_map_until(&r.params, &load, &x, &y, stop)?;
    map.clipped = [x.clipped("x", &r.params), y.clipped("y", &r.params)].concat();
    Ok(map)
}

/// A locus memo for the redraw path. A locus over parameter q does not depend on q's own value,
/// so while a user drags the slider of the swept parameter (the default view: T_h swept, T_h
/// dragged), every redraw asks for the same locus: it is computed once and served from here.
#[derive(Default)]
pub struct LocusCache {
    map: std::sync::Mutex<std::collections::HashMap<LocusKey, Arc<Locus>>>,
}

/// Entries kept before the memo is emptied and starts again (a locus is ~30 KB).
const LOCUS_CACHE_CAPACITY: usize = 256;

#[derive(Clone, PartialEq, Eq, Hash)]
struct LocusKey {
    /// Every parameter's bits, the swept one zeroed.
    params: [u64; 14],
    /// The load's kind and its fields' bits, the swept one zeroed.
    load: (&'static str, Vec<Option<u64>>),
    param: Field,
    from: u64,
    to: u64,
    points: usize,
    log: bool,
}

impl LocusCache {
    pub fn locus(&self, p: &Params, load: &Load, req: &Sweep) -> Result<Arc<Locus>, AnalysisError> {
        let mut params = [0u64; 14];
        for (slot, name) in params.iter_mut().zip(ParamName::ALL) {
            if Field::Param(name) != req.param {
                *slot = p.get(name).to_bits();
            }
        }
        let key = LocusKey {
            params,
            load: (
                load.kind().kind,
                load.values()
                    .iter()
                    .map(|&(n, v)| v.filter(|_| Field::Load(n) != req.param).map(f64::to_bits))
                    .collect(),
            ),
            param: req.param,
            from: req.from.to_bits(),
            to: req.to.to_bits(),
            points: req.points,
            log: req.spacing == Spacing::Log,
        };
        if let Some(hit) = self.map.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
            return Ok(hit.clone());
        }
        let l = Arc::new(crate::analysis::locus::locus_loaded(p, load, req)?);
        let mut map = self.map.lock().unwrap_or_else(|e| e.into_inner());
        if map.len() >= LOCUS_CACHE_CAPACITY {
            map.clear();
        }
        map.insert(key, l.clone());
        Ok(l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::locus::locus_loaded;
    use crate::model::presets;

    #[test]
    fn the_locus_memo_keys_on_every_value_but_the_swept_one() {
        let cache = LocusCache::default();
        let p = presets::b10b().params;
        let sweep = Sweep::shown_of(&p, Field::Param(ParamName::TH), 9);
        let none = Load::None;
        let a = cache.locus(&p, &none, &sweep).unwrap();
        // T_h swept: its own value is not in the key.
        let dragged = p.with(ParamName::TH, 700.0).unwrap();
        assert!(Arc::ptr_eq(
            &a,
            &cache.locus(&dragged, &none, &sweep).unwrap()
        ));
        // Another k_d, another load: each its own locus, the one computed afresh.
        let stiffer = p.with(ParamName::KD, p.get(ParamName::KD) * 1.1).unwrap();
        let b = cache.locus(&stiffer, &none, &sweep).unwrap();
        assert_eq!(*b, locus_loaded(&stiffer, &none, &sweep).unwrap());
        assert_ne!(*a, *b);
        let (d2, d3) = (Load::Damper { b_load: 2.0 }, Load::Damper { b_load: 3.0 });
        let c2 = cache.locus(&p, &d2, &sweep).unwrap();
        let c3 = cache.locus(&p, &d3, &sweep).unwrap();
        assert_eq!(*c3, locus_loaded(&p, &d3, &sweep).unwrap());
        assert_ne!(*c2, *c3);
        // Every one is still held: asked again, the same answer, not a new one.
        for (q, load, held) in [(&p, &none, &a), (&stiffer, &none, &b), (&p, &d2, &c2)] {
            assert!(Arc::ptr_eq(held, &cache.locus(q, load, &sweep).unwrap()));
        }
    }
}
