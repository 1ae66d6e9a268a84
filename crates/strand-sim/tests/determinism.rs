//! Determinism and snapshots: two runs are bitwise identical, and a state saved to JSON
//! mid-run and restored continues bitwise identically.

use crate::common;

use common::{excitation, leg};
use strand_sim::{step, State, Workspace};

fn run(model: &strand_sim::Model, from: State, steps: usize) -> State {
    let mut s = from;
    let mut ws = Workspace::new(model);
    for _ in 0..steps {
        let u = excitation(s.time, 3, model.muscles.len());
        step(model, &mut s, &mut ws, &u).unwrap();
    }
    s
}

#[test]
fn two_runs_are_bitwise_identical() {
    let model = leg();
    let a = run(&model, model.initial_state(), 1500);
    let b = run(&model, model.initial_state(), 1500);
    let bits = |s: &State| s.q.iter().chain(&s.v).map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
}

#[test]
fn json_snapshot_continues_bitwise_identically() {
    let model = leg();
    let mid = run(&model, model.initial_state(), 700);
    let text = serde_json::to_string(&mid).unwrap();
    let restored: State = serde_json::from_str(&text).unwrap();
    assert_eq!(restored, mid);
    // Continue both; a fresh workspace for the restored one (scratch is not state).
    let a = run(&model, mid, 800);
    let b = run(&model, restored, 800);
    let bits = |s: &State| s.q.iter().chain(&s.v).map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    // And equal to the uninterrupted run.
    let c = run(&model, model.initial_state(), 1500);
    assert_eq!(bits(&a), bits(&c));
}

#[test]
fn failed_step_leaves_state_untouched() {
    let model = leg();
    let mut s = model.initial_state();
    let before = s.clone();
    let mut ws = Workspace::new(&model);
    assert!(step(&model, &mut s, &mut ws, &[0.5]).is_err()); // wrong excitation length
    assert_eq!(s, before);
}

/// The workspace keeps the body rotations of the configuration a step committed, for the next
/// step and the observables: stepping two states in turn on one workspace, or a state edited
/// between steps, gives bit for bit what a workspace of its own and an unedited path to the
/// same state give.
#[test]
fn a_shared_workspace_and_an_edited_state_step_as_with_a_fresh_workspace() {
    let model =
        strand_sim::Model::from_json_str(include_str!("../../../models/human-calibrated.json")).unwrap();
    let nm = model.muscles.len();
    let bits = |s: &State| s.q.iter().chain(&s.v).map(|x| x.to_bits()).collect::<Vec<_>>();
    // Two states, one a few steps ahead of the other, stepped in turn on one workspace.
    let mut a = model.initial_state();
    let mut shared = Workspace::new(&model);
    for _ in 0..5 {
        {
            let u = excitation(a.time, 7, nm);
            step(&model, &mut a, &mut shared, &u).unwrap();
        }
    }
    let mut b = model.initial_state();
    let (mut a_own, mut b_own) = (a.clone(), b.clone());
    let (mut ws_a, mut ws_b) = (Workspace::new(&model), Workspace::new(&model));
    for _ in 0..300 {
        {
            let u = excitation(a.time, 7, nm);
            step(&model, &mut a, &mut shared, &u).unwrap();
        }
        {
            let u = excitation(b.time, 8, nm);
            step(&model, &mut b, &mut shared, &u).unwrap();
        }
        {
            let u = excitation(a_own.time, 7, nm);
            step(&model, &mut a_own, &mut ws_a, &u).unwrap();
        }
        {
            let u = excitation(b_own.time, 8, nm);
            step(&model, &mut b_own, &mut ws_b, &u).unwrap();
        }
    }
    assert_eq!(bits(&a), bits(&a_own));
    assert_eq!(bits(&b), bits(&b_own));
    // A state whose trunk angle is edited after a step: the workspace that made the step and
    // a fresh one continue it alike, and its observables are those of the edited pose.
    let trunk = 3 * (model.bodies.len() - 1) + 2;
    a.q[trunk] += 1e-3;
    a.momentum = Default::default();
    let frame = strand_sim::observe::Frame::new(&model, &a, &mut shared);
    assert_eq!(
        frame.center_of_mass(),
        strand_sim::observe::center_of_mass(&model, &a)
    );
    let mut fresh_state = a.clone();
    let mut fresh = Workspace::new(&model);
    for _ in 0..200 {
        {
            let u = excitation(a.time, 7, nm);
            step(&model, &mut a, &mut shared, &u).unwrap();
        }
        let u = excitation(fresh_state.time, 7, nm);
        step(&model, &mut fresh_state, &mut fresh, &u).unwrap();
    }
    assert_eq!(bits(&a), bits(&fresh_state));
}

/// `observe::Frame` on the rotations a step left in its workspace gives bit for bit the free
/// functions' values, step after step of a human moving every body.
#[test]
fn frame_observables_are_the_free_functions_bit_for_bit() {
    use strand_sim::observe;
    let model =
        strand_sim::Model::from_json_str(include_str!("../../../models/human-calibrated.json")).unwrap();
    let nm = model.muscles.len();
    let mut s = model.initial_state();
    let mut ws = Workspace::new(&model);
    let eq2 = |a: [f64; 2], b: [f64; 2]| a[0].to_bits() == b[0].to_bits() && a[1].to_bits() == b[1].to_bits();
    for k in 0..400 {
        {
            let u = excitation(s.time, 9, nm);
            step(&model, &mut s, &mut ws, &u).unwrap();
        }
        let f = observe::Frame::new(&model, &s, &mut ws);
        assert!(
            eq2(f.center_of_mass(), observe::center_of_mass(&model, &s)),
            "step {k}"
        );
        assert!(
            eq2(
                f.center_of_mass_velocity(),
                observe::center_of_mass_velocity(&model, &s)
            ),
            "step {k}"
        );
        for i in 0..model.measures.len() {
            assert!(
                eq2(f.measure_position(i), observe::measure_position(&model, &s, i)),
                "step {k}"
            );
        }
        for b in 0..model.bodies.len() {
            let (fc, oc) = (f.body_corners(b), observe::body_corners(&model, &s, b));
            assert!((0..4).all(|c| eq2(fc[c], oc[c])), "step {k} body {b}");
        }
    }
    // The bodies did turn (the cache was exercised on changing angles).
    let start = model.initial_state();
    assert!((0..model.bodies.len()).all(|b| s.q[3 * b + 2] != start.q[3 * b + 2]));
}
