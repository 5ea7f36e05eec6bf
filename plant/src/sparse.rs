//! Sparse symmetric matrices and their LDLᵀ factorisation under a minimum-degree ordering.
//!
//! The sail's mass matrix couples each node only with its element neighbours: a tree (hub and
//! main tethers) closed by a ring (auxiliary tethers). Eliminating in minimum-degree order
//! removes chain nodes first, so the factor keeps O(n) non-zeros and one solve is O(n).
//! The factorisation runs once; [`Ldlt::solve_in_place`] is allocation-free, and runs with
//! the three axes of a node in one AVX register on the `avx2` paths
//! ([`crate::simd::SimdPath`]; the same operations per axis, so the same bits).

use crate::math::DVec3;
use crate::simd::{SimdError, SimdPath};
use std::collections::{BTreeMap, BTreeSet};

/// A symmetric sparse matrix in compressed rows (both triangles stored).
#[derive(Debug, Clone)]
pub struct SymmetricCsr {
    /// Matrix order.
    pub n: usize,
    /// Row start offsets into `col` and `val` (length n + 1).
    pub row_start: Vec<usize>,
    /// Column of each stored entry.
    pub col: Vec<usize>,
    /// Value of each stored entry.
    pub val: Vec<f64>,
}

impl SymmetricCsr {
    /// Build from (row, col, value) triplets of the lower or upper triangle or both; entries
    /// off the diagonal are mirrored, duplicates are summed.
    pub fn from_triplets(n: usize, triplets: &[(usize, usize, f64)]) -> SymmetricCsr {
        let mut rows: Vec<BTreeMap<usize, f64>> = vec![BTreeMap::new(); n];
        for &(i, j, v) in triplets {
            *rows[i].entry(j).or_insert(0.0) += v;
            if i != j {
                *rows[j].entry(i).or_insert(0.0) += v;
            }
        }
        let mut m = SymmetricCsr {
            n,
            row_start: vec![0],
            col: Vec::new(),
            val: Vec::new(),
        };
        for row in rows {
            for (j, v) in row {
                m.col.push(j);
                m.val.push(v);
            }
            m.row_start.push(m.col.len());
        }
        m
    }

    /// y = A x, for vectors of `DVec3` (the same scalar matrix on each axis).
    #[allow(clippy::needless_range_loop)] // row index drives the CSR offsets
    pub fn mul_vec3(&self, x: &[DVec3], y: &mut [DVec3]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.n) {
            let mut acc = DVec3::ZERO;
            for k in self.row_start[i]..self.row_start[i + 1] {
                acc += self.val[k] * x[self.col[k]];
            }
            *yi = acc;
        }
    }

    /// The quadratic form Σ A_ij (x_i · y_j).
    pub fn bilinear(&self, x: &[DVec3], y: &[DVec3]) -> f64 {
        let mut sum = 0.0;
        for (i, xi) in x.iter().enumerate().take(self.n) {
            for k in self.row_start[i]..self.row_start[i + 1] {
                sum += self.val[k] * xi.dot(y[self.col[k]]);
            }
        }
        sum
    }

    /// Row sums (the lumped mass of each node for a mass matrix).
    pub fn row_sums(&self) -> Vec<f64> {
        (0..self.n)
            .map(|i| {
                self.val[self.row_start[i]..self.row_start[i + 1]]
                    .iter()
                    .sum()
            })
            .collect()
    }

    /// Entry (i, j), 0 when not stored.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let cols = &self.col[self.row_start[i]..self.row_start[i + 1]];
        match cols.binary_search(&j) {
            Ok(k) => self.val[self.row_start[i] + k],
            Err(_) => 0.0,
        }
    }
}

/// Why a matrix could not be factored.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the matrix is not positive definite: pivot {pivot} of row {row} is ≤ 0")]
pub struct NotPositiveDefinite {
    /// Original row index at which elimination met the bad pivot.
    pub row: usize,
    /// The pivot value.
    pub pivot: f64,
}

