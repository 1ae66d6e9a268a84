//! Stage 7, stabilize: q_new => q_new + dq, post-stabilisation (Cline and Pai 2003): one
//! projection step `dq = argmin 1/2 dq' H dq  s.t.  G dq = -C(q_new)` onto the violated
//! position constraints: hinge gaps, the friction pin's horizontal drift, fixed bodies
//! (always), and ground penetration, exceeded joint limits, exceeded strain limits and
//! material-length floors (when violated). Velocities are untouched.
//!
//! The projection reuses the velocity QP's work: its rows G (the constraint Jacobians at the
//! start of the step, where the rows at q_new differ by O(h omega)), the Cholesky factor of its
//! Hessian H = M + h D + h^2 K as the metric (H = M without implicit strand terms), the solves
//! L^-1 g_i, and, when only equality rows take part, the factor of their Schur complement. The
//! step from an error C leaves O(h omega |C|) + O(|C|^2), corrected by the next steps.
//!
//! Gated: the errors C(q_new) are evaluated first (one `sin_cos` per body), and the projection
//! runs only when one exceeds its tolerance ([`PROJECT_ABOVE`]), so every error stays below it
//! from step to step. The equality rows always take part in a projection (so that correcting
//! one joint does not open another); an inequality row takes part when it is violated by more
//! than the tolerance, and stays held only while it pushes: a held inequality row whose
//! multiplier comes out negative is let go (the most negative first) and the projection made
//! again (`QpWorkspace::project`'s active-set step). Held as equalities, two nearly parallel
//! rows with slightly different errors (two bodies' corners on the ground under the hinge
//! between them) would take large multipliers of opposite signs and a correction hundreds of
//! times their errors, which pushed the fish's tail into the ground every other step.
//!
//! A failure is a failure: a projection that cannot be made (dependent rows with inconsistent
//! targets, a non-finite correction) is [`StepError::StabilizationFailed`], and a hinge gap or
//! ground penetration above [`MAX_CONSTRAINT_ERROR_M`] left after the step (projected or not,
//! post-stabilisation on or off) is [`StepError::ConstraintViolated`]. The residual after a
//! projection is bounded first without trigonometry (the errors before it plus how far the
//! correction can move a point, chord <= arc); only when that bound does not settle it are the
//! gaps evaluated at the corrected positions.

use crate::error::{StepError, MAX_CONSTRAINT_ERROR_M};
use crate::geometry::{body_point_sc, rotations};
use crate::model::{Model, Node};
use crate::spec::NodeKind;
use crate::state::State;
use crate::workspace::{qp_problem, Workspace};

/// Error above which the projection runs: metres for hinge gaps, the pin, penetration, fixed
/// bodies and material lengths; radians for joint limits; strain for strain limits. Below the
/// 1e-9 m joint drift the simulator promises, far above the O(|C|^2) a projection leaves.
pub(crate) const PROJECT_ABOVE: f64 = 1e-10;

/// Project `ws.q_new` back onto the constraint manifold (one step), if an error needs it, and
/// check that no hinge gap or ground penetration above [`MAX_CONSTRAINT_ERROR_M`] remains.
#[inline(never)]
pub(crate) fn project(model: &Model, state: &State, h: f64, ws: &mut Workspace) -> Result<(), StepError> {
    if !model.solver.post_stabilization {
        return check_residual(model, state, &ws.q_new);
    }
    let worst = errors(model, state, h, ws);
    if worst <= PROJECT_ABOVE {
        return Ok(());
    }
    let problem = qp_problem!(ws);
    let projected = ws
        .qp
        .project(&problem, &ws.proj_b, &ws.proj_extra, 1e-9, &mut ws.dq);
    let released = match projected {
        Ok(released) => released,
        Err(status) => {
            let dq_max = ws.dq.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            return Err(StepError::StabilizationFailed {
                time: state.time,
                what: format!(
                    "the position constraints are inconsistent (dependent constraints with \
                 different targets: an over-constrained pose?) or the correction is not finite; \
                 largest error {worst:.3e}, largest correction {dq_max:.3e}"
                ),
                status,
            });
        }
    };
    ws.stats.projections += 1;
    ws.stats.projection_releases += u64::from(released);
    for (q, d) in ws.q_new.iter_mut().zip(&ws.dq) {
        *q += d;
    }
    // After the correction a hinge gap is at most its value before (|gap| <= sqrt(2) worst)
    // plus the moves of its two anchors, a penetration at most its value plus one point's move;
    // a point r on body b moves by at most |dx_b| + |dy_b| + |dtheta_b| (|r_x| + |r_y|).
    let (mut shift, mut turn) = (0.0f64, 0.0f64);
    for d in ws.dq[..3 * model.bodies.len()].chunks_exact(3) {
        shift = shift.max(d[0].abs() + d[1].abs());
        turn = turn.max(d[2].abs());
    }
    let bound = std::f64::consts::SQRT_2 * worst + 2.0 * (shift + turn * max_arm(model));
    // A moving anchor also moves with the joint angle: no cheap bound, check exactly.
    let moving = model.joints.iter().any(|j| j.translation.is_some());
    if bound <= MAX_CONSTRAINT_ERROR_M && !moving {
        return Ok(());
    }
    check_residual(model, state, &ws.q_new)
}

