//! Watches the run step by step and turns it into impacts, blow rows and energy snapshots.
//! Crossings between accepted steps are placed by linear interpolation (steps are ~10 us,
//! the quantities move over ms).

use super::energy::Snapshot;
use super::{Blow, ImpactEvent, WaveBlow};
use crate::fluid::bulk::P_CAVITY;
use crate::fluid::P_ATM;
use crate::model::{Model, N_STATES, PC1, PC2, PF, PR, PS, QH, V, X, Y};


/// The spool has arrived when it has made this share of its travel: the approach through the
/// end cushion is gradual (a viscous pocket), so the full travel is reached only as the spool
/// settles; 95 % is the usual settling mark of a step response, and it is past the cushion's
/// entry for every cushion shorter than a twentieth of the travel.
pub const ARRIVAL_SHARE: f64 = 0.95;

#[derive(Debug, Clone, Copy)]
struct Cycle {
    start: f64,
    stroke: f64,
    switch_return: f64,
    cushion_return: f64,
    casing_strikes: usize,
    casing_strike_velocity: f64,
    peak_f: (f64, f64),
    peak_r: (f64, f64),
    peak_c1: f64,
    peak_c2: f64,
    peak_s: f64,
    min_s: f64,
    min_chamber: f64,
    peak_qh: f64,
    vacuum_f: f64,
    vacuum_r: f64,
}

impl Cycle {
    fn new(start: f64) -> Self {
        Cycle {
            start, stroke: 0.0, switch_return: f64::NAN, cushion_return: f64::NAN, casing_strikes: 0, casing_strike_velocity: 0.0,
            peak_f: (f64::MIN, start), peak_r: (f64::MIN, start),
            peak_c1: f64::MIN, peak_c2: f64::MIN, peak_s: f64::MIN, min_s: f64::MAX, min_chamber: f64::MAX, peak_qh: 0.0,
            vacuum_f: 0.0, vacuum_r: 0.0,
        }
    }
}

pub struct Recorder<'m> {
    model: &'m Model,
    cycle: Cycle,
    last: Option<(f64, [f64; N_STATES])>,
    /// The return signal's opening, until the spool enters its cushion and until it arrives.
    return_signal_at: [Option<f64>; 2],
    /// The stroke signal's opening, likewise.
    stroke_signal_at: [Option<f64>; 2],
    /// (signal time, time to the cushion, time to arrival) of a valve reset that finished
    /// before its blow was recorded.
    pending_reset: Option<(f64, [f64; 2])>,
    beyond_return_signal: bool,
    last_primary: Option<f64>,
    pub impacts: Vec<ImpactEvent>,
    pub blows: Vec<Blow>,
    pub snapshots: Vec<Snapshot>,
    pub tool_energy: f64,
    pub held_energy: f64,
}

fn crossing(t0: f64, a0: f64, t1: f64, a1: f64, level: f64) -> f64 {
    if a1 == a0 { t1 } else { t0 + (level - a0) / (a1 - a0) * (t1 - t0) }
}

/// The time between `t0` and `t1` that `a`, linear between `a0` and `a1`, spends below `level`.
fn time_below(t0: f64, a0: f64, t1: f64, a1: f64, level: f64) -> f64 {
    match (a0 < level, a1 < level) {
        (true, true) => t1 - t0,
        (false, false) => 0.0,
        (true, false) => crossing(t0, a0, t1, a1, level) - t0,
        (false, true) => t1 - crossing(t0, a0, t1, a1, level),
    }
}

/// Gauge pressure below which a chamber counts as at vacuum: where its free air stops
/// expanding isothermally ([`P_CAVITY`] absolute), the cavity's onset in the oil model.
const VACUUM_GAUGE_PA: f64 = P_CAVITY - P_ATM;

impl<'m> Recorder<'m> {
    pub fn new(model: &'m Model) -> Self {
        Recorder {
            model, cycle: Cycle::new(0.0), last: None, return_signal_at: [None; 2], stroke_signal_at: [None; 2],
            pending_reset: None, beyond_return_signal: false, last_primary: None,
            impacts: Vec::new(), blows: Vec::new(), snapshots: Vec::new(), tool_energy: 0.0, held_energy: 0.0,
        }
    }

