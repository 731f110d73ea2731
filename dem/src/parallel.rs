//! The parallel scaffolding of a step: chunk sizes and thresholds, the raw pointer that carries
//! disjoint writes into threads, and the schedules a force evaluation runs its phases on.
//!
//! Every schedule runs the same groups in the same order per particle (see
//! [`crate::neighbor::blocks`]) and the same chunks of the particle pass, so which thread runs
//! what changes no result: the same bits on any thread count.

use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

/// Particles per chunk of the per-particle passes (fixed: results do not depend on it).
pub(crate) const PCHUNK: usize = 512;
/// Fewest pairs for which the pair phases run in parallel (below, a step is too short for
/// the synchronisation to pay: bed-small, 2,000 spheres, runs no faster on 2 threads).
pub(crate) const PAR_MIN_PAIRS: usize = 16_384;
/// Fewest particles for which the per-particle passes run in parallel.
pub(crate) const PAR_MIN_PARTICLES: usize = 4096;
/// Bodies per chunk of the parallel body passes.
const BODY_CHUNK: usize = 256;
/// Fewest bodies for which the body passes run in parallel.
const PAR_MIN_BODIES: usize = 1024;

/// A raw pointer shared by the threads of one pass, which write disjoint elements through it
/// (each use says why they are disjoint).
pub(crate) struct SendPtr<T>(pub(crate) *mut T);

impl<T> Clone for SendPtr<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for SendPtr<T> {}

impl<T> SendPtr<T> {
    /// The pointer (a method, so that closures capture the wrapper, not the raw field).
    #[inline(always)]
    pub(crate) fn get(self) -> *mut T {
        self.0
    }
}
// SAFETY: used only for disjoint writes (see each pass).
unsafe impl<T> Send for SendPtr<T> {}
unsafe impl<T> Sync for SendPtr<T> {}

/// `f(k)` for every body `k < n`, in parallel chunks when there are enough bodies and
/// threads. Each call must touch only body k's state (then the result is the same on any
/// thread count).
pub(crate) fn for_each_body(n: usize, f: impl Fn(usize) + Sync) {
    if rayon::current_num_threads() > 1 && n >= PAR_MIN_BODIES {
        (0..n.div_ceil(BODY_CHUNK)).into_par_iter().for_each(|c| {
            for k in c * BODY_CHUNK..((c + 1) * BODY_CHUNK).min(n) {
                f(k)
            }
        });
    } else {
        (0..n).for_each(f);
    }
}

/// The largest `f(k)` over the bodies `k < n`, chunked as [`for_each_body`] (a maximum is
/// exact in any order: the same on any thread count); 0 for no body.
pub(crate) fn max_over_bodies(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let chunk = |c: usize| (c * BODY_CHUNK..((c + 1) * BODY_CHUNK).min(n)).fold(0.0f64, |m, k| m.max(f(k)));
    if rayon::current_num_threads() > 1 && n >= PAR_MIN_BODIES {
        (0..n.div_ceil(BODY_CHUNK)).into_par_iter().map(chunk).reduce(|| 0.0, f64::max)
    } else {
        (0..n.div_ceil(BODY_CHUNK)).map(chunk).fold(0.0, f64::max)
    }
}

/// How one force evaluation spreads its pair phases and its particle pass over threads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Schedule {
    /// One thread, or too little work for threads to pay.
    Serial,
    /// One parallel iterator per phase, then one over chunks: safe when several worlds share
    /// the rayon pool (see `WorldConfig::exclusive_pool`).
    WorkStealing,
    /// One parallel region per evaluation: every thread takes groups of each phase from a
    /// shared counter, spin barriers separate the phases, thread 0 runs the far group, then
    /// the chunks of the particle pass are taken the same way (fastest, needs the pool alone).
    Exclusive,
}

impl Schedule {
    /// The schedule for `pairs` listed pairs and `particles` particles on the current pool.
    pub(crate) fn choose(pairs: usize, particles: usize, exclusive_pool: bool) -> Schedule {
        let threads = rayon::current_num_threads();
        // by size and thread count only: every schedule gives the same bits
        let par = threads > 1 && (pairs > PAR_MIN_PAIRS || particles >= PAR_MIN_PARTICLES);
        match (par, exclusive_pool) {
            (false, _) => Schedule::Serial,
            (true, false) => Schedule::WorkStealing,
            (true, true) => Schedule::Exclusive,
        }
    }
}

/// Runs the four pair phases of an evaluation (`group(g)` for every group of each; the groups
/// of one phase touch disjoint particles, the fourth phase is the serial far group), then
/// `chunk(c)` for every chunk `c < nchunks` of the particle pass. Returns when the pair phases
/// ended (for the stage times).
pub(crate) fn run_evaluation(
    schedule: Schedule,
    phases: [Range<usize>; 4],
    nchunks: usize,
    group: impl Fn(usize) + Sync,
    chunk: impl Fn(usize) + Sync,
) -> Instant {
    match schedule {
        Schedule::Serial => {
            for ph in phases {
                ph.for_each(&group);
            }
            let t_pairs = Instant::now();
            (0..nchunks).for_each(chunk);
            t_pairs
        }
        Schedule::WorkStealing => {
            for (k, ph) in phases.into_iter().enumerate() {
                if k < 3 && ph.len() > 1 {
                    ph.into_par_iter().for_each(&group);
                } else {
                    ph.for_each(&group);
                }
            }
            let t_pairs = Instant::now();
            (0..nchunks).into_par_iter().for_each(&chunk);
            t_pairs
        }
        Schedule::Exclusive => {
            let next: [AtomicUsize; 5] = Default::default();
            let barrier = SpinBarrier::new(rayon::current_num_threads());
            let mid = std::sync::Mutex::new(None);
            rayon::broadcast(|bc| {
                for (k, ph) in phases.iter().enumerate() {
                    if k == 3 {
                        if bc.index() == 0 {
                            ph.clone().for_each(&group);
                        }
                    } else {
                        loop {
                            let g = ph.start + next[k].fetch_add(1, Ordering::Relaxed);
                            if g >= ph.end {
                                break;
                            }
                            group(g);
                        }
                    }
                    barrier.wait();
                }
                if bc.index() == 0 {
                    *mid.lock().unwrap() = Some(Instant::now());
                }
                loop {
                    let c = next[4].fetch_add(1, Ordering::Relaxed);
                    if c >= nchunks {
                        break;
                    }
                    chunk(c);
                }
            });
            mid.into_inner().unwrap().unwrap_or_else(Instant::now)
        }
    }
}

/// A barrier that spins (the phases of one evaluation are short).
struct SpinBarrier {
    n: usize,
    count: AtomicUsize,
    generation: AtomicUsize,
}

impl SpinBarrier {
    fn new(n: usize) -> Self {
        SpinBarrier { n, count: AtomicUsize::new(0), generation: AtomicUsize::new(0) }
    }
    fn wait(&self) {
        let g = self.generation.load(Ordering::Acquire);
        if self.count.fetch_add(1, Ordering::AcqRel) + 1 == self.n {
            self.count.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
        } else {
            let mut spins = 0u32;
            while self.generation.load(Ordering::Acquire) == g {
                if spins < 1 << 12 {
                    std::hint::spin_loop();
                    spins += 1;
                } else {
                    std::thread::yield_now();
                }
            }
        }
    }
}
