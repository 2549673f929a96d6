//! The assembled machine ("M1" of physics-notes §8, with the paper's valve and passages of
//! §1.1a): 18 states, the right-hand side, the power terms of the energy audit and the event
//! functions. Knows nothing of the solver.
//!
//! Nodes and their balances (`V/beta_e dp/dt = sum of inflows - dV/dt`, gauge pressures):
//! supply (pump, relief, HP line, the valve's normal chamber with its leakage Qu1 and the
//! spool's displacement, the stroke signal), the valve chambers P2 and P4 (metering edges, the
//! passages), front and rear chambers (passages, piston fits, piston motion; the double-pilot
//! signal holes), the control chamber or pilot 1 and pilot 2 (signal ports, leakage Qu2, spool
//! motion) and the return node (valve T, signal drains, middle groove, LP line, return line).
//! The passages from P2 and P4 to the chambers (d x l) carry their flows as states (inertance), or
//! (resistive) pass the flow their loss law gives for the pressure drop at once.


mod mode;
mod state;
#[cfg(test)]
mod tests;

pub use mode::*;
pub use state::*;

use crate::error::ParamError;
use crate::fluid::bulk::log_pressure_rate;
use crate::fluid::orifice::{orifice_flow, slot_flow};
use crate::fluid::{Oil, P_ATM};
use crate::outputs::power_terms;
use crate::params::Params;
use crate::parts::accumulator::Accumulator;
use crate::parts::contact::Impact;
use crate::parts::control::ControlPorts;
use crate::parts::line::{Bores, Line};
use crate::parts::piston::{Piston, PistonForces, PistonPressures, FRONT_COLLAR, FRONT_ROD, REAR_COLLAR, REAR_ROD};
use crate::parts::signal::SignalPort;
use crate::parts::supply::Supply;
use crate::parts::valve::{PortAreas, SpoolPressures, Topology, Valve, ValveForces};
use crate::real::{c, Dual64, Real};
use crate::sparsity::{COLOURS, N_COLOURS, READS};
use crate::wave::{Steel, SteelKind};
use num_dual::{Derivative, DualSVec64};
use nalgebra::SVector;

/// A dual number with one derivative lane per Jacobian colour.
type JacobianDual = DualSVec64<N_COLOURS>;

power_terms! {
    P_INPUT = "hydraulic_input", Input; "Pump power: supply pressure x pump flow"
    P_RELIEF_VALVE = "relief_valve", Loss; "Throttling in the relief valve"
    P_VALVE_PORTS = "valve_ports", Loss; "Throttling at the valve's metering edges (less the flow force's work on the spool)"
    P_SIGNAL_HOLES = "signal_holes", Loss; "Throttling in the signal holes and their drains"
    P_PISTON_FITS = "piston_fits", Loss; "Leakage and viscous shear in the piston's four fits"
    P_PISTON_SEALS = "piston_seals", Loss; "Friction of the two rod seals"
    P_PISTON_CLAMPING = "piston_clamping", Loss; "Friction from hydraulic clamping of the piston"
    P_CASING = "casing_strikes", Loss; "The piston striking the casing at its maximum stroke S_max (the rear stop's damping)"
    P_SPOOL_FRICTION = "spool_friction", Loss; "Viscous and clamping friction of the spool"
    P_SPOOL_CUSHIONS = "spool_cushions_and_stops", Loss; "The spool's cushions and end stops"
    P_VALVE_LEAKAGE = "valve_leakage", Loss; "Leakage across the valve's and control chamber's lands"
    P_ACCUMULATOR_LINES = "accumulator_lines", Loss; "Losses in the HP and LP accumulator lines"
    P_RETURN_LINE = "return_line", Loss; "The return line to tank"
    P_PASSAGES = "passages", Loss; "The drilled passages between valve and chambers"
    P_COMPRESSION = "oil_compression", Storage; "Work of compressing the oil in the nodes (stored)"
}

/// The options of `passage_model`.
pub const PASSAGES_INERTIAL: f64 = 0.0;
pub const PASSAGES_NONE: f64 = 1.0;
pub const PASSAGES_RESISTIVE: f64 = 2.0;

