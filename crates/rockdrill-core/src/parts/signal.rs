//! Signal holes that the piston uncovers: each connects a pilot chamber of the valve either to
//! a working chamber (pressure side) or to the drained middle groove (drain side), with a land
//! overlap between the two. A round hole of diameter `d` uncovered by a straight edge that has
//! passed its near edge by `s` opens the circular segment
//!   A(s) = r^2 acos((r - s)/r) - (r - s) sqrt(2 r s - s^2),   0 < s < 2r,
//! which is C1 at both ends (dA/ds = 2 sqrt(2 r s - s^2)), so no smoothing is needed.

use crate::real::{c, Real};
use std::f64::consts::PI;

/// Area (m^2) of a hole of diameter `d` uncovered by `s` (m).
#[inline]
pub fn hole_area<T: Real>(s: T, d: f64) -> T {
    let r = 0.5 * d;
    if s <= 0.0 {
        c(0.0)
    } else if s >= d {
        c(PI * r * r)
    } else {
        let u = -s + r; // r - s
        (u * (1.0 / r)).acos() * (r * r) - u * (s * (2.0 * r) - s * s).sqrt()
    }
}

/// A piston-controlled three-way signal port.
#[derive(Debug, Clone, Copy)]
pub struct SignalPort {
    /// Piston position at which the pressure side starts to open.
    pub position: f64,
    /// +1: the pressure side opens as the piston moves rearward (x above `position`);
    /// -1: it opens as the piston moves forward (x below `position`).
    pub direction: f64,
    pub hole_diameter: f64,
    pub overlap: f64,
}

impl SignalPort {
    /// (pressure-side area, drain-side area) at piston position `x`.
    #[inline]
    pub fn areas<T: Real>(&self, x: T) -> (T, T) {
        let s = (x - self.position) * self.direction;
        (hole_area(s, self.hole_diameter), hole_area(-s - self.overlap, self.hole_diameter))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_area_limits_and_half() {
        let d = 3e-3;
        assert_eq!(hole_area(0.0_f64, d), 0.0);
        assert!((hole_area::<f64>(d, d) - PI * 2.25e-6).abs() < 1e-15);
        // half uncovered: half the circle
        assert!((hole_area(1.5e-3_f64, d) / (PI * 2.25e-6 / 2.0) - 1.0).abs() < 1e-12);
        // derivative check against 2 sqrt(2 r s - s^2)
        let s: f64 = 0.4e-3;
        let h = 1e-9;
        let num = (hole_area(s + h, d) - hole_area(s - h, d)) / (2.0 * h);
        let exact = 2.0 * (2.0 * 1.5e-3 * s - s * s).sqrt();
        assert!((num / exact - 1.0).abs() < 1e-5);
    }

    #[test]
    fn port_opens_pressure_then_drain_sides_never_both() {
        let port = SignalPort { position: 28.5e-3, direction: 1.0, hole_diameter: 3e-3, overlap: 0.5e-3 };
        let (p, d) = port.areas(35e-3);
        assert!(p > 0.0 && d == 0.0);
        let (p, d) = port.areas(10e-3);
        assert!(p == 0.0 && d > 0.0);
        let (p, d) = port.areas(28.2e-3);
        assert!(p == 0.0 && d == 0.0);
        let stroke = SignalPort { position: 8e-3, direction: -1.0, hole_diameter: 3e-3, overlap: 0.5e-3 };
        assert!(stroke.areas(2e-3).0 > 0.0 && stroke.areas(20e-3).1 > 0.0);
    }
}
