//! The parallel bridge: a leader `cmaes` instance hands a generation's samples to the driver,
//! which evaluates them on the rayon pool with its own scheduling; a follower instance runs the
//! same generation serially and is answered from the leader's values, so the samples come out
//! in sample order whatever the thread schedule (see the [module documentation](super)).
//!
//! [`Pair`] is the two instances of one restart; [`Pair::evaluate`] runs a generation with
//! the objective, [`Pair::replay`] one with journaled values, and both check that the two
//! instances agree bit for bit before handing back the [`Drawn`] samples.
//!
//! # Scheduling
//!
//! `cmaes` 0.2 has no ask/tell interface: its `next_parallel()` draws the samples, evaluates
//! them with its own `par_iter` and updates the distribution in one call. The leader's
//! `next_parallel()` therefore runs on a *gate pool* of `population` threads whose objective
//! calls only register their sample and wait ([`gate`](super::gate)); the driver's thread
//! meanwhile collects the samples, evaluates them on the run's pool with
//! [`map_balanced`] (one rollout per scheduling step, any thread takes the next one, so the
//! generation's tail is at most one rollout per thread instead of one of rayon's chunks) and
//! publishes the values, which the waiting calls hand back to `cmaes`. Every value is the
//! objective's at the exact bits of its sample, so no result depends on the thread count, on
//! the evaluation order or on which batch a sample was evaluated in.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use cmaes::{CMAESOptions, DVector, ObjectiveFunction, ParallelObjectiveFunction, CMAES};

use super::bounds::{feasible, Bounds};
use super::error::{panic_message, DriverError};
use super::gate::{Gate, GateProbe, GateTiming};
use super::Objective;
use crate::balance::map_balanced;

/// Where a [`Bridge`] gets fitness values from.
enum Feed {
    /// No generation in progress: any call is a fault.
    Idle,
    /// Register each sample at the gate and return the value the driver publishes there
    /// (parallel calls).
    Gated(Arc<Gate>),
    /// Evaluate the objective in the call and record `(x, f)` at the gate (parallel calls,
    /// scheduled by `cmaes`' own `par_iter`: populations above [`GATE_MAX_THREADS`]).
    Live(Arc<Gate>),
    /// Return these values in call order (serial calls come in sample order).
    Replay { values: Vec<f64>, next: usize },
    /// Return the value recorded for the exact bits of `x`.
    Lookup { map: HashMap<Vec<u64>, f64> },
}

struct BridgeState {
    feed: Feed,
    /// Serial calls `(x, f)`, in call order = sample order.
    serial: Vec<(Vec<f64>, f64)>,
    /// First inconsistency seen, reported after the generation.
    fault: Option<String>,
}

/// The state of a [`Bridge`], shared between the bridge (owned by its `cmaes` instance) and
/// the [`Pair`] that sets its feed and takes what it recorded.
#[derive(Clone)]
struct Shared(Arc<Mutex<BridgeState>>);

impl Shared {
    fn new() -> Self {
        Shared(Arc::new(Mutex::new(BridgeState {
            feed: Feed::Idle,
            serial: Vec::new(),
            fault: None,
        })))
    }

    fn lock(&self) -> MutexGuard<'_, BridgeState> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn set_feed(&self, feed: Feed) {
        let mut st = self.lock();
        st.feed = feed;
        st.serial.clear();
        st.fault = None;
    }

    fn take(&self) -> Taken {
        let mut st = self.lock();
        let unread = match &st.feed {
            Feed::Replay { values, next } => values.len().saturating_sub(*next),
            _ => 0,
        };
        Taken {
            serial: std::mem::take(&mut st.serial),
            fault: st.fault.take(),
            unread,
        }
    }
}

/// What a [`Bridge`] recorded during one generation.
struct Taken {
    /// Serial calls `(x, f)`, in sample order.
    serial: Vec<(Vec<f64>, f64)>,
    /// First inconsistency seen.
    fault: Option<String>,
    /// Replay values not consumed.
    unread: usize,
}

/// The largest population evaluated through the gate (one gate thread per sample); larger
/// ones are evaluated by `cmaes`' `par_iter` directly, in its chunks.
pub(super) const GATE_MAX_THREADS: usize = 512;

