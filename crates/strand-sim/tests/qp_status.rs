//! The QP boundary's status reaches the caller typed: a velocity QP the fast path cannot solve
//! within its budget is `StepError::SolverFailed` with `QpStatus::IterationLimit` in fast-only
//! mode, and falls back to Clarabel (whose accepted status leaves the step `Ok`) otherwise.

use strand_sim::{step, Model, QpStatus, SolverMode, StepError, Workspace};

/// A box resting on the ground, its corners at y = 0, with an active-set budget of one
/// iteration: the first step's warm start (no active rows) misses the contact rows gravity
/// makes active, so the fast path needs a second iteration it does not have.
fn resting_box_one_iteration() -> Model {
    let json = r#"{ "name": "rest", "bodies": [
        { "name": "box", "mass": 10.0, "inertia": 0.2, "size": [0.4, 0.2], "position": [0, 0.1] } ],
      "ground": { "friction_body": "box", "friction_point": [0.2, -0.1] },
      "solver": { "active_set_iterations": 1 } }"#;
    Model::from_json_str(json).unwrap()
}

#[test]
fn fast_only_failure_carries_the_iteration_limit() {
    let model = resting_box_one_iteration();
    let mut state = model.initial_state();
    let before = state.clone();
    let mut ws = Workspace::new(&model);
    ws.set_solver_mode(SolverMode::FastOnly);
    match step(&model, &mut state, &mut ws, &[]) {
        Err(StepError::SolverFailed { time, status }) => {
            assert_eq!(time, 0.0);
            assert_eq!(status, QpStatus::IterationLimit { iterations: 1 });
            assert!(!status.is_solved());
        }
        other => panic!("expected the fast path's iteration limit, got {other:?}"),
    }
    assert_eq!(state.q, before.q, "a failed step leaves the state as it was");
}

#[test]
fn auto_mode_falls_back_to_clarabel_and_steps() {
    let model = resting_box_one_iteration();
    let mut state = model.initial_state();
    let mut ws = Workspace::new(&model);
    let info = step(&model, &mut state, &mut ws, &[]).unwrap();
    assert!(!info.fast_path, "{info:?}");
    assert_eq!(ws.stats().fallbacks, 1);
    // The next step starts from the contact rows the first one left: one iteration suffices.
    let info = step(&model, &mut state, &mut ws, &[]).unwrap();
    assert!(info.fast_path && info.iterations == 1, "{info:?}");
}
