//! Energy of an inactive, passive system stays bounded over 10 s.
//!
//! A double pendulum hangs from a fixed pivot with a passive strand (activation 0) spanning the
//! lower joint, stretched past its optimal length so the passive curve stores energy. The
//! step is symplectic Euler (leapfrog) on the bodies, so the energy measured at the integer
//! steps oscillates by O(h) around a constant instead of drifting; post-stabilisation and the
//! implicit stiffness term (h^2 K) dissipate a little.
//!
//! Measured (h = 0.5 ms, 10 s, about 3 J of kinetic energy sloshing and 1 J stored in the
//! strand at its peak): max |E - E0| = 0.0039 J with explicit strand forces, the bound asserted
//! being 0.015 J: the O(h) oscillation of a leapfrog energy measured at whole steps. With
//! the linearly implicit strand terms (the default) the h^2 K term damps like backward Euler:
//! measured 0.108 J lost over 10 s, asserted below 0.25 J and never a gain above 0.05 J.

use std::sync::Arc;
use strand_sim::{Model, Simulator};

fn passive_double_pendulum(implicit: bool) -> Model {
    let json = format!(
        r#"{{ "name": "double", "solver": {{ "implicit_strands": {implicit} }}, "bodies": [
        {{ "name": "pivot", "mass": 1.0, "inertia": 1.0, "size": [0.1, 0.1], "position": [0, 2], "fixed": true }},
        {{ "name": "upper", "mass": 2.0, "inertia": 0.06, "size": [0.5, 0.05], "angle": -0.6 }},
        {{ "name": "lower", "mass": 1.0, "inertia": 0.03, "size": [0.4, 0.04], "angle": -1.9 }} ],
      "joints": [
        {{ "name": "top", "parent": "pivot", "child": "upper", "parent_anchor": [0, 0], "child_anchor": [-0.25, 0] }},
        {{ "name": "mid", "parent": "upper", "child": "lower", "parent_anchor": [0.25, 0], "child_anchor": [-0.2, 0] }} ],
      "muscles": [ {{ "name": "passive", "max_force": 60, "optimal_length": 0.25, "slack_length": 0.18,
          "mass": 0.05,
          "nodes": [ {{ "body": "upper", "point": [0.0, 0.03] }}, {{ "body": "lower", "point": [0.15, 0.02] }} ] }} ] }}"#
    );
    Model::from_json_str(&json).unwrap()
}

fn energy_excursion(implicit: bool) -> (f64, f64, f64, f64) {
    let model = Arc::new(passive_double_pendulum(implicit));
    let mut sim = Simulator::new(model.clone());
    let e0 = sim.energy();
    let mut max_dev: f64 = 0.0;
    let mut max_elastic: f64 = 0.0;
    let mut max_gain: f64 = 0.0;
    while sim.state().time < 10.0 {
        sim.step(&[0.0]).unwrap();
        let e = sim.energy();
        max_dev = max_dev.max((e.total() - e0.total()).abs());
        max_elastic = max_elastic.max(e.elastic);
        max_gain = max_gain.max(e.total() - e0.total());
    }
    // Scale: the energy that sloshes between potential and kinetic.
    let scale = model.bodies.iter().map(|b| b.mass).sum::<f64>() * 9.81 * 0.5;
    (max_dev, scale, max_elastic, max_gain)
}

#[test]
fn passive_energy_bounded_over_10_seconds() {
    let (dev, scale, elastic, _) = energy_excursion(false);
    eprintln!(
        "explicit strands: max |E - E0| = {dev:.3e} J, scale {scale:.2} J, max elastic {elastic:.3e} J"
    );
    assert!(
        elastic > 0.1,
        "the strand must store energy for this test to mean anything"
    );
    assert!(scale > 10.0);
    assert!(dev < 0.015, "energy excursion {dev} J");
    let (dev_i, _, _, gain_i) = energy_excursion(true);
    eprintln!("implicit strands: max |E - E0| = {dev_i:.3e} J, max gain {gain_i:.3e} J");
    assert!(dev_i < 0.25, "energy excursion {dev_i} J (implicit)");
    assert!(gain_i < 0.05, "implicit step gained {gain_i} J");
}

