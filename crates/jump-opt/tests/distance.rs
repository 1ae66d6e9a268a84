//! The distance objective on the simulator: a rigid body thrown with a known velocity lands at
//! the ballistic distance, and the rollout stops at its touchdown; the objective's terms and
//! its determinism on a real model.

use jump_opt::rollout::{JumpProblem, JumpSettings, Objective, RolloutStopReason};
use std::sync::Arc;

use crate::common;

/// A 0.2 m x 0.1 m box, its lowest side 0.45 m up, thrown at (vx, vy); its one muscle spans the
/// box itself (no effect on its motion).
fn thrown_box(vx: f64, vy: f64) -> Arc<strand_sim::Model> {
    let json = format!(
        r#"{{ "name": "box", "starts_airborne": true,
      "bodies": [ {{ "name": "box", "mass": 5.0, "inertia": 0.05, "size": [0.2, 0.1],
                     "position": [0, 0.5], "velocity": [{vx}, {vy}, 0] }} ],
      "ground": {{ "friction_body": "box", "friction_point": [0.1, -0.05] }},
      "muscles": [ {{ "name": "M", "max_force": 100, "optimal_length": 0.08, "slack_length": 0.1,
        "nodes": [ {{ "body": "box", "point": [-0.09, 0.0] }}, {{ "body": "box", "point": [0.09, 0.0] }} ] }} ],
      "measures": [ {{ "name": "top", "body": "box", "point": [0, 0.05] }} ] }}"#
    );
    Arc::new(strand_sim::Model::from_json_str(&json).unwrap())
}

fn distance_problem(model: Arc<strand_sim::Model>) -> JumpProblem {
    JumpProblem::new(
        model,
        JumpSettings {
            objective: Objective::Distance,
            knots: 2,
            ..JumpSettings::default()
        },
    )
    .unwrap()
}

#[test]
fn a_thrown_body_lands_at_the_ballistic_distance() {
    for (vx, vy) in [(2.0, 1.5), (3.0, 0.5), (-1.0, 2.0)] {
        let model = thrown_box(vx, vy);
        let g = -model.gravity[1];
        let h = model.timestep;
        let p = distance_problem(model);
        let r = p.rollout(&vec![0.0; p.dim()]).unwrap();
        assert_eq!(r.stop_reason, RolloutStopReason::Landing, "v ({vx}, {vy})");
        assert!(!r.landing_projected);
        // The lowest side falls 0.45 m: it lands after t, the rear edge (0.2 m behind the
        // front edge, which is the start line) at vx t - 0.2 past the start line.
        let t = (vy + (vy * vy + 2.0 * g * 0.45).sqrt()) / g;
        let d = r.distance_m.expect("a distance");
        let exact = vx * t - 0.2;
        // The touchdown is seen at the end of the step of the impact: one step of travel.
        assert!(
            (d - exact).abs() <= vx.abs() * h + 1e-6,
            "v ({vx}, {vy}): D {d} vs ballistic {exact} (h {h})"
        );
        let landed = r.landing_time_s.unwrap();
        assert!((landed - t).abs() <= h + 1e-9, "landed at {landed} s vs {t} s");
        assert_eq!(r.takeoff_time_s, Some(h), "airborne from the first step");
        assert!((r.takeoff_com_vx_m_s.unwrap() - vx).abs() < 1e-9);
        // The box lands flat, its CoM 0.1 m ahead of its rear edge, its sliding stopped by the
        // friction joint in the impact step (backwards too): nothing falls back.
        let fall_back = r.fall_back_m.unwrap();
        assert_eq!(fall_back, 0.0, "v ({vx}, {vy})");
        let expected = -(d - fall_back) + p.settings().w_activation * r.activation_cost;
        assert_eq!(r.objective.to_bits(), expected.to_bits());
    }
}

#[test]
fn a_body_still_in_the_air_at_the_time_limit_is_scored_by_its_projected_landing() {
    let (vx, vy) = (2.0, 1.5);
    let model = thrown_box(vx, vy);
    let g = -model.gravity[1];
    let p = JumpProblem::new(
        model,
        JumpSettings {
            objective: Objective::Distance,
            knots: 2,
            t_max: 0.1,
            ..JumpSettings::default()
        },
    )
    .unwrap();
    let r = p.rollout(&vec![0.0; p.dim()]).unwrap();
    assert_eq!(r.stop_reason, RolloutStopReason::TimeLimit);
    assert!(r.landing_projected);
    let t = (vy + (vy * vy + 2.0 * g * 0.45).sqrt()) / g;
    let exact = vx * t - 0.2;
    let d = r.distance_m.unwrap();
    // The simulated 0.1 s (symplectic Euler) and the projection's closed form: within a few
    // steps' worth of travel.
    assert!((d - exact).abs() < 1e-3, "projected D {d} vs ballistic {exact}");
    assert!((r.landing_time_s.unwrap() - t).abs() < 1e-3);
}

