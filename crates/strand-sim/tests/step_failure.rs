//! A failure is a failure: a post-stabilisation that cannot project, or a hinge gap or ground
//! penetration above `MAX_CONSTRAINT_ERROR_M` after a step, is a `StepError` that leaves the
//! state exactly as it was, never a silent `Ok`. Each case is provoked on a purpose-built model,
//! and the same models stepped gently must not trip the checks.

use strand_sim::error::MAX_CONSTRAINT_ERROR_M;
use strand_sim::{observe, step, Model, QpStatus, State, StepError, Workspace};

/// Step once and require an error that left `state` untouched; returns the error.
fn failing_step(model: &Model, state: &mut State, ws: &mut Workspace, u: &[f64]) -> StepError {
    let before = state.clone();
    let e = step(model, state, ws, u).expect_err("the step must fail");
    assert_eq!(*state, before, "a failed step changed the state ({e})");
    e
}

/// Largest hinge gap of `state`, m.
fn max_gap(model: &Model, state: &State) -> f64 {
    model
        .joints
        .iter()
        .map(|j| {
            let a = observe::point_position(state, j.parent, j.parent_anchor);
            let b = observe::point_position(state, j.child, j.child_anchor);
            (a[0] - b[0]).hypot(a[1] - b[1])
        })
        .fold(0.0, f64::max)
}

/// A bar hinged to a fixed bar at both ends: a closed loop, over-constrained (4 hinge rows for
/// the 3 coordinates of the free bar; one is dependent on the others).
fn closed_loop() -> Model {
    let json = r#"{ "name": "loop", "bodies": [
        { "name": "frame", "mass": 1.0, "inertia": 0.03, "size": [0.6, 0.05], "position": [0, 1], "fixed": true },
        { "name": "bar", "mass": 2.0, "inertia": 0.06, "size": [0.6, 0.05] } ],
      "joints": [
        { "name": "left", "parent": "frame", "child": "bar", "parent_anchor": [-0.25, 0], "child_anchor": [-0.25, 0] },
        { "name": "right", "parent": "frame", "child": "bar", "parent_anchor": [0.25, 0], "child_anchor": [0.25, 0] } ] }"#;
    Model::from_json_str(json).unwrap()
}

#[test]
fn over_constrained_pose_off_the_loop_is_a_stabilization_failure() {
    let model = closed_loop();
    let mut ws = Workspace::new(&model);
    // On the loop, under gravity: the dependent row's target agrees with the others, every
    // step succeeds and nothing moves.
    let mut state = model.initial_state();
    for _ in 0..200 {
        step(&model, &mut state, &mut ws, &[]).unwrap();
    }
    assert!(max_gap(&model, &state) < 1e-12, "gap {}", max_gap(&model, &state));
    // Off the loop: the bar turned by 0.02 rad about the left hinge (a hand-edited state).
    // Closing the right hinge needs the bar both unturned (y) and shortened (x), which no
    // rigid correction does: the linearised targets of the dependent rows disagree.
    let phi: f64 = 0.02;
    let (s, c) = phi.sin_cos();
    state.q[3] = -0.25 + 0.25 * c;
    state.q[4] = 1.0 + 0.25 * s;
    state.q[5] = phi;
    let gap = max_gap(&model, &state);
    assert!((gap - 0.5 * (2.0 * (1.0 - c)).sqrt()).abs() < 1e-12);
    match failing_step(&model, &mut state, &mut ws, &[]) {
        StepError::StabilizationFailed { time, what, status } => {
            assert_eq!(time, state.time);
            assert!(what.contains("inconsistent"), "{what}");
            assert_eq!(status, QpStatus::InconsistentRows);
        }
        e => panic!("expected a stabilisation failure, got {e}"),
    }
}

/// A rod on a hinge to a fixed base (no gravity), spinning at `omega` rad/s.
fn spinning_rod(omega: f64, stabilize: bool) -> (Model, State) {
    let json = format!(
        r#"{{ "name": "spinner", "gravity": [0, 0], "bodies": [
        {{ "name": "base", "mass": 1.0, "inertia": 0.01, "size": [0.1, 0.1], "position": [0, 1], "fixed": true }},
        {{ "name": "rod", "mass": 1.0, "inertia": 0.02, "size": [0.5, 0.05] }} ],
      "joints": [ {{ "name": "pivot", "parent": "base", "child": "rod",
                     "parent_anchor": [0, 0], "child_anchor": [-0.25, 0] }} ],
      "solver": {{ "post_stabilization": {stabilize} }} }}"#
    );
    let model = Model::from_json_str(&json).unwrap();
    let mut state = model.initial_state();
    // Rigid rotation about the pivot: v_c = omega x (c - pivot).
    state.v[3] = 0.0;
    state.v[4] = 0.25 * omega;
    state.v[5] = omega;
    (model, state)
}

