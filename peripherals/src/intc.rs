//! IM 2 interrupt controller: a priority daisy chain of up to eight sources.
//!
//! Modelled on the Z80 peripheral chain (CTC/SIO/PIO with IEI/IEO): source 0 sits at the head
//! of the chain (IEI tied high) and has the highest priority. A source that is requesting and
//! enabled pulls /INT low unless it, or a higher-priority source, is in service. On the
//! interrupt-acknowledge cycle the highest-priority eligible source puts its vector on the bus
//! and becomes in service; while it is in service every lower-priority source is blocked
//! (its IEI is low). RETI (ED 4D), which the board reports with [`InterruptController::reti`],
//! ends the service of the highest-priority source in service, as the Z80 peripherals do by
//! decoding ED 4D on the data bus.
//!
//! Requests are levels: the board copies each device's `irq()` into
//! [`InterruptController::set_request`]. A source still requesting after its RETI interrupts
//! again (the handler must clear the cause in the device first).
//!
//! Vector: `VBASE[7:4] | source << 1`, always even as IM 2 wants (the I register supplies the
//! high byte of the table address). An acknowledge with nothing eligible returns `0xFF`, the
//! idle data bus.

use crate::regs::RegisterBlock;
use crate::time::Tstates;

/// The most sources the chain takes (a vector holds the index in bits 3..1).
pub const MAX_SOURCES: usize = 8;

/// Offsets of the controller's registers.
pub mod offset {
    pub const VECTOR: u8 = 0;
    pub const ENABLE: u8 = 1;
    pub const PENDING: u8 = 2;
    pub const IN_SERVICE: u8 = 3;
}

/// `VECTOR` (+0): the vector base and the source of the last acknowledge.
pub mod vector {
    use crate::regs::{Access, Field, Register};
    pub const VBASE: Field = Field::new("VBASE", 4, 4, Access::RW, "high nibble of every vector");
    pub const SRC: Field = Field::new("SRC", 1, 3, Access::R, "source of the last acknowledge");
    pub const REG: Register = Register::new(
        super::offset::VECTOR,
        "VECTOR",
        "vector base; the acknowledged vector is VBASE<<4 | source<<1",
        &[VBASE, SRC],
    );
}

/// `ENABLE` (+1): one enable bit per source.
pub mod enable {
    use crate::regs::{Access, Field, Register};
    pub const EN: Field = Field::new("EN", 0, 8, Access::RW, "1 = source may interrupt");
    pub const REG: Register = Register::new(
        super::offset::ENABLE,
        "ENABLE",
        "per-source enable, bit n = source n (0 = highest priority)",
        &[EN],
    );
}

/// `PENDING` (+2): the request lines.
pub mod pending {
    use crate::regs::{Access, Field, Register};
    pub const REQ: Field = Field::new("REQ", 0, 8, Access::R, "1 = source requests");
    pub const REG: Register = Register::new(
        super::offset::PENDING,
        "PENDING",
        "request lines as seen now, bit n = source n (before enable)",
        &[REQ],
    );
}

/// `IN_SERVICE` (+3): sources being served.
pub mod in_service {
    use crate::regs::{Access, Field, Register};
    pub const ISR: Field = Field::new("ISR", 0, 8, Access::R, "1 = in service");
    pub const REG: Register = Register::new(
        super::offset::IN_SERVICE,
        "IN_SERVICE",
        "sources acknowledged and not yet ended by RETI",
        &[ISR],
    );
}

/// Register table.
pub static REGISTERS: RegisterBlock = RegisterBlock {
    device: "intc",
    title: "IM 2 interrupt controller (daisy chain, 8 sources)",
    registers: &[vector::REG, enable::REG, pending::REG, in_service::REG],
};

/// The daisy chain.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct InterruptController {
    sources: usize,
    vector_reg: u8,
    enable: u8,
    request: u8,
    in_service: u8,
}

impl InterruptController {
    /// A chain of `sources` sources (more than [`MAX_SOURCES`] is clamped), all disabled.
    pub fn new(sources: usize) -> Self {
        InterruptController {
            sources: sources.min(MAX_SOURCES),
            vector_reg: 0,
            enable: 0,
            request: 0,
            in_service: 0,
        }
    }

    fn source_mask(&self) -> u8 {
        ((1u16 << self.sources) - 1) as u8
    }

    /// Set the request line of `source` (ignored for a source outside the chain).
    pub fn set_request(&mut self, source: usize, level: bool) {
        if source < self.sources {
            if level {
                self.request |= 1 << source;
            } else {
                self.request &= !(1 << source);
            }
        }
    }

    /// Sources allowed to interrupt now: requesting, enabled, and above every source in
    /// service (the highest-priority one in service blocks itself and all below it).
    fn eligible(&self) -> u8 {
        let blocked_from = if self.in_service == 0 { 8 } else { self.in_service.trailing_zeros() };
        let above = ((1u16 << blocked_from) - 1) as u8;
        self.request & self.enable & above & self.source_mask()
    }

    /// The /INT line to the CPU (true = asserted).
    pub fn int_line(&self) -> bool {
        self.eligible() != 0
    }

    /// The source that an acknowledge now would pick.
    pub fn pending_source(&self) -> Option<usize> {
        let e = self.eligible();
        (e != 0).then(|| e.trailing_zeros() as usize)
    }

