//! The jump objective end to end: the phase machine on a real model, and the determinism
//! contract (threads, repeated runs, resume) with real rollouts instead of a toy function.

use crate::common;

use jump_opt::cmaes_driver::{CmaesSettings, Optimizer};
use jump_opt::rollout::{JumpProblem, JumpSettings, RolloutStopReason};
use std::sync::Arc;

fn human() -> Arc<strand_sim::Model> {
    Arc::new(strand_sim::Model::from_json_str(include_str!("../../../models/human-calibrated.json")).unwrap())
}

fn problem() -> JumpProblem {
    JumpProblem::new(
        human(),
        JumpSettings {
            knots: 4,
            t_max: 0.6,
            ..JumpSettings::default()
        },
    )
    .unwrap()
}

#[test]
fn relaxed_model_sinks_and_the_report_is_consistent() {
    let p = problem();
    let r = p.rollout(&vec![0.0; p.dim()]).unwrap();
    // No activation: the body sinks, never takes off, and H is the initial head height.
    assert!(r.com_dip_m < -0.05, "dip {}", r.com_dip_m);
    assert!(r.takeoff_time_s.is_none());
    assert!(matches!(
        r.stop_reason,
        RolloutStopReason::TimeLimit | RolloutStopReason::Fallen
    ));
    let h0 = strand_sim::observe::measure_position(p.model(), &p.model().initial_state(), p.measure())[1];
    assert!((r.height_m - h0).abs() < 1e-3, "H {} vs initial {h0}", r.height_m);
    let expected = -r.height_m
        + p.settings().w_activation * r.activation_cost
        + if r.stop_reason == RolloutStopReason::Fallen {
            p.settings().fall_penalty
        } else {
            0.0
        };
    assert!((r.objective - expected).abs() < 1e-12);
    assert_eq!(r.activation_cost, 0.0);
}

/// An optimum of the default command on the calibrated human (`jump optimize human --seed 2`,
/// the fixture of tests/step_check.rs; the seed-1 default optimum rises onto its toes without
/// a takeoff) takes off, and the rollout runs through the apex to the touchdown.
#[test]
fn a_default_optimum_takes_off_and_runs_to_its_touchdown() {
    let v = common::fixture("human_robust_optimum.json");
    // The settings it was found with: the defaults, recorded in the fixture.
    let p = JumpProblem::new(human(), common::settings(&v)).unwrap();
    let x = common::params(p.model(), &v);
    let r = p.rollout(&x).unwrap();
    assert!(r.took_off && r.takeoff_time_s.is_some(), "{r:?}");
    assert_eq!(r.stop_reason, RolloutStopReason::Landing, "{r:?}");
    assert!(r.apex_time_s.unwrap() > r.takeoff_time_s.unwrap());
    assert!(r.com_rise_m > 0.05, "{r:?}");
    let vy = r.takeoff_com_vy_m_s.unwrap();
    assert!(vy > 0.5, "{r:?}");
    // The flight height is the ballistic rise v^2 / 2g of the takeoff velocity, to the step.
    let flight = r.flight_height_m.unwrap();
    assert!((flight - vy * vy / (2.0 * 9.81)).abs() < 0.01 * flight, "{r:?}");
}

/// The README's hopper at the default budget settled on toppling under the old scoring: its
/// foot lifted as it tipped (the CoM moving down at 1.13 m/s), which counted as a takeoff, and
/// the rollout stopped at an "apex" 20 ms later, before the fall. Now that is no takeoff: the
/// rollout goes on, the hopper falls, and the fall is penalised, so the topple scores worse
/// than a hop that lands on its foot (the same command's optimum under the new scoring).
#[test]
fn a_topple_whose_foot_lifts_is_a_fall_not_a_jump() {
    let v = common::fixture("hopper_topple.json");
    let model = Arc::new(strand_sim::Model::from_json_str(&v["model"].to_string()).unwrap());
    let p = JumpProblem::new(model.clone(), common::settings(&v)).unwrap();
    let topple = p.rollout(&common::params(&model, &v)).unwrap();
    assert!(!topple.took_off, "{topple:?}");
    assert_eq!(topple.takeoff_time_s, None);
    assert_eq!(topple.stop_reason, RolloutStopReason::Fallen, "{topple:?}");
    let s = p.settings();
    let expected = -topple.height_m + s.w_activation * topple.activation_cost + s.fall_penalty;
    assert!((topple.objective - expected).abs() < 1e-12);
    assert!(topple.objective > v["objective_before"].as_f64().unwrap() + 0.9);
    let hop_v = serde_json::json!({ "best_params": v["hop_params"] });
    let hop = p.rollout(&common::params(&model, &hop_v)).unwrap();
    assert!(hop.took_off && hop.takeoff_com_vy_m_s.unwrap() > 0.0, "{hop:?}");
    assert_eq!(hop.stop_reason, RolloutStopReason::Landing, "{hop:?}");
    assert!(hop.objective < topple.objective, "{hop:?}");
}

fn settings(threads: usize, generations: usize) -> CmaesSettings {
    CmaesSettings {
        seed: 5,
        population: 6,
        sigma: 0.3,
        max_generations: generations,
        threads,
        max_generations_per_restart: None,
        ipop_restarts: 0,
        restart_growth: 2,
        ..CmaesSettings::default()
    }
}

#[test]
fn results_do_not_depend_on_threads_or_runs() {
    let p = problem();
    let x0 = vec![0.3; p.dim()];
    let a = Optimizer::new(&p, &x0).settings(settings(1, 3)).run().unwrap();
    let b = Optimizer::new(&p, &x0).settings(settings(2, 3)).run().unwrap();
    let c = Optimizer::new(&p, &x0).settings(settings(2, 3)).run().unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.best_x), bits(&b.best_x));
    assert_eq!(a.best_fitness.to_bits(), b.best_fitness.to_bits());
    assert_eq!(bits(&b.best_x), bits(&c.best_x));
    for (ga, gb) in a.generations.iter().zip(&b.generations) {
        assert_eq!(bits(&ga.fitness), bits(&gb.fitness));
    }
}

#[test]
fn resume_by_replay_equals_an_uninterrupted_run() {
    let p = problem();
    let x0 = vec![0.3; p.dim()];
    let full = Optimizer::new(&p, &x0).settings(settings(2, 4)).run().unwrap();
    let first = Optimizer::new(&p, &x0).settings(settings(2, 2)).run().unwrap();
    let replay = common::replay_lines(&first);
    let resumed = Optimizer::new(&p, &x0)
        .settings(settings(1, 4))
        .replay(&replay)
        .run()
        .unwrap();
    assert_eq!(resumed.replayed_generations, 2);
    assert_eq!(resumed.best_fitness.to_bits(), full.best_fitness.to_bits());
    assert_eq!(
        resumed.best_x.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        full.best_x.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
}
