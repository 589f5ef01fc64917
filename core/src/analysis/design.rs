//! Design to requirements: the parameters (and the load's fields) that make the loaded machine
//! meet stated requirements on its figures, optimising one figure or, without an objective,
//! staying nearest the current design. Powell's COBYLA (the `cobyla` crate: linear
//! approximations of the objective and of each requirement, the requirements kept as separate
//! constraints) runs from seeded starts in each variable's normalised coordinate — logarithmic
//! where its range starts above zero — and every design returned is checked by the full analysis
//! (`summarize_loaded`), whose figures are the ones reported.

use serde::{Deserialize, Serialize};
use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use super::critical::critical_value_loaded;
use super::error::AnalysisError;
use super::frequency::LoopRoots;
use super::margins::margins;
use super::monte_carlo::{generator, uniform};
use super::poles::{dominant, linear_loaded, machine_closed_loop, rhp_count};
use super::summary::summarize_loaded;
use crate::impl_finite;
use crate::model::{Field, Load, ParamName, ParamValues, Params};
use crate::nonlinear::engine::default_stop_m;
use crate::numeric::{Stop, tolerance};

/// A figure of the loaded machine that a requirement bounds or an objective optimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Figure {
    /// The onset T_h with the load, K.
    #[serde(rename = "onset_t_h_k")]
    OnsetTHK,
    /// The dominant pole's frequency, Hz.
    FrequencyHz,
    /// The dominant pole's real part, 1/s (positive: running).
    GrowthRatePerS,
    GainMarginDb,
    PhaseMarginDeg,
    /// The critical piston–wall damping with the load, N·s/m.
    #[serde(rename = "critical_b_p")]
    CriticalBP,
    /// The load's power at the stroke asked (`linear.y_amplitude_m`) and the dominant frequency, W.
    LoadPowerW,
    /// That power over the moving mass, W/kg.
    PowerDensityWPerKg,
    /// m_d + m_p and a load's own mass, kg.
    MovingMassKg,
}

/// What the page and the answers say of a figure: its label, its unit, and the smallest scale a
/// requirement on it is measured against (a bound's own size where larger).
pub struct FigureInfo {
    pub id: Figure,
    pub label: &'static str,
    pub unit: &'static str,
    pub scale: f64,
}

/// Every figure, in `Figure` order: the one list the API, its checks and the page read.
pub const FIGURES: [FigureInfo; 9] = {
    const fn f(id: Figure, label: &'static str, unit: &'static str, scale: f64) -> FigureInfo {
        FigureInfo {
            id,
            label,
            unit,
            scale,
        }
    }
    [
        f(Figure::OnsetTHK, "Onset T_h", "K", 1.0),
        f(Figure::FrequencyHz, "Frequency", "Hz", 0.1),
        f(Figure::GrowthRatePerS, "Growth rate", "1/s", 0.1),
        f(Figure::GainMarginDb, "Gain margin", "dB", 1.0),
        f(Figure::PhaseMarginDeg, "Phase margin", "°", 1.0),
        f(Figure::CriticalBP, "Critical b_p", "N·s/m", 0.01),
        f(Figure::LoadPowerW, "Load power", "W", 1e-3),
        f(Figure::PowerDensityWPerKg, "Power density", "W/kg", 1e-3),
        f(Figure::MovingMassKg, "Moving mass", "kg", 1e-3),
    ]
};

impl Figure {
    pub fn info(self) -> &'static FigureInfo {
        &FIGURES[self as usize]
    }

    /// Its name in a request.
    pub fn as_str(self) -> &'static str {
        match self {
            Figure::OnsetTHK => "onset_t_h_k",
            Figure::FrequencyHz => "frequency_hz",
            Figure::GrowthRatePerS => "growth_rate_per_s",
            Figure::GainMarginDb => "gain_margin_db",
            Figure::PhaseMarginDeg => "phase_margin_deg",
            Figure::CriticalBP => "critical_b_p",
            Figure::LoadPowerW => "load_power_w",
            Figure::PowerDensityWPerKg => "power_density_w_per_kg",
            Figure::MovingMassKg => "moving_mass_kg",
        }
    }

    /// The scale a margin against `bound` is measured in: the bound's size, at least the
    /// figure's own smallest scale.
    pub fn scale_of(self, bound: f64) -> f64 {
        bound.abs().max(self.info().scale)
    }

    /// Whether it exists only for a machine with a load.
    pub fn needs_load(self) -> bool {
        matches!(self, Figure::LoadPowerW | Figure::PowerDensityWPerKg)
    }
}

/// m_d + m_p and a load's own mass, kg.
fn moving_mass_kg(p: &Params, load: &Load) -> f64 {
    p.m_d + p.m_p + load.get("mass_kg").unwrap_or(0.0)
}

