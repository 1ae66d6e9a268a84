//! Optima that lived in the discretisation error stay fixed: replayed at half the time step,
//! their jump height moves by less than 2 mm.

use crate::common;

use jump_opt::rollout::JumpProblem;
use std::sync::Arc;
use strand_sim::{observe, Model, ModelSpec};

fn model_at(name: &str, h: f64) -> Model {
    let path = format!("{}/../../models/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let mut spec: ModelSpec = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    spec.timestep = h;
    Model::from_spec(spec).unwrap()
}

/// Replays a fixture of `model` at h = 0.5 and 0.25 ms: (heights, number of steps at 0.5 ms
/// whose tension gap across the sliding node of `node_muscle`, if given, exceeds half its
/// max_force).
fn replay(model_name: &str, file: &str, node_muscle: Option<&str>) -> ([f64; 2], usize) {
    let v = common::fixture(file);
    let settings = common::settings(&v);
    let mut heights = [0.0; 2];
    let mut gap_steps = 0usize;
    for (k, h) in [5e-4, 2.5e-4].into_iter().enumerate() {
        let model = Arc::new(model_at(model_name, h));
        let watched = node_muscle.map(|n| model.muscle_index(n).unwrap());
        let x = common::params(&model, &v);
        let p = JumpProblem::new(model.clone(), settings.clone()).unwrap();
        let mut ws = strand_sim::Workspace::new(&model);
        let mut seg_ws = strand_sim::Workspace::new(&model);
        let r = p
            .rollout_with(&x, &mut ws, |f| {
                if let (0, Some(mi)) = (k, watched) {
                    let fmax = model.muscles[mi].params.max_force;
                    let s = observe::segments(&model, f.state, &mut seg_ws);
                    let g: Vec<_> = s.iter().filter(|s| s.muscle == mi).collect();
                    if (g[0].tension - g[1].tension).abs() > 0.5 * fmax {
                        gap_steps += 1;
                    }
                }
            })
            .unwrap();
        heights[k] = r.height_m;
    }
    (heights, gap_steps)
}

/// The ostrich optimum of the engine before the force-velocity re-linearisation: its
/// gastrocnemius rang over its sliding node at h = 0.5 ms (one side near 300 N, the other
/// near 12 kN), and the jump was 62 mm higher than at 1 ms.
#[test]
fn a_strand_over_a_sliding_node_does_not_ring_on_the_optimum_that_rode_it() {
    let (heights, gap_steps) = replay("ostrich", "ostrich_gas_ringing.json", Some("GAS"));
    // Measured: no step with a gap above 0.5 max_force; with one linearisation per step
    // there were hundreds, up to 1.40 max_force (H 1.99725 / 1.93795 m at 0.5 / 0.25 ms, 59 mm
    // apart). Its preparatory hop still moves the landing point by millimetres.
    assert!(
        gap_steps < 10,
        "{gap_steps} steps with a tension gap above 0.5 max_force across GAS's node"
    );
    assert!((heights[0] - heights[1]).abs() < 0.03, "H {heights:?}");
}

/// Each built-in model's default optimum, replayed at half the default time step, moves by
/// less than 2 mm: the default step (0.5 ms) resolves the jump the optimiser found. This is
/// the requirement itself, not a tolerance around a measurement; the measured values are in
/// docs/VALIDATION.md (row N10).
fn holds_at_half_the_step(model: &str, node_muscle: Option<&str>) -> [f64; 2] {
    let (heights, gap_steps) = replay(model, &format!("{model}_default_optimum.json"), node_muscle);
    let dh = (heights[0] - heights[1]).abs();
    assert!(
        dh < 2e-3,
        "{model}: H {heights:?} moves {:.2} mm when h is halved",
        dh * 1e3
    );
    assert!(
        gap_steps < 10,
        "{gap_steps} steps with a tension gap above 0.5 max_force across the node"
    );
    heights
}

/// The calibrated human's default optimum (issue 12). `jump optimize` now reports the best of
/// its candidates that holds at half the step (jump_opt::step_check), so this fixture holds by
/// construction; the test still catches an engine change that moves it. Measured: H 1.87121 /
/// 1.87164 m (0.43 mm; 1.87116 m, 0.48 mm, before a joint limit reached inside a step split
/// it; it rises onto its toes and does not take off at seed 1). The best sample by objective
/// of the same run, H 1.92178 / 1.90063 m (21.1 mm), is what the check
/// rejected (crates/jump-opt/tests/step_check.rs).
#[test]
fn the_default_human_optimum_holds_at_half_the_time_step() {
    holds_at_half_the_step("human-calibrated", None);
}

#[test]
fn the_default_ostrich_optimum_holds_at_half_the_time_step() {
    // Measured: H 1.83515 / 1.83533 m (0.18 mm; 1.83370 / 1.83564 m, 1.94 mm, before a joint
    // limit reached inside a step split it); no step with a gap above 0.5 max_force across
    // GAS's node.
    holds_at_half_the_step("ostrich", Some("GAS"));
}

#[test]
fn the_default_fish_optimum_holds_at_half_the_time_step() {
    // Measured: H 0.28512 / 0.28678 m (1.65 mm; 0.28517 / 0.28679 m, 1.62 mm, before the
    // projection let go of pulling rows and a joint limit reached inside a step split it).
    holds_at_half_the_step("fish", None);
}
