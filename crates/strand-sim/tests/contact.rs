//! Ground contact: resting, dropping, friction joint and takeoff / touchdown events.

use strand_sim::{observe, step, Model, Workspace};

fn box_on_ground(y: f64, vy: f64) -> Model {
    // A box dropped from above the takeoff height starts in the air on purpose.
    let airborne = y - 0.1 > 1e-4;
    let json = format!(
        r#"{{ "name": "rest", "starts_airborne": {airborne}, "bodies": [
            {{ "name": "box", "mass": 10.0, "inertia": 0.2, "size": [0.4, 0.2],
               "position": [0, {y}], "velocity": [0, {vy}, 0] }} ],
          "ground": {{ "friction_body": "box", "friction_point": [0.2, -0.1] }} }}"#
    );
    Model::from_json_str(&json).unwrap()
}

#[test]
fn resting_box_neither_sinks_nor_bounces() {
    let model = box_on_ground(0.1, 0.0);
    let mut state = model.initial_state();
    let mut ws = Workspace::new(&model);
    let (mut lowest, mut highest) = (f64::MAX, f64::MIN);
    for _ in 0..4000 {
        step(&model, &mut state, &mut ws, &[]).unwrap();
        lowest = lowest.min(state.q[1]);
        highest = highest.max(state.q[1]);
    }
    // Measured: sank 0, bounced 0 (post-stabilisation keeps any error below its 1e-10 m gate).
    assert!(0.1 - lowest < 1e-9, "sank {} m", 0.1 - lowest);
    assert!(highest - 0.1 < 1e-9, "bounced {} m", highest - 0.1);
    assert_eq!(state.contact.takeoffs, 0);
    assert!(state.contact.pin_x.is_some());
}

#[test]
fn dropped_box_lands_without_bouncing_and_counts_a_touchdown() {
    // Starts 0.2 m up (corners at 0.2 m), falls and must come to rest at y = 0.1.
    let model = box_on_ground(0.3, 0.0);
    let mut state = model.initial_state();
    assert!(!state.contact.on_ground);
    let mut ws = Workspace::new(&model);
    // Measured: never below y = 0.1, at rest exactly at 0.1 with |vy| 5e-19 m/s. The bounds are
    // the post-stabilisation gate (1e-10 m) with a margin.
    for _ in 0..4000 {
        step(&model, &mut state, &mut ws, &[]).unwrap();
        assert!(state.q[1] > 0.1 - 1e-9, "penetrated to {}", state.q[1]);
    }
    assert!((state.q[1] - 0.1).abs() < 1e-9, "rests at {}", state.q[1]);
    assert!(state.v[1].abs() < 1e-12, "vy {}", state.v[1]);
    assert_eq!(state.contact.touchdowns, 1);
    assert!(state.contact.on_ground);
}

#[test]
fn friction_joint_pins_the_point_horizontally_until_takeoff() {
    // Box on the ground pushed sideways: the pin holds the corner, so it tips instead of sliding.
    let model = box_on_ground(0.1, 0.0);
    let mut state = model.initial_state();
    state.v[0] = 0.5;
    let mut ws = Workspace::new(&model);
    let x0 = observe::point_position(&state, 0, [0.2, -0.1])[0];
    for _ in 0..200 {
        step(&model, &mut state, &mut ws, &[]).unwrap();
        if state.contact.pin_x.is_some() {
            let p = observe::point_position(&state, 0, [0.2, -0.1]);
            assert!((p[0] - x0).abs() < 1e-9, "pinned point slid to {}", p[0]);
        }
    }
    // A box thrown up releases the pin and records a takeoff.
    let model = box_on_ground(0.1, 2.0);
    let mut state = model.initial_state();
    state.v[1] = 2.0;
    let mut ws = Workspace::new(&model);
    for _ in 0..100 {
        step(&model, &mut state, &mut ws, &[]).unwrap();
    }
    assert_eq!(state.contact.takeoffs, 1);
    assert!(state.contact.pin_x.is_none());
    assert!(state.contact.first_takeoff_time.unwrap() < 0.01);
}

