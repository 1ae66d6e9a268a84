//! Compliant tendons (series elastic element): the law's closed forms against their equations
//! and finite differences, and the simulated muscle-tendon unit against statics and energy.

use strand_sim::muscle_law::MuscleParams;
use strand_sim::{observe, step, Model, Workspace};

fn params() -> MuscleParams {
    MuscleParams {
        max_force: 2000.0,
        optimal_length: 0.08,
        slack_length: 0.25,
        rest_length: 0.33,
        tendon_strain: 0.04,
        ..MuscleParams::default()
    }
}

#[test]
fn tendon_curve_is_c1_and_its_slope_is_right() {
    let p = params();
    let d = 1e-7;
    for i in 0..400 {
        let e = -0.01 + 0.08 * (i as f64 + 0.31) / 400.0;
        let (f, df) = p.tendon_force_with_slope(e);
        let fd = (p.tendon_force_with_slope(e + d).0 - p.tendon_force_with_slope(e - d).0) / (2.0 * d);
        assert!(
            (fd - df).abs() < 1e-5 * (1.0 + df),
            "slope at e = {e}: {fd} vs {df}"
        );
        assert!(f >= 0.0);
    }
    // Continuous value and slope at e0, F_max there.
    let e0 = p.tendon_strain;
    let (below, sb) = p.tendon_force_with_slope(e0 - 1e-12);
    let (above, sa) = p.tendon_force_with_slope(e0 + 1e-12);
    assert!((below - 1.0).abs() < 1e-9 && (above - 1.0).abs() < 1e-9);
    assert!((sb - sa).abs() < 1e-6 * sa);
}

#[test]
fn tendon_tension_strain_derivative_matches_finite_differences() {
    let p = params();
    let d = 1e-8;
    for &(eps, lm) in &[(0.001, 1.0), (0.02, 0.9), (-0.03, 0.7), (0.05, 1.2)] {
        let t = p.tendon_tension(eps, lm);
        let fd = (p.tendon_tension(eps + d, lm).force - p.tendon_tension(eps - d, lm).force) / (2.0 * d);
        assert!(
            (fd - t.d_strain).abs() < 1e-4 * (1.0 + fd.abs()),
            "{eps} {lm}: {fd} vs {}",
            t.d_strain
        );
        assert_eq!(t.d_strain_rate, 0.0);
    }
}

#[test]
fn fibre_velocity_solves_the_damped_equilibrium_on_every_piece() {
    let p = params();
    let beta = p.fibre_damping;
    let mut pieces = [0usize; 4];
    for i in 0..60 {
        let c = i as f64 / 59.0 * 1.2;
        for j in 0..80 {
            let r = -0.5 + 2.5 * j as f64 / 79.0;
            let (v, dv) = p.fibre_velocity(c, r);
            let resid = c * p.force_velocity(v) + beta * v - r;
            assert!(resid.abs() < 1e-11, "c {c} r {r}: v {v}, residual {resid}");
            let piece = if v <= -1.0 {
                0
            } else if v <= 0.0 {
                1
            } else if v <= p.fv_max - 1.0 {
                2
            } else {
                3
            };
            pieces[piece] += 1;
            let d = 1e-7;
            let fd = (p.fibre_velocity(c, r + d).0 - p.fibre_velocity(c, r - d).0) / (2.0 * d);
            // The slope jumps at the breakpoints of f_V'; skip the few samples straddling one.
            let near_break = [-1.0, 0.0, p.fv_max - 1.0].iter().any(|b| (v - b).abs() < 1e-5);
            if !near_break {
                assert!(
                    (fd - dv).abs() < 1e-5 * (1.0 + dv.abs()),
                    "dv/dr at c {c} r {r}: {fd} vs {dv}"
                );
            }
        }
    }
    assert!(
        pieces.iter().all(|&n| n > 0),
        "every piece of f_V sampled: {pieces:?}"
    );
}