/// The objective function a `cmaes` instance calls: answers from its [`Feed`].
struct Bridge<'a, O: ?Sized> {
    objective: &'a O,
    penalty: f64,
    bounds: Option<Bounds>,
    state: Shared,
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// The objective's value at the feasible point of sample `x` (see [`Bounds`]), non-finite
/// values replaced by `penalty`.
fn eval_objective<O: Objective + ?Sized>(
    objective: &O,
    penalty: f64,
    bounds: Option<&Bounds>,
    x: &[f64],
) -> f64 {
    let f = match bounds {
        Some(_) => objective.evaluate(&feasible(bounds, x)),
        None => objective.evaluate(x),
    };
    if f.is_finite() {
        f
    } else {
        penalty
    }
}

impl<O: Objective + ?Sized> Bridge<'_, O> {
    /// Called by `next()`: serial, in sample order.
    fn serial_eval(&self, x: &DVector<f64>) -> f64 {
        let xs = x.as_slice();
        let f = {
            let mut st = self.state.lock();
            let st = &mut *st;
            let got = match &mut st.feed {
                Feed::Idle | Feed::Gated(_) | Feed::Live(_) => None,
                Feed::Replay { values, next } => {
                    let v = values.get(*next).copied();
                    *next += 1;
                    v
                }
                Feed::Lookup { map } => map.get(&bits(xs)).copied(),
            };
            match got {
                Some(v) => v,
                None => {
                    if st.fault.is_none() {
                        st.fault = Some(match st.feed {
                            Feed::Idle | Feed::Gated(_) | Feed::Live(_) => {
                                "serial evaluation outside replay or lookup mode".to_string()
                            }
                            Feed::Replay { .. } => {
                                "cmaes asked for more samples than the journal line holds".to_string()
                            }
                            _ => "a sample of the serial instance was not evaluated by the \
                                  parallel instance (the two diverged)"
                                .to_string(),
                        });
                    }
                    // Any finite value keeps cmaes going; the fault aborts the run afterwards.
                    self.penalty
                }
            }
        };
        self.state.lock().serial.push((xs.to_vec(), f));
        f
    }

    /// Called by `next_parallel()` on a gate thread: any order.
    fn parallel_eval(&self, x: &DVector<f64>) -> f64 {
        let (gate, live) = {
            let mut st = self.state.lock();
            match &st.feed {
                Feed::Gated(gate) => (gate.clone(), false),
                Feed::Live(gate) => (gate.clone(), true),
                _ => {
                    if st.fault.is_none() {
                        st.fault = Some("parallel evaluation outside gated or live mode".to_string());
                    }
                    return self.penalty;
                }
            }
        };
        if live {
            let f = eval_objective(self.objective, self.penalty, self.bounds.as_ref(), x.as_slice());
            let slot = gate.register(x.as_slice());
            gate.publish(slot, &[f]);
            return f;
        }
        let slot = gate.register(x.as_slice());
        // `None`: the evaluation failed and the driver reports it after the generation; any
        // finite value lets cmaes finish the call.
        gate.wait(slot).unwrap_or(self.penalty)
    }
}

impl<O: Objective + ?Sized> ObjectiveFunction for Bridge<'_, O> {
    fn evaluate(&mut self, x: &DVector<f64>) -> f64 {
        self.serial_eval(x)
    }
}

impl<O: Objective + ?Sized> ParallelObjectiveFunction for Bridge<'_, O> {
    fn evaluate_parallel(&self, x: &DVector<f64>) -> f64 {
        self.parallel_eval(x)
    }
}

/// One generation's samples in sample order, once both instances agreed on it.
pub(super) struct Drawn {
    /// `(x, fitness)` per sample, fitness after penalty replacement.
    pub samples: Vec<(Vec<f64>, f64)>,
    /// The CMA-ES termination criteria that fired in this generation, by name.
    pub end_reasons: Vec<String>,
}

/// The leader and follower `cmaes` instances of one restart.
pub(super) struct Pair<'a, O: ?Sized> {
    objective: &'a O,
    penalty: f64,
    bounds: Option<Bounds>,
    leader: CMAES<Bridge<'a, O>>,
    follower: CMAES<Bridge<'a, O>>,
    lead_state: Shared,
    fol_state: Shared,
    /// The gate pool of the leader's `next_parallel()`, built at the first generation;
    /// `None` after that if the population is above [`GATE_MAX_THREADS`] or the threads could
    /// not be started (then `cmaes` evaluates on the run's pool in its own chunks).
    gate_pool: Option<rayon::ThreadPool>,
    gate_tried: bool,
}

