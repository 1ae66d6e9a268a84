//! Post-stabilisation does not make a body chatter into the ground: the default fish run's
//! failing sample, whose tail and body corners lie on the ground under their hinge (two nearly
//! parallel ground rows), used to fail when the projection held both rows as equalities.

use crate::common;

use jump_opt::rollout::JumpProblem;
use jump_opt::step_check;
use std::sync::Arc;
use strand_sim::{observe, KktMethod, Model, Workspace};

/// The height of the friction point (of body "tail") after every step of the fixture's
/// rollout on `problem` with the KKT method `method`, and the rollout's report.
fn friction_point_heights(
    problem: &JumpProblem,
    x: &[f64],
    method: KktMethod,
) -> (Vec<f64>, jump_opt::rollout::RolloutReport) {
    let model = problem.model();
    let g = model.ground.as_ref().expect("the fish has a ground");
    assert_eq!(model.bodies[g.body].name, "tail");
    let mut ws = Workspace::new(model);
    ws.set_kkt_method(model, method);
    let mut ys = Vec::new();
    let report = problem
        .rollout_with(x, &mut ws, |v| {
            ys.push(observe::point_position(v.state, g.body, g.point)[1]);
        })
        .expect("rollout");
    (ys, report)
}

/// When the old projection's rollout failed (the fixture's `failure.detail`): t = 0.0115 s,
/// the friction point 1.219 mm deep.
const FAILED_AT_S: f64 = 0.0115;

#[test]
fn the_fish_tail_on_two_nearly_parallel_ground_rows_follows_the_half_step_rollout() {
    let path = format!("{}/../../models/fish.json", env!("CARGO_MANIFEST_DIR"));
    let model: Arc<Model> = Arc::new(Model::from_file(std::path::Path::new(&path)).unwrap());
    let v = common::fixture("fish_tail_chatter.json");
    let x = common::params(&model, &v);
    let problem = JumpProblem::new(model, common::settings(&v)).unwrap();
    let fine = step_check::at_timestep(&problem, 0.5 * problem.model().timestep).unwrap();
    for method in [KktMethod::RangeSpace, KktMethod::SparseLdl] {
        let (coarse_y, report) = friction_point_heights(&problem, &x, method);
        assert!(
            report.failure.is_none(),
            "{method:?}: the rollout failed: {:?} ({:?})",
            report.failure,
            report.detail
        );
        let (fine_y, fine_report) = friction_point_heights(&fine, &x, method);
        assert!(
            fine_report.failure.is_none(),
            "{method:?}: {:?}",
            fine_report.detail
        );
        // Step k at h is step 2k + 1 at h/2 (both after the step, at t = (k + 1) h), up to
        // the moment the old projection failed.
        let h = problem.model().timestep;
        let window = ((FAILED_AT_S / h).round() as usize).min(coarse_y.len());
        let mut worst = (0.0f64, 0usize);
        for (k, y) in coarse_y[..window].iter().enumerate() {
            let d = (y - fine_y[2 * k + 1]).abs();
            if d > worst.0 {
                worst = (d, k);
            }
        }
        eprintln!(
            "{method:?}: friction point at h against h/2 over the first {window} steps: largest \
             difference {:.4} mm at step {}; H {:.5} / {:.5} m ({:?})",
            worst.0 * 1e3,
            worst.1,
            report.height_m,
            fine_report.height_m,
            report.stop_reason
        );
        assert!(
            worst.0 < 2e-5,
            "{method:?}: the friction point departs from the half-step rollout by {:.4} mm at step {}",
            worst.0 * 1e3,
            worst.1
        );
        // The tail lifts smoothly: no step pushes it back down (the old projection pushed it
        // 0.4-0.9 mm into the ground every other step).
        for (k, w) in coarse_y[..window].windows(2).enumerate() {
            assert!(
                w[1] > w[0],
                "{method:?}: the friction point drops at step {}: {w:?}",
                k + 1
            );
        }
    }
}