/// LDLᵀ factor of P A Pᵀ, with P a minimum-degree permutation.
///
/// The strictly lower factor L is stored twice, by rows (forward substitution) and by
/// columns (back substitution), so that both substitutions accumulate each unknown in
/// registers and one solve makes two passes over the unknowns: gather and forward, then
/// back substitution, scaling by D⁻¹ and scatter.
#[derive(Debug, Clone)]
pub struct Ldlt {
    /// `perm[k]` = original index eliminated k-th.
    perm: Vec<u32>,
    /// Row k of L (columns < k) is `by_row[row_start[k]..row_start[k + 1]]`.
    row_start: Vec<u32>,
    /// Entries of L by rows: (column, value).
    by_row: Vec<FactorEntry>,
    /// Column k of L (rows > k) is `by_col[col_start[k]..col_start[k + 1]]`.
    col_start: Vec<u32>,
    /// Entries of L by columns: (row, value).
    by_col: Vec<FactorEntry>,
    /// 1 / D_kk.
    inv_diag: Vec<f64>,
    /// The lanes of the substitutions (only a path the CPU supports: [`Ldlt::set_simd_path`]).
    simd: SimdPath,
}

/// One unknown's three axes padded to four f64 (32-byte aligned): an entry of the solve's
/// work space, which an AVX register loads whole.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C, align(32))]
pub struct WorkNode([f64; 4]);

impl WorkNode {
    #[inline(always)]
    fn get(self) -> DVec3 {
        DVec3::new(self.0[0], self.0[1], self.0[2])
    }

    #[inline(always)]
    fn set(v: DVec3) -> WorkNode {
        WorkNode([v.x, v.y, v.z, 0.0])
    }
}

impl Ldlt {
    /// Factor a symmetric positive definite matrix.
    pub fn factor(a: &SymmetricCsr) -> Result<Ldlt, NotPositiveDefinite> {
        let n = a.n;
        let perm = minimum_degree_order(a);
        let mut position = vec![0; n];
        for (k, &p) in perm.iter().enumerate() {
            position[p] = k;
        }
        // Lower triangle of P A Pᵀ by columns, then right-looking elimination.
        let mut cols: Vec<BTreeMap<usize, f64>> = vec![BTreeMap::new(); n];
        let mut diag = vec![0.0; n];
        for i in 0..n {
            for k in a.row_start[i]..a.row_start[i + 1] {
                let (pi, pj) = (position[i], position[a.col[k]]);
                if pi == pj {
                    diag[pi] += a.val[k];
                } else if pi > pj {
                    *cols[pj].entry(pi).or_insert(0.0) += a.val[k];
                }
            }
        }
        let mut inv_diag = vec![0.0; n];
        // (row, column, value) of L, in column order.
        let mut entries: Vec<FactorTriplet> = Vec::new();
        for k in 0..n {
            let d = diag[k];
            if d.is_nan() || d <= 0.0 {
                return Err(NotPositiveDefinite {
                    row: perm[k],
                    pivot: d,
                });
            }
            let column: Vec<(usize, f64)> = cols[k].iter().map(|(&i, &v)| (i, v / d)).collect();
            for (x, &(i, li)) in column.iter().enumerate() {
                diag[i] -= li * d * li;
                for &(j, lj) in &column[..x] {
                    // i > j: update entry (i, j) in column j.
                    *cols[j].entry(i).or_insert(0.0) -= li * d * lj;
                }
            }
            for (i, l) in column {
                entries.push((i, k, l));
            }
            inv_diag[k] = 1.0 / d;
        }
        let index = |i: usize| u32::try_from(i).expect("matrix order fits in u32");
        let compressed = |key: &dyn Fn(&FactorTriplet) -> (usize, usize)| {
            let mut sorted = entries.clone();
            sorted.sort_by_key(key);
            let mut start = vec![0u32; n + 1];
            for e in &sorted {
                start[key(e).0 + 1] += 1;
            }
            for k in 0..n {
                start[k + 1] += start[k];
            }
            let stored = sorted
                .iter()
                .map(|e| FactorEntry {
                    index: index(key(e).1),
                    val: e.2,
                })
                .collect::<Vec<_>>();
            (start, stored)
        };
        let (row_start, by_row) = compressed(&|e| (e.0, e.1));
        let (col_start, by_col) = compressed(&|e| (e.1, e.0));
        Ok(Ldlt {
            perm: perm.into_iter().map(index).collect(),
            row_start,
            by_row,
            col_start,
            by_col,
            inv_diag,
            simd: SimdPath::default_for_this_cpu(),
        })
    }

    /// The lanes of the substitutions ([`SimdPath::default_for_this_cpu`] unless set).
    pub fn simd_path(&self) -> SimdPath {
        self.simd
    }

    /// Run the substitutions in the lanes of `path` (the `avx2` paths: one AVX register per
    /// unknown; the others: scalar axes); an error if this CPU lacks its instructions.
    pub fn set_simd_path(&mut self, path: SimdPath) -> Result<(), SimdError> {
        self.simd = path.checked()?;
        Ok(())
    }

