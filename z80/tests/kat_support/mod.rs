//! A recording test bus for the known-answer tests: 64 KiB RAM, a log of every bus access
//! with its T-state, and /INT and /NMI driven by T-state.
#![allow(dead_code)] // each test file uses a different part

use robo80_z80::{Bus, Tstates, Z80};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Fetch,
    Read,
    Write,
    In,
    Out,
    Ack,
    /// A memory-read cycle of an IM 0 response (the device supplies the byte).
    IntRead,
}

/// One bus access: kind, address (port for I/O, 0 for an acknowledge), data, T-state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Access {
    pub kind: Kind,
    pub addr: u16,
    pub value: u8,
    pub t: u64,
}

pub fn acc(kind: Kind, addr: u16, value: u8, t: u64) -> Access {
    Access { kind, addr, value, t }
}

pub struct RecBus {
    pub mem: Box<[u8; 0x10000]>,
    pub log: Vec<Access>,
    /// /INT is asserted for T-states in `int_from..int_until`.
    pub int_from: u64,
    pub int_until: u64,
    /// A falling edge of /NMI at this T-state (latched until the core takes it).
    pub nmi_at: Option<u64>,
    /// Further /NMI falling edges, each latched like `nmi_at`.
    pub nmi_edges: Vec<u64>,
    /// The instruction an IM 0 device supplies, byte by byte, in acknowledge and IM 0 read
    /// cycles; once used up (or if empty) acknowledges give `ack_byte` and reads memory.
    pub device_bytes: Vec<u8>,
    device_pos: usize,
    /// The byte an interrupting device puts on the bus in the acknowledge cycle.
    pub ack_byte: u8,
    /// The byte every I/O read returns.
    pub io_byte: u8,
    /// The interrupting device releases /INT when its acknowledge cycle comes.
    pub ack_releases_int: bool,
}

impl RecBus {
    pub fn new() -> RecBus {
        RecBus {
            mem: Box::new([0; 0x10000]),
            log: Vec::new(),
            int_from: u64::MAX,
            int_until: u64::MAX,
            nmi_at: None,
            nmi_edges: Vec::new(),
            device_bytes: Vec::new(),
            device_pos: 0,
            ack_byte: 0xFF,
            io_byte: 0xFF,
            ack_releases_int: false,
        }
    }

    pub fn with(addr: u16, bytes: &[u8]) -> RecBus {
        let mut bus = RecBus::new();
        bus.load(addr, bytes);
        bus
    }

    pub fn load(&mut self, addr: u16, bytes: &[u8]) {
        for (i, &b) in bytes.iter().enumerate() {
            self.mem[addr.wrapping_add(i as u16) as usize] = b;
        }
    }

    /// Assert /INT from T-state `from` on (level; stays asserted).
    pub fn int_from(&mut self, from: u64) {
        self.int_from = from;
        self.int_until = u64::MAX;
    }

    pub fn word(&self, addr: u16) -> u16 {
        u16::from_le_bytes([self.mem[addr as usize], self.mem[addr.wrapping_add(1) as usize]])
    }

    /// The next byte the IM 0 device supplies, if it has one left.
    fn device_byte(&mut self) -> Option<u8> {
        let b = self.device_bytes.get(self.device_pos).copied();
        self.device_pos += b.is_some() as usize;
        b
    }

    /// The log entries of one kind.
    pub fn of(&self, kind: Kind) -> Vec<Access> {
        self.log.iter().copied().filter(|a| a.kind == kind).collect()
    }
}

impl Bus for RecBus {
    fn fetch(&mut self, addr: u16, t: Tstates) -> u8 {
        let value = self.mem[addr as usize];
        self.log.push(acc(Kind::Fetch, addr, value, t.0));
        value
    }
    fn read(&mut self, addr: u16, t: Tstates) -> u8 {
        let value = self.mem[addr as usize];
        self.log.push(acc(Kind::Read, addr, value, t.0));
        value
    }
    fn write(&mut self, addr: u16, value: u8, t: Tstates) {
        self.mem[addr as usize] = value;
        self.log.push(acc(Kind::Write, addr, value, t.0));
    }
    fn input(&mut self, port: u16, t: Tstates) -> u8 {
        self.log.push(acc(Kind::In, port, self.io_byte, t.0));
        self.io_byte
    }
    fn output(&mut self, port: u16, value: u8, t: Tstates) {
        self.log.push(acc(Kind::Out, port, value, t.0));
    }
    fn int_ack(&mut self, t: Tstates) -> u8 {
        let v = self.device_byte().unwrap_or(self.ack_byte);
        self.log.push(acc(Kind::Ack, 0, v, t.0));
        if self.ack_releases_int {
            self.int_until = t.0;
        }
        v
    }
    fn int_read(&mut self, addr: u16, t: Tstates) -> u8 {
        let v = self.device_byte().unwrap_or(self.mem[addr as usize]);
        self.log.push(acc(Kind::IntRead, addr, v, t.0));
        v
    }
    fn int_line(&mut self, t: Tstates) -> bool {
        (self.int_from..self.int_until).contains(&t.0)
    }
    fn nmi_edge(&mut self, t: Tstates) -> bool {
        let mut latched = false;
        if let Some(at) = self.nmi_at {
            if at <= t.0 {
                self.nmi_at = None;
                latched = true;
            }
        }
        let before = self.nmi_edges.len();
        self.nmi_edges.retain(|&at| at > t.0);
        latched || self.nmi_edges.len() != before
    }
}

/// A core at PC = `pc`, SP = `sp`, A = F = 0 (power-on leaves AF = FFFFh; the expected
/// flags in the tests are worked out from F = 0), everything else as after `Z80::new()`.
pub fn cpu_at(pc: u16, sp: u16) -> Z80 {
    let mut cpu = Z80::new();
    cpu.regs.pc = pc;
    cpu.regs.sp = sp;
    cpu.regs.a = 0;
    cpu.regs.f = 0;
    cpu
}

/// Steps until PC = `pc` (at most `max_steps`), returning the T-states of each step.
pub fn run_to(cpu: &mut Z80, bus: &mut RecBus, pc: u16, max_steps: usize) -> Vec<u32> {
    let mut steps = Vec::new();
    while cpu.regs.pc != pc {
        assert!(steps.len() < max_steps, "PC {:04X}h not reached in {max_steps} steps", pc);
        steps.push(cpu.step_out_of_line(bus));
    }
    steps
}

/// Steps until the core is halted (at most `max_steps`); returns the total T-states.
pub fn run_to_halt(cpu: &mut Z80, bus: &mut RecBus, max_steps: usize) -> u64 {
    let start = cpu.t.0;
    let mut n = 0;
    while !cpu.regs.halted {
        assert!(n < max_steps, "no HALT within {max_steps} steps (PC {:04X}h)", cpu.regs.pc);
        cpu.step_out_of_line(bus);
        n += 1;
    }
    cpu.t.0 - start
}
