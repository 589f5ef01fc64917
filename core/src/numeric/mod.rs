//! The ground floor: numerical tolerances, finiteness, polynomials, root finding and the one
//! implementation of the elementary functions both hosts use. Every other module may import it;
//! it imports nothing above it.

pub mod dual;
pub mod finite;
pub mod fourier;
pub mod math;
pub mod poly;
pub mod roots;
pub mod tolerance;

pub use dual::{Dual, Real};
pub use poly::{C64, Poly, Rational};

/// A request from the host that long work stop early (its deadline passed, the client went away).
/// The loops that can run long — a design map's rows, a simulation's steps, a load sweep's
/// points, a fit's evaluations — check it; everything else is short enough to finish.
#[derive(Debug, Clone, Default)]
pub struct Stop(Option<std::sync::Arc<std::sync::atomic::AtomicBool>>);

impl Stop {
    /// Never requested: the work runs to its end.
    pub fn never() -> Self {
        Stop(None)
    }

    /// A stop the host may request later, through any clone of it.
    pub fn armed() -> Self {
        Stop(Some(Default::default()))
    }

    pub fn request(&self) {
        if let Some(flag) = &self.0 {
            flag.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }

    pub fn requested(&self) -> bool {
        self.0
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
    }
}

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
