//! Time base: T-states of the learning robot's 8 MHz crystal (paper: "a single 8MHz Z80 CPU").
//!
//! Every device counts in [`Tstates`] from power-on, the core's type (a `u64`: at 8 MHz it
//! wraps after 73,000 years), so a bus cycle's T-state goes to a device as it is. Where a
//! period is not a whole number of T-states (a 1200 baud bit is 6,666.67 T) the device keeps
//! time in exact fractions (plain `u64` thirds), never in floats.

pub use robo80_z80::time::Tstates;

/// CPU clock, Hz.
pub const CLOCK_HZ: u64 = 8_000_000;
/// Nanoseconds per T-state (8 MHz -> 125 ns).
pub const NS_PER_T: u64 = 125;
/// T-states per microsecond.
pub const T_PER_US: u64 = 8;
/// T-states per millisecond.
pub const T_PER_MS: u64 = 8_000;

/// The latest T-state a device keeps time to (u64::MAX / 4, 18,000 years at 8 MHz): a later
/// `now_t` is treated as this, so internal sums (and the UART's thirds of a T-state) never
/// overflow.
pub const MAX_T: Tstates = Tstates(u64::MAX / 4);

/// T-states to microseconds (for physics and reports).
pub fn t_to_us(t: Tstates) -> f64 {
    t.0 as f64 / T_PER_US as f64
}

/// Microseconds to T-states (float, for physics).
pub fn us_to_t(us: f64) -> f64 {
    us * T_PER_US as f64
}
