//! Beyond the linear paper: the engine's nonlinear time domain (eqs. (5), (6) with the full
//! Schmidt pressure of eq. (7)), bounded by end stops and the load, and the power it delivers.

pub mod contact;
pub mod control;
pub mod engine;
pub mod harmonic;
pub mod multi_harmonic;
pub mod power;
pub mod simulate;

pub use control::{ControlReport, Controller, ControllerOptions};
pub use engine::{Engine, SimConfig, SimOptions, ThStep};
pub use engine::{Linearized, linearize};
pub use harmonic::{HarmonicBalance, harmonic_balance};
pub use power::{LinearLoad, LoadPoint, LoadSweep, linear_load, load_sweep};
pub use simulate::{Cycle, Outcome, Simulation, Startup, simulate};
