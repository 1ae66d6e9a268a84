//! The strand mass matrix against an independent quadrature of the strands' kinetic energy.
//!
//! A strand's material point with coordinate sigma in the segment between nodes a and b sits at
//! x(sigma) = x_a + (sigma - s_a) / (s_b - s_a) (x_b - x_a), the linear interpolation in material
//! coordinate; its material velocity (sigma fixed) is the interpolation of the end nodes'
//! u_k = xdot_k - x' sdot_k, x' = (x_b - x_a) / (s_b - s_a). The kinetic energy is
//! T = sum over segments of int (mu / 2) |u(sigma)|^2 d sigma, here by 3-point Gauss-Legendre
//! quadrature (exact for the quadratic integrand), against 1/2 v' M v of the engine
//! (`observe::energy`'s kinetic part, minus the bodies' own 1/2 m |v|^2 + 1/2 I omega^2 and the
//! solver's mass floor on the strand coordinates). The node velocities come from the rigid-body
//! kinematics in the first check and from finite differences of the material point's position
//! (nothing of u's formula) in the second.

use crate::common::rng;

use rng::Rng;
use strand_sim::spec::NodeKind;
use strand_sim::{observe, Model, State, Workspace};

/// Two free bodies and two muscles with every node kind: attached, sliding (on either body),
/// free; masses large enough that the strands' share of the kinetic energy is substantial.
fn model() -> Model {
    let json = r#"{ "name": "strands", "gravity": [0, 0], "bodies": [
        { "name": "a", "mass": 2.0, "inertia": 0.05, "size": [0.5, 0.06], "position": [0, 0], "angle": 0.3 },
        { "name": "b", "mass": 1.0, "inertia": 0.02, "size": [0.4, 0.05], "position": [0.6, 0.3], "angle": 1.2 } ],
      "muscles": [
        { "name": "long", "max_force": 300, "optimal_length": 0.3, "slack_length": 0.15, "mass": 0.8,
          "nodes": [ { "body": "a", "point": [-0.2, 0.03] },
                     { "body": "a", "point": [0.25, 0.05], "kind": "sliding" },
                     { "body": "b", "point": [-0.15, 0.1], "kind": "free" },
                     { "body": "b", "point": [0.0, -0.025], "kind": "sliding" },
                     { "body": "b", "point": [0.15, 0.025] } ] },
        { "name": "short", "max_force": 200, "optimal_length": 0.2, "slack_length": 0.1, "mass": 0.3,
          "nodes": [ { "body": "a", "point": [0.0, -0.03] }, { "body": "b", "point": [0.15, -0.025] } ] } ] }"#;
    Model::from_json_str(json).unwrap()
}

/// A random configuration near the initial one (sliding nodes moved by up to 20% of their
/// segments, the free node by up to 5 cm) and random velocities of every coordinate.
fn random_state(model: &Model, rng: &mut Rng) -> State {
    let mut s = model.initial_state();
    let mut r = |a: f64| a * (2.0 * rng.next_f64() - 1.0);
    for b in 0..model.bodies.len() {
        s.q[3 * b] += r(0.1);
        s.q[3 * b + 1] += r(0.1);
        s.q[3 * b + 2] += r(0.5);
    }
    for m in &model.muscles {
        for (k, n) in m.nodes.iter().enumerate() {
            match (n.kind, n.dof) {
                (NodeKind::Sliding, Some(c)) => {
                    let gap = (m.nodes[k + 1].s0 - n.s0).min(n.s0 - m.nodes[k - 1].s0);
                    s.q[c] += r(0.2 * gap);
                }
                (NodeKind::Free, Some(c)) => {
                    s.q[c] += r(0.05);
                    s.q[c + 1] += r(0.05);
                }
                _ => {}
            }
        }
    }
    for v in s.v.iter_mut() {
        *v = r(2.0);
    }
    s
}

/// Position x and material coordinate s of node `k` of muscle `m` at configuration `q`.
fn node(model: &Model, q: &[f64], m: usize, k: usize) -> ([f64; 2], f64) {
    let n = &model.muscles[m].nodes[k];
    match (n.kind, n.dof) {
        (NodeKind::Free, Some(c)) => ([q[c], q[c + 1]], n.s0),
        (kind, dof) => {
            let (b, r) = (n.body, n.point);
            let (sn, cs) = q[3 * b + 2].sin_cos();
            let x = [
                q[3 * b] + cs * r[0] - sn * r[1],
                q[3 * b + 1] + sn * r[0] + cs * r[1],
            ];
            let s = match (kind, dof) {
                (NodeKind::Sliding, Some(c)) => q[c],
                _ => n.s0,
            };
            (x, s)
        }
    }
}

/// Velocity xdot and material rate sdot of node `k` of muscle `m` from the rigid-body
/// kinematics: a body point moves with v_b + omega perp(R r).
fn node_rate(model: &Model, s: &State, m: usize, k: usize) -> ([f64; 2], f64) {
    let n = &model.muscles[m].nodes[k];
    match (n.kind, n.dof) {
        (NodeKind::Free, Some(c)) => ([s.v[c], s.v[c + 1]], 0.0),
        (kind, dof) => {
            let b = n.body;
            let (x, _) = node(model, &s.q, m, k);
            let d = [x[0] - s.q[3 * b], x[1] - s.q[3 * b + 1]];
            let w = s.v[3 * b + 2];
            let xdot = [s.v[3 * b] - w * d[1], s.v[3 * b + 1] + w * d[0]];
            let sdot = match (kind, dof) {
                (NodeKind::Sliding, Some(c)) => s.v[c],
                _ => 0.0,
            };
            (xdot, sdot)
        }
    }
}

