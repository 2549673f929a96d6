//! The blow on the shank, from 1-D wave theory (physics-notes §3.13): a located event that
//! holds the piston against the shank for the wave's round trip and then returns it with a
//! rebound velocity `e v_i`.
//!
//! * Impedances `Z = rho c A` of the piston (striking end d2) and the shank; pulse length
//!   `T0 = 2 L_p / c` for a piston of uniform section `L_p = m / (rho A_p)`.
//! * Rock (or rig impact cylinder) reflection, loading stiffness K, `beta = K T0 / Z_s`: the
//!   piston is returned only if the reflected pulse's net impulse is compressive,
//!   `e_R = max(0, 1 - 2 (1 - exp(-beta)) / beta)` (rebound above beta* = 1.594).
//! * A piston of lower impedance than the shank separates at once: `e_Z = (Z_s - Z_p)/(Z_s + Z_p)`.
//! * `e = min(1, e_Z + e_R)` (the heuristic sum of the note), hold time
//!   `T0 + 2 L_s / c` (arrival of the reflection at the striking face).
//!
//! The energy given to the tool per blow is `m (v_i^2 - v_b^2) / 2`.

use crate::params::Params;
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy)]
pub struct Impact {
    pub rebound_coefficient: f64,
    pub hold_time: f64,
    pub min_bounce_velocity: f64,
    pub beta: f64,
}

/// Rebound ratio from the rock reflection, equal impedances.
pub fn rock_rebound_ratio(beta: f64) -> f64 {
    (1.0 - 2.0 * (1.0 - (-beta).exp()) / beta).max(0.0)
}

/// Energy-transfer efficiency into a linear-loading, rigid-unloading rock, `2 (1 - e^-beta)^2 / beta`.
pub fn rock_transfer_efficiency(beta: f64) -> f64 {
    2.0 * (1.0 - (-beta).exp()).powi(2) / beta
}

impl Impact {
    pub fn from_params(p: &Params) -> Self {
        let c = (p.steel_youngs_modulus_Pa / p.steel_density_kg_m3).sqrt();
        let a_p = PI / 4.0 * p.front_rod_diameter_m.powi(2);
        let a_s = PI / 4.0 * p.shank_diameter_m.powi(2);
        let length_p = p.piston_mass_kg / (p.steel_density_kg_m3 * a_p);
        let (z_p, z_s) = (p.steel_density_kg_m3 * c * a_p, p.steel_density_kg_m3 * c * a_s);
        let t0 = 2.0 * length_p / c;
        let beta = p.rock_stiffness_N_m * t0 / z_s;
        let e_z = ((z_s - z_p) / (z_s + z_p)).max(0.0);
        Impact {
            rebound_coefficient: (e_z + rock_rebound_ratio(beta)).min(1.0),
            hold_time: t0 + 2.0 * p.shank_length_m / c,
            min_bounce_velocity: p.min_bounce_velocity_m_s,
            beta,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms_of_physics_notes() {
        // e_R = 0 up to beta* ~ 1.594; 0.135 at 2, 0.367 at 3, 0.509 at 4, 0.80 at 10
        assert_eq!(rock_rebound_ratio(1.5), 0.0);
        assert!(rock_rebound_ratio(1.6) > 0.0);
        for (b, e) in [(2.0, 0.135), (3.0, 0.367), (4.0, 0.509), (10.0, 0.80)] {
            assert!((rock_rebound_ratio(b) - e).abs() < 2e-3, "{b}");
        }
        // efficiency peaks at 0.815 near beta = 1.26
        assert!((rock_transfer_efficiency(1.2564) - 0.815).abs() < 1e-3);
    }

    #[test]
    fn reference_blow_numbers() {
        let p = crate::params::test_drill();
        let i = Impact::from_params(&p);
        let c = (p.steel_youngs_modulus_Pa / p.steel_density_kg_m3).sqrt();
        let lp = p.piston_mass_kg / (p.steel_density_kg_m3 * PI / 4.0 * p.front_rod_diameter_m.powi(2));
        assert!((i.hold_time - (2.0 * lp + 2.0 * p.shank_length_m) / c).abs() < 1e-12);
        assert!(i.rebound_coefficient >= 0.0 && i.rebound_coefficient < 1.0);
    }
}
