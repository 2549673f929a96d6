//! diffsol's linear solver for the Newton matrix `A = I - c J`: the kinematic rows
//! (`sparsity::KINEMATIC`: `x' = v`, `y' = w`, `V_oil' = Q`) are eliminated exactly first, and
//! only the 10 x 10 rest is factorised densely, with partial pivoting ([`FixedLu`]).
//!
//! A kinematic row `i` reads one state `j`: in `A` it is 1 on the diagonal and `a_ij` beside it,
//! so `x_i = b_i - a_ij x_j`. Putting that into the other rows leaves the Schur complement
//! `S = A_rr - A_rk R` (`R` has the one entry `a_ij` per kinematic row), which differs from
//! `A_rr` only in the partner columns. In a micro benchmark a 10 x 10 factorisation took 0.37 of
//! the 14 x 14 one's time and a solve 0.64 (the solves are bound by their chain of dependent
//! steps more than by their flops). Should a matrix lack that structure (a row not exactly so), the whole
//! matrix is factorised instead, so the answer never depends on the structure being declared
//! right.

use super::dense_lu::FixedLu;
use crate::model::N_STATES;
use crate::sparsity::{KINEMATIC, N_KINEMATIC, N_REST, REST};
use diffsol::{LaError, LaLinearOp as LinearOp, Matrix, MatrixCommon, NalgebraContext, NalgebraMat, NalgebraVec};
use diffsol_la::LinearSolver;

type M = NalgebraMat<f64>;

pub struct NewtonLu {
    matrix: Option<M>,
    /// `a_ij` of each kinematic row `i` at its partner column `j`.
    beside: [f64; N_KINEMATIC],
    /// `a_ri` for the rest rows `r`: how each rest row reads each kinematic state.
    coupling: [[f64; N_REST]; N_KINEMATIC],
    reduced: FixedLu<N_REST>,
    /// Set when the last matrix did not have the kinematic structure.
    full: Option<Box<FixedLu<N_STATES>>>,
}

impl Default for NewtonLu {
    fn default() -> Self {
        Self { matrix: None, beside: [0.0; N_KINEMATIC], coupling: [[0.0; N_REST]; N_KINEMATIC], reduced: FixedLu::default(), full: None }
    }
}

/// A matrix by columns: `cols[j][i]` is entry `(i, j)`.
pub type Columns = [[f64; N_STATES]; N_STATES];

/// Whether row `i` is 1 on the diagonal and zero off it except at column `j`.
fn is_kinematic(cols: &Columns, i: usize, j: usize) -> bool {
    cols.iter().enumerate().all(|(k, col)| match k {
        _ if k == i => col[i] == 1.0,
        _ if k == j => true,
        _ => col[i] == 0.0,
    })
}

impl NewtonLu {
    /// Factorises the matrix given by its columns.
    pub fn factor(&mut self, cols: &Columns) {
        if !KINEMATIC.iter().all(|&(i, j)| is_kinematic(cols, i, j)) {
            let mut full = self.full.take().unwrap_or_default();
            full.factor(|i, j| cols[j][i]);
            self.full = Some(full);
            return;
        }
        self.full = None;
        // the rest block, then the Schur correction of the partner columns
        let mut rest = [[0.0; N_REST]; N_REST];
        for (s, &l) in REST.iter().enumerate() {
            for (r, &k) in REST.iter().enumerate() {
                rest[s][r] = cols[l][k];
            }
        }
        for (t, &(i, j)) in KINEMATIC.iter().enumerate() {
            let beside = cols[j][i];
            self.beside[t] = beside;
            let s = REST.iter().position(|&k| k == j).expect("a partner is a rest row");
            for (r, &k) in REST.iter().enumerate() {
                self.coupling[t][r] = cols[i][k];
                rest[s][r] -= cols[i][k] * beside;
            }
        }
        self.reduced.factor(|r, s| rest[s][r]);
    }

    /// Solves `A x = b` in place; false if `A` was singular.
    pub fn solve(&self, b: &mut [f64]) -> bool {
        self.solve_either(b, false)
    }

    /// Solves `A^T y = b` in place; false if `A` was singular.
    pub fn solve_transpose(&self, b: &mut [f64]) -> bool {
        self.solve_either(b, true)
    }

    fn solve_either(&self, b: &mut [f64], transpose: bool) -> bool {
        match &self.full {
            Some(full) if transpose => full.solve_transpose(b),
            Some(full) => full.solve(b),
            None if b.len() != N_STATES => false,
            None if transpose => self.solve_reduced_transpose(b),
            None => self.solve_reduced(b),
        }
    }

    fn solve_reduced(&self, b: &mut [f64]) -> bool {
        let mut z = REST.map(|k| b[k]);
        for (t, &(i, _)) in KINEMATIC.iter().enumerate() {
            let bi = b[i];
            for (zr, c) in z.iter_mut().zip(&self.coupling[t]) {
                *zr -= c * bi;
            }
        }
        if !self.reduced.solve(&mut z) {
            return false;
        }
        for (&k, zk) in REST.iter().zip(z) {
            b[k] = zk;
        }
        for (t, &(i, j)) in KINEMATIC.iter().enumerate() {
            b[i] -= self.beside[t] * b[j];
        }
        true
    }