    /// The interrupt-acknowledge cycle: the winning source becomes in service and its vector
    /// is returned; `0xFF` (idle bus) when nothing is eligible.
    pub fn acknowledge(&mut self) -> u8 {
        match self.pending_source() {
            Some(s) => {
                self.in_service |= 1 << s;
                let base = self.vector_reg & vector::VBASE.mask();
                self.vector_reg = vector::SRC.put(base, s as u8);
                self.vector_reg
            }
            None => 0xFF,
        }
    }

    /// The CPU fetched RETI (ED 4D): the highest-priority source in service is done.
    pub fn reti(&mut self) {
        if self.in_service != 0 {
            self.in_service &= self.in_service - 1; // clear lowest set bit = highest priority
        }
    }

    /// Sources in service, bit n = source n.
    pub fn in_service(&self) -> u8 {
        self.in_service
    }

    /// Port read.
    pub fn read(&mut self, offset: u8, _now_t: Tstates) -> u8 {
        match offset {
            offset::VECTOR => self.vector_reg,
            offset::ENABLE => self.enable,
            offset::PENDING => self.request,
            offset::IN_SERVICE => self.in_service,
            _ => 0xFF,
        }
    }

    /// Port write.
    pub fn write(&mut self, offset: u8, value: u8, _now_t: Tstates) {
        match offset {
            offset::VECTOR => self.vector_reg = vector::REG.apply_write(self.vector_reg, value),
            offset::ENABLE => {
                self.enable = enable::REG.apply_write(self.enable, value) & self.source_mask()
            }
            _ => {}
        }
    }
}

impl crate::device::Device for InterruptController {
    fn registers(&self) -> &'static RegisterBlock {
        &REGISTERS
    }
    fn read(&mut self, offset: u8, now_t: Tstates) -> u8 {
        InterruptController::read(self, offset, now_t)
    }
    fn write(&mut self, offset: u8, value: u8, now_t: Tstates) {
        InterruptController::write(self, offset, value, now_t)
    }
    fn advance_to(&mut self, _now_t: Tstates) {}
    fn next_event_t(&self) -> Option<Tstates> {
        None
    }
    /// The /INT line.
    fn irq(&self) -> bool {
        self.int_line()
    }
}

impl InterruptController {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::IntcState {
        crate::state::IntcState {
            sources: self.sources as u32,
            vector: self.vector_reg,
            enable: self.enable,
            request: self.request,
            in_service: self.in_service,
        }
    }

    /// The chain from a saved state; more than [`MAX_SOURCES`] sources is refused.
    pub fn from_state(s: &crate::state::IntcState) -> Result<Self, crate::state::StateError> {
        if s.sources as usize > MAX_SOURCES {
            return Err(crate::state::StateError::new(
                "sources",
                format!("{}, the chain has at most {MAX_SOURCES}", s.sources),
            ));
        }
        Ok(InterruptController {
            sources: s.sources as usize,
            vector_reg: s.vector,
            enable: s.enable,
            request: s.request,
            in_service: s.in_service,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain() -> InterruptController {
        let mut c = InterruptController::new(4);
        c.write(offset::VECTOR, 0xA0, Tstates(0));
        c.write(offset::ENABLE, 0x0F, Tstates(0));
        c
    }

    #[test]
    fn highest_priority_wins_and_vector_is_base_or_source_times_two() {
        let mut c = chain();
        c.set_request(2, true);
        c.set_request(1, true);
        assert!(c.int_line());
        // source 1 is nearer the head: vector = 0xA0 | 1<<1 = 0xA2
        assert_eq!(c.acknowledge(), 0xA2);
        assert_eq!(c.in_service(), 0b0010);
    }

    #[test]
    fn lower_blocked_while_higher_in_service_higher_nests() {
        let mut c = chain();
        c.set_request(1, true);
        assert_eq!(c.acknowledge(), 0xA2);
        c.set_request(1, false); // handler cleared its cause
        c.set_request(3, true);
        assert!(!c.int_line(), "source 3 is below source 1 which is in service");
        c.set_request(0, true);
        assert!(c.int_line(), "source 0 may nest");
        assert_eq!(c.acknowledge(), 0xA0);
        c.set_request(0, false);
        c.reti(); // ends source 0 (highest in service)
        assert_eq!(c.in_service(), 0b0010);
        assert!(!c.int_line());
        c.reti(); // ends source 1
        assert!(c.int_line());
        assert_eq!(c.acknowledge(), 0xA6); // 0xA0 | 3<<1
    }

    #[test]
    fn disabled_and_absent_sources_never_interrupt() {
        let mut c = chain();
        c.write(offset::ENABLE, 0b1110, Tstates(0));
        c.set_request(0, true);
        c.set_request(7, true); // outside a 4-source chain
        assert!(!c.int_line());
        assert_eq!(c.acknowledge(), 0xFF);
        c.reti(); // nothing in service: harmless
        assert_eq!(c.in_service(), 0);
    }

    #[test]
    fn registers_read_back() {
        let mut c = chain();
        c.set_request(3, true);
        assert_eq!(c.read(offset::PENDING, Tstates(0)), 0b1000);
        c.write(offset::VECTOR, 0x5F, Tstates(0)); // SRC bits are read-only: 0x5F & 0xF0 = 0x50
        assert_eq!(c.read(offset::VECTOR, Tstates(0)), 0x50);
        assert_eq!(c.read(9, Tstates(0)), 0xFF);
    }
}
