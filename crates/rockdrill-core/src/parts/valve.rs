//! Reversing valve: a spool (y = 0 return position, y = stroke impact position) with four
//! metering edges between the normal chamber (the supply gallery) and the two valve chambers
//! P2 (to the front piston chamber) and P4 (to the rear), and from those to the return
//! galleries: P->P2 and P4->T open in the return position, P->P4 and P2->T in the impact
//! position; each opens a full-circumference groove of the metering diameter d6, capped by the
//! area of the port behind it, with an overlap that closes all four at mid-stroke.
//!
//! What moves the spool is the topology (physics-notes §1.1a, §3.10):
//! * **differential** (the paper's valve): the normal chamber at supply pressure acts on the two
//!   lands d6, d7, a permanent net force `p_s (A6 - A7)` toward the impact position; one control
//!   chamber of area A1 > A6 - A7 pushes the spool back when pressurised; the remaining end
//!   area `A1 - (A6 - A7)` is vented to the return gallery, so
//!   `F = p_s (A6 - A7) - p_c A1 + p_t (A1 - (A6 - A7))` (zero for uniform pressure);
//! * **double pilot** (a common alternative): two pilot chambers on the annulus
//!   `pi/4 (d6^2 - d7^2)`, `F = (p_1 - p_2) A`.
//!
//! Either way: viscous shear of the two metering lands (length l6, clearance h5) and clamping
//! `f tau2 l6 d6 |dp|` on each land with its own pressure difference (normal chamber to its
//! valve chamber); steady flow forces `2 C_d C_v A |dp| cos(jet angle)` at each open edge,
//! toward closing it (Merritt 1967; physics-notes §3.8), written `C_v cos(angle) rho Q^2 /
//! (C_d A)` so that they stay smooth through `dp = 0`; end cushions: over the last
//! `cushion_length` the spool end squeezes oil out through the cushion clearance (land
//! `l_c`), a damper `c = A^2 12 mu l_c / (pi d6 h_c^3)` that engages over an entry chamfer of a
//! tenth of that travel and acts only on the way in (the pocket refills on the way out);
//! Hunt-Crossley end stops behind the cushions.

use super::stop::Stop;
use super::EDGE_SMOOTHING;
use crate::fluid::annulus::{Annulus, Gap};
use crate::params::Params;
use crate::real::{smax0, smin, ssign, step01, Real};
use std::f64::consts::PI;

/// Entry chamfer of a cushion pocket as a fraction of the cushion travel.
pub const CUSHION_CHAMFER: f64 = 0.1;
/// Velocity coefficient of the jet at a metering edge (Merritt 1967).
pub const JET_VELOCITY_COEFFICIENT: f64 = 0.98;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topology {
    Differential,
    DoublePilot,
}

impl Topology {
    /// From the `valve_topology` parameter (the index of its option).
    pub fn of(p: &Params) -> Self {
        if p.valve_topology == 0.0 { Topology::Differential } else { Topology::DoublePilot }
    }
}

#[derive(Debug, Clone)]
pub struct Valve {
    pub topology: Topology,
    pub mass: f64,
    /// `pi/4 (d6^2 - d7^2)`: the normal chamber's net area (differential) or each pilot's area.
    pub net_area: f64,
    /// A1, the control chamber's area (differential).
    pub control_area: f64,
    pub stroke: f64,
    pub overlap: f64,
    pub port_width: f64,
    pub port_area_max: f64,
    /// One metering land (shear and clamping; there are two).
    pub land: Gap,
    /// Qu1: the normal chamber's leakage to the return gallery, across one land l6 on d6.
    pub normal_leak: Gap,
    /// Qu2: the control chamber's (each pilot's) leakage to the return gallery.
    pub control_leak: Gap,
    pub clamping_coefficient: f64,
    pub friction_coefficient: f64,
    /// `C_v cos(jet angle) rho / C_d`: flow force per `Q^2 / A` (N s^2/m^4 m^2).
    pub flow_force_coefficient: f64,
    pub cushion_coefficient: f64,
    pub cushion_length: f64,
    pub stops: Stop,
    pub smoothing_velocity: f64,
}

