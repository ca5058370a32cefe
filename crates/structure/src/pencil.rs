//! K + sM and M of the eigenproblem on one compressed-column pattern, built from the assembly's
//! triplets in one counting sort.
//!
//! Written here rather than with faer's `SparseColMat::try_new_from_triplets` (twice, for M and for
//! K + sM) because that general conversion was 20 M of the 157 M instructions of a 30-mode solve of
//! RV-1 at 20 elements per metre (callgrind): both matrices share the pattern of the element
//! connectivity, so one sort serves both.
//!
//! K + sM is summed exactly as faer sums it (the same unstable sort of each column's triplets, then
//! the duplicates in that order): its rounding moves the low eigenvalues by up to about ε λ_max
//! (`assembly::ROUNDING_SHARE_OF_FIRST_EIGENVALUE`), so summing its duplicates in another order alone
//! moved RV-1's frequencies by 2.5e-6 relative at 20 elements per metre and 1.3e-5 on rv1-flight at
//! 40 (measured). M's duplicates are summed in the same order, which moves M by round-off only.
//!
//! M v, once per Lanczos step, runs over M stored by diagonals ([`BandedMatrix`]): the assembly numbers
//! each body's DOFs node after node, so M's entries lie on a few diagonals (|i − j| ≤ 3 for Hermite
//! beams) plus the few couplings of rigid connections and chord kinematics. Summed diagonal after
//! diagonal, M v changes in the last bits only (round-off of M, relative ε, moves the eigenvalues
//! by relative ε too, unlike the rounding of K + sM).

use crate::assembly::Triplets;

/// Symmetric K + sM and M on their common pattern, both triangles stored, rows sorted within each
/// column (the layout of a faer `SparseColMat`).
pub(crate) struct Pencil {
    /// Order n.
    n: usize,
    /// Column j's entries are `col_ptr[j] .. col_ptr[j + 1]` (length n + 1).
    col_ptr: Vec<usize>,
    /// Row of each entry, increasing within a column.
    row_idx: Vec<usize>,
    /// The value of K + sM at each entry.
    shifted: Vec<f64>,
    /// M by diagonals.
    mass: BandedMatrix,
}

impl Pencil {
    /// K + `shift` M and M from their triplets (duplicates summed).
    pub(crate) fn new(n: usize, stiffness: &Triplets, mass: &Triplets, shift: f64) -> Pencil {
        let all = || stiffness.iter().chain(mass.iter());
        let n_k = stiffness.len();
        // Looked up in the two lists, not gathered into one more vector: that made the sort 3 M
        // instructions shorter but raised the system time of a solve from 0.25–0.5 ms to 3–3.75 ms
        // (page faults of one more large buffer per solve; measured in interleaved 40-run batches).
        let row = |t: usize| {
            if t < n_k {
                stiffness[t].0
            } else {
                mass[t - n_k].0
            }
        };
        // Bucket the triplets' indices by column, in the order given.
        let mut start = vec![0usize; n + 1];
        for &(_, j, _) in all() {
            start[j + 1] += 1;
        }
        for j in 0..n {
            start[j + 1] += start[j];
        }
        let mut next = start.clone();
        let mut bucket = vec![0u64; start[n]];
        for (t, &(i, j, _)) in all().enumerate() {
            bucket[next[j]] = sort_key(i, t);
            next[j] += 1;
        }
        // Sort each column by row in faer's order of duplicates ([`sort_as_faer`]), and sum equal rows
        // into one entry in that order.
        let mut col_ptr = Vec::with_capacity(n + 1);
        // Room for every triplet, so that no push reallocates (with growing vectors a solve took
        // 4.25–4.5 ms of system time against 0.25–0.5 ms, measured in 40-run batches).
        let room = start[n];
        let (mut row_idx, mut shifted, mut m) = (
            Vec::with_capacity(room),
            Vec::with_capacity(room),
            Vec::with_capacity(room),
        );
        col_ptr.push(0);
        for j in 0..n {
            let column = &mut bucket[start[j]..start[j + 1]];
            sort_as_faer(column, row);
            for &key in column.iter() {
                let (r, t) = ((key >> 32) as usize, (key & INDEX_BITS) as usize);
                if row_idx.len() == col_ptr[j] || row_idx.last() != Some(&r) {
                    row_idx.push(r);
                    shifted.push(0.0);
                    m.push(0.0);
                }
                let e = row_idx.len() - 1;
                if t < n_k {
                    shifted[e] += stiffness[t].2;
                } else {
                    let v = mass[t - n_k].2;
                    shifted[e] += shift * v;
                    m[e] += v;
                }
            }
            col_ptr.push(row_idx.len());
        }
        let mass = BandedMatrix::new(n, &col_ptr, &row_idx, &m);
        Pencil {
            n,
            col_ptr,
            row_idx,
            shifted,
            mass,
        }
    }

