//! Momentum of bodies plus strands in free flight (docs/PHYSICS.md, "What the integrator
//! conserves").
//!
//! The strand inertia depends on the configuration, so the equations of motion carry the
//! velocity terms of dM/dq; without them a spinning body with an off-centre strand keeps its
//! own origin still while the combined centre of mass circles (radius 0.167 m in the first test
//! below). The step conserves the linear momentum of bodies and strand material to round-off
//! and the angular momentum about the centre of mass to O(h).

use std::sync::Arc;
use strand_sim::{observe, Model, Simulator};

/// A free 1 kg box spinning at 10 rad/s without gravity, a 2 kg strand fixed 0.25 m off its
/// centre (both nodes on the box: the strand's material is carried around rigidly).
fn spinning_box() -> Model {
    let json = r#"{ "name": "spin", "gravity": [0, 0], "bodies": [
        { "name": "box", "mass": 1.0, "inertia": 0.02, "size": [0.2, 0.2], "position": [0, 1],
          "velocity": [0, 0, 10] } ],
      "muscles": [ { "name": "lump", "max_force": 10, "optimal_length": 0.1, "slack_length": 0.0,
          "mass": 2.0,
          "nodes": [ { "body": "box", "point": [0.25, -0.05] }, { "body": "box", "point": [0.25, 0.05] } ] } ] }"#;
    Model::from_json_str(json).unwrap()
}

/// Two free links joined by a hinge, spinning and tumbling, with a strand over a sliding node
/// at the joint (its material flows across the node) and a second, plain strand: strand inertia
/// that couples the bodies, varies with q and with the material coordinate.
fn tumbling_pair(gravity: f64, h: f64) -> Model {
    let json = format!(
        r#"{{ "name": "pair", "timestep": {h}, "gravity": [0, {gravity}], "solver": {{ "implicit_strands": false }},
      "bodies": [
        {{ "name": "a", "mass": 2.0, "inertia": 0.04, "size": [0.4, 0.05], "position": [0, 2],
          "velocity": [0.5, 1.0, 6.0] }},
        {{ "name": "b", "mass": 1.0, "inertia": 0.02, "size": [0.3, 0.04], "angle": 0.6,
          "velocity": [-0.05, 2.3, 9.0] }} ],
      "joints": [ {{ "name": "j", "parent": "a", "child": "b", "parent_anchor": [0.2, 0],
          "child_anchor": [-0.15, 0] }} ],
      "muscles": [
        {{ "name": "over", "max_force": 200, "optimal_length": 0.2, "slack_length": 0.2, "mass": 0.6,
          "nodes": [ {{ "body": "a", "point": [-0.1, 0.03] }},
                     {{ "body": "a", "point": [0.2, 0.04], "kind": "sliding" }},
                     {{ "body": "b", "point": [0.1, 0.03] }} ] }},
        {{ "name": "plain", "max_force": 100, "optimal_length": 0.15, "slack_length": 0.1, "mass": 0.3,
          "nodes": [ {{ "body": "a", "point": [0.0, -0.03] }}, {{ "body": "b", "point": [0.05, -0.03] }} ] }} ] }}"#
    );
    Model::from_json_str(&json).unwrap()
}

#[test]
fn spinning_body_with_off_centre_strand_moves_its_centre_of_mass_on_a_line() {
    let model = Arc::new(spinning_box());
    let mut sim = Simulator::new(model.clone());
    let c0 = observe::center_of_mass(&model, sim.state());
    let v0 = observe::center_of_mass_velocity(&model, sim.state());
    let (mut off_line, mut r_min, mut r_max): (f64, f64, f64) = (0.0, f64::MAX, 0.0);
    while sim.state().time < 1.0 {
        sim.step(&[0.0]).unwrap();
        let t = sim.state().time;
        let c = observe::center_of_mass(&model, sim.state());
        let line = [c0[0] + v0[0] * t, c0[1] + v0[1] * t];
        off_line = off_line.max(((c[0] - line[0]).powi(2) + (c[1] - line[1]).powi(2)).sqrt());
        let b = sim.state().body_pose(0);
        let r = ((b[0] - c[0]).powi(2) + (b[1] - c[1]).powi(2)).sqrt();
        r_min = r_min.min(r);
        r_max = r_max.max(r);
    }
    eprintln!(
        "CoM velocity {v0:?}; off its line by at most {off_line:.3e} m; box origin {r_min:.5}..{r_max:.5} m from it"
    );
    // The box origin circles the combined centre of mass at 2/3 of 0.25 m (the strand is
    // 2 kg of the 3): without the velocity terms it stood still while the CoM circled.
    assert!((r_min - 0.5 / 3.0).abs() < 1e-3 && (r_max - 0.5 / 3.0).abs() < 1e-3);
    assert!(
        v0[0].hypot(v0[1]) > 1.0,
        "the initial spin moves the combined CoM"
    );
    // Measured: see the message; bounded O(h) (the mean velocity over a step against the
    // centre of mass's own motion).
    assert!(
        off_line < 1e-3,
        "combined centre of mass off its straight line by {off_line} m"
    );
}

