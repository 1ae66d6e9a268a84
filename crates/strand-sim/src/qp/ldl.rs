//! A symmetric matrix (upper triangle, compressed columns) => its sparse factor `K = L D L'`
//! (L unit lower triangular), for the quasidefinite KKT matrices of `sparse_kkt.rs`.
//!
//! Two phases. [`Ldl::analyse`] takes the matrix's pattern: its elimination tree, the pattern
//! of every row of L (the reach of the row's entries in the tree, sorted) and the column
//! layout of L. [`Ldl::refactor`] then takes the values, as often as they change on the same
//! pattern (the caller keeps one analysis per active set it meets): up-looking, row k of L is
//! the sparse triangular solve of `L[..k, ..k] y = K[..k, k]` over that row's pattern, every
//! entry written to its fixed place. Each pivot has an expected sign: positive for a
//! coordinate of H, negative for a constraint row.
//!
//! A constraint row whose pivot vanishes (relative to the part of it its coordinates
//! contribute) depends linearly on the rows before it: it is dropped, as the range-space
//! solve's semidefinite Cholesky drops a vanishing pivot of the Schur complement. Its row of
//! L is zeroed and its pivot set to -1, so it neither takes a multiplier nor changes any other
//! unknown (its entry of every solution is 0). This needs what the KKT layout guarantees: a
//! row's entries are all coordinates placed before it (checked in debug builds). A non-finite
//! pivot fails the factorisation ([`LdlFailure`]).
//!
//! Buffers grow to the largest factor seen and are reused: no allocation once they have.

/// No parent in the elimination tree.
const NONE: usize = usize::MAX;

/// A sparse `L D L'` factor: the analysis of a pattern and the values of its last factorisation.
#[derive(Debug, Clone, Default)]
pub(crate) struct Ldl {
    n: usize,
    /// The matrix's pattern: column k's row indices `ki[kp[k]..kp[k + 1]]`.
    kp: Vec<usize>,
    ki: Vec<usize>,
    negative: Vec<bool>,
    parent: Vec<usize>,
    /// Entries per column of L (the analysis), then filled up again by each factorisation.
    lnz: Vec<usize>,
    flag: Vec<usize>,
    /// Column starts of L, and each entry's row.
    lp: Vec<usize>,
    li: Vec<usize>,
    lx: Vec<f64>,
    /// Row k of L's columns (ascending): `rj[rp[k]..rp[k + 1]]`.
    rp: Vec<usize>,
    rj: Vec<usize>,
    d: Vec<f64>,
    y: Vec<f64>,
    dropped: Vec<bool>,
}

/// Why a factorisation failed, and at which column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LdlFailure {
    /// A coordinate's pivot is not positive: the matrix is not quasidefinite.
    NotPositive {
        /// The column whose pivot failed.
        column: usize,
    },
    /// A constraint row's pivot is not finite (a non-finite row).
    NonFinite {
        /// The column whose pivot failed.
        column: usize,
    },
}

impl Ldl {
    /// Analyse the n x n pattern whose column k holds the row indices `ki[kp[k]..kp[k + 1]]`
    /// (at most k: the upper triangle and the diagonal; repeats allowed). `negative[k]` marks
    /// a pivot expected negative (a constraint row).
    pub fn analyse(&mut self, n: usize, kp: &[usize], ki: &[usize], negative: &[bool]) {
        self.n = n;
        for v in [&mut self.parent, &mut self.lnz, &mut self.flag] {
            v.resize(n, 0);
        }
        self.kp.clear();
        self.kp.extend_from_slice(&kp[..=n]);
        self.ki.clear();
        self.ki.extend_from_slice(&ki[..kp[n]]);
        self.negative.clear();
        self.negative.extend_from_slice(&negative[..n]);
        self.lp.resize(n + 1, 0);
        self.rp.resize(n + 1, 0);
        self.d.resize(n, 0.0);
        self.y.resize(n, 0.0);
        self.dropped.resize(n, false);
        // The dropped-row rule (a dropped row changes no other unknown) needs every constraint
        // row's entries in its own column: no later column has an entry in a row's row.
        debug_assert!((0..n).all(|k| ki[kp[k]..kp[k + 1]].iter().all(|&i| i == k || !negative[i])));
        // The elimination tree, the entries of every column of L, and every row's pattern.
        self.rj.clear();
        self.rp[0] = 0;
        for k in 0..n {
            self.parent[k] = NONE;
            self.flag[k] = k;
            self.lnz[k] = 0;
            let row_start = self.rj.len();
            for &i0 in &ki[kp[k]..kp[k + 1]] {
                let mut i = i0;
                while i < k && self.flag[i] != k {
                    if self.parent[i] == NONE {
                        self.parent[i] = k;
                    }
                    self.lnz[i] += 1;
                    self.flag[i] = k;
                    self.rj.push(i);
                    i = self.parent[i];
                }
            }
            self.rj[row_start..].sort_unstable();
            self.rp[k + 1] = self.rj.len();
        }
        self.lp[0] = 0;
        for k in 0..n {
            self.lp[k + 1] = self.lp[k] + self.lnz[k];
        }
        let total = self.lp[n];
        self.li.resize(total, 0);
        self.lx.resize(total, 0.0);
        // Column i's entries in row order: rows k walk in order, each appending to its columns.
        self.lnz[..n].fill(0);
        for k in 0..n {
            for &i in &self.rj[self.rp[k]..self.rp[k + 1]] {
                self.li[self.lp[i] + self.lnz[i]] = k;
                self.lnz[i] += 1;
            }
        }
    }

