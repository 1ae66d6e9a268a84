//! Stage 3, forces: state, excitation => new activations and fibre lengths (compliant
//! tendons), mass matrix M (bodies plus the
//! strands' own, configuration-dependent inertia), generalised force f (gravity, Hill tensions),
//! and the linearly implicit QP terms H = M + h D + h^2 K and c = p + h f + h D v.
//!
//! Strand inertia: segment kinetic energy (mu ds / 6)(|u_j|^2 + u_j.u_k + |u_k|^2) with material
//! velocities u = xdot - x' sdot, x' = dx/ds, i.e. a segment mass matrix
//! (mu ds / 6) U' [[2I, I], [I, 2I]] U. M depends on q (and on the material coordinates), so the
//! step is the momentum form of the discrete Euler-Lagrange equations:
//! `M(q_n) v_{n+1} = p_n + h (f + 1/2 d/dq (v_n' M v_n)) + G' lambda`, with p_n = M(q_{n-1}) v_n
//! the momentum the last step produced (`State::momentum`) and the velocity force
//! `1/2 d/dq (v' M v)` of [`inertial_force`] (docs/PHYSICS.md, "Integrator").
//!
//! Muscle force: Q = -sum_k T_k ds_k g_k' with g_k = d eps_k / dq, plus -W(eps_k) d(ds_k)/dq on
//! sliding nodes' coordinates, which makes the elastic part the gradient of the strands' energy
//! sum_k ds_k W(eps_k). Implicit treatment:
//! D = sum ds dT/d(eps_dot) g g', K = sum ds max(dT/d eps, 0) g g' (the clamp keeps H positive
//! definite on the descending limb of the force-length curve). A compliant tendon's K acts
//! mostly on the velocity change instead (c also gets (1 - alpha) h^2 K v, alpha the solver
//! setting `tendon_stiffness_damping`): little numerical damping of its recoil.

use crate::model::Model;
use crate::qp::KktMethod;
use crate::spec::NodeKind;
use crate::state::State;
use crate::workspace::Workspace;

/// Which assembly of a step: the first, or again after a re-linearisation
/// ([`needs_relinearization`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Pass {
    /// Everything from the state: activations, fibre lengths, M, f, H, c.
    First,
    /// Only what the strain rates of re-linearisation move is computed again: the rigid-tendon
    /// tensions and H, f and c that sum them. The activations, fibre lengths, M, the compliant
    /// tendons' tensions and the sliding segments' energies are the first pass's (the same
    /// inputs give them), and every sum runs in the first pass's order: the same bits as an
    /// assembly from scratch, for less work.
    Relinearized,
}

/// Compute activations, M, f, H and c for a step of length `h` from `state` with `excitation`.
#[inline(never)]
pub(crate) fn assemble(model: &Model, state: &State, excitation: &[f64], h: f64, ws: &mut Workspace) {
    assemble_pass(model, state, excitation, h, ws, Pass::First);
}

/// [`assemble`] again after the velocity solve moved some rigid-tendon segment's `rate_lin`
/// (the step's activations, fibre lengths and M are already in `ws`).
#[inline(never)]
pub(crate) fn reassemble(model: &Model, state: &State, excitation: &[f64], h: f64, ws: &mut Workspace) {
    assemble_pass(model, state, excitation, h, ws, Pass::Relinearized);
}

