//! Passive strand forces are the negative gradient of the stored elastic energy: with every
//! activation 0, the muscles' generalised force (`observe::muscle_generalized_force`) against
//! central differences of `observe::energy`'s elastic part, for rigid and compliant tendons
//! (at the state's fibre length) and strands with attached, sliding and free nodes.
//!
//! Checked on every coordinate: the bodies', the free node's and the sliding node's, where the
//! energy E = sum ds W(eps) also changes through ds and the force carries -W d(ds)/dq (see
//! docs/PHYSICS.md#forces).

use strand_sim::spec::NodeKind;
use strand_sim::{observe, Model, Workspace};

fn model() -> Model {
    let json = r#"{ "name": "passive", "gravity": [0, 0], "bodies": [
        { "name": "a", "mass": 2.0, "inertia": 0.05, "size": [0.5, 0.06], "position": [0, 0], "angle": 0.3 },
        { "name": "b", "mass": 1.0, "inertia": 0.02, "size": [0.4, 0.05], "angle": 1.2 } ],
      "joints": [ { "name": "j", "parent": "a", "child": "b",
                    "parent_anchor": [0.25, 0], "child_anchor": [-0.2, 0] } ],
      "muscles": [
        { "name": "wrap", "max_force": 300, "optimal_length": 0.3, "slack_length": 0.15, "mass": 0.2,
          "nodes": [ { "body": "a", "point": [-0.2, 0.03] },
                     { "body": "a", "point": [0.25, 0.05], "kind": "sliding" },
                     { "body": "b", "point": [0.1, 0.025] } ] },
        { "name": "loose", "max_force": 200, "optimal_length": 0.2, "slack_length": 0.1, "mass": 0.1,
          "nodes": [ { "body": "a", "point": [0.0, -0.03] },
                     { "body": "b", "point": [-0.1, -0.1], "kind": "free" },
                     { "body": "b", "point": [0.15, -0.025] } ] },
        { "name": "tendon", "max_force": 500, "optimal_length": 0.1, "slack_length": 0.3, "mass": 0.1,
          "tendon_strain": 0.04,
          "nodes": [ { "body": "a", "point": [-0.1, -0.03] }, { "body": "b", "point": [0.2, 0.0] } ] } ] }"#;
    Model::from_json_str(json).unwrap()
}

#[test]
fn passive_force_is_minus_the_elastic_energy_gradient() {
    let model = model();
    let mut ws = Workspace::new(&model);
    let mut state = model.initial_state();
    // Stretch every strand into its passive range and keep the compliant tendon's fibre short,
    // so all three store energy; then relax the activations.
    state.q[5] += 0.4; // b rotated about its centre: opens the joint side of the strands
    state.q[3] += 0.08;
    let free = model.muscles[1].nodes[1].dof.unwrap();
    state.q[free] -= 0.03;
    state.q[free + 1] -= 0.05;
    state.activation = vec![0.0; 3];
    state.fibre_length[2] = 0.9;
    let elastic = |q: &[f64], ws: &mut Workspace| {
        let mut s = state.clone();
        s.q.copy_from_slice(q);
        observe::energy(&model, &s, ws).elastic
    };
    let q_force = observe::muscle_generalized_force(&model, &state, &mut ws);
    let stored = elastic(&state.q, &mut ws);
    for (mi, m) in model.muscles.iter().enumerate() {
        let t: Vec<f64> = observe::segments(&model, &state, &mut ws)
            .iter()
            .filter(|s| s.muscle == mi)
            .map(|s| s.tension)
            .collect();
        assert!(
            t.iter().all(|&x| x > 1.0),
            "muscle {} must be under passive tension: {t:?}",
            m.name
        );
    }
    assert_eq!(model.muscles[0].nodes[1].kind, NodeKind::Sliding);
    let d = 1e-6;
    let mut worst: f64 = 0.0;
    for i in 0..model.n_dof() {
        let (mut qp, mut qm) = (state.q.clone(), state.q.clone());
        qp[i] += d;
        qm[i] -= d;
        let fd = -(elastic(&qp, &mut ws) - elastic(&qm, &mut ws)) / (2.0 * d);
        let err = (fd - q_force[i]).abs() / (1.0 + fd.abs());
        worst = worst.max(err);
        // Measured: worst 5.0e-9 (the central differences' truncation and round-off; 1.0e-9 on
        // the sliding coordinate, where main before the momentum-form change was off by W).
        assert!(err < 2e-8, "coordinate {i}: -dE/dq {fd} vs Q {}", q_force[i]);
    }
    eprintln!("stored {stored:.4} J, worst relative error {worst:.2e}");
    assert!(stored > 0.1, "the strands must store energy ({stored} J)");
}