/// A box falling flat while sliding at 1 m/s: the step in which its corners reach the ground
/// is split at the moment of impact, so the friction pin engages where the corner landed and
/// the box comes to rest at the same place whatever the time step; the time grid is kept.
#[test]
fn a_corner_skimming_just_above_the_ground_is_not_caught() {
    const IMPACT_GAP: f64 = 1e-6;
    // The box's bottom 50 um above the ground, moving sideways at 1 m/s and rising at 2 cm/s:
    // it flies for about 6 ms before its corners land. Friction acts only on a point that bears
    // on the ground, so until then nothing may touch the horizontal velocity (a friction
    // joint that engaged within 0.1 mm of the ground stopped it in the air).
    let model = box_on_ground(0.1 + 5e-5, 0.02);
    let mut state = model.initial_state();
    state.v[0] = 1.0;
    assert!(state.contact.pin_x.is_none(), "pinned in the air at the start");
    let mut ws = Workspace::new(&model);
    let mut airborne_steps = 0;
    while state.contact.pin_x.is_none() {
        let vx = state.v[0];
        step(&model, &mut state, &mut ws, &[]).unwrap();
        if state.contact.pin_x.is_none() {
            airborne_steps += 1;
            assert!(
                state.q[1] > 0.1 + IMPACT_GAP,
                "on the ground unpinned at t = {}",
                state.time
            );
            // Measured: exactly 1 (nothing acts horizontally; the x row is free).
            assert!(
                (state.v[0] - 1.0).abs() < 1e-12,
                "vx {} at t = {}",
                state.v[0],
                state.time
            );
        } else {
            // The landing: pinned where the corner met the ground, the step split there.
            assert!(state.q[1] - 0.1 < IMPACT_GAP, "pinned {} m up", state.q[1] - 0.1);
            assert!(vx == 1.0);
        }
        assert!(state.time < 0.1, "never landed");
    }
    // Rise 20 um for 2 ms, fall 70 um: about 5.8 ms in the air, 11 steps of 0.5 ms.
    assert!(
        (10..=12).contains(&airborne_steps),
        "{airborne_steps} airborne steps"
    );
}

#[test]
fn an_impact_inside_a_step_lands_where_the_point_meets_the_ground() {
    let landing = |h: f64| {
        let json = format!(
            r#"{{ "name": "slide", "timestep": {h}, "starts_airborne": true, "bodies": [
                {{ "name": "box", "mass": 10.0, "inertia": 0.2, "size": [0.4, 0.2],
                   "position": [0, 0.3], "velocity": [1.0, 0, 0] }} ],
              "ground": {{ "friction_body": "box", "friction_point": [0.2, -0.1] }} }}"#
        );
        let model = Model::from_json_str(&json).unwrap();
        let mut state = model.initial_state();
        let mut ws = Workspace::new(&model);
        let n = (0.4 / h).round() as u64;
        for _ in 0..n {
            step(&model, &mut state, &mut ws, &[]).unwrap();
        }
        assert_eq!(state.steps, n);
        assert_eq!(ws.stats().steps, n);
        assert!(ws.stats().impact_splits >= 1, "no impact split");
        (state.contact.pin_x.expect("pinned"), state.q[0])
    };
    // Free fall of the corners from 0.2 m: they land after sqrt(0.4 / 9.81) = 0.2019 s, at
    // x = 0.2 + 0.2019 m; the symplectic Euler fall (v_n = -g n h) reaches the ground h/2
    // earlier. Measured residuals against that: 2.1e-6 (1 ms), 4.5e-7, 7.8e-8, 7.8e-8 m
    // (0.125 ms). Without the split the pin sat on the step grid: 0.402 m for every h from
    // 1 to 0.25 ms.
    for h in [1e-3, 5e-4, 2.5e-4, 1.25e-4] {
        let (pin, x) = landing(h);
        let expected = 0.2 + (0.4f64 / 9.81).sqrt() - 0.5 * h;
        assert!(
            (pin - expected).abs() < 1e-5,
            "h {h}: pin {pin}, expected {expected}"
        );
        assert!((x + 0.2 - pin).abs() < 1e-9, "h {h}: the pinned box slid to {x}");
    }
}

