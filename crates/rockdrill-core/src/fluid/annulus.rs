//! Thin annular clearance between a bore and a sliding inner member (piston or spool land).
//!
//! Laminar flow in a gap of radial clearance `h`, diameter `d`, length `L`, eccentricity ratio
//! `eps`, pressure difference `dp = p_a - p_b` (a -> b along +s) and inner-wall velocity `u`
//! along +s (Merritt 1967; docs/model/fluid.md, "Annular clearances"):
//!   Q = pi d h^3 (1 + 1.5 eps^2) dp / (12 mu L) + pi d h u / 2        (Poiseuille + Couette)
//!   F = -mu pi d L u / (h sqrt(1 - eps^2)) + pi d h dp / 2           (force on the inner wall along +s)
//! so that the gap dissipates `dp Q - F u = G dp^2 + c u^2 >= 0` exactly.
//! The shear's factor `1/sqrt(1 - eps^2)` is the circumferential mean of `1/h` for an eccentric
//! gap; with `eccentric_shear = false` the gap shears as a concentric one while `eps` still
//! raises its leakage (one reading of the paper's single eccentricity).
//! Hydraulic clamping (lock) from a tapered, eccentric land: lateral force `tau l d |dp|`,
//! turned into axial friction by the friction coefficient (docs/model/fluid.md). That is the
//! lock of a land that dwells under pressure. A land sliding at `v` carries a wedge film whose
//! load scales as `K mu |v| l^2 d / h^2` (a plane inclined slider at its best taper, inlet over
//! outlet film 2.2, carries `K = 0.16`: Hamrock, Schmid and Jacobson 2004, *Fundamentals of
//! Fluid Film Lubrication*, fixed-incline slider); the sliding reading lets that film take the
//! lock over, `F = F_lock / (1 + (F_wedge / F_lock)^2)`: the full lock at rest, none once the
//! film carries several times the lock force (hydraulic lock as a dwell effect that axial motion
//! relieves: Blackburn, Reethof and Shearer 1960, *Fluid Power Control*).

use crate::real::Real;
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy)]
pub struct Annulus {
    pub diameter: f64,
    pub length: f64,
    pub clearance: f64,
    pub eccentricity: f64,
    /// Whether the eccentricity raises the shear too (it always raises the leakage).
    pub eccentric_shear: bool,
}

impl Annulus {
    /// Pressure-flow conductance G (m^3/s/Pa).
    pub fn conductance(&self, viscosity: f64) -> f64 {
        let e = self.eccentricity;
        PI * self.diameter * self.clearance.powi(3) * (1.0 + 1.5 * e * e) / (12.0 * viscosity * self.length)
    }

    /// Couette flow per unit wall velocity (m^2).
    pub fn drag_area(&self) -> f64 {
        PI * self.diameter * self.clearance / 2.0
    }

    /// Viscous shear coefficient c (N s/m) of the wall.
    pub fn shear_coefficient(&self, viscosity: f64) -> f64 {
        let e = if self.eccentric_shear { self.eccentricity } else { 0.0 };
        viscosity * PI * self.diameter * self.length / (self.clearance * (1.0 - e * e).sqrt())
    }

    /// The coefficients of the laws at oil viscosity `viscosity`, computed once.
    pub fn at(&self, viscosity: f64) -> Gap {
        Gap {
            conductance: self.conductance(viscosity),
            drag_area: self.drag_area(),
            shear: self.shear_coefficient(viscosity),
            clamped_area: self.length * self.diameter,
            wedge_load: viscosity * self.length * self.length * self.diameter / (self.clearance * self.clearance),
        }
    }
}

/// An annulus at one viscosity: its laws with their coefficients computed once, so that the
/// right-hand side does not redo a division and a square root per fit at every evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Gap {
    /// G (m^3/s/Pa).
    pub conductance: f64,
    /// Couette flow per unit wall velocity (m^2).
    pub drag_area: f64,
    /// Viscous shear coefficient c (N s/m).
    pub shear: f64,
    /// l d (m^2), the projected area the clamping pressure acts on.
    pub clamped_area: f64,
    /// `mu l^2 d / h^2` (N s/m): the wedge film's load per unit sliding speed and unit
    /// slider coefficient.
    pub wedge_load: f64,
}

impl Gap {
    /// Flow a -> b (m^3/s).
    #[inline]
    pub fn flow<T: Real>(&self, dp: T, u: T) -> T {
        dp * self.conductance + u * self.drag_area
    }

    /// Axial force of the oil on the inner wall, along +s (N).
    #[inline]
    pub fn wall_force<T: Real>(&self, dp: T, u: T) -> T {
        dp * self.drag_area - u * self.shear
    }

    /// Lateral clamping force `tau l d |dp|` (N); |dp| rounded within 10 kPa of zero so the
    /// friction it causes has no kink for the Newton iterations.
    #[inline]
    pub fn clamping_force<T: Real>(&self, dp: T, tau: f64) -> T {
        (dp * dp + 1e8).sqrt() * (tau * self.clamped_area)
    }

