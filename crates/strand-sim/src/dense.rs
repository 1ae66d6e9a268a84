//! Small dense linear algebra and short sparse rows => fixed-order loops, no allocation,
//! bitwise deterministic.
//!
//! The systems here are small (tens of unknowns), where a dense Cholesky on a flat row-major
//! buffer beats sparse factorisations by a wide margin. The kernels iterate over row slices
//! (`zip`), so the loops carry no bounds checks, and every sum runs in one fixed, sequential
//! order. Constraint rows are short and sparse ([`RowSet`]): the triangular solves start at a
//! row's first nonzero column, and the dot products touch only its nonzeros.

/// Most entries a sparse row holds: a strain-rate row has 3 + 3 body columns, 2 sliding
/// material columns and, where an end node moves with a joint, that joint's other body's
/// angle column (one per end); a hinge row 4.
pub(crate) const ROW_CAP: usize = 10;

/// A short sparse row: up to [`ROW_CAP`] `(column, value)` entries in push order; a column may
/// repeat (its values add).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SparseRow {
    pub idx: [usize; ROW_CAP],
    pub val: [f64; ROW_CAP],
    pub len: usize,
}

impl SparseRow {
    pub fn clear(&mut self) {
        self.len = 0;
    }
    /// Append an entry (push order kept, repeats allowed).
    #[inline]
    pub fn push(&mut self, col: usize, val: f64) {
        debug_assert!(self.len < ROW_CAP);
        self.idx[self.len] = col;
        self.val[self.len] = val;
        self.len += 1;
    }
    /// Sort the entries by column (stable insertion sort; cheap on nearly sorted rows).
    #[inline]
    pub fn sort_by_col(&mut self) {
        for k in 1..self.len.min(ROW_CAP) {
            let (c, v) = (self.idx[k], self.val[k]);
            let mut p = k;
            while p > 0 && self.idx[p - 1] > c {
                self.idx[p] = self.idx[p - 1];
                self.val[p] = self.val[p - 1];
                p -= 1;
            }
            self.idx[p] = c;
            self.val[p] = v;
        }
    }
    /// Sort the entries by column and add the values of a repeated column into one entry.
    #[inline]
    pub fn sort_merge(&mut self) {
        self.sort_by_col();
        let mut w = 0;
        for r in 0..self.len {
            if w > 0 && self.idx[w - 1] == self.idx[r] {
                self.val[w - 1] += self.val[r];
            } else {
                self.idx[w] = self.idx[r];
                self.val[w] = self.val[r];
                w += 1;
            }
        }
        self.len = w;
    }
    /// The entries as `(columns, values)` slices.
    #[inline]
    pub fn entries(&self) -> (&[usize], &[f64]) {
        (&self.idx[..self.len], &self.val[..self.len])
    }
    /// `r . x`, summed in entry order.
    #[inline]
    pub fn dot(&self, x: &[f64]) -> f64 {
        let (idx, val) = self.entries();
        let mut s = 0.0;
        for (&c, &v) in idx.iter().zip(val) {
            s += v * x[c];
        }
        s
    }
    /// Lowest column (for a sorted row: the first entry); `usize::MAX` for an empty row.
    #[inline]
    pub fn first_col(&self) -> usize {
        self.idx[..self.len].iter().copied().min().unwrap_or(usize::MAX)
    }
    /// `a += w * r r^T` on the lower triangle (row >= column) of a dense row-major n x n
    /// matrix, for a row whose entries are sorted by column, each column once; the strict upper
    /// triangle is not touched.
    pub fn add_outer_lower(&self, w: f64, a: &mut [f64], n: usize) {
        let (idx, val) = self.entries();
        debug_assert!(idx.windows(2).all(|p| p[0] < p[1]));
        for (p, (&ip, &vp)) in idx.iter().zip(val).enumerate() {
            let wp = w * vp;
            let row = &mut a[ip * n..ip * n + n];
            for (&iq, &vq) in idx[..=p].iter().zip(&val[..=p]) {
                row[iq] += wp * vq;
            }
        }
    }
    /// `y += w * r` (dense).
    #[inline]
    pub fn axpy_into(&self, w: f64, y: &mut [f64]) {
        let (idx, val) = self.entries();
        for (&c, &v) in idx.iter().zip(val) {
            y[c] += w * v;
        }
    }
    /// `y += a * r`, then `y += b * r`, in one pass: bitwise the two [`Self::axpy_into`] calls
    /// (each entry of y sees the same two additions in the same order).
    #[inline]
    pub fn axpy2_into(&self, a: f64, b: f64, y: &mut [f64]) {
        let (idx, val) = self.entries();
        for (&c, &v) in idx.iter().zip(val) {
            y[c] = y[c] + a * v + b * v;
        }
    }
}