/// 3-point Gauss-Legendre on [0, 1]: (abscissa, weight).
fn gauss3() -> [(f64, f64); 3] {
    let d = 0.5 * (0.6f64).sqrt();
    [(0.5 - d, 5.0 / 18.0), (0.5, 8.0 / 18.0), (0.5 + d, 5.0 / 18.0)]
}

/// Strand kinetic energy by quadrature, with the material velocity at (segment, xi) given by
/// `material_velocity(m, k, xi)`.
fn quadrature(model: &Model, material_velocity: impl Fn(usize, usize, f64) -> [f64; 2], q: &[f64]) -> f64 {
    let mut t = 0.0;
    for (mi, m) in model.muscles.iter().enumerate() {
        for k in 0..m.nodes.len() - 1 {
            let ds = node(model, q, mi, k + 1).1 - node(model, q, mi, k).1;
            for (xi, w) in gauss3() {
                let u = material_velocity(mi, k, xi);
                t += w * ds * 0.5 * m.mass_per_length * (u[0] * u[0] + u[1] * u[1]);
            }
        }
    }
    t
}

/// The engine's strand kinetic energy: 1/2 v' M v minus the bodies' and the mass floor's.
fn engine_strand_energy(model: &Model, s: &State, ws: &mut Workspace) -> f64 {
    let total = observe::energy(model, s, ws).kinetic;
    let mut bodies = 0.0;
    for (b, body) in model.bodies.iter().enumerate() {
        let v = &s.v[3 * b..3 * b + 3];
        bodies += 0.5 * body.mass * (v[0] * v[0] + v[1] * v[1]) + 0.5 * body.inertia * v[2] * v[2];
    }
    let floor: f64 = (3 * model.bodies.len()..model.n_dof())
        .map(|c| 0.5 * model.solver.strand_mass_floor * s.v[c] * s.v[c])
        .sum();
    total - bodies - floor
}

#[test]
fn strand_mass_matrix_is_the_quadrature_of_the_material_kinetic_energy() {
    let model = model();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng(11);
    let mut worst: f64 = 0.0;
    let mut share: f64 = 1.0;
    for _ in 0..200 {
        let s = random_state(&model, &mut rng);
        let u = |m: usize, k: usize, xi: f64| {
            let ((xa, sa), (xb, sb)) = (node(&model, &s.q, m, k), node(&model, &s.q, m, k + 1));
            let ((va, ra), (vb, rb)) = (node_rate(&model, &s, m, k), node_rate(&model, &s, m, k + 1));
            let xp = [(xb[0] - xa[0]) / (sb - sa), (xb[1] - xa[1]) / (sb - sa)];
            let sdot = (1.0 - xi) * ra + xi * rb;
            [
                (1.0 - xi) * va[0] + xi * vb[0] - xp[0] * sdot,
                (1.0 - xi) * va[1] + xi * vb[1] - xp[1] * sdot,
            ]
        };
        let expected = quadrature(&model, u, &s.q);
        let got = engine_strand_energy(&model, &s, &mut ws);
        let total = observe::energy(&model, &s, &mut ws).kinetic;
        share = share.min(expected / total);
        let err = (got - expected).abs() / total;
        worst = worst.max(err);
        // Measured: worst 1.3e-15 relative to the total kinetic energy over the 200 states.
        assert!(
            err < 1e-14,
            "strand KE {got} vs quadrature {expected} (error {err:.2e} of {total})"
        );
    }
    eprintln!("worst relative error {worst:.2e}, smallest strand share of the KE {share:.3}");
    assert!(
        share > 0.01,
        "the strands must carry a real share of the kinetic energy"
    );
}

#[test]
fn material_velocity_is_the_rate_of_the_material_point() {
    // The interpolated u against central differences of x(sigma) at fixed sigma along
    // q(t) = q + t v: this pins the quadrature's velocity field to the kinematics alone.
    let model = model();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng(5);
    let eps = 1e-6;
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let s = random_state(&model, &mut rng);
        let moved = |t: f64| -> Vec<f64> { s.q.iter().zip(&s.v).map(|(q, v)| q + t * v).collect() };
        let (qp, qm) = (moved(eps), moved(-eps));
        let point = |q: &[f64], m: usize, k: usize, sigma: f64| {
            let ((xa, sa), (xb, sb)) = (node(&model, q, m, k), node(&model, q, m, k + 1));
            let xi = (sigma - sa) / (sb - sa);
            [xa[0] + xi * (xb[0] - xa[0]), xa[1] + xi * (xb[1] - xa[1])]
        };
        let u = |m: usize, k: usize, xi: f64| {
            let (sa, sb) = (node(&model, &s.q, m, k).1, node(&model, &s.q, m, k + 1).1);
            let sigma = sa + xi * (sb - sa);
            let (p, n) = (point(&qp, m, k, sigma), point(&qm, m, k, sigma));
            [(p[0] - n[0]) / (2.0 * eps), (p[1] - n[1]) / (2.0 * eps)]
        };
        let expected = quadrature(&model, u, &s.q);
        let got = engine_strand_energy(&model, &s, &mut ws);
        let err = (got - expected).abs() / expected;
        worst = worst.max(err);
        // Measured: worst 1.05e-10 (the O(eps^2) and round-off error of the differences).
        assert!(
            err < 5e-10,
            "strand KE {got} vs differenced quadrature {expected} ({err:.2e})"
        );
    }
    eprintln!("worst relative error {worst:.2e}");
}