    /// An accepted state (SI) at time `t`.
    pub fn on_sample(&mut self, t: f64, y: &[f64; N_STATES]) {
        let m = self.model;
        let (s_r, s_s) = (m.params.return_signal_position_m, m.params.stroke_signal_position_m);
        // the spool's marks toward the impact position (y rising): the cushion's entry, arrival
        let (stroke, cushion) = (m.valve.stroke, m.valve.cushion_length);
        let tops = [stroke - cushion, ARRIVAL_SHARE * stroke];
        let bottoms = [cushion, (1.0 - ARRIVAL_SHARE) * stroke];
        if let Some((t0, y0)) = self.last {
            if y0[X] < s_r && y[X] >= s_r {
                self.return_signal_at = [Some(crossing(t0, y0[X], t, y[X], s_r)); 2];
                self.beyond_return_signal = true;
            }
            if self.beyond_return_signal && y0[X] > s_s && y[X] <= s_s {
                self.stroke_signal_at = [Some(crossing(t0, y0[X], t, y[X], s_s)); 2];
            }
            let max_stroke = m.piston.max_stroke;
            if y0[X] <= max_stroke && y[X] > max_stroke {
                let c = &mut self.cycle;
                c.casing_strikes += 1;
                let a = (max_stroke - y0[X]) / (y[X] - y0[X]);
                c.casing_strike_velocity = c.casing_strike_velocity.max(y0[V] + a * (y[V] - y0[V]));
            }
            for k in 0..2 {
                if let Some(ts) = self.return_signal_at[k] {
                    if y0[Y] < tops[k] && y[Y] >= tops[k] {
                        let d = crossing(t0, y0[Y], t, y[Y], tops[k]) - ts;
                        if k == 0 { self.cycle.cushion_return = d } else { self.cycle.switch_return = d }
                        self.return_signal_at[k] = None;
                    }
                }
                if let Some(ts) = self.stroke_signal_at[k] {
                    if y0[Y] > bottoms[k] && y[Y] <= bottoms[k] {
                        let d = crossing(t0, y0[Y], t, y[Y], bottoms[k]) - ts;
                        self.stroke_signal_at[k] = None;
                        self.on_reset(ts, k, d);
                    }
                }
            }
        }
        let c = &mut self.cycle;
        if let Some((t0, y0)) = self.last {
            c.vacuum_f += time_below(t0, y0[PF], t, y[PF], VACUUM_GAUGE_PA);
            c.vacuum_r += time_below(t0, y0[PR], t, y[PR], VACUUM_GAUGE_PA);
        }
        c.stroke = c.stroke.max(y[X]);
        if y[PF] > c.peak_f.0 {
            c.peak_f = (y[PF], t);
        }
        if y[PR] > c.peak_r.0 {
            c.peak_r = (y[PR], t);
        }
        c.peak_c1 = c.peak_c1.max(y[PC1]);
        c.peak_c2 = c.peak_c2.max(y[PC2]);
        c.peak_s = c.peak_s.max(y[PS]);
        c.min_s = c.min_s.min(y[PS]);
        c.min_chamber = c.min_chamber.min(y[PF].min(y[PR]));
        if y[QH].abs() > c.peak_qh.abs() {
            c.peak_qh = y[QH];
        }
        self.last = Some((t, *y));
    }

    /// The valve reset that began with the stroke signal at `ts` reached its mark `k` (0: the
    /// cushion, 1: arrival) after `d`: into the blow it follows, or kept for the next blow.
    fn on_reset(&mut self, ts: f64, k: usize, d: f64) {
        match self.blows.last_mut() {
            Some(b) if b.time_s > ts => {
                if k == 0 { b.valve_cushion_impact_s = d } else { b.valve_switch_impact_s = d }
            }
            _ => {
                let mut times = match self.pending_reset {
                    Some((t, times)) if t == ts => times,
                    _ => [f64::NAN; 2],
                };
                times[k] = d;
                self.pending_reset = Some((ts, times));
            }
        }
    }

    /// The next impact counts as primary (a run started at a primary impact strikes it first).
    pub(crate) fn assume_beyond_return_signal(&mut self) {
        self.beyond_return_signal = true;
    }