/// Every figure of one design; `None` where the machine has none (no crossing in the searched
/// range, no crossover of the loop, no load).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Figures {
    pub onset_t_h_k: Option<f64>,
    pub frequency_hz: Option<f64>,
    pub growth_rate_per_s: Option<f64>,
    pub gain_margin_db: Option<f64>,
    pub phase_margin_deg: Option<f64>,
    pub critical_b_p: Option<f64>,
    pub load_power_w: Option<f64>,
    pub power_density_w_per_kg: Option<f64>,
    pub moving_mass_kg: Option<f64>,
}
impl_finite!(Figures {
    onset_t_h_k,
    frequency_hz,
    growth_rate_per_s,
    gain_margin_db,
    phase_margin_deg,
    critical_b_p,
    load_power_w,
    power_density_w_per_kg,
    moving_mass_kg
});

impl Figures {
    pub fn get(&self, f: Figure) -> Option<f64> {
        match f {
            Figure::OnsetTHK => self.onset_t_h_k,
            Figure::FrequencyHz => self.frequency_hz,
            Figure::GrowthRatePerS => self.growth_rate_per_s,
            Figure::GainMarginDb => self.gain_margin_db,
            Figure::PhaseMarginDeg => self.phase_margin_deg,
            Figure::CriticalBP => self.critical_b_p,
            Figure::LoadPowerW => self.load_power_w,
            Figure::PowerDensityWPerKg => self.power_density_w_per_kg,
            Figure::MovingMassKg => self.moving_mass_kg,
        }
    }

    /// The figures of `wanted` (all of them for the full check) of the machine `p` with `load`,
    /// its power at piston amplitude `y`: each from the same function the analysis uses, and only
    /// what is asked computed (the onset's search is the costly one).
    pub fn of(p: &Params, load: &Load, y: f64, wanted: &[Figure]) -> Result<Self, AnalysisError> {
        let asks = |f: &[Figure]| f.iter().any(|w| wanted.contains(w));
        let mut out = Figures {
            moving_mass_kg: Some(moving_mass_kg(p, load)),
            ..Default::default()
        };
        use Figure::*;
        if asks(&[
            FrequencyHz,
            GrowthRatePerS,
            GainMarginDb,
            PhaseMarginDeg,
            LoadPowerW,
            PowerDensityWPerKg,
        ]) {
            let lin = linear_loaded(p, load)?;
            let poles = machine_closed_loop(&lin)?;
            let dom = dominant(&poles);
            out.frequency_hz = Some(dom.im / (2.0 * std::f64::consts::PI));
            out.growth_rate_per_s = Some(dom.re);
            if !load.is_none() {
                let w = dom.im.abs();
                let power = load.power(w, y).load_w;
                out.load_power_w = Some(power);
                out.power_density_w_per_kg = out.moving_mass_kg.map(|m| power / m);
            }
            if asks(&[GainMarginDb, PhaseMarginDeg]) {
                let m = margins(&lin, &LoopRoots::new(&lin)?, rhp_count(&poles) > 0)?;
                out.gain_margin_db = m.gain_margin_db;
                out.phase_margin_deg = m.phase_margin_deg;
            }
        }
        if asks(&[OnsetTHK]) {
            out.onset_t_h_k = critical_value_loaded(p, load, ParamName::TH)?.value;
        }
        if asks(&[CriticalBP]) {
            out.critical_b_p = critical_value_loaded(p, load, ParamName::BP)?.value;
        }
        Ok(out)
    }

    /// Every figure from the full analysis (the summary the page shows): the check of a design
    /// before it is returned.
    pub fn checked(p: &Params, load: &Load, y: f64) -> Result<Self, AnalysisError> {
        let (s, _) = summarize_loaded(p, load, 2)?;
        let mass = moving_mass_kg(p, load);
        let power = (!load.is_none()).then(|| load.power(s.w_rad_s.abs(), y).load_w);
        Ok(Figures {
            onset_t_h_k: s.critical.t_h,
            frequency_hz: Some(s.frequency_hz),
            growth_rate_per_s: Some(s.growth_rate_per_s),
            gain_margin_db: s.margins.gain_margin_db,
            phase_margin_deg: s.margins.phase_margin_deg,
            critical_b_p: s.critical.b_p,
            load_power_w: power,
            power_density_w_per_kg: power.map(|w| w / mass),
            moving_mass_kg: Some(mass),
        })
    }
}

/// A requirement's band: at least `min`, at most `max` (one or both).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Band {
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// One variable: a parameter or a load field, between `from` and `to` (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    pub field: Field,
    pub from: f64,
    pub to: f64,
}

impl Variable {
    /// Logarithmic when the range starts above zero.
    fn log(&self) -> bool {
        self.from > 0.0
    }

    /// The value at normalised coordinate `u` in [0, 1].
    pub fn at(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if self.log() {
            self.from * (self.to / self.from).powf(u)
        } else {
            self.from + (self.to - self.from) * u
        }
    }

    /// The normalised coordinate of `v`, clamped into [0, 1].
    pub fn coordinate(&self, v: f64) -> f64 {
        let u = if self.log() {
            (v.max(f64::MIN_POSITIVE) / self.from).ln() / (self.to / self.from).ln()
        } else {
            (v - self.from) / (self.to - self.from)
        };
        if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) }
    }

    /// The distance from `v0` to `v` the nearest design is measured in: ln(v/v0) on a log range,
    /// the change over the range's width on a linear one.
    fn step(&self, v0: f64, v: f64) -> f64 {
        if self.log() && v0 > 0.0 {
            (v / v0).ln()
        } else {
            (v - v0) / (self.to - self.from)
        }
    }
}

