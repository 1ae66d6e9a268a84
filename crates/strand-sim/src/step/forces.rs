//! Stage 3, forces: state, excitation => new activations and fibre lengths (compliant
//! tendons), mass matrix M (bodies plus the
//! strands' own, configuration-dependent inertia), generalised force f (gravity, Hill tensions),
//! and the linearly implicit QP terms H = M + h D + h^2 K and c = M v + h f + h D v.
//!
//! Strand inertia: segment kinetic energy (mu ds / 6)(|u_j|^2 + u_j.u_k + |u_k|^2) with material
//! velocities u = xdot - x' sdot, x' = dx/ds, i.e. a segment mass matrix
//! (mu ds / 6) U' [[2I, I], [I, 2I]] U. The velocity-dependent terms from dM/dq are dropped
//! (M is evaluated at the start of the step, as in Sueda et al. 2011's linearised step).
//!
//! Muscle force: Q = -sum_k T_k ds_k g_k' with g_k = d eps_k / dq. Implicit treatment:
//! D = sum ds dT/d(eps_dot) g g', K = sum ds max(dT/d eps, 0) g g' (the clamp keeps H positive
//! definite on the descending limb of the force-length curve). A compliant tendon's K acts
//! mostly on the velocity change instead (c also gets (1 - alpha) h^2 K v, see
//! `TENDON_NUMERICAL_DAMPING`): little numerical damping of its recoil.

use crate::model::Model;
use crate::state::State;
use crate::workspace::Workspace;

/// The share alpha of a compliant tendon's implicit stiffness that acts on the new velocity
/// (`h^2 K v_new`, numerical damping) rather than on the velocity change: the step solves
/// `(M + h^2 K)(v_new - v) = h f - alpha h^2 K v`. For a linear spring its update matrix has
/// determinant `1 - alpha x / (1 + x)`, `x = (omega h)^2`, and is stable for every h and alpha
/// in [0, 1]: slow modes (the body swinging on its tendons, x ~ 0.005 at 0.5 ms) lose energy at
/// alpha times the rate of the plain linearly implicit step (alpha = 1), which damped the
/// tendon's recoil enough to change H by 7.6 mm from h = 0.5 to 0.25 ms; fast modes (strand
/// material sliding over a node, which no physical damper reaches because the fibre's damping
/// acts on the muscle as a whole) shrink by `1 - alpha` per step. With alpha = 0 they never
/// decay (measured: the VAS sliding node kept ringing at 0.1-0.3 m/s for 1.5 s); 0.2 stops
/// them within about 0.1 s.
pub(crate) const TENDON_NUMERICAL_DAMPING: f64 = 0.2;

/// Compute activations, M, f, H and c for the step from `state` with `excitation`.
#[inline(never)]
pub(crate) fn run(model: &Model, state: &State, excitation: &[f64], ws: &mut Workspace) {
    let n = ws.n;
    let h = model.timestep;
    // Activations for this step (semi-implicit: the new activation drives the step).
    for (i, m) in model.muscles.iter().enumerate() {
        let u = excitation[i];
        let u = if u.is_finite() { u.clamp(0.0, 1.0) } else { 0.0 };
        ws.act_new[i] = if m.activation_dynamics {
            m.params.activation_step(u, state.activation[i], h)
        } else {
            u
        };
        // Compliant tendon: the fibre length steps under the tendon force of the strand's
        // start-of-step length and the new activation.
        ws.fibre_new[i] = if m.params.compliant_tendon() {
            let segs = &ws.segments[m.first_segment..m.first_segment + m.nodes.len() - 1];
            let mtu_length: f64 = segs.iter().map(|s| s.l).sum();
            m.params.fibre_step(
                mtu_length,
                state.fibre_length.get(i).copied().unwrap_or(0.0),
                ws.act_new[i],
                h,
            )
        } else {
            0.0
        };
    }
    // Bodies: diagonal mass and gravity; the strand coordinates' mass floor (constant parts,
    // precomputed by `Workspace::new`).
    let g = model.gravity;
    ws.mass.fill(0.0);
    for (i, &d) in ws.base_mass_diag.iter().enumerate() {
        ws.mass[i * n + i] = d;
    }
    ws.force.copy_from_slice(&ws.base_force);
    // Strands: inertia, gravity on the strand material, tensions.
    ws.hess.fill(0.0);
    ws.dv.fill(0.0);
    let implicit = model.solver.implicit_strands;
    for (mi, m) in model.muscles.iter().enumerate() {
        let a = ws.act_new[mi];
        let mu = m.mass_per_length;
        let segs = m.first_segment..m.first_segment + m.nodes.len() - 1;
        for (k, s) in ws.segments[segs].iter_mut().enumerate() {
            let (na, nb) = (m.first_node + k, m.first_node + k + 1);
            if mu > 0.0 {
                // Material-velocity rows of both end nodes, u = U v (2-vector per column).
                let xp = [s.dx[0] / s.ds, s.dx[1] / s.ds];
                let sides = [side(&ws.node_jac[na], xp), side(&ws.node_jac[nb], xp)];
                let w = mu * s.ds / 6.0;
                for (sa, ea) in sides.iter().enumerate() {
                    for (sb, eb) in sides.iter().enumerate() {
                        let wab = if sa == sb { 2.0 * w } else { w };
                        add_block(&mut ws.mass, n, wab, ea, eb);
                    }
                }
                // Gravity on the segment's material: (mu ds / 2) (U_j + U_k)' g.
                let wg = 0.5 * mu * s.ds;
                for e in &sides {
                    let f = &mut ws.force;
                    // The columns' 2-vectors: e_x, e_y, then perp(R r) on a body, then -x'.
                    f[e.base] += wg * (1.0 * g[0] + 0.0 * g[1]);
                    f[e.base + 1] += wg * (0.0 * g[0] + 1.0 * g[1]);
                    if e.body {
                        f[e.base + 2] += wg * (e.pd[0] * g[0] + e.pd[1] * g[1]);
                    }
                    if let Some((c, sv)) = e.s {
                        f[c] += wg * (sv[0] * g[0] + sv[1] * g[1]);
                    }
                }
            }
            let t = m
                .params
                .segment_tension(s.strain, s.strain_rate, a, ws.fibre_new[mi]);
            s.tension = t.force;
            s.d_strain = t.d_strain;
            s.d_strain_rate = t.d_strain_rate;
            // Q = -T ds g'
            s.g.axpy_into(-t.force * s.ds, &mut ws.force);
            if implicit {
                let d = s.ds * t.d_strain_rate.max(0.0);
                let kk = s.ds * t.d_strain.max(0.0);
                let w = h * d + h * h * kk;
                if w > 0.0 {
                    s.g.add_outer_lower(w, &mut ws.hess, n);
                    // c gets h D v = h d g (g.v)
                    s.g.axpy_into(h * d * s.strain_rate, &mut ws.dv);
                    if m.params.compliant_tendon() {
                        // A tendon's stiffness acts mostly on the velocity change:
                        // (M + h^2 K)(v_new - v) = h f - alpha h^2 K v. See
                        // TENDON_NUMERICAL_DAMPING.
                        let keep = 1.0 - TENDON_NUMERICAL_DAMPING;
                        s.g.axpy_into(keep * h * h * kk * s.strain_rate, &mut ws.dv);
                    }
                }
            }
        }
    }
    // H = M + (hD + h^2 K already in hess's lower triangle, all that is read of H);
    // c = M v + h f + h D v (already partly in rhs).
    for (hij, mij) in ws.hess.iter_mut().zip(&ws.mass) {
        *hij += mij;
    }
    for (i, row) in ws.mass.chunks_exact(n).enumerate() {
        let s = crate::dense::dot(row, &state.v[..n]);
        ws.rhs[i] = s + h * ws.force[i] + ws.dv[i];
    }
}