/// Everything the equations compute at one state, in SI.
#[derive(Debug, Clone, Copy)]
pub struct Eval<T> {
    pub dydt: [T; N_STATES],
    /// d ln(p_abs)/dt of the pressure nodes (the solver's pressure coordinates).
    pub dlnp: [T; N_PRESSURES],
    pub ports: PortAreas<T>,
    /// Valve edge flows: P->P2, P2->T, P->P4, P4->T.
    pub port_flows: [T; 4],
    /// Signal openings (return-signal pressure side, drain side; stroke-signal pressure side,
    /// drain side). Differential: the return signal's drain in slot 0, the stroke signal's
    /// feed in slot 2.
    pub signal_areas: [T; 4],
    /// Into the control chamber (pilot 1), out of it to the return, into pilot 2, out of it
    /// (m^3/s; differential: the feed and drain with their lands' leakage).
    pub signal_flows: [T; 4],
    pub relief_flow: T,
    pub return_flow: T,
    pub piston: PistonForces<T>,
    pub valve: ValveForces<T>,
    pub powers: [T; N_POWERS],
    pub hp_pressure: T,
    pub lp_pressure: T,
}

/// Stored energies that are functions of the state (J).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StoredEnergy {
    pub piston_kinetic: f64,
    pub spool_kinetic: f64,
    pub accumulators: f64,
    pub line_kinetic: f64,
    pub stops: f64,
    pub gravity: f64,
}

impl StoredEnergy {
    pub fn total(&self) -> f64 {
        self.piston_kinetic + self.spool_kinetic + self.accumulators + self.line_kinetic + self.stops + self.gravity
    }
}

#[derive(Debug, Clone)]
pub struct Model {
    pub params: Params,
    pub oil: Oil,
    pub piston: Piston,
    pub valve: Valve,
    pub return_signal: SignalPort,
    pub stroke_signal: SignalPort,
    pub control_ports: ControlPorts,
    pub hp: Accumulator,
    pub lp: Accumulator,
    pub hp_line: Line,
    pub lp_line: Line,
    /// The d x l passages from the valve chambers to each piston chamber (all of one side's
    /// bores together).
    pub passage: Line,
    pub supply: Supply,
    pub impact: Impact,
    /// The piston and drill steel in cells, for the wave contact (`contact_model = "wave"`).
    pub steel: Option<Steel>,
}

impl Model {
    pub fn new(p: &Params) -> Result<Self, ParamError> {
        p.validate()?;
        let oil = Oil {
            density: p.oil_density_kg_m3,
            viscosity: p.oil_viscosity_Pa_s,
            bulk_modulus: p.oil_bulk_modulus_Pa,
            air_fraction: p.entrained_air_fraction,
            discharge_coefficient: p.discharge_coefficient,
            critical_reynolds: p.orifice_critical_reynolds,
            min_transition_pressure: p.orifice_min_transition_pressure_Pa,
        };
        let bores = |diameter: f64, length: f64, count: f64| Bores { diameter, length, count, density: p.oil_density_kg_m3, viscosity: p.oil_viscosity_Pa_s };
        let line = || bores(p.acc_line_diameter_m, p.acc_line_length_m, 1.0).constant(p.acc_line_friction_factor, p.acc_line_minor_loss);
        let passages = bores(p.passage_diameter_m, p.passage_length_m, p.passage_count);
        let acc = |p0: f64, v0: f64| Accumulator::new(p0, v0, p.gas_polytropic_exponent, p.acc_min_gas_fraction, p.acc_screen_volume_m3, &oil, line().inertance);
        let port = |position: f64, direction: f64| SignalPort { position, direction, hole_diameter: p.signal_hole_diameter_m, overlap: p.signal_overlap_m };
        let piston = Piston::from_params(p);
        if p.return_volume_m3 <= piston.area_middle.abs() * p.max_stroke_m {
            return Err(ParamError::new("return_volume_m3", p.return_volume_m3,
                format!("must exceed the middle groove's swept volume ({:e} m^3)", piston.area_middle.abs() * p.max_stroke_m)));
        }
        Ok(Model {
            params: p.clone(),
            oil,
            piston,
            valve: Valve::from_params(p),
            return_signal: port(p.return_signal_position_m, 1.0),
            stroke_signal: port(p.stroke_signal_position_m, -1.0),
            control_ports: ControlPorts::from_params(p),
            hp: acc(p.hp_precharge_Pa, p.hp_volume_m3),
            lp: acc(p.lp_precharge_Pa, p.lp_volume_m3),
            hp_line: line(),
            lp_line: line(),
            passage: match p.passage_flow_law as usize {
                0 => passages.constant(p.passage_friction_factor, p.passage_minor_loss),
                1 => passages.churchill(p.passage_roughness_m, p.passage_minor_loss),
                _ => passages.laminar_only(),
            },
            supply: Supply::new(p.pump_flow_m3_s, p.relief_pressure_Pa, p.relief_override_Pa, p.return_line_drop_Pa,
                p.return_line_law == 1.0, p.return_back_pressure_Pa, &oil),
            impact: Impact::from_params(p),
            steel: if p.contact_model == 0.0 { Some(Steel::from_params(p, SteelKind::Drill)?) } else { None },
        })
    }

