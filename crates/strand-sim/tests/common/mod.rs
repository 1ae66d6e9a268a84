//! A small jumping leg shared by the whole-pipeline tests: foot, shank, thigh on the ground,
//! four muscles (one sliding over the knee), joint limits, friction joint at the toe; and
//! `rng`, deterministic pseudo-random numbers.

pub mod rng;

use strand_sim::Model;

/// `tests/fixtures/models/leg.json` of the workspace (shared with the `jump-tests` crate).
pub const LEG: &str = include_str!("../../../../tests/fixtures/models/leg.json");

pub fn leg() -> Model {
    Model::from_json_str(LEG).unwrap()
}

/// Excitation pattern for a rollout: smooth pseudo-random bursts per muscle.
pub fn excitation(t: f64, seed: u64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let ph = (seed as f64 * 0.7 + i as f64 * 1.3).sin() * 3.0;
            (0.5 + 0.6 * (7.0 * t + ph).sin()).clamp(0.0, 1.0)
        })
        .collect()
}