/// What the design optimises.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    Minimize(Figure),
    Maximize(Figure),
}

impl Objective {
    pub fn figure(self) -> Figure {
        match self {
            Objective::Minimize(f) | Objective::Maximize(f) => f,
        }
    }
}

/// A two-objective front: each `{"minimize" | "maximize": figure}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Pareto {
    pub x: Objective,
    pub y: Objective,
}

/// A design problem, checked.
#[derive(Debug, Clone)]
pub struct Problem {
    pub base: Params,
    pub load: Load,
    /// The stroke the load's power is figured at (`None`: each design's default stop).
    pub y_amplitude_m: Option<f64>,
    pub variables: Vec<Variable>,
    pub requirements: Vec<(Figure, Band)>,
    pub objective: Option<Objective>,
    /// A front between two objectives, of `front_points` designs, instead of one objective.
    pub pareto: Option<Pareto>,
    pub front_points: usize,
    pub seed: u64,
    pub starts: usize,
}

/// A requirement at one design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Met {
    pub value: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub met: bool,
    /// How far inside the band the value is (negative: outside), in the figure's unit: the
    /// smaller of value − min and max − value.
    pub slack: Option<f64>,
}
impl_finite!(Met {
    value,
    min,
    max,
    slack
});

/// One design.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Candidate {
    pub params: ParamValues,
    pub load: Load,
    /// The variables' values, by name.
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<String, f64>))]
    pub variables: BTreeMap<Field, f64>,
    pub figures: Figures,
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<String, Met>))]
    pub requirements: BTreeMap<Figure, Met>,
    /// The objective's figure (absent without an objective).
    pub objective: Option<f64>,
    /// The log distance from the current design: √Σ ln(v/v₀)² (a linear range's change over its
    /// width).
    pub distance: f64,
}
impl_finite!(Candidate {
    figures,
    objective,
    distance
});

/// The answer to a design problem.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Design {
    /// Whether the best design meets every requirement.
    pub feasible: bool,
    /// The best design (the least short of the requirements where none meets them).
    pub best: Option<Candidate>,
    /// Up to ten distinct designs, best first, feasible ones before the others.
    pub candidates: Vec<Candidate>,
    /// With `pareto`: the designs none of which is better in both objectives, best in x first
    /// (empty where the requirements cannot be met).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front: Option<Vec<Candidate>>,
    /// The requirements that limit the optimum (met with no room left) or, infeasible, those the
    /// best attempt falls short of.
    pub binding: Vec<Figure>,
    /// Infeasible: the requirements no design within the bounds meets even alone.
    pub unmet_alone: Vec<Figure>,
    /// Infeasible: the pairs of requirements each met alone that no design meets together.
    pub conflicts: Vec<[Figure; 2]>,
    pub reason: Option<String>,
    /// Machines evaluated by the solver.
    pub evaluations: usize,
    pub starts: usize,
    pub seed: u64,
}

/// One evaluated point of the search.
#[derive(Debug, Clone)]
struct Point {
    u: Vec<f64>,
    /// The requirements' normalised margins, one per side (≥ 0: met).
    margins: Vec<f64>,
    /// What is minimised: ± the objective's figure over its scale, or the squared distance.
    cost: f64,
}

impl Point {
    fn shortfall(&self) -> f64 {
        self.margins.iter().map(|m| (-m).max(0.0)).sum()
    }

    fn feasible(&self) -> bool {
        self.margins.iter().all(|&m| m >= 0.0)
    }
}

impl Problem {
    fn machine(&self, u: &[f64]) -> Option<(Params, Load)> {
        let (mut p, mut load) = (self.base, self.load);
        for (v, &u) in self.variables.iter().zip(u) {
            (p, load) = v.field.apply(&p, &load, v.at(u)).ok()?;
        }
        Some((p, load))
    }

    fn stroke(&self, p: &Params) -> f64 {
        self.y_amplitude_m.unwrap_or_else(|| default_stop_m(p))
    }

    fn wanted(&self) -> Vec<Figure> {
        let mut w: Vec<Figure> = self.requirements.iter().map(|(f, _)| *f).collect();
        w.extend(self.objective.map(Objective::figure));
        if let Some(p) = self.pareto {
            w.extend([p.x.figure(), p.y.figure()]);
        }
        w
    }

    /// The bounds of each requirement side, with the scale its margin is measured against.
    fn sides(&self) -> Vec<(Figure, f64, bool, f64)> {
        let mut out = Vec::new();
        for &(f, band) in &self.requirements {
            if let Some(min) = band.min {
                out.push((f, min, true, f.scale_of(min)));
            }
            if let Some(max) = band.max {
                out.push((f, max, false, f.scale_of(max)));
            }
        }
        out
    }