/// A stack of sparse constraint rows `a_i . x (=|>=) b_i`, preallocated to a capacity.
#[derive(Debug, Clone)]
pub(crate) struct RowSet {
    pub rows: Vec<SparseRow>,
    pub b: Vec<f64>,
    /// `sum_k |a_ik|` of every row: `|a_i . x| <= norm1[i] max_k |x_k|`.
    pub norm1: Vec<f64>,
    pub len: usize,
}

impl RowSet {
    pub fn new(cap: usize) -> Self {
        Self {
            rows: vec![SparseRow::default(); cap.max(1)],
            b: vec![0.0; cap.max(1)],
            norm1: vec![0.0; cap.max(1)],
            len: 0,
        }
    }
    pub fn clear(&mut self) {
        self.len = 0;
    }
    #[inline]
    pub fn row(&self, i: usize) -> &SparseRow {
        &self.rows[i]
    }
    /// A new row with right-hand side `b` and the given entries.
    #[inline(always)]
    pub fn push<const K: usize>(&mut self, b: f64, cols: [usize; K], vals: [f64; K]) {
        let i = self.len;
        assert!(
            i < self.b.len() && K <= ROW_CAP,
            "constraint row capacity exceeded"
        );
        let r = &mut self.rows[i];
        r.idx[..K].copy_from_slice(&cols);
        r.val[..K].copy_from_slice(&vals);
        r.len = K;
        self.b[i] = b;
        self.norm1[i] = vals.iter().fold(0.0, |a, v| a + v.abs());
        self.len = i + 1;
    }
    /// A new row `w * r` with right-hand side `b`.
    #[inline]
    pub fn push_scaled(&mut self, b: f64, r: &SparseRow, w: f64) {
        let i = self.len;
        assert!(i < self.b.len(), "constraint row capacity exceeded");
        let row = &mut self.rows[i];
        let len = r.len.min(ROW_CAP);
        let mut norm = 0.0;
        for k in 0..len {
            row.idx[k] = r.idx[k];
            row.val[k] = w * r.val[k];
            norm += row.val[k].abs();
        }
        row.len = len;
        self.norm1[i] = norm;
        self.b[i] = b;
        self.len = i + 1;
    }
    /// Row `i` as a dense n-vector written into `out` (zeros elsewhere).
    pub fn dense_into(&self, i: usize, out: &mut [f64]) {
        out.fill(0.0);
        let (idx, val) = self.rows[i].entries();
        for (&c, &v) in idx.iter().zip(val) {
            out[c] += v;
        }
    }
}

/// `s - a[0] b[0] - a[1] b[1] - ...`, subtracting term by term in order.
#[inline(always)]
pub(crate) fn sub_dot(mut s: f64, a: &[f64], b: &[f64]) -> f64 {
    for (x, y) in a.iter().zip(b) {
        s -= x * y;
    }
    s
}

/// Four [`sub_dot`]s sharing `a`: `s[r] - sum_k b[r][k] a[k]`, each in order. The four
/// sums are independent dependency chains, and the loop overhead is paid once.
#[inline(always)]
pub(crate) fn sub_dot4(s: [f64; 4], a: &[f64], b: [&[f64]; 4]) -> [f64; 4] {
    let len = a.len();
    let (b0, b1, b2, b3) = (&b[0][..len], &b[1][..len], &b[2][..len], &b[3][..len]);
    let [mut s0, mut s1, mut s2, mut s3] = s;
    for k in 0..len {
        let x = a[k];
        s0 -= b0[k] * x;
        s1 -= b1[k] * x;
        s2 -= b2[k] * x;
        s3 -= b3[k] * x;
    }
    [s0, s1, s2, s3]
}

/// `a . b`, summed in order.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
        s += x * y;
    }
    s
}

/// The first column row `i` of a factor can hold a nonzero in: `env[i]` for an envelope
/// factor, 0 for a dense one.
#[inline(always)]
fn env_start(env: Option<&[usize]>, i: usize) -> usize {
    env.map_or(0, |e| e[i])
}

