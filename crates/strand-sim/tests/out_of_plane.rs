//! Path points out of the plane (`NodeSpec::z`, OpenSim's z of a path point in a planar
//! model, which never changes): a segment's length counts its ends' z offset,
//! `sqrt(chord^2 + dz^2)`.
//!
//! - The path length is the sum of those lengths, through sliding, moving and conditional
//!   nodes alike (against the formula on the node positions).
//! - The strand's force is still minus its elastic energy's gradient (central differences on
//!   every coordinate), so the step's rows are the length's derivative with the z counted.
//! - A massless strand's sliding nodes are set where the strains, with the z counted, are
//!   equal: after a step the segments' strains agree.
//! - The loader refuses a z on a strand with mass and a z that is not finite.

use strand_sim::{observe, Model, Simulator, Workspace};

/// Two bodies and a hinge; a massless strand from the thigh over a sliding via point on the
/// thigh to the shank, its points `z` apart out of the plane, and one through a conditional
/// node.
fn model(z: [f64; 3], mass: f64) -> Result<Model, strand_sim::ModelError> {
    Model::from_json_str(&format!(
        r#"{{ "name": "z", "gravity": [0, -9.81], "timestep": 0.0005, "bodies": [
        {{ "name": "thigh", "mass": 2.0, "inertia": 0.05, "size": [0.5, 0.06], "position": [0, 1], "angle": -1.2, "fixed": true }},
        {{ "name": "shank", "mass": 1.0, "inertia": 0.02, "size": [0.4, 0.05], "angle": -1.9 }} ],
      "joints": [ {{ "name": "knee", "parent": "thigh", "child": "shank",
        "parent_anchor": [0.25, 0], "child_anchor": [-0.2, 0] }} ],
      "muscles": [
        {{ "name": "quad", "max_force": 800, "optimal_length": 0.12, "slack_length": 0.2,
          "curves": "millard2012", "mass": {mass},
          "nodes": [ {{ "body": "thigh", "point": [-0.2, 0.03], "z": {} }},
                     {{ "body": "thigh", "point": [0.22, 0.05], "kind": "sliding", "z": {} }},
                     {{ "body": "shank", "point": [-0.1, 0.03], "z": {} }} ] }},
        {{ "name": "ham", "max_force": 500, "optimal_length": 0.1, "slack_length": 0.25,
          "curves": "millard2012",
          "nodes": [ {{ "body": "thigh", "point": [-0.2, -0.03], "z": 0.02 }},
                     {{ "body": "thigh", "point": [0.2, -0.04], "z": 0.06,
                       "conditional": {{ "joint": "knee", "range": [-1.0, 1.0] }} }},
                     {{ "body": "shank", "point": [-0.1, -0.03], "z": 0.03 }} ] }} ] }}"#,
        z[0], z[1], z[2]
    ))
}

/// The path length with the z counted, from the node positions and the model's z.
fn length_by_formula(model: &Model, state: &strand_sim::State, m: usize) -> f64 {
    let p = observe::node_positions(model, state, m);
    let on = observe::nodes_on_path(model, state, m);
    let z: Vec<f64> = model.muscles[m].nodes.iter().map(|n| n.z).collect();
    let kept: Vec<usize> = (0..p.len()).filter(|&k| on[k]).collect();
    kept.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            ((p[b][0] - p[a][0]).powi(2) + (p[b][1] - p[a][1]).powi(2) + (z[b] - z[a]).powi(2)).sqrt()
        })
        .sum()
}

#[test]
fn a_segments_length_counts_its_ends_z_offset() {
    let flat = model([0.0; 3], 0.0).unwrap();
    let out = model([0.01, 0.05, -0.02], 0.0).unwrap();
    for turn in [0.0, 0.9, -1.4] {
        let mut s = out.initial_state();
        s.q[5] += turn;
        for m in 0..2 {
            let l = observe::muscle_length(&out, &s, m);
            let f = length_by_formula(&out, &s, m);
            assert!((l - f).abs() < 1e-15, "muscle {m}, turn {turn}: {l} vs {f}");
        }
        // The in-plane model at the same pose is shorter by what the z adds.
        let mut s0 = flat.initial_state();
        s0.q[..6].copy_from_slice(&s.q[..6]);
        let (l0, l) = (
            observe::muscle_length(&flat, &s0, 0),
            observe::muscle_length(&out, &s, 0),
        );
        assert!(l - l0 > 1e-3, "turn {turn}: {l} vs in plane {l0}");
    }
    // The conditional node off the path (the knee beyond its range): the straight run from
    // origin to insertion, z offset 0.01 m.
    let mut s = out.initial_state();
    s.q[5] += -1.4;
    assert_eq!(observe::nodes_on_path(&out, &s, 1), [true, false, true]);
}

