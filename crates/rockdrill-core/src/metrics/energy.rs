//! Energy audit: over a time window, the hydraulic input must equal the energy delivered to
//! the tool, plus every loss, plus the change of every store. Losses and oil compression are
//! integrals of the model's power terms over the accepted steps ([`super::quadrature`]); kinetic, gas, line and
//! stop energies are functions of the state; tool energy is counted at each impact event.

use crate::model::{StoredEnergy, N_POWERS, POWER_TERMS};
use crate::outputs::EnergyKind;

/// The energy state of a run at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapshot {
    pub time_s: f64,
    pub integrals: [f64; N_POWERS],
    pub stored: StoredEnergy,
    /// Energy delivered to the tool so far.
    pub tool: f64,
    /// Rebound energy held in the tool during a blow, returned to the piston at release.
    pub held: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Audit {
    pub start_s: f64,
    pub end_s: f64,
    pub input_J: f64,
    pub tool_J: f64,
    /// (name, J) for each loss.
    pub losses: Vec<(&'static str, f64)>,
    /// (name, J) for each change of stored energy.
    pub storage: Vec<(&'static str, f64)>,
    /// input - tool - losses - storage.
    pub residual_J: f64,
    /// |residual| / input.
    pub closure_error: f64,
}

impl Audit {
    pub fn between(a: &Snapshot, b: &Snapshot) -> Audit {
        let d = |i: usize| b.integrals[i] - a.integrals[i];
        let of = |kind: EnergyKind| (0..N_POWERS).filter(move |&i| POWER_TERMS[i].1 == kind).map(move |i| (POWER_TERMS[i].0, d(i)));
        let losses: Vec<_> = of(EnergyKind::Loss).collect();
        let mut storage: Vec<_> = of(EnergyKind::Storage).collect();
        storage.extend([
            ("piston_kinetic", b.stored.piston_kinetic - a.stored.piston_kinetic),
            ("spool_kinetic", b.stored.spool_kinetic - a.stored.spool_kinetic),
            ("accumulator_gas", b.stored.accumulators - a.stored.accumulators),
            ("line_kinetic", b.stored.line_kinetic - a.stored.line_kinetic),
            ("stops", b.stored.stops - a.stored.stops),
            ("gravity", b.stored.gravity - a.stored.gravity),
            ("rebound_held_in_tool", b.held - a.held),
        ]);
        let input: f64 = of(EnergyKind::Input).map(|(_, e)| e).sum();
        let tool = b.tool - a.tool;
        let residual = input - tool - losses.iter().map(|l| l.1).sum::<f64>() - storage.iter().map(|s| s.1).sum::<f64>();
        Audit {
            start_s: a.time_s,
            end_s: b.time_s,
            input_J: input,
            tool_J: tool,
            losses,
            storage,
            residual_J: residual,
            closure_error: if input != 0.0 { residual.abs() / input.abs() } else { 0.0 },
        }
    }
}
