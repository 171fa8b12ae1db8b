//! The core's rare paths behind a `dyn` bus, compiled once in this crate.
//!
//! An IM 0 response runs the instruction a device supplies through the whole decoder, and a
//! DD/FD prefix chain resumed in the next step runs the DD/FD tables. Generic over the bus,
//! each was a full copy of the decoder per bus type (about 50 KB of machine code each, in
//! every crate that steps a core: the boards, each test, each benchmark). Through
//! [`ErasedBus`] they are one copy each, at one virtual call per machine cycle on paths a
//! program takes almost never; the hot step loop stays generic.

use super::{forward_bus, Im0Response, StepKind, HL, IM0_PREFIX, Z80};
use crate::bus::{Bus, Cycle};
use crate::time::Tstates;

/// [`Bus`] as a trait object (a trait with associated constants cannot be one): every
/// method forwarded, and `HAS_WAIT_STATES` asked as a method.
pub(super) trait DynBus {
    fn has_wait_states(&self) -> bool;
    fn fetch(&mut self, addr: u16, t: Tstates) -> u8;
    fn read(&mut self, addr: u16, t: Tstates) -> u8;
    fn write(&mut self, addr: u16, value: u8, t: Tstates);
    fn input(&mut self, port: u16, t: Tstates) -> u8;
    fn output(&mut self, port: u16, value: u8, t: Tstates);
    fn int_ack(&mut self, t: Tstates) -> u8;
    fn int_read(&mut self, addr: u16, t: Tstates) -> u8;
    fn wait_states(&mut self, cycle: Cycle, addr: u16, t: Tstates) -> u32;
    fn int_line(&mut self, t: Tstates) -> bool;
    fn nmi_edge(&mut self, t: Tstates) -> bool;
}

impl<B: Bus> DynBus for B {
    fn has_wait_states(&self) -> bool {
        B::HAS_WAIT_STATES
    }
    fn fetch(&mut self, addr: u16, t: Tstates) -> u8 {
        Bus::fetch(self, addr, t)
    }
    fn read(&mut self, addr: u16, t: Tstates) -> u8 {
        Bus::read(self, addr, t)
    }
    fn write(&mut self, addr: u16, value: u8, t: Tstates) {
        Bus::write(self, addr, value, t)
    }
    fn input(&mut self, port: u16, t: Tstates) -> u8 {
        Bus::input(self, port, t)
    }
    fn output(&mut self, port: u16, value: u8, t: Tstates) {
        Bus::output(self, port, value, t)
    }
    fn int_ack(&mut self, t: Tstates) -> u8 {
        Bus::int_ack(self, t)
    }
    fn int_read(&mut self, addr: u16, t: Tstates) -> u8 {
        Bus::int_read(self, addr, t)
    }
    fn wait_states(&mut self, cycle: Cycle, addr: u16, t: Tstates) -> u32 {
        Bus::wait_states(self, cycle, addr, t)
    }
    fn int_line(&mut self, t: Tstates) -> bool {
        Bus::int_line(self, t)
    }
    fn nmi_edge(&mut self, t: Tstates) -> bool {
        Bus::nmi_edge(self, t)
    }
}

/// A machine's bus behind a `dyn`. It asks for wait states on every cycle and answers 0
/// where the machine's bus does not have them, which is what the core does without asking.
pub(super) struct ErasedBus<'a>(pub(super) &'a mut dyn DynBus);

impl Bus for ErasedBus<'_> {
    const HAS_WAIT_STATES: bool = true;

    forward_bus!();

    fn wait_states(&mut self, cycle: Cycle, addr: u16, t: Tstates) -> u32 {
        if self.0.has_wait_states() {
            self.0.wait_states(cycle, addr, t)
        } else {
            0
        }
    }
}

impl Z80 {
    /// The IM 0 response: M1 with IORQ and two automatic wait states (6 T), then the
    /// instruction the device supplies (RST n adds 1 + 3 + 3 for 13 in all).
    #[inline(never)]
    pub(super) fn respond_im0(&mut self, bus: &mut dyn DynBus) {
        let mut bus = ErasedBus(bus);
        let op = self.int_ack_cycle(&mut bus, 6);
        self.dispatch(&mut Im0Response(&mut bus), op, self.last_q);
        self.mark_im0_prefix();
    }

    /// The step after a DD/FD prefix that was followed by another one.
    #[cold]
    #[inline(never)]
    pub(super) fn resume_prefixed(&mut self, bus: &mut dyn DynBus) -> StepKind {
        let mut bus = ErasedBus(bus);
        let pending = self.pending_prefix;
        self.pending_prefix = HL;
        self.last_q = self.begin_instruction();
        if pending & IM0_PREFIX != 0 {
            let kind = self.run_prefixed(&mut Im0Response(&mut bus), pending & !IM0_PREFIX);
            self.mark_im0_prefix();
            return if kind == StepKind::Prefix { kind } else { StepKind::Interrupt };
        }
        self.run_prefixed(&mut bus, pending)
    }
}
