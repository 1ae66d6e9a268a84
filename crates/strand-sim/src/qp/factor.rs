//! H => its Cholesky factor `H = L L'` (row-major), the factorisation every QP solve of a step
//! shares, on H's envelope (the model's symbolic analysis, `Layout::h_envelope`): row i of L
//! starts at column `env[i]`, and the factorisation and every triangular solve with L skip the
//! structural zeros before it. The sums are the dense kernel's with exact zeros left out, so
//! the factor and the solves are bitwise those of a dense Cholesky; a chain's H (banded, plus
//! the sliding-node rows) costs its envelope instead of n^3 / 6.

use crate::dense::{backward, cholesky, forward};

/// Least share of the lower triangle an envelope must leave out to be used.
pub(crate) const ENVELOPE_MIN_SKIP: f64 = 0.25;

/// A Cholesky factor `A = L L'` of an n x n matrix (row-major, lower triangle) on an envelope.
#[derive(Debug, Clone)]
pub(crate) struct Factor {
    pub(super) n: usize,
    /// L, row-major n x n (lower triangle; row i read from column `env[i]` on).
    pub(super) l: Vec<f64>,
    /// 1 / L_ii.
    pub(super) inv_diag: Vec<f64>,
    /// First column of each row of L that can be nonzero (`env[i] <= i`); `None` where the
    /// envelope leaves out less than [`ENVELOPE_MIN_SKIP`] of the lower triangle (a small,
    /// nearly dense H such as the built-in models': the dense kernels, without the envelope's
    /// bookkeeping, are faster there).
    pub(super) env: Option<Vec<usize>>,
    /// Bumped by every [`Factor::factor`]: solves cached against an older factor are stale.
    pub(super) epoch: u64,
    /// No factor of H of its own: the sparse KKT factorisation factors H with the rows
    /// ([`super::KktMethod::SparseLdl`]); [`Factor::factor`] only starts a new epoch.
    pub(super) unused: bool,
}

impl Factor {
    /// A factor for n x n matrices whose row i is zero before column `env[i]` (n = `env.len()`),
    /// for a workspace solving its KKT systems by `method`.
    pub fn new(env: &[usize], method: super::KktMethod) -> Self {
        let n = env.len();
        if method == super::KktMethod::SparseLdl {
            return Self {
                n,
                l: Vec::new(),
                inv_diag: Vec::new(),
                env: None,
                epoch: 0,
                unused: true,
            };
        }
        debug_assert!(env.iter().enumerate().all(|(i, &e)| e <= i));
        let skipped: usize = env.iter().sum();
        let lower = n * (n + 1) / 2;
        let sparse = skipped as f64 >= ENVELOPE_MIN_SKIP * lower as f64;
        Self {
            n,
            l: vec![0.0; n * n],
            inv_diag: vec![0.0; n],
            env: sparse.then(|| env.to_vec()),
            epoch: 0,
            unused: false,
        }
    }

    /// Factor `a` (n x n, row-major; only its lower triangle inside the envelope is read, the
    /// rest must be zero). Returns false if `a` is not positive definite (always true for a
    /// factor the sparse KKT method does not use, which checks H itself).
    #[inline(never)]
    pub fn factor(&mut self, a: &[f64]) -> bool {
        let n = self.n;
        self.epoch = self.epoch.wrapping_add(1);
        if self.unused {
            return true;
        }
        self.l.copy_from_slice(&a[..n * n]);
        // One copy of the kernel per case (the dense one without the envelope's bookkeeping).
        match self.env.as_deref() {
            None => cholesky(&mut self.l, n, n, None, &mut self.inv_diag).is_ok(),
            Some(env) => cholesky(&mut self.l, n, n, Some(env), &mut self.inv_diag).is_ok(),
        }
    }

    /// The envelope, `None` for a dense factor.
    pub(super) fn envelope(&self) -> Option<&[usize]> {
        self.env.as_deref()
    }

    /// Solve `L y = x` in place.
    #[inline]
    pub(super) fn forward(&self, x: &mut [f64]) {
        match self.env.as_deref() {
            None => forward(&self.l, &self.inv_diag, self.n, self.n, None, x),
            Some(env) => forward(&self.l, &self.inv_diag, self.n, self.n, Some(env), x),
        }
    }

