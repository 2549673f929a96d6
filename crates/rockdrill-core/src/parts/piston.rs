//! Impact piston: rigid body on four clearance fits.
//!
//! Layout (x rearward from the impact point): front rod (d2) in the front guide | front collar
//! (d1) | middle groove (drained to the return node) | rear collar (d3) | rear rod (d4) in the
//! rear guide. The front chamber is the annulus d1/d2 (pushes rearward), the rear chamber the
//! annulus d3/d4 (pushes forward), the middle groove acts on pi/4 (d1^2 - d3^2) (forward).
//! Forces: chamber pressures; viscous shear of the four fits (annulus law, with or without the
//! eccentric factor: `fit_shear_law`); hydraulic clamping friction `f F_lock` on each fit, the
//! lock `tau1 l d |dp|` of a dwelling land at all times or only while the fit slides slowly
//! (`piston_clamping_law`, [`crate::fluid::annulus`]); Stribeck friction of the two rod
//! seals with contact pressure `p_preload + zeta p`; the rear stop (the casing at S_max);
//! gravity on an inclined feed.
//!
//! The fits are declared once, in [`Piston::from_params`] (`fits`), and that one array serves
//! the shear, the leakage and the clamping. It pairs the paper's lengths with its diameters in
//! table order, l1 with d1, ..., l4 with d4 (the reading of the reference set's notes);
//! reference-numbers.md I pairs them by falling diameter (83/47.5, 81/27, 78/81, 75/43 mm),
//! which changes the viscous shear by about 1 %.

use super::stop::Stop;
use crate::fluid::annulus::{Annulus, Gap};
use crate::params::Params;
use crate::real::{c, ssign, Real};
use std::f64::consts::PI;

const G: f64 = 9.80665;

/// Index of the four fits, front to rear.
pub const FRONT_ROD: usize = 0;
pub const FRONT_COLLAR: usize = 1;
pub const REAR_COLLAR: usize = 2;
pub const REAR_ROD: usize = 3;

#[derive(Debug, Clone)]
pub struct Piston {
    pub mass: f64,
    pub area_front: f64,
    pub area_rear: f64,
    /// Net forward-facing area of the middle groove, pi/4 (d1^2 - d3^2).
    pub area_middle: f64,
    /// The four fits, front to rear; each flows from its forward end to its rear end.
    pub fits: [Gap; 4],
    pub clamping_coefficient: f64,
    /// The wedge film's slider coefficient under the sliding clamping law; None: static lock.
    pub clamping_wedge: Option<f64>,
    pub friction_coefficient: f64,
    /// pi d l5 of the front and rear rod seals.
    pub seal_areas: [f64; 2],
    pub seal_pressure_coefficient: f64,
    pub seal_preload_pressure: f64,
    pub seal_breakaway_ratio: f64,
    pub stribeck_velocity: f64,
    pub smoothing_velocity: f64,
    pub max_stroke: f64,
    pub rear_stop: Stop,
    /// Gravity along +x (rearward), N.
    pub gravity_force: f64,
}

/// Pressures around the piston (gauge, Pa).
#[derive(Debug, Clone, Copy)]
pub struct PistonPressures<T> {
    pub front: T,
    pub rear: T,
    pub middle: T,
}

/// Forces on the piston along +x (rearward) and the flows through its fits.
#[derive(Debug, Clone, Copy)]
pub struct PistonForces<T> {
    pub pressure: T,
    /// Sum of the oil's axial forces on the four fits (shear, along +x).
    pub fit_shear: T,
    pub seal_friction: T,
    pub clamping_friction: T,
    pub stop: T,
    pub gravity: T,
    pub total: T,
    /// Flow through each fit from its forward end to its rear end (m^3/s).
    pub fit_flows: [T; 4],
    /// Pressure difference forward end minus rear end of each fit.
    pub fit_dp: [T; 4],
}