    /// The start: oil at rest at 0 gauge everywhere, piston resting on the shank, spool in the
    /// return position, accumulators at pre-charge with their diaphragms on the screens.
    pub fn initial_state(&self) -> [f64; N_STATES] {
        let mut y = [0.0; N_STATES];
        y[VH] = self.hp.oil_at_pressure(0.0);
        y[VL] = self.lp.oil_at_pressure(0.0);
        y
    }

    /// All quantities at state `y` (SI) in piston mode `mode`. Inlined into each caller so that
    /// what a caller does not use (the power terms, for the right-hand side) is not computed.
    #[inline(always)]
    pub fn evaluate<T: Real>(&self, mode: &Mode, y: &[T; N_STATES]) -> Eval<T> {
        let (p, oil) = (&self.params, &self.oil);
        let frozen = matches!(mode.piston, PistonMode::Held { .. } | PistonMode::Resting);
        let valve_fixed = mode.valve != ValveMode::Dynamic;
        let x = y[X];
        let v = match mode.piston {
            PistonMode::Free => y[V],
            PistonMode::Contact { t0, v0, accel, now } => c(v0 + accel * (now - t0)),
            _ => c(0.0),
        };
        let (spool_y, w) = (y[Y], y[W]);
        let (ps, pf, pr, pc1, pc2, pt, pa, pb) = (y[PS], y[PF], y[PR], y[PC1], y[PC2], y[PT], y[PA], y[PB]);
        let zero: T = c(0.0);

        // valve edges: the normal chamber (supply) to the valve chambers, those to the return;
        // the valve chambers P2, P4 feed the piston chambers through the passages, whose flow is
        // a state (inertial) or follows the pressure drop at once (resistive); without passages
        // the edges open straight into the piston chambers
        let passages = p.passage_model != PASSAGES_NONE;
        let inertial = p.passage_model == PASSAGES_INERTIAL;
        let (pa, pb) = if passages { (pa, pb) } else { (pf, pr) };
        let ports = self.valve.port_areas(spool_y);
        let slot = |a: T, dp: T| slot_flow(a, self.valve.port_width, dp, oil);
        let q_pa = slot(ports.p_to_front, ps - pa);
        let q_at = slot(ports.front_to_tank, pa - pt);
        let q_pb = slot(ports.p_to_rear, ps - pb);
        let q_bt = slot(ports.rear_to_tank, pb - pt);
        let port_flows = [q_pa, q_at, q_pb, q_bt];
        // into the piston chambers: the passage flows, or the edges' net flows
        let (qa, qb) = match (passages, inertial) {
            (true, true) => (y[QA], y[QB]),
            (true, false) => (self.passage.flow(pa - pf), self.passage.flow(pb - pr)),
            _ => (q_pa - q_at, q_pb - q_bt),
        };
        // the normal chamber's leakage Qu1, the control chamber's (pilots') Qu2
        let q_u1 = self.valve.normal_leak.flow(ps - pt, zero);
        let q_u2 = self.valve.control_leak.flow(pc1 - pt, zero);

        // signal ports. Flows: [into PC1 (pressure side), PC1 -> T, into PC2, PC2 -> T]
        let differential = self.valve.topology == Topology::Differential;
        let (signal_areas, signal_flows, q_leak2) = if differential {
            // feed from the supply at the stroke signal, drain at the return signal, the lands between
            let o = self.control_ports.openings(x);
            let feed = orifice_flow(o.feed_area, ps - pc1, oil) + (ps - pc1) * o.feed_land;
            let drain = orifice_flow(o.drain_area, pc1 - pt, oil) + (pc1 - pt) * o.drain_land;
            ([o.drain_area, zero, o.feed_area, zero], [feed, drain, zero, zero], zero)
        } else {
            // pilot 1 from the front chamber, pilot 2 from the rear chamber
            let (a_rp, a_rd) = self.return_signal.areas(x);
            let (a_sp, a_sd) = self.stroke_signal.areas(x);
            let flows = [orifice_flow(a_rp, pf - pc1, oil), orifice_flow(a_rd, pc1 - pt, oil), orifice_flow(a_sp, pr - pc2, oil), orifice_flow(a_sd, pc2 - pt, oil)];
            ([a_rp, a_rd, a_sp, a_sd], flows, self.valve.control_leak.flow(pc2 - pt, zero))
        };
        let [q_in1, q_out1, q_in2, q_out2] = signal_flows;
        // where pilot 1's feed comes from: the supply (differential) or the front chamber
        let (from_supply, from_front) = if differential { (q_in1, zero) } else { (zero, q_in1) };
        let source1 = if differential { ps } else { pf };

        // supply and return
        let q_rv = self.supply.relief_flow(ps);
        let q_ret = self.supply.return_flow(pt, oil);
        let q_pump = p.pump_flow_m3_s;

        // piston
        let pf_forces = self.piston.forces(x, v, PistonPressures { front: pf, rear: pr, middle: pt });
        let fits = pf_forces.fit_flows;
        // valve spool
        let spool_p = SpoolPressures { supply: ps, front_chamber: pa, rear_chamber: pb, control: pc1, pilot2: pc2, tank: pt };
        let vf = self.valve.forces(spool_y, w, &spool_p, &ports, &port_flows);
        let [dv_s, dv_c1, dv_c2, dv_t] = self.valve.displacement_rates(w);

        // accumulators
        let (vh, qh, vl, ql) = (y[VH], y[QH], y[VL], y[QL]);
        let p_hp = self.hp.pressure(vh);
        let p_lp = self.lp.pressure(vl);

        // node volumes and their rates of change
        let (sw1, sw2) = self.valve.control_swept(spool_y);
        let vol_f = x * self.piston.area_front + p.front_dead_volume_m3;
        let vol_r = (-x + p.max_stroke_m) * self.piston.area_rear + p.rear_dead_volume_m3;
        let vol_t = -(x * self.piston.area_middle) + p.return_volume_m3;
        let vol_c1 = sw1 + p.pilot_dead_volume_m3;
        let vol_c2 = sw2 + p.pilot_dead_volume_m3;
        let vol_v = c(p.valve_chamber_volume_m3);

        let net_s = -q_rv - qh - q_pa - q_pb - q_u1 - from_supply - dv_s + q_pump;
        let net_a = q_pa - q_at - qa;
        let net_b = q_pb - q_bt - qb;
        let net_f = qa - from_front + fits[FRONT_ROD] - fits[FRONT_COLLAR] - v * self.piston.area_front;
        let net_r = qb - q_in2 + fits[REAR_COLLAR] - fits[REAR_ROD] + v * self.piston.area_rear;
        let net_c1 = q_in1 - q_out1 - q_u2 - dv_c1;
        let net_c2 = q_in2 - q_out2 - q_leak2 - dv_c2;
        let net_t = q_at + q_bt + q_out1 + q_out2 + q_u1 + q_u2 + q_leak2 + fits[FRONT_COLLAR] - fits[REAR_COLLAR] - ql - q_ret
            + v * self.piston.area_middle
            - dv_t;

        let nodes = [
            (ps, net_s, c(p.supply_volume_m3)), (pf, net_f, vol_f), (pr, net_r, vol_r), (pc1, net_c1, vol_c1),
            (pc2, net_c2, vol_c2), (pt, net_t, vol_t), (pa, net_a, vol_v), (pb, net_b, vol_v),
        ];
        let mut dlnp = [zero; N_PRESSURES];
        let mut dp = [zero; N_PRESSURES];
        for (k, &(pres, net, vol)) in nodes.iter().enumerate() {
            let absent = (k == PC2 - PS && differential) || (!passages && (k == PA - PS || k == PB - PS));
            if absent {
                continue; // no pilot 2, or no valve chambers: a constant state
            }
            dlnp[k] = log_pressure_rate(pres, net, vol, oil);
            dp[k] = dlnp[k] * (pres + P_ATM);
        }

        let mut dydt = [zero; N_STATES];
        if !frozen {
            dydt[X] = v;
            // in contact the velocity is given: the state V waits for the release
            if matches!(mode.piston, PistonMode::Free) {
                dydt[V] = pf_forces.total * (1.0 / self.piston.mass);
            }
        }
        if !valve_fixed {
            dydt[Y] = w;
            dydt[W] = vf.total * (1.0 / self.valve.mass);
        }
        dydt[PS..PS + N_PRESSURES].copy_from_slice(&dp);
        dydt[VH] = qh;
        let hp_loss = self.hp_line.loss(qh) + qh * self.hp.contact_damping(vh);
        let lp_loss = self.lp_line.loss(ql) + ql * self.lp.contact_damping(vl);
        dydt[QH] = (ps - p_hp - hp_loss) * (1.0 / self.hp_line.inertance);
        dydt[VL] = ql;
        dydt[QL] = (pt - p_lp - lp_loss) * (1.0 / self.lp_line.inertance);
        let (qa_loss, qb_loss) = match (passages, inertial) {
            (true, true) => (self.passage.loss(qa), self.passage.loss(qb)),
            (true, false) => (pa - pf, pb - pr),
            _ => (zero, zero),
        };
        if inertial {
            dydt[QA] = (pa - pf - qa_loss) * (1.0 / self.passage.inertance);
            dydt[QB] = (pb - pr - qb_loss) * (1.0 / self.passage.inertance);
        }

        // power terms
        let mut powers = [zero; N_POWERS];
        powers[P_INPUT] = ps * q_pump;
        powers[P_RELIEF_VALVE] = ps * q_rv;
        // the edges' dissipation, less the work their jets do on the spool (flow forces)
        powers[P_VALVE_PORTS] = (ps - pa) * q_pa + (pa - pt) * q_at + (ps - pb) * q_pb + (pb - pt) * q_bt - vf.flow * w;
        powers[P_SIGNAL_HOLES] = (source1 - pc1) * q_in1 + (pc1 - pt) * q_out1 + (pr - pc2) * q_in2 + (pc2 - pt) * q_out2;
        let mut fit_loss = zero;
        for i in 0..4 {
            let shear = self.piston.fits[i].wall_force(pf_forces.fit_dp[i], v);
            fit_loss += pf_forces.fit_dp[i] * fits[i] - shear * v;
        }
        powers[P_PISTON_FITS] = fit_loss;
        powers[P_PISTON_SEALS] = -(pf_forces.seal_friction * v);
        powers[P_PISTON_CLAMPING] = -(pf_forces.clamping_friction * v);
        powers[P_CASING] = self.piston.rear_stop.dissipation(x - self.piston.max_stroke, v);
        powers[P_SPOOL_FRICTION] = -(vf.friction * w);
        powers[P_SPOOL_CUSHIONS] = -(vf.cushion * w) + self.valve.stops.dissipation(-spool_y, -w) + self.valve.stops.dissipation(spool_y - self.valve.stroke, w);
        powers[P_VALVE_LEAKAGE] = (ps - pt) * q_u1 + (pc1 - pt) * q_u2 + (pc2 - pt) * q_leak2;
        powers[P_ACCUMULATOR_LINES] = hp_loss * qh + lp_loss * ql;
        powers[P_RETURN_LINE] = pt * q_ret;
        powers[P_PASSAGES] = qa_loss * qa + qb_loss * qb;
        // p V/beta_e dp/dt, which is p times the node's net inflow
        powers[P_COMPRESSION] = nodes.iter().fold(zero, |acc, &(pres, net, _)| acc + pres * net);

        Eval {
            dydt,
            dlnp,
            ports,
            port_flows,
            signal_areas,
            signal_flows,
            relief_flow: q_rv,
            return_flow: q_ret,
            piston: pf_forces,
            valve: vf,
            powers,
            hp_pressure: p_hp,
            lp_pressure: p_lp,
        }
    }

