//! The sparse KKT factorisation (`KktMethod::SparseLdl`) against the range-space solve
//! (`KktMethod::RangeSpace`): the same velocity step, state by state, on models with contacts,
//! joint limits, strain limits and sliding nodes, and the same motion over a stretch of
//! steps of long chains (the models the sparse method is the default for).

use crate::common;
use crate::common::rng;

use common::{excitation, leg};
use rng::Rng;
use strand_sim::{step, KktMethod, Model, SolverMode, State, Workspace};

fn workspace(model: &Model, method: KktMethod) -> Workspace {
    let mut ws = Workspace::new(model);
    ws.set_kkt_method(model, method);
    ws.set_solver_mode(SolverMode::FastOnly);
    ws
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// States along driven rollouts of `model` (every 20th step, velocities perturbed).
fn states(model: &Model, seeds: u64, steps: usize) -> Vec<(State, Vec<f64>)> {
    let nm = model.muscles.len();
    let mut rng = Rng(11);
    let mut out = Vec::new();
    for seed in 0..seeds {
        let mut s = model.initial_state();
        let mut ws = Workspace::new(model);
        for k in 0..steps {
            let u = excitation(s.time, seed, nm);
            if step(model, &mut s, &mut ws, &u).is_err() {
                break;
            }
            if k % 20 == 7 {
                let mut p = s.clone();
                for v in p.v.iter_mut() {
                    *v += 0.5 * (rng.next_f64() - 0.5);
                }
                out.push((p, u));
            }
        }
    }
    out
}

/// One step from each state by both methods: the same new velocities and positions (to
/// round-off), the same active set, the same contact events.
fn one_step_agreement(model: &Model, states: &[(State, Vec<f64>)]) -> (usize, usize, f64) {
    let (mut compared, mut with_rows, mut worst) = (0, 0, 0.0f64);
    for (s, u) in states {
        let mut a = s.clone();
        let mut b = s.clone();
        let ra = step(model, &mut a, &mut workspace(model, KktMethod::RangeSpace), u);
        let rb = step(model, &mut b, &mut workspace(model, KktMethod::SparseLdl), u);
        match (ra, rb) {
            (Ok(_), Ok(_)) => {}
            (Err(_), Err(_)) => continue,
            (ra, rb) => panic!("at t = {}: range-space {ra:?}, sparse {rb:?}", s.time),
        }
        let scale = 1.0 + max_abs(&a.v);
        let err = max_diff(&a.v, &b.v) / scale;
        worst = worst.max(err);
        assert!(
            err < 1e-9,
            "{}: velocities differ by {err:e} at t = {}",
            model.name(),
            s.time
        );
        assert!(
            max_diff(&a.q, &b.q) < 1e-12 * (1.0 + max_abs(&a.q)),
            "positions at t = {}",
            s.time
        );
        assert_eq!(a.active_rows, b.active_rows, "active rows at t = {}", s.time);
        assert_eq!(a.contact.pin_x.is_some(), b.contact.pin_x.is_some());
        if !a.active_rows.is_empty() {
            with_rows += 1;
        }
        compared += 1;
    }
    (compared, with_rows, worst)
}

#[test]
fn the_sparse_factorisation_steps_the_test_leg_as_the_range_space_solve_does() {
    let model = leg();
    let states = states(&model, 6, 1200);
    let (compared, with_rows, worst) = one_step_agreement(&model, &states);
    eprintln!(
        "leg: compared {compared} of {}, {with_rows} with active rows, worst {worst:.2e}",
        states.len()
    );
    assert!(compared as f64 >= 0.95 * states.len() as f64 && compared >= 300);
    assert!(with_rows > 100, "the states must exercise active constraints");
}

#[test]
fn the_sparse_factorisation_steps_the_human_as_the_range_space_solve_does() {
    let model = Model::from_json_str(include_str!("../../../models/human-calibrated.json"))
        .expect("human-calibrated");
    let states = states(&model, 3, 1500);
    let (compared, with_rows, worst) = one_step_agreement(&model, &states);
    eprintln!(
        "human: compared {compared} of {}, {with_rows} with active rows, worst {worst:.2e}",
        states.len()
    );
    assert!(compared as f64 >= 0.95 * states.len() as f64 && compared >= 150);
    assert!(with_rows > 100);
}

/// A stretch of steps of a long chain under smooth, changing excitations: the two methods'
/// motions stay within round-off of each other (and the chain does move).
fn trajectories_agree(json: &str, seconds: f64) {
    let model = Model::from_json_str(json).expect("fixture");
    assert_eq!(
        Workspace::new(&model).kkt_method(),
        KktMethod::for_dofs(model.n_dof())
    );
    let nm = model.muscles.len();
    let mut a = model.initial_state();
    let q0 = a.q.clone();
    let mut b = a.clone();
    let mut wa = workspace(&model, KktMethod::RangeSpace);
    let mut wb = workspace(&model, KktMethod::SparseLdl);
    let mut worst = 0.0f64;
    while a.time < seconds {
        let u = excitation(a.time, 1, nm);
        step(&model, &mut a, &mut wa, &u).expect("range-space step");
        step(&model, &mut b, &mut wb, &u).expect("sparse step");
        worst = worst.max(max_diff(&a.q, &b.q));
    }
    let moved = max_diff(&a.q, &q0);
    eprintln!(
        "{}: {} steps, moved {moved:.3}, largest position difference {worst:.2e}",
        model.name(),
        a.steps
    );
    assert!(
        moved > 0.01,
        "{}: the chain hardly moved ({moved:e})",
        model.name()
    );
    assert!(worst < 1e-9, "{}: positions differ by {worst:e}", model.name());
    assert_eq!(wa.stats().projections, wb.stats().projections);
    assert_eq!(wa.stats().relinearizations, wb.stats().relinearizations);
}

#[test]
fn a_sixteen_body_chain_moves_the_same_under_both_methods() {
    trajectories_agree(include_str!("fixtures/chain_16b_30m.json"), 0.2);
}

#[test]
fn a_sixteen_segment_fish_moves_the_same_under_both_methods() {
    trajectories_agree(include_str!("fixtures/fish_16s.json"), 0.2);
}

#[test]
fn the_built_in_models_keep_the_range_space_solve_and_large_models_get_the_sparse_one() {
    for json in [
        include_str!("../../../models/human-calibrated.json"),
        include_str!("../../../models/human-full.json"),
        include_str!("../../../models/ostrich.json"),
        include_str!("../../../models/fish.json"),
    ] {
        let model = Model::from_json_str(json).expect("built-in model");
        assert_eq!(
            Workspace::new(&model).kkt_method(),
            KktMethod::RangeSpace,
            "{}",
            model.name()
        );
    }
    let fish = Model::from_json_str(include_str!("fixtures/fish_16s.json")).expect("fixture");
    assert_eq!(Workspace::new(&fish).kkt_method(), KktMethod::SparseLdl);
}

/// A 16-segment fish driven hard until its mass matrix turns indefinite (a sliding node's
/// segment collapses, at step 2672 under these excitations): both methods refuse the same step
/// with the same error. (The KKT factor's coordinate pivots alone would not: a coordinate
/// placed after a row sees H restricted by that row, positive where H is positive definite on
/// the row's null space; the sparse method factors H by itself as well.)
#[test]
fn both_methods_refuse_the_same_indefinite_hessian() {
    let model = Model::from_json_str(include_str!("fixtures/fish_16s.json")).expect("fixture");
    let nm = model.muscles.len();
    let mut a = model.initial_state();
    let mut b = a.clone();
    let mut wa = Workspace::new(&model);
    wa.set_kkt_method(&model, KktMethod::RangeSpace);
    let mut wb = Workspace::new(&model);
    wb.set_kkt_method(&model, KktMethod::SparseLdl);
    for k in 0..4000 {
        let u = excitation(a.time, 2, nm);
        let ra = step(&model, &mut a, &mut wa, &u);
        let rb = step(&model, &mut b, &mut wb, &u);
        match (ra, rb) {
            (Ok(_), Ok(_)) => {
                let scale = 1.0 + max_abs(&a.v);
                assert!(max_diff(&a.v, &b.v) < 1e-8 * scale, "velocities part at step {k}");
            }
            (Err(ea), Err(eb)) => {
                eprintln!("step {k}: both failed: {ea}");
                assert_eq!(
                    std::mem::discriminant(&ea),
                    std::mem::discriminant(&eb),
                    "{ea} / {eb}"
                );
                assert!(matches!(ea, strand_sim::StepError::Diverged { .. }), "{ea}");
                return;
            }
            (ra, rb) => panic!("step {k}: range-space {ra:?}, sparse {rb:?}"),
        }
    }
    panic!("no step failed: the fixture or the excitation changed, pick another failing case");
}