/// One end node of a segment as seen by the strand's inertia: its columns and their 2-vectors
/// in `u = xdot - x' sdot`: `e_x` at `base`, `e_y` at `base + 1`, and on a body `perp(R r)` at
/// `base + 2`; a sliding node adds `-x'` at its material column.
#[derive(Clone, Copy)]
struct Side {
    base: usize,
    body: bool,
    pd: [f64; 2],
    s: Option<(usize, [f64; 2])>,
}

#[inline(always)]
fn side(j: &crate::workspace::NodeJac, xp: [f64; 2]) -> Side {
    Side {
        base: j.idx[0],
        body: j.len == 3,
        pd: j.val[2],
        s: j.s_col.map(|c| (c, [-xp[0], -xp[1]])),
    }
}

/// `M[a cols][b cols] += w * (v_p . v_q)` for every column p of side `a` and q of side `b`,
/// written out: `e_x . e_x = e_y . e_y = 1` and `e_x . e_y = 0` need no products (the sums the
/// general loop forms, `1 * x + 0 * y`, are exactly these values).
#[inline(always)]
fn add_block(mass: &mut [f64], n: usize, w: f64, a: &Side, b: &Side) {
    let dot = |p: [f64; 2], q: [f64; 2]| p[0] * q[0] + p[1] * q[1];
    let (ra, rb) = (a.base, b.base);
    {
        let row = &mut mass[ra * n..ra * n + n];
        row[rb] += w;
        if b.body {
            row[rb + 2] += w * b.pd[0];
        }
        if let Some((cb, sv)) = b.s {
            row[cb] += w * sv[0];
        }
    }
    {
        let row = &mut mass[(ra + 1) * n..(ra + 1) * n + n];
        row[rb + 1] += w;
        if b.body {
            row[rb + 2] += w * b.pd[1];
        }
        if let Some((cb, sv)) = b.s {
            row[cb] += w * sv[1];
        }
    }
    if a.body {
        let row = &mut mass[(ra + 2) * n..(ra + 2) * n + n];
        row[rb] += w * a.pd[0];
        row[rb + 1] += w * a.pd[1];
        if b.body {
            row[rb + 2] += w * dot(a.pd, b.pd);
        }
        if let Some((cb, sv)) = b.s {
            row[cb] += w * dot(a.pd, sv);
        }
    }
    if let Some((ca, sva)) = a.s {
        let row = &mut mass[ca * n..ca * n + n];
        row[rb] += w * sva[0];
        row[rb + 1] += w * sva[1];
        if b.body {
            row[rb + 2] += w * dot(sva, b.pd);
        }
        if let Some((cb, svb)) = b.s {
            row[cb] += w * dot(sva, svb);
        }
    }
}
