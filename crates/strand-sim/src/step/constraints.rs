//! Stage 4, constraints: q, contact state => velocity-level rows. Equalities: fixed bodies,
//! hinge joints
//! (2 rows each) and the friction joint's horizontal pin while engaged. Inequalities, always
//! present in a fixed order so the active set carries over between steps: joint limits, the
//! friction point and every contact corner against the ground, segment strain limits and
//! material-length floors. A row for a position gap `d >= 0` reads `d_dot >= -max(d, 0) / h`
//! (no crossing within the step; penetration left over is removed by post-stabilisation).

use crate::dense::RowSet;
use crate::geometry::body_point_sc;
use crate::model::Model;
use crate::state::State;
use crate::workspace::Workspace;

/// The velocity row of a body point's world velocity component `axis` (0 = x, 1 = y), times
/// `w`: columns `3b + axis` and `3b + 2`.
#[inline(always)]
pub(crate) fn point_row(b: usize, d: [f64; 2], axis: usize, w: f64) -> ([usize; 2], [f64; 2]) {
    let dtheta = if axis == 0 { -d[1] } else { d[0] };
    ([3 * b + axis, 3 * b + 2], [w, w * dtheta])
}

/// The row of `point_row(child) - point_row(parent)` (a hinge, or any two-body point gap).
#[inline(always)]
fn gap_row(c: usize, dc: [f64; 2], p: usize, dp: [f64; 2], axis: usize) -> ([usize; 4], [f64; 4]) {
    let (ic, vc) = point_row(c, dc, axis, 1.0);
    let (ip, vp) = point_row(p, dp, axis, -1.0);
    ([ic[0], ic[1], ip[0], ip[1]], [vc[0], vc[1], vp[0], vp[1]])
}

/// Acceleration of a body point at zero body acceleration: the centripetal term -omega^2 d.
#[inline(always)]
fn centripetal(v: &[f64], b: usize, d: [f64; 2]) -> [f64; 2] {
    let w = v[3 * b + 2];
    [-w * w * d[0], -w * w * d[1]]
}