/// Column `j` of L below the diagonal, rows `from..n` (`from > j`), for a factorisation whose
/// columns before `j` are final: `L_ij = (A_ij - sum_{k<j} L_ik L_jk) * inv_d`, four rows at a
/// time. With an envelope `env` (row i's entries before `env[i]` are structural zeros), every
/// sum starts at the first column where both of its rows can be nonzero (the four rows of a
/// pass at the lowest of theirs), and rows whose envelope starts after `j` (L_ij = 0) are
/// left as they are: the skipped terms are exact zeros, so every value is bitwise that of the
/// dense sum.
#[inline(always)]
fn cholesky_column(
    a: &mut [f64],
    n: usize,
    stride: usize,
    env: Option<&[usize]>,
    j: usize,
    from: usize,
    inv_d: f64,
) {
    assert!(j < from && n <= stride && env.is_none_or(|e| e.len() >= n));
    let fj = env_start(env, j);
    let (top, bottom) = a.split_at_mut((j + 1) * stride);
    let lj = &top[j * stride..j * stride + j];
    let rows = &mut bottom[(from - j - 1) * stride..(n - j - 1).max(from - j - 1) * stride];
    let mut blocks = rows.chunks_exact_mut(4 * stride);
    let mut i = from;
    for blk in &mut blocks {
        let lo = (i..i + 4).map(|r| env_start(env, r)).min().unwrap_or(0);
        i += 4;
        if lo > j {
            continue;
        }
        let k0 = lo.max(fj);
        let (r0, rest) = blk.split_at_mut(stride);
        let (r1, rest) = rest.split_at_mut(stride);
        let (r2, r3) = rest.split_at_mut(stride);
        let s = sub_dot4(
            [r0[j], r1[j], r2[j], r3[j]],
            &lj[k0..],
            [&r0[k0..j], &r1[k0..j], &r2[k0..j], &r3[k0..j]],
        );
        r0[j] = s[0] * inv_d;
        r1[j] = s[1] * inv_d;
        r2[j] = s[2] * inv_d;
        r3[j] = s[3] * inv_d;
    }
    for r in blocks.into_remainder().chunks_exact_mut(stride) {
        let fr = env_start(env, i);
        i += 1;
        if fr > j {
            continue;
        }
        let k0 = fr.max(fj);
        let s = sub_dot(r[j], &r[k0..j], &lj[k0..]);
        r[j] = s * inv_d;
    }
}

/// In-place Cholesky `A = L L^T` of the leading `n x n` block of a row-major buffer with row
/// stride `stride`; the lower triangle receives L (the strict upper triangle is left as it
/// was). `inv_diag[j]` receives `1 / L_jj`. Fails with the first column whose pivot is not
/// positive (or not finite) if A is not positive definite.
///
/// Column by column: `L_jj = sqrt(A_jj - sum_{k<j} L_jk^2)`, then
/// `L_ij = (A_ij - sum_{k<j} L_ik L_jk) / L_jj` four rows at a time, every sum over contiguous
/// row prefixes, subtracted in column order.
///
/// With an envelope `env` (`Some`: row i of A is zero before column `env[i]`, and so is row i
/// of L), the sums skip the structural zeros and the rows outside the envelope are not
/// computed (their entries below the diagonal before `env[i]` keep A's zeros): every entry
/// inside the envelope is bitwise the dense factorisation's, at the cost of the envelope.
#[inline(always)]
pub(crate) fn cholesky(
    a: &mut [f64],
    n: usize,
    stride: usize,
    env: Option<&[usize]>,
    inv_diag: &mut [f64],
) -> Result<(), usize> {
    for j in 0..n {
        let fj = env_start(env, j);
        let rj = &a[j * stride..j * stride + j + 1];
        let d = sub_dot(rj[j], &rj[fj..j], &rj[fj..j]);
        if !(d > 0.0 && d < f64::INFINITY) {
            return Err(j);
        }
        let d = d.sqrt();
        a[j * stride + j] = d;
        let inv = 1.0 / d;
        inv_diag[j] = inv;
        cholesky_column(a, n, stride, env, j, j + 1, inv);
    }
    Ok(())
}

/// Cholesky of a positive semidefinite matrix that drops dependent rows: a pivot below
/// `rel_tol` times the row's original diagonal marks the row as dependent (`dropped[j] = true`),
/// its column of L is zeroed (its diagonal set to 1, `inv_diag` 1) and it takes no part in
/// later solves.
///
/// Rows and columns before `start` are taken as factorised already (with their `dropped` and
/// `inv_diag`): only rows `start..n` are computed, bitwise as a factorisation from scratch
/// would compute them.
pub(crate) fn cholesky_semidefinite(
    a: &mut [f64],
    n: usize,
    stride: usize,
    start: usize,
    rel_tol: f64,
    dropped: &mut [bool],
    inv_diag: &mut [f64],
) {
    for j in 0..n {
        if j < start {
            if dropped[j] {
                for i in start..n {
                    a[i * stride + j] = 0.0;
                }
            } else {
                cholesky_column(a, n, stride, None, j, start, inv_diag[j]);
            }
            continue;
        }
        let rj = &a[j * stride..j * stride + j + 1];
        let diag0 = rj[j];
        let d = sub_dot(diag0, &rj[..j], &rj[..j]);
        if !(d > rel_tol * diag0.abs()) || !d.is_finite() || diag0 <= 0.0 {
            dropped[j] = true;
            a[j * stride + j] = 1.0;
            inv_diag[j] = 1.0;
            for i in j + 1..n {
                a[i * stride + j] = 0.0;
            }
            continue;
        }
        dropped[j] = false;
        let d = d.sqrt();
        a[j * stride + j] = d;
        let inv = 1.0 / d;
        inv_diag[j] = inv;
        cholesky_column(a, n, stride, None, j, j + 1, inv);
    }
}

