//! Energy bookkeeping of a blow. What the piston brings (`m v_i^2 / 2`) plus the work of
//! external forces (feed force on the shank) equals, at every step, the wave energy in the
//! piston and in the string, plus the bit's kinetic energy, plus the work done on the rock:
//! every joint, contact and boundary rule conserves this sum exactly (their doc comments), so
//! the residual is round-off. The piston's wave energy splits into its rigid-body part
//! `p^2 / (2 m)` (momentum `p`) and its internal vibration energy.

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Account {
    /// Energy at the start of the blow (piston kinetic + string waves, J).
    pub initial_J: f64,
    pub external_work_J: f64,
    pub piston_rigid_J: f64,
    pub piston_internal_J: f64,
    pub string_waves_J: f64,
    pub bit_kinetic_J: f64,
    pub rock_work_J: f64,
    /// initial + external - (piston + string + bit + rock).
    pub residual_J: f64,
}

impl Account {
    pub fn new(initial_J: f64, external_work_J: f64, piston_waves_J: f64, piston_momentum: f64, piston_mass: f64, string_waves_J: f64, bit_kinetic_J: f64, rock_work_J: f64) -> Account {
        let piston_rigid_J = piston_momentum * piston_momentum / (2.0 * piston_mass);
        let residual_J = initial_J + external_work_J - (piston_waves_J + string_waves_J + bit_kinetic_J + rock_work_J);
        Account { initial_J, external_work_J, piston_rigid_J, piston_internal_J: piston_waves_J - piston_rigid_J, string_waves_J, bit_kinetic_J, rock_work_J, residual_J }
    }

    /// |residual| relative to what came in.
    pub fn closure_error(&self) -> f64 {
        self.residual_J.abs() / (self.initial_J + self.external_work_J.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_piston_in_rigid_motion_has_no_internal_energy() {
        // m = 11.5 kg at 10 m/s: momentum 115 N s, energy 575 J, all rigid
        let a = Account::new(575.0, 0.0, 575.0, 115.0, 11.5, 0.0, 0.0, 0.0);
        assert!((a.piston_rigid_J - 575.0).abs() < 1e-12 && a.piston_internal_J.abs() < 1e-12);
        assert_eq!(a.residual_J, 0.0);
        let b = Account::new(575.0, 10.0, 300.0, 50.0, 11.5, 100.0, 5.0, 170.0);
        assert!((b.residual_J - 10.0).abs() < 1e-12 && (b.closure_error() - 10.0 / 585.0).abs() < 1e-15);
    }
}