/// A box standing on its heel corner alone (the friction point, at the toe, in the air)
/// falls toe-down: the friction joint holds the heel, so the box rotates about it instead of
/// skating on a frictionless corner (as it did when only the friction point could be pinned:
/// the heel then slid 3.8 cm), and keeps holding it after the toe has landed.
#[test]
fn a_corner_on_the_ground_is_held_when_the_friction_point_is_off_it() {
    // Tilted 0.3 rad, toe up: the heel corner (-0.2, -0.1) on the ground.
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let heel = [-0.2, -0.1];
    let y = -(heel[0] * s + heel[1] * c);
    let json = format!(
        r#"{{ "name": "heel", "bodies": [
            {{ "name": "box", "mass": 10.0, "inertia": 0.2, "size": [0.4, 0.2],
               "position": [0, {y}], "angle": 0.3 }} ],
          "ground": {{ "friction_body": "box", "friction_point": [0.2, -0.1] }} }}"#
    );
    let model = Model::from_json_str(&json).unwrap();
    let mut state = model.initial_state();
    assert_eq!(
        state.contact.pin_point,
        Some(0),
        "the heel is pinned at the start"
    );
    let x0 = observe::point_position(&state, 0, heel)[0];
    let mut ws = Workspace::new(&model);
    // Measured: the heel stays within 1e-15 m of its start; the box lands flat at 0.3 s.
    for _ in 0..1000 {
        step(&model, &mut state, &mut ws, &[]).unwrap();
        let p = observe::point_position(&state, 0, heel);
        assert!((p[0] - x0).abs() < 1e-9, "the heel slid to {} (from {x0})", p[0]);
    }
    assert!(state.q[2].abs() < 1e-9, "landed at angle {}", state.q[2]);
    assert_eq!(state.contact.pin_point, Some(0));
}

/// A joint limit reached inside a step splits it at that moment, as a ground impact does. Two
/// bodies hinged at both their centres, in zero gravity, spin freely (the hinge couples no
/// rotation) until the joint angle reaches its upper limit; the limit then stops the relative
/// rotation in a perfectly inelastic impact that keeps the angular momentum: both turn at
/// `(I_p w_p + I_c w_c) / (I_p + I_c)` from then on. With the split, the step that holds the
/// impact ends at the limit with both bodies already at that rate; without it, the limit's row
/// spread the impact over the whole step, which ended at the limit with the joint still
/// closing at `(hi - angle) / h` (the state's velocity is the mean over the step). Both land
/// the angles exactly at whole steps here, where the angular momentum and the joint angle are
/// linear in them.
#[test]
fn a_joint_limit_reached_inside_a_step_stops_the_joint_at_that_moment() {
    let (ip, ic, wp, wc, hi): (f64, f64, f64, f64, f64) = (0.3, 0.1, -1.0, 2.0, 0.1234);
    let t_hit = hi / (wc - wp);
    let w_after = (ip * wp + ic * wc) / (ip + ic);
    for h in [1e-3f64, 5e-4, 2.5e-4] {
        let json = format!(
            r#"{{ "name": "stop", "timestep": {h}, "gravity": [0, 0], "bodies": [
                {{ "name": "p", "mass": 2.0, "inertia": {ip}, "size": [0.4, 0.1],
                   "position": [0, 1], "velocity": [0, 0, {wp}] }},
                {{ "name": "c", "mass": 1.0, "inertia": {ic}, "size": [0.3, 0.1],
                   "velocity": [0, 0, {wc}] }} ],
              "joints": [ {{ "name": "j", "parent": "p", "child": "c", "parent_anchor": [0, 0],
                   "child_anchor": [0, 0], "limits": [-1.0, {hi}] }} ] }}"#
        );
        let model = Model::from_json_str(&json).unwrap();
        let mut state = model.initial_state();
        let mut ws = Workspace::new(&model);
        let n = (0.1 / h).round() as u64;
        for _ in 0..n {
            step(&model, &mut state, &mut ws, &[]).unwrap();
            let t = state.time;
            let (rate, w) = (state.v[5] - state.v[2], state.v[2]);
            if t > t_hit {
                assert!(
                    rate.abs() < 1e-12 && (w - w_after).abs() < 1e-12,
                    "h {h}, t {t:.4} s (impact at {t_hit:.5} s): the joint closes at {rate} rad/s, \
                     the parent turns at {w} rad/s (after the impact: {w_after})"
                );
            } else {
                assert!(
                    (rate - (wc - wp)).abs() < 1e-12,
                    "h {h}, t {t:.4} s: {rate} rad/s"
                );
            }
        }
        let (theta_p, theta_c) = (state.q[2], state.q[5]);
        let want = wp * t_hit + w_after * (state.time - t_hit);
        assert!(
            (theta_p - want).abs() < 1e-9,
            "h {h}: parent at {theta_p} rad, exact {want} rad ({:e} off)",
            theta_p - want
        );
        assert!(
            (theta_c - theta_p - hi).abs() < 1e-9,
            "h {h}: joint angle {}",
            theta_c - theta_p
        );
        assert_eq!(ws.stats().impact_splits, 1, "h {h}");
    }
}
