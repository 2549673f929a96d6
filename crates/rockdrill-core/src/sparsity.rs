//! The structure of the model's Jacobian: which states each right-hand side reads, and a
//! colouring of the columns such that columns of one colour never meet in a row. One dual pass
//! with a lane per colour then gives the whole Jacobian (13 lanes instead of 18); the reads tell
//! which column each lane's value in a row belongs to. A model test checks the reads against
//! the exact Jacobian in every mode. The same structure names the kinematic rows that the
//! Newton solver eliminates before its dense factorisation (`solve/newton_lu.rs`).

use crate::model::{N_STATES, PA, PB, PC1, PC2, PF, PR, PS, PT, QA, QB, QH, QL, V, VH, VL, W, X, Y};

/// Row `i`: the states `f_i` depends on (the balances of `model.rs`).
pub const READS: [&[usize]; N_STATES] = [
    /* X   */ &[V],
    /* V   */ &[X, V, PF, PR, PT], // pressures, fit shear, seal and clamping friction, rear stop
    /* Y   */ &[W],
    /* W   */ &[Y, W, PS, PF, PR, PC1, PC2, PT, PA, PB], // pressures, flow forces, land friction and clamping, cushions, stops (PF, PR: without passages)
    /* PS  */ &[X, Y, W, PS, PF, PR, PC1, PT, PA, PB, QH], // valve P edges, Qu1, stroke signal, spool displacement, relief, HP line
    /* PF  */ &[X, V, Y, PS, PF, PC1, PT, PA, QA], // passage (resistive: its drop; none: the edges), double-pilot return-signal hole, fits, motion
    /* PR  */ &[X, V, Y, PS, PR, PC2, PT, PB, QB],
    /* PC1 */ &[X, Y, W, PS, PF, PC1, PT], // signal ports and lands, leakage, spool motion
    /* PC2 */ &[X, Y, W, PR, PC2, PT],
    /* PT  */ &[X, V, Y, W, PS, PF, PR, PC1, PC2, PT, PA, PB, QL],
    /* PA  */ &[Y, PS, PF, PA, PT, QA], // metering edges, passage (resistive: its drop)
    /* PB  */ &[Y, PS, PR, PB, PT, QB],
    /* VH  */ &[QH],
    /* QH  */ &[PS, VH, QH],
    /* VL  */ &[QL],
    /* QL  */ &[PT, VL, QL],
    /* QA  */ &[PF, PA, QA],
    /* QB  */ &[PR, PB, QB],
];

const fn reads(i: usize, j: usize) -> bool {
    let row = READS[i];
    let mut k = 0;
    while k < row.len() {
        if row[k] == j {
            return true;
        }
        k += 1;
    }
    false
}

const fn share_a_row(a: usize, b: usize) -> bool {
    let mut i = 0;
    while i < N_STATES {
        if reads(i, a) && reads(i, b) {
            return true;
        }
        i += 1;
    }
    false
}

/// Greedy colouring in state order: each column takes the lowest colour no earlier column it
/// shares a row with has.
const COLOURING: ([usize; N_STATES], usize) = {
    let mut colour = [0; N_STATES];
    let mut count = 0;
    let mut j = 0;
    while j < N_STATES {
        let mut c = 0;
        loop {
            let mut clash = false;
            let mut k = 0;
            while k < j {
                if colour[k] == c && share_a_row(j, k) {
                    clash = true;
                }
                k += 1;
            }
            if !clash {
                break;
            }
            c += 1;
        }
        colour[j] = c;
        if c + 1 > count {
            count = c + 1;
        }
        j += 1;
    }
    (colour, count)
};

/// Colour (dual lane) of each column.
pub const COLOURS: [usize; N_STATES] = COLOURING.0;
pub const N_COLOURS: usize = COLOURING.1;

/// Kinematic rows: `f_i` reads one other state `j` and not itself (`x' = v`, `y' = w`,
/// `V_oil' = Q`), and no other such row reads `i`. In the Newton matrix `I - c J` such a row
/// is exactly 1 on the diagonal and one entry at column `j`, so it can be eliminated first.
const KINEMATIC_SPLIT: ([(usize, usize); N_STATES], usize, [usize; N_STATES]) = {
    let mut kin = [(0, 0); N_STATES];
    let mut n_kin = 0;
    let mut rest = [0; N_STATES];
    let mut n_rest = 0;
    let mut i = 0;
    while i < N_STATES {
        let row = READS[i];
        if row.len() == 1 && row[0] != i && READS[row[0]].len() != 1 {
            kin[n_kin] = (i, row[0]);
            n_kin += 1;
        } else {
            rest[n_rest] = i;
            n_rest += 1;
        }
        i += 1;
    }
    (kin, n_kin, rest)
};
pub const N_KINEMATIC: usize = KINEMATIC_SPLIT.1;
pub const N_REST: usize = N_STATES - N_KINEMATIC;
/// (row, the one column it reads) of each kinematic row.
pub const KINEMATIC: [(usize, usize); N_KINEMATIC] = {
    let mut k = [(0, 0); N_KINEMATIC];
    let mut i = 0;
    while i < N_KINEMATIC {
        k[i] = KINEMATIC_SPLIT.0[i];
        i += 1;
    }
    k
};
/// The other rows, in state order.
pub const REST: [usize; N_REST] = {
    let mut r = [0; N_REST];
    let mut i = 0;
    while i < N_REST {
        r[i] = KINEMATIC_SPLIT.2[i];
        i += 1;
    }
    r
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kinematic_rows_are_the_four_identities() {
        assert_eq!(KINEMATIC, [(X, V), (Y, W), (VH, QH), (VL, QL)]);
        assert_eq!(REST, [V, W, PS, PF, PR, PC1, PC2, PT, PA, PB, QH, QL, QA, QB]);
    }

    #[test]
    fn columns_of_one_colour_never_share_a_row() {
        for a in 0..N_STATES {
            for b in 0..a {
                if COLOURS[a] == COLOURS[b] {
                    assert!(!share_a_row(a, b), "columns {a} and {b} share colour {} and a row", COLOURS[a]);
                }
            }
        }
        // the return node reads 13 states, so 13 colours is the least possible
        assert_eq!(N_COLOURS, 13);
    }
}
