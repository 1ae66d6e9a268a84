//! H => its Cholesky factor `H = L L'` (dense, row-major): the factorisation every QP solve of
//! a step shares. A banded or sparse LDL would replace this file.

use crate::dense::cholesky;

/// A dense Cholesky factor `A = L L'` of an n x n matrix (row-major, lower triangle).
#[derive(Debug, Clone)]
pub(crate) struct Factor {
    pub(super) n: usize,
    /// L, row-major n x n (lower triangle).
    pub(super) l: Vec<f64>,
    /// 1 / L_ii.
    pub(super) inv_diag: Vec<f64>,
    /// Bumped by every [`Factor::factor`]: solves cached against an older factor are stale.
    pub(super) epoch: u64,
}

impl Factor {
    pub fn new(n: usize) -> Self {
        Self {
            n,
            l: vec![0.0; n * n],
            inv_diag: vec![0.0; n],
            epoch: 0,
        }
    }

    /// Factor `a` (n x n, row-major; only its lower triangle is read). Returns false if `a` is
    /// not positive definite.
    #[inline(never)]
    pub fn factor(&mut self, a: &[f64]) -> bool {
        let n = self.n;
        self.epoch = self.epoch.wrapping_add(1);
        self.l.copy_from_slice(&a[..n * n]);
        cholesky(&mut self.l, n, n, &mut self.inv_diag)
    }
}
