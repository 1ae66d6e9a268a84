//! The half-step check of an optimum: an optimum whose jump height (or distance) moves by more
//! than a couple of millimetres when it is replayed at half the model's time step lives in the
//! discretisation error, not in the physics. The length compared is the one the objective
//! scores ([`RolloutReport::scored_m`](crate::rollout::RolloutReport::scored_m)).
//!
//! [`half_step`] replays one parameter vector at the model's time step and at half of it.
//! [`select`] takes an optimisation's candidates (`jump optimize` gives it the run's 12 best
//! samples and every restart's best), checks them in order of fitness and returns the first
//! that holds ([`HalfStep::holds`]); if none does, it returns the best one and says so, so that a caller can
//! warn. Everything is deterministic: the same candidates give the same choice.
//!
//! ```
//! use std::sync::Arc;
//! use jump_opt::rollout::{JumpProblem, JumpSettings};
//! use jump_opt::step_check::{self, Candidate};
//!
//! let json = r#"{ "name": "hopper",
//!   "bodies": [
//!     { "name": "foot", "mass": 1.0, "inertia": 0.01, "size": [0.2, 0.04], "position": [0, 0.02] },
//!     { "name": "leg", "mass": 4.0, "inertia": 0.05, "size": [0.5, 0.06], "angle": 1.3 } ],
//!   "joints": [ { "name": "ankle", "parent": "foot", "child": "leg", "parent_anchor": [0, 0.02],
//!                 "child_anchor": [-0.25, 0], "limits": [0.3, 2.0] } ],
//!   "ground": { "friction_body": "foot", "friction_point": [0.1, -0.02], "contact_bodies": ["foot"] },
//!   "muscles": [ { "name": "calf", "max_force": 800, "optimal_length": 0.06, "slack_length": 0.2,
//!     "nodes": [ { "body": "leg", "point": [0.0, -0.03] }, { "body": "foot", "point": [-0.1, 0.0] } ] } ],
//!   "measures": [ { "name": "top", "body": "leg", "point": [0.25, 0] } ] }"#;
//! let model = Arc::new(strand_sim::Model::from_json_str(json).unwrap());
//! let settings = JumpSettings { knots: 4, t_max: 0.3, ..JumpSettings::default() };
//! let problem = JumpProblem::new(model, settings).unwrap();
//! let x = vec![0.5; problem.dim()];
//! let check = step_check::half_step(&problem, &x).unwrap();
//! println!("H {:.5} m, at half the step {:.5} m", check.score_m, check.half_step_score_m);
//!
//! let fitness = problem.rollout(&x).unwrap().objective;
//! let picked = step_check::select(&problem, &[Candidate { x: &x, fitness }], 0.002).unwrap();
//! assert_eq!(picked.checked.len(), 1);
//! assert_eq!(picked.holds, check.holds(0.002));
//! ```

use crate::rollout::{JumpError, JumpProblem, RolloutStopReason};
use std::sync::Arc;
use strand_sim::Model;

/// The default tolerance of [`select`]: 2 mm of the scored length (the jump height, or the
/// distance less the fall backwards).
pub const DEFAULT_TOLERANCE_M: f64 = 0.002;

/// The length one parameter vector's rollout scores (H, or D less the fall backwards) at the
/// model's time step and at half of it, and how each rollout stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfStep {
    /// Scored length at the model's time step, m.
    pub score_m: f64,
    /// Scored length at half the time step, m.
    pub half_step_score_m: f64,
    /// Why the rollout at the model's time step stopped.
    pub stop: RolloutStopReason,
    /// Why the rollout at half the time step stopped.
    pub half_step_stop: RolloutStopReason,
}

impl HalfStep {
    /// `|score(h / 2) - score(h)|`, m.
    pub fn change_m(&self) -> f64 {
        (self.half_step_score_m - self.score_m).abs()
    }