    /// Factor the analysed pattern with the values `kx` (one per entry of `ki`, in its
    /// order). A constraint row is dropped when its pivot is not below `-drop_tol * s`, `s`
    /// the sum of what the positive pivots before it contribute.
    pub fn refactor(&mut self, kx: &[f64], drop_tol: f64) -> Result<(), LdlFailure> {
        let n = self.n;
        self.lnz[..n].fill(0);
        for k in 0..n {
            let (a, b) = (self.kp[k], self.kp[k + 1]);
            for (&i, &v) in self.ki[a..b].iter().zip(&kx[a..b]) {
                self.y[i] += v;
            }
            let mut dk = self.y[k];
            self.y[k] = 0.0;
            let mut scale = 0.0;
            for t in self.rp[k]..self.rp[k + 1] {
                let i = self.rj[t];
                let yi = self.y[i];
                self.y[i] = 0.0;
                let (start, end) = (self.lp[i], self.lp[i] + self.lnz[i]);
                for (&r, &l) in self.li[start..end].iter().zip(&self.lx[start..end]) {
                    self.y[r] -= l * yi;
                }
                let lki = yi / self.d[i];
                let term = lki * yi;
                dk -= term;
                if !self.negative[i] {
                    scale += term;
                }
                self.lx[end] = lki;
                self.lnz[i] += 1;
            }
            self.dropped[k] = false;
            if !self.negative[k] {
                if !(dk > 0.0 && dk.is_finite()) {
                    return Err(LdlFailure::NotPositive { column: k });
                }
            } else if !dk.is_finite() {
                return Err(LdlFailure::NonFinite { column: k });
            } else if !(-dk > drop_tol * scale) {
                // Dependent on the rows before it: zero its row of L (the entries just written
                // to the columns of its pattern).
                for t in self.rp[k]..self.rp[k + 1] {
                    let i = self.rj[t];
                    self.lx[self.lp[i] + self.lnz[i] - 1] = 0.0;
                }
                self.dropped[k] = true;
                dk = -1.0;
            }
            self.d[k] = dk;
        }
        Ok(())
    }

    /// Was pivot `k` of the last factorisation dropped (a dependent constraint row)?
    pub fn dropped(&self, k: usize) -> bool {
        self.dropped[k]
    }

    /// Solve `L D L' x = b` in place (b in, x out; a dropped pivot's entry comes out 0).
    pub fn solve(&self, x: &mut [f64]) {
        let n = self.n;
        let x = &mut x[..n];
        let columns = |j: usize| {
            let (a, b) = (self.lp[j], self.lp[j + 1]);
            self.li[a..b].iter().zip(&self.lx[a..b])
        };
        // Forward from the first nonzero (a unit right-hand side starts late).
        let first = x.iter().position(|&v| v != 0.0).unwrap_or(n);
        for j in first..n {
            let xj = x[j];
            if xj != 0.0 {
                for (&r, &l) in columns(j) {
                    x[r] -= l * xj;
                }
            }
        }
        for ((xj, &d), &dropped) in x.iter_mut().zip(&self.d[..n]).zip(&self.dropped[..n]) {
            *xj = if dropped { 0.0 } else { *xj / d };
        }
        for j in (0..n).rev() {
            let mut s = x[j];
            for (&r, &l) in columns(j) {
                s -= l * x[r];
            }
            x[j] = if self.dropped[j] { 0.0 } else { s };
        }
    }