impl Piston {
    pub fn from_params(p: &Params) -> Self {
        let eccentric_shear = p.fit_shear_law == 0.0;
        let ann = |d: f64, l: f64, h: f64| Annulus { diameter: d, length: l, clearance: h, eccentricity: p.eccentricity, eccentric_shear }.at(p.oil_viscosity_Pa_s);
        let ring = |a: f64, b: f64| PI / 4.0 * (a * a - b * b);
        Piston {
            mass: p.piston_mass_kg,
            area_front: ring(p.front_collar_diameter_m, p.front_rod_diameter_m),
            area_rear: ring(p.rear_collar_diameter_m, p.rear_rod_diameter_m),
            area_middle: ring(p.front_collar_diameter_m, p.rear_collar_diameter_m),
            fits: [
                ann(p.front_rod_diameter_m, p.front_rod_fit_length_m, p.front_rod_clearance_m),
                ann(p.front_collar_diameter_m, p.front_collar_length_m, p.front_collar_clearance_m),
                ann(p.rear_collar_diameter_m, p.rear_collar_length_m, p.rear_collar_clearance_m),
                ann(p.rear_rod_diameter_m, p.rear_rod_fit_length_m, p.rear_rod_clearance_m),
            ],
            clamping_coefficient: p.piston_clamping_coefficient,
            clamping_wedge: (p.piston_clamping_law == 1.0).then_some(p.clamping_wedge_coefficient),
            friction_coefficient: p.friction_coefficient,
            seal_areas: [PI * p.front_rod_diameter_m * p.seal_width_m, PI * p.rear_rod_diameter_m * p.seal_width_m],
            seal_pressure_coefficient: p.seal_pressure_coefficient,
            seal_preload_pressure: p.seal_preload_pressure_Pa,
            seal_breakaway_ratio: p.seal_breakaway_ratio,
            stribeck_velocity: p.stribeck_velocity_m_s,
            smoothing_velocity: p.friction_smoothing_velocity_m_s,
            max_stroke: p.max_stroke_m,
            rear_stop: Stop { stiffness: p.rear_stop_stiffness_N_m, damping: p.rear_stop_damping_s_m },
            gravity_force: -p.piston_mass_kg * G * p.inclination_deg.to_radians().sin(),
        }
    }

    /// Forces at position `x`, velocity `v` (both SI, +x rearward) and the given pressures.
    /// External drains (outside the rod fits) are at 0 gauge.
    #[inline]
    pub fn forces<T: Real>(&self, x: T, v: T, pr: PistonPressures<T>) -> PistonForces<T> {
        let zero: T = c(0.0);
        // Forward and rear end pressures of each fit.
        let ends = [(zero, pr.front), (pr.front, pr.middle), (pr.middle, pr.rear), (pr.rear, zero)];
        let mut fit_flows = [zero; 4];
        let mut fit_dp = [zero; 4];
        let mut fit_shear = zero;
        let mut clamp = zero;
        for i in 0..4 {
            let dp = ends[i].0 - ends[i].1;
            fit_dp[i] = dp;
            fit_flows[i] = self.fits[i].flow(dp, v);
            fit_shear += self.fits[i].wall_force(dp, v);
            clamp += match self.clamping_wedge {
                None => self.fits[i].clamping_force(dp, self.clamping_coefficient),
                Some(k) => self.fits[i].sliding_clamping_force(dp, v, self.clamping_coefficient, k),
            };
        }
        let sgn = ssign(v, self.smoothing_velocity);
        let clamping_friction = -clamp * self.friction_coefficient * sgn;
        let seal_friction = -self.seal_coulomb(pr.front, pr.rear) * self.stribeck_factor(v) * sgn;
        let pressure = pr.front * self.area_front - pr.rear * self.area_rear - pr.middle * self.area_middle;
        let stop = -self.rear_stop.force(x - self.max_stroke, v);
        let gravity: T = c(self.gravity_force);
        let total = pressure + fit_shear + seal_friction + clamping_friction + stop + gravity;
        PistonForces { pressure, fit_shear, seal_friction, clamping_friction, stop, gravity, total, fit_flows, fit_dp }
    }

