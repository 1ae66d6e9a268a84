//! A hinged pendulum: small-angle period and joint drift.

use strand_sim::{observe, step, Model, Workspace};

/// A heavy fixed base (pinned by a huge mass + a hinge) and a rod hanging from it.
fn pendulum(angle: f64) -> Model {
    let json = format!(
        r#"{{ "name": "pendulum", "bodies": [
            {{ "name": "anchor", "mass": 1e9, "inertia": 1e9, "size": [0.1, 0.1], "position": [0, 2],
               "fixed": true }},
            {{ "name": "rod", "mass": 1.5, "inertia": 0.04, "size": [0.6, 0.04], "angle": {angle} }} ],
          "joints": [ {{ "name": "pivot", "parent": "anchor", "child": "rod",
              "parent_anchor": [0, 0], "child_anchor": [0.3, 0] }} ] }}"#
    );
    Model::from_json_str(&json).unwrap()
}

#[test]
fn small_angle_period_and_joint_drift() {
    // Rod hangs from its end at (0.3, 0) local; rest angle pi/2 puts the rod below the pivot.
    let theta0 = std::f64::consts::FRAC_PI_2 + 0.02;
    let model = pendulum(theta0);
    let mut state = model.initial_state();
    let mut ws = Workspace::new(&model);
    let (m, i_c, d, g): (f64, f64, f64, f64) = (1.5, 0.04, 0.3, 9.81);
    // The small-angle period with the first finite-amplitude correction, T0 (1 + theta0^2 / 16)
    // (2.5e-5 here; the next term is O(theta0^4), 1e-9).
    let amplitude: f64 = 0.02;
    let expected = 2.0
        * std::f64::consts::PI
        * ((i_c + m * d * d) / (m * g * d)).sqrt()
        * (1.0 + amplitude * amplitude / 16.0);
    let mut prev = state.q[5] - std::f64::consts::FRAC_PI_2;
    let mut crossings = Vec::new();
    let mut max_drift: f64 = 0.0;
    while state.time < 10.0 {
        step(&model, &mut state, &mut ws, &[]).unwrap();
        let a = state.q[5] - std::f64::consts::FRAC_PI_2;
        if prev < 0.0 && a >= 0.0 {
            let frac = -prev / (a - prev);
            crossings.push(state.time - model.timestep * (1.0 - frac));
        }
        prev = a;
        let pa = observe::point_position(&state, 0, [0.0, 0.0]);
        let pb = observe::point_position(&state, 1, [0.3, 0.0]);
        let drift = ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2)).sqrt();
        max_drift = max_drift.max(drift);
    }
    assert!(crossings.len() >= 3, "pendulum did not swing");
    let periods: Vec<f64> = crossings.windows(2).map(|w| w[1] - w[0]).collect();
    let mean = periods.iter().sum::<f64>() / periods.len() as f64;
    let rel = (mean - expected).abs() / expected;
    // Measured: 2.6e-7, leapfrog's period error (omega h)^2 / 24 = 2.6e-7 (omega = 5.0 rad/s).
    assert!(rel < 1e-6, "period {mean} vs {expected} (rel {rel})");
    // Measured: 1.0e-10 m, the post-stabilisation gate.
    assert!(max_drift < 1e-9, "joint drift {max_drift} m");
}
