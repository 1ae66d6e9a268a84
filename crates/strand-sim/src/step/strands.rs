//! Stage 2, strands: node positions and s => per-segment material length ds, length l,
//! strain eps = l/ds - 1, strain-rate row g (eps_dot = g . v) and the strain rate itself.
//!
//! eps_dot = (t . d(dx)/dt) / ds - l d(ds)/dt / ds^2 with t = dx / l (docs/PHYSICS.md).

use crate::model::Model;
use crate::workspace::Workspace;

/// Fill segment geometry and strain rows; `v` gives the strain rates.
#[inline(never)]
pub(crate) fn measure(model: &Model, v: &[f64], ws: &mut Workspace) {
    geometry(model, ws);
    for seg in ws.segments.iter_mut() {
        seg.strain_rate = seg.g.dot(v);
        seg.rate_lin = seg.strain_rate;
        seg.strain_lin = seg.strain;
        seg.strain_moved = false;
    }
}

/// Fill segment geometry (ds, dx, l, strain) and strain-rate rows g from the node data of the
/// last `kinematics::update`; the strain rates are left as they were.
pub(crate) fn geometry(model: &Model, ws: &mut Workspace) {
    for m in &model.muscles {
        if m.varying_path {
            varying_geometry(m, ws);
            continue;
        }
        let nodes = m.first_node..m.first_node + m.nodes.len();
        let xs = &ws.node_x[nodes.clone()];
        let ss = &ws.node_s[nodes.clone()];
        let jacs = &ws.node_jac[nodes];
        let segs = &mut ws.segments[m.first_segment..m.first_segment + m.nodes.len() - 1];
        for (k, seg) in segs.iter_mut().enumerate() {
            let ds = ss[k + 1] - ss[k];
            let dz = m.nodes[k + 1].z - m.nodes[k].z;
            let t = chord(seg, xs[k], xs[k + 1], dz, ds);
            let l = seg.l;
            // g = (t' (J_b - J_a)) / ds on the bodies' columns, then the material columns;
            // kept sorted by column, every column once.
            let inv_ds = 1.0 / ds;
            let (ja, jb) = (&jacs[k], &jacs[k + 1]);
            let tj = |v: [f64; 2]| t[0] * v[0] + t[1] * v[1];
            let g = &mut seg.g;
            g.clear();
            if ja.len == 3 && jb.len == 3 && ja.idx[0] == jb.idx[0] {
                // Both ends on one body: the translation columns cancel exactly.
                g.push(jb.idx[2], (tj(jb.val[2]) - tj(ja.val[2])) * inv_ds);
            } else {
                // Two column groups (a body's 3 or a free node's 2), in column order.
                let (lo, lo_sign, hi, hi_sign) = if ja.idx[0] < jb.idx[0] {
                    (ja, -1.0, jb, 1.0)
                } else {
                    (jb, 1.0, ja, -1.0)
                };
                for (&c, &val) in lo.idx[..lo.len].iter().zip(&lo.val) {
                    g.push(c, lo_sign * tj(val) * inv_ds);
                }
                for (&c, &val) in hi.idx[..hi.len].iter().zip(&hi.val) {
                    g.push(c, hi_sign * tj(val) * inv_ds);
                }
            }
            // Material columns (after every body column, before every free node's).
            let w = l * inv_ds * inv_ds;
            match (ja.s_col, jb.s_col) {
                (Some(ca), Some(cb)) if ca < cb => {
                    g.push(ca, w);
                    g.push(cb, -w);
                }
                (Some(ca), Some(cb)) => {
                    g.push(cb, -w);
                    g.push(ca, w);
                }
                (Some(ca), None) => g.push(ca, w),
                (None, Some(cb)) => g.push(cb, -w),
                (None, None) => {}
            }
            // Sorted already unless a free node (two columns, after every body's and every
            // material column) is involved.
            if ja.len == 2 || jb.len == 2 {
                g.sort_by_col();
            }
            debug_assert!(g.entries().0.windows(2).all(|p| p[0] < p[1]));
        }
    }
}

/// [`geometry`] of a strand with moving or conditional nodes: each segment runs from its
/// start node to the next node on the path (past conditional nodes off it, whose own segments
/// are `off`), and a moving node's Jacobian has the column of its joint's other body
/// (`NodeJac::extra`), which may coincide with a column of the other end: g is assembled in
/// any order and then sorted, repeated columns added.
/// A segment as the chord from `xa` to `xb`, whose ends are `dz` apart out of the plane (the
/// nodes' constant z), over material length `ds`: its `dx`, length (`dz` counted: 0 leaves
/// the in-plane length bit for bit), `ds` and strain; returns the in-plane components of the
/// unit tangent, `dx / l`, the length's gradient in the plane (`[1, 0]` for a vanishing
/// chord).
#[inline(always)]
fn chord(seg: &mut crate::workspace::Segment, xa: [f64; 2], xb: [f64; 2], dz: f64, ds: f64) -> [f64; 2] {
    let dx = [xb[0] - xa[0], xb[1] - xa[1]];
    let l = (dx[0] * dx[0] + dx[1] * dx[1] + dz * dz).sqrt();
    seg.dx = dx;
    seg.l = l;
    seg.ds = ds;
    seg.strain = l / ds - 1.0;
    if l > 1e-12 {
        [dx[0] / l, dx[1] / l]
    } else {
        [1.0, 0.0]
    }
}

fn varying_geometry(m: &crate::model::Muscle, ws: &mut Workspace) {
    let first = m.first_node;
    let n = m.nodes.len();
    let on = &ws.node_on[first..first + n];
    let xs = &ws.node_x[first..first + n];
    let ss = &ws.node_s[first..first + n];
    let jacs = &ws.node_jac[first..first + n];
    let segs = &mut ws.segments[m.first_segment..m.first_segment + n - 1];
    for (k, seg) in segs.iter_mut().enumerate() {
        let e = (k + 1..n).find(|&i| on[i]).unwrap_or(n - 1);
        seg.end = first + e;
        seg.g.clear();
        if !on[k] {
            seg.off = true;
            seg.dx = [0.0, 0.0];
            seg.l = 0.0;
            seg.ds = ss[k + 1] - ss[k];
            seg.strain = -1.0;
            continue;
        }
        seg.off = false;
        let ds = ss[e] - ss[k];
        let dz = m.nodes[e].z - m.nodes[k].z;
        let t = chord(seg, xs[k], xs[e], dz, ds);
        let l = seg.l;
        let inv_ds = 1.0 / ds;
        let tj = |v: [f64; 2]| t[0] * v[0] + t[1] * v[1];
        let g = &mut seg.g;
        for (jac, sign) in [(&jacs[k], -1.0), (&jacs[e], 1.0)] {
            for (&c, &val) in jac.idx[..jac.len].iter().zip(&jac.val) {
                g.push(c, sign * tj(val) * inv_ds);
            }
            if let Some((c, val)) = jac.extra {
                g.push(c, sign * tj(val) * inv_ds);
            }
        }
        let w = l * inv_ds * inv_ds;
        if let Some(c) = jacs[k].s_col {
            g.push(c, w);
        }
        if let Some(c) = jacs[e].s_col {
            g.push(c, -w);
        }
        g.sort_merge();
    }
}
