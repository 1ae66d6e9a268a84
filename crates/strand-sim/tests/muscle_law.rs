//! The Hill curves at exact values on their knots, slopes against finite differences, and
//! activation dynamics.

use strand_sim::MuscleParams;

#[test]
fn force_length_knots() {
    let p = MuscleParams::default(); // lmin 0.5, lmax 1.6
    for (l, f) in [
        (0.4, 0.0),
        (0.5, 0.0),
        (0.75, 0.5),
        (1.0, 1.0),
        (1.3, 0.5),
        (1.6, 0.0),
        (2.0, 0.0),
    ] {
        assert_eq!(p.force_length(l), f, "f_L({l})");
    }
}

#[test]
fn force_velocity_knots() {
    let p = MuscleParams::default(); // fvmax 1.4
    for (v, f) in [
        (-2.0, 0.0),
        (-1.0, 0.0),
        (-0.5, 0.25),
        (0.0, 1.0),
        (0.4, 1.4),
        (1.0, 1.4),
    ] {
        assert!(
            (p.force_velocity(v) - f).abs() < 1e-15,
            "f_V({v}) = {}",
            p.force_velocity(v)
        );
    }
}

#[test]
fn passive_knots() {
    let p = MuscleParams::default(); // fpmax 1.3, b = 1.3
    assert_eq!(p.passive(0.9), 0.0);
    assert_eq!(p.passive(1.0), 0.0);
    assert!((p.passive(1.3) - 0.325).abs() < 1e-15);
    assert!((p.passive(1.6) - 1.3).abs() < 1e-12);
}

#[test]
fn slopes_match_finite_differences() {
    let p = MuscleParams::default();
    let d = 1e-7;
    let check = |fd: f64, slope: f64, what: &str, x: f64| {
        let err = (fd - slope).abs();
        // Measured: worst 3.6e-9 (round-off of the differences, ~1e-16 / d; the curves are C1,
        // so a knot within d of a sample adds only O(d)). Was 1e-5.
        assert!(err < 1e-8, "{what}' at {x}: {fd} vs {slope}");
    };
    for i in 0..200 {
        let x = 0.3 + 1.5 * (i as f64 + 0.37) / 200.0;
        let fd = (p.force_length(x + d) - p.force_length(x - d)) / (2.0 * d);
        check(fd, p.force_length_with_slope(x).1, "f_L", x);
        let fd = (p.passive(x + d) - p.passive(x - d)) / (2.0 * d);
        check(fd, p.passive_with_slope(x).1, "f_P", x);
        let v = -1.2 + 2.0 * (i as f64 + 0.37) / 200.0;
        let fd = (p.force_velocity(v + d) - p.force_velocity(v - d)) / (2.0 * d);
        check(fd, p.force_velocity_with_slope(v).1, "f_V", v);
    }
}

#[test]
fn tension_combines_curves_and_its_derivatives_are_right() {
    let p = MuscleParams {
        max_force: 1000.0,
        optimal_length: 0.1,
        slack_length: 0.3,
        rest_length: 0.4,
        ..MuscleParams::default()
    };
    // At zero strain l~ = (0.4 - 0.3) / 0.1 = 1: full active force, no passive.
    let t = p.tension(0.0, 0.0, 0.5);
    assert!((t.force - 500.0).abs() < 1e-9);
    let (e, r, a, d) = (0.05, -0.3, 0.7, 1e-7);
    let t = p.tension(e, r, a);
    let fd_e = (p.tension(e + d, r, a).force - p.tension(e - d, r, a).force) / (2.0 * d);
    let fd_r = (p.tension(e, r + d, a).force - p.tension(e, r - d, a).force) / (2.0 * d);
    let err_e = (fd_e - t.d_strain).abs() / (1.0 + fd_e.abs());
    let err_r = (fd_r - t.d_strain_rate).abs() / (1.0 + fd_r.abs());
    // Measured: 1.6e-9 and 3.1e-10 relative (was 1e-3 for both).
    assert!(err_e < 5e-9, "d T / d eps {} vs {fd_e}", t.d_strain);
    assert!(err_r < 1e-9, "d T / d eps_dot {} vs {fd_r}", t.d_strain_rate);
}

#[test]
fn activation_dynamics_time_constants() {
    let p = MuscleParams::default(); // tau_act 10 ms, tau_deact 40 ms
                                     // Rising from 0: tau = 0.5 tau_act, so da/dt = 1 / 0.005.
    assert!((p.activation_rate(1.0, 0.0) - 200.0).abs() < 1e-9);
    // Falling from 1: tau = tau_deact / 2, da/dt = -1 / 0.02.
    assert!((p.activation_rate(0.0, 1.0) + 50.0).abs() < 1e-9);
    // Stepping never overshoots and converges.
    let mut a = 0.0;
    for _ in 0..1000 {
        a = p.activation_step(0.8, a, 0.0005);
        assert!(a <= 0.8);
    }
    assert!((a - 0.8).abs() < 1e-9);
}
