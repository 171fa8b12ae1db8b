//! The core: registers, the step loop, the machine cycles (the contract is in the crate doc).

/// `per_opcode!(op, |n| body)`: a `match` with one arm per opcode value, `body` run with `n`
/// bound to that arm's constant. The decoders are `#[inline(always)]`, so each arm is the
/// decoder specialised to one opcode and dispatch is a single jump table.
///
/// It earns its place (issue 12 item 6): with the decoders called directly on the runtime
/// opcode instead (`self.exec_decoded(bus, op)` in `exec`, `exec_cb`, `exec_ed`), the core race
/// (`cargo bench -p z80-bench --bench race -- --reps 64`, two interleaved pairs of runs, one
/// binary each, 2026-12-16) fell from 122.8 to 107.6 million instructions/s over the five
/// programs (0.91x to 0.81x z80emu): sieve 138 to 119, crc16 105.5 to 85, fib 113.5 to 101,
/// arith 171 to 144; block (LDIR/LDDR) unchanged at 87. The earlier measurement that found no
/// gain (215-223 vs 224-227 on ZEXDOC) was one run per variant; single runs on this machine
/// swing by up to 2x with the host memory layout (see `at_depth` in the race), which the race
/// now averages out by taking the best over many stack depths.
macro_rules! per_opcode {
    ($op:expr, |$n:ident| $body:expr) => {
        per_opcode!(@arms $op, $n, $body, [0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 167 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217 218 219 220 221 222 223 224 225 226 227 228 229 230 231 232 233 234 235 236 237 238 239 240 241 242 243 244 245 246 247 248 249 250 251 252 253 254 255])
    };
    (@arms $op:expr, $n:ident, $body:expr, [$($lit:literal)*]) => {
        match $op {
            $($lit => {
                let $n: u8 = $lit;
                $body
            })*
        }
    };
}

mod alu;
mod cb;
mod ed;
mod erased;
mod exec;
pub mod flags;

use crate::bus::{Bus, Cycle};
use crate::time::Tstates;

/// The programmer-visible and hidden state of an NMOS Z80.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
    /// WZ, also called MEMPTR: the hidden address latch (its high byte leaks into the Y/X
    /// flags of `BIT n,(HL)`).
    pub wz: u16,
    pub i: u8,
    /// Refresh register: bits 0-6 count M1 cycles, bit 7 is only changed by `LD R,A`.
    pub r: u8,
    pub iff1: bool,
    pub iff2: bool,
    /// Interrupt mode 0, 1 or 2.
    pub im: u8,
    /// Set by EI: no maskable interrupt is accepted after the instruction that set it.
    pub ei: bool,
    /// Set by RETN/RETI when they set IFF1 from 0 to 1: the same delay as after EI (kept apart
    /// from `ei`, which tells that the last instruction was EI).
    #[cfg_attr(feature = "serde", serde(default))]
    pub reti_delay: bool,
    /// Set by LD A,I / LD A,R: an interrupt accepted right after them clears P/V.
    pub p: bool,
    /// The flags written by the last instruction, 0 if it wrote none (SCF/CCF read it).
    pub q: u8,
    /// In HALT: executing NOP M1 cycles until an interrupt.
    pub halted: bool,
}

impl Registers {
    #[inline(always)]
    pub fn af(&self) -> u16 {
        u16::from_be_bytes([self.a, self.f])
    }
    #[inline(always)]
    pub fn bc(&self) -> u16 {
        u16::from_be_bytes([self.b, self.c])
    }
    #[inline(always)]
    pub fn de(&self) -> u16 {
        u16::from_be_bytes([self.d, self.e])
    }
    #[inline(always)]
    pub fn hl(&self) -> u16 {
        u16::from_be_bytes([self.h, self.l])
    }
    #[inline(always)]
    pub fn set_af(&mut self, v: u16) {
        [self.a, self.f] = v.to_be_bytes();
    }
    #[inline(always)]
    pub fn set_bc(&mut self, v: u16) {
        [self.b, self.c] = v.to_be_bytes();
    }
    #[inline(always)]
    pub fn set_de(&mut self, v: u16) {
        [self.d, self.e] = v.to_be_bytes();
    }
    #[inline(always)]
    pub fn set_hl(&mut self, v: u16) {
        [self.h, self.l] = v.to_be_bytes();
    }
}

