//! The ground floor: numerical tolerances, finiteness, polynomials, root finding and the one
//! implementation of the elementary functions both hosts use. Every other module may import it;
//! it imports nothing above it.

pub mod finite;
pub mod math;
pub mod poly;
pub mod roots;
pub mod tolerance;

pub use poly::{C64, Poly, Rational};