    /// The value a requirement judges: the figure, or where the onset search finds no crossing,
    /// the end of its range the engine lies beyond (running throughout: below the lowest T_h).
    fn judged(&self, f: Figure, figures: &Figures, p: &Params, load: &Load) -> Option<f64> {
        figures.get(f).or_else(|| {
            (f == Figure::OnsetTHK).then(|| {
                let (lo, hi) = crate::model::ranges::searched(p, ParamName::TH);
                // The growth rate where the figures have it already, else its poles alone.
                let runs = figures
                    .growth_rate_per_s
                    .or_else(|| {
                        Figures::of(p, load, 0.0, &[Figure::GrowthRatePerS])
                            .ok()
                            .and_then(|g| g.growth_rate_per_s)
                    })
                    .is_some_and(|g| g > 0.0);
                if runs { lo } else { hi }
            })
        })
    }

    /// The point at `u`, its margins against `sides` (`Problem::sides`, made once per search).
    fn evaluate(
        &self,
        u: &[f64],
        sides: &[(Figure, f64, bool, f64)],
        objective_scale: f64,
        wanted: &[Figure],
    ) -> Point {
        let failed = Point {
            u: u.to_vec(),
            margins: vec![-tolerance::DESIGN_MISSING_MARGIN; sides.len()],
            cost: tolerance::DESIGN_MISSING_COST,
        };
        let Some((p, load)) = self.machine(u) else {
            return failed;
        };
        let Ok(figures) = Figures::of(&p, &load, self.stroke(&p), wanted) else {
            return failed;
        };
        let margins = sides
            .iter()
            .map(|&(f, bound, is_min, scale)| {
                self.judged(f, &figures, &p, &load)
                    .map_or(-tolerance::DESIGN_MISSING_MARGIN, |v| {
                        if is_min {
                            (v - bound) / scale
                        } else {
                            (bound - v) / scale
                        }
                    })
            })
            .collect();
        let cost = match self.objective {
            Some(Objective::Minimize(f)) => figures
                .get(f)
                .map_or(tolerance::DESIGN_MISSING_COST, |v| v / objective_scale),
            Some(Objective::Maximize(f)) => figures
                .get(f)
                .map_or(tolerance::DESIGN_MISSING_COST, |v| -v / objective_scale),
            None => self.distance(&p, &load).powi(2),
        };
        Point {
            u: u.to_vec(),
            margins,
            cost,
        }
    }

    fn distance(&self, p: &Params, load: &Load) -> f64 {
        self.variables
            .iter()
            .map(|v| {
                let v0 = v.field.value(&self.base, &self.load).unwrap_or(v.from);
                let now = v.field.value(p, load).unwrap_or(v0);
                v.step(v0, now).powi(2)
            })
            .sum::<f64>()
            .sqrt()
    }

    fn candidate(&self, u: &[f64]) -> Result<Candidate, AnalysisError> {
        let (p, load) = self
            .machine(u)
            .ok_or_else(|| AnalysisError::ill("a design outside the model's domain"))?;
        let figures = Figures::checked(&p, &load, self.stroke(&p))?;
        let requirements = self
            .requirements
            .iter()
            .map(|&(f, band)| {
                let value = figures.get(f);
                let judged = self.judged(f, &figures, &p, &load);
                let slack = judged.map(|v| {
                    let below = band.max.map_or(f64::INFINITY, |m| m - v);
                    let above = band.min.map_or(f64::INFINITY, |m| v - m);
                    below.min(above)
                });
                let met = slack.is_some_and(|s| s >= 0.0);
                (
                    f,
                    Met {
                        value,
                        min: band.min,
                        max: band.max,
                        met,
                        slack,
                    },
                )
            })
            .collect();
        Ok(Candidate {
            params: p.values(),
            load,
            variables: self
                .variables
                .iter()
                .map(|v| (v.field, v.field.value(&p, &load).unwrap_or(f64::NAN)))
                .collect(),
            objective: match self.objective {
                Some(Objective::Minimize(f) | Objective::Maximize(f)) => figures.get(f),
                None => None,
            },
            distance: self.distance(&p, &load),
            figures,
            requirements,
        })
    }

    /// Where each search starts: the current design (clamped into the bounds), then points drawn
    /// uniformly in the normalised coordinates from the seed's stream.
    fn start_points(&self) -> Vec<Vec<f64>> {
        let here: Vec<f64> = self
            .variables
            .iter()
            .map(|v| v.coordinate(v.field.value(&self.base, &self.load).unwrap_or(v.from)))
            .collect();
        let mut out = vec![here];
        for k in 1..self.starts {
            let mut rng = generator(self.seed, k);
            out.push(self.variables.iter().map(|_| uniform(&mut rng)).collect());
        }
        out
    }
}

/// How far a search is: each start's run counted against the runs it will make at most, and
/// the host told (`Stop::progress`).
struct Runs<'a> {
    stop: &'a Stop,
    done: Cell<usize>,
    total: Cell<usize>,
}

impl<'a> Runs<'a> {
    fn new(stop: &'a Stop, total: usize) -> Self {
        Runs {
            stop,
            done: Cell::new(0),
            total: Cell::new(total),
        }
    }

