//! The countermovement jump of the Rajagopal human from upright (docs/VALIDATION.md, "A
//! countermovement from upright"): its committed knots
//! (docs/experiments/human-rajagopal-cmj-params.json, found by
//! tools/experiments/cmj_curriculum.py) replayed on models/human.json jump as people
//! do by the measures of issue 29, and hold at half the time step.

use jump_opt::rollout::{JumpProblem, JumpSettings};
use jump_opt::step_check;
use jump_report::Trajectory;
use jump_tests::{builtin_model_path, repo_root};
use std::sync::Arc;

/// The problem of the curriculum's runs (9 knots over 1.2 s, the head measured) on `model`
/// and the knots of `file` (in the repository), muscle-major in model order.
fn problem_with_knots(model: strand_sim::Model, file: &str) -> (JumpProblem, Vec<f64>) {
    let model = Arc::new(model);
    let settings = JumpSettings {
        measure: Some("head".into()),
        knots: 9,
        duration: 1.2,
        ..JumpSettings::default()
    };
    let path = repo_root().join(file);
    let by_muscle = jump_report::params_file::read_params(&path, &model).expect("the committed knots");
    let params: Vec<f64> = model
        .muscles
        .iter()
        .flat_map(|m| by_muscle[&m.name].clone())
        .collect();
    (JumpProblem::new(model, settings).expect("a problem"), params)
}

/// `params` replayed at half the time step of `problem` reach within 2 mm of `height` (m), the
/// issue's measure of a jump that holds.
fn assert_holds_at_half_step(problem: &JumpProblem, params: &[f64], height: f64) {
    let h = problem.model().spec.timestep;
    let half = step_check::at_timestep(problem, h / 2.0).expect("the h/2 problem");
    let h2 = half.rollout(params).expect("the h/2 rollout").height_m;
    assert!((h2 - height).abs() < 2e-3, "H {height} m at h, {h2} m at h/2");
}

/// The built-in human and the committed countermovement jump's knots.
fn countermovement() -> (JumpProblem, Vec<f64>) {
    let model = strand_sim::Model::from_file(builtin_model_path("human")).expect("the model");
    problem_with_knots(model, "docs/experiments/human-rajagopal-cmj-params.json")
}

#[test]
fn the_committed_countermovement_jumps_from_upright_as_people_do() {
    let (problem, params) = countermovement();
    let rec = Trajectory::record(&problem, &params).expect("a rollout");
    let r = &rec.report;
    let flight = r.flight_height_m.expect("it takes off");
    let vy = r.takeoff_com_vy_m_s.expect("a takeoff velocity");
    // Issue 29's targets from upright: flight 0.32-0.45 m, takeoff 2.5-3.0 m/s, a CoM dip of
    // 0.15-0.40 m, the ankle at 110-135 deg at takeoff.
    assert!((0.32..=0.45).contains(&flight), "flight {flight} m");
    assert!((2.5..=3.0).contains(&vy), "takeoff {vy} m/s");
    let start = rec.com[0][1];
    let takeoff = r.takeoff_time_s.expect("a takeoff time");
    let until = rec
        .states
        .iter()
        .take_while(|s| s.time <= takeoff + 1e-12)
        .count();
    let lowest = rec.com[..until]
        .iter()
        .map(|c| c[1])
        .fold(f64::INFINITY, f64::min);
    assert!(
        (0.15..=0.40).contains(&(start - lowest)),
        "CoM dip {} m",
        start - lowest
    );
    let ankle = problem
        .model()
        .joints
        .iter()
        .position(|j| j.name == "ankle")
        .expect("an ankle");
    let at_takeoff = rec.kinetics[until - 1].joint_angle[ankle].to_degrees();
    assert!(
        (110.0..=135.0).contains(&at_takeoff),
        "ankle {at_takeoff} deg at takeoff"
    );
    // Extensor onsets proximal to distal: a hip extensor, then the vasti, then the
    // plantarflexors (docs/VALIDATION.md's onsets, the first time each activation passes 0.5).
    let on = jump_report::trajectory::onsets(problem.model(), &rec);
    let at = |m: &str| on[m].unwrap_or_else(|| panic!("{m} never switches on before takeoff"));
    let hip = at("GMAX").min(at("HAMS"));
    assert!(
        hip < at("VAS") && at("VAS") < at("SOL").min(at("GAS")),
        "onsets {on:?}"
    );
    // The optimum holds at half the time step (the issue: within 2 mm).
    assert_holds_at_half_step(&problem, &params, r.height_m);
}

