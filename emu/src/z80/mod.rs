//! The Z80 core (API skeleton; the implementation lands next).
use crate::bus::Bus;
use crate::time::Tstates;

/// The programmer-visible and hidden state of an NMOS Z80.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Registers {
    pub a: u8,
    pub f: u8,
    pub b: u8,
    pub c: u8,
    pub d: u8,
    pub e: u8,
    pub h: u8,
    pub l: u8,
    pub af_: u16,
    pub bc_: u16,
    pub de_: u16,
    pub hl_: u16,
    pub ix: u16,
    pub iy: u16,
    pub sp: u16,
    pub pc: u16,
    /// WZ, also called MEMPTR: the hidden address latch.
    pub wz: u16,
    pub i: u8,
    pub r: u8,
    pub iff1: bool,
    pub iff2: bool,
    /// Interrupt mode 0, 1 or 2.
    pub im: u8,
    /// Set by EI: no maskable interrupt is accepted after the instruction that set it.
    pub ei: bool,
    /// Set by LD A,I / LD A,R: an interrupt accepted right after them clears P/V (NMOS bug).
    pub p: bool,
    /// The flags written by the last instruction, 0 if it wrote none (SCF/CCF read it).
    pub q: u8,
    /// In HALT: executing NOP M1 cycles until an interrupt.
    pub halted: bool,
}

/// An NMOS Z80.
#[derive(Clone, Debug, Default)]
pub struct Z80 {
    pub regs: Registers,
    /// The T-state at which the next machine cycle starts.
    pub t: Tstates,
}

impl Z80 {
    pub fn new() -> Self {
        Self::default()
    }

    /// Runs one instruction, one interrupt acceptance or one HALT M1 cycle; returns its T-states.
    pub fn step<B: Bus>(&mut self, _bus: &mut B) -> u32 {
        todo!("core lands in the next commit")
    }
}