/// `x -= w * y`, element by element (no reduction: every element is computed exactly as the
/// scalar `x[i] - y[i] * w`, so vectorising it changes no bits).
#[inline(always)]
pub(crate) fn axpy_sub(x: &mut [f64], w: f64, y: &[f64]) {
    for (xi, yi) in x.iter_mut().zip(y) {
        *xi -= yi * w;
    }
}

// The triangular solves take L (lower triangle of a row-major buffer with row stride
// `stride`) and `inv[i] = 1 / L_ii` (the factorisations return it), and multiply by it. With an
// envelope (`Some(env)`, as [`cholesky`] takes it) they skip row i's structural zeros before
// `env[i]`: exact zeros, so the results are bitwise those of the dense solves.

/// Solve `L y = b` in place (forward substitution).
#[inline(always)]
pub(crate) fn forward(l: &[f64], inv: &[f64], n: usize, stride: usize, env: Option<&[usize]>, x: &mut [f64]) {
    if n == 0 {
        return;
    }
    assert!(n <= stride && x.len() >= n && inv.len() >= n && env.is_none_or(|e| e.len() >= n));
    for (i, row) in l.chunks_exact(stride).enumerate().take(n) {
        let k0 = env_start(env, i);
        let s = sub_dot(x[i], &row[k0..i], &x[k0..i]);
        x[i] = s * inv[i];
    }
}

/// Solve `L^T y = b` in place (backward substitution), row by row of L from the last:
/// `y_i = x_i / L_ii`, then `x_k -= L_ik y_i` for k < i (contiguous, no reduction).
#[inline(always)]
pub(crate) fn backward(
    l: &[f64],
    inv: &[f64],
    n: usize,
    stride: usize,
    env: Option<&[usize]>,
    x: &mut [f64],
) {
    if n == 0 {
        return;
    }
    assert!(n <= stride && x.len() >= n && inv.len() >= n && env.is_none_or(|e| e.len() >= n));
    for (i, row) in l.chunks_exact(stride).enumerate().take(n).rev() {
        let yi = x[i] * inv[i];
        x[i] = yi;
        let k0 = env_start(env, i);
        axpy_sub(&mut x[k0..i], yi, &row[k0..i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_spd_system() {
        let a0 = [4.0, 2.0, 0.4, 2.0, 5.0, 1.0, 0.4, 1.0, 3.0];
        let mut a = a0;
        let mut inv = [0.0; 3];
        assert!(cholesky(&mut a, 3, 3, None, &mut inv).is_ok());
        let b = [1.0, -2.0, 0.5];
        let mut x = b;
        forward(&a, &inv, 3, 3, None, &mut x);
        backward(&a, &inv, 3, 3, None, &mut x);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| a0[i * 3 + j] * x[j]).sum();
            assert!((r - b[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn semidefinite_cholesky_drops_dependent_row() {
        // rows 0 and 2 identical => S singular
        let a0 = [2.0, 1.0, 2.0, 1.0, 3.0, 1.0, 2.0, 1.0, 2.0];
        let mut a = a0;
        let mut dropped = [false; 3];
        let mut inv = [0.0; 3];
        cholesky_semidefinite(&mut a, 3, 3, 0, 1e-12, &mut dropped, &mut inv);
        assert_eq!(dropped, [false, false, true]);
    }

    #[test]
    fn cholesky_rejects_indefinite() {
        let mut a = [1.0, 2.0, 2.0, 1.0];
        let mut inv = [0.0; 2];
        assert_eq!(cholesky(&mut a, 2, 2, None, &mut inv), Err(1));
    }

    #[test]
    fn sparse_row_repeats_add_up() {
        let mut r = SparseRow::default();
        r.push(5, 1.0);
        r.push(2, -3.0);
        r.push(5, 0.5);
        assert_eq!(r.first_col(), 2);
        let x = [1.0, 7.0, 2.0, 9.0, 9.0, 4.0];
        assert_eq!(r.dot(&x), 1.0 * 4.0 - 3.0 * 2.0 + 0.5 * 4.0);
        let mut rows = RowSet::new(2);
        rows.push(1.0, [4, 0], [1.0, 2.0]);
        rows.push_scaled(0.0, &r, 2.0);
        let mut d = [0.0; 6];
        rows.dense_into(1, &mut d);
        assert_eq!(rows.len, 2);
        assert_eq!(d, [0.0, 0.0, -6.0, 0.0, 0.0, 3.0]);
    }
}