    fn one(&self) {
        self.done.set(self.done.get() + 1);
        let total = self.total.get();
        self.stop.progress(self.done.get().min(total), total);
    }

    /// More runs than counted at first (an infeasible problem's diagnosis).
    fn more(&self, runs: usize) {
        self.total.set(self.total.get() + runs);
    }

    /// The work is over, however many runs it skipped.
    fn end(&self) {
        let total = self.total.get();
        self.stop.progress(total, total);
    }
}

/// The ends of the searches from `starts` (normalised coordinates), ranked — feasible ones by
/// cost, then the others by how far short they fall — one of each cluster, and the machines
/// evaluated.
fn solve(problem: &Problem, starts: &[Vec<f64>], runs: &Runs) -> (Vec<Point>, usize) {
    let n = problem.variables.len();
    let wanted = problem.wanted();
    let objective_scale = match problem.objective {
        Some(Objective::Minimize(f) | Objective::Maximize(f)) => starts
            .first()
            .and_then(|u| problem.machine(u))
            .and_then(|(p, l)| Figures::of(&p, &l, problem.stroke(&p), &[f]).ok())
            .and_then(|g| g.get(f))
            .map_or(f.info().scale, |v| f.scale_of(v)),
        None => 1.0,
    };
    let sides = problem.sides();
    let evaluations = RefCell::new(0usize);
    let last: RefCell<Option<Point>> = RefCell::new(None);
    // The best feasible point a search has met: COBYLA returns its last iterate, which may lie a
    // step away from a better point it passed (the current design, already feasible).
    let met: RefCell<Option<Point>> = RefCell::new(None);
    let eval = |u: &[f64]| -> Point {
        if let Some(p) = last.borrow().as_ref().filter(|p| p.u == u) {
            return p.clone();
        }
        *evaluations.borrow_mut() += 1;
        let p = problem.evaluate(u, &sides, objective_scale, &wanted);
        if p.feasible() && met.borrow().as_ref().is_none_or(|m| p.cost < m.cost) {
            *met.borrow_mut() = Some(p.clone());
        }
        *last.borrow_mut() = Some(p.clone());
        p
    };
    let mut ends: Vec<Point> = Vec::new();
    for start in starts {
        if runs.stop.requested() {
            break;
        }
        *met.borrow_mut() = None;
        let cost = |u: &[f64], _: &mut ()| eval(u).cost;
        // Each requirement side a constraint, aimed a little inside its bound
        // (`tolerance::DESIGN_INSIDE_REL`) so that the solver's last rounding leaves it met.
        let cons: Vec<Box<dyn cobyla::Func<()> + '_>> = (0..sides.len())
            .map(|k| {
                let eval = &eval;
                Box::new(move |u: &[f64], _: &mut ()| {
                    eval(u).margins[k] - tolerance::DESIGN_INSIDE_REL
                }) as Box<dyn cobyla::Func<()> + '_>
            })
            .collect();
        let cons: Vec<&dyn cobyla::Func<()>> = cons.iter().map(|c| c.as_ref()).collect();
        let x = match cobyla::minimize(
            cost,
            start,
            &vec![(0.0, 1.0); n],
            &cons,
            (),
            tolerance::DESIGN_EVALS_PER_VARIABLE * n.max(1),
            cobyla::RhoBeg::All(tolerance::DESIGN_RHO_BEGIN),
            Some(cobyla::StopTols {
                xtol_abs: vec![tolerance::DESIGN_X_TOL; n],
                ..Default::default()
            }),
        ) {
            Ok((_, x, _)) | Err((_, x, _)) => x,
        };
        // The last iterate, evaluated, is among the points met: the best feasible one is at
        // least as good where there is one.
        let end = eval(&x);
        ends.push(met.take().unwrap_or(end));
        runs.one();
    }
    ends.sort_by(|a, b| {
        b.feasible().cmp(&a.feasible()).then(if a.feasible() {
            a.cost.total_cmp(&b.cost)
        } else {
            a.shortfall().total_cmp(&b.shortfall())
        })
    });
    let mut distinct: Vec<Point> = Vec::new();
    for e in ends {
        let near = |d: &Point| {
            d.u.iter()
                .zip(&e.u)
                .all(|(a, b)| (a - b).abs() <= tolerance::DESIGN_DISTINCT)
        };
        if !distinct.iter().any(near) {
            distinct.push(e);
        }
    }
    (distinct, evaluations.into_inner())
}