/// Which register a DD/FD prefix substitutes for HL.
pub(crate) const HL: u8 = 0;
pub(crate) const IX: u8 = 1;
pub(crate) const IY: u8 = 2;
/// Added to a pending prefix ([`Z80::pending_prefix`]) fetched in an IM 0 response: the
/// response goes on, its next opcode byte comes from the device too.
const IM0_PREFIX: u8 = 4;

/// What the last [`Z80::step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum StepKind {
    Instruction,
    /// One DD/FD prefix that was followed by another prefix.
    Prefix,
    Halted,
    Interrupt,
    Nmi,
}

/// An NMOS Z80.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Z80 {
    pub regs: Registers,
    /// The T-state at which the next machine cycle starts.
    pub t: Tstates,
    /// A DD/FD prefix already fetched whose instruction the next step runs: 0 none, 1 DD,
    /// 2 FD; plus 4 if it came from the device in an IM 0 response.
    pub pending_prefix: u8,
    /// Q of the previous instruction, for SCF/CCF.
    last_q: u8,
    /// Also state: right after an NMI response (`Some(Nmi)`) a latched NMI edge is dropped.
    last_kind: Option<StepKind>,
}

impl Z80 {
    /// A Z80 after power-on and /RESET: PC = 0, IFF1 = IFF2 = 0, IM 0, I = R = 0; AF and SP
    /// read FFFFh (as measured on NMOS parts; the other registers are undefined, 0 here).
    pub fn new() -> Self {
        let mut cpu = Z80::default();
        cpu.reset();
        cpu.regs.set_af(0xFFFF);
        cpu.regs.sp = 0xFFFF;
        cpu
    }

    /// /RESET: PC, I, R, IFF1, IFF2, IM cleared; the rest kept. The clock keeps counting.
    pub fn reset(&mut self) {
        let r = &mut self.regs;
        r.pc = 0;
        r.i = 0;
        r.r = 0;
        r.iff1 = false;
        r.iff2 = false;
        r.im = 0;
        r.ei = false;
        r.reti_delay = false;
        r.p = false;
        r.q = 0;
        r.halted = false;
        self.pending_prefix = HL;
        self.last_q = 0;
    }

    /// In HALT: accounts for `cycles` NOP M1 cycles at once (4 T and one R increment each)
    /// without reporting their fetches, for a board that skips idle time to its next event.
    /// Does nothing outside HALT.
    pub fn skip_halt_cycles(&mut self, cycles: u64) {
        if !self.regs.halted || self.pending_prefix != HL {
            return;
        }
        self.t += 4 * cycles;
        let r = self.regs.r;
        self.regs.r = (r & 0x80) | ((r as u64 + cycles) & 0x7F) as u8;
        self.last_q = 0;
        self.regs.q = 0;
        self.regs.ei = false;
        self.regs.reti_delay = false;
        self.regs.p = false;
    }

    /// Accounts for `n` more runs of a loop iteration that the board has proved to be a fixed
    /// point of the machine (it ran one and found every register, flag and hidden latch as
    /// before, except the clock and R): the clock moves by `n * period_t` and R's low seven
    /// bits by `n * m1_per_iteration` (its M1 cycles per iteration), exactly what running the
    /// iterations would do. The board is responsible for the proof (its bus answers must not
    /// change over the skipped time); see `robo80-emu`'s `board::spin`.
    pub fn skip_loop_iterations(&mut self, n: u64, period_t: u64, m1_per_iteration: u8) {
        self.t += n * period_t;
        let r = self.regs.r;
        let m1 = n.wrapping_mul(m1_per_iteration as u64);
        self.regs.r = (r & 0x80) | ((r as u64).wrapping_add(m1) & 0x7F) as u8;
    }

