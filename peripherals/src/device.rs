//! The contract every port-mapped device keeps with the board.

use crate::regs::RegisterBlock;
use crate::time::Tstates;

/// A port-mapped device advanced lazily in T-states.
///
/// Rules every implementation keeps:
/// - Time never runs backwards: a `now_t` earlier than the device's own time is treated as its
///   own time (no panic, no rewind).
/// - `read`/`write` first catch the device up to `now_t`, then act at exactly that T-state.
/// - An offset outside the register table reads `0xFF` (open bus) and ignores writes.
/// - A `now_t` beyond [`crate::time::MAX_T`] (18,000 years) is treated as `MAX_T`.
/// - Nothing panics, whatever the offsets, values and time steps.
pub trait Device {
    /// The device's register table (offsets relative to its base port).
    fn registers(&self) -> &'static RegisterBlock;
    /// An `IN` from `offset` at T-state `now_t`.
    fn read(&mut self, offset: u8, now_t: Tstates) -> u8;
    /// An `OUT` of `value` to `offset` at T-state `now_t`.
    fn write(&mut self, offset: u8, value: u8, now_t: Tstates);
    /// Catch up to `now_t`.
    fn advance_to(&mut self, now_t: Tstates);
    /// The next T-state at which the device changes something the CPU can see (an interrupt
    /// line, a status bit), or `None` if nothing is scheduled. A CPU in HALT may skip to the
    /// minimum of these over all devices.
    fn next_event_t(&self) -> Option<Tstates>;
    /// The interrupt request line (level, active high), as of the device's current time.
    fn irq(&self) -> bool;
    /// Request line `line` of a device with several (the timer: one per channel, as the CTC
    /// has; [`crate::portmap::LEARNER_IRQS`] says which line sits where in the chain). A
    /// device with one line has only line 0, which is [`Device::irq`].
    fn irq_line(&self, line: u8) -> bool {
        line == 0 && self.irq()
    }
}