/// The double pendulum with its passive strand routed over a sliding node at the middle joint:
/// the strand's material flows across the node as the joint swings. The strand is heavy (1 kg)
/// so that its material lags behind the joint and the strains on both sides of the node differ.
fn passive_pendulum_over_sliding_node(h: f64) -> Model {
    let json = format!(
        r#"{{ "name": "double-sliding", "timestep": {h}, "solver": {{ "implicit_strands": false }}, "bodies": [
        {{ "name": "pivot", "mass": 1.0, "inertia": 1.0, "size": [0.1, 0.1], "position": [0, 2], "fixed": true }},
        {{ "name": "upper", "mass": 2.0, "inertia": 0.06, "size": [0.5, 0.05], "angle": -0.6 }},
        {{ "name": "lower", "mass": 1.0, "inertia": 0.03, "size": [0.4, 0.04], "angle": -1.9 }} ],
      "joints": [
        {{ "name": "top", "parent": "pivot", "child": "upper", "parent_anchor": [0, 0], "child_anchor": [-0.25, 0] }},
        {{ "name": "mid", "parent": "upper", "child": "lower", "parent_anchor": [0.25, 0], "child_anchor": [-0.2, 0] }} ],
      "muscles": [ {{ "name": "passive", "max_force": 60, "optimal_length": 0.25, "slack_length": 0.18,
          "mass": 1.0,
          "nodes": [ {{ "body": "upper", "point": [0.0, 0.03] }},
                     {{ "body": "upper", "point": [0.25, 0.03], "kind": "sliding" }},
                     {{ "body": "lower", "point": [0.15, 0.02] }} ] }} ] }}"#
    );
    Model::from_json_str(&json).unwrap()
}

/// Largest |E(t) - E(0)| over 10 s, the largest elastic energy and the fastest sliding rate.
fn sliding_excursion(h: f64) -> (f64, f64, f64) {
    let model = Arc::new(passive_pendulum_over_sliding_node(h));
    let mut sim = Simulator::new(model.clone());
    let e0 = sim.energy();
    let (mut dev, mut elastic, mut slide): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let s_col = model.n_dof() - 1;
    while sim.state().time < 10.0 {
        sim.step(&[0.0]).unwrap();
        let e = sim.energy();
        dev = dev.max((e.total() - e0.total()).abs());
        elastic = elastic.max(e.elastic);
        slide = slide.max(sim.state().v[s_col].abs());
    }
    (dev, elastic, slide)
}

#[test]
fn passive_strand_over_a_sliding_node_conserves_energy() {
    let (dev, elastic, slide) = sliding_excursion(0.0005);
    let (dev_fine, _, _) = sliding_excursion(0.000125);
    eprintln!(
        "sliding node: max |E - E0| = {dev:.3e} J at 0.5 ms, {dev_fine:.3e} J at 0.125 ms; \
         max elastic {elastic:.3e} J, sliding rate up to {slide:.3} m/s"
    );
    assert!(elastic > 1.0, "the strand must store energy");
    assert!(slide > 0.3, "material must flow over the node");
    // Measured 0.156 J at 0.5 ms and 0.0365 J at 0.125 ms: a slow loss proportional to h (the
    // strand inertia's velocity force is taken at the start-of-step velocity), so the error
    // vanishes with the step. Without the W(eps) d(ds)/ds term of the elastic force the
    // excursion does not shrink with h (measured 0.067 J at 0.5 ms, 0.091 J at 0.125 ms).
    assert!(dev < 0.3, "energy excursion {dev} J over 10 s at 0.5 ms");
    assert!(
        dev_fine < 0.06,
        "energy excursion {dev_fine} J over 10 s at 0.125 ms"
    );
    assert!(
        dev_fine < 0.35 * dev,
        "energy error not converging with h: {dev} -> {dev_fine} J"
    );
}

#[test]
fn elastic_energy_is_the_potential_of_the_muscle_force_at_a_sliding_node() {
    // Central differences of the reported elastic energy against the generalised force, on
    // every coordinate, the sliding node's material coordinate included.
    let model = passive_pendulum_over_sliding_node(0.0005);
    let mut state = model.initial_state();
    // Stretch the strand further and move its material off the rest split.
    state.q[3 * 2 + 2] -= 0.4;
    let s_col = model.n_dof() - 1;
    state.q[s_col] += 0.02;
    let mut ws = strand_sim::Workspace::new(&model);
    let q = strand_sim::observe::muscle_generalized_force(&model, &state, &mut ws);
    let elastic = |s: &strand_sim::State, ws: &mut strand_sim::Workspace| {
        strand_sim::observe::energy(&model, s, ws).elastic
    };
    assert!(elastic(&state, &mut ws) > 0.1);
    let scale = q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        q[s_col].abs() > 1e-3 * scale,
        "the material coordinate must feel a force"
    );
    for (i, &qi) in q.iter().enumerate() {
        let d = 1e-7;
        let (mut a, mut b) = (state.clone(), state.clone());
        a.q[i] += d;
        b.q[i] -= d;
        let grad = (elastic(&a, &mut ws) - elastic(&b, &mut ws)) / (2.0 * d);
        // Central differences of a C2 curve: agreement to ~1e-8 of the largest force.
        assert!(
            (qi + grad).abs() < 1e-6 * scale,
            "coordinate {i}: force {qi} vs -dE/dq {}",
            -grad
        );
    }
}