/// The human is a standing jump (its `standing`): seed 1's optimum of `jump optimize human`
/// before the rule (tests/fixtures/human_prehop_cmj_params.json) pulled the feet off the
/// ground for 0.17 s while the body sank, and then pushed off; that is now a fall, the
/// rollout stopped when the feet had been off for 20 ms. Without the rule the same knots fly
/// 0.331 m.
#[test]
fn feet_pulled_off_the_ground_before_the_takeoff_are_a_fall_for_a_standing_jump() {
    let spec = strand_sim::Model::from_file(builtin_model_path("human"))
        .expect("the model")
        .spec
        .clone();
    assert!(spec.standing, "the built-in human is a standing jump");
    let rollout = |standing: bool| {
        let mut s = spec.clone();
        s.standing = standing;
        let model = strand_sim::Model::from_spec(s).expect("the model");
        let (problem, params) = problem_with_knots(model, "tests/fixtures/human_prehop_cmj_params.json");
        Trajectory::record(&problem, &params).expect("a rollout")
    };
    let free = rollout(false);
    let flight = free.report.flight_height_m.expect("it takes off");
    assert!((flight - 0.331).abs() < 1e-3, "flight {flight} m");
    let off = free
        .phases
        .iter()
        .filter(|p| **p == jump_opt::phase::Phase::Falling)
        .count() as f64
        * spec.timestep;
    assert!(
        (0.15..0.20).contains(&off),
        "{off} s off the ground before the takeoff"
    );
    let standing = rollout(true);
    let r = &standing.report;
    assert_eq!(
        r.stop_reason,
        jump_opt::outcome::RolloutStopReason::Fallen,
        "{r:?}"
    );
    assert!(!r.took_off);
    // Stopped 20 ms after the feet left (at about 0.106 s), long before the push.
    let end = standing.states.last().expect("states").time;
    assert!((0.12..0.14).contains(&end), "stopped at {end} s");
}

/// A rollout of the human's curriculum (its first stage's start pose,
/// tests/fixtures/models/human_knee_stop.json, and knots a search tried,
/// tests/fixtures/human_knee_stop_params.json) that slams the knee into its extension stop at
/// 24 rad/s in flight, the vasti fully active. The strand of the vasti has 1 cm between its
/// sliding node and the tibia there, a tendon that is slack one step and taut the next: with
/// its tension linearised at the start of each step it rang between 0 and 170 kN and the
/// rollout stopped at 561 kN (20 x max_force). Re-linearised, it lands, and as it does at
/// half the step.
#[test]
fn the_knee_extensors_at_the_extension_stop_in_flight_do_not_ring() {
    let model = jump_tests::fixture_model("human_knee_stop");
    let (problem, params) = problem_with_knots(model, "tests/fixtures/human_knee_stop_params.json");
    let rec = Trajectory::record(&problem, &params).expect("a rollout");
    let r = &rec.report;
    let model = problem.model();
    let knee = model
        .joints
        .iter()
        .position(|j| j.name == "knee")
        .expect("a knee");
    let vas = model
        .muscles
        .iter()
        .position(|m| m.name == "VAS")
        .expect("the vasti");
    let stop = model.joints[knee].limits.expect("knee limits")[0];
    // What makes the case: at least 20 ms in flight with the knee on its stop and VAS on.
    let takeoff = r.takeoff_time_s.expect("it takes off");
    let on_stop = rec
        .states
        .iter()
        .zip(&rec.kinetics)
        .filter(|(s, k)| s.time > takeoff && k.joint_angle[knee] < stop + 1e-6 && s.activation[vas] > 0.9)
        .count() as f64
        * model.spec.timestep;
    assert!(
        on_stop >= 0.02,
        "{on_stop} s on the knee's stop with VAS on in flight"
    );
    assert_eq!(
        r.stop_reason,
        jump_opt::outcome::RolloutStopReason::Landing,
        "{r:?}"
    );
    // The muscles' tensions stay within what they can carry (the rollout's own limit is 20x).
    for (m, mus) in model.muscles.iter().enumerate() {
        let peak = rec.forces.iter().map(|f| f[m]).fold(0.0f64, f64::max);
        assert!(
            peak < 2.0 * mus.params.max_force,
            "{} peaks at {peak} N ({} N max)",
            mus.name,
            mus.params.max_force
        );
    }
    assert_holds_at_half_step(&problem, &params, r.height_m);
}
