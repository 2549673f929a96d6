//! Reversing valve: a symmetric double-pilot spool (y = 0 return position, y = stroke impact
//! position). Pilot chamber 1 (fed by the return signal) pushes it toward the impact position,
//! pilot chamber 2 (fed by the stroke signal) back; each acts on the annulus pi/4 (d6^2 - d7^2).
//! Four metering edges with overlap: P->F and R->T open in the return position, P->R and F->T in
//! the impact position; each opens a full-circumference groove of the spool's large diameter,
//! capped by the area of the passage behind the port. Friction: viscous shear of the two lands
//! and clamping `f tau2 l6 d6 |p_s - p_t|`. End cushions: over the last `cushion_length` of
//! travel the spool end squeezes oil out through the cushion clearance h5 (land l7), a damper
//! `c = A^2 12 mu l7 / (pi d6 h5^3)` that engages over an entry chamfer of a tenth of that
//! travel and acts only on the way in (the pocket refills from the pilot chamber on the way
//! out). Hunt-Crossley end stops behind the cushions.

use super::stop::Stop;
use crate::fluid::annulus::{Annulus, Gap};
use crate::params::Params;
use crate::real::{smax0, smin, ssign, step01, Real};
use std::f64::consts::PI;

/// Opening smoothing of the metering edges (m): the closed-edge leak it implies stands in for
/// the leakage across the overlapped land.
const EDGE_SMOOTHING: f64 = 5e-6;
/// Entry chamfer of a cushion pocket as a fraction of the cushion travel.
pub const CUSHION_CHAMFER: f64 = 0.1;

#[derive(Debug, Clone)]
pub struct Valve {
    pub mass: f64,
    pub pilot_area: f64,
    pub stroke: f64,
    pub overlap: f64,
    pub port_width: f64,
    pub port_area_max: f64,
    pub land: Gap,
    pub pilot_leak: Gap,
    pub clamping_coefficient: f64,
    pub friction_coefficient: f64,
    pub cushion_coefficient: f64,
    pub cushion_length: f64,
    pub stops: Stop,
    pub smoothing_velocity: f64,
}

/// Areas of the four metering edges (m^2).
#[derive(Debug, Clone, Copy)]
pub struct PortAreas<T> {
    pub p_to_front: T,
    pub front_to_tank: T,
    pub p_to_rear: T,
    pub rear_to_tank: T,
}

#[derive(Debug, Clone, Copy)]
pub struct ValveForces<T> {
    pub pilot: T,
    pub friction: T,
    pub cushion: T,
    pub stop: T,
    pub total: T,
}

impl Valve {
    pub fn from_params(p: &Params) -> Self {
        let d6 = p.spool_large_diameter_m;
        let pilot_area = PI / 4.0 * (d6 * d6 - p.spool_small_diameter_m.powi(2));
        let cushion_coefficient =
            pilot_area * pilot_area * 12.0 * p.oil_viscosity_Pa_s * p.cushion_land_length_m / (PI * d6 * p.cushion_clearance_m.powi(3));
        Valve {
            mass: p.spool_mass_kg,
            pilot_area,
            stroke: p.spool_stroke_m,
            overlap: p.spool_overlap_m,
            port_width: PI * d6,
            port_area_max: PI / 4.0 * p.valve_port_diameter_m.powi(2),
            // two metering lands of length l6 carry the shear
            land: Annulus { diameter: d6, length: 2.0 * p.spool_land_length_m, clearance: p.spool_clearance_m, eccentricity: p.eccentricity }.at(p.oil_viscosity_Pa_s),
            pilot_leak: Annulus { diameter: d6, length: p.cushion_land_length_m, clearance: p.spool_clearance_m, eccentricity: p.eccentricity }.at(p.oil_viscosity_Pa_s),
            clamping_coefficient: p.valve_clamping_coefficient,
            friction_coefficient: p.friction_coefficient,
            cushion_coefficient,
            cushion_length: p.cushion_length_m,
            stops: Stop { stiffness: p.spool_stop_stiffness_N_m, damping: p.spool_stop_damping_s_m },
            smoothing_velocity: p.friction_smoothing_velocity_m_s,
        }
    }