impl<'a, O: Objective + ?Sized> Pair<'a, O> {
    /// Two identical instances built from `options`.
    pub fn new(
        objective: &'a O,
        options: CMAESOptions,
        penalty: f64,
        bounds: Option<Bounds>,
    ) -> Result<Self, DriverError> {
        let (lead_state, fol_state) = (Shared::new(), Shared::new());
        let bridge = |state: &Shared| Bridge {
            objective,
            penalty,
            bounds,
            state: state.clone(),
        };
        let leader = options
            .clone()
            .build(bridge(&lead_state))
            .map_err(|e| DriverError::Cmaes(format!("{e:?}")))?;
        let follower = options
            .build(bridge(&fol_state))
            .map_err(|e| DriverError::Cmaes(format!("{e:?}")))?;
        Ok(Pair {
            objective,
            penalty,
            bounds,
            leader,
            follower,
            lead_state,
            fol_state,
            gate_pool: None,
            gate_tried: false,
        })
    }

    /// The distribution mean (the follower's; equal to the leader's bit for bit).
    pub fn mean(&self) -> Vec<f64> {
        self.follower.mean().as_slice().to_vec()
    }

    /// The step size (the follower's).
    pub fn sigma(&self) -> f64 {
        self.follower.sigma()
    }

    /// Generation `g` with the objective: the leader hands its samples over through the gate,
    /// the driver evaluates them on `pool`, and the follower is answered from their values.
    /// A `probe` (tests only) sets the gate's timing and is told how the batches were taken.
    pub fn evaluate(
        &mut self,
        pool: &rayon::ThreadPool,
        g: usize,
        population: usize,
        probe: Option<&GateProbe>,
    ) -> Result<Drawn, DriverError> {
        if !self.gate_tried {
            self.gate_tried = true;
            // Idle threads that only wait at the gate: a small stack is plenty.
            self.gate_pool = (population <= GATE_MAX_THREADS)
                .then(|| {
                    rayon::ThreadPoolBuilder::new()
                        .num_threads(population)
                        .thread_name(|i| format!("jump-gate-{i}"))
                        .stack_size(256 * 1024)
                        .build()
                        .ok()
                })
                .flatten();
        }
        let Pair {
            objective,
            penalty,
            bounds,
            leader,
            lead_state,
            gate_pool,
            ..
        } = self;
        let (objective, penalty, bounds) = (*objective, *penalty, *bounds);
        let timing = probe.map_or_else(GateTiming::default, GateProbe::timing);
        let gate = Arc::new(Gate::new(population, timing));
        let (lead_term, evaluated) = match gate_pool {
            Some(gate_pool) => {
                lead_state.set_feed(Feed::Gated(gate.clone()));
                let gated = std::thread::scope(|s| {
                    let gate_l = &*gate;
                    let lead = s.spawn(move || {
                        let run = || gate_pool.install(|| leader.next_parallel());
                        let term = catch_unwind(AssertUnwindSafe(run));
                        gate_l.finish();
                        term
                    });
                    let evaluated = evaluate_batches(pool, &gate, objective, penalty, bounds.as_ref());
                    (lead.join(), evaluated)
                });
                if let Some(probe) = probe {
                    probe.record(gate.counts());
                }
                gated
            }
            None => {
                lead_state.set_feed(Feed::Live(gate.clone()));
                let run = || pool.install(|| leader.next_parallel());
                (Ok(catch_unwind(AssertUnwindSafe(run))), Ok(()))
            }
        };
        // Take the leader's fault before the feed is reset (which clears it).
        let Taken {
            fault: lead_fault, ..
        } = lead_state.take();
        lead_state.set_feed(Feed::Idle);
        evaluated?;
        let lead_term = lead_term
            .map_err(|p| DriverError::ObjectivePanicked(panic_message(p)))?
            .map_err(|p| DriverError::ObjectivePanicked(panic_message(p)))?;
        if let Some(f) = lead_fault {
            return Err(DriverError::Internal(f));
        }
        let live = gate.take_evaluated();
        if live.len() != population {
            return Err(DriverError::Internal(format!(
                "generation {g}: {} evaluations for a population of {population}",
                live.len()
            )));
        }
        let mut map: HashMap<Vec<u64>, f64> = HashMap::with_capacity(live.len());
        for (x, f) in live {
            let Some(f) = f else {
                return Err(DriverError::Internal(format!(
                    "generation {g}: a sample of the parallel instance was never evaluated"
                )));
            };
            if let Some(old) = map.insert(bits(&x), f) {
                if old.to_bits() != f.to_bits() {
                    return Err(DriverError::Internal(format!(
                        "generation {g}: the objective returned {old:e} and {f:e} for \
                         the same point; it must be deterministic"
                    )));
                }
            }
        }
        self.fol_state.set_feed(Feed::Lookup { map });
        let fol_term = self.follower.next();
        let fol = self.fol_state.take();
        if let Some(f) = fol.fault {
            return Err(DriverError::Internal(format!("generation {g}: {f}")));
        }
        self.agree(g, population, &lead_term, &fol_term, fol.serial)
    }