fn assemble_pass(model: &Model, state: &State, excitation: &[f64], h: f64, ws: &mut Workspace, pass: Pass) {
    let n = ws.n;
    let first = pass == Pass::First;
    // Activations for this step (semi-implicit: the new activation drives the step).
    for (i, m) in model.muscles.iter().enumerate().filter(|_| first) {
        let u = excitation[i];
        let u = if u.is_finite() { u.clamp(0.0, 1.0) } else { 0.0 };
        ws.act_new[i] = if m.activation_dynamics {
            m.params.activation_step(u, state.activation[i], h)
        } else {
            m.params.floor_activation(u)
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
    // computed once by the model: `Layout`).
    let g = model.gravity;
    // With the sparse KKT method (large models) M and H are cleared, summed and multiplied on
    // their pattern alone (`Layout::mass_row_cols`): linear in the model, not quadratic.
    let sparse = ws.kkt == KktMethod::SparseLdl;
    if sparse {
        for i in 0..n {
            for &c in model.layout.mass_row_cols(i) {
                if first {
                    ws.mass[i * n + c] = 0.0;
                }
                ws.hess[i * n + c] = 0.0;
            }
        }
    } else {
        if first {
            ws.mass.fill(0.0);
        }
        ws.hess.fill(0.0);
    }
    if first {
        for (i, &d) in model.layout.base_mass_diag.iter().enumerate() {
            ws.mass[i * n + i] = d;
        }
    }
    ws.force.copy_from_slice(&model.layout.base_force);
    // Strands: inertia, gravity on the strand material, tensions.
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
                for (sa, ea) in sides.iter().enumerate().filter(|_| first) {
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
                inertial_force(mu, s.ds, xp, &sides, &state.v, &mut ws.force);
            }
            if s.off {
                // Off the path (a conditional node off it): no length, no force.
                s.tension = 0.0;
                s.d_strain = 0.0;
                s.d_strain_rate = 0.0;
                continue;
            }
            // A re-linearisation moves a rigid tendon's `rate_lin` or a compliant tendon's
            // `strain_lin` (a compliant tendon's tension depends on the strain and the fibre
            // alone); an unmoved segment's tension stands.
            let compliant = m.params.compliant_tendon();
            let t = if first || s.rate_moved {
                let strain = if compliant { s.strain_lin } else { s.strain };
                m.params.segment_tension(strain, s.rate_lin, a, ws.fibre_new[mi])
            } else {
                crate::muscle_law::Tension {
                    force: s.tension,
                    d_strain: s.d_strain,
                    d_strain_rate: s.d_strain_rate,
                }
            };
            s.tension = t.force;
            s.d_strain = t.d_strain;
            s.d_strain_rate = t.d_strain_rate;
            // Q = -T ds g' (for the elastic part: -ds W'(eps) g'), and on a sliding node's
            // coordinate the rest of the elastic energy's gradient, -W(eps) d(ds)/dq.
            // A compliant tendon linearised at another strain than the step's start
            // (`strain_moved`): its linearisation's tension at the start-of-step strain.
            let force = if s.strain_moved {
                t.force - t.d_strain.max(0.0) * (s.strain_lin - s.strain)
            } else {
                t.force
            };
            s.g.axpy_into(-force * s.ds, &mut ws.force);
            if model.layout.segments[m.first_segment + k].variable_ds || m.varying_path {
                // On a varying path the segment ends at the next node on the path.
                let nb = if m.varying_path { s.end } else { nb };
                let (ja, jb) = (&ws.node_jac[na], &ws.node_jac[nb]);
                if first {
                    s.energy_density = m.params.elastic_energy_density(s.strain, ws.fibre_new[mi]);
                }
                sliding_elastic_force(s.energy_density, ja, jb, &mut ws.force);
            }
            if implicit {
                let d = s.ds * t.d_strain_rate.max(0.0);
                let kk = s.ds * t.d_strain.max(0.0);
                let w = h * d + h * h * kk;
                if w > 0.0 {
                    s.g.add_outer_lower(w, &mut ws.hess, n);
                    // c gets h D v = h d g (g.v)
                    let damping = h * d * s.rate_lin;
                    if compliant {
                        // A tendon's stiffness acts mostly on the velocity change:
                        // (M + h^2 K)(v_new - v) = h f - alpha h^2 K v, alpha the solver's
                        // `tendon_stiffness_damping`; on all of it (alpha = 1, backward
                        // Euler) where the step re-linearised the tendon.
                        let keep = if s.strain_moved {
                            0.0
                        } else {
                            1.0 - model.solver.tendon_stiffness_damping
                        };
                        let stiffness = keep * h * h * kk * s.strain_rate;
                        // A compliant tendon's tension does not depend on the strain rate
                        // (d = 0): its damping term adds +-0 to entries that hold no -0 (sums
                        // from +0), which changes none, so it is skipped (a non-finite g would
                        // poison H through w > 0 either way).
                        if damping == 0.0 {
                            s.g.axpy_into(stiffness, &mut ws.dv);
                        } else {
                            s.g.axpy2_into(damping, stiffness, &mut ws.dv);
                        }
                    } else {
                        s.g.axpy_into(damping, &mut ws.dv);
                    }
                }
            }
        }
    }
    // A compliant ground's spheres.
    super::compliant_ground::add(model, state, h, ws);
    // H = M + (hD + h^2 K already in hess's lower triangle, all that is read of H);
    // c = M v + h f + h D v (already partly in rhs).
    if sparse {
        for i in 0..n {
            for &c in model.layout.mass_row_cols(i) {
                ws.hess[i * n + c] += ws.mass[i * n + c];
            }
        }
    } else {
        for (hij, mij) in ws.hess.iter_mut().zip(&ws.mass) {
            *hij += mij;
        }
    }
    // The momentum the last step carried, M(q_{n-1}) v_n, where the state has it for its
    // velocities; otherwise (a fresh or hand-edited state) M(q_n) v_n.
    let carried = state.momentum.applies_to(&state.v[..n]);
    if sparse {
        for i in 0..n {
            let p = if carried {
                state.momentum.p[i]
            } else {
                pattern_row_dot(model, &ws.mass, i, &state.v[..n])
            };
            ws.rhs[i] = p + h * ws.force[i] + ws.dv[i];
        }
    } else {
        for (i, row) in ws.mass.chunks_exact(n).enumerate() {
            let p = if carried {
                state.momentum.p[i]
            } else {
                crate::dense::dot(row, &state.v[..n])
            };
            ws.rhs[i] = p + h * ws.force[i] + ws.dv[i];
        }
    }
}

