//! End stop as a Hunt-Crossley contact: `F = k d (1 + c d')` for penetration `d > 0`.
//! Continuous at first touch (no force jump), stores `k d^2 / 2` exactly and dissipates
//! `k c d d'^2`, so the energy audit can account for it.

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
        let d = pos(d);
        d * self.stiffness * (d_rate * self.damping + 1.0)
    }

    /// Stored energy (J).
    pub fn energy(&self, d: f64) -> f64 {
        let d = d.max(0.0);
        0.5 * self.stiffness * d * d
    }

    /// Dissipated power (W).
    #[inline]
    pub fn dissipation<T: Real>(&self, d: T, d_rate: T) -> T {
        if d > 0.0 { d * d_rate * d_rate * (self.stiffness * self.damping) } else { c(0.0) }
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
}