    /// Coulomb level of the two rod seals (N): `f pi d l5 (p_preload + zeta max(p, 0))`.
    #[inline]
    fn seal_coulomb<T: Real>(&self, p_front: T, p_rear: T) -> T {
        let contact = |p: T| crate::real::smax0(p, 1e3) * self.seal_pressure_coefficient + self.seal_preload_pressure;
        (contact(p_front) * self.seal_areas[0] + contact(p_rear) * self.seal_areas[1]) * self.friction_coefficient
    }

    /// Stribeck curve `1 + (r - 1) exp(-(v/v_S)^2)` multiplying the Coulomb level.
    #[inline]
    fn stribeck_factor<T: Real>(&self, v: T) -> T {
        let s = v * (1.0 / self.stribeck_velocity);
        (-(s * s)).exp() * (self.seal_breakaway_ratio - 1.0) + 1.0
    }

    /// Net rearward force from pressure and gravity alone (what decides whether a piston resting
    /// on the shank lifts off).
    #[inline]
    pub fn lift_force<T: Real>(&self, pr: PistonPressures<T>) -> T {
        pr.front * self.area_front - pr.rear * self.area_rear - pr.middle * self.area_middle + self.gravity_force
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::test_drill as reference_for_tests;

    #[test]
    fn areas_from_the_paper_diameters() {
        let p = Piston::from_params(&reference_for_tests());
        // physics-notes §2.2: A_f = pi/4 (83^2 - 78^2) = 6.32 cm^2, A_r = pi/4 (81^2 - 75^2) = 7.35 cm^2
        assert!((p.area_front / 6.322e-4 - 1.0).abs() < 1e-3);
        assert!((p.area_rear / 7.351e-4 - 1.0).abs() < 1e-3);
        assert!((p.area_middle / 2.576e-4 - 1.0).abs() < 1e-3);
    }

    #[test]
    fn friction_opposes_motion_and_pressure_force_is_signed() {
        let p = Piston::from_params(&reference_for_tests());
        let pr = PistonPressures { front: 13e6, rear: 1.5e6, middle: 1.5e6 };
        let up = p.forces(0.02, 5.0, pr);
        let down = p.forces(0.02, -5.0, pr);
        assert!(up.seal_friction < 0.0 && down.seal_friction > 0.0);
        assert!(up.clamping_friction < 0.0 && down.clamping_friction > 0.0);
        assert!(up.pressure > 0.0);
        let hand = 13e6 * p.area_front - 1.5e6 * p.area_rear - 1.5e6 * p.area_middle;
        assert!((up.pressure - hand).abs() < 1e-6);
        // seal hand value at 5 m/s (Stribeck term gone): f pi l5 (d2 (p0 + zeta pf) + d4 (p0 + zeta pr))
        let r = reference_for_tests();
        let seal = r.friction_coefficient * PI * r.seal_width_m
            * (r.front_rod_diameter_m * (r.seal_preload_pressure_Pa + r.seal_pressure_coefficient * 13e6)
                + r.rear_rod_diameter_m * (r.seal_preload_pressure_Pa + r.seal_pressure_coefficient * 1.5e6));
        assert!((-up.seal_friction / seal - 1.0).abs() < 1e-3, "{} vs {seal}", -up.seal_friction);
    }

    #[test]
    fn rear_stop_engages_beyond_max_stroke() {
        let r = reference_for_tests();
        let p = Piston::from_params(&r);
        let pr = PistonPressures { front: 0.0, rear: 0.0, middle: 0.0 };
        assert_eq!(p.forces(r.max_stroke_m - 1e-4, 0.0, pr).stop, 0.0);
        assert!(p.forces(r.max_stroke_m + 1e-5, 0.0, pr).stop < 0.0);
    }
}