/// Row i of M (n x n, row-major) times `v`, summed over M's pattern
/// (`Layout::mass_row_cols`): the dense dot's terms but the structural zeros, in the same order.
/// The sparse KKT method's product; the range-space path keeps the dense `dense::dot` loops
/// (as before this existed, to the instruction).
#[inline]
pub(crate) fn pattern_row_dot(model: &Model, mass: &[f64], i: usize, v: &[f64]) -> f64 {
    let n = v.len();
    let row = &mass[i * n..i * n + n];
    let mut s = 0.0;
    for &c in model.layout.mass_row_cols(i) {
        s += row[c] * v[c];
    }
    s
}

/// The part of a segment's elastic force that acts on its material coordinates alone:
/// `-W(eps) d(ds)/dq` (`+W` on the start node's coordinate, `-W` on the end node's), the
/// gradient of `ds W(eps)` through ds at fixed strain. With `-ds W'(eps) g` (part of
/// `-T ds g`) it makes the elastic force the exact gradient of the strand's energy.
/// `e` is the segment's elastic energy density W(eps)
/// (`MuscleParams::elastic_energy_density` of its strain and fibre length).
pub(crate) fn sliding_elastic_force(
    e: f64,
    ja: &crate::workspace::NodeJac,
    jb: &crate::workspace::NodeJac,
    force: &mut [f64],
) {
    if let Some(c) = jb.s_col {
        force[c] -= e;
    }
    if let Some(c) = ja.s_col {
        force[c] += e;
    }
}