    /// Order n.
    pub(crate) fn n(&self) -> usize {
        self.n
    }

    /// (column pointers, row indices) of the pattern.
    pub(crate) fn pattern(&self) -> (&[usize], &[usize]) {
        (&self.col_ptr, &self.row_idx)
    }

    /// The values of K + sM on the pattern.
    pub(crate) fn shifted(&self) -> &[f64] {
        &self.shifted
    }

    /// `out = M v`.
    pub(crate) fn mass_times(&self, v: &[f64], out: &mut [f64]) {
        self.mass.times(v, out);
    }
}

/// The low half of a [`sort_key`]: the triplet's index.
const INDEX_BITS: u64 = (1 << 32) - 1;

/// Triplet `t` in row `row` as one integer ordered by row, then by index. Rows and indices below 2³²:
/// 2³² triplets would take 96 GiB.
fn sort_key(row: usize, t: usize) -> u64 {
    ((row as u64) << 32) | t as u64
}

/// Sorts a column's [`sort_key`]s into the order faer gives its triplet indices: `sort_unstable_by_key`
/// on the row. The standard library sorts up to 20 elements by insertion, which keeps equal rows in
/// the order given, and so does sorting the keys (row, index) in full, without looking the rows up
/// (the look-ups made the sort 6.5 M of 137 M instructions of a 30-mode solve of RV-1 at 20 elements
/// per metre, callgrind). Longer columns (at the DOFs that rigid connections share) take faer's sort
/// itself. Equal bits matter here: see the module's note.
fn sort_as_faer(column: &mut [u64], row: impl Fn(usize) -> usize) {
    const INSERTION_SORT_MAX: usize = 20;
    if column.len() <= INSERTION_SORT_MAX {
        column.sort_unstable();
        return;
    }
    let mut indices: Vec<usize> = column.iter().map(|&k| (k & INDEX_BITS) as usize).collect();
    indices.sort_unstable_by_key(|&t| row(t));
    for (k, t) in column.iter_mut().zip(indices) {
        *k = sort_key(row(t), t);
    }
}

/// A square sparse matrix held by its well-filled diagonals, each as a dense vector over the rows,
/// and the entries off them as a row-sorted list.
///
/// Written here rather than multiplying in compressed columns: one gather per entry with its index
/// load and bounds check took 10 instructions per entry (M v was 18.3 M of the 137 M instructions of
/// a 30-mode solve of RV-1 at 20 elements per metre, callgrind), where a diagonal is one vectorized
/// multiply–add per four rows.
struct BandedMatrix {
    /// Offset d = j − i of each stored diagonal.
    offsets: Vec<usize>,
    /// Whether the diagonal lies above (j = i + d) or below (j = i − d) the main one.
    above: Vec<bool>,
    /// Diagonal k's entry of row i at `diagonals[k * n + i]` (0 where the matrix has none).
    diagonals: Vec<f64>,
    /// The other nonzero entries (row, column, value), by row.
    rest: Vec<(usize, usize, f64)>,
}

impl BandedMatrix {
    /// A diagonal is stored when it holds at least this share of n nonzeros: then its dense
    /// multiply (a quarter of an instruction per row, vectorized) costs less than the sparse
    /// entries' ~10 instructions each would.
    const FILL_SHARE: f64 = 1.0 / 16.0;

