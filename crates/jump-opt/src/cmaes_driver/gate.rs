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

use std::sync::{Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

/// How long the driver waits for a further sample before it evaluates an incomplete batch.
pub(super) const STALL: Duration = Duration::from_millis(200);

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
}

/// Meeting point of one generation's gated objective calls and the driver's evaluation.
pub(super) struct Gate {
    population: usize,
    state: Mutex<GateState>,
    changed: Condvar,
}

impl Gate {
    /// An empty gate expecting `population` samples.
    pub fn new(population: usize) -> Self {
        Gate {
            population,
            state: Mutex::new(GateState {
                xs: Vec::with_capacity(population),
                values: Vec::with_capacity(population),
                taken: 0,
                leader_done: false,
                aborted: false,
                last_arrival: Instant::now(),
            }),
            changed: Condvar::new(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, GateState> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Registers sample `x` (a gate thread, inside `cmaes`).
    pub fn register(&self, x: &[f64]) -> Slot {
        let mut st = self.lock();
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
    /// the leader is done, or nothing arrived for [`STALL`]. `None` once the leader is done
    /// and every sample was handed out.
    pub fn next_batch(&self) -> Option<(Slot, Vec<Vec<f64>>)> {
        let mut st = self.lock();
        loop {
            let pending = st.xs.len() > st.taken;
            let complete = st.xs.len() >= self.population;
            if pending && (complete || st.leader_done || st.last_arrival.elapsed() >= STALL) {
                let first = st.taken;
                st.taken = st.xs.len();
                return Some((first, st.xs[first..].to_vec()));
            }
            if st.leader_done {
                return None;
            }
            st = if pending {
                self.changed
                    .wait_timeout(st, STALL)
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
}
