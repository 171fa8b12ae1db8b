//! Running the builtin `learner` ROM on the emulated board for tests: reading its RAM by
//! symbol, calling one of its own routines (a return address pointing at its `test_ret`
//! HALT), and feeding its IR receiver timed bits as another robot's transmitter would.
#![allow(dead_code)]

use robo80_emu::board::{LearnerConfig, LearningRobot, Surroundings};
use robo80_emu::firmware::{self, Builtin};
use robo80_emu::time::Tstates;
use robo80_peripherals::ir::{bit_start_t, IrBit, BIT_THIRDS, FRAME_BITS};

pub const NCASES: usize = 5;
pub const NACTS: usize = 9;
/// Mode switches: bit 2 dual; bits 1..0 Factor (0 normal, 1 half, 2 double).
pub const DUAL: u8 = 4;

pub struct Learner {
    pub robot: LearningRobot,
    pub rom: &'static Builtin,
}

impl Learner {
    /// A robot running the builtin learner, set with `switches`, on IR channel `channel`.
    pub fn new(switches: u8, channel: u8, seed: u64) -> Self {
        let rom = firmware::builtin("learner").expect("builtin learner");
        let cfg = LearnerConfig { switches, ir_channel: channel, seed };
        Learner { robot: LearningRobot::new(rom.image, cfg).expect("board"), rom }
    }

    pub fn sym(&self, name: &str) -> u16 {
        let v = self.rom.symbol(name).unwrap_or_else(|| panic!("no symbol {name}"));
        u16::try_from(v).expect("16-bit symbol")
    }

    pub fn peek8(&self, name: &str) -> u8 {
        self.robot.hw.peek(self.sym(name))
    }

    pub fn word_at(&self, addr: u16) -> u16 {
        u16::from_le_bytes([self.robot.hw.peek(addr), self.robot.hw.peek(addr.wrapping_add(1))])
    }

    pub fn u16(&self, name: &str) -> u16 {
        self.word_at(self.sym(name))
    }

    pub fn poke16(&mut self, addr: u16, v: u16) {
        let [lo, hi] = v.to_le_bytes();
        self.robot.hw.poke(addr, lo);
        self.robot.hw.poke(addr.wrapping_add(1), hi);
    }

    /// The five automata, case-major.
    pub fn prob(&self) -> [[i16; NACTS]; NCASES] {
        let base = self.sym("prob");
        let mut t = [[0i16; NACTS]; NCASES];
        for (c, row) in t.iter_mut().enumerate() {
            for (a, p) in row.iter_mut().enumerate() {
                *p = self.word_at(base + 2 * (c * NACTS + a) as u16) as i16;
            }
        }
        t
    }

    pub fn set_row(&mut self, case: usize, row: [i16; NACTS]) {
        let base = self.sym("prob");
        for (a, p) in row.iter().enumerate() {
            self.poke16(base + 2 * (case * NACTS + a) as u16, *p as u16);
        }
    }

    /// Runs the ROM from reset until its main loop has taken `ticks` scans. (RAM holds its
    /// power-on pattern until the ROM has folded and cleared it, about 0.2 s: only then are
    /// its counters counters.)
    pub fn boot<S: Surroundings>(&mut self, env: &mut S, ticks: u16) {
        let mut t = Tstates::from_ms(250);
        self.robot.run_until(t, env);
        while self.u16("ticks") < ticks {
            t += Tstates::from_ms(10);
            self.robot.run_until(t, env);
            assert!(t.0 < Tstates::from_ms(60_000).0, "the learner never ran its main loop");
        }
    }

    /// Calls the ROM's routine `name` with interrupts off and registers A, B, C, D, H, L;
    /// returns (A, HL) when it returns to `test_ret`.
    pub fn call<S: Surroundings>(&mut self, env: &mut S, name: &str, regs: [u8; 6]) -> (u8, u16) {
        let entry = self.sym(name);
        let ret = self.sym("test_ret");
        let sp = 0xF000u16;
        self.poke16(sp, ret);
        let r = &mut self.robot.cpu.regs;
        r.iff1 = false;
        r.iff2 = false;
        r.halted = false;
        r.sp = sp;
        r.pc = entry;
        [r.a, r.b, r.c, r.d, r.h, r.l] = regs;
        for _ in 0..2_000_000 {
            if self.robot.cpu.regs.pc == ret {
                let r = &self.robot.cpu.regs;
                return (r.a, r.hl());
            }
            self.robot.step(env);
        }
        panic!("{name} did not return");
    }

