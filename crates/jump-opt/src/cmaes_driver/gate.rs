//! The gate that lets the driver evaluate a generation with its own scheduling although `cmaes`
//! 0.2 has no ask/tell interface.
//!
//! `cmaes` reveals a generation's samples only by calling the objective, and wants each value
//! back from that same call. The leader instance's `next_parallel()` therefore runs on a
//! *gate pool* of at least `population` rayon threads: `cmaes` evaluates its samples with a
//! `par_iter`, and with that many threads rayon's splitter cuts the batch down to single
//! samples, so every sample's objective call is in flight at once. Each call only
//! [registers](Gate::register) its sample and [waits](Gate::wait) (the gate threads do no
//! work). The driver's thread takes the registered samples as a [batch](Gate::next_batch),
//! evaluates them on the run's pool with [`map_balanced`](crate::balance::map_balanced) and
//! [publishes](Gate::publish) the values, which the waiting calls return to `cmaes`.
//!
//! Populations above [`GATE_MAX_THREADS`](super::parallel::GATE_MAX_THREADS) (or when the gate
//! threads cannot be started) skip the gate: `cmaes` evaluates them on the run's pool in its own
//! chunks, and the gate only records `(x, f)`.
//!
//! A batch is normally the whole generation. If rayon ever started fewer calls at once (another
//! rayon version, a machine so loaded that the gate threads are not scheduled), the driver
//! takes what has arrived once no new sample came for [`STALL`]: the run goes on with smaller
//! batches instead of waiting forever. Only the grouping of the evaluations depends on this
//! timing, never a value: each value is the objective's at the exact bits of its sample.
//!
//! # Testing the fallback
//!
//! Normally every batch is the whole generation, so a test would practically never reach the
//! stall fallback. [`GateProbe`] (hidden from the documentation, passed with
//! [`Optimizer::gate_probe`](super::Optimizer::gate_probe)) forces it: a short stall, and
//! gate threads held back at [`Gate::register`] once `hold_after` samples have registered,
//! until the driver has taken a batch. The first batch of every gated generation is then
//! taken by the stall timeout and holds at most `hold_after` samples. The probe counts the
//! batches, so a test can check that the fallback really ran. Without a probe (every normal
//! run) the gate uses [`STALL`] and holds nothing back.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

/// How long the driver waits for a further sample before it evaluates an incomplete batch.
pub(super) const STALL: Duration = Duration::from_millis(200);

/// When a [`Gate`] takes an incomplete batch: the run's [`STALL`] and no hold, or a
/// [`GateProbe`]'s.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct GateTiming {
    /// How long no new sample may arrive before the pending ones are taken.
    stall: Duration,
    /// Samples beyond this many wait in [`Gate::register`] until a batch was taken.
    hold_after: Option<usize>,
}

impl Default for GateTiming {
    fn default() -> Self {
        GateTiming {
            stall: STALL,
            hold_after: None,
        }
    }
}

/// How one generation's gate batched its samples.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) struct BatchCounts {
    /// Batches evaluated.
    batches: usize,
    /// Batches taken because no sample arrived for the stall time, before the generation was
    /// complete (the fallback).
    stalled: usize,
}

/// Test seam, not for normal runs: forces the gate's stall fallback and counts how often it
/// ran (see the [module documentation](self)).
///
/// With a probe, the first batch of every gated generation is taken by the stall timeout (after
/// `stall`) with at most `hold_after` samples; the gate threads held back then register and
/// are evaluated in one or more later batches. Results must not change: every value is the
/// objective's at the exact bits of its sample. Populations evaluated without the gate
/// (above 512) are not affected and not counted.
#[doc(hidden)]
#[derive(Debug)]
pub struct GateProbe {
    timing: GateTiming,
    generations: AtomicUsize,
    batches: AtomicUsize,
    stalled: AtomicUsize,
}

impl GateProbe {
    /// A probe that takes a batch after `stall` without a new sample and holds every sample
    /// beyond the first `hold_after` of a generation back until a batch was taken.
    ///
    /// # Panics
    ///
    /// If `hold_after` is 0 (nothing could ever arrive).
    pub fn forcing_partial_batches(stall: Duration, hold_after: usize) -> Self {
        assert!(hold_after > 0, "hold_after must be at least 1");
        GateProbe {
            timing: GateTiming {
                stall,
                hold_after: Some(hold_after),
            },
            generations: AtomicUsize::new(0),
            batches: AtomicUsize::new(0),
            stalled: AtomicUsize::new(0),
        }
    }

    /// Generations evaluated through the gate so far.
    pub fn gated_generations(&self) -> usize {
        self.generations.load(Ordering::Relaxed)
    }

    /// Batches evaluated so far (at least one per gated generation).
    pub fn batches(&self) -> usize {
        self.batches.load(Ordering::Relaxed)
    }

    /// Batches taken by the stall fallback so far (incomplete generation, no sample for the
    /// stall time).
    pub fn stalled_batches(&self) -> usize {
        self.stalled.load(Ordering::Relaxed)
    }

    pub(super) fn timing(&self) -> GateTiming {
        self.timing
    }