/// Areas of the four metering edges (m^2): normal chamber to the front (P2) and rear (P4)
/// valve chambers, and those to the return galleries.
#[derive(Debug, Clone, Copy)]
pub struct PortAreas<T> {
    pub p_to_front: T,
    pub front_to_tank: T,
    pub p_to_rear: T,
    pub rear_to_tank: T,
}

/// The pressures the spool sees.
#[derive(Debug, Clone, Copy)]
pub struct SpoolPressures<T> {
    pub supply: T,
    pub front_chamber: T,
    pub rear_chamber: T,
    /// The control chamber (differential) or pilot 1 (double pilot).
    pub control: T,
    /// Pilot 2 (double pilot only).
    pub pilot2: T,
    pub tank: T,
}

#[derive(Debug, Clone, Copy)]
pub struct ValveForces<T> {
    /// Net pressure force on the spool's end and land areas.
    pub pressure: T,
    pub flow: T,
    pub friction: T,
    pub cushion: T,
    pub stop: T,
    pub total: T,
}

impl Valve {
    pub fn from_params(p: &Params) -> Self {
        let d6 = p.spool_large_diameter_m;
        let net_area = PI / 4.0 * (d6 * d6 - p.spool_small_diameter_m.powi(2));
        let mu = p.oil_viscosity_Pa_s;
        let cushion_coefficient = net_area * net_area * 12.0 * mu * p.cushion_land_length_m / (PI * d6 * p.cushion_clearance_m.powi(3));
        let topology = Topology::of(p);
        let gap = |diameter: f64, length: f64| Annulus { diameter, length, clearance: p.spool_clearance_m, eccentricity: p.eccentricity, eccentric_shear: p.fit_shear_law == 0.0 }.at(mu);
        // the control land's diameter: A1 is its end face (differential); a pilot seals on d6
        let control_diameter = match topology {
            Topology::Differential => (4.0 * p.control_area_m2 / PI).sqrt(),
            Topology::DoublePilot => d6,
        };
        Valve {
            topology,
            mass: p.spool_mass_kg,
            net_area,
            control_area: p.control_area_m2,
            stroke: p.spool_stroke_m,
            overlap: p.spool_overlap_m,
            port_width: PI * d6,
            port_area_max: PI / 4.0 * p.valve_port_diameter_m.powi(2),
            land: gap(d6, p.spool_land_length_m),
            normal_leak: gap(d6, p.spool_land_length_m),
            control_leak: gap(control_diameter, p.control_land_length_m),
            clamping_coefficient: p.valve_clamping_coefficient,
            friction_coefficient: p.friction_coefficient,
            flow_force_coefficient: JET_VELOCITY_COEFFICIENT * p.spool_jet_angle_deg.to_radians().cos() * p.oil_density_kg_m3 / p.discharge_coefficient,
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

    /// Volumes above their dead volume of the control chamber (pilot 1) and of pilot 2 (m^3).
    /// The control chamber grows as the spool moves to the return position.
    #[inline]
    pub fn control_swept<T: Real>(&self, y: T) -> (T, T) {
        match self.topology {
            Topology::Differential => ((-y + self.stroke) * self.control_area, T::from(0.0)),
            Topology::DoublePilot => (y * self.net_area, (-y + self.stroke) * self.net_area),
        }
    }

    /// Rates at which the spool's motion `w` grows the supply, control, pilot-2 and return
    /// volumes (m^3/s); they sum to zero (the spool is rigid).
    #[inline]
    pub fn displacement_rates<T: Real>(&self, w: T) -> [T; 4] {
        let zero = T::from(0.0);
        match self.topology {
            Topology::Differential => {
                let vented = self.control_area - self.net_area;
                [w * self.net_area, -(w * self.control_area), zero, w * vented]
            }
            Topology::DoublePilot => [zero, w * self.net_area, -(w * self.net_area), zero],
        }
    }

    /// Pressure force along +y.
    #[inline]
    pub fn pressure_force<T: Real>(&self, p: &SpoolPressures<T>) -> T {
        match self.topology {
            Topology::Differential => p.supply * self.net_area - p.control * self.control_area + p.tank * (self.control_area - self.net_area),
            Topology::DoublePilot => (p.control - p.pilot2) * self.net_area,
        }
    }

    /// Steady flow force of one edge of area `a` carrying `q`, toward closing it (magnitude, N).
    #[inline]
    pub fn edge_flow_force<T: Real>(&self, a: T, q: T) -> T {
        q * q / a * self.flow_force_coefficient
    }

    /// Forces along +y at spool position `y`, velocity `w`, with the edge areas and flows
    /// (`flows` in the order of [`PortAreas`]: P->front, front->T, P->rear, rear->T).
    #[inline]
    pub fn forces<T: Real>(&self, y: T, w: T, p: &SpoolPressures<T>, a: &PortAreas<T>, flows: &[T; 4]) -> ValveForces<T> {
        let pressure = self.pressure_force(p);
        // the return-position edges close toward +y, the impact-position edges toward -y
        let flow = self.edge_flow_force(a.p_to_front, flows[0]) + self.edge_flow_force(a.rear_to_tank, flows[3])
            - self.edge_flow_force(a.front_to_tank, flows[1])
            - self.edge_flow_force(a.p_to_rear, flows[2]);
        let clamp = (self.land.clamping_force(p.supply - p.front_chamber, self.clamping_coefficient)
            + self.land.clamping_force(p.supply - p.rear_chamber, self.clamping_coefficient))
            * self.friction_coefficient;
        let sgn = ssign(w, self.smoothing_velocity);
        let friction = self.land.wall_force(T::from(0.0), w) * 2.0 - clamp * sgn;
        // cushion at each end, acting only while moving into it
        let toward_top = (sgn + 1.0) * 0.5;
        let toward_bottom = -toward_top + 1.0;
        let chamfer = CUSHION_CHAMFER * self.cushion_length;
        let engage_bottom = step01(-y + self.cushion_length, chamfer);
        let engage_top = step01(y - (self.stroke - self.cushion_length), chamfer);
        let cushion = -w * self.cushion_coefficient * (engage_bottom * toward_bottom + engage_top * toward_top);
        let stop = self.stops.force(-y, -w) - self.stops.force(y - self.stroke, w);
        let total = pressure + flow + friction + cushion + stop;
        ValveForces { pressure, flow, friction, cushion, stop, total }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::test_drill;

    fn pressures(supply: f64, control: f64, tank: f64) -> SpoolPressures<f64> {
        SpoolPressures { supply, front_chamber: supply, rear_chamber: supply, control, pilot2: 0.0, tank }
    }

    fn closed() -> (PortAreas<f64>, [f64; 4]) {
        (PortAreas { p_to_front: 1e-6, front_to_tank: 1e-6, p_to_rear: 1e-6, rear_to_tank: 1e-6 }, [0.0; 4])
    }

    #[test]
    fn net_area_and_cushion_coefficient() {
        let v = Valve::from_params(&test_drill());
        // reference-numbers.md H: pi/4 (37^2 - 35^2) = 113 mm^2
        assert!((v.net_area / 113.1e-6 - 1.0).abs() < 1e-3);
        // hand value: A^2 12 mu l_c / (pi d6 h_c^3) = (1.131e-4)^2 12 0.03893 0.005 / (pi 0.037 1.25e-13) = 2.05e3 N s/m
        assert!((v.cushion_coefficient / 2.05e3 - 1.0).abs() < 0.01, "{}", v.cushion_coefficient);
    }

    #[test]
    fn differential_forces_by_hand() {
        let p = test_drill();
        let v = Valve::from_params(&p);
        assert_eq!(v.topology, Topology::Differential);
        let (a1, na) = (p.control_area_m2, v.net_area);
        // control drained to tank (2 MPa), supply 15 MPa: toward the impact position with
        // 15e6 A_net - 2e6 A1 + 2e6 (A1 - A_net) = 13e6 A_net
        let f = v.pressure_force(&pressures(15e6, 2e6, 2e6));
        assert!((f - 13e6 * na).abs() < 1e-9 * f.abs());
        // control at supply: back to the return position with -(15 - 2) MPa (A1 - A_net)
        let f = v.pressure_force(&pressures(15e6, 15e6, 2e6));
        assert!((f + 13e6 * (a1 - na)).abs() < 1e-9 * f.abs());
        // uniform pressure: no force
        assert!(v.pressure_force(&pressures(7e6, 7e6, 7e6)).abs() < 1e-9);
        // the spool is rigid: its displacement rates sum to zero
        assert!(v.displacement_rates(2.0).iter().sum::<f64>().abs() < 1e-18);
    }

    #[test]
    fn double_pilot_forces_by_hand() {
        let mut p = test_drill();
        p.valve_topology = 1.0;
        let v = Valve::from_params(&p);
        let pr = SpoolPressures { supply: 15e6, front_chamber: 15e6, rear_chamber: 2e6, control: 12e6, pilot2: 2e6, tank: 2e6 };
        assert!((v.pressure_force(&pr) - 10e6 * 113.1e-6_f64).abs() < 2.0);
        assert!(v.displacement_rates(2.0).iter().sum::<f64>().abs() < 1e-18);
    }

    #[test]
    fn flow_force_is_merritts_and_closes_the_edge() {
        let p = test_drill();
        let v = Valve::from_params(&p);
        // turbulent edge of 50 mm^2 at 15 MPa: 2 C_d C_v cos 69 deg A dp = 0.421 A dp = 316 N
        let (a, dp) = (50e-6, 15e6);
        let q = p.discharge_coefficient * a * (2.0 * dp / p.oil_density_kg_m3).sqrt();
        let expected = 2.0 * 0.6 * 0.98 * 69f64.to_radians().cos() * a * dp;
        assert!((v.edge_flow_force(a, q) / expected - 1.0).abs() < 1e-12);
        assert!((expected - 316.0).abs() < 1.0, "{expected}");
        // an open P->front edge (return position) pushes the spool toward +y, closing it
        let areas = PortAreas { p_to_front: a, front_to_tank: 1e-9, p_to_rear: 1e-9, rear_to_tank: 1e-9 };
        let f = v.forces(0.001, 0.0, &pressures(15e6, 15e6, 0.0), &areas, &[q, 0.0, 0.0, 0.0]);
        assert!((f.flow - expected).abs() < 1e-9 * expected);
        let areas = PortAreas { p_to_front: 1e-9, front_to_tank: 1e-9, p_to_rear: a, rear_to_tank: 1e-9 };
        let f = v.forces(0.005, 0.0, &pressures(15e6, 15e6, 0.0), &areas, &[0.0, 0.0, -q, 0.0]);
        assert!((f.flow + expected).abs() < 1e-9 * expected);
    }

    #[test]
    fn clamping_uses_each_lands_pressure_difference() {
        let v = Valve::from_params(&test_drill());
        let (a, q) = closed();
        let p = SpoolPressures { supply: 15e6, front_chamber: 15e6, rear_chamber: 2e6, control: 0.0, pilot2: 0.0, tank: 2e6 };
        let sliding = v.forces(0.003, 1.0, &p, &a, &q);
        // one land sees 13 MPa, the other none: f tau2 l6 d6 13 MPa (the zero side rounded within 10 kPa)
        let hand = 0.05 * 0.261 * 0.008 * 0.037 * (13e6 + 1e4);
        let shear = 2.0 * v.land.shear * 1.0;
        let clamp = -(sliding.friction + shear) / ssign(1.0, v.smoothing_velocity);
        assert!((clamp / hand - 1.0).abs() < 2e-3, "{clamp} vs {hand}");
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
        let (a, q) = closed();
        let y = v.stroke - 0.2 * v.cushion_length;
        let none = pressures(0.0, 0.0, 0.0);
        let entering = v.forces(y, 3.0, &none, &a, &q);
        let leaving = v.forces(y, -3.0, &none, &a, &q);
        assert!(entering.cushion < -1000.0);
        assert!(leaving.cushion.abs() < 1e-6);
        assert_eq!(v.forces(0.5 * v.stroke, 3.0, &none, &a, &q).cushion, 0.0);
    }

    /// Integrates the spool alone (ports closed, so no flow forces) from `y0` at rest under a
    /// scripted control pressure; returns the time to reach `target` (or None) and the
    /// position after `t_end`.
    fn drive(v: &Valve, pr: &SpoolPressures<f64>, y0: f64, target: f64, t_end: f64) -> (Option<f64>, f64) {
        let (a, q) = closed();
        let (mut y, mut w, mut t, dt) = (y0, 0.0, 0.0, 2e-8);
        let mut arrived = None;
        let accel = |y: f64, w: f64| v.forces(y, w, pr, &a, &q).total / v.mass;
        while t < t_end {
            // midpoint rule at 20 ns: the stiffest motion, the spool on its stop (1e8 N/m, 0.5 kg), has a 0.44 ms period
            let (k1y, k1w) = (w, accel(y, w));
            let (ym, wm) = (y + 0.5 * dt * k1y, w + 0.5 * dt * k1w);
            y += dt * wm;
            w += dt * accel(ym, wm);
            t += dt;
            if arrived.is_none() && (target - y0) * (y - target) >= 0.0 {
                arrived = Some(t);
            }
        }
        (arrived, y)
    }

    #[test]
    fn scripted_control_pressure_switches_both_ways_alike_and_holds() {
        let v = Valve::from_params(&test_drill());
        let (ps, pt) = (18e6, 2e6);
        let far = v.stroke - v.cushion_length;
        // undamped travel to the far cushion under (p_s - p_t)(A6 - A7): sqrt(2 s m / F)
        let force = (ps - pt) * v.net_area;
        let ideal = (2.0 * far * v.mass / force).sqrt();
        // drained control chamber: from the return to the impact position
        let (to_impact, _) = drive(&v, &pressures(ps, pt, pt), 0.0, far, 4e-3);
        // control at supply: back to the return position
        let (to_return, _) = drive(&v, &pressures(ps, ps, pt), v.stroke, v.cushion_length, 4e-3);
        let (ti, tr) = (to_impact.expect("reaches the impact position"), to_return.expect("returns"));
        // friction (viscous and clamping) only slows it a little; A1 = 2 (A6 - A7) makes both alike
        for t in [ti, tr] {
            assert!(t > ideal && t < 1.1 * ideal, "{t} s against the undamped {ideal} s");
        }
        assert!((ti / tr - 1.0).abs() < 0.02, "{ti} vs {tr}");
        // trapped between the holes at the level that balances the spool, a little above it:
        // the spool stays on its return stop
        let hold = 0.5 * (ps + pt) + 0.5e6;
        let (_, y_end) = drive(&v, &pressures(ps, hold, pt), 0.0, far, 4e-3);
        assert!(y_end < 1e-5, "crept to {y_end}");
        // ... and below it the spool leaves: the trapped pressure is what holds it, not friction
        let (left, _) = drive(&v, &pressures(ps, 0.5 * (ps + pt) - 1.5e6, pt), 0.0, far, 10e-3);
        assert!(left.is_some());
    }
}
