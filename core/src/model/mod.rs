//! The engine: parameters, presets and the linear model of the paper.

pub mod field;
pub mod linear;
pub mod load;
pub mod params;
pub mod presets;
pub mod ranges;

pub use field::Field;
pub use linear::Linear;
pub use load::Load;
pub use params::{FieldError, InvalidParams, ParamName, ParamValues, Params};
pub use presets::{Preset, PresetId};
pub use ranges::{Range, Spacing};
