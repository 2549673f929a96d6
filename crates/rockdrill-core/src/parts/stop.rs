//! End stop as a Hunt-Crossley contact: `F = max(0, k d (1 + c d'))` for penetration `d > 0`.
//! Continuous at first touch (no force jump) and never adhesive: when the body leaves faster
//! than `1/c` the damping term would pull, so the force is clamped at zero. It stores
//! `k d^2 / 2` exactly and dissipates `F d' - k d d'` (`k c d d'^2` while unclamped, `-k d d' > 0`
//! while clamped), so the energy audit can account for it.

use crate::real::{c, pos, Real};

#[derive(Debug, Clone, Copy)]
pub struct Stop {
    pub stiffness: f64,
    pub damping: f64,
}

impl Stop {
    /// Contact force (N, pushing out of the stop) for penetration `d` and its rate `d_rate`.
    #[inline]
    pub fn force<T: Real>(&self, d: T, d_rate: T) -> T {
        pos(d) * self.stiffness * pos(d_rate * self.damping + 1.0)
    }

    /// Stored energy (J).
    pub fn energy(&self, d: f64) -> f64 {
        let d = d.max(0.0);
        0.5 * self.stiffness * d * d
    }

    /// Dissipated power (W).
    #[inline]
    pub fn dissipation<T: Real>(&self, d: T, d_rate: T) -> T {
        if d > 0.0 { d * d_rate * self.stiffness * (pos(d_rate * self.damping + 1.0) - 1.0) } else { c(0.0) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_power_splits_into_storage_and_loss() {
        let s = Stop { stiffness: 1e8, damping: 0.2 };
        let (d, dd) = (1e-5, 0.7);
        // F * d' = dE/dt + loss
        let lhs = s.force(d, dd) * dd;
        let rhs = s.stiffness * d * dd + s.dissipation(d, dd);
        assert!((lhs - rhs).abs() < 1e-9 * lhs.abs());
        assert_eq!(s.force(-1e-3, 5.0), 0.0);
    }

    #[test]
    fn a_fast_separation_does_not_pull() {
        // leaving at 7 m/s > 1/c = 5 m/s: the unclamped law would pull with k d (1 - 1.4) < 0
        let s = Stop { stiffness: 1e8, damping: 0.2 };
        let (d, dd) = (1e-5, -7.0);
        assert_eq!(s.force(d, dd), 0.0);
        // the stored energy still falls at k d d'; with no force doing work it is dissipated
        let loss = s.dissipation(d, dd);
        assert!((loss - (-s.stiffness * d * dd)).abs() < 1e-12 * loss.abs() && loss > 0.0);
        assert!((s.force(d, dd) * dd - (s.stiffness * d * dd + loss)).abs() < 1e-9);
    }
}
