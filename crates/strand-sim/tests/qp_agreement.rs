//! The exact active-set fast path and Clarabel solve the same velocity QP to within 1e-6 on a
//! 3-body test leg with rigid tendons; `crates/jump-opt/tests/qp_agreement_models.rs` compares
//! them on jumps of the three built-in models.

use crate::common;
use crate::common::rng;

use common::{excitation, leg};
use rng::Rng;
use strand_sim::{step, SolverMode, State, Workspace};

#[test]
fn fast_path_and_clarabel_agree_on_hundreds_of_states() {
    let model = leg();
    let nm = model.muscles.len();
    let mut rng = Rng(7);
    // Collect states along driven rollouts (contacts, limits and strains come and go).
    let mut states: Vec<(State, Vec<f64>)> = Vec::new();
    for seed in 0..6u64 {
        let mut s = model.initial_state();
        let mut ws = Workspace::new(&model);
        for k in 0..1200 {
            let u = excitation(s.time, seed, nm);
            if step(&model, &mut s, &mut ws, &u).is_err() {
                break;
            }
            if k % 20 == 7 {
                let mut p = s.clone();
                for v in p.v.iter_mut() {
                    *v += 0.5 * (rng.next_f64() - 0.5);
                }
                states.push((p, u));
            }
        }
    }
    assert!(states.len() >= 300, "only {} states", states.len());
    let (mut compared, mut fast_failed, mut worst, mut contacts) = (0, 0, 0.0f64, 0);
    for (s, u) in &states {
        let mut a = s.clone();
        let mut wa = Workspace::new(&model);
        wa.set_solver_mode(SolverMode::FastOnly);
        let mut b = s.clone();
        let mut wb = Workspace::new(&model);
        wb.set_solver_mode(SolverMode::Clarabel);
        let rb = step(&model, &mut b, &mut wb, u).expect("Clarabel solves every state");
        assert!(!rb.fast_path);
        if step(&model, &mut a, &mut wa, u).is_err() {
            fast_failed += 1;
            continue;
        }
        if !b.active_rows.is_empty() {
            contacts += 1;
        }
        let scale = 1.0 + b.v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let err =
            a.v.iter()
                .zip(&b.v)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
                / scale;
        worst = worst.max(err);
        // Measured: worst 5.5e-7 (t = 0.524 s) since joint-limit impacts split the step and the
        // projection lets go of pulling rows (2026-12-24; not yet traced to one of the two);
        // 7.2e-8 over the 360 states before, at one state with two active rows. Before the step
        // re-linearised the force-velocity law and pinned foot corners, 4.7e-9 (9.5e-9 before
        // the momentum-form step).
        assert!(err < 1e-6, "fast and Clarabel differ by {err} at t = {}", s.time);
        compared += 1;
    }
    eprintln!("compared {compared}, fast path failed on {fast_failed}, {contacts} with active rows, worst {worst:.2e}");
    assert!(compared as f64 >= 0.95 * states.len() as f64);
    assert!(contacts > 100, "the states must exercise active constraints");
}