/// Largest `|r_x| + |r_y|` of a hinge anchor, the friction point or a contact corner.
fn max_arm(model: &Model) -> f64 {
    let arm = |r: [f64; 2]| r[0].abs() + r[1].abs();
    let mut a = 0.0f64;
    for j in &model.joints {
        a = a.max(arm(j.parent_anchor)).max(arm(j.child_anchor));
    }
    if let Some(g) = model.rigid_ground() {
        a = a.max(arm(g.point));
        for &(_, c) in &g.contacts {
            a = a.max(arm(c));
        }
    }
    a
}

/// The largest hinge gap and ground penetration at configuration `q`: an error if either
/// exceeds [`MAX_CONSTRAINT_ERROR_M`] (the gap first). Evaluated from scratch (one `sin_cos`
/// per point): this runs only when the cheap bound of [`project`] does not settle it.
fn check_residual(model: &Model, state: &State, q: &[f64]) -> Result<(), StepError> {
    use crate::geometry::body_point;
    let violated = |what: String, error_m: f64| StepError::ConstraintViolated {
        time: state.time,
        what,
        error_m,
        limit_m: MAX_CONSTRAINT_ERROR_M,
    };
    let mut worst_gap: Option<(usize, f64)> = None;
    for (k, j) in model.joints.iter().enumerate() {
        let pp = body_point(q, j.parent, j.parent_anchor_at(j.angle(q))).0;
        let pc = body_point(q, j.child, j.child_anchor).0;
        let gap = (pc[0] - pp[0]).hypot(pc[1] - pp[1]);
        // `!(gap <= limit)`: a NaN gap fails too.
        if !(gap <= MAX_CONSTRAINT_ERROR_M) && worst_gap.is_none_or(|(_, w)| !(gap <= w)) {
            worst_gap = Some((k, gap));
        }
    }
    if let Some((k, gap)) = worst_gap {
        return Err(violated(format!("hinge \"{}\" gap", model.joints[k].name), gap));
    }
    if let Some(g) = model.rigid_ground() {
        let points =
            std::iter::once((g.body, g.point, true)).chain(g.contacts.iter().map(|&(b, c)| (b, c, false)));
        let mut worst: Option<(usize, [f64; 2], bool, f64)> = None;
        for (b, r, friction) in points {
            let depth = -body_point(q, b, r).0[1];
            if !(depth <= MAX_CONSTRAINT_ERROR_M) && worst.is_none_or(|w| !(depth <= w.3)) {
                worst = Some((b, r, friction, depth));
            }
        }
        if let Some((b, r, friction, depth)) = worst {
            let name = &model.bodies[b].name;
            let what = if friction {
                format!("ground penetration of the friction point of body \"{name}\"")
            } else {
                format!("ground penetration of body \"{name}\"'s corner {r:?}")
            };
            return Err(violated(what, depth));
        }
    }
    Ok(())
}