    /// Metering-edge areas at spool position `y`.
    #[inline]
    pub fn port_areas<T: Real>(&self, y: T) -> PortAreas<T> {
        let open = |s: T| smin(smax0(s, EDGE_SMOOTHING) * self.port_width, T::from(self.port_area_max), self.port_area_max * 1e-3);
        let half = 0.5 * (self.stroke - self.overlap);
        let ret = open(-y + half);
        let imp = open(y - (self.stroke - half));
        PortAreas { p_to_front: ret, rear_to_tank: ret, p_to_rear: imp, front_to_tank: imp }
    }

    /// Pilot chamber volumes above their dead volume: (chamber 1, chamber 2).
    #[inline]
    pub fn pilot_swept<T: Real>(&self, y: T) -> (T, T) {
        (y * self.pilot_area, (-y + self.stroke) * self.pilot_area)
    }

    /// Forces along +y for pilot pressures `p1`, `p2` and the supply-return difference `dp_st`.
    #[inline]
    pub fn forces<T: Real>(&self, y: T, w: T, p1: T, p2: T, dp_st: T) -> ValveForces<T> {
        let pilot = (p1 - p2) * self.pilot_area;
        let clamp = self.land.clamping_force(dp_st, self.clamping_coefficient) * self.friction_coefficient;
        let sgn = ssign(w, self.smoothing_velocity);
        let friction = self.land.wall_force(T::from(0.0), w) - clamp * sgn;
        // cushion at each end, acting only while moving into it
        let toward_top = (sgn + 1.0) * 0.5;
        let toward_bottom = -toward_top + 1.0;
        let chamfer = CUSHION_CHAMFER * self.cushion_length;
        let engage_bottom = step01(-y + self.cushion_length, chamfer);
        let engage_top = step01(y - (self.stroke - self.cushion_length), chamfer);
        let cushion = -w * self.cushion_coefficient * (engage_bottom * toward_bottom + engage_top * toward_top);
        let stop = self.stops.force(-y, -w) - self.stops.force(y - self.stroke, w);
        let total = pilot + friction + cushion + stop;
        ValveForces { pilot, friction, cushion, stop, total }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::test_drill;

    #[test]
    fn pilot_annulus_and_cushion_coefficient() {
        let v = Valve::from_params(&test_drill());
        // reference-numbers.md H: pi/4 (37^2 - 35^2) = 113 mm^2
        assert!((v.pilot_area / 113.1e-6 - 1.0).abs() < 1e-3);
        // hand value: A^2 12 mu l7 / (pi d6 h5^3) = (1.131e-4)^2 12 0.03893 0.005 / (pi 0.037 1.25e-13) = 2.05e3 N s/m
        assert!((v.cushion_coefficient / 2.05e3 - 1.0).abs() < 0.01, "{}", v.cushion_coefficient);
    }

    #[test]
    fn edges_alternate_with_overlap() {
        let v = Valve::from_params(&test_drill());
        let a0 = v.port_areas(0.0);
        assert!((a0.p_to_front - v.port_area_max).abs() < 0.01 * v.port_area_max);
        assert!(a0.p_to_rear < 1e-9 * v.port_area_max * 1e3);
        let mid = v.port_areas(0.5 * v.stroke);
        assert!(mid.p_to_front < 1e-3 * v.port_area_max && mid.p_to_rear < 1e-3 * v.port_area_max);
        let top = v.port_areas(v.stroke);
        assert!((top.p_to_rear - v.port_area_max).abs() < 0.01 * v.port_area_max);
        assert!((top.front_to_tank - top.p_to_rear).abs() < 1e-15);
    }

    #[test]
    fn cushion_only_brakes_entry() {
        let v = Valve::from_params(&test_drill());
        let y = v.stroke - 0.2 * v.cushion_length;
        let entering = v.forces(y, 3.0, 0.0, 0.0, 0.0);
        let leaving = v.forces(y, -3.0, 0.0, 0.0, 0.0);
        assert!(entering.cushion < -1000.0);
        assert!(leaving.cushion.abs() < 1e-6);
        assert_eq!(v.forces(0.5 * v.stroke, 3.0, 0.0, 0.0, 0.0).cushion, 0.0);
    }
}
