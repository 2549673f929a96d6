//! The blow as 1-D stress waves (docs/model/blow.md): the piston, the shank, optional coupling
//! and rod, and the bit on the rock, each a bar cut into cells of equal travel time so that the
//! method of characteristics is exact (no numerical dispersion).
//!
//! Every cell holds a forward (toward the rock) and a backward force wave, compression positive:
//! `F = a + b`, `v = (a - b) / Z`, energy `dt (a^2 + b^2) / Z`. A step moves every wave one cell
//! and applies the interface rules: welded impedance changes ([`line`]), the unilateral
//! piston-shank contact with its gap ([`contact`]), the bilinear bit-rock boundary with an
//! optional bit mass ([`rock`]). [`energy`] keeps the books, [`gauge`] is the virtual strain
//! gauge with the incident/reflected separation, [`blow`] strikes once, [`drill`] builds the
//! steel of a parameter set.

pub mod blow;
pub mod contact;
pub mod coupled;
pub mod drill;
pub mod energy;
pub mod gauge;
pub mod line;
pub mod rock;

pub use blow::{strike, strike_with_progress, BlowOutcome, BlowRun, BlowSettings, Wave};
pub use coupled::CoupledBlow;
pub use drill::{Steel, SteelKind};