    /// What the last [`Z80::step`] did (None before the first).
    pub fn last_step(&self) -> Option<StepKind> {
        self.last_kind
    }

    /// Q of the previous instruction (the value SCF and CCF read), for saving the CPU.
    pub fn last_q(&self) -> u8 {
        self.last_q
    }

    /// Restores the state outside [`Registers`]: Q of the previous instruction and what the
    /// last step did (a snapshot being loaded).
    pub fn restore_last(&mut self, last_q: u8, last_step: Option<StepKind>) {
        self.last_q = last_q;
        self.last_kind = last_step;
    }

    /// Runs one instruction, one interrupt acceptance or one HALT M1 cycle; returns its
    /// T-states.
    pub fn step<B: Bus>(&mut self, bus: &mut B) -> u32 {
        let start = self.t;
        let (kind, last_q) = self.step_inner(bus, self.last_kind);
        self.last_kind = Some(kind);
        self.last_q = last_q;
        (self.t - start).0 as u32
    }

    /// [`Z80::step`], not inlined. Every call site of `step` (or `run_until`) gets the whole
    /// decoder inlined, 45-100 KB of machine code and seconds of release build each; code that
    /// steps the core from several places off its hot loop (single-stepping, probes, tests)
    /// calls this instead and shares one copy per bus type.
    #[inline(never)]
    pub fn step_out_of_line<B: Bus>(&mut self, bus: &mut B) -> u32 {
        self.step(bus)
    }

    /// Runs until the clock reaches `until` (the last instruction may end past it);
    /// [`Z80::last_step`] tells what the last of its steps did.
    #[inline(always)]
    pub fn run_until<B: Bus>(&mut self, bus: &mut B, until: Tstates) {
        // What the last step did and Q of the instruction before it, kept in locals and
        // stored once at the end: two stores per instruction less (the step loop's state
        // lives in memory, and this host does one store per cycle).
        let (mut last, mut last_q) = (self.last_kind, self.last_q);
        while self.t < until {
            let (kind, q) = self.step_inner(bus, last);
            last = Some(kind);
            last_q = q;
        }
        self.last_kind = last;
        self.last_q = last_q;
    }

    #[inline(always)]
    /// One step; `last` is what the previous step did ([`Z80::last_step`]). Returns what
    /// this step did and Q of the previous instruction, which the caller stores in
    /// `last_q` (the step stores it there itself only where SCF and CCF read it).
    fn step_inner<B: Bus>(&mut self, bus: &mut B, last: Option<StepKind>) -> (StepKind, u8) {
        if self.pending_prefix != HL {
            return (self.resume_prefixed(bus), self.last_q);
        }
        let sample = Tstates(self.t.0.saturating_sub(1));
        // Right after an NMI response the latched edge is dropped, not taken: it came during
        // the response (crate doc). Asked first, so a bus without /NMI pays nothing.
        if bus.nmi_edge(sample) && last != Some(StepKind::Nmi) {
            self.accept_nmi(bus);
            return (StepKind::Nmi, self.last_q);
        }
        if self.regs.iff1 && !(self.regs.ei | self.regs.reti_delay) && bus.int_line(sample) {
            self.accept_int(bus);
            return (StepKind::Interrupt, self.last_q);
        }
        let last_q = self.begin_instruction();
        if self.regs.halted {
            // HALT: an opcode fetch at PC whose byte is ignored; PC does not move.
            self.m1_at(bus, self.regs.pc);
            return (StepKind::Halted, last_q);
        }
        let op = self.m1(bus);
        (self.dispatch(bus, op, last_q), last_q)
    }

    /// A prefix left pending by an IM 0 response keeps the response going.
    fn mark_im0_prefix(&mut self) {
        if self.pending_prefix != HL {
            self.pending_prefix |= IM0_PREFIX;
        }
    }