/// Solves `problem`: each start's COBYLA run to `tolerance::DESIGN_X_TOL` in the normalised
/// coordinates (at most `tolerance::DESIGN_EVALS_PER_VARIABLE` evaluations per variable and
/// start), the distinct ends ranked, the best ten checked by the full analysis; with `pareto`,
/// the front between its two objectives instead of one best.
pub fn design(problem: &Problem, stop: &Stop) -> Result<Design, AnalysisError> {
    let front_runs = problem.pareto.map_or(0, |_| {
        let few = problem.starts.min(tolerance::DESIGN_FRONT_STARTS);
        2 * problem.starts + problem.front_points.max(2).saturating_sub(2) * (1 + few)
    });
    let runs = Runs::new(stop, problem.starts + front_runs);
    let (distinct, mut evaluations) = solve(problem, &problem.start_points(), &runs);
    let mut candidates = Vec::new();
    for point in distinct.iter().take(tolerance::DESIGN_CANDIDATES) {
        if let Ok(c) = problem.candidate(&point.u) {
            candidates.push(c);
        }
    }
    let best = candidates.first().cloned();
    let feasible = best
        .as_ref()
        .is_some_and(|b| b.requirements.values().all(|m| m.met));
    let binding = best
        .as_ref()
        .map_or_else(Vec::new, |b| binding_of(b, feasible));
    let (unmet_alone, conflicts) = if feasible || best.is_none() {
        (Vec::new(), Vec::new())
    } else {
        let (alone, pairs, more) = diagnose(problem, &runs);
        evaluations += more;
        (alone, pairs)
    };
    let reason = match &best {
        None => Some("no design inside the variables' bounds could be analysed".to_string()),
        Some(b) if !feasible => Some(shortfall_reason(b, &unmet_alone, &conflicts)),
        Some(_) => None,
    };
    let front = match problem.pareto {
        Some(pareto) if feasible => {
            let (front, more) = pareto_front(problem, pareto, &runs);
            evaluations += more;
            Some(front)
        }
        Some(_) => Some(Vec::new()),
        None => None,
    };
    runs.end();
    Ok(Design {
        feasible,
        best,
        candidates,
        front,
        binding,
        unmet_alone,
        conflicts,
        reason,
        evaluations,
        starts: problem.starts,
        seed: problem.seed,
    })
}

/// A two-objective front: `x` optimised while `y` is held to each of `points` levels between
/// its value at x's optimum and its own optimum (the ε-constraint method), each level's search
/// started from the last level's design and a few seeded points; dominated designs dropped.
fn pareto_front(problem: &Problem, pareto: Pareto, runs: &Runs) -> (Vec<Candidate>, usize) {
    let along = |objective: Objective, extra: Option<(Figure, Band)>| {
        let mut p = problem.clone();
        p.objective = Some(objective);
        p.pareto = None;
        if let Some((f, band)) = extra {
            match p.requirements.iter_mut().find(|(g, _)| *g == f) {
                Some((_, b)) => {
                    b.min = max_of(b.min, band.min);
                    b.max = min_of(b.max, band.max);
                }
                None => p.requirements.push((f, band)),
            }
        }
        p
    };
    let seeds = problem.start_points();
    let few = &seeds[..seeds.len().min(tolerance::DESIGN_FRONT_STARTS)];
    let mut evaluations = 0;
    let mut ends = |p: &Problem, starts: &[Vec<f64>]| {
        let (d, n) = solve(p, starts, runs);
        evaluations += n;
        d.into_iter().find(Point::feasible)
    };
    let y_figure = pareto.y.figure();
    let (Some(x_best), Some(y_best)) = (
        ends(&along(pareto.x, None), &seeds),
        ends(&along(pareto.y, None), &seeds),
    ) else {
        return (Vec::new(), evaluations);
    };
    let y_at = |u: &[f64]| {
        problem
            .machine(u)
            .and_then(|(m, l)| Figures::of(&m, &l, problem.stroke(&m), &[y_figure]).ok())
            .and_then(|f| f.get(y_figure))
    };
    let (Some(y_from), Some(y_to)) = (y_at(&x_best.u), y_at(&y_best.u)) else {
        return (Vec::new(), evaluations);
    };
    let mut points = vec![x_best.u.clone()];
    let mut last = x_best.u.clone();
    let levels = problem.front_points.max(2);
    for k in 1..levels - 1 {
        if runs.stop.requested() {
            break;
        }
        let eps = y_from + (y_to - y_from) * k as f64 / (levels - 1) as f64;
        let band = match pareto.y {
            Objective::Minimize(_) => Band {
                min: None,
                max: Some(eps),
            },
            Objective::Maximize(_) => Band {
                min: Some(eps),
                max: None,
            },
        };
        let mut starts = vec![last.clone()];
        starts.extend(few.iter().cloned());
        if let Some(end) = ends(&along(pareto.x, Some((y_figure, band))), &starts) {
            last = end.u.clone();
            points.push(end.u);
        }
    }
    points.push(y_best.u);
    let front: Vec<Candidate> = points
        .iter()
        .filter_map(|u| problem.candidate(u).ok())
        .filter(|c| c.requirements.values().all(|m| m.met))
        .collect();
    let value = |c: &Candidate, o: Objective| {
        let v = c.figures.get(o.figure()).unwrap_or(f64::NAN);
        if matches!(o, Objective::Maximize(_)) {
            v
        } else {
            -v
        }
    };
    let dominated = |c: &Candidate, by: &Candidate| {
        let (cx, cy, bx, by_) = (
            value(c, pareto.x),
            value(c, pareto.y),
            value(by, pareto.x),
            value(by, pareto.y),
        );
        bx >= cx && by_ >= cy && (bx > cx || by_ > cy)
    };
    let mut front: Vec<Candidate> = front
        .iter()
        .filter(|c| !front.iter().any(|d| dominated(c, d)))
        .cloned()
        .collect();
    front.sort_by(|a, b| value(b, pareto.x).total_cmp(&value(a, pareto.x)));
    front.dedup_by(|a, b| a.variables == b.variables);
    (front, evaluations)
}

