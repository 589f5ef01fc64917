//! The core's CPU-bound work, off the threads that serve connections: each call runs on the
//! blocking pool, a few at once per lane (about as many as the machine has cores), the rest waiting in
//! line (first come, first served) up to a bound; beyond it the answer is a JSON 503 with
//! `Retry-After`. Two lanes, so that a redraw (a millisecond) never waits behind a load sweep (a
//! second): "quick" for analyses, loci, sensitivities and checks, "long" for the map, the
//! simulation, the sweep, the fit, the Monte Carlo and the harmonic balance.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use stirling_lab::api::Op;

/// Requests that may wait for a lane before the server answers 503.
pub const MAX_WAITING: usize = 64;

pub struct Lane {
    running: Arc<Semaphore>,
    waiting: AtomicUsize,
}

impl Lane {
    fn new(cores: usize) -> Self {
        Lane {
            running: Arc::new(Semaphore::new(cores)),
            waiting: AtomicUsize::new(0),
        }
    }

    /// A place to run, in turn, held until the work drops it (the next in line starts while this
    /// answer is still being sent); `None` when too many already wait.
    pub async fn enter(&self) -> Option<OwnedSemaphorePermit> {
        if self.waiting.fetch_add(1, Ordering::SeqCst) >= MAX_WAITING {
            self.waiting.fetch_sub(1, Ordering::SeqCst);
            return None;
        }
        let permit = self.running.clone().acquire_owned().await.ok();
        self.waiting.fetch_sub(1, Ordering::SeqCst);
        permit
    }
}

pub struct Lanes {
    quick: Lane,
    long: Lane,
}

impl Default for Lanes {
    fn default() -> Self {
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        Lanes {
            // Twice the cores: the next redraw is already waiting on a thread while one finishes
            // (with one per core, each hand-over left a core idle: 2,050 against 2,780 analyses/s).
            quick: Lane::new(2 * cores),
            long: Lane::new(cores),
        }
    }
}

impl Lanes {
    pub fn for_op(&self, op: Op) -> &Lane {
        match op {
            Op::DesignMap
            | Op::Simulate
            | Op::LoadSweep
            | Op::Fit
            | Op::MonteCarlo
            | Op::HarmonicBalance => &self.long,
            _ => &self.quick,
        }
    }
}