    /// Runs the instruction whose first opcode byte is `op`.
    ///
    /// One `per_opcode!` jump table for all 256 first bytes, prefixes included, inlined with
    /// the CB, ED and DD/FD tables into the step loop: no call per instruction, and each table
    /// its own indirect jump for the branch predictor. Against a compare chain for the four
    /// prefixes and one out-of-line `exec` call, this took the core race from 0.91x to 1.09x
    /// z80emu (all programs; see the commit that made it).
    #[inline(always)]
    fn dispatch<B: Bus>(&mut self, bus: &mut B, op: u8, last_q: u8) -> StepKind {
        per_opcode!(op, |n| {
            // Q of the previous instruction goes where SCF and CCF (also after DD/FD) read it.
            if matches!(n, 0x37 | 0x3F | 0xDD | 0xFD) {
                self.last_q = last_q;
            }
            self.dispatch_opcode(bus, n)
        })
    }

    /// The arm of [`Z80::dispatch`] for the constant `n`.
    #[inline(always)]
    fn dispatch_opcode<B: Bus>(&mut self, bus: &mut B, n: u8) -> StepKind {
        match n {
            0xDD => self.run_prefixed(bus, IX),
            0xFD => self.run_prefixed(bus, IY),
            0xCB => {
                self.exec_cb(bus);
                StepKind::Instruction
            }
            0xED => {
                self.exec_ed(bus);
                StepKind::Instruction
            }
            _ => {
                self.exec_decoded::<HL, B>(bus, n);
                StepKind::Instruction
            }
        }
    }

    /// After a DD/FD prefix: fetch the opcode and run it with HL replaced by IX or IY.
    #[inline(always)]
    fn run_prefixed<B: Bus>(&mut self, bus: &mut B, idx: u8) -> StepKind {
        let op = self.m1(bus);
        match op {
            0xDD => {
                self.pending_prefix = IX;
                StepKind::Prefix
            }
            0xFD => {
                self.pending_prefix = IY;
                StepKind::Prefix
            }
            0xCB => {
                self.exec_ddcb(bus, idx);
                StepKind::Instruction
            }
            // DD ED: the DD is ignored and the ED instruction runs as usual.
            0xED => {
                self.exec_ed(bus);
                StepKind::Instruction
            }
            _ => {
                if idx == IX {
                    self.exec::<IX, B>(bus, op);
                } else {
                    self.exec::<IY, B>(bus, op);
                }
                StepKind::Instruction
            }
        }
    }

    /// Per-instruction bookkeeping of the hidden state: EI delay, the LD A,I flag, Q.
    /// Returns Q of the previous instruction (for `last_q`).
    #[inline(always)]
    #[must_use]
    fn begin_instruction(&mut self) -> u8 {
        // Mostly all false already: tested rather than stored (the host CPU does one store
        // per cycle on this machine, two loads).
        if self.regs.ei | self.regs.reti_delay | self.regs.p {
            self.regs.ei = false;
            self.regs.reti_delay = false;
            self.regs.p = false;
        }
        let last_q = self.regs.q;
        self.regs.q = 0;
        last_q
    }

    /// Maskable interrupt acceptance in the current mode.
    fn accept_int<B: Bus>(&mut self, bus: &mut B) {
        // The NMOS LD A,I / LD A,R bug: the acknowledge resets IFF2 before P/V is written.
        if self.regs.p {
            self.regs.f &= !flags::PF;
        }
        self.leave_halt_for_interrupt();
        self.regs.iff1 = false;
        self.regs.iff2 = false;
        match self.regs.im {
            // The whole decoder once, behind a `dyn` bus (`erased`).
            0 => self.respond_im0(bus),
            1 => {
                // 7 T acknowledge (IORQ + 2 waits + 1 for SP), push PC: 13 T.
                self.int_ack_cycle(bus, 7);
                self.push16(bus, self.regs.pc);
                self.regs.pc = 0x0038;
                self.regs.wz = 0x0038;
            }
            _ => {
                // 7 T acknowledge, push PC (6 T), read the vector (6 T): 19 T.
                let low = self.int_ack_cycle(bus, 7);
                self.push16(bus, self.regs.pc);
                let table = u16::from_be_bytes([self.regs.i, low]);
                let lo = self.rd(bus, table);
                let hi = self.rd(bus, table.wrapping_add(1));
                let target = u16::from_le_bytes([lo, hi]);
                self.regs.pc = target;
                self.regs.wz = target;
            }
        }
    }

