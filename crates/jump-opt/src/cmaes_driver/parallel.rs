//! The parallel bridge: a leader `cmaes` instance evaluates a generation on the rayon pool, a
//! follower instance runs the same generation serially and is answered from the leader's
//! values, so the samples come out in sample order whatever the thread schedule (see the
//! [module documentation](super)).
//!
//! [`Pair`] is the two instances of one restart; [`Pair::evaluate`] runs a generation with
//! the objective, [`Pair::replay`] one with journaled values, and both check that the two
//! instances agree bit for bit before handing back the [`Drawn`] samples.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use cmaes::{CMAESOptions, DVector, ObjectiveFunction, ParallelObjectiveFunction, CMAES};

use super::error::{panic_message, DriverError};
use super::Objective;

/// Where a [`Bridge`] gets fitness values from.
enum Feed {
    /// Evaluate the objective (parallel calls); record `(x bits, f)` in call order.
    Live,
    /// Return these values in call order (serial calls come in sample order).
    Replay { values: Vec<f64>, next: usize },
    /// Return the value recorded for the exact bits of `x`.
    Lookup { map: HashMap<Vec<u64>, f64> },
}

struct BridgeState {
    feed: Feed,
    /// Live evaluations, in completion order (not deterministic; only used as a lookup table).
    live: Vec<(Vec<u64>, f64)>,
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
            feed: Feed::Live,
            live: Vec::new(),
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
        st.live.clear();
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
            live: std::mem::take(&mut st.live),
            serial: std::mem::take(&mut st.serial),
            fault: st.fault.take(),
            unread,
        }
    }
}

/// What a [`Bridge`] recorded during one generation.
struct Taken {
    /// Live evaluations `(x bits, f)`, in completion order.
    live: Vec<(Vec<u64>, f64)>,
    /// Serial calls `(x, f)`, in sample order.
    serial: Vec<(Vec<f64>, f64)>,
    /// First inconsistency seen.
    fault: Option<String>,
    /// Replay values not consumed.
    unread: usize,
}

/// The objective function a `cmaes` instance calls: answers from its [`Feed`].
struct Bridge<'a, O: ?Sized> {
    objective: &'a O,
    penalty: f64,
    state: Shared,
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

impl<O: Objective + ?Sized> Bridge<'_, O> {
    fn eval_objective(&self, x: &[f64]) -> f64 {
        let f = self.objective.evaluate(x);
        if f.is_finite() {
            f
        } else {
            self.penalty
        }
    }

    /// Called by `next()`: serial, in sample order.
    fn serial_eval(&self, x: &DVector<f64>) -> f64 {
        let xs = x.as_slice();
        let live = matches!(self.state.lock().feed, Feed::Live);
        let f = if live {
            self.eval_objective(xs)
        } else {
            let mut st = self.state.lock();
            let st = &mut *st;
            let got = match &mut st.feed {
                Feed::Live => None,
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

    /// Called by `next_parallel()`: any thread, any order.
    fn parallel_eval(&self, x: &DVector<f64>) -> f64 {
        let xs = x.as_slice();
        if !matches!(self.state.lock().feed, Feed::Live) {
            let mut st = self.state.lock();
            if st.fault.is_none() {
                st.fault = Some("parallel evaluation outside live mode".to_string());
            }
            return self.penalty;
        }
        let f = self.eval_objective(xs);
        self.state.lock().live.push((bits(xs), f));
        f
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
    leader: CMAES<Bridge<'a, O>>,
    follower: CMAES<Bridge<'a, O>>,
    lead_state: Shared,
    fol_state: Shared,
}

impl<'a, O: Objective + ?Sized> Pair<'a, O> {
    /// Two identical instances built from `options`.
    pub fn new(objective: &'a O, options: CMAESOptions, penalty: f64) -> Result<Self, DriverError> {
        let (lead_state, fol_state) = (Shared::new(), Shared::new());
        let bridge = |state: &Shared| Bridge {
            objective,
            penalty,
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
            leader,
            follower,
            lead_state,
            fol_state,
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

    /// Generation `g` with the objective: the leader evaluates in parallel on `pool`, the
    /// follower is answered from the leader's values.
    pub fn evaluate(
        &mut self,
        pool: &rayon::ThreadPool,
        g: usize,
        population: usize,
    ) -> Result<Drawn, DriverError> {
        self.lead_state.set_feed(Feed::Live);
        let leader = &mut self.leader;
        let lead_term = catch_unwind(AssertUnwindSafe(|| pool.install(|| leader.next_parallel())))
            .map_err(|p| DriverError::ObjectivePanicked(panic_message(p)))?;
        let Taken {
            live,
            fault: lead_fault,
            ..
        } = self.lead_state.take();
        if let Some(f) = lead_fault {
            return Err(DriverError::Internal(f));
        }
        if live.len() != population {
            return Err(DriverError::Internal(format!(
                "generation {g}: {} evaluations for a population of {population}",
                live.len()
            )));
        }
        let mut map: HashMap<Vec<u64>, f64> = HashMap::with_capacity(live.len());
        for (key, f) in live {
            if let Some(old) = map.insert(key, f) {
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

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn reason_names(t: &Option<cmaes::TerminationData>) -> Vec<String> {
    t.as_ref()
        .map(|d| d.reasons.iter().map(|r| format!("{r:?}")).collect())
        .unwrap_or_default()
}
