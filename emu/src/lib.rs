//! robo80-emu: everything that runs.
//!
//! - [`z80`]: the CPU core, exact to the T-state; knows only the [`bus::Bus`] trait.
//! - [`bus`]: the trait the core talks through, one call per machine cycle with its T-state.
//! - [`time`]: [`time::Tstates`], the clock.

pub mod bus;
pub mod time;
pub mod z80;

pub use bus::{Bus, Cycle, FlatRam};
pub use time::Tstates;
pub use z80::{Registers, Z80};