    /// A work space for the solves.
    pub fn work(&self) -> Vec<WorkNode> {
        vec![WorkNode::default(); self.order()]
    }

    /// Matrix order.
    pub fn order(&self) -> usize {
        self.perm.len()
    }

    /// Stored non-zeros of the strictly lower factor.
    pub fn factor_nonzeros(&self) -> usize {
        self.by_row.len()
    }

    /// Solve A x = b for the three axes at once: `b` is overwritten by x. `work` must have
    /// the matrix order ([`Ldlt::work`]); no allocation.
    pub fn solve_in_place(&self, b: &mut [DVec3], work: &mut [WorkNode]) {
        self.solve_in_place_then(b, work, |_, x| x);
    }

    /// Solve A x = b as [`Ldlt::solve_in_place`], storing `finish(i, x_i)` in `b[i]`
    /// (for example x plus a nodal field, without another pass over the nodes). `finish`
    /// is called once for every i below the matrix order and never with a larger i.
    #[inline]
    pub fn solve_in_place_then(
        &self,
        b: &mut [DVec3],
        work: &mut [WorkNode],
        mut finish: impl FnMut(usize, DVec3) -> DVec3,
    ) {
        let n = self.order();
        assert!(
            b.len() >= n && work.len() >= n,
            "vectors shorter than the matrix order"
        );
        let (b, work) = (&mut b[..n], &mut work[..n]);
        match self.simd {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `set_simd_path` admits these only on a CPU with AVX2.
            SimdPath::Avx2 | SimdPath::Avx2Fma => unsafe { self.substitute_avx2(b, work, finish) },
            _ => self.substitute(b, work, &mut finish),
        }
    }

    /// The substitutions on scalar axes; `b` and `work` have the matrix order.
    #[inline(always)]
    fn substitute(
        &self,
        b: &mut [DVec3],
        work: &mut [WorkNode],
        finish: &mut impl FnMut(usize, DVec3) -> DVec3,
    ) {
        let n = self.order();
        assert!(b.len() == n && work.len() == n);
        // SAFETY (all unchecked accesses below): `factor` builds `perm` as a permutation of
        // 0..n, `row_start`/`col_start` of length n + 1, non-decreasing, ending at the
        // lengths of `by_row`/`by_col`, and stores only entry indices < n; `inv_diag` has
        // length n; `b` and `work` have length n (asserted above).
        let w = |work: &[WorkNode], i: u32| unsafe { work.get_unchecked(i as usize).get() };
        // Forward substitution y = L⁻¹ P b by rows: row k uses y_j of columns j < k only.
        for k in 0..n {
            unsafe {
                let mut y = *b.get_unchecked(*self.perm.get_unchecked(k) as usize);
                let (s, e) = (
                    *self.row_start.get_unchecked(k) as usize,
                    *self.row_start.get_unchecked(k + 1) as usize,
                );
                match self.by_row.get_unchecked(s..e) {
                    // Most rows (chain nodes): none or one entry.
                    [] => {}
                    [only] => y -= only.val * w(work, only.index),
                    row => {
                        for entry in row {
                            y -= entry.val * w(work, entry.index);
                        }
                    }
                }
                *work.get_unchecked_mut(k) = WorkNode::set(y);
            }
        }
        // Back substitution x = L⁻ᵀ D⁻¹ y by columns, last first: column k uses x_i of rows
        // i > k only, all final. Then x_k goes to its original place.
        for k in (0..n).rev() {
            unsafe {
                let mut x = work.get_unchecked(k).get() * *self.inv_diag.get_unchecked(k);
                let (s, e) = (
                    *self.col_start.get_unchecked(k) as usize,
                    *self.col_start.get_unchecked(k + 1) as usize,
                );
                let column = self.by_col.get_unchecked(s..e);
                if let [first, second] = column {
                    // Most columns (a chain node's two neighbours): no loop.
                    x -= first.val * w(work, first.index) + second.val * w(work, second.index);
                } else {
                    for entry in column {
                        x -= entry.val * w(work, entry.index);
                    }
                }
                *work.get_unchecked_mut(k) = WorkNode::set(x);
                let p = *self.perm.get_unchecked(k) as usize;
                *b.get_unchecked_mut(p) = finish(p, x);
            }
        }
    }

