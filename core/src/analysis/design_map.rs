//! The design map: growth rate and frequency of the dominant pole over a grid of two quantities
//! — parameters or fields of the load (default T_h × b_p) — of the engine with its load, so the
//! running/stalled boundary can be seen at a glance. Each row is a sweep (poles tracked from cell
//! to cell), and rows are shared between the cores.

use serde::Serialize;
use std::f64::consts::PI;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::error::AnalysisError;
use super::locus::Sweep;
use super::poles::{Tracker, leading_pole, rhp_count};
use crate::impl_finite;
use crate::model::{Field, Load, ParamName, Params};
use crate::numeric::Stop;

/// Largest grid side.
pub const MAX_SIDE: usize = 400;
/// Grid side when none is asked for.
pub const DEFAULT_SIDE: usize = 200;

#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct DesignMap {
    /// A parameter or `load.<field>`.
    #[cfg_attr(feature = "openapi", schema(value_type = String))]
    pub x_param: Field,
    #[cfg_attr(feature = "openapi", schema(value_type = String))]
    pub y_param: Field,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Real part of the dominant pole, 1/s, row by row (y outer, x inner): > 0 where it runs;
    /// null where the two axes together leave the model's domain (T_h ≤ T_k, A_r ≥ A).
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub growth_rate_per_s: Vec<f64>,
    /// Frequency of the dominant pole pair, Hz, same layout.
    #[serde(serialize_with = "crate::numeric::finite::plot_samples")]
    pub frequency_hz: Vec<f64>,
    /// Share of the cells with an engine where it runs.
    pub running_fraction: f64,
    /// The axes' ends moved inside the model's domain (T_h above T_k), if any.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub clipped: Vec<super::locus::Clipped>,
}
impl_finite!(DesignMap {
    x,
    y,
    growth_rate_per_s,
    frequency_hz,
    running_fraction
});

/// The map of the bare engine `p` over `x` × `y` (the two parameters must differ).
pub fn design_map(p: &Params, x: &Sweep, y: &Sweep) -> Result<DesignMap, AnalysisError> {
    design_map_until(p, &Load::None, x, y, &Stop::never())
}

