//! A reference for `c (sI − A)⁻¹ b + d`, more accurate than any one solve in floating point: Gaussian
//! elimination with partial pivoting of the dense `sI − A`, then three steps of iterative refinement
//! whose residuals `b − (sI − A)x`, and the final `c·x + d`, are compensated dot products (Ogita, Rump
//! and Oishi 2005, *Accurate sum and dot product*, SIAM J. Sci. Comput. 26, algorithm Dot2: as if
//! computed in twice the working precision). Refinement with such residuals converges to the solution
//! rounded once when ε·κ(sI − A) ≪ 1 (Higham 2002, *Accuracy and Stability of Numerical Algorithms*,
//! §12.1), whatever the scaling of A. Slow (O(n³) per frequency): for tests only.

use clusterflex::lti::Complex64;

/// `s = a + b` with its rounding error (Knuth's TwoSum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let b_virtual = s - a;
    (s, (a - (s - b_virtual)) + (b - b_virtual))
}

/// `Σ x_i y_i` as if in twice the working precision (Dot2).
fn compensated_dot(pairs: impl Iterator<Item = (f64, f64)>) -> f64 {
    let (mut sum, mut correction) = (0.0, 0.0);
    for (x, y) in pairs {
        let product = x * y;
        let product_error = x.mul_add(y, -product);
        let (next, sum_error) = two_sum(sum, product);
        sum = next;
        correction += sum_error + product_error;
    }
    sum + correction
}

/// Solves `m x = rhs` in place (`m` row-major n×n, overwritten by its LU factors), or None at an
/// exactly zero pivot.
fn solve(m: &mut [Complex64], n: usize, rhs: &mut [Complex64]) -> Option<()> {
    for k in 0..n {
        let pivot = (k..n).max_by(|&x, &y| m[x * n + k].norm().total_cmp(&m[y * n + k].norm()))?;
        if m[pivot * n + k].norm() == 0.0 {
            return None;
        }
        for col in 0..n {
            m.swap(k * n + col, pivot * n + col);
        }
        rhs.swap(k, pivot);
        for row in k + 1..n {
            let factor = m[row * n + k] / m[k * n + k];
            for col in k + 1..n {
                let above = m[k * n + col];
                m[row * n + col] -= factor * above;
            }
            let above = rhs[k];
            rhs[row] -= factor * above;
        }
    }
    for row in (0..n).rev() {
        let known: Complex64 = (row + 1..n).map(|col| m[row * n + col] * rhs[col]).sum();
        rhs[row] = (rhs[row] - known) / m[row * n + row];
    }
    Some(())
}

/// `c (sI − a)⁻¹ b + d` for `a` row-major n×n, b and c of length n, refined as the module says.
pub fn refined_transfer(
    a: &[f64],
    b: &[f64],
    c: &[f64],
    d: f64,
    s: Complex64,
) -> Option<Complex64> {
    let n = b.len();
    let shifted = || -> Vec<Complex64> {
        (0..n * n)
            .map(|idx| {
                let diagonal = if idx / n == idx % n {
                    s
                } else {
                    Complex64::new(0.0, 0.0)
                };
                diagonal - a[idx]
            })
            .collect()
    };
    let mut x: Vec<Complex64> = b.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    solve(&mut shifted(), n, &mut x)?;
    for _ in 0..3 {
        // r = b − s x + A x, real and imaginary parts apart (A, b real)
        let mut residual: Vec<Complex64> = (0..n)
            .map(|row| {
                let a_row = &a[row * n..(row + 1) * n];
                let re = a_row.iter().zip(&x).map(|(&a_ij, x_j)| (a_ij, x_j.re));
                let im = a_row.iter().zip(&x).map(|(&a_ij, x_j)| (a_ij, x_j.im));
                let (x_re, x_im) = (x[row].re, x[row].im);
                Complex64::new(
                    compensated_dot(re.chain([(b[row], 1.0), (-s.re, x_re), (s.im, x_im)])),
                    compensated_dot(im.chain([(-s.re, x_im), (-s.im, x_re)])),
                )
            })
            .collect();
        solve(&mut shifted(), n, &mut residual)?;
        x.iter_mut()
            .zip(&residual)
            .for_each(|(x_i, r_i)| *x_i += r_i);
    }
    let re = compensated_dot(
        c.iter()
            .zip(&x)
            .map(|(&c_i, x_i)| (c_i, x_i.re))
            .chain([(d, 1.0)]),
    );
    let im = compensated_dot(c.iter().zip(&x).map(|(&c_i, x_i)| (c_i, x_i.im)));
    Some(Complex64::new(re, im))
}