#[test]
fn linear_momentum_of_bodies_and_strands_is_conserved_to_round_off() {
    let model = Arc::new(tumbling_pair(-9.81, 0.0005));
    let mut sim = Simulator::new(model.clone());
    let m = observe::total_mass(&model);
    let h = model.timestep;
    sim.step(&[0.0, 0.0]).unwrap();
    let mut prev = observe::momentum(&model, sim.state(), &mut strand_sim::Workspace::new(&model));
    let scale = m * 3.0; // kg m/s: the momentum's order of magnitude over the second
    let mut worst: f64 = 0.0;
    let mut ws = strand_sim::Workspace::new(&model);
    let mut slide: f64 = 0.0;
    while sim.state().time < 1.0 {
        sim.step(&[0.0, 0.0]).unwrap();
        let p = observe::momentum(&model, sim.state(), &mut ws);
        // Gravity's impulse m g h per step is all that may change it.
        let dx = p.linear[0] - prev.linear[0];
        let dy = p.linear[1] - prev.linear[1] - (-9.81) * m * h;
        worst = worst.max(dx.abs().max(dy.abs()) / scale);
        prev = p;
        let s_col = model.n_dof() - 1;
        slide = slide.max(sim.state().v[s_col].abs());
    }
    eprintln!("worst relative momentum change per step {worst:.3e}; sliding rate up to {slide:.3} m/s");
    assert!(
        slide > 0.01,
        "the material must flow over the sliding node for the test to mean anything"
    );
    // Measured about 1e-16 (round-off of the per-step sums).
    assert!(
        worst < 1e-13,
        "relative change of linear momentum per step {worst}"
    );
}

fn angular_deviation(h: f64) -> (f64, f64) {
    let model = Arc::new(tumbling_pair(0.0, h));
    let mut sim = Simulator::new(model.clone());
    let mut ws = strand_sim::Workspace::new(&model);
    sim.step(&[0.0, 0.0]).unwrap();
    let l0 = observe::momentum(&model, sim.state(), &mut ws).angular;
    let mut worst: f64 = 0.0;
    while sim.state().time < 1.0 {
        sim.step(&[0.0, 0.0]).unwrap();
        let l = observe::momentum(&model, sim.state(), &mut ws).angular;
        worst = worst.max((l - l0).abs() / l0.abs());
    }
    (l0, worst)
}

#[test]
fn angular_momentum_about_the_centre_of_mass_is_bounded_without_gravity() {
    let (l0, worst) = angular_deviation(0.0005);
    let (_, worst_half) = angular_deviation(0.00025);
    eprintln!(
        "L0 = {l0:.4} kg m^2/s; worst relative deviation {worst:.3e} at 0.5 ms, {worst_half:.3e} at 0.25 ms"
    );
    assert!(l0.abs() > 0.5);
    // Measured 1.92e-3 at 0.5 ms, 9.5e-4 at 0.25 ms (3.9e-3 at 1 ms): first order in h, the
    // quadratic velocity force being evaluated at the start-of-step velocity.
    assert!(worst < 4e-3, "angular momentum deviates by {worst} (relative)");
    assert!(
        worst_half < 0.6 * worst,
        "not first order in h: {worst} -> {worst_half}"
    );
}