    /// Lateral clamping force of the land sliding at `u` (sliding reading): the lock
    /// `F_lock = tau l d |dp|` over `1 + (F_wedge / F_lock)^2`, `F_wedge = K mu |u| l^2 d / h^2`.
    #[inline]
    pub fn sliding_clamping_force<T: Real>(&self, dp: T, u: T, tau: f64, wedge_coefficient: f64) -> T {
        let lock = self.clamping_force(dp, tau);
        let wedge = u * (wedge_coefficient * self.wedge_load);
        lock * lock * lock / (lock * lock + wedge * wedge)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MU: f64 = 3.893e-2;
    const LPM: f64 = 1.0 / 60_000.0;

    fn land(d_mm: f64, l_mm: f64, ecc: f64) -> Annulus {
        Annulus { diameter: d_mm * 1e-3, length: l_mm * 1e-3, clearance: 10e-6, eccentricity: ecc, eccentric_shear: true }
    }

    // by hand: the four lands d/L = 83/47.5, 81/27, 78/81, 75/43 mm, h = 10 um.
    const LANDS: [(f64, f64); 4] = [(83.0, 47.5), (81.0, 27.0), (78.0, 81.0), (75.0, 43.0)];

    #[test]
    fn poiseuille_and_couette_leakage() {
        let pois = [0.0203, 0.0349, 0.0112, 0.0203];
        let cou = [0.60, 0.59, 0.57, 0.54];
        for (i, &(d, l)) in LANDS.iter().enumerate() {
            let a = land(d, l, 0.9);
            let qp = a.at(MU).flow(13e6_f64, 0.0) / LPM;
            assert!((qp / pois[i] - 1.0).abs() < 5e-3, "land {i}: {qp} vs {}", pois[i]);
            let qc = a.at(MU).flow(0.0_f64, 7.7) / LPM;
            assert!((qc - cou[i]).abs() < 0.006, "land {i}: {qc} vs {}", cou[i]);
        }
    }

    #[test]
    fn viscous_friction_of_four_lands() {
        let total = |ecc: f64| -> f64 { LANDS.iter().map(|&(d, l)| -land(d, l, ecc).at(MU).wall_force(0.0_f64, 7.7)).sum() };
        assert!((total(0.0) / 1476.0 - 1.0).abs() < 1e-3, "{}", total(0.0));
        assert!((total(0.9) / 3386.0 - 1.0).abs() < 1e-3, "{}", total(0.9));
    }

    #[test]
    fn poiseuille_shear_on_a_land() {
        let a = land(83.0, 47.5, 0.0);
        assert!((a.at(MU).wall_force(13e6_f64, 0.0) / 16.9 - 1.0).abs() < 3e-3);
    }

    #[test]
    fn clamping_force_of_reference_section_g() {
        let a = Annulus { diameter: 83e-3, length: 100e-3, clearance: 10e-6, eccentricity: 0.9, eccentric_shear: true };
        assert!((a.at(MU).clamping_force(13e6_f64, 0.209) / 22.6e3 - 1.0).abs() < 3e-3);
        assert!((a.at(MU).clamping_force(-13e6_f64, 0.261) / 28.2e3 - 1.0).abs() < 3e-3);
        assert!((0.05 * a.at(MU).clamping_force(13e6_f64, 0.209) / 1.13e3 - 1.0).abs() < 3e-3);
    }

    #[test]
    fn concentric_shear_keeps_the_eccentric_leakage() {
        let ecc = land(83.0, 47.5, 0.9);
        let con = Annulus { eccentric_shear: false, ..ecc };
        // shear: 1/sqrt(1 - 0.81) = 2.294 times less; leakage unchanged (1 + 1.5 eps^2 = 2.215)
        assert!((ecc.at(MU).shear / con.at(MU).shear - 2.2942).abs() < 1e-3);
        assert_eq!(ecc.at(MU).conductance, con.at(MU).conductance);
        // four lands at 7.7 m/s: 1476 N as in the concentric case of reference-numbers I
        let total: f64 = LANDS.iter().map(|&(d, l)| -Annulus { eccentric_shear: false, ..land(d, l, 0.9) }.at(MU).wall_force(0.0_f64, 7.7)).sum();
        assert!((total / 1476.0 - 1.0).abs() < 1e-3, "{total}");
    }

    #[test]
    fn sliding_clamping_by_hand() {
        // front collar: d 83 mm, l 47.5 mm, h 10 um, dp 13 MPa, tau 0.209, K 0.16
        let g = land(83.0, 47.5, 0.9).at(MU);
        let lock = 0.209 * 0.0475 * 0.083 * (13e6_f64.powi(2) + 1e8).sqrt(); // 10.71 kN
        assert!((g.sliding_clamping_force(13e6_f64, 0.0, 0.209, 0.16) / lock - 1.0).abs() < 1e-12);
        // wedge load K mu v l^2 d / h^2 = 0.16 0.03893 v 0.0475^2 0.083 / 1e-10 = 11 665 v N:
        // equal to the lock at 0.918 m/s, where half the lock remains; a tenth at 3 x that speed
        let v_equal = lock / (0.16 * MU * 0.0475 * 0.0475 * 0.083 / 1e-10);
        assert!((v_equal - 0.918).abs() < 2e-3, "{v_equal}");
        assert!((g.sliding_clamping_force(13e6_f64, v_equal, 0.209, 0.16) / lock - 0.5).abs() < 1e-9);
        assert!((g.sliding_clamping_force(-13e6_f64, -3.0 * v_equal, 0.209, 0.16) / lock - 0.1).abs() < 1e-9);
        // no wedge (K = 0): the static law
        assert_eq!(g.sliding_clamping_force(13e6_f64, 5.0, 0.209, 0.0), g.clamping_force(13e6_f64, 0.209));
    }

    #[test]
    fn gap_dissipation_is_non_negative() {
        let a = land(83.0, 47.5, 0.9).at(MU);
        for &(dp, u) in &[(1e7, -5.0), (-3e6, 7.0), (2e6, 2.0), (0.0, -1.0)] {
            let d = dp * a.flow(dp, u) - a.wall_force(dp, u) * u;
            assert!(d >= 0.0, "dp={dp} u={u}: {d}");
        }
    }
}