    /// Right-hand side in solver coordinates.
    pub fn rhs_scaled(&self, mode: &Mode, ys: &[f64], out: &mut [f64]) {
        let e = self.evaluate(mode, &unscale(ys));
        rate_to_solver(&e, out);
    }

    /// Exact Jacobian-vector product in solver coordinates, by forward-mode dual numbers
    /// through the same equations (and the coordinate map).
    pub fn jvp_scaled(&self, mode: &Mode, ys: &[f64], dir: &[f64], out: &mut [f64]) {
        let e = self.evaluate(mode, &unscale(&dual_direction(ys, dir)));
        let mut d = [Dual64::from(0.0); N_STATES];
        rate_to_solver(&e, &mut d);
        for i in 0..N_STATES {
            out[i] = d[i].eps;
        }
    }

    /// The whole Jacobian `jac[i][j] = d f_i / d y_j` in solver coordinates, in one pass of
    /// dual numbers with one lane per colour of [`crate::sparsity`]: columns of one colour never
    /// meet in a row, so each lane's value in a row belongs to the one column the row reads.
    pub fn jacobian_scaled(&self, mode: &Mode, ys: &[f64], jac: &mut [[f64; N_STATES]; N_STATES]) {
        let mut y = [JacobianDual::from(0.0); N_STATES];
        for j in 0..N_STATES {
            y[j] = JacobianDual::new(ys[j], Derivative::some(SVector::ith(COLOURS[j], 1.0)));
        }
        let e = self.evaluate(mode, &unscale(&y));
        let mut d = [JacobianDual::from(0.0); N_STATES];
        rate_to_solver(&e, &mut d);
        for (i, (row, di)) in jac.iter_mut().zip(&d).enumerate() {
            row.fill(0.0);
            if let Some(g) = &di.eps.0 {
                for &j in READS[i] {
                    row[j] = g[COLOURS[j]];
                }
            }
        }
    }

