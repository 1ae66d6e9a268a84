//! Failed evaluations => why they failed: each kind of failure with its count, the first
//! sample that failed so (generation and place in it) and that rollout's own message.
//!
//! A failed rollout scores the failure penalty and the optimisation goes on, so the run only
//! counts it; [`OptimizeResult::failed`](crate::cmaes_driver::OptimizeResult::failed) keeps
//! the samples, up to [`FAILED_SAMPLES_KEPT`](crate::cmaes_driver::FAILED_SAMPLES_KEPT).
//! [`classify`] replays them after the run: the objective is deterministic, so each replay
//! fails exactly as the evaluation did, and the classes do not depend on the thread count.

use crate::balance::map_balanced;
use crate::cmaes_driver::FailedSample;
pub use crate::outcome::FailureKind;
use crate::rollout::{JumpProblem, RolloutReport};
use serde::{Deserialize, Serialize};

/// One kind of failure among a run's failed evaluations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailureClass {
    /// What failed.
    pub kind: FailureKind,
    /// How many of the classified samples failed so.
    pub count: usize,
    /// The first such sample's generation (global, from 0).
    pub generation: usize,
    /// Its place in that generation's samples (sample order, from 0).
    pub sample: usize,
    /// That rollout's message (which muscle, body or constraint, and when).
    pub detail: String,
    /// That sample, to replay it.
    pub x: Vec<f64>,
}

/// The kind of failure of one rollout and its message, or `None` if it did not fail.
pub fn of_report(report: &RolloutReport) -> Option<(FailureKind, String)> {
    report
        .failure
        .map(|k| (k, report.detail.clone().unwrap_or_else(|| k.hint().to_string())))
}

/// Replays `failed` on `threads` threads and groups them by kind: the most frequent first (ties
/// in the order of [`FailureKind`]), each with its first sample in sample order. The classes do
/// not depend on `threads` (if the threads cannot be started, the replays run on this one).
///
/// ```
/// # use std::sync::Arc;
/// use jump_opt::cmaes_driver::FailedSample;
/// use jump_opt::failure::{classify, FailureKind};
/// use jump_opt::rollout::{JumpProblem, JumpSettings};
/// # let model = strand_sim::Model::from_file(
/// #     concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/fish.json")).unwrap();
/// let problem = JumpProblem::new(Arc::new(model), JumpSettings::default()).unwrap();
/// // A sample of the wrong length is refused before any step.
/// let failed = [FailedSample { generation: 2, sample: 5, x: vec![0.0; 3] }];
/// let classes = classify(&problem, &failed, 2);
/// assert_eq!(classes[0].kind, FailureKind::Rejected);
/// assert_eq!((classes[0].count, classes[0].generation, classes[0].sample), (1, 2, 5));
/// ```
pub fn classify(problem: &JumpProblem, failed: &[FailedSample], threads: usize) -> Vec<FailureClass> {
    let replay = |_: usize, s: &FailedSample| match problem.rollout(&s.x) {
        Ok(r) => of_report(&r).unwrap_or((
            FailureKind::NotReproduced,
            format!("scored {} when replayed", r.objective),
        )),
        Err(e) => (FailureKind::Rejected, e.to_string()),
    };
    let order: Vec<usize> = (0..failed.len()).collect();
    let kinds = match rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
    {
        Ok(pool) => map_balanced(&pool, failed, &order, replay),
        Err(_) => failed.iter().enumerate().map(|(i, s)| replay(i, s)).collect(),
    };
    let mut classes: Vec<FailureClass> = Vec::new();
    for (s, (kind, detail)) in failed.iter().zip(kinds) {
        match classes.iter_mut().find(|c| c.kind == kind) {
            Some(c) => c.count += 1,
            None => classes.push(FailureClass {
                kind,
                count: 1,
                generation: s.generation,
                sample: s.sample,
                detail,
                x: s.x.clone(),
            }),
        }
    }
    classes.sort_by(|a, b| b.count.cmp(&a.count).then(a.kind.cmp(&b.kind)));
    classes
}
