//! Time base: T-states of the learning robot's 8 MHz crystal (paper: "a single 8MHz Z80 CPU").
//!
//! Every device counts in plain `u64` T-states from power-on; at 8 MHz a `u64` wraps after
//! 73,000 years. Where a period is not a whole number of T-states (a 1200 baud bit is
//! 6,666.67 T) the device keeps time in exact fractions, never in floats.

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
pub const MAX_T: u64 = u64::MAX / 4;

/// T-states to microseconds (for physics and reports).
pub fn t_to_us(t: u64) -> f64 {
    t as f64 / T_PER_US as f64
}

/// Microseconds to T-states (float, for physics).
pub fn us_to_t(us: f64) -> f64 {
    us * T_PER_US as f64
}