    /// Power terms (W) at SI state `y`.
    pub fn powers(&self, mode: &Mode, y: &[f64; N_STATES]) -> [f64; N_POWERS] {
        self.evaluate(mode, y).powers
    }

    /// Event function of the current mode: impact (`x` reaches 0), end of the hold, or lift-off
    /// from rest (the net pressure force turns rearward).
    /// Impact is located 1 nm past contact so that a piston leaving the shank from x = 0 does
    /// not start on the event surface. The second function is the ideal valve's switch to the
    /// impact position (the piston reaching the return signal); it never fires otherwise. Indexed by
    /// [`Event`].
    /// Takes the solver's state `ys` and converts only what it reads (it runs at every step).
    pub fn event_functions(&self, mode: &Mode, t: f64, ys: &[f64]) -> [f64; N_EVENTS] {
        let x = unscale_one(ys[X], X);
        let piston = match mode.piston {
            PistonMode::Free => (x + 1e-9) * 1e3,
            PistonMode::Held { release_time, .. } => (release_time - t) * 1e3,
            // the driver ends the wave contact (it steps the waves after every solver step)
            PistonMode::Contact { .. } => 1.0,
            PistonMode::Resting => (self.lift_force(&unscale(ys)) - LIFT_THRESHOLD_N) * 1e-3,
        };
        let valve = match mode.valve {
            ValveMode::IdealReturn => (self.params.return_signal_position_m - x) * 1e3,
            _ => 1.0,
        };
        let mut g = [0.0; N_EVENTS];
        g[Event::Piston as usize] = piston;
        g[Event::IdealValve as usize] = valve;
        g
    }