    /// An impact at `t` with velocity `v_i`. `snapshot` is the energy state just before it
    /// (pre-reset). Until [`Recorder::on_rebound`] the blow holds the piston's kinetic energy.
    pub fn on_impact(&mut self, t: f64, v_i: f64, snapshot: Snapshot) {
        let mass = self.model.piston.mass;
        let primary = self.beyond_return_signal;
        self.impacts.push(ImpactEvent { time_s: t, velocity_m_s: v_i, rebound_velocity_m_s: f64::NAN, delivered_energy_J: f64::NAN, primary });
        if primary {
            if let Some(t_prev) = self.last_primary {
                let c = self.cycle;
                let interval = t - t_prev;
                let energy = 0.5 * mass * v_i * v_i;
                let mut blow = Blow {
                    index: self.blows.len(), time_s: t, impact_velocity_m_s: v_i, rebound_velocity_m_s: f64::NAN,
                    impact_energy_J: energy, interval_s: interval, frequency_Hz: 1.0 / interval, impact_power_W: energy / interval,
                    stroke_m: c.stroke, valve_switch_return_s: c.switch_return, valve_switch_impact_s: f64::NAN,
                    valve_cushion_return_s: c.cushion_return, valve_cushion_impact_s: f64::NAN,
                    peak_front_pressure_Pa: c.peak_f.0, peak_rear_pressure_Pa: c.peak_r.0,
                    peak_return_signal_pressure_Pa: c.peak_c1, peak_stroke_signal_pressure_Pa: c.peak_c2,
                    peak_supply_pressure_Pa: c.peak_s, min_supply_pressure_Pa: c.min_s,
                    front_peak_time_s: c.peak_f.1 - c.start, rear_peak_time_s: c.peak_r.1 - c.start,
                    peak_hp_line_flow_m3_s: c.peak_qh, min_chamber_pressure_Pa: c.min_chamber,
                    front_vacuum_time_s: c.vacuum_f, rear_vacuum_time_s: c.vacuum_r,
                    secondary_impacts: 0, secondary_energy_J: 0.0,
                    casing_strikes: c.casing_strikes, casing_strike_velocity_m_s: c.casing_strike_velocity,
                    energy_to_rock_J: f64::NAN, transfer_efficiency: f64::NAN, transfer_efficiency_with_rebound: f64::NAN, penetration_m: f64::NAN,
                    peak_shank_stress_Pa: f64::NAN, contact_time_s: f64::NAN, blow_hydraulic_work_J: f64::NAN, blow_coupling_error_J: f64::NAN,
                };
                if let Some((ts, [cushion, arrival])) = self.pending_reset.take() {
                    if ts < t {
                        blow.valve_cushion_impact_s = cushion;
                        blow.valve_switch_impact_s = arrival;
                    }
                }
                self.blows.push(blow);
            }
            self.snapshots.push(snapshot);
            self.cycle = Cycle::new(t);
            self.beyond_return_signal = false;
            self.last_primary = Some(t);
        } else if let Some(b) = self.blows.last_mut() {
            b.secondary_impacts += 1;
        }
        self.held_energy += 0.5 * mass * v_i * v_i;
    }

    /// The last impact returns the piston at `v_b` (rearward), with what the waves say of it if
    /// they ran the blow; `held` if the rebound energy stays in the tool until the release.
    pub fn on_rebound(&mut self, v_b: f64, wave: Option<WaveBlow>, held: bool) {
        let mass = self.model.piston.mass;
        let Some(ev) = self.impacts.last_mut() else { return };
        // the blow held the impact's kinetic energy and, in wave contact, the oil's work since
        let delivered = self.held_energy - 0.5 * mass * v_b * v_b;
        ev.rebound_velocity_m_s = v_b;
        ev.delivered_energy_J = delivered;
        let (t, primary) = (ev.time_s, ev.primary);
        if let Some(b) = self.blows.last_mut() {
            if primary && b.time_s == t {
                b.rebound_velocity_m_s = v_b;
                if let Some(w) = wave {
                    b.set_wave(&w);
                }
            } else if !primary {
                b.secondary_energy_J += delivered;
            }
        }
        self.tool_energy += delivered;
        self.held_energy = if held { 0.5 * mass * v_b * v_b } else { 0.0 };
    }

    /// The held rebound energy went back to the piston.
    pub fn on_release(&mut self) {
        self.held_energy = 0.0;
    }
}