/// Position errors at `ws.q_new`, in the order of the step's rows (`constraints::build`):
/// targets of the equality rows into `ws.proj_b`, violated inequality rows with their targets
/// into `ws.proj_extra`. Returns the largest error (m, rad or strain).
#[inline(never)]
fn errors(model: &Model, state: &State, h: f64, ws: &mut Workspace) -> f64 {
    let q = &ws.q_new;
    rotations(q, &mut ws.rot_new);
    let rot = &ws.rot_new;
    let body_point = |b: usize, r: [f64; 2]| body_point_sc(q, rot[b], b, r);
    let mut worst: f64 = 0.0;
    // Equality rows: fixed bodies, hinges, the friction pin.
    let b = &mut ws.proj_b;
    let mut k = 0;
    for (bi, body) in model.bodies.iter().enumerate() {
        if let Some(p0) = body.fixed {
            for d in 0..3 {
                b[k] = p0[d] - q[3 * bi + d];
                worst = worst.max(b[k].abs());
                k += 1;
            }
        }
    }
    for j in &model.joints {
        let (pp, _) = body_point(j.parent, j.parent_anchor_at(j.angle(q)));
        let (pc, _) = body_point(j.child, j.child_anchor);
        for axis in 0..2 {
            b[k] = -(pc[axis] - pp[axis]);
            worst = worst.max(b[k].abs());
            k += 1;
        }
    }
    let ground = model.rigid_ground();
    if let (Some(g), Some(x0)) = (ground, state.contact.pin_x) {
        b[k] = x0 - body_point(g.body, g.pinned_point(state.contact.pin_point)).0[0];
        worst = worst.max(b[k].abs());
        k += 1;
    }
    if let Some(g) = ground {
        for &(i, x0) in state.contact.more_pins.iter().flatten() {
            let (cb, c) = g.contacts[i];
            b[k] = x0 - body_point(cb, c).0[0];
            worst = worst.max(b[k].abs());
            k += 1;
        }
    }
    debug_assert_eq!(k, ws.eq.len);
    // Inequality rows, violated: (row, target of the row at q_new).
    let extra = &mut ws.proj_extra;
    extra.clear();
    let mut i = 0u32;
    // Violations within the tolerance are left alone (they stay below it, like the others).
    let mut violated = |i: u32, target: f64| {
        if target > PROJECT_ABOVE {
            extra.push((i, target));
            worst = worst.max(target);
        }
    };
    for j in &model.joints {
        if let Some([lo, hi]) = j.limits {
            let ang = q[3 * j.child + 2] - q[3 * j.parent + 2];
            if ang < lo {
                violated(i, lo - ang); // row  omega_c - omega_p
            }
            if ang > hi {
                violated(i + 1, ang - hi); // row -omega_c + omega_p
            }
            i += 2;
        }
    }
    if let Some(g) = ground {
        let p = body_point(g.body, g.point).0;
        if p[1] < 0.0 {
            violated(i, -p[1]);
        }
        i += 1;
        for &(b, c) in &g.contacts {
            let p = body_point(b, c).0;
            if p[1] < 0.0 {
                violated(i, -p[1]);
            }
            i += 1;
        }
    }
    // Strands at q_new. A strain needs the segment's node positions; they are computed only
    // where a bound does not rule a violation out already: over the step a body node moves by
    // at most h (|v_c| + |omega| |r|) and a free node by h |v|, so l_new <= l + dl with dl the
    // two ends' moves, and strain_new <= (l + dl) / ds_new - 1. (Where the bound lets a
    // violation through, the exact strain decides, so the outcome is the exact evaluation's.)
    let v = &ws.v_new;
    let s_new = |node: &Node| match (node.kind, node.dof) {
        (NodeKind::Sliding, Some(c)) => q[c],
        _ => node.s0,
    };
    let position = |node: &Node| match (node.kind, node.dof) {
        (NodeKind::Free, Some(c)) => [q[c], q[c + 1]],
        _ => body_point(node.body, node.point_at(q, &model.joints)).0,
    };
    let moves = |node: &Node, r: f64| match (node.kind, node.dof) {
        (NodeKind::Free, Some(c)) => h * (v[c] * v[c] + v[c + 1] * v[c + 1]).sqrt(),
        _ => {
            let b = node.body;
            h * ((v[3 * b] * v[3 * b] + v[3 * b + 1] * v[3 * b + 1]).sqrt() + v[3 * b + 2].abs() * r)
        }
    };
    for m in &model.muscles {
        if m.varying_path {
            // Each segment from a node on the path to the next one on it, evaluated exactly.
            let on: &dyn Fn(usize) -> bool = &|k: usize| m.nodes[k].active(q, &model.joints);
            for k in 0..m.nodes.len() - 1 {
                if on(k) {
                    let e = (k + 1..m.nodes.len())
                        .find(|&i| on(i))
                        .unwrap_or(m.nodes.len() - 1);
                    let (na, nb) = (&m.nodes[k], &m.nodes[e]);
                    let ds = s_new(nb) - s_new(na);
                    let (xa, xb) = (position(na), position(nb));
                    let dz = nb.z - na.z;
                    let l = if dz == 0.0 {
                        (xb[0] - xa[0]).hypot(xb[1] - xa[1])
                    } else {
                        ((xb[0] - xa[0]).powi(2) + (xb[1] - xa[1]).powi(2) + dz * dz).sqrt()
                    };
                    let strain = l / ds - 1.0;
                    if strain > m.strain_max {
                        violated(i, strain - m.strain_max);
                    }
                }
                i += 1;
            }
            continue;
        }
        for k in 0..m.nodes.len() - 1 {
            let (na, nb) = (&m.nodes[k], &m.nodes[k + 1]);
            let ds = s_new(nb) - s_new(na);
            let l = ws.segments[m.first_segment + k].l;
            let dl = moves(na, ws.node_r[m.first_node + k]) + moves(nb, ws.node_r[m.first_node + k + 1]);
            if !((l + dl) / ds - 1.0 <= m.strain_max) {
                let (xa, xb) = (position(na), position(nb));
                let dx = [xb[0] - xa[0], xb[1] - xa[1], nb.z - na.z];
                let strain = (dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]).sqrt() / ds - 1.0;
                if strain > m.strain_max {
                    violated(i, strain - m.strain_max); // row -g
                }
            }
            i += 1;
        }
    }
    for m in &model.muscles {
        for k in 0..m.nodes.len() - 1 {
            let seg = &model.layout.segments[m.first_segment + k];
            if !seg.variable_ds {
                continue;
            }
            let ds = s_new(&m.nodes[k + 1]) - s_new(&m.nodes[k]);
            let floor = m.min_segment_fraction * seg.ds_rest;
            if ds < floor {
                violated(i, floor - ds); // row s_{k+1} - s_k
            }
            i += 1;
        }
    }
    debug_assert_eq!(i as usize, ws.ineq.len);
    worst
}