    /// Generation `g` from journaled fitness values (in sample order) instead of the
    /// objective: both instances run serially on `values`.
    pub fn replay(&mut self, values: &[f64], g: usize, population: usize) -> Result<Drawn, DriverError> {
        let feed = || Feed::Replay {
            values: values.to_vec(),
            next: 0,
        };
        self.lead_state.set_feed(feed());
        self.fol_state.set_feed(feed());
        let lead_term = self.leader.next();
        let fol_term = self.follower.next();
        let lead = self.lead_state.take();
        let fol = self.fol_state.take();
        if let Some(f) = lead.fault.or(fol.fault) {
            return Err(DriverError::ReplayMismatch {
                generation: g,
                reason: f,
            });
        }
        if lead.unread != 0 || fol.unread != 0 {
            return Err(DriverError::ReplayMismatch {
                generation: g,
                reason: "cmaes used fewer samples than the journal line holds".to_string(),
            });
        }
        self.agree(g, population, &lead_term, &fol_term, fol.serial)
    }

    /// Both instances must agree exactly: sample count, termination, step size and mean.
    fn agree(
        &self,
        g: usize,
        population: usize,
        lead_term: &Option<cmaes::TerminationData>,
        fol_term: &Option<cmaes::TerminationData>,
        samples: Vec<(Vec<f64>, f64)>,
    ) -> Result<Drawn, DriverError> {
        if samples.len() != population {
            return Err(DriverError::Internal(format!(
                "generation {g}: {} samples for a population of {population}",
                samples.len()
            )));
        }
        let lead_reasons = reason_names(lead_term);
        let fol_reasons = reason_names(fol_term);
        if lead_term.is_some() != fol_term.is_some()
            || lead_reasons != fol_reasons
            || self.leader.sigma().to_bits() != self.follower.sigma().to_bits()
            || !same_bits(self.leader.mean().as_slice(), self.follower.mean().as_slice())
        {
            return Err(DriverError::Internal(format!(
                "generation {g}: the parallel and serial CMA-ES instances diverged"
            )));
        }
        Ok(Drawn {
            samples,
            end_reasons: fol_reasons,
        })
    }
}

/// Evaluates the samples arriving at `gate`, batch by batch, on `pool` and publishes their
/// values; on a panic of the objective, aborts the gate (so the leader's calls return) and
/// reports it.
fn evaluate_batches<O: Objective + ?Sized>(
    pool: &rayon::ThreadPool,
    gate: &Gate,
    objective: &O,
    penalty: f64,
    bounds: Option<&Bounds>,
) -> Result<(), DriverError> {
    while let Some((first, xs)) = gate.next_batch() {
        // A fixed order (by the samples' bits) so that the schedule does not depend on the
        // order in which the gate threads happened to register.
        let keys: Vec<Vec<u64>> = xs.iter().map(|x| bits(x)).collect();
        let mut order: Vec<usize> = (0..xs.len()).collect();
        order.sort_by(|&a, &b| keys[a].cmp(&keys[b]));
        let run = || {
            map_balanced(pool, &xs, &order, |_, x| {
                eval_objective(objective, penalty, bounds, x)
            })
        };
        match catch_unwind(AssertUnwindSafe(run)) {
            Ok(values) => gate.publish(first, &values),
            Err(p) => {
                gate.abort();
                return Err(DriverError::ObjectivePanicked(panic_message(p)));
            }
        }
    }
    Ok(())
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn reason_names(t: &Option<cmaes::TerminationData>) -> Vec<String> {
    t.as_ref()
        .map(|d| d.reasons.iter().map(|r| format!("{r:?}")).collect())
        .unwrap_or_default()
}