fn max_of(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

fn min_of(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// The requirements that bind at `best`: unmet ones where it is infeasible, met ones with no
/// room left (slack within `tolerance::DESIGN_BINDING_REL` of the bound's scale) where it is not.
fn binding_of(best: &Candidate, feasible: bool) -> Vec<Figure> {
    best.requirements
        .iter()
        .filter(|(f, m)| {
            if !feasible {
                return !m.met;
            }
            let scale = m
                .min
                .into_iter()
                .chain(m.max)
                .map(|b| f.scale_of(b))
                .fold(0.0, f64::max);
            m.slack
                .is_some_and(|s| s <= tolerance::DESIGN_BINDING_REL * scale)
        })
        .map(|(f, _)| *f)
        .collect()
}

/// Which requirements of an infeasible problem no design meets even alone, and which pairs of
/// those met alone conflict: each searched as a problem of its own (no objective) from
/// `tolerance::DESIGN_DIAGNOSE_STARTS` of the starts. With the evaluations it took.
fn diagnose(problem: &Problem, runs: &Runs) -> (Vec<Figure>, Vec<[Figure; 2]>, usize) {
    let reqs = &problem.requirements;
    let k = reqs.len();
    if k < 2 {
        return (reqs.iter().map(|(f, _)| *f).collect(), Vec::new(), 0);
    }
    let starts: Vec<Vec<f64>> = problem
        .start_points()
        .into_iter()
        .take(tolerance::DESIGN_DIAGNOSE_STARTS)
        .collect();
    runs.more((k + k * (k - 1) / 2) * starts.len());
    let mut evaluations = 0;
    let mut meets = |subset: Vec<(Figure, Band)>| {
        let mut p = problem.clone();
        p.requirements = subset;
        p.objective = None;
        p.pareto = None;
        let (ends, n) = solve(&p, &starts, runs);
        evaluations += n;
        // A design met by the search is checked by the full analysis, as every design is.
        ends.iter().filter(|e| e.feasible()).any(|e| {
            p.candidate(&e.u)
                .is_ok_and(|c| c.requirements.values().all(|m| m.met))
        })
    };
    let alone: Vec<bool> = reqs.iter().map(|&r| meets(vec![r])).collect();
    let mut conflicts = Vec::new();
    for i in 0..k {
        for j in i + 1..k {
            if alone[i] && alone[j] && !meets(vec![reqs[i], reqs[j]]) {
                conflicts.push([reqs[i].0, reqs[j].0]);
            }
        }
    }
    let unmet = reqs
        .iter()
        .zip(&alone)
        .filter(|(_, ok)| !**ok)
        .map(|((f, _), _)| *f)
        .collect();
    (unmet, conflicts, evaluations)
}

/// Why the best attempt is not a design: each requirement it misses and by how much, and which
/// cannot be met alone or together.
fn shortfall_reason(best: &Candidate, unmet: &[Figure], conflicts: &[[Figure; 2]]) -> String {
    let missed: Vec<String> = best
        .requirements
        .iter()
        .filter(|(_, m)| !m.met)
        .map(|(f, m)| {
            let info = f.info();
            let short = m.slack.map_or("it has no value there".to_string(), |s| {
                format!("{:.4} {} short", -s, info.unit)
            });
            let reached = m
                .value
                .map_or("no value".to_string(), |v| format!("{v:.4} {}", info.unit));
            format!("{} ({}) reaches {reached}: {short}", f.as_str(), info.label)
        })
        .collect();
    let mut why = format!(
        "no design within the variables' bounds meets every requirement; the best attempt: {}",
        missed.join("; ")
    );
    if !unmet.is_empty() {
        let names: Vec<&str> = unmet.iter().map(|f| f.as_str()).collect();
        why += &format!(". Not met even alone: {}", names.join(", "));
    }
    if !conflicts.is_empty() {
        let pairs: Vec<String> = conflicts
            .iter()
            .map(|[a, b]| format!("{} with {}", a.as_str(), b.as_str()))
            .collect();
        why += &format!(". Met alone but not together: {}", pairs.join("; "));
    }
    why
}

/// One way to start (or stall) the engine: the fields changed, from what to what, and how far.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Change {
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<String, f64>))]
    pub from: BTreeMap<Field, f64>,
    #[cfg_attr(feature = "openapi", schema(value_type = BTreeMap<String, f64>))]
    pub to: BTreeMap<Field, f64>,
    /// The log distance of the change (as a design's `distance`).
    pub distance: f64,
    /// The changed machine's growth rate, 1/s (checked by the full analysis).
    pub growth_rate_per_s: f64,
    pub params: ParamValues,
    pub load: Load,
}
impl_finite!(Change {
    distance,
    growth_rate_per_s
});