    /// Adds one gated generation's counts.
    pub(super) fn record(&self, counts: BatchCounts) {
        self.generations.fetch_add(1, Ordering::Relaxed);
        self.batches.fetch_add(counts.batches, Ordering::Relaxed);
        self.stalled.fetch_add(counts.stalled, Ordering::Relaxed);
    }
}

/// A registered sample's slot, its index in registration order.
pub(super) type Slot = usize;

struct GateState {
    /// Samples in registration order (arbitrary, decided by the gate threads).
    xs: Vec<Vec<f64>>,
    /// Published values, by slot.
    values: Vec<Option<f64>>,
    /// Slots handed out in batches so far.
    taken: usize,
    /// Set when the leader's `next_parallel()` has returned (no more samples will come).
    leader_done: bool,
    /// Set when the batch evaluation failed: waiting calls return without a value.
    aborted: bool,
    /// When the last sample registered.
    last_arrival: Instant,
    /// How the batches were taken so far.
    counts: BatchCounts,
}

/// Meeting point of one generation's gated objective calls and the driver's evaluation.
pub(super) struct Gate {
    population: usize,
    timing: GateTiming,
    state: Mutex<GateState>,
    changed: Condvar,
}

impl Gate {
    /// An empty gate expecting `population` samples, taking incomplete batches as `timing`
    /// says.
    pub fn new(population: usize, timing: GateTiming) -> Self {
        Gate {
            population,
            timing,
            state: Mutex::new(GateState {
                xs: Vec::with_capacity(population),
                values: Vec::with_capacity(population),
                taken: 0,
                leader_done: false,
                aborted: false,
                last_arrival: Instant::now(),
                counts: BatchCounts::default(),
            }),
            changed: Condvar::new(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, GateState> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Registers sample `x` (a gate thread, inside `cmaes`). With a probe's `hold_after`, a
    /// sample beyond the first `hold_after` waits until a batch was taken (or the evaluation
    /// aborted).
    pub fn register(&self, x: &[f64]) -> Slot {
        let mut st = self.lock();
        if let Some(hold) = self.timing.hold_after {
            while st.taken == 0 && st.xs.len() >= hold && !st.aborted {
                st = self.changed.wait(st).unwrap_or_else(PoisonError::into_inner);
            }
        }
        st.xs.push(x.to_vec());
        st.values.push(None);
        st.last_arrival = Instant::now();
        self.changed.notify_all();
        st.xs.len() - 1
    }

    /// Waits for the value of `slot`; `None` if the evaluation was aborted.
    pub fn wait(&self, slot: Slot) -> Option<f64> {
        let mut st = self.lock();
        loop {
            if let Some(v) = st.values[slot] {
                return Some(v);
            }
            if st.aborted {
                return None;
            }
            st = self.changed.wait(st).unwrap_or_else(PoisonError::into_inner);
        }
    }

    /// Tells the driver that the leader's `next_parallel()` has returned.
    pub fn finish(&self) {
        self.lock().leader_done = true;
        self.changed.notify_all();
    }

    /// Makes every waiting and later [`wait`](Self::wait) return `None`.
    pub fn abort(&self) {
        self.lock().aborted = true;
        self.changed.notify_all();
    }

    /// The next batch to evaluate (the driver's thread): the first slot and copies of the
    /// samples registered since the last batch, once all `population` samples have arrived,
    /// the leader is done, or nothing arrived for [`STALL`] (a probe's stall time with a
    /// probe). `None` once the leader is done and every sample was handed out.
    pub fn next_batch(&self) -> Option<(Slot, Vec<Vec<f64>>)> {
        let stall = self.timing.stall;
        let mut st = self.lock();
        loop {
            let pending = st.xs.len() > st.taken;
            let complete = st.xs.len() >= self.population;
            let stalled = st.last_arrival.elapsed() >= stall;
            if pending && (complete || st.leader_done || stalled) {
                let first = st.taken;
                st.taken = st.xs.len();
                st.counts.batches += 1;
                if !(complete || st.leader_done) {
                    st.counts.stalled += 1;
                }
                if self.timing.hold_after.is_some() {
                    // Release the samples held back in `register`.
                    self.changed.notify_all();
                }
                return Some((first, st.xs[first..].to_vec()));
            }
            if st.leader_done {
                return None;
            }
            st = if pending {
                self.changed
                    .wait_timeout(st, stall)
                    .unwrap_or_else(PoisonError::into_inner)
                    .0
            } else {
                self.changed.wait(st).unwrap_or_else(PoisonError::into_inner)
            };
        }
    }

    /// Publishes the values of the batch that started at `first`, in batch order.
    pub fn publish(&self, first: Slot, values: &[f64]) {
        let mut st = self.lock();
        for (k, &v) in values.iter().enumerate() {
            st.values[first + k] = Some(v);
        }
        self.changed.notify_all();
    }

    /// Takes every registered sample with its value, in registration order (after the
    /// generation).
    pub fn take_evaluated(&self) -> Vec<(Vec<f64>, Option<f64>)> {
        let mut st = self.lock();
        let xs = std::mem::take(&mut st.xs);
        let values = std::mem::take(&mut st.values);
        xs.into_iter().zip(values).collect()
    }

    /// How the batches of this generation were taken.
    pub fn counts(&self) -> BatchCounts {
        self.lock().counts
    }
}
