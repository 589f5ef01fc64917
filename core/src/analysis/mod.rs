//! The paper's control analysis of the linear model: root locus, critical values, frequency
//! response, margins, and the operating summary that gathers them.

pub mod critical;
pub mod design;
pub mod design_map;
pub mod error;
pub mod fit;
pub mod frequency;
pub mod locus;
pub mod margins;
pub mod monte_carlo;
pub mod poles;
pub mod sensitivity;
pub mod summary;
pub mod transfer;

pub use critical::{Critical, CriticalValue};
pub use error::AnalysisError;
pub use frequency::{Bode, Nyquist};
pub use locus::{Locus, Sweep};
pub use margins::Margins;
pub use poles::Pole;
pub use summary::{Analysis, Summary, analyze, redraw, summarize, summarize_loaded};