/// The strand inertia's velocity force `1/2 d/dq (v' M v)` of one segment at velocity `v`
/// (the kinetic energy's configuration gradient at fixed v), added to `force`.
///
/// The segment's kinetic energy is `w Phi`, `w = mu ds / 6`,
/// `Phi = |u_j|^2 + u_j . u_k + |u_k|^2`, `u_a = J_a v - x' sdot_a`. At fixed v it depends on
/// q through ds (the material coordinates), through the rotated offsets in J_a (a body node's
/// `perp(R r) omega` turns with the body: `d/d theta = -R r omega`) and through
/// `x' = (x_k - x_j) / ds`. With `gamma_j = 2 u_j + u_k`, `gamma_k = 2 u_k + u_j` and
/// `sigma = sdot_j gamma_j + sdot_k gamma_k`:
///
/// ```text
/// dT/dq = (mu / 6) Phi d(ds)/dq - w sum_a omega_a (gamma_a . R r_a) e_theta_a
///         - (w / ds) (J_k - J_j)' sigma + (w / ds) (sigma . x') d(ds)/dq
/// ```
///
/// Its component along a rigid translation vanishes (J_k - J_j and d(ds)/dq have none), so the
/// strands exert no net force on the system: linear momentum is conserved.
#[inline(always)]
fn inertial_force(mu: f64, ds: f64, xp: [f64; 2], sides: &[Side; 2], v: &[f64], force: &mut [f64]) {
    // A node's material velocity u and its material rate sdot (0 unless it slides).
    let vel = |e: &Side| -> ([f64; 2], f64) {
        let mut u = [v[e.base], v[e.base + 1]];
        if e.body {
            let omega = v[e.base + 2];
            u[0] += e.pd[0] * omega;
            u[1] += e.pd[1] * omega;
        }
        let mut sdot = 0.0;
        if let Some((c, sv)) = e.s {
            sdot = v[c];
            u[0] += sv[0] * sdot;
            u[1] += sv[1] * sdot;
        }
        (u, sdot)
    };
    let (uj, sj) = vel(&sides[0]);
    let (uk, sk) = vel(&sides[1]);
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let w = mu * ds / 6.0;
    let phi = dot(uj, uj) + dot(uj, uk) + dot(uk, uk);
    let gam = [
        [2.0 * uj[0] + uk[0], 2.0 * uj[1] + uk[1]],
        [2.0 * uk[0] + uj[0], 2.0 * uk[1] + uj[1]],
    ];
    let sigma = [sj * gam[0][0] + sk * gam[1][0], sj * gam[0][1] + sk * gam[1][1]];
    // Rotating offsets: -w omega_a (gamma_a . R r_a); R r = (pd_y, -pd_x) for pd = perp(R r).
    for (e, ga) in sides.iter().zip(&gam) {
        if e.body {
            let omega = v[e.base + 2];
            let rr = [e.pd[1], -e.pd[0]];
            force[e.base + 2] -= w * omega * dot(*ga, rr);
        }
    }
    // -(w / ds) (J_k - J_j)' sigma.
    let ws = w / ds;
    if sigma != [0.0, 0.0] {
        for (e, sign) in sides.iter().zip([1.0, -1.0]) {
            // J_j enters with +, J_k with -.
            force[e.base] += sign * ws * sigma[0];
            force[e.base + 1] += sign * ws * sigma[1];
            if e.body {
                force[e.base + 2] += sign * ws * dot(e.pd, sigma);
            }
        }
    }
    // d(ds)/dq: +1 on the end's material coordinate, -1 on the start's.
    let dds = (mu / 6.0) * phi + ws * dot(sigma, xp);
    if let Some((c, _)) = sides[1].s {
        force[c] += dds;
    }
    if let Some((c, _)) = sides[0].s {
        force[c] -= dds;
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

/// Largest error, in units of the muscle's `max_force`, that the velocity solve's linearised
/// force-velocity tension may make at the new velocity before the step re-linearises.
pub(crate) const RELINEARIZE_ABOVE: f64 = 1e-3;

/// The fraction of the way to the new strain rate that re-linearisations after the first move.
const RELAX: f64 = 0.5;

/// After a velocity solve into `ws.v_new`: does some segment's linearised tension miss its
/// tension at the solve's new velocity by more than [`RELINEARIZE_ABOVE`] x `max_force`? If
/// so, each such segment's linearisation point is moved towards the new velocity and `true`
/// is returned: the caller rebuilds the forces and solves again. On `iteration` 0 all the way
/// (a Newton step), later [`RELAX`] of the way: Newton alone cycles on the S-shaped f_V
/// (steepest at rest) where the damping dominates a light body's inertia.
///
/// - A rigid tendon's tension `T(rate_lin) + dT/d(eps_dot) (eps_dot_new - rate_lin)` against
///   the Hill tension at the new strain rate; `rate_lin` moves. The force-velocity curve
///   saturates (f_V is flat beyond maximal shortening and fast lengthening) and bends hard near
///   them, so one linearisation at the start-of-step rate can overshoot by far where strain
///   rates change quickly: the short segment of a strand at a sliding node, whose material rate
///   gives large strain rates, then rings between the curve's branches step by step and its
///   tension stops equalising over the node.
/// - A compliant tendon's `T(strain_lin) + dT/d eps (eps_new - strain_lin)` against the tendon
///   curve at the strain the step ends at, `eps_new = eps + h eps_dot_new`, where the curve's
///   secant over the step is off that slope by more than a factor of 2 (the tendon goes taut
///   or slack within the step; once moved, until they agree); `strain_lin` moves, and the
///   segment's stiffness then acts on the whole new velocity (a backward Euler step, see
///   `assemble`). The tendon is stiff once taut and exerts nothing when slack, so a short
///   segment whose material slides fast over its node (the knee's extensors at the extension
///   stop) otherwise goes from slack, where the linearisation has no stiffness, to many times
///   `max_force` within a step, and back, every few steps. The factor of 2 keeps the backward
///   Euler step's damping to those transitions (with the tolerance alone it also fired in the
///   curve's toe wherever a tendon stretched fast, and damped a swinging arm by degrees). A
///   massless strand with sliding nodes is left out: its nodes are placed after the solve
///   (`integrate::equalize_massless_strands`).
pub(crate) fn needs_relinearization(model: &Model, ws: &mut Workspace, h: f64, iteration: u32) -> bool {
    let relax = if iteration == 0 { 1.0 } else { RELAX };
    let mut again = false;
    for (mi, m) in model.muscles.iter().enumerate() {
        let a = ws.act_new[mi];
        let fibre = ws.fibre_new[mi];
        let compliant = m.params.compliant_tendon();
        // A massless strand's sliding nodes are placed after the solve, one tension along the
        // path (`integrate::equalize_massless_strands`): the solve's strains are not its own.
        let equalized = m.mass_per_length == 0.0 && m.nodes.iter().any(|n| n.kind == NodeKind::Sliding);
        let limit = RELINEARIZE_ABOVE * m.params.max_force;
        // The tendon strain is affine in the strand's strain at the step's fibre length:
        // e = e_rest + eps L_rest / L_slack. Where the linearisation point and the new strain
        // are both slack, or both on the curve's straight part, the linearisation is exact.
        // Nor can it miss by more than the limit where `1/2 F_max bound de^2` is below it.
        let (e_rest, e_per_strain, e_straight, e_close) = if compliant && !equalized {
            let p = &m.params;
            let close = (2.0 * limit / (p.max_force * p.tendon_curvature_bound())).sqrt();
            (
                p.tendon_strain_at(p.rest_length, fibre),
                p.rest_length / p.slack_length,
                p.tendon_linear_from(),
                close,
            )
        } else {
            (0.0, 0.0, 0.0, 0.0)
        };
        let segs = m.first_segment..m.first_segment + m.nodes.len() - 1;
        for s in &mut ws.segments[segs] {
            if s.off {
                continue;
            }
            let rate = s.g.dot(&ws.v_new);
            if compliant {
                if equalized {
                    continue;
                }
                let strain = s.strain + h * rate;
                let (ea, eb) = (
                    e_rest + e_per_strain * s.strain_lin,
                    e_rest + e_per_strain * strain,
                );
                if (eb - ea).abs() <= e_close
                    || (ea <= 0.0 && eb <= 0.0)
                    || (ea >= e_straight && eb >= e_straight)
                {
                    s.rate_moved = false;
                    continue;
                }
                let stiffness = s.d_strain.max(0.0);
                let linear = s.tension + stiffness * (strain - s.strain_lin);
                let exact = m.params.tendon_tension(strain, fibre).force;
                // Moved first only where the curve's secant over the step is off its slope by
                // more than a factor of 2 (a tendon going taut or slack within the step), then
                // until the linearisation holds.
                let secant = (exact - s.tension) / (strain - s.strain_lin);
                let bent = s.strain_moved || !(secant <= 2.0 * stiffness && 2.0 * secant >= stiffness);
                s.rate_moved = bent && (exact - linear).abs() > limit;
                if s.rate_moved {
                    s.strain_lin += relax * (strain - s.strain_lin);
                    s.strain_moved = true;
                    again = true;
                }
                continue;
            }
            let linear = s.tension + s.d_strain_rate.max(0.0) * (rate - s.rate_lin);
            let exact = m.params.tension(s.strain, rate, a).force;
            s.rate_moved = (exact - linear).abs() > limit;
            if s.rate_moved {
                s.rate_lin += relax * (rate - s.rate_lin);
                again = true;
            }
        }
    }
    again
}