    /// Runs to `until` one CPU step at a time (HALT included, without the board's idle
    /// skipping, so nothing runs unseen), calling `at_entry` each time the CPU enters the
    /// ROM's routine `routine` (for `learn`: the tables as they are after every previous
    /// update).
    pub fn run_watching<S: Surroundings>(
        &mut self,
        env: &mut S,
        until: Tstates,
        routine: &str,
        mut at_entry: impl FnMut(&Learner),
    ) {
        let entry = self.sym(routine);
        while self.robot.cpu.t < until {
            if self.robot.cpu.regs.pc == entry && !self.robot.cpu.regs.halted {
                at_entry(self);
            }
            self.robot.step(env);
        }
    }

    /// Makes the receiver believe only the channel it is tuned to carries a robot, so it
    /// stays there between packets (the channel scan is tested on its own).
    pub fn pin_channel(&mut self) -> u8 {
        let ch = self.peek8("rx_ch");
        let alive = self.sym("alive");
        self.robot.hw.poke(alive, 1 << ch);
        ch
    }

    /// Runs for `ms` milliseconds.
    pub fn run_ms<S: Surroundings>(&mut self, env: &mut S, ms: u64) {
        let until = self.robot.cpu.t + Tstates::from_ms(ms);
        self.robot.run_until(until, env);
    }

    /// Sends `bytes` to this robot's receiver on `channel` as 8N1 frames back to back from
    /// T-state `t0` (as another robot's UART would key them).
    pub fn inject(&mut self, channel: u8, t0: u64, bytes: &[u8]) -> u64 {
        let bits = frames(channel, t0, bytes);
        let end = t0 + (bytes.len() as u64 * FRAME_BITS * BIT_THIRDS).div_ceil(3);
        self.robot.hw.ir.receive_bits(&bits);
        // The board caches when /INT can next change; bits put in from outside change that.
        // A run to the present re-reads every device (as the simulation's quanta do).
        let now = self.robot.cpu.t;
        self.robot.run_until(now, &mut robo80_emu::board::OpenSpace);
        end
    }
}

/// Timed bits of `bytes` as 8N1 frames from `t0`.
pub fn frames(channel: u8, t0: u64, bytes: &[u8]) -> Vec<IrBit> {
    let mut out = Vec::new();
    for (i, &byte) in bytes.iter().enumerate() {
        let start = 3 * t0 + i as u64 * FRAME_BITS * BIT_THIRDS;
        let bits = std::iter::once(false).chain((0..8).map(|k| byte >> k & 1 == 1)).chain([true]);
        for (k, bit) in bits.enumerate() {
            out.push(IrBit { t: bit_start_t(start, k as u64), channel, bit });
        }
    }
    out
}

/// A packet as docs/learner.md draws it: AAh 55h, ID, six (case, action, alpha) records,
/// the 16-bit sum of ID and records, high byte first.
pub fn packet(id: u8, records: &[(u8, u8, i8); 6]) -> Vec<u8> {
    let mut p = vec![0xAA, 0x55, id];
    for &(c, a, al) in records {
        p.extend_from_slice(&[c, a, al as u8]);
    }
    let sum: u16 = p[2..].iter().map(|&b| b as u16).fold(0, u16::wrapping_add);
    p.extend_from_slice(&sum.to_be_bytes());
    p
}

/// Every case's total is `total` and every value within 0..=total.
pub fn assert_invariants(t: &[[i16; NACTS]; NCASES], total: i16, when: &str) {
    for (c, row) in t.iter().enumerate() {
        let sum: i32 = row.iter().map(|&p| p as i32).sum();
        assert_eq!(sum, total as i32, "case {c} total {sum} {when}: {row:?}");
        assert!(
            row.iter().all(|&p| (0..=total).contains(&p)),
            "case {c} out of range {when}: {row:?}"
        );
    }
}
