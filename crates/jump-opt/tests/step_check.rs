//! The half-step check chooses an optimum that holds at half the time step over a better one
//! that lives in the discretisation error.

use crate::common;

use jump_opt::rollout::{JumpProblem, JumpSettings};
use jump_opt::step_check::{self, Candidate};
use std::sync::Arc;
use strand_sim::Model;

fn human() -> Arc<Model> {
    let path = format!(
        "{}/../../models/human-calibrated.json",
        env!("CARGO_MANIFEST_DIR")
    );
    Arc::new(Model::from_file(std::path::Path::new(&path)).unwrap())
}

/// (settings, parameters, objective) of a fixture.
fn fixture(model: &Model, file: &str) -> (JumpSettings, Vec<f64>, f64) {
    let v = common::fixture(file);
    (
        common::settings(&v),
        common::params(model, &v),
        v["objective"].as_f64().unwrap(),
    )
}

#[test]
fn the_check_measures_the_height_at_half_the_step() {
    let model = human();
    let (settings, x, objective) = fixture(&model, "human_fragile_optimum.json");
    let problem = JumpProblem::new(model.clone(), settings).unwrap();
    assert_eq!(problem.rollout(&x).unwrap().objective, objective);
    let c = step_check::half_step(&problem, &x).unwrap();
    // Measured with `validate convergence`: 1.92178 m at 0.5 ms, 1.90063 m at 0.25 ms (1.92401
    // at 0.5 ms before a joint limit reached inside a step split it).
    assert!((c.score_m - 1.92178).abs() < 1e-5, "{c:?}");
    assert!((c.half_step_score_m - 1.90063).abs() < 1e-5, "{c:?}");
    assert!(c.change_m() > 0.02, "{c:?}");
    // The half-step problem really runs at half the step.
    let fine = step_check::at_timestep(&problem, 2.5e-4).unwrap();
    assert_eq!(fine.model().spec.timestep, 2.5e-4);
    assert_eq!(fine.rollout(&x).unwrap().height_m, c.half_step_score_m);
}

#[test]
fn a_worse_optimum_that_holds_beats_a_better_one_that_does_not() {
    let model = human();
    let (settings, fragile, f_fragile) = fixture(&model, "human_fragile_optimum.json");
    let (_, robust, f_robust) = fixture(&model, "human_robust_optimum.json");
    assert!(
        f_fragile < f_robust,
        "the fragile optimum has the better objective"
    );
    let problem = JumpProblem::new(model, settings).unwrap();
    // The robust one given first: the check still goes by objective, fragile first.
    let candidates = [
        Candidate {
            x: &robust,
            fitness: f_robust,
        },
        Candidate {
            x: &fragile,
            fitness: f_fragile,
        },
    ];
    let sel = step_check::select(&problem, &candidates, step_check::DEFAULT_TOLERANCE_M).unwrap();
    assert!(sel.holds);
    assert_eq!(sel.chosen, 0);
    assert_eq!(
        sel.checked.iter().map(|(i, _)| *i).collect::<Vec<_>>(),
        vec![1, 0]
    );
    assert!(sel.chosen_check().holds(0.002), "{:?}", sel.chosen_check());
    assert!(sel.chosen_check().change_m() <= 0.002, "{:?}", sel.chosen_check());

    // Nothing holds within 0.1 mm: the best by objective, flagged.
    let sel = step_check::select(&problem, &candidates, 1e-4).unwrap();
    assert!(!sel.holds);
    assert_eq!(sel.chosen, 1);
    assert_eq!(sel.checked.len(), 2);

    assert!(step_check::select(&problem, &[], 0.002).is_err());
}