    /// From compressed columns of a square n × n matrix (zeros are dropped).
    fn new(n: usize, col_ptr: &[usize], row_idx: &[usize], values: &[f64]) -> BandedMatrix {
        // Diagonal j − i is at index n − 1 + j − i.
        let mut count = vec![0usize; 2 * n.max(1) - 1];
        for (j, range) in col_ptr.windows(2).enumerate() {
            for e in range[0]..range[1] {
                if values[e] != 0.0 {
                    count[n - 1 + j - row_idx[e]] += 1;
                }
            }
        }
        let mut slot = vec![usize::MAX; count.len()];
        let (mut offsets, mut above) = (Vec::new(), Vec::new());
        // the main diagonal first: `times` starts from it
        let order = std::iter::once(n - 1).chain((0..count.len()).filter(|&k| k != n - 1));
        for k in order {
            if count[k] > 0 && count[k] as f64 >= Self::FILL_SHARE * n as f64 {
                slot[k] = offsets.len();
                offsets.push(k.abs_diff(n - 1));
                above.push(k >= n - 1);
            }
        }
        let mut diagonals = vec![0.0; offsets.len() * n];
        let mut rest = Vec::new();
        for (j, range) in col_ptr.windows(2).enumerate() {
            for e in range[0]..range[1] {
                let (i, v) = (row_idx[e], values[e]);
                if v != 0.0 {
                    match slot[n - 1 + j - i] {
                        usize::MAX => rest.push((i, j, v)),
                        k => diagonals[k * n + i] = v,
                    }
                }
            }
        }
        rest.sort_by_key(|&(i, j, _)| (i, j));
        BandedMatrix {
            offsets,
            above,
            diagonals,
            rest,
        }
    }

    /// `out = A v` (lengths n).
    fn times(&self, v: &[f64], out: &mut [f64]) {
        let n = out.len();
        // The main diagonal, stored first when M has one, sets `out`.
        let has_main = self.offsets.first() == Some(&0);
        if has_main {
            out.iter_mut()
                .zip(&self.diagonals[..n])
                .zip(v)
                .for_each(|((o, a), x)| *o = a * x);
        } else {
            out.fill(0.0);
        }
        for ((&d, &above), diagonal) in self
            .offsets
            .iter()
            .zip(&self.above)
            .zip(self.diagonals.chunks_exact(n))
            .skip(usize::from(has_main))
        {
            // rows i with i ± d inside 0..n, and the matching slice of v
            let (rows, a, x) = if above {
                (0..n - d, &diagonal[..n - d], &v[d..])
            } else {
                (d..n, &diagonal[d..], &v[..n - d])
            };
            out[rows]
                .iter_mut()
                .zip(a)
                .zip(x)
                .for_each(|((o, a), x)| *o += a * x);
        }
        for &(i, j, a) in &self.rest {
            out[i] += a * v[j];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pattern merges duplicates and sorts rows; K + sM and M v equal the dense sums.
    #[test]
    fn one_pattern_holds_both_matrices_with_duplicates_summed() {
        let k: Triplets = vec![
            (1, 0, 2.0),
            (0, 0, 1.0),
            (0, 1, 2.0),
            (0, 0, 3.0),
            (2, 2, 5.0),
        ];
        let m: Triplets = vec![
            (2, 2, 1.0),
            (0, 0, 0.5),
            (1, 1, 4.0),
            (0, 2, 0.25),
            (2, 0, 0.25),
        ];
        let pencil = Pencil::new(3, &k, &m, 2.0);
        let (col_ptr, row_idx) = pencil.pattern();
        assert_eq!(col_ptr, [0, 3, 5, 7]);
        assert_eq!(row_idx, [0, 1, 2, 0, 1, 0, 2]);
        assert_eq!(pencil.shifted(), [5.0, 2.0, 0.5, 2.0, 8.0, 0.5, 7.0]);
        let mut out = [0.0; 3];
        pencil.mass_times(&[1.0, 2.0, 4.0], &mut out);
        assert_eq!(out, [0.5 + 1.0, 8.0, 0.25 + 4.0]);
    }
}
