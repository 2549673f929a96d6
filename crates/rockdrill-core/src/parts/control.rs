//! The signal ports of the differential valve's one control chamber (physics-notes §1.1a,
//! §3.6, §3.9): the piston itself feeds, traps and drains it.
//!
//! * The **stroke signal** port opens when the piston comes within `x_s` (8 mm) of the impact
//!   point and connects the control chamber to high-pressure oil (the normal-pressure oil of
//!   the supply: after the rebound "the normal pressure oil chamber closes");
//! * the **return signal** port opens at `x = S_R` on the return stroke and drains the control
//!   chamber to the middle groove (return);
//! * in between the chamber is trapped, and loses or gains oil only through the piston's
//!   clearance: the land still covering each port, of length `S_R - x` (to the drain) and
//!   `x - x_s` (to the supply), leaks by the annulus law with eccentricity,
//!   `G = pi d h^3 (1 + 1.5 eps^2) / (12 mu L)`. As the piston nears S_R the drain land gets short
//!   and the trapped pressure falls before the port opens: the early return the paper saw on
//!   its rig. The land's Couette drag is left out: the piston drags oil into the chamber through
//!   one land and out through the other at the same rate (same collar, same clearance), so it
//!   cancels while the chamber is trapped.
//!
//! Each port is a groove in the rear collar's bore (diameter `d3`, so the land leaks over the
//! full circumference) uncovered by the piston edge, `A_edge = pi d3 s`, in series with the
//! signal orifice d0 that joins the groove to the control passage:
//! `1/A^2 = 1/A_edge^2 + 1/A_0^2` (two turbulent orifices in series, physics-notes §3.7).
//! The land length is floored at `MIN_LAND` (where the edge reaches the groove the orifices
//! take over).

use crate::fluid::annulus::Annulus;
use crate::params::Params;
use crate::real::{smax0, Real};
use super::EDGE_SMOOTHING;
use std::f64::consts::PI;

/// Shortest leaking land (m): the land is gone once the edge reaches the groove.
pub const MIN_LAND: f64 = 0.5e-3;

#[derive(Debug, Clone, Copy)]
pub struct ControlPorts {
    /// x_s: the stroke signal opens below this piston position.
    pub feed_position: f64,
    /// S_R: the return signal opens above this piston position.
    pub drain_position: f64,
    /// pi d3, the groove edge's opening per unit travel (m).
    pub edge_width: f64,
    /// Area of the signal orifice d0 (m^2).
    pub orifice_area: f64,
    /// `G L` of the covering land (m^4/s/Pa): conductance times length.
    pub land_conductance_length: f64,
}

/// Openings (m^2) and covering-land conductances (m^3/s/Pa) at one piston position.
#[derive(Debug, Clone, Copy)]
pub struct ControlOpenings<T> {
    /// Supply -> control chamber (stroke signal).
    pub feed_area: T,
    /// Control chamber -> return (return signal).
    pub drain_area: T,
    pub feed_land: T,
    pub drain_land: T,
}

impl ControlPorts {
    pub fn from_params(p: &Params) -> Self {
        let land = Annulus { diameter: p.rear_collar_diameter_m, length: 1.0, clearance: p.rear_collar_clearance_m, eccentricity: p.eccentricity, eccentric_shear: true };
        ControlPorts {
            feed_position: p.stroke_signal_position_m,
            drain_position: p.return_signal_position_m,
            edge_width: PI * p.rear_collar_diameter_m,
            orifice_area: PI / 4.0 * p.signal_hole_diameter_m.powi(2),
            land_conductance_length: land.conductance(p.oil_viscosity_Pa_s),
        }
    }

    /// The groove edge in series with the signal orifice, for an edge opened by `s`.
    #[inline]
    fn port_area<T: Real>(&self, s: T) -> T {
        let edge = smax0(s, EDGE_SMOOTHING) * self.edge_width;
        let a0 = self.orifice_area;
        edge * a0 / (edge * edge + a0 * a0).sqrt()
    }

    /// Conductance of a covering land of length `len` (m; negative once the port is open).
    #[inline]
    fn land<T: Real>(&self, len: T) -> T {
        (smax0(len, EDGE_SMOOTHING) + MIN_LAND).recip() * self.land_conductance_length
    }

    #[inline]
    pub fn openings<T: Real>(&self, x: T) -> ControlOpenings<T> {
        let feed = -x + self.feed_position;
        let drain = x - self.drain_position;
        ControlOpenings { feed_area: self.port_area(feed), drain_area: self.port_area(drain), feed_land: self.land(-feed), drain_land: self.land(-drain) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::test_drill;

    #[test]
    fn ports_open_at_their_positions_and_are_closed_between() {
        let p = test_drill();
        let c = ControlPorts::from_params(&p);
        let a0 = PI / 4.0 * 9e-6;
        // wide open: the d0 orifice limits (the groove edge is 254 mm wide)
        let o = c.openings(0.0);
        assert!((o.feed_area / a0 - 1.0).abs() < 1e-3 && o.drain_area < 1e-9);
        let o = c.openings(p.return_signal_position_m + 2e-3);
        assert!((o.drain_area / a0 - 1.0).abs() < 1e-3 && o.feed_area < 1e-9);
        // trapped in between (the smoothed edge leaves under 0.001 mm^2, 0.01 % of d0)
        let o = c.openings(0.5 * (p.return_signal_position_m + p.stroke_signal_position_m));
        assert!(o.feed_area < 1e-9 && o.drain_area < 1e-9);
        // 0.05 mm past the edge: pi 81 mm 0.05 mm = 12.7 mm^2 in series with 7.07 mm^2 (the
        // edge smoothing adds 0.25 % to the opening)
        let e: f64 = PI * 0.081 * 0.05e-3;
        let o = c.openings(p.return_signal_position_m + 0.05e-3);
        assert!((o.drain_area / (e * a0 / (e * e + a0 * a0).sqrt()) - 1.0).abs() < 0.003, "{}", o.drain_area);
    }

    #[test]
    fn covering_land_leaks_by_the_annulus_law() {
        let p = test_drill();
        let c = ControlPorts::from_params(&p);
        // 10 mm before S_R: pi 0.081 (1e-5)^3 (1 + 1.5 0.81) / (12 0.03893 (10 + 0.5) mm)
        let x = p.return_signal_position_m - 10e-3;
        let hand = PI * 0.081 * 1e-15 * (1.0 + 1.5 * 0.81) / (12.0 * 0.03893 * 10.5e-3);
        let o = c.openings(x);
        assert!((o.drain_land / hand - 1.0).abs() < 1e-6, "{} vs {hand}", o.drain_land);
        // at 15 MPa that is 1.7 mL/s... about 0.1 L/min
        assert!((o.drain_land * 15e6 * 60_000.0 - 0.103).abs() < 0.002, "{}", o.drain_land * 15e6 * 60_000.0);
        // the land toward the supply is x - x_s long
        let hand_feed = PI * 0.081 * 1e-15 * (1.0 + 1.5 * 0.81) / (12.0 * 0.03893 * (x - p.stroke_signal_position_m + 0.5e-3));
        assert!((o.feed_land / hand_feed - 1.0).abs() < 1e-6);
        // the drain land shortens as the piston nears S_R
        assert!(c.openings(p.return_signal_position_m - 1e-3).drain_land > 5.0 * o.drain_land);
    }
}