#[test]
fn the_force_out_of_the_plane_is_minus_the_strand_energys_gradient() {
    let model = model([0.01, 0.05, -0.02], 0.0).unwrap();
    let mut ws = Workspace::new(&model);
    for turn in [0.0, -1.4] {
        let mut state = model.initial_state();
        // Stretched into the passive range (tendons and fibres).
        state.q[5] += turn;
        state.q[3] += 0.03;
        state.activation = vec![0.0; 2];
        let elastic = |q: &[f64], ws: &mut Workspace| {
            let mut s = state.clone();
            s.q.copy_from_slice(q);
            observe::energy(&model, &s, ws).elastic
        };
        assert!(elastic(&state.q, &mut ws) > 1e-3, "the strands store energy");
        let force = observe::muscle_generalized_force(&model, &state, &mut ws);
        let d = 1e-6;
        for i in 0..model.n_dof() {
            let (mut qp, mut qm) = (state.q.clone(), state.q.clone());
            qp[i] += d;
            qm[i] -= d;
            let fd = -(elastic(&qp, &mut ws) - elastic(&qm, &mut ws)) / (2.0 * d);
            let err = (fd - force[i]).abs() / (1.0 + fd.abs());
            assert!(
                err < 1e-6,
                "turn {turn}, coordinate {i}: -dE/dq {fd} vs Q {}",
                force[i]
            );
        }
    }
}

/// Muscle 0's two segments and node positions after 200 steps at full excitation.
fn after_steps(z: [f64; 3]) -> (Vec<observe::SegmentInfo>, Vec<[f64; 2]>) {
    let model = std::sync::Arc::new(model(z, 0.0).unwrap());
    let mut sim = Simulator::new(model.clone());
    let mut ws = Workspace::new(&model);
    for _ in 0..200 {
        sim.step(&[1.0, 0.0]).unwrap();
    }
    let segs = observe::segments(&model, sim.state(), &mut ws)
        .into_iter()
        .filter(|s| s.muscle == 0)
        .collect();
    (segs, observe::node_positions(&model, sim.state(), 0))
}

#[test]
fn a_massless_strands_sliding_node_is_set_at_equal_strains_with_the_z_counted() {
    let (flat, _) = after_steps([0.0; 3]);
    let (segs, p) = after_steps([0.01, 0.08, -0.02]);
    let chord = |a: usize, b: usize| (p[b][0] - p[a][0]).hypot(p[b][1] - p[a][1]);
    assert!(
        (segs[0].length - (chord(0, 1).powi(2) + 0.07f64.powi(2)).sqrt()).abs() < 1e-12,
        "the first segment's length counts its 7 cm z offset"
    );
    let equal = (segs[0].strain - segs[1].strain).abs();
    // The material shared out by the in-plane chords instead: the strains would differ by this.
    let total = segs[0].material_length + segs[1].material_length;
    let ds0 = total * chord(0, 1) / (chord(0, 1) + chord(1, 2));
    let by_chords = (segs[0].length / ds0 - segs[1].length / (total - ds0)).abs();
    let in_plane = (flat[0].strain - flat[1].strain).abs();
    println!("strain difference with z {equal:.1e} (in the plane {in_plane:.1e}; shared by the chords it would be {by_chords:.1e})");
    // As equal as in the plane (the step's post-stabilisation moves the nodes after they are
    // set), and far from the chords' share.
    assert!(
        equal < 1e-5 && equal < 2.0 * in_plane.max(1e-7),
        "strains differ by {equal}"
    );
    assert!(by_chords > 100.0 * equal, "{by_chords} vs {equal}");
}

#[test]
fn the_loader_refuses_a_z_on_a_strand_with_mass_or_a_z_that_is_not_finite() {
    let e = model([0.0, 0.05, 0.0], 0.1).unwrap_err().to_string();
    assert!(e.contains(r#"muscles[0] "quad".nodes[1].z"#), "{e}");
    assert!(e.contains("massless"), "{e}");
    let e = model([0.0, 1e9, 0.0], 0.0).unwrap_err().to_string();
    assert!(
        e.contains(r#"muscles[0] "quad".nodes[1]"#) && e.contains(".z"),
        "{e}"
    );
    model([0.0; 3], 0.1).unwrap();
}