    /// [`Ldlt::substitute`] with each unknown's axes in one AVX register: the same
    /// operations per axis in the same order, so the same bits.
    ///
    /// # Safety
    /// The CPU has AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn substitute_avx2(
        &self,
        b: &mut [DVec3],
        work: &mut [WorkNode],
        mut finish: impl FnMut(usize, DVec3) -> DVec3,
    ) {
        use std::arch::x86_64::*;
        let n = self.order();
        assert!(b.len() == n && work.len() == n);
        // SAFETY (all unchecked accesses below): as in `substitute`; the loads and stores
        // are of whole `WorkNode`s (four f64, 32-byte aligned).
        let w = |work: &[WorkNode], i: u32| unsafe {
            _mm256_load_pd(work.get_unchecked(i as usize).0.as_ptr())
        };
        let put = |work: &mut [WorkNode], k: usize, v: __m256d| unsafe {
            _mm256_store_pd(work.get_unchecked_mut(k).0.as_mut_ptr(), v)
        };
        let times = |val: f64, v: __m256d| _mm256_mul_pd(_mm256_set1_pd(val), v);
        for k in 0..n {
            unsafe {
                let bk = *b.get_unchecked(*self.perm.get_unchecked(k) as usize);
                let mut y = _mm256_set_pd(0.0, bk.z, bk.y, bk.x);
                let (s, e) = (
                    *self.row_start.get_unchecked(k) as usize,
                    *self.row_start.get_unchecked(k + 1) as usize,
                );
                for entry in self.by_row.get_unchecked(s..e) {
                    y = _mm256_sub_pd(y, times(entry.val, w(work, entry.index)));
                }
                put(work, k, y);
            }
        }
        for k in (0..n).rev() {
            unsafe {
                let inv_diag = *self.inv_diag.get_unchecked(k);
                let mut x = _mm256_mul_pd(w(work, k as u32), _mm256_set1_pd(inv_diag));
                let (s, e) = (
                    *self.col_start.get_unchecked(k) as usize,
                    *self.col_start.get_unchecked(k + 1) as usize,
                );
                let column = self.by_col.get_unchecked(s..e);
                if let [first, second] = column {
                    let sum = _mm256_add_pd(
                        times(first.val, w(work, first.index)),
                        times(second.val, w(work, second.index)),
                    );
                    x = _mm256_sub_pd(x, sum);
                } else {
                    for entry in column {
                        x = _mm256_sub_pd(x, times(entry.val, w(work, entry.index)));
                    }
                }
                put(work, k, x);
                let mut axes = [0.0; 4];
                _mm256_storeu_pd(axes.as_mut_ptr(), x);
                let p = *self.perm.get_unchecked(k) as usize;
                *b.get_unchecked_mut(p) = finish(p, DVec3::new(axes[0], axes[1], axes[2]));
            }
        }
    }
}

/// (row, column, value) of an entry of the strictly lower factor, permuted indices.
type FactorTriplet = (usize, usize, f64);

/// One stored entry of the strictly lower factor (permuted indices): the column of a row's
/// entry, or the row of a column's entry.
#[derive(Debug, Clone, Copy)]
struct FactorEntry {
    index: u32,
    val: f64,
}

/// Greedy minimum-degree elimination order of the matrix graph, on the explicit elimination
/// graph. Run once at set-up; O(n · fill) for the sail's graphs.
///
/// Ties are broken by a scrambled rank rather than by index: a tether's chain nodes are then
/// eliminated in a spread-out order, which gives a shallow elimination tree, so that the
/// substitutions of one solve are not one long chain of dependent operations (the fill is the
/// same O(n)).
fn minimum_degree_order(a: &SymmetricCsr) -> Vec<usize> {
    let n = a.n;
    let mut adj: Vec<BTreeSet<usize>> = (0..n)
        .map(|i| {
            a.col[a.row_start[i]..a.row_start[i + 1]]
                .iter()
                .copied()
                .filter(|&j| j != i)
                .collect()
        })
        .collect();
    let rank = |i: usize| {
        (i as u64)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .rotate_left(17)
    };
    let mut by_degree: BTreeSet<(usize, u64, usize)> =
        (0..n).map(|i| (adj[i].len(), rank(i), i)).collect();
    let mut order = Vec::with_capacity(n);
    while let Some((_, _, v)) = by_degree.pop_first() {
        order.push(v);
        let neighbours: Vec<usize> = adj[v].iter().copied().collect();
        for &u in &neighbours {
            by_degree.remove(&(adj[u].len(), rank(u), u));
            adj[u].remove(&v);
        }
        for (x, &u) in neighbours.iter().enumerate() {
            for &w in &neighbours[x + 1..] {
                adj[u].insert(w);
                adj[w].insert(u);
            }
        }
        for &u in &neighbours {
            by_degree.insert((adj[u].len(), rank(u), u));
        }
        adj[v].clear();
    }
    order
}