/// The thrown box with a second body hinged to its front edge, pointing `angle` rad from the
/// horizontal (negative: down and forward), both thrown at (vx, vy).
fn thrown_pair(angle: f64, vx: f64, vy: f64) -> Arc<strand_sim::Model> {
    let json = format!(
        r#"{{ "name": "pair", "starts_airborne": true,
      "bodies": [ {{ "name": "box", "mass": 5.0, "inertia": 0.05, "size": [0.2, 0.1],
                     "position": [0, 0.5], "velocity": [{vx}, {vy}, 0] }},
                  {{ "name": "head", "mass": 2.0, "inertia": 0.02, "size": [0.3, 0.05],
                     "angle": {angle}, "velocity": [{vx}, {vy}, 0] }} ],
      "joints": [ {{ "name": "neck", "parent": "box", "child": "head", "parent_anchor": [0.1, 0],
                     "child_anchor": [-0.15, 0] }} ],
      "ground": {{ "friction_body": "box", "friction_point": [0.1, -0.05] }},
      "muscles": [ {{ "name": "M", "max_force": 100, "optimal_length": 0.08, "slack_length": 0.1,
        "nodes": [ {{ "body": "box", "point": [-0.09, 0.0] }}, {{ "body": "box", "point": [0.09, 0.0] }} ] }} ],
      "measures": [ {{ "name": "top", "body": "box", "point": [0, 0.05] }} ] }}"#
    );
    Arc::new(strand_sim::Model::from_json_str(&json).unwrap())
}

#[test]
fn a_body_whose_head_would_reach_the_ground_first_at_the_time_limit_is_falling() {
    for (angle, falls) in [(-1.2, true), (1.2, false)] {
        let p = JumpProblem::new(
            thrown_pair(angle, 2.0, 0.5),
            JumpSettings {
                objective: Objective::Distance,
                knots: 2,
                t_max: 0.05,
                ..JumpSettings::default()
            },
        )
        .unwrap();
        let r = p.rollout(&vec![0.0; p.dim()]).unwrap();
        assert!(r.landing_projected, "angle {angle}: in the air at the time limit");
        let d = r.distance_m.unwrap();
        assert!(
            d > 0.2,
            "angle {angle}: the feet are projected {d} m past the line"
        );
        let cost = p.settings().w_activation * r.activation_cost;
        if falls {
            // The head, pointing down, is 0.28 m below the box's lowest side: it lands first.
            assert_eq!(r.stop_reason, RolloutStopReason::Fallen, "angle {angle}");
            // Nothing ahead of where the box's rear edge (the heel) stood, 0.2 m behind the
            // start line, counts.
            assert!((r.counted_m + 0.2).abs() < 1e-12, "counted {}", r.counted_m);
            let expected = 0.2 + p.settings().fall_penalty + cost;
            assert!(
                (r.objective - expected).abs() < 1e-12,
                "{} vs {expected}",
                r.objective
            );
        } else {
            assert_eq!(r.stop_reason, RolloutStopReason::TimeLimit, "angle {angle}");
            let expected = -(d - r.fall_back_m.unwrap()) + cost;
            assert!(
                (r.objective - expected).abs() < 1e-12,
                "{} vs {expected}",
                r.objective
            );
        }
    }
}

/// D of the heel at t = 0: the rearmost foot point's x less the start line's (the foremost's).
fn heel_at_start(p: &JumpProblem) -> f64 {
    let model = p.model();
    let feet = jump_opt::distance::FootPoints::of(model).unwrap();
    let s = model.initial_state();
    feet.rearmost_x(&s) - feet.foremost_x(&s)
}

