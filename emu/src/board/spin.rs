//! Skipping provably idle polling loops, exactly.
//!
//! The learner spends most of its awake time in `ping_wait` (`IN A,(SONAR_STATUS)`, `AND
//! SONAR_DONE`, `JR Z`): 27 T a turn, about 1,800 turns a ping. The status cannot change
//! before the sonar's next event, so every turn until then does the same thing. MAME calls
//! this "spin until" and "idle loop skipping"; here it is proved per loop, not declared:
//!
//! 1. A step that read a *stable* port (one whose reads have no side effect and return the
//!    same value until the device's next event, [`stable_port`]) ends at PC `p`: remember the
//!    whole CPU (every register, hidden latch, Q, last step kind).
//! 2. Run on, for real, through a bus that watches ([`Recorder`]), until a step that reads a
//!    stable port ends at `p` again. Any memory write, port write, read of another port,
//!    interrupt acknowledge, RETI, /INT sampling that would bring devices up to date, HALT,
//!    more than [`MAX_STEPS`] steps or the end of the run: no proof, carry on normally.
//! 3. If the CPU is then exactly as remembered, the clock and R aside, that turn is a fixed
//!    point: from the same state, with the same answers from the bus (ROM and RAM unchanged as
//!    nothing writes, the stable ports unchanged before their device's next event, /INT
//!    unchanged before the board's `int_valid_until`) it does the same again. So `n` turns can
//!    be accounted at once ([`Z80::skip_loop_iterations`]: clock and R) as long as every one
//!    of them ends by the horizon (the next device event, `int_valid_until`, the run's end).
//! 4. The devices end as the last skipped turn leaves them: its port reads are replayed at
//!    their T-states (a stable read only brings its device's clock forward).
//!
//! It is an accelerator, not state: nothing of it is kept between runs or saved. Proved equal
//! to plain stepping, machine state compared at many points, in `emu/tests/spin_skip.rs`.

use super::learner::LearnerBus;
use crate::bus::Bus;
use crate::time::Tstates;
use crate::z80::Z80;
use robo80_peripherals::portmap::{self, DeviceId};

/// At most this many steps in one proof (a polling loop is a few instructions).
pub(crate) const MAX_STEPS: usize = 16;
/// At most this many port reads in one turn.
const MAX_READS: usize = 4;

/// Whether an `IN` from `port` is stable: no side effect, and the same value until the
/// device's next event (`Device::next_event_t`). The sonar's registers change only when a
/// ping ends (`Sonar::advance_to`, at `done_t`, its next event) or on a write; the panel's
/// switches and LED latch only on a write (it has no events). The others are not: the timer's
/// counters run, reading the UART's data register clears RX_FULL.
#[inline]
pub(crate) fn stable_port(port: u16) -> Option<DeviceId> {
    match portmap::decode(port as u8) {
        Some((d @ (DeviceId::Sonar | DeviceId::Panel), _)) => Some(d),
        _ => None,
    }
}

/// A bus that passes everything to the board's own and notes what would spoil a proof.
pub(crate) struct Recorder<'b, 'a> {
    pub bus: &'b mut LearnerBus<'a>,
    /// Something happened that a skipped turn could not repeat exactly.
    pub spoiled: bool,
    /// The last step read a stable port.
    pub stable_read: bool,
    /// The stable reads of this turn: port, T-state, device.
    pub reads: [(u16, u64, DeviceId); MAX_READS],
    pub n_reads: usize,
}

impl<'b, 'a> Recorder<'b, 'a> {
    pub fn new(bus: &'b mut LearnerBus<'a>) -> Self {
        Recorder {
            bus,
            spoiled: false,
            stable_read: false,
            reads: [(0, 0, DeviceId::Panel); MAX_READS],
            n_reads: 0,
        }
    }
}

impl Bus for Recorder<'_, '_> {
    fn fetch(&mut self, addr: u16, t: Tstates) -> u8 {
        let after_ed = self.bus.hw.last_fetch_was_ed;
        let op = self.bus.fetch(addr, t);
        // RETI tells the daisy chain: device state.
        self.spoiled |= after_ed && op == 0x4D;
        op
    }
    fn read(&mut self, addr: u16, t: Tstates) -> u8 {
        self.bus.read(addr, t)
    }
    fn write(&mut self, addr: u16, value: u8, t: Tstates) {
        self.spoiled = true;
        self.bus.write(addr, value, t)
    }
    fn input(&mut self, port: u16, t: Tstates) -> u8 {
        match stable_port(port) {
            Some(dev) if self.n_reads < MAX_READS => {
                self.reads[self.n_reads] = (port, t.0, dev);
                self.n_reads += 1;
                self.stable_read = true;
            }
            _ => self.spoiled = true,
        }
        self.bus.input(port, t)
    }
    fn output(&mut self, port: u16, value: u8, t: Tstates) {
        self.spoiled = true;
        self.bus.output(port, value, t)
    }
    fn int_ack(&mut self, t: Tstates) -> u8 {
        self.spoiled = true;
        self.bus.int_ack(t)
    }
    fn int_read(&mut self, addr: u16, t: Tstates) -> u8 {
        self.spoiled = true;
        self.bus.int_read(addr, t)
    }
    fn int_line(&mut self, t: Tstates) -> bool {
        // At or past `int_valid_until` the board brings its devices up to date.
        self.spoiled |= t >= self.bus.hw.int_valid_until;
        self.bus.int_line(t)
    }
    fn nmi_edge(&mut self, t: Tstates) -> bool {
        self.bus.nmi_edge(t)
    }
}

/// What a proved turn is: its length, its M1 cycles (R's count) and its stable reads.
pub(crate) struct Turn {
    pub period_t: u64,
    pub m1: u8,
    pub reads: [(u16, u64, DeviceId); MAX_READS],
    pub n_reads: usize,
}

/// Whether `after` is `before` again but for the clock and R's low seven bits: the turn
/// between them is a fixed point. Returns the turn's length and M1 count.
pub(crate) fn fixed_point(before: &Z80, after: &Z80) -> Option<(u64, u8)> {
    let mut expect = before.clone();
    expect.t = after.t;
    expect.regs.r = (before.regs.r & 0x80) | (after.regs.r & 0x7F);
    if expect != *after || after.t <= before.t {
        return None;
    }
    Some(((after.t - before.t).0, after.regs.r.wrapping_sub(before.regs.r) & 0x7F))
}