    /// `S^T y_r = b_r - R^T b_k`, then `y_k = b_k - A_rk^T y_r`.
    fn solve_reduced_transpose(&self, b: &mut [f64]) -> bool {
        let mut z = REST.map(|k| b[k]);
        for (t, &(i, j)) in KINEMATIC.iter().enumerate() {
            let r = REST.iter().position(|&k| k == j).expect("a partner is a rest row");
            z[r] -= self.beside[t] * b[i];
        }
        if !self.reduced.solve_transpose(&mut z) {
            return false;
        }
        for (t, &(i, _)) in KINEMATIC.iter().enumerate() {
            b[i] -= self.coupling[t].iter().zip(&z).map(|(c, zr)| c * zr).sum::<f64>();
        }
        for (&k, zk) in REST.iter().zip(z) {
            b[k] = zk;
        }
        true
    }
}

fn failed() -> LaError {
    LaError::Other("LU solve failed: the Newton matrix is singular".into())
}

impl LinearSolver<M> for NewtonLu {
    fn set_linearisation<C: LinearOp<V = NalgebraVec<f64>, T = f64, M = M, C = NalgebraContext>>(&mut self, op: &C) {
        let mut a = self.matrix.take().expect("set_sparsity is called before set_linearisation");
        op.matrix_inplace(&mut a);
        let mut cols = [[0.0; N_STATES]; N_STATES];
        for (col, src) in cols.iter_mut().zip(a.inner().as_slice().chunks_exact(N_STATES)) {
            col.copy_from_slice(src);
        }
        self.factor(&cols);
        self.matrix = Some(a);
    }

    fn set_sparsity<C: LinearOp<V = NalgebraVec<f64>, T = f64, M = M, C = NalgebraContext>>(&mut self, op: &C) {
        assert!(op.nrows() == N_STATES && op.ncols() == N_STATES, "NewtonLu given a {} x {} operator", op.nrows(), op.ncols());
        self.matrix = Some(M::new_from_sparsity(N_STATES, N_STATES, op.sparsity(), *op.context()));
    }

    fn solve_in_place(&self, b: &mut NalgebraVec<f64>) -> Result<(), LaError> {
        if self.solve(b.batch_as_mut_slice(0)) { Ok(()) } else { Err(failed()) }
    }

    fn solve_transpose_in_place(&self, b: &mut NalgebraVec<f64>) -> Result<(), LaError> {
        if self.solve_transpose(b.batch_as_mut_slice(0)) { Ok(()) } else { Err(failed()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pseudo-random 14 x 14 matrix with the kinematic rows' structure (or without, when
    /// `structured` is false), rest entries spread over orders of magnitude.
    fn matrix(seed: u64, structured: bool) -> [[f64; N_STATES]; N_STATES] {
        let mut s = seed;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut a = [[0.0; N_STATES]; N_STATES];
        for (i, row) in a.iter_mut().enumerate() {
            for v in row.iter_mut() {
                *v = next() * 10f64.powf(3.0 * next());
            }
            row[i] += 2.0;
        }
        if structured {
            for &(i, j) in &KINEMATIC {
                let beside = 50.0 * next();
                a[i] = [0.0; N_STATES];
                a[i][i] = 1.0;
                a[i][j] = beside;
            }
        }
        a
    }

    fn columns(rows: &[[f64; N_STATES]; N_STATES]) -> Columns {
        let mut c = [[0.0; N_STATES]; N_STATES];
        for (i, row) in rows.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                c[j][i] = *v;
            }
        }
        c
    }

    fn dense_solve(a: &[[f64; N_STATES]; N_STATES], b: &[f64], transpose: bool) -> Vec<f64> {
        let mut lu = FixedLu::<N_STATES>::default();
        lu.factor(|i, j| if transpose { a[j][i] } else { a[i][j] });
        let mut x = b.to_vec();
        assert!(lu.solve(&mut x));
        x
    }

    #[test]
    fn agrees_with_the_dense_lu_with_and_without_the_structure() {
        for seed in 1..40 {
            for structured in [true, false] {
                let a = matrix(seed, structured);
                let mut lu = NewtonLu::default();
                lu.factor(&columns(&a));
                assert_eq!(lu.full.is_none(), structured, "seed {seed}");
                let b: Vec<f64> = (0..N_STATES).map(|k| (k as f64 * 0.37).sin()).collect();
                for transpose in [false, true] {
                    let want = dense_solve(&a, &b, transpose);
                    let mut x = b.clone();
                    assert!(if transpose { lu.solve_transpose(&mut x) } else { lu.solve(&mut x) });
                    let scale = want.iter().fold(1.0f64, |m, w| m.max(w.abs()));
                    for (x, w) in x.iter().zip(&want) {
                        assert!((x - w).abs() < 1e-10 * scale, "seed {seed} structured {structured} transpose {transpose}: {x} vs {w}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_singular_rest_is_reported() {
        let mut a = matrix(7, true);
        a[REST[2]] = [0.0; N_STATES]; // a rest row of zeros
        let mut lu = NewtonLu::default();
        lu.factor(&columns(&a));
        let mut b = [1.0; N_STATES];
        assert!(!lu.solve(&mut b));
    }
}