#[test]
fn equilibrium_balances_tendon_and_fibre_and_is_the_fixed_point_of_the_step() {
    let p = params();
    for &a in &[0.0, 0.2, 0.7, 1.0] {
        for &l in &[0.31, 0.33, 0.345, 0.36] {
            let lm = p.equilibrium_fibre_length(l, a);
            let ft = p.tendon_force_with_slope(p.tendon_strain_at(l, lm)).0;
            let fm = a * p.force_length(lm) + p.passive(lm);
            assert!((ft - fm).abs() < 1e-9, "a {a} L {l}: tendon {ft} fibre {fm}");
            // The step leaves an equilibrium where it is (to the bisection's accuracy) ...
            let next = p.fibre_step(l, lm, a, 5e-4);
            assert!((next - lm).abs() < 1e-9, "a {a} L {l}: moved {}", next - lm);
        }
    }
    // ... and walks any other fibre length to it, at a fixed muscle-tendon length.
    let (l, a) = (0.34, 0.8);
    let target = p.equilibrium_fibre_length(l, a);
    for start in [0.6, 1.0, 1.4] {
        let mut lm = start;
        for _ in 0..4000 {
            lm = p.fibre_step(l, lm, a, 5e-4);
        }
        assert!((lm - target).abs() < 1e-6, "from {start}: {lm} vs {target}");
    }
    // A very stiff tendon (short slack length, long fibre) and a long step do not oscillate.
    let stiff = MuscleParams {
        slack_length: 0.02,
        optimal_length: 0.15,
        rest_length: 0.17,
        ..p
    };
    let target = stiff.equilibrium_fibre_length(0.17, 1.0);
    let mut lm = 1.3;
    let mut prev = (lm - target).abs();
    for _ in 0..200 {
        lm = stiff.fibre_step(0.17, lm, 1.0, 2e-3);
        let err = (lm - target).abs();
        assert!(err <= prev + 1e-12, "error grew from {prev} to {err}");
        prev = err;
    }
}

/// A 10 kg box hanging from a fixed ceiling body by one compliant-tendon muscle.
fn hanging(initial_activation: f64, drop: f64) -> Model {
    let json = format!(
        r#"{{ "name": "hang",
        "bodies": [
          {{ "name": "ceiling", "mass": 1.0, "inertia": 0.1, "size": [0.4, 0.05], "position": [0, 1], "fixed": true }},
          {{ "name": "box", "mass": 10.0, "inertia": 0.05, "size": [0.1, 0.1], "position": [0, {y}] }} ],
        "muscles": [ {{ "name": "m", "max_force": 2000, "optimal_length": 0.08, "slack_length": 0.25,
            "tendon_strain": 0.04, "initial_activation": {initial_activation},
            "nodes": [ {{ "body": "ceiling", "point": [0, 0] }}, {{ "body": "box", "point": [0, 0.05] }} ] }} ] }}"#,
        y = 1.0 - 0.05 - 0.34 - drop
    );
    Model::from_json_str(&json).unwrap()
}

#[test]
fn an_active_muscle_tendon_unit_holds_a_hanging_weight_at_its_equilibrium() {
    let model = hanging(0.5, 0.0);
    let mut state = model.initial_state();
    let mut ws = Workspace::new(&model);
    let a = [0.5];
    for _ in 0..6000 {
        step(&model, &mut state, &mut ws, &a).unwrap();
    }
    // At rest after 3 s: the tendon carries the weight, the fibre sits at the equilibrium.
    let segs = observe::segments(&model, &state, &mut ws);
    let weight = 10.0 * 9.81;
    assert!(
        (segs[0].tension - weight).abs() < 1e-3 * weight,
        "tension {} vs weight {weight}",
        segs[0].tension
    );
    let p = &model.muscles[0].params;
    let l = observe::muscle_length(&model, &state, 0);
    let lm = state.fibre_length[0];
    let eq = p.equilibrium_fibre_length(l, 0.5);
    assert!((lm - eq).abs() < 1e-4, "fibre {lm} vs equilibrium {eq}");
    assert!(
        state.v.iter().all(|v| v.abs() < 1e-3),
        "still moving: {:?}",
        state.v
    );
    // The tendon stretch is the one its curve gives for the weight: (e/e0)^2 = W / F_max.
    let e = p.tendon_strain_at(l, lm);
    let expected = 0.04 * (weight / 2000.0).sqrt();
    assert!(
        (e - expected).abs() < 1e-3 * expected,
        "tendon strain {e} vs {expected}"
    );
}

#[test]
fn a_passive_unit_catching_a_falling_weight_creates_no_energy() {
    // Activation 0: the fibre only has its damping and passive element; the box falls 5 cm,
    // the tendon and the fibre's parallel element catch it. Energy may only be dissipated.
    let model = hanging(0.0, -0.05);
    let mut state = model.initial_state();
    let mut ws = Workspace::new(&model);
    let e0 = observe::energy(&model, &state, &mut ws).total();
    let mut max_tension: f64 = 0.0;
    let mut last = e0;
    for k in 0..4000 {
        step(&model, &mut state, &mut ws, &[0.0]).unwrap();
        let e = observe::energy(&model, &state, &mut ws).total();
        // The leapfrog mean velocity makes the reported kinetic energy off by O(h) (a few
        // mJ here); beyond that nothing may appear.
        assert!(e <= e0 + 0.05, "step {k}: energy {e} above the initial {e0}");
        last = e;
        max_tension = max_tension.max(observe::segments(&model, &state, &mut ws)[0].tension);
    }
    assert!(
        max_tension > 10.0 * 9.81,
        "the unit caught the box (peak {max_tension} N)"
    );
    assert!(
        last < e0 - 0.1,
        "the fibre damping dissipated energy: {e0} -> {last}"
    );
}

