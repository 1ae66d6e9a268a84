//! Strands: strain rate and generalised force against finite differences, and a strand over a
//! sliding node (a frictionless pulley) equalising its strain.

use strand_sim::{observe, step, Model, State, Workspace};

/// Two bodies on a hinge and a three-node muscle with a sliding node on the first body, plus a
/// two-node muscle; all free so every coordinate matters.
fn linkage() -> Model {
    let json = r#"{ "name": "linkage", "gravity": [0, 0], "bodies": [
        { "name": "a", "mass": 2.0, "inertia": 0.05, "size": [0.5, 0.06], "position": [0, 0], "angle": 0.3 },
        { "name": "b", "mass": 1.0, "inertia": 0.02, "size": [0.4, 0.05], "angle": 1.2 } ],
      "joints": [ { "name": "j", "parent": "a", "child": "b",
                    "parent_anchor": [0.25, 0], "child_anchor": [-0.2, 0] } ],
      "muscles": [
        { "name": "wrap", "max_force": 300, "optimal_length": 0.3, "slack_length": 0.15, "mass": 0.2,
          "nodes": [ { "body": "a", "point": [-0.2, 0.03] },
                     { "body": "a", "point": [0.25, 0.05], "kind": "sliding" },
                     { "body": "b", "point": [0.1, 0.025] } ] },
        { "name": "direct", "max_force": 200, "optimal_length": 0.2, "slack_length": 0.1,
          "nodes": [ { "body": "a", "point": [0.0, -0.03] }, { "body": "b", "point": [0.15, -0.025] } ] } ] }"#;
    Model::from_json_str(json).unwrap()
}

fn perturbed_state(model: &Model) -> State {
    let mut s = model.initial_state();
    let n = model.n_dof();
    for i in 0..n {
        s.v[i] = 0.3 * ((i as f64) * 1.7).sin() + 0.1;
    }
    s.q[6] += 0.02; // the sliding node's material coordinate
    s.activation = vec![0.6, 0.3];
    s
}

#[test]
fn strain_rate_matches_finite_differences() {
    let model = linkage();
    let state = perturbed_state(&model);
    let mut ws = Workspace::new(&model);
    let base = observe::segments(&model, &state, &mut ws);
    let d = 1e-6;
    let shifted = |sign: f64, ws: &mut Workspace| {
        let mut s = state.clone();
        for i in 0..model.n_dof() {
            s.q[i] += sign * d * state.v[i];
        }
        observe::segments(&model, &s, ws)
    };
    let plus = shifted(1.0, &mut ws);
    let minus = shifted(-1.0, &mut ws);
    for k in 0..base.len() {
        let fd = (plus[k].strain - minus[k].strain) / (2.0 * d);
        let err = (fd - base[k].strain_rate).abs();
        assert!(
            err < 1e-7 * (1.0 + fd.abs()),
            "segment {k}: fd {fd} vs {}",
            base[k].strain_rate
        );
    }
}

#[test]
fn generalized_muscle_force_matches_finite_differences() {
    // Q = -sum (T ds d(eps)/dq + W(eps) d(ds)/dq): with tensions T, energy densities W and
    // the factors ds frozen at the state, Q is minus the gradient of
    // Phi(q) = sum T_k ds_k eps_k(q) + W_k ds_k(q) (the second term moves sliding nodes).
    let model = linkage();
    let state = perturbed_state(&model);
    let mut ws = Workspace::new(&model);
    let q_force = observe::muscle_generalized_force(&model, &state, &mut ws);
    let base = observe::segments(&model, &state, &mut ws);
    let phi = |q: &[f64], ws: &mut Workspace| {
        let mut s = state.clone();
        s.q.copy_from_slice(q);
        let segs = observe::segments(&model, &s, ws);
        segs.iter()
            .zip(&base)
            .map(|(g, b)| {
                let w = model.muscles[b.muscle]
                    .params
                    .elastic_energy_density(b.strain, state.fibre_length[b.muscle]);
                b.tension * b.material_length * g.strain + w * g.material_length
            })
            .sum::<f64>()
    };
    let d = 1e-6;
    for i in 0..model.n_dof() {
        let mut qp = state.q.clone();
        let mut qm = state.q.clone();
        qp[i] += d;
        qm[i] -= d;
        let fd = -(phi(&qp, &mut ws) - phi(&qm, &mut ws)) / (2.0 * d);
        let err = (fd - q_force[i]).abs();
        assert!(
            err < 1e-5 * (1.0 + fd.abs()),
            "coordinate {i}: fd {fd} vs Q {}",
            q_force[i]
        );
    }
    assert!(
        q_force.iter().any(|x| x.abs() > 1.0),
        "the test must exercise real forces"
    );
}

#[test]
fn strand_over_sliding_node_reaches_equal_strain() {
    // Both ends and the pulley on a fixed frame; only the material coordinate of the pulley
    // node moves. Initial material split is uneven (strains 0.18 and -0.04).
    let json = r#"{ "name": "pulley", "bodies": [
        { "name": "frame", "mass": 1.0, "inertia": 1.0, "size": [1.0, 0.1], "position": [0, 1], "fixed": true } ],
      "muscles": [ { "name": "m", "max_force": 100, "optimal_length": 0.6, "slack_length": 0.3,
          "mass": 0.1, "initial_activation": 0.5,
          "nodes": [ { "body": "frame", "point": [-0.3, 0], "s": 0.0 },
                     { "body": "frame", "point": [0.0, 0.3], "kind": "sliding", "s": 0.36 },
                     { "body": "frame", "point": [0.3, 0], "s": 0.8 } ] } ] }"#;
    let model = Model::from_json_str(json).unwrap();
    let mut state = model.initial_state();
    let mut ws = Workspace::new(&model);
    let before = observe::segments(&model, &state, &mut ws);
    assert!((before[0].strain - before[1].strain).abs() > 0.2);
    for _ in 0..10_000 {
        step(&model, &mut state, &mut ws, &[0.5]).unwrap();
    }
    let after = observe::segments(&model, &state, &mut ws);
    assert!(
        (after[0].strain - after[1].strain).abs() < 1e-6,
        "strains {} and {}",
        after[0].strain,
        after[1].strain
    );
    assert!((after[0].tension - after[1].tension).abs() < 1e-4);
    assert!(
        state.v[3].abs() < 1e-6,
        "material still sliding at {}",
        state.v[3]
    );
    // Material is conserved: the end coordinates did not move.
    assert!(
        (state.q[3] - 0.4).abs() < 1e-6,
        "pulley node at s = {}",
        state.q[3]
    );
}