/// The map of `p` with `load` over `x` × `y`, given up between rows once `stop` is requested.
pub fn design_map_until(
    p: &Params,
    load: &Load,
    x: &Sweep,
    y: &Sweep,
    stop: &Stop,
) -> Result<DesignMap, AnalysisError> {
    let mut problems = Vec::new();
    for (name, axis) in [("x", x), ("y", y)] {
        if let Err(AnalysisError::Invalid { fields }) = axis.check(p, load, name, MAX_SIDE) {
            problems.extend(fields);
        }
    }
    if x.param == y.param {
        problems.push(crate::model::FieldError::new(
            "y.param",
            f64::NAN,
            "must differ from x.param",
        ));
    }
    AnalysisError::unless_any(problems)?;
    let (x_param, y_param) = (x.param, y.param);
    let (xs, ys) = (x.values(), y.values());
    let row = |yv: f64| -> Result<Vec<Cell>, AnalysisError> {
        AnalysisError::unless_stopped(stop)?;
        let Ok((base, base_load)) = y_param.apply(p, load, yv) else {
            return Ok(vec![None; xs.len()]);
        };
        // A machine with the load's states: each cell's leading eigenvalue (no tracker of a
        // fifth- or sixth-order machine in the workers' module, which the map alone would need).
        if base_load.states() == 0 {
            return cells(Tracker::<4>::loaded(&base, x_param, base_load), &xs);
        }
        xs.iter()
            .map(|&xv| {
                let Ok((q, l)) = x_param.apply(&base, &base_load, xv) else {
                    return Ok(None);
                };
                let lead = leading_pole(&q, &l)?;
                Ok(Some((
                    lead.re,
                    lead.im.abs() / (2.0 * PI),
                    rhp_count(&[lead]) > 0,
                )))
            })
            .collect()
    };
    // Rows are independent: on as many threads as the host has (one where there are none, as in
    // the browser's WebAssembly).
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .clamp(1, ys.len());
    let row = &row;
    let rows: Vec<Result<Vec<Cell>, AnalysisError>> = if threads == 1 {
        ys.iter().map(|&yv| row(yv)).collect()
    } else {
        let chunk = ys.len().div_ceil(threads);
        std::thread::scope(|s| {
            let handles: Vec<_> = ys
                .chunks(chunk)
                .map(|part| s.spawn(move || part.iter().map(|&yv| row(yv)).collect::<Vec<_>>()))
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("a design-map row does not panic"))
                .collect()
        })
    };
    let mut growth = Vec::with_capacity(xs.len() * ys.len());
    let mut freq = Vec::with_capacity(xs.len() * ys.len());
    let (mut running, mut engines) = (0, 0);
    for r in rows {
        for cell in r? {
            let (g, f, runs) = cell.unwrap_or((f64::NAN, f64::NAN, false));
            if cell.is_some() && !(g.is_finite() && f.is_finite()) {
                return Err(AnalysisError::ill(
                    "the design map produced a non-finite pole",
                ));
            }
            growth.push(g);
            freq.push(f);
            running += usize::from(runs);
            engines += usize::from(cell.is_some());
        }
    }
    if engines == 0 {
        AnalysisError::unless_any(vec![crate::model::FieldError::new(
            "y.to",
            y.to,
            "no cell of the map is a valid engine (T_h above T_k, A_r below A)",
        )])?;
    }
    Ok(DesignMap {
        x_param,
        y_param,
        running_fraction: running as f64 / engines as f64,
        x: xs,
        y: ys,
        growth_rate_per_s: growth,
        frequency_hz: freq,
        clipped: Vec::new(),
    })
}

type Cell = Option<(f64, f64, bool)>;

/// One row of the map: each cell the leading pole's growth rate and frequency, and whether it
/// runs — by the axis tolerance, as everywhere else, so that a lossless engine's poles on the
/// axis (a growth rate of ±1e-37 from rounding) are not counted as running. `None` where the two
/// axes together leave the model's domain (T_h × T_k, A × A_r): no engine there.
fn cells<const N: usize>(mut tracker: Tracker<N>, xs: &[f64]) -> Result<Vec<Cell>, AnalysisError> {
    xs.iter()
        .map(|&xv| match tracker.poles(xv) {
            Err(AnalysisError::Invalid { .. }) => Ok(None),
            Err(e) => Err(e),
            Ok(z) => {
                let lead = z.iter().fold(z[0], |m, r| if r.re > m.re { *r } else { m });
                Ok(Some((
                    lead.re,
                    lead.im.abs() / (2.0 * PI),
                    rhp_count(&[lead]) > 0,
                )))
            }
        })
        .collect()
}