    /// NMI: a 5 T dummy opcode fetch, push PC, jump to 0066h: 11 T. IFF2 keeps the old IFF1.
    fn accept_nmi<B: Bus>(&mut self, bus: &mut B) {
        self.leave_halt_for_interrupt();
        self.regs.iff1 = false;
        self.m1_at(bus, self.regs.pc);
        self.idle(1);
        self.push16(bus, self.regs.pc);
        self.regs.pc = 0x0066;
        self.regs.wz = 0x0066;
    }

    #[inline(always)]
    fn leave_halt_for_interrupt(&mut self) {
        self.regs.halted = false;
        self.regs.p = false;
        self.regs.ei = false;
        self.regs.reti_delay = false;
        self.last_q = self.regs.q;
        self.regs.q = 0;
    }

    /// The interrupt acknowledge M1: R counts it like an opcode fetch.
    fn int_ack_cycle<B: Bus>(&mut self, bus: &mut B, len_t: u64) -> u8 {
        let t = self.t + 2;
        let v = bus.int_ack(t);
        self.t += len_t;
        if B::HAS_WAIT_STATES {
            self.t += bus.wait_states(Cycle::IntAck, self.regs.pc, t) as u64;
        }
        self.inc_r();
        v
    }

    // ---- machine cycles -------------------------------------------------------------------

    #[inline(always)]
    fn inc_r(&mut self) {
        let r = self.regs.r;
        self.regs.r = (r & 0x80) | (r.wrapping_add(1) & 0x7F);
    }

    /// Opcode fetch at PC: 4 T, PC + 1, R + 1. In an IM 0 response: an acknowledge cycle.
    #[inline(always)]
    fn m1<B: Bus>(&mut self, bus: &mut B) -> u8 {
        if B::IM0_RESPONSE {
            return self.int_ack_cycle(bus, 6);
        }
        let pc = self.regs.pc;
        let op = self.m1_at(bus, pc);
        self.regs.pc = pc.wrapping_add(1);
        op
    }

    #[inline(always)]
    fn m1_at<B: Bus>(&mut self, bus: &mut B, addr: u16) -> u8 {
        let t = self.t + 1;
        let op = bus.fetch(addr, t);
        self.t += 4;
        if B::HAS_WAIT_STATES {
            self.t += bus.wait_states(Cycle::Fetch, addr, t) as u64;
        }
        self.inc_r();
        op
    }

    /// Memory read: 3 T.
    #[inline(always)]
    fn rd<B: Bus>(&mut self, bus: &mut B, addr: u16) -> u8 {
        let t = self.t + 1;
        let v = bus.read(addr, t);
        self.t += 3;
        if B::HAS_WAIT_STATES {
            self.t += bus.wait_states(Cycle::MemRead, addr, t) as u64;
        }
        v
    }

    /// Memory write: 3 T.
    #[inline(always)]
    fn wr<B: Bus>(&mut self, bus: &mut B, addr: u16, v: u8) {
        let t = self.t + 1;
        bus.write(addr, v, t);
        self.t += 3;
        if B::HAS_WAIT_STATES {
            self.t += bus.wait_states(Cycle::MemWrite, addr, t) as u64;
        }
    }

    /// I/O read: 4 T (one automatic wait state).
    #[inline(always)]
    fn io_rd<B: Bus>(&mut self, bus: &mut B, port: u16) -> u8 {
        let t = self.t + 2;
        let v = bus.input(port, t);
        self.t += 4;
        if B::HAS_WAIT_STATES {
            self.t += bus.wait_states(Cycle::IoRead, port, t) as u64;
        }
        v
    }

    /// I/O write: 4 T.
    #[inline(always)]
    fn io_wr<B: Bus>(&mut self, bus: &mut B, port: u16, v: u8) {
        let t = self.t + 2;
        bus.output(port, v, t);
        self.t += 4;
        if B::HAS_WAIT_STATES {
            self.t += bus.wait_states(Cycle::IoWrite, port, t) as u64;
        }
    }