/// "Start it here": the smallest changes of one field, and of two, that start a stalled engine
/// at its current T_h with the growth rate `target_per_s` (or stall a running one to
/// −`target_per_s`), each nearest by log distance, ranked.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct StartHere {
    pub running: bool,
    pub growth_rate_per_s: f64,
    /// The growth rate the changes reach: +margin to start a stalled engine, −margin to stall a
    /// running one.
    pub target_per_s: f64,
    /// Single-field changes, smallest first (at most `tolerance::START_HERE_RANKED`).
    pub single: Vec<Change>,
    /// Two-field changes, smallest first.
    pub pairs: Vec<Change>,
    pub evaluations: usize,
}
impl_finite!(StartHere {
    growth_rate_per_s,
    target_per_s
});

/// The range a field is varied over by default: a parameter's shown range, a load field's own
/// ((0, 0) for a field the load lacks).
pub fn shown_bounds(p: &Params, load: &Load, field: Field) -> (f64, f64) {
    match field {
        Field::Param(n) => {
            let r = crate::model::ranges::shown(p, n);
            (r.from, r.to)
        }
        Field::Load(name) => load
            .kind()
            .fields
            .iter()
            .find(|f| f.name == name)
            .map_or((0.0, 0.0), |f| (f.from, f.to)),
    }
}

/// The fields "Start it here" may change: every parameter but T_h (the engine is asked to start
/// where it is), and the load's fields it has.
fn changeable(load: &Load) -> Vec<Field> {
    ParamName::ALL
        .into_iter()
        .filter(|&n| n != ParamName::TH)
        .map(Field::Param)
        .chain(
            load.kind()
                .fields
                .iter()
                .filter(|f| load.get(f.name).is_some())
                .map(|f| Field::Load(f.name)),
        )
        .collect()
}

/// The smallest one- and two-field changes that start the engine `p` with `load` at its T_h to
/// a growth rate of `margin` (or stall a running one to −`margin`), each field over its shown
/// range (a load field over its own), `tolerance::START_HERE_STARTS` starts each.
pub fn start_here(
    p: &Params,
    load: &Load,
    margin: f64,
    stop: &Stop,
) -> Result<StartHere, AnalysisError> {
    let growth = Figures::of(p, load, 0.0, &[Figure::GrowthRatePerS])?
        .growth_rate_per_s
        .unwrap_or(0.0);
    let running = growth > 0.0;
    let band = if running {
        Band {
            min: None,
            max: Some(-margin),
        }
    } else {
        Band {
            min: Some(margin),
            max: None,
        }
    };
    let fields = changeable(load);
    let variable = |field: Field| {
        let (from, to) = shown_bounds(p, load, field);
        Variable { field, from, to }
    };
    // Fields whose range is a point (none, for the presets) cannot change.
    let fields: Vec<Field> = fields
        .into_iter()
        .filter(|&f| {
            let v = variable(f);
            v.from < v.to
        })
        .collect();
    let n = fields.len();
    let runs = Runs::new(
        stop,
        (n + n * n.saturating_sub(1) / 2) * tolerance::START_HERE_STARTS,
    );
    let mut evaluations = 0;
    let mut nearest = |vars: Vec<Variable>| -> Option<Change> {
        let problem = Problem {
            base: *p,
            load: *load,
            y_amplitude_m: None,
            variables: vars,
            requirements: vec![(Figure::GrowthRatePerS, band)],
            objective: None,
            pareto: None,
            front_points: 0,
            seed: super::monte_carlo::DEFAULT_SEED,
            starts: tolerance::START_HERE_STARTS,
        };
        let (ends, n) = solve(&problem, &problem.start_points(), &runs);
        evaluations += n;
        let end = ends.into_iter().find(Point::feasible)?;
        let c = problem.candidate(&end.u).ok()?;
        c.requirements.values().all(|m| m.met).then(|| Change {
            from: problem
                .variables
                .iter()
                .map(|v| (v.field, v.field.value(p, load).unwrap_or(f64::NAN)))
                .collect(),
            to: c.variables.clone(),
            distance: c.distance,
            growth_rate_per_s: c.figures.growth_rate_per_s.unwrap_or(f64::NAN),
            params: c.params,
            load: c.load,
        })
    };
    let rank = |mut v: Vec<Change>| {
        v.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        v.truncate(tolerance::START_HERE_RANKED);
        v
    };
    let single = rank(
        fields
            .iter()
            .filter_map(|&f| nearest(vec![variable(f)]))
            .collect(),
    );
    let mut pairs = Vec::new();
    for (i, &a) in fields.iter().enumerate() {
        for &b in &fields[i + 1..] {
            if stop.requested() {
                break;
            }
            pairs.extend(nearest(vec![variable(a), variable(b)]));
        }
    }
    runs.end();
    Ok(StartHere {
        running,
        growth_rate_per_s: growth,
        target_per_s: if running { -margin } else { margin },
        single,
        pairs: rank(pairs),
        evaluations,
    })
}
