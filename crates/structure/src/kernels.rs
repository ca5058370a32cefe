//! Dense vector kernels shared by the eigensolver and the dynamics stage.

/// Dot product a·b with eight independent partial sums, written so that the compiler packs them into two
/// 4-wide vectors (a plain `sum()` is one serial chain of additions, which it may not reorder). Extra
/// entries of the longer slice are ignored.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    const L: usize = 8;
    let mut acc = [0.0; L];
    let (ca, cb) = (a.chunks_exact(L), b.chunks_exact(L));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for lane in 0..L {
            acc[lane] += x[lane] * y[lane];
        }
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}
