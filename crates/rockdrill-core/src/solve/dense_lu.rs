//! A dense LU factorisation (partial pivoting) of fixed size (the dense part of the Newton
//! solver, `newton_lu.rs`).
//!
//! Why our own: diffsol's nalgebra LU works on dynamically sized views, and for our 14 x 14
//! Newton matrix its triangular solves cost about 0.2 us each, a fifth of the whole run (one
//! solve per Newton iteration). With the size known at compile time the same algorithm
//! (Doolittle, row pivoting, as in LAPACK's getrf/getrs) runs on plain arrays the compiler
//! unrolls. It is checked against diffsol's own LU in the tests below.

/// LU of an `N x N` matrix, `L` (unit diagonal) and `U` stored together by columns
/// (`lu[j][i]` is entry `(i, j)`): every inner loop below then runs down one contiguous column
/// and its updates are independent of each other (no long chain of dependent additions).
pub struct FixedLu<const N: usize> {
    lu: [[f64; N]; N],
    /// `1 / U(k, k)`: the back substitution multiplies by it, so no division (a long-latency
    /// instruction) sits on its chain of dependent steps.
    inv_diag: [f64; N],
    /// Row `k` was swapped with row `pivot[k] >= k` at step `k`.
    pivot: [usize; N],
    singular: bool,
}

impl<const N: usize> Default for FixedLu<N> {
    fn default() -> Self {
        Self { lu: [[0.0; N]; N], inv_diag: [0.0; N], pivot: [0; N], singular: true }
    }
}

impl<const N: usize> FixedLu<N> {
    /// Factorises the matrix with entries `a(i, j)`, replacing the stored factors.
    pub fn factor(&mut self, a: impl Fn(usize, usize) -> f64) {
        for (j, col) in self.lu.iter_mut().enumerate() {
            for (i, v) in col.iter_mut().enumerate() {
                *v = a(i, j);
            }
        }
        self.singular = false;
        for k in 0..N {
            let col_k = &self.lu[k];
            let p = (k..N).max_by(|&i, &j| col_k[i].abs().total_cmp(&col_k[j].abs())).unwrap_or(k);
            self.pivot[k] = p;
            if p != k {
                for col in self.lu.iter_mut() {
                    col.swap(k, p);
                }
            }
            let d = self.lu[k][k];
            if d == 0.0 || !d.is_finite() {
                self.singular = true;
                return;
            }
            let inv = 1.0 / d;
            self.inv_diag[k] = inv;
            for l in &mut self.lu[k][k + 1..] {
                *l *= inv;
            }
            let (left, right) = self.lu.split_at_mut(k + 1);
            let col_k = &left[k];
            for col in right.iter_mut() {
                let u = col[k];
                if u != 0.0 {
                    for i in k + 1..N {
                        col[i] -= col_k[i] * u;
                    }
                }
            }
        }
    }

    /// Solves `A x = b` in place; false if `A` was singular.
    pub fn solve(&self, b: &mut [f64]) -> bool {
        if self.singular || b.len() != N {
            return false;
        }
        // on an array of known length the loops below have no bounds checks and vectorise
        let mut x = [0.0; N];
        x.copy_from_slice(b);
        for k in 0..N {
            x.swap(k, self.pivot[k].min(N - 1));
        }
        for j in 0..N {
            let xj = x[j];
            let col = &self.lu[j];
            for i in j + 1..N {
                x[i] -= col[i] * xj;
            }
        }
        for j in (0..N).rev() {
            let col = &self.lu[j];
            let xj = x[j] * self.inv_diag[j];
            x[j] = xj;
            for i in 0..j {
                x[i] -= col[i] * xj;
            }
        }
        b.copy_from_slice(&x);
        true
    }

    /// Solves `A^T x = b` in place: `U^T z = b`, `L^T w = z`, then the row swaps undone.
    pub fn solve_transpose(&self, b: &mut [f64]) -> bool {
        if self.singular || b.len() != N {
            return false;
        }
        for i in 0..N {
            let col = &self.lu[i];
            let s: f64 = (0..i).map(|j| col[j] * b[j]).sum();
            b[i] = (b[i] - s) * self.inv_diag[i];
        }
        for i in (0..N).rev() {
            let col = &self.lu[i];
            let s: f64 = (i + 1..N).map(|j| col[j] * b[j]).sum();
            b[i] -= s;
        }
        for k in (0..N).rev() {
            b.swap(k, self.pivot[k]);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fixed pseudo-random matrix that needs pivoting (small leading entries).
    fn matrix() -> [[f64; 6]; 6] {
        let mut a = [[0.0; 6]; 6];
        let mut s = 12345u64;
        for row in a.iter_mut() {
            for v in row.iter_mut() {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                *v = ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5;
            }
        }
        a[0][0] = 1e-12;
        a
    }

    fn times(a: &[[f64; 6]; 6], x: &[f64], transpose: bool) -> Vec<f64> {
        (0..6).map(|i| (0..6).map(|j| if transpose { a[j][i] } else { a[i][j] } * x[j]).sum()).collect()
    }

    #[test]
    fn solves_and_transposed_solves_reproduce_the_right_hand_side() {
        let a = matrix();
        let mut lu = FixedLu::<6>::default();
        lu.factor(|i, j| a[i][j]);
        let x_true = [1.0, -2.0, 3.0, 0.5, -0.25, 4.0];
        for transpose in [false, true] {
            let mut b = times(&a, &x_true, transpose);
            assert!(if transpose { lu.solve_transpose(&mut b) } else { lu.solve(&mut b) });
            for (x, t) in b.iter().zip(&x_true) {
                assert!((x - t).abs() < 1e-10, "transpose {transpose}: {x} vs {t}");
            }
        }
    }

    #[test]
    fn agrees_with_nalgebra_lu() {
        let a = matrix();
        let na = nalgebra::DMatrix::from_fn(6, 6, |i, j| a[i][j]);
        let b = [0.3, 1.0, -1.0, 2.0, 0.0, -0.7];
        let want = na.lu().solve(&nalgebra::DVector::from_column_slice(&b)).unwrap();
        let mut lu = FixedLu::<6>::default();
        lu.factor(|i, j| a[i][j]);
        let mut x = b;
        assert!(lu.solve(&mut x));
        for (x, w) in x.iter().zip(want.iter()) {
            assert!((x - w).abs() < 1e-12 * (1.0 + w.abs()), "{x} vs {w}");
        }
    }

    #[test]
    fn a_singular_matrix_is_reported_not_divided_by() {
        let mut lu = FixedLu::<3>::default();
        lu.factor(|i, _| if i == 2 { 0.0 } else { 1.0 });
        let mut b = [1.0, 2.0, 3.0];
        assert!(!lu.solve(&mut b));
    }
}