/// T_h against b_p over their shown ranges: the onset temperature for each piston friction.
pub fn default_axes(p: &Params, side: usize) -> (Sweep, Sweep) {
    (
        Sweep::shown(p, ParamName::TH, side),
        Sweep::shown(p, ParamName::BP, side),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;

    #[test]
    fn the_b10b_map_runs_hot_and_smooth_and_stalls_cold_or_rough() {
        let p = presets::b10b().params;
        let (x, y) = default_axes(&p, 60);
        let m = design_map(&p, &x, &y).unwrap();
        assert_eq!(m.growth_rate_per_s.len(), 3600);
        let at = |i: usize, j: usize| m.growth_rate_per_s[j * 60 + i];
        assert!(at(59, 0) > 0.0, "hot, no piston friction: runs");
        assert!(at(0, 0) < 0.0, "just above T_k: stalled");
        assert!(at(30, 59) < 0.0, "b_p = 20: stalled");
        assert!(m.running_fraction > 0.05 && m.running_fraction < 0.95);
    }

    #[test]
    fn cells_outside_the_domain_are_no_engine_and_do_not_count() {
        // Hot enough that every T_k of the axis is a valid engine with the base's T_h.
        let p = presets::b10b().params.with(ParamName::TH, 1000.0).unwrap();
        let x = Sweep::new(ParamName::TH, 300.0, 900.0, 7);
        let y = Sweep::new(ParamName::TK, 250.0, 850.0, 7);
        let m = design_map(&p, &x, &y).unwrap();
        let (mut engines, mut running) = (0, 0);
        for (j, &t_k) in m.y.iter().enumerate() {
            for (i, &t_h) in m.x.iter().enumerate() {
                let (g, f) = (m.growth_rate_per_s[j * 7 + i], m.frequency_hz[j * 7 + i]);
                if t_h > t_k {
                    assert!(g.is_finite() && f > 0.0, "{t_h} {t_k}");
                    engines += 1;
                    // The cell is the engine there: the leading pole of that engine on its own.
                    let q = p.with(ParamName::TH, t_h).unwrap();
                    let q = q.with(ParamName::TK, t_k).unwrap();
                    let lin = super::super::poles::linear(&q).unwrap();
                    let lead = super::super::poles::closed_loop(&lin)
                        .unwrap()
                        .iter()
                        .map(|z| z.re)
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert!((g - lead).abs() <= 1e-9 * lead.abs().max(1.0), "{g} {lead}");
                    running += usize::from(g > 0.0);
                } else {
                    assert!(g.is_nan() && f.is_nan(), "{t_h} {t_k}: {g}");
                }
            }
        }
        assert_eq!(m.running_fraction, running as f64 / engines as f64);
        assert!(engines > 10 && running > 0 && running < engines);
        // Rows wholly outside give no engine at all: refused.
        let hot_cold = Sweep::new(ParamName::TK, 950.0, 1000.0, 3);
        assert!(design_map(&p, &x, &hot_cold).is_err());
    }

    #[test]
    fn bad_axes_are_named() {
        let p = presets::b10b().params;
        let (mut x, _) = default_axes(&p, 10);
        let y = x;
        x.points = 1000;
        let AnalysisError::Invalid { fields } = design_map(&p, &x, &y).unwrap_err() else {
            panic!()
        };
        let names: Vec<&str> = fields.iter().map(|f| f.field.as_str()).collect();
        assert_eq!(names, ["x.points", "y.param"]);
    }

    #[test]
    fn a_lossless_engine_s_poles_on_the_axis_do_not_count_as_running() {
        // No damping anywhere: over this k_d range the poles sit on the axis (the growth rate is
        // zero to rounding, some of it +1e-37) except below about 1346 N/m, where a pair leaves it.
        let p = presets::b10b_lossless();
        let x = Sweep::new(ParamName::KD, 1400.0, 1600.0, 8);
        let y = Sweep::new(ParamName::MP, 0.46, 0.47, 3);
        let m = design_map(&p, &x, &y).unwrap();
        assert!(m.growth_rate_per_s.iter().all(|g| g.abs() < 1e-20), "{m:?}");
        assert_eq!(m.running_fraction, 0.0);
        let x = Sweep::new(ParamName::KD, 1200.0, 1300.0, 8);
        assert_eq!(design_map(&p, &x, &y).unwrap().running_fraction, 1.0);
    }

    #[test]
    fn a_stop_requested_before_a_row_stops_the_map() {
        let p = presets::b10b().params;
        let (x, y) = default_axes(&p, 10);
        let stop = Stop::armed();
        assert!(design_map_until(&p, &Load::None, &x, &y, &stop).is_ok());
        stop.request();
        assert_eq!(
            design_map_until(&p, &Load::None, &x, &y, &stop),
            Err(AnalysisError::Stopped)
        );
    }
}
