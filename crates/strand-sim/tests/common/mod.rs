//! A small jumping leg shared by the whole-pipeline tests: foot, shank, thigh on the ground,
//! four muscles (one sliding over the knee), joint limits, friction joint at the toe.

#![allow(dead_code)]

use strand_sim::Model;

/// `tests/fixtures/models/leg.json` of the workspace (shared with the `jump-tests` crate).
pub const LEG: &str = include_str!("../../../../tests/fixtures/models/leg.json");

pub fn leg() -> Model {
    Model::from_json_str(LEG).unwrap()
}

/// Deterministic pseudo-random numbers in [0, 1) (SplitMix64).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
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