#[test]
fn states_of_another_shape_are_refused() {
    let model = hanging(0.5, 0.0);
    let mut state = model.initial_state();
    state.fibre_length.clear();
    let mut ws = Workspace::new(&model);
    let before = state.clone();
    let err = step(&model, &mut state, &mut ws, &[0.5]).unwrap_err();
    assert!(err.to_string().contains("fibre_length"), "{err}");
    assert_eq!(state, before);
}

#[test]
fn a_compliant_tendon_over_a_sliding_node_settles_to_equal_strain() {
    // A pulley on a fixed frame; only the material coordinate of the sliding node moves. The
    // uneven initial split (strains 0.18 and -0.04 over rest length 0.8 m) must even out and the
    // material must come to rest: nothing physical damps this mode (the fibre's damping acts on
    // the whole muscle), so it is the step's job not to let it ring
    // (`solver.tendon_stiffness_damping`; with none the node kept sliding at 0.1-0.3 m/s).
    let json = r#"{ "name": "pulley", "bodies": [
        { "name": "frame", "mass": 1.0, "inertia": 1.0, "size": [1.0, 0.1], "position": [0, 1], "fixed": true } ],
      "muscles": [ { "name": "m", "max_force": 1000, "optimal_length": 0.1, "slack_length": 0.7,
          "tendon_strain": 0.04, "mass": 0.1, "initial_activation": 0.5,
          "nodes": [ { "body": "frame", "point": [-0.3, 0], "s": 0.0 },
                     { "body": "frame", "point": [0.0, 0.3], "kind": "sliding", "s": 0.36 },
                     { "body": "frame", "point": [0.3, 0], "s": 0.8 } ] } ] }"#;
    let model = Model::from_json_str(json).unwrap();
    let mut state = model.initial_state();
    let mut ws = Workspace::new(&model);
    let before = observe::segments(&model, &state, &mut ws);
    assert!((before[0].strain - before[1].strain).abs() > 0.2);
    let mut late_speed: f64 = 0.0;
    for k in 0..4000 {
        step(&model, &mut state, &mut ws, &[0.5]).unwrap();
        if k >= 2000 {
            late_speed = late_speed.max(state.v[3].abs());
        }
    }
    let after = observe::segments(&model, &state, &mut ws);
    assert!(
        (after[0].strain - after[1].strain).abs() < 1e-6,
        "strains {} and {}",
        after[0].strain,
        after[1].strain
    );
    assert!(
        (after[0].tension - after[1].tension).abs() < 1e-2,
        "{} vs {}",
        after[0].tension,
        after[1].tension
    );
    assert!(
        late_speed < 1e-6,
        "material still sliding at {late_speed} m/s after 1 s"
    );
    assert!(
        (state.q[3] - 0.4).abs() < 1e-6,
        "pulley node at s = {}",
        state.q[3]
    );
}

#[test]
fn snapshots_without_fibre_lengths_can_still_be_observed() {
    // A state saved before compliant tendons existed has no `fibre_length`: observing it must
    // not panic, stepping it must be refused with a message.
    let model = Model::from_json_str(
        r#"{ "name": "m", "bodies": [ { "name": "b", "mass": 1.0, "inertia": 0.01, "size": [0.1, 0.1], "position": [0, 1] },
            { "name": "c", "mass": 1.0, "inertia": 0.01, "size": [0.1, 0.1], "position": [0, 0.5] } ],
            "muscles": [ { "name": "r", "max_force": 10, "optimal_length": 0.3, "slack_length": 0.1,
              "nodes": [ { "body": "b", "point": [0, 0] }, { "body": "c", "point": [0, 0] } ] } ] }"#,
    )
    .unwrap();
    let mut state = model.initial_state();
    state.fibre_length.clear();
    let mut ws = Workspace::new(&model);
    let e = observe::energy(&model, &state, &mut ws).total();
    assert!(e.is_finite());
    assert_eq!(observe::segments(&model, &state, &mut ws).len(), 1);
    assert!(step(&model, &mut state, &mut ws, &[0.0]).is_err());
}
