//! The full-skeleton human (`models/human-full.json`) against the human it extends
//! (`models/human.json`): the same body (mass, legs and their muscles, starting height of the
//! measured point), and arms and a spine whose muscles
//! turn their joints the way their names say, in the simulator itself.

use std::sync::Arc;
use strand_sim::{observe, Model, Simulator};

fn human() -> Model {
    Model::from_json_str(include_str!("../../../models/human.json")).expect("models/human.json")
}

fn human_full() -> Model {
    Model::from_json_str(include_str!("../../../models/human-full.json")).expect("models/human-full.json")
}

fn index<T>(items: &[T], name: &str, name_of: impl Fn(&T) -> &str) -> usize {
    items
        .iter()
        .position(|x| name_of(x) == name)
        .unwrap_or_else(|| panic!("no {name}"))
}

fn joint_angle(model: &Model, q: &[f64], joint: &str) -> f64 {
    let j = &model.joints[index(&model.joints, joint, |j| &j.name)];
    q[3 * j.child + 2] - q[3 * j.parent + 2]
}

#[test]
fn human_full_weighs_what_the_human_weighs_and_starts_where_it_does() {
    let (h, f) = (human(), human_full());
    let (mh, mf) = (observe::total_mass(&h), observe::total_mass(&f));
    assert!(
        (mh - mf).abs() < 1e-9 * mh,
        "total mass {mf} kg, the human's {mh} kg"
    );
    let (sh, sf) = (h.initial_state(), f.initial_state());
    let head = |m: &Model, s| observe::measure_position(m, s, index(&m.measures, "head", |x| &x.name));
    let (ph, pf) = (head(&h, &sh), head(&f, &sf));
    assert!(
        (ph[0] - pf[0]).abs() < 1e-9 && (ph[1] - pf[1]).abs() < 1e-9,
        "head starts at {pf:?}, the human's at {ph:?}"
    );
    // The HAT's parts by de Leva's fractions put its centre of mass 11 mm below the
    // van Soest HAT's (0.329 against 0.34 m above the hip): 7.5 mm of the whole body's.
    let (ch, cf) = (observe::center_of_mass(&h, &sh), observe::center_of_mass(&f, &sf));
    let d = ((ch[0] - cf[0]).powi(2) + (ch[1] - cf[1]).powi(2)).sqrt();
    assert!(d < 0.01, "centre of mass {cf:?}, the human's {ch:?}: {d} m apart");
}

#[test]
fn human_full_legs_are_the_humans() {
    let (h, f) = (human(), human_full());
    for m in &h.muscles {
        let g = &f.muscles[index(&f.muscles, &m.name, |x| &x.name)];
        // The rest length is the initial path's, summed in another body's frame (the pelvis,
        // not the HAT): equal to rounding.
        assert!(
            (m.params.rest_length - g.params.rest_length).abs() < 1e-12,
            "muscle {}: rest length {} m, the human's {} m",
            m.name,
            g.params.rest_length,
            m.params.rest_length
        );
        let mut same = g.params;
        same.rest_length = m.params.rest_length;
        assert_eq!(
            format!("{:?}", m.params),
            format!("{same:?}"),
            "muscle {}",
            m.name
        );
        let (lh, lf) = (
            observe::muscle_length(&h, &h.initial_state(), index(&h.muscles, &m.name, |x| &x.name)),
            observe::muscle_length(&f, &f.initial_state(), index(&f.muscles, &m.name, |x| &x.name)),
        );
        assert!(
            (lh - lf).abs() < 1e-9,
            "muscle {}: path {lf} m, the human's {lh} m",
            m.name
        );
    }
    for j in ["ankle", "knee", "hip"] {
        let (a, b) = (
            &h.joints[index(&h.joints, j, |x| &x.name)],
            &f.joints[index(&f.joints, j, |x| &x.name)],
        );
        assert_eq!(a.limits, b.limits, "joint {j}");
    }
}

/// The change of `joint`'s angle over 0.15 s from the upright start, with `muscle` fully
/// excited and every other muscle at 0.05.
fn turn_by(model: &Arc<Model>, muscle: &str, joint: &str) -> f64 {
    let mut sim = Simulator::new(model.clone());
    let mut u = vec![0.05; model.muscles.len()];
    u[index(&model.muscles, muscle, |m| &m.name)] = 1.0;
    let q0 = joint_angle(model, &sim.state().q, joint);
    for _ in 0..(0.15 / model.timestep).round() as usize {
        sim.step(&u).expect("step");
    }
    assert!(sim.state().is_finite());
    joint_angle(model, &sim.state().q, joint) - q0
}

#[test]
fn arm_and_trunk_muscles_turn_their_joints_their_way() {
    let model = Arc::new(human_full());
    // +q: shoulder flexion (arms forward and up), lumbar extension (trunk back)
    for (muscle, joint, sign) in [
        ("SFLEX", "shoulder", 1.0),
        ("SEXT", "shoulder", -1.0),
        ("ES", "lumbar", 1.0),
        ("ABD", "lumbar", -1.0),
    ] {
        let dq = turn_by(&model, muscle, joint);
        assert!(
            sign * dq > 0.05,
            "{muscle} alone turns {joint} by {dq} rad in 0.15 s"
        );
    }
}
