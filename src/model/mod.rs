//! The engine: parameters, presets and the linear model of the paper.

pub mod linear;
pub mod params;
pub mod poly;
pub mod presets;

pub use linear::Linear;
pub use params::{FieldError, InvalidParams, ParamName, ParamValues, Params};
pub use poly::{C64, Poly, Rational};
pub use presets::Preset;
