//! The ground floor: numerical tolerances, finiteness, polynomials, root finding and the one
//! implementation of the elementary functions both hosts use. Every other module may import it;
//! it imports nothing above it.

pub mod finite;
pub mod math;
pub mod poly;
pub mod roots;
pub mod tolerance;

pub use poly::{C64, Poly, Rational};

/// Points spaced evenly on a log scale between two positive ends.
#[derive(Debug, Clone, Copy)]
pub struct LogScale {
    lo: f64,
    hi: f64,
    ln_lo: f64,
    ln_span: f64,
}

impl LogScale {
    pub fn new(lo: f64, hi: f64) -> Self {
        LogScale {
            lo,
            hi,
            ln_lo: lo.ln(),
            ln_span: hi.ln() - lo.ln(),
        }
    }

    /// The point at fraction `t` of the scale: `lo` at 0, `hi` at 1, exactly.
    pub fn at(&self, t: f64) -> f64 {
        if t == 0.0 {
            self.lo
        } else if t == 1.0 {
            self.hi
        } else {
            (self.ln_lo + self.ln_span * t).exp()
        }
    }

    /// `n` points from `lo` to `hi` (at least two).
    pub fn grid(&self, n: usize) -> Vec<f64> {
        let n = n.max(2);
        (0..n).map(|i| self.at(i as f64 / (n - 1) as f64)).collect()
    }
}
