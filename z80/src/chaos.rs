//! A hostile bus for robustness tests: memory the test fills, and every choice a real system
//! makes (port reads, the byte on the data bus at interrupt acknowledge, when /INT is held
//! and NMI edges come, wait states) drawn from a seeded xorshift, so a failing case replays
//! exactly. Used by the core's no-panic test and its fuzz target.

use crate::bus::{Bus, Cycle};
use crate::time::Tstates;

/// 64 KiB of memory and a seeded stream of bus events.
pub struct ChaosBus {
    /// The address space (must be 64 KiB: every address is read as an index).
    pub mem: Vec<u8>,
    /// The xorshift state (not zero: zero is its fixed point).
    pub x: u64,
    /// /INT is held on a cycle when the next draw is below this (0: never; 255: nearly always).
    pub int_density: u8,
    /// An NMI edge comes when the next draw is below this.
    pub nmi_density: u8,
    /// Each bus cycle takes 0 to `max_wait` wait states.
    pub max_wait: u8,
}

impl ChaosBus {
    /// The next byte of the stream (xorshift64).
    pub fn draw(&mut self) -> u8 {
        self.x ^= self.x << 13;
        self.x ^= self.x >> 7;
        self.x ^= self.x << 17;
        self.x as u8
    }
}

impl Bus for ChaosBus {
    const HAS_WAIT_STATES: bool = true;
    fn read(&mut self, addr: u16, _t: Tstates) -> u8 {
        self.mem[addr as usize]
    }
    fn write(&mut self, addr: u16, value: u8, _t: Tstates) {
        self.mem[addr as usize] = value;
    }
    fn input(&mut self, _port: u16, _t: Tstates) -> u8 {
        self.draw()
    }
    fn int_ack(&mut self, _t: Tstates) -> u8 {
        self.draw()
    }
    fn wait_states(&mut self, _c: Cycle, _a: u16, _t: Tstates) -> u32 {
        self.draw() as u32 % (self.max_wait as u32 + 1)
    }
    fn int_line(&mut self, _t: Tstates) -> bool {
        self.draw() < self.int_density
    }
    fn nmi_edge(&mut self, _t: Tstates) -> bool {
        self.draw() < self.nmi_density
    }
}