#[test]
fn a_body_whose_feet_leave_the_ground_falling_has_not_jumped() {
    // The thrown box, moving down from its first step: that is no takeoff (it is falling), so
    // its reaching the ground is no landing either and the rollout runs to the time limit;
    // nothing ahead of where its rear edge stood counts. Thrown upwards at the same speed, it
    // has jumped and lands at the ballistic distance.
    for vy in [-0.5, 0.5] {
        let p = distance_problem(thrown_box(2.0, vy));
        let r = p.rollout(&vec![0.0; p.dim()]).unwrap();
        let (stop, took_off) = if vy < 0.0 {
            (RolloutStopReason::TimeLimit, false)
        } else {
            (RolloutStopReason::Landing, true)
        };
        assert_eq!((r.stop_reason, r.took_off), (stop, took_off), "vy {vy}");
        let d = r.distance_m.unwrap();
        assert!(d > 0.2, "vy {vy}: lands {d} m past the line");
        let scored = d - r.fall_back_m.unwrap();
        let counted = if vy < 0.0 { -0.2 } else { scored };
        assert!((heel_at_start(&p) + 0.2).abs() < 1e-12);
        assert_eq!(r.counted_m, counted, "vy {vy}");
        assert_eq!(r.scored_distance_m(), scored);
        let expected = -counted + p.settings().w_activation * r.activation_cost;
        assert_eq!(r.objective.to_bits(), expected.to_bits(), "vy {vy}");
    }
}

#[test]
fn a_human_toppling_forward_without_a_flight_scores_no_distance() {
    // Two best distance "jumps" of the calibrated human under the objective before a distance
    // needed a flight: toppling forward onto its face, its feet pulled off the ground 34 ms
    // before the time limit while its CoM fell, and kneeling forward, its feet tipped over
    // their toes and just off the ground at the time limit. The projected landing of both put
    // the rearmost foot point past the start line. Now the feet leaving the ground with the
    // CoM falling is no takeoff, and a rollout that ends so is a fall: neither scores better
    // than standing still, and both pay the fall penalty.
    for file in ["human_distance_topple.json", "human_distance_kneel.json"] {
        let v = common::fixture(file);
        let model = human();
        let p = JumpProblem::new(model.clone(), common::settings(&v)).unwrap();
        let r = p.rollout(&common::params(&model, &v)).unwrap();
        assert_eq!(r.stop_reason, RolloutStopReason::Fallen, "{file}");
        assert!(!r.took_off && r.takeoff_time_s.is_none(), "{file}");
        let d0 = heel_at_start(&p);
        assert!(d0 < -0.2, "the heel starts {d0} m behind the line");
        assert!(r.counted_m <= d0, "{file}: counted {}", r.counted_m);
        let s = p.settings();
        let expected = -r.counted_m + s.w_activation * r.activation_cost + s.fall_penalty;
        assert!((r.objective - expected).abs() < 1e-12, "{file}");
        assert!(
            r.objective > v["objective_before"].as_f64().unwrap() + 1.3,
            "{file}"
        );
    }
}

/// The default fish's long jump under the scoring before a takeoff needed the whole model off
/// the ground: it flew briefly, landed on its body and head and lay there holding its tail up,
/// and the tail's projected landing at the time limit scored 0.681 m. Its landing is now where
/// the fish first touches the ground again, and lying on the ground with the tail up is no
/// flight.
#[test]
fn a_fish_lying_with_its_tail_up_is_not_in_the_air() {
    let v = common::fixture("fish_distance_tail_up.json");
    let model =
        Arc::new(strand_sim::Model::from_json_str(include_str!("../../../models/fish.json")).unwrap());
    let p = JumpProblem::new(model.clone(), common::settings(&v)).unwrap();
    let r = p.rollout(&common::params(&model, &v)).unwrap();
    assert_eq!(r.stop_reason, RolloutStopReason::Landing, "{r:?}");
    assert!(!r.landing_projected, "{r:?}");
    let (off, land) = (r.takeoff_time_s.unwrap(), r.landing_time_s.unwrap());
    // measured: takeoff 0.057 s, landing 0.2445 s (the brief flight), where it scored the
    // tail's landing projected past 1.5 s
    assert!(land < 0.3 && land - off > 0.1, "{r:?}");
    let before = v["distance_before"].as_f64().unwrap();
    assert!(r.counted_m < before - 0.5, "{r:?}");
    assert!(r.objective > v["objective_before"].as_f64().unwrap() + 0.5);
}

fn human() -> Arc<strand_sim::Model> {
    Arc::new(strand_sim::Model::from_json_str(include_str!("../../../models/human-calibrated.json")).unwrap())
}