    /// Solve `L' y = x` in place.
    #[inline]
    pub(super) fn backward(&self, x: &mut [f64]) {
        match self.env.as_deref() {
            None => backward(&self.l, &self.inv_diag, self.n, self.n, None, x),
            Some(env) => backward(&self.l, &self.inv_diag, self.n, self.n, Some(env), x),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::dense::cholesky;
    use crate::{step, Model, Workspace};

    /// Three bodies without joints; muscles with every node kind from the first body to the
    /// second and from the second to the third (so H has zeros inside its lower triangle).
    const NODE_KINDS: &str = r#"{ "name": "kinds", "gravity": [0, -9.81], "bodies": [
        { "name": "a", "mass": 2.0, "inertia": 0.05, "size": [0.5, 0.06], "position": [0, 0], "angle": 0.3 },
        { "name": "b", "mass": 1.0, "inertia": 0.02, "size": [0.4, 0.05], "position": [0.6, 0.3], "angle": 1.2 },
        { "name": "c", "mass": 1.5, "inertia": 0.03, "size": [0.4, 0.05], "position": [1.2, 0.1], "angle": 0.2 } ],
      "muscles": [
        { "name": "ab", "max_force": 300, "optimal_length": 0.3, "slack_length": 0.15, "mass": 0.4,
          "nodes": [ { "body": "a", "point": [-0.2, 0.03] },
                     { "body": "a", "point": [0.25, 0.05], "kind": "sliding" },
                     { "body": "b", "point": [0.15, 0.025] } ] },
        { "name": "bc", "max_force": 200, "optimal_length": 0.3, "slack_length": 0.2, "mass": 0.3,
          "nodes": [ { "body": "b", "point": [0.1, -0.025] },
                     { "body": "b", "point": [0.2, -0.02], "kind": "free" },
                     { "body": "c", "point": [-0.1, 0.02], "kind": "sliding" },
                     { "body": "c", "point": [0.15, -0.025] } ] } ] }"#;

    fn ws_uses_envelope(model: &Model) -> bool {
        Workspace::new(model).h_factor.envelope().is_some()
    }

    /// Over a stretch of steps of each model: H (and M) are zero outside the model's envelope
    /// and outside its pattern, and the envelope factor equals the dense Cholesky's bit for bit
    /// inside it.
    #[test]
    fn hessian_stays_in_its_envelope_and_the_factor_is_the_dense_one() {
        let models = [
            Model::from_json_str(NODE_KINDS).expect("node kinds model"),
            Model::from_json_str(include_str!("../../../../models/human-calibrated.json")).expect("human"),
            Model::from_json_str(include_str!("../../../../models/ostrich.json")).expect("ostrich"),
            Model::from_json_str(include_str!("../../../../models/fish.json")).expect("fish"),
        ];
        for model in &models {
            let n = model.n_dof();
            let env = &model.layout.h_envelope;
            assert!(
                model.name() != "kinds" || ws_uses_envelope(model),
                "the test model has no envelope"
            );
            let mut state = model.initial_state();
            let mut ws = Workspace::new(model);
            let mut dense = vec![0.0; n * n];
            let mut inv = vec![0.0; n];
            for k in 0..300 {
                let u: Vec<f64> = (0..model.muscles.len())
                    .map(|i| 0.5 + 0.5 * (0.01 * k as f64 + i as f64).sin())
                    .collect();
                step(model, &mut state, &mut ws, &u).expect("step");
                for i in 0..n {
                    for j in 0..env[i] {
                        assert_eq!(
                            ws.hess[i * n + j],
                            0.0,
                            "{} H[{i}][{j}] at step {k}",
                            model.name()
                        );
                        assert_eq!(
                            ws.mass[i * n + j],
                            0.0,
                            "{} M[{i}][{j}] at step {k}",
                            model.name()
                        );
                    }
                }
                // ... and in its pattern (what the sparse KKT method reads of them).
                for i in 0..n {
                    let cols = model.layout.mass_row_cols(i);
                    for j in 0..n {
                        if cols.binary_search(&j).is_err() {
                            assert_eq!(
                                ws.mass[i * n + j],
                                0.0,
                                "{} M[{i}][{j}] off its pattern",
                                model.name()
                            );
                            if j < i {
                                assert_eq!(
                                    ws.hess[i * n + j],
                                    0.0,
                                    "{} H[{i}][{j}] off its pattern",
                                    model.name()
                                );
                            }
                        }
                    }
                    assert!(model.layout.h_pattern[i]
                        .iter()
                        .all(|&j| j < i && cols.contains(&j)));
                }
                dense.copy_from_slice(&ws.hess);
                assert!(cholesky(&mut dense, n, n, None, &mut inv).is_ok());
                let fac = &ws.h_factor;
                let dense_env = vec![0; n];
                let env = fac.envelope().unwrap_or(&dense_env);
                for i in 0..n {
                    assert_eq!(fac.inv_diag[i].to_bits(), inv[i].to_bits());
                    for j in env[i]..=i {
                        let (a, b) = (fac.l[i * n + j], dense[i * n + j]);
                        assert_eq!(
                            a.to_bits(),
                            b.to_bits(),
                            "{} L[{i}][{j}] at step {k}",
                            model.name()
                        );
                    }
                    for j in 0..env[i] {
                        assert_eq!(dense[i * n + j], 0.0, "{} dense L[{i}][{j}] fills", model.name());
                    }
                }
            }
        }
    }
}
