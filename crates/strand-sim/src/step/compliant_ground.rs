//! Part of stage 3, forces: on a compliant ground ([`crate::model::Ground::compliant`]), the
//! state => each contact sphere's Hunt-Crossley normal force and friction into the generalised
//! force f, with their derivatives as implicit terms of H and c (as the strands' tensions: the
//! normal damping and the friction's secant in hD, the Hertz stiffness in h^2 K).
//!
//! A sphere of radius R whose centre is at height y sinks d = R - y into the ground. As Simbody
//! (OpenSim's engine) does, the force acts at the middle of the overlap, d/2 below the surface
//! under the centre, and the velocities are that point's:
//!
//! - normal: `f = f_H(d) (1 + 3/2 c v_n)`, `f_H = 4/3 k d sqrt(R k d)`, `v_n` the approach
//!   speed; not below 0 (the ground does not pull);
//! - friction: `f mu(s)` against the slip `s` ([`crate::model::HuntCrossley::friction_coefficient`]),
//!   implicit through its secant `f mu(s) / s` as a damper (the slope `mu'(0)` at rest).
//!   Simbody multiplies by the unclamped `f` (a sphere leaving faster than `2 / (3 c)` would be
//!   pushed along its slip); here by the clamped one, so friction never drives a slip.
//!
//! The linearisation `f(v_new) = f(v) - D (v_new - v)`, `f(q_new) = f(q) - K h v_new` gives
//! `H += h D + h^2 K`, `c += h D v`; every D and K is at least 0 (a sphere leaving fast adds
//! nothing; the friction's secant is positive), which keeps H positive definite.

use crate::geometry::body_point_sc;
use crate::model::Model;
use crate::state::State;
use crate::workspace::Workspace;

/// Add the spheres' forces and implicit terms for a step of length `h` from `state`.
pub(crate) fn add(model: &Model, state: &State, h: f64, ws: &mut Workspace) {
    let Some(contact) = model.ground.as_ref().and_then(|g| g.compliant.as_ref()) else {
        return;
    };
    let n = ws.n;
    let (q, v) = (&state.q, &state.v);
    for &(b, centre, radius) in &contact.spheres {
        let sc = q[3 * b + 2].sin_cos();
        let (c, _) = body_point_sc(q, sc, b, centre);
        let depth = radius - c[1];
        if !(depth > 0.0) {
            continue;
        }
        // The lever from the body's centre of mass to the point of action.
        let d = [c[0] - q[3 * b], -0.5 * depth - q[3 * b + 1]];
        let omega = v[3 * b + 2];
        let vx = v[3 * b] - omega * d[1];
        let vy = v[3 * b + 1] + omega * d[0];
        let hertz = contact.hertz(depth, radius);
        let f = hertz * (1.0 + 1.5 * contact.dissipation * -vy);
        if !(f > 0.0) {
            continue;
        }
        let slip = vx.abs();
        let friction = if slip > 0.0 {
            -f * contact.friction_coefficient(slip) * vx.signum()
        } else {
            0.0
        };
        let force = &mut ws.force;
        force[3 * b] += friction;
        force[3 * b + 1] += f;
        force[3 * b + 2] += d[0] * f - d[1] * friction;
        // Normal: damping 3/2 c f_H and stiffness df/dd = 3/2 f / d on the row (0, 1, d_x).
        let damping = 1.5 * contact.dissipation * hertz;
        let stiffness = 1.5 * f / depth;
        add_row(
            &mut ws.hess,
            n,
            b,
            [0.0, 1.0, d[0]],
            h * damping + h * h * stiffness,
        );
        add_rhs(&mut ws.dv, b, [0.0, 1.0, d[0]], h * damping * vy);
        // Friction as a damper on the row (1, 0, -d_y): its secant f mu(s) / s (the slope
        // mu'(0) at rest), never below 0 and at least the law's slope where the law rises, so
        // the friction of the step's end velocity cannot reverse the slip (on the Stribeck
        // law's falling branch the slope alone would be negative and the friction explicit).
        let slope = if slip > 0.0 {
            f * contact.friction_coefficient(slip) / slip
        } else {
            f * contact.friction_slope_at_rest()
        };
        if slope > 0.0 {
            add_row(&mut ws.hess, n, b, [1.0, 0.0, -d[1]], h * slope);
            add_rhs(&mut ws.dv, b, [1.0, 0.0, -d[1]], h * slope * vx);
        }
    }
}

/// `w g g'` into the lower triangle of body `b`'s 3 x 3 block of the n x n `hess`.
fn add_row(hess: &mut [f64], n: usize, b: usize, g: [f64; 3], w: f64) {
    for i in 0..3 {
        for j in 0..=i {
            hess[(3 * b + i) * n + 3 * b + j] += w * g[i] * g[j];
        }
    }
}

/// `s g` into body `b`'s three entries of `rhs`.
fn add_rhs(rhs: &mut [f64], b: usize, g: [f64; 3], s: f64) {
    for i in 0..3 {
        rhs[3 * b + i] += s * g[i];
    }
}
