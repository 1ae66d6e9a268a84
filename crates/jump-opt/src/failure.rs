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
use crate::rollout::{JumpProblem, RolloutReport};
use serde::{Deserialize, Serialize};
use strand_sim::StepError;

/// What made a rollout a failed evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// A strand segment carried more than
    /// [`MAX_TENSION_MULTIPLE`](crate::rollout::MAX_TENSION_MULTIPLE) times its muscle's
    /// `max_force`.
    MuscleTension,
    /// A body moved faster than [`MAX_BODY_SPEED_M_S`](crate::rollout::MAX_BODY_SPEED_M_S).
    BodySpeed,
    /// A step left a hinge gap or a ground penetration above the limit
    /// ([`StepError::ConstraintViolated`]).
    ConstraintViolated,
    /// Post-stabilisation could not project the positions ([`StepError::StabilizationFailed`]).
    StabilizationFailed,
    /// The velocity QP was not solved ([`StepError::SolverFailed`]).
    SolverFailed,
    /// A non-finite or exploding value appeared ([`StepError::Diverged`]).
    Diverged,
    /// The state or the excitation did not fit the model ([`StepError::StateShape`],
    /// [`StepError::ExcitationLength`]): a bug, never the samples' doing.
    StateMismatch,
    /// The rollout ended normally but its objective was not finite.
    NonFiniteObjective,
    /// The parameters were refused before any step (e.g. the wrong length).
    Rejected,
    /// The sample did not fail when replayed: the objective is not deterministic.
    NotReproduced,
}

impl FailureKind {
    /// The kind of a failed step.
    pub fn of_step_error(e: &StepError) -> Self {
        match e {
            StepError::SolverFailed { .. } => FailureKind::SolverFailed,
            StepError::Diverged { .. } => FailureKind::Diverged,
            StepError::StabilizationFailed { .. } => FailureKind::StabilizationFailed,
            StepError::ConstraintViolated { .. } => FailureKind::ConstraintViolated,
            StepError::ExcitationLength { .. } | StepError::StateShape { .. } => FailureKind::StateMismatch,
        }
    }

    /// Its name in result.json (snake case).
    ///
    /// ```
    /// use jump_opt::failure::FailureKind;
    /// assert_eq!(FailureKind::ConstraintViolated.name(), "constraint_violated");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            FailureKind::MuscleTension => "muscle_tension",
            FailureKind::BodySpeed => "body_speed",
            FailureKind::ConstraintViolated => "constraint_violated",
            FailureKind::StabilizationFailed => "stabilization_failed",
            FailureKind::SolverFailed => "solver_failed",
            FailureKind::Diverged => "diverged",
            FailureKind::StateMismatch => "state_mismatch",
            FailureKind::NonFiniteObjective => "non_finite_objective",
            FailureKind::Rejected => "rejected",
            FailureKind::NotReproduced => "not_reproduced",
        }
    }

    /// What usually causes it and what to try.
    pub fn hint(self) -> &'static str {
        match self {
            FailureKind::MuscleTension => {
                "a strand routed through nonsense or a passive curve far too strong: check the \
                 muscle's nodes, bodies, slack_length and fp_max"
            }
            FailureKind::BodySpeed => {
                "an unphysical force flung a body: check max_force against the bodies' masses"
            }
            FailureKind::ConstraintViolated => {
                "forces too strong for the bodies they act on at this time step (a smaller \
                 timestep, or less max_force on light bodies)"
            }
            FailureKind::StabilizationFailed => {
                "dependent constraints (a closed loop of hinges) or a non-finite correction: \
                 check the joints"
            }
            FailureKind::SolverFailed => {
                "the velocity QP had no solution: conflicting constraints, or forces too large \
                 for the time step"
            }
            FailureKind::Diverged => {
                "forces far too strong for the time step: a smaller timestep, or less max_force"
            }
            FailureKind::StateMismatch => "a bug in jump: please report it with the model",
            FailureKind::NonFiniteObjective => "a weight or penalty of the jump settings is not finite",
            FailureKind::Rejected => "the parameters do not fit the controls: a bug in the caller",
            FailureKind::NotReproduced => "the objective is not deterministic: a bug, please report it",
        }
    }
}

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