    /// Whether the optimum holds: the half-step rollout did not fail, falls exactly when the
    /// other does, and its score moves by at most `tolerance_m`.
    pub fn holds(&self, tolerance_m: f64) -> bool {
        !self.half_step_stop.is_failure()
            && (self.half_step_stop == RolloutStopReason::Fallen) == (self.stop == RolloutStopReason::Fallen)
            && self.change_m() <= tolerance_m
    }

    fn of(problem: &JumpProblem, fine: &JumpProblem, x: &[f64]) -> Result<HalfStep, JumpError> {
        let (coarse, half) = (problem.rollout(x)?, fine.rollout(x)?);
        Ok(HalfStep {
            score_m: coarse.scored_m(),
            half_step_score_m: half.scored_m(),
            stop: coarse.stop_reason,
            half_step_stop: half.stop_reason,
        })
    }
}

/// A candidate optimum: its parameters and its fitness at the model's time step.
#[derive(Debug, Clone, Copy)]
pub struct Candidate<'a> {
    /// Parameter vector.
    pub x: &'a [f64],
    /// Its objective (lower is better).
    pub fitness: f64,
}

/// What [`select`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// Index (into the candidates given) of the chosen one.
    pub chosen: usize,
    /// Whether the chosen candidate holds within the tolerance (false: none did, and the
    /// best by fitness was chosen).
    pub holds: bool,
    /// Every candidate checked, in the order checked: (index, its check).
    pub checked: Vec<(usize, HalfStep)>,
}

impl Selection {
    /// The chosen candidate's check.
    pub fn chosen_check(&self) -> HalfStep {
        self.checked
            .iter()
            .find(|(i, _)| *i == self.chosen)
            .map(|(_, c)| *c)
            .expect("the chosen candidate was checked")
    }
}

/// The same task on the same model with time step `h` (s).
pub fn at_timestep(problem: &JumpProblem, h: f64) -> Result<JumpProblem, JumpError> {
    let mut spec = problem.model().spec.clone();
    spec.timestep = h;
    let model = Model::from_spec(spec).map_err(|e| JumpError::Timestep {
        h,
        detail: e.to_string(),
    })?;
    JumpProblem::new(Arc::new(model), problem.settings().clone())
}

/// Replay `x` at the model's time step and at half of it.
pub fn half_step(problem: &JumpProblem, x: &[f64]) -> Result<HalfStep, JumpError> {
    let fine = at_timestep(problem, 0.5 * problem.model().spec.timestep)?;
    HalfStep::of(problem, &fine, x)
}

/// Check `candidates` in order of fitness (ties: in the order given) and choose the first that
/// holds at half the time step ([`HalfStep::holds`]: its score moves by at most `tolerance_m`,
/// and the half-step rollout neither fails nor falls where the other does not); if none does,
/// the best by fitness, with [`Selection::holds`] false. An empty list is an error of the caller
/// ([`JumpError::Setting`]).
pub fn select(
    problem: &JumpProblem,
    candidates: &[Candidate],
    tolerance_m: f64,
) -> Result<Selection, JumpError> {
    if candidates.is_empty() {
        return Err(JumpError::Setting {
            field: "candidates",
            value: "none".into(),
            fix: "pass at least one candidate optimum to check",
        });
    }
    let mut order: Vec<usize> = (0..candidates.len()).collect();
    order.sort_by(|&a, &b| {
        candidates[a]
            .fitness
            .total_cmp(&candidates[b].fitness)
            .then(a.cmp(&b))
    });
    let fine = at_timestep(problem, 0.5 * problem.model().spec.timestep)?;
    let mut checked = Vec::new();
    for &i in &order {
        let check = HalfStep::of(problem, &fine, candidates[i].x)?;
        checked.push((i, check));
        if check.holds(tolerance_m) {
            return Ok(Selection {
                chosen: i,
                holds: true,
                checked,
            });
        }
    }
    Ok(Selection {
        chosen: order[0],
        holds: false,
        checked,
    })
}