#[test]
fn the_height_objective_is_untouched_by_the_distance_figures() {
    // The same parameters under both objectives: the height rollout reports no distance, the
    // distance rollout does.
    let settings = JumpSettings {
        knots: 4,
        t_max: 0.6,
        ..JumpSettings::default()
    };
    let height = JumpProblem::new(human(), settings.clone()).unwrap();
    let x = vec![0.3; height.dim()];
    let r = height.rollout(&x).unwrap();
    assert_eq!(r.distance_m, None);
    assert_eq!(r.fall_back_m, None);
    assert_eq!(r.landing_time_s, None);
    let distance = JumpProblem::new(
        human(),
        JumpSettings {
            objective: Objective::Distance,
            ..settings
        },
    )
    .unwrap();
    let rd = distance.rollout(&x).unwrap();
    assert!(rd.distance_m.is_some() && rd.fall_back_m.is_some());
}

#[test]
fn a_relaxed_human_sits_down_and_scores_below_the_start_line() {
    // No activation: the human sinks and falls (a body off the ground touches it) or stands
    // at the time limit; either way the heel is behind the toes' start line.
    let p = distance_problem(human());
    let r = p.rollout(&vec![0.0; p.dim()]).unwrap();
    assert!(r.takeoff_time_s.is_none());
    let d = r.distance_m.unwrap();
    assert!(
        d <= -0.2,
        "D {d}: the 0.21 m foot's heel stays behind the start line"
    );
    let fallen = r.stop_reason == RolloutStopReason::Fallen;
    // Without a flight nothing ahead of where the heel stood counts.
    let expected = -(d - r.fall_back_m.unwrap()).min(heel_at_start(&p))
        + p.settings().w_activation * r.activation_cost
        + if fallen { p.settings().fall_penalty } else { 0.0 };
    assert!(
        (r.objective - expected).abs() < 1e-12,
        "{} vs {expected}",
        r.objective
    );
}

#[test]
fn a_dive_forward_scores_worse_than_standing_still() {
    // The calibrated human's best distance "jump" under the objective that still counted a
    // fall's distance: it falls forward like a plank and its feet land far past the start line
    // after its trunk has reached the ground.
    let v = common::fixture("human_distance_dive.json");
    let settings = common::settings(&v);
    assert_eq!(settings.objective, Objective::Distance);
    let model = human();
    let p = JumpProblem::new(model.clone(), settings).unwrap();
    let dive = p.rollout(&common::params(&model, &v)).unwrap();
    assert_eq!(dive.stop_reason, RolloutStopReason::Fallen);
    let d = dive.distance_m.unwrap();
    assert!(
        (d - v["distance_m"].as_f64().unwrap()).abs() < 1e-9,
        "the fixture's dive lands at {d} m"
    );
    assert!(d > 1.5, "the dive's feet land {d} m past the line");
    // Its objective counts no distance ahead of where its heel stood, only the fall penalty and
    // the activation.
    let d0 = heel_at_start(&p);
    assert_eq!(dive.counted_m, d0);
    let expected = -d0 + p.settings().fall_penalty + p.settings().w_activation * dive.activation_cost;
    assert!(
        (dive.objective - expected).abs() < 1e-12,
        "{} vs {expected}",
        dive.objective
    );
    assert!(dive.objective > v["objective_before"].as_f64().unwrap() + 1.0);
    // Standing still scores better: every muscle at 0.4 holds the calibrated human up for
    // half a second (swaying back by 3 cm; later it falls back), its heel 0.21 m behind the
    // toes' start line.
    let still = JumpProblem::new(
        model,
        JumpSettings {
            t_max: 0.5,
            ..p.settings().clone()
        },
    )
    .unwrap();
    let stand = still.rollout(&vec![0.4; still.dim()]).unwrap();
    assert_eq!(stand.stop_reason, RolloutStopReason::TimeLimit);
    let (d_stand, back) = (stand.distance_m.unwrap(), stand.fall_back_m.unwrap());
    assert!(
        back < 0.05 && d_stand > -0.22,
        "standing: D {d_stand}, back {back}"
    );
    assert!(
        stand.objective < dive.objective,
        "standing {} (D {:?}, back {:?}, {:?}) vs the dive {}",
        stand.objective,
        stand.distance_m,
        stand.fall_back_m,
        stand.stop_reason,
        dive.objective
    );
}