    /// Entries of L.
    #[cfg(test)]
    pub fn nnz(&self) -> usize {
        self.lp.get(self.n).copied().unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Upper-triangle CSC of a dense symmetric matrix (entries that are exactly zero left out).
    fn csc(a: &[Vec<f64>]) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let n = a.len();
        let (mut kp, mut ki, mut kx) = (vec![0], vec![], vec![]);
        for k in 0..n {
            for (i, row) in a.iter().enumerate().take(k + 1) {
                if row[k] != 0.0 {
                    ki.push(i);
                    kx.push(row[k]);
                }
            }
            kp.push(ki.len());
        }
        (kp, ki, kx)
    }

    fn mul(a: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
        a.iter()
            .map(|r| r.iter().zip(x).map(|(p, q)| p * q).sum())
            .collect()
    }

    /// A KKT matrix [H A'; A 0] of a 3-link chain (H tridiagonal-by-blocks, two hinge-like
    /// rows placed after the coordinates they touch), solved against a known solution.
    #[test]
    fn solves_a_quasidefinite_kkt_system() {
        // order: x0, x1, r0 (x0 - x1), x2, r1 (x1 - x2)
        let a = vec![
            vec![4.0, 1.0, 1.0, 0.0, 0.0],
            vec![1.0, 5.0, -1.0, 1.0, 1.0],
            vec![1.0, -1.0, 0.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0, 3.0, -1.0],
            vec![0.0, 1.0, 0.0, -1.0, 0.0],
        ];
        let neg = [false, false, true, false, true];
        let (kp, ki, kx) = csc(&a);
        let mut f = Ldl::default();
        f.analyse(5, &kp, &ki, &neg);
        f.refactor(&kx, 1e-11).expect("quasidefinite");
        let x_true = [0.3, -1.2, 2.0, 0.7, -0.4];
        let mut x = mul(&a, &x_true);
        f.solve(&mut x);
        for (p, q) in x.iter().zip(x_true) {
            assert!((p - q).abs() < 1e-12, "{x:?}");
        }
        assert!((0..5).all(|k| !f.dropped(k)));
    }

    /// A row repeated: the second copy is dropped (multiplier 0), and the first carries the
    /// whole multiplier of the row; the coordinates are those of the single-row system.
    #[test]
    fn drops_a_dependent_row() {
        let h = [[2.0, 0.5], [0.5, 1.0]];
        let row = [1.0, -2.0];
        let b = 0.3;
        let c = [1.0, -0.5];
        let single = vec![
            vec![h[0][0], h[0][1], row[0]],
            vec![h[1][0], h[1][1], row[1]],
            vec![row[0], row[1], 0.0],
        ];
        let double = vec![
            vec![h[0][0], h[0][1], row[0], row[0]],
            vec![h[1][0], h[1][1], row[1], row[1]],
            vec![row[0], row[1], 0.0, 0.0],
            vec![row[0], row[1], 0.0, 0.0],
        ];
        let mut f = Ldl::default();
        let (kp, ki, kx) = csc(&single);
        f.analyse(3, &kp, &ki, &[false, false, true]);
        f.refactor(&kx, 1e-11).unwrap();
        let mut x1 = vec![c[0], c[1], b];
        f.solve(&mut x1);
        let (kp, ki, kx) = csc(&double);
        f.analyse(4, &kp, &ki, &[false, false, true, true]);
        f.refactor(&kx, 1e-11).unwrap();
        assert!(!f.dropped(2) && f.dropped(3));
        let mut x2 = vec![c[0], c[1], b, b];
        f.solve(&mut x2);
        for k in 0..3 {
            assert!((x1[k] - x2[k]).abs() < 1e-12, "{x1:?} {x2:?}");
        }
        assert_eq!(x2[3], 0.0);
    }

    /// A non-finite constraint row fails the factorisation (it is not dropped as dependent).
    #[test]
    fn refuses_a_non_finite_row() {
        let a = vec![
            vec![2.0, 0.0, 1.0],
            vec![0.0, 1.0, f64::NAN],
            vec![1.0, f64::NAN, 0.0],
        ];
        let (kp, ki, kx) = csc(&a);
        let mut f = Ldl::default();
        f.analyse(3, &kp, &ki, &[false, false, true]);
        assert_eq!(f.refactor(&kx, 1e-11), Err(LdlFailure::NonFinite { column: 2 }));
    }

    /// A coordinate block that is not positive definite is refused, naming its column.
    #[test]
    fn refuses_an_indefinite_hessian() {
        let a = vec![vec![1.0, 2.0], vec![2.0, 1.0]];
        let (kp, ki, kx) = csc(&a);
        let mut f = Ldl::default();
        f.analyse(2, &kp, &ki, &[false, false]);
        assert_eq!(f.refactor(&kx, 1e-11), Err(LdlFailure::NotPositive { column: 1 }));
    }
}