#[test]
fn hinge_pulled_apart_by_a_violent_spin_is_a_constraint_violation() {
    // 20 rad/s (0.01 rad per 0.5 ms step): many turns, the hinge stays closed.
    let (model, mut state) = spinning_rod(20.0, true);
    let mut ws = Workspace::new(&model);
    for _ in 0..2000 {
        step(&model, &mut state, &mut ws, &[]).unwrap();
    }
    assert!(max_gap(&model, &state) < 1e-9, "gap {}", max_gap(&model, &state));
    // 2000 rad/s (1 rad per step): the position update opens the hinge by centimetres, and
    // one projection with the start-of-step rows (a radian off) cannot close it.
    let (model, mut state) = spinning_rod(2000.0, true);
    match failing_step(&model, &mut state, &mut ws, &[]) {
        StepError::ConstraintViolated {
            what,
            error_m,
            limit_m,
            ..
        } => {
            assert_eq!(limit_m, MAX_CONSTRAINT_ERROR_M);
            assert!(what.contains("hinge \"pivot\""), "{what}");
            assert!(error_m > MAX_CONSTRAINT_ERROR_M, "{error_m}");
            eprintln!("2000 rad/s: {what} {error_m:.3e} m");
        }
        e => panic!("expected a constraint violation, got {e}"),
    }
}

#[test]
fn without_post_stabilization_the_gap_check_still_applies() {
    // 200 rad/s (0.1 rad per step), no projection: the centripetal term of the hinge rows keeps
    // the gap small, every step succeeds.
    let (model, mut state) = spinning_rod(200.0, false);
    let mut ws = Workspace::new(&model);
    let mut widest: f64 = 0.0;
    for _ in 0..2000 {
        step(&model, &mut state, &mut ws, &[]).unwrap();
        widest = widest.max(max_gap(&model, &state));
    }
    eprintln!("no post-stabilisation, 200 rad/s: widest gap {widest:.3e} m");
    assert!(widest < MAX_CONSTRAINT_ERROR_M);
    // 1000 rad/s (0.5 rad per step): the third-order error of the position update,
    // about r (h omega)^3 / 6 = 5 mm, is left as it is, and the step fails.
    let (model, mut state) = spinning_rod(1000.0, false);
    match failing_step(&model, &mut state, &mut ws, &[]) {
        StepError::ConstraintViolated { what, error_m, .. } => {
            eprintln!("no post-stabilisation, 1000 rad/s: {what} {error_m:.3e} m");
            assert!(what.contains("hinge \"pivot\""), "{what}");
        }
        e => panic!("expected a constraint violation, got {e}"),
    }
}

/// A 1 m rod lying almost flat (right end down), hand-placed with its lowest corner `depth` m
/// below the ground.
fn sunk_rod(depth: f64, stabilize: bool) -> (Model, State) {
    let json = format!(
        r#"{{ "name": "rod", "gravity": [0, -9.81], "starts_airborne": true, "bodies": [
        {{ "name": "rod", "mass": 1.0, "inertia": 0.0835, "size": [1.0, 0.05], "position": [0, 0.3], "angle": -0.2 }} ],
      "ground": {{ "friction_body": "rod", "friction_point": [0.5, -0.025] }},
      "solver": {{ "post_stabilization": {stabilize} }} }}"#
    );
    let model = Model::from_json_str(&json).unwrap();
    let mut state = model.initial_state();
    let lowest = observe::body_corners(&model, &state, 0)
        .iter()
        .map(|c| c[1])
        .fold(f64::MAX, f64::min);
    state.q[1] -= lowest + depth;
    (model, state)
}

fn deepest(model: &Model, state: &State) -> f64 {
    -observe::body_corners(model, state, 0)
        .iter()
        .map(|c| c[1])
        .fold(f64::MAX, f64::min)
}

#[test]
fn corner_left_in_the_ground_is_a_constraint_violation() {
    // Post-stabilisation off: nothing lifts a corner placed 5 mm deep (the contact rows only
    // stop it sinking further), and the step fails; at 0.5 mm, below the limit, it does not.
    let (model, mut state) = sunk_rod(0.005, false);
    let mut ws = Workspace::new(&model);
    match failing_step(&model, &mut state, &mut ws, &[]) {
        StepError::ConstraintViolated { what, error_m, .. } => {
            assert!(what.contains("ground penetration"), "{what}");
            assert!((error_m - 0.005).abs() < 1e-9, "{error_m}");
        }
        e => panic!("expected a ground penetration, got {e}"),
    }
    let (model, mut state) = sunk_rod(0.0005, false);
    step(&model, &mut state, &mut ws, &[]).unwrap();
    assert!((deepest(&model, &state) - 0.0005).abs() < 1e-6);
    // Post-stabilisation on: the same 5 mm are projected out within the step.
    let (model, mut state) = sunk_rod(0.005, true);
    step(&model, &mut state, &mut ws, &[]).unwrap();
    assert!(deepest(&model, &state) < 1e-9, "{}", deepest(&model, &state));
}

#[test]
fn deep_penetration_of_two_near_parallel_contact_rows_is_a_stabilization_failure() {
    // 20 cm deep, both right-hand corners of the 5 cm thick rod are violated; their rows are
    // almost parallel and their targets differ: the projection (which asks every violated row
    // to be met exactly) has no consistent solution, and the step fails.
    let (model, mut state) = sunk_rod(0.2, true);
    let mut ws = Workspace::new(&model);
    match failing_step(&model, &mut state, &mut ws, &[]) {
        StepError::StabilizationFailed { what, .. } => assert!(what.contains("inconsistent"), "{what}"),
        e => panic!("expected a stabilisation failure, got {e}"),
    }
}
