//! Laws of the oil: orifice flow, annular clearance flow and shear, compressibility.

pub mod annulus;
pub mod bulk;
pub mod orifice;
pub mod pipe;

/// Atmospheric pressure (absolute), Pa. Pressures in the model are gauge; this converts.
pub const P_ATM: f64 = 101_325.0;

/// Oil properties and the orifice-law settings shared by every restriction.
#[derive(Debug, Clone, Copy)]
pub struct Oil {
    pub density: f64,
    pub viscosity: f64,
    pub bulk_modulus: f64,
    pub air_fraction: f64,
    pub discharge_coefficient: f64,
    pub critical_reynolds: f64,
    pub min_transition_pressure: f64,
}

impl Oil {
    pub fn kinematic_viscosity(&self) -> f64 {
        self.viscosity / self.density
    }
}