    /// Net rearward pressure-and-gravity force on a piston at rest (N).
    pub fn lift_force(&self, y: &[f64; N_STATES]) -> f64 {
        self.piston.lift_force(PistonPressures { front: y[PF], rear: y[PR], middle: y[PT] })
    }

    /// Energies stored in the state's kinetic and potential terms.
    pub fn stored_energy(&self, mode: &Mode, y: &[f64; N_STATES]) -> StoredEnergy {
        let v = if matches!(mode.piston, PistonMode::Free) { y[V] } else { 0.0 };
        StoredEnergy {
            piston_kinetic: 0.5 * self.piston.mass * v * v,
            spool_kinetic: 0.5 * self.valve.mass * y[W] * y[W],
            accumulators: self.hp.potential(y[VH]) + self.lp.potential(y[VL]),
            line_kinetic: 0.5 * (self.hp_line.inertance * y[QH] * y[QH] + self.lp_line.inertance * y[QL] * y[QL]
                + self.passage.inertance * (y[QA] * y[QA] + y[QB] * y[QB])),
            stops: self.piston.rear_stop.energy(y[X] - self.piston.max_stroke)
                + self.valve.stops.energy(-y[Y])
                + self.valve.stops.energy(y[Y] - self.valve.stroke),
            gravity: -self.piston.gravity_force * y[X],
        }
    }
}