/// Build the velocity-level rows for the step from `state` (segments and `ws.rot` must be
/// current: `kinematics::update` and `strands::measure` on `state`).
///
/// Point rows carry the second-order term of the position update: since
/// p(q + h v) = p(q) + h J v + (h^2 / 2) a_c with a_c the centripetal acceleration (estimated
/// from the previous velocity), the row `J v = -(h/2) a_c` makes the new velocity tangent at
/// the step's midpoint, as a leapfrog velocity should be. Without it the projection of the
/// velocity onto the start-of-step tangent dissipates energy at O(h) and drifts the joints.
#[inline(never)]
pub(crate) fn build(model: &Model, state: &State, h: f64, ws: &mut Workspace) {
    let q = &state.q;
    let v = &state.v;
    let eq = &mut ws.eq;
    let ineq = &mut ws.ineq;
    let rot = ws.rot.get();
    let body_point = |q: &[f64], b: usize, r: [f64; 2]| body_point_sc(q, rot[b], b, r);
    eq.clear();
    ineq.clear();
    for (b, body) in model.bodies.iter().enumerate() {
        if body.fixed.is_some() {
            for k in 0..3 {
                eq.push(0.0, [3 * b + k], [1.0]);
            }
        }
    }
    for j in &model.joints {
        if let Some(t) = &j.translation {
            moving_hinge(q, v, h, rot, j, t, eq);
            continue;
        }
        let (_, dp) = body_point(q, j.parent, j.parent_anchor);
        let (_, dc) = body_point(q, j.child, j.child_anchor);
        let (ap, ac) = (centripetal(v, j.parent, dp), centripetal(v, j.child, dc));
        for axis in 0..2 {
            let (cols, vals) = gap_row(j.child, dc, j.parent, dp, axis);
            eq.push(-0.5 * h * (ac[axis] - ap[axis]), cols, vals);
        }
    }
    if let Some(g) = model.rigid_ground() {
        if state.contact.pin_x.is_some() {
            let (_, d) = body_point(q, g.body, g.pinned_point(state.contact.pin_point));
            let (cols, vals) = point_row(g.body, d, 0, 1.0);
            eq.push(-0.5 * h * centripetal(v, g.body, d)[0], cols, vals);
        }
        for pin in state.contact.more_pins.iter().flatten() {
            let (b, c) = g.contacts[pin.0];
            let (_, d) = body_point(q, b, c);
            let (cols, vals) = point_row(b, d, 0, 1.0);
            eq.push(-0.5 * h * centripetal(v, b, d)[0], cols, vals);
        }
    }
    for j in &model.joints {
        if let Some([lo, hi]) = j.limits {
            let ang = q[3 * j.child + 2] - q[3 * j.parent + 2];
            let (c, p) = (3 * j.child + 2, 3 * j.parent + 2);
            ineq.push(-(ang - lo).max(0.0) / h, [c, p], [1.0, -1.0]);
            ineq.push(-(hi - ang).max(0.0) / h, [c, p], [-1.0, 1.0]);
        }
    }
    if let Some(g) = model.rigid_ground() {
        let contact = |ineq: &mut RowSet, b: usize, r: [f64; 2]| {
            let (p, d) = body_point(q, b, r);
            let (cols, vals) = point_row(b, d, 1, 1.0);
            ineq.push(-p[1].max(0.0) / h - 0.5 * h * centripetal(v, b, d)[1], cols, vals);
        };
        contact(ineq, g.body, g.point);
        for &(b, c) in &g.contacts {
            contact(ineq, b, c);
        }
    }
    for m in &model.muscles {
        let segs = &ws.segments[m.first_segment..m.first_segment + m.nodes.len() - 1];
        for seg in segs {
            ineq.push_scaled(-(m.strain_max - seg.strain).max(0.0) / h, &seg.g, -1.0);
        }
    }
    for m in &model.muscles {
        for k in 0..m.nodes.len() - 1 {
            let seg = &ws.segments[m.first_segment + k];
            let fixed = &model.layout.segments[m.first_segment + k];
            if !fixed.variable_ds {
                continue;
            }
            let floor = m.min_segment_fraction * fixed.ds_rest;
            // The material between the segment's own nodes (on a varying path the segment
            // may run past the next node, whose material the floor still keeps ordered).
            let ds = if m.varying_path {
                ws.node_s[m.first_node + k + 1] - ws.node_s[m.first_node + k]
            } else {
                seg.ds
            };
            let b = -(ds - floor).max(0.0) / h;
            let sliding = |node: &crate::model::Node| match (node.kind, node.dof) {
                (crate::spec::NodeKind::Sliding, Some(c)) => Some(c),
                _ => None,
            };
            match (sliding(&m.nodes[k + 1]), sliding(&m.nodes[k])) {
                (Some(hi), Some(lo)) => ineq.push(b, [hi, lo], [1.0, -1.0]),
                (Some(hi), None) => ineq.push(b, [hi], [1.0]),
                (None, Some(lo)) => ineq.push(b, [lo], [-1.0]),
                (None, None) => ineq.push(b, [], []),
            }
        }
    }
}

/// The two rows of a hinge whose parent anchor moves with the joint angle theta
/// (`Joint::translation`): the gap `x_c + R_c a_c - x_p - R_p (a_p + g(theta))`, whose
/// velocity has, besides a plain hinge's terms, `-R_p g'(theta) theta_dot` with
/// `theta_dot = omega_c - omega_p`. Its second-order term: the parent point's acceleration at
/// zero body accelerations is `-omega_p^2 d_p + 2 omega_p theta_dot perp(R_p g') + theta_dot^2
/// R_p g''`.
fn moving_hinge(
    q: &[f64],
    v: &[f64],
    h: f64,
    rot: &[(f64, f64)],
    j: &crate::model::Joint,
    t: &crate::model::Translation,
    eq: &mut RowSet,
) {
    let (p, c) = (j.parent, j.child);
    let (off, d1, d2) = t.eval(j.angle(q));
    let anchor = [j.parent_anchor[0] + off[0], j.parent_anchor[1] + off[1]];
    let (_, dp) = body_point_sc(q, rot[p], p, anchor);
    let (_, dc) = body_point_sc(q, rot[c], c, j.child_anchor);
    let e = crate::geometry::rotate_sc(rot[p], d1);
    let e2 = crate::geometry::rotate_sc(rot[p], d2);
    let (wp, rate) = (v[3 * p + 2], v[3 * c + 2] - v[3 * p + 2]);
    let ac = centripetal(v, c, dc);
    let cp = centripetal(v, p, dp);
    let ap = [
        cp[0] - 2.0 * wp * rate * e[1] + rate * rate * e2[0],
        cp[1] + 2.0 * wp * rate * e[0] + rate * rate * e2[1],
    ];
    for axis in 0..2 {
        let (cols, mut vals) = gap_row(c, dc, p, dp, axis);
        vals[1] -= e[axis];
        vals[3] += e[axis];
        eq.push(-0.5 * h * (ac[axis] - ap[axis]), cols, vals);
    }
}
