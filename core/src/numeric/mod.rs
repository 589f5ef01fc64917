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
/// points, a fit's evaluations — check it; everything else is short enough to finish. It may
/// also carry where the host hears how far a long search is (`with_progress`: the page's worker
/// shows a design's progress bar by it).
#[derive(Debug, Clone, Default)]
pub struct Stop {
    flag: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    progress: Option<fn(usize, usize)>,
}

impl Stop {
    /// Never requested: the work runs to its end.
    pub fn never() -> Self {
        Stop::default()
    }

    /// A stop the host may request later, through any clone of it.
    pub fn armed() -> Self {
        Stop {
            flag: Some(Default::default()),
            progress: None,
        }
    }

    /// The same stop, telling `report(done, total)` how far the work that counts its steps is.
    pub fn with_progress(self, report: fn(usize, usize)) -> Self {
        Stop {
            progress: Some(report),
            ..self
        }
    }

    pub fn request(&self) {
        if let Some(flag) = &self.flag {
            flag.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }

    pub fn requested(&self) -> bool {
        self.flag
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
    }

    /// `done` of the work's `total` steps are done.
    pub fn progress(&self, done: usize, total: usize) {
        if let Some(report) = self.progress {
            report(done, total);
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    static REPORTED: AtomicUsize = AtomicUsize::new(0);

    fn report(done: usize, total: usize) {
        REPORTED.store(done * 1000 + total, Ordering::Relaxed);
    }

    #[test]
    fn a_stop_carries_its_progress_and_keeps_its_flag() {
        let s = Stop::armed().with_progress(report);
        s.progress(3, 7);
        assert_eq!(REPORTED.load(Ordering::Relaxed), 3007);
        assert!(!s.requested());
        s.clone().request();
        assert!(
            s.requested(),
            "with_progress keeps the flag the host requests through"
        );
        // Without a reporter, progress goes nowhere; never is never requested.
        let n = Stop::never();
        n.request();
        n.progress(1, 2);
        assert!(!n.requested());
        assert_eq!(REPORTED.load(Ordering::Relaxed), 3007);
    }

    #[test]
    fn a_log_grid_is_geometric_with_its_ends_exact() {
        let g = LogScale::new(1.0, 16.0).grid(5);
        assert_eq!(g.len(), 5);
        assert_eq!((g[0], g[4]), (1.0, 16.0));
        for (x, want) in g.iter().zip([1.0, 2.0, 4.0, 8.0, 16.0]) {
            assert!((x - want).abs() <= 4.0 * f64::EPSILON * want, "{g:?}");
        }
        assert_eq!(LogScale::new(0.1, 10.0).grid(0), vec![0.1, 10.0]);
    }
}
