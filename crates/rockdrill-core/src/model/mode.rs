//! The discrete state of the hybrid system (what the piston and the valve are doing) and the
//! events the solver locates.

/// Below this net rearward force (N) a piston resting on the shank stays there.
pub const LIFT_THRESHOLD_N: f64 = 1.0;

/// What the piston is doing: flying; held against the shank while the blow's wave travels
/// (restitution contact: released at a known time with a known rebound); in contact while the
/// wave model runs the blow; or resting on the shank while the pressures push it forward.
///
/// In contact the waves move the piston: the oil sees its centre of mass move at the velocity
/// `v0 + accel (now - t0)` (rearward positive) that the driver sets after every solver step to
/// follow the waves, and `now` is the time the equations are evaluated at ([`Mode::at`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PistonMode {
    Free,
    Held { release_time: f64, rebound_velocity: f64 },
    Contact { t0: f64, v0: f64, accel: f64, now: f64 },
    Resting,
}

/// How the reversing valve moves: by its own dynamics (spool, pilots, cushions), or ideally:
/// it jumps to the impact position when the piston reaches the return signal and back to the
/// return position at impact (the constant-pressure theory's valve, for comparison with it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ValveMode {
    Dynamic,
    IdealReturn,
    IdealImpact,
}

/// The discrete state of the hybrid system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    pub piston: PistonMode,
    pub valve: ValveMode,
}

impl Mode {
    pub fn free() -> Self {
        Mode { piston: PistonMode::Free, valve: ValveMode::Dynamic }
    }

    /// The mode as evaluated at time `t` (only the wave contact's piston motion depends on it).
    pub fn at(self, t: f64) -> Mode {
        match self.piston {
            PistonMode::Contact { t0, v0, accel, .. } => Mode { piston: PistonMode::Contact { t0, v0, accel, now: t }, ..self },
            _ => self,
        }
    }
}

/// The discrete events the solver locates, one event function each ([`Model::event_functions`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum Event {
    /// The piston's: impact on the shank, the end of a hold or a wave contact, lift-off from rest.
    Piston,
    /// The ideal valve's switch to the impact position (the piston reaching the return signal).
    IdealValve,
}

impl Event {
    /// Every event, in the order of the event functions.
    pub const ALL: [Event; 2] = [Event::Piston, Event::IdealValve];

    /// The event of the solver's root index, if there is one.
    pub fn from_index(index: usize) -> Option<Event> {
        Event::ALL.get(index).copied()
    }
}

/// Number of event functions.
pub const N_EVENTS: usize = Event::ALL.len();