    /// Internal T-states with no bus access.
    #[inline(always)]
    fn idle(&mut self, n: u64) {
        self.t += n;
    }

    /// The byte at PC (an operand): 3 T, PC + 1. In an IM 0 response the device supplies it
    /// and PC stays.
    #[inline(always)]
    fn imm<B: Bus>(&mut self, bus: &mut B) -> u8 {
        if B::IM0_RESPONSE {
            let t = self.t + 1;
            let pc = self.regs.pc;
            let v = bus.int_read(pc, t);
            self.t += 3;
            if B::HAS_WAIT_STATES {
                self.t += bus.wait_states(Cycle::MemRead, pc, t) as u64;
            }
            return v;
        }
        let pc = self.regs.pc;
        let v = self.rd(bus, pc);
        self.regs.pc = pc.wrapping_add(1);
        v
    }

    /// A little-endian word at PC: 6 T.
    #[inline(always)]
    fn imm16<B: Bus>(&mut self, bus: &mut B) -> u16 {
        let lo = self.imm(bus);
        let hi = self.imm(bus);
        u16::from_le_bytes([lo, hi])
    }

    /// Push: high byte to SP-1, then low byte to SP-2: 6 T.
    #[inline(always)]
    fn push16<B: Bus>(&mut self, bus: &mut B, v: u16) {
        let [hi, lo] = v.to_be_bytes();
        let sp = self.regs.sp.wrapping_sub(1);
        self.wr(bus, sp, hi);
        let sp = sp.wrapping_sub(1);
        self.wr(bus, sp, lo);
        self.regs.sp = sp;
    }

    /// Pop: low byte from SP, high from SP+1: 6 T.
    #[inline(always)]
    fn pop16<B: Bus>(&mut self, bus: &mut B) -> u16 {
        let sp = self.regs.sp;
        let lo = self.rd(bus, sp);
        let hi = self.rd(bus, sp.wrapping_add(1));
        self.regs.sp = sp.wrapping_add(2);
        u16::from_le_bytes([lo, hi])
    }
}

/// The bus as the core sees it during an IM 0 response: opcode fetches are acknowledge
/// cycles, operand reads come from the device, PC does not advance (see [`crate::bus`]).
struct Im0Response<'a, B>(&'a mut B);

/// The [`Bus`] methods but `wait_states`, each passed to `self.0` (the core's bus adapters).
macro_rules! forward_bus {
    () => {
        fn fetch(&mut self, addr: u16, t: Tstates) -> u8 {
            self.0.fetch(addr, t)
        }
        fn read(&mut self, addr: u16, t: Tstates) -> u8 {
            self.0.read(addr, t)
        }
        fn write(&mut self, addr: u16, value: u8, t: Tstates) {
            self.0.write(addr, value, t)
        }
        fn input(&mut self, port: u16, t: Tstates) -> u8 {
            self.0.input(port, t)
        }
        fn output(&mut self, port: u16, value: u8, t: Tstates) {
            self.0.output(port, value, t)
        }
        fn int_ack(&mut self, t: Tstates) -> u8 {
            self.0.int_ack(t)
        }
        fn int_read(&mut self, addr: u16, t: Tstates) -> u8 {
            self.0.int_read(addr, t)
        }
        fn int_line(&mut self, t: Tstates) -> bool {
            self.0.int_line(t)
        }
        fn nmi_edge(&mut self, t: Tstates) -> bool {
            self.0.nmi_edge(t)
        }
    };
}
pub(crate) use forward_bus;

impl<B: Bus> Bus for Im0Response<'_, B> {
    const HAS_WAIT_STATES: bool = B::HAS_WAIT_STATES;
    const IM0_RESPONSE: bool = true;

    forward_bus!();

    fn wait_states(&mut self, cycle: Cycle, addr: u16, t: Tstates) -> u32 {
        self.0.wait_states(cycle, addr, t)
    }
}
