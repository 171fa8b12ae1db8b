//! Known-answer tests: whole-program T-state totals and bus timing, computed by hand from the
//! Zilog Z80 CPU User Manual (UM0080) instruction tables. Each program's listing carries the
//! per-instruction T-states and the sum. Programs are hand-assembled (cross-checked with
//! pasmo). Every run ends with a HALT, whose own 4 T-states are in the total.
//!
//! Bus timing: a machine cycle that starts at T-state `s` reports a memory access at `s + 1`
//! and an I/O access at `s + 2` (emu/src/bus.rs). The cycle lengths per instruction come from
//! UM0080 (M1 4 or 5, MR 3 or more, MW 3 or more, IO 4).

mod kat_support;
use kat_support::{acc, cpu_at, run_to_halt, Kind, RecBus};

/// ```text
/// 0100 06 0A   LD B,10      7
/// 0102 05      DEC B        4 x 10         =  40
/// 0103 20 FD   JR NZ,0102h 12 x 9 + 7 x 1  = 115
/// 0105 76      HALT         4
///                          ---
///                          166
/// ```
#[test]
fn dec_jr_nz_loop_takes_166_t() {
    let mut bus = RecBus::with(0x0100, &[0x06, 0x0A, 0x05, 0x20, 0xFD, 0x76]);
    let mut cpu = cpu_at(0x0100, 0x8000);
    assert_eq!(run_to_halt(&mut cpu, &mut bus, 100), 166);
    assert_eq!(cpu.regs.b, 0);
    assert_eq!(cpu.regs.pc, 0x0106);
}

/// ```text
/// 0100 06 05   LD B,5       7
/// 0102 00      NOP          4 x 5           = 20
/// 0103 10 FD   DJNZ 0102h  13 x 4 + 8 x 1   = 60
/// 0105 76      HALT         4
///                          ---
///                           91
/// ```
#[test]
fn djnz_loop_takes_91_t() {
    let mut bus = RecBus::with(0x0100, &[0x06, 0x05, 0x00, 0x10, 0xFD, 0x76]);
    let mut cpu = cpu_at(0x0100, 0x8000);
    assert_eq!(run_to_halt(&mut cpu, &mut bus, 100), 91);
    assert_eq!(cpu.regs.b, 0);
}

/// ```text
/// 0100 21 00 20  LD HL,2000h  10
/// 0103 11 00 30  LD DE,3000h  10
/// 0106 01 05 00  LD BC,5      10
/// 0109 ED B0     LDIR         21 x 4 + 16 x 1 = 100
/// 010B 76        HALT          4
///                            ---
///                            134
/// ```
/// Flags after LDIR (F was 0, A = 0): H 0, N 0, P/V 0 (BC = 0), S Z C kept; bits 3 and 5 come
/// from A + last byte = 05h (bit 3 of it, bit 1 of it for 5): both 0. F = 00h.
#[test]
fn ldir_of_5_bytes_takes_134_t_and_copies() {
    let mut bus = RecBus::with(
        0x0100,
        &[0x21, 0x00, 0x20, 0x11, 0x00, 0x30, 0x01, 0x05, 0x00, 0xED, 0xB0, 0x76],
    );
    bus.load(0x2000, &[1, 2, 3, 4, 5]);
    let mut cpu = cpu_at(0x0100, 0x8000);
    assert_eq!(run_to_halt(&mut cpu, &mut bus, 100), 134);
    assert_eq!(&bus.mem[0x3000..0x3006], &[1, 2, 3, 4, 5, 0]);
    let r = cpu.regs;
    assert_eq!((r.h, r.l, r.d, r.e, r.b, r.c), (0x20, 0x05, 0x30, 0x05, 0, 0));
    assert_eq!(r.f, 0x00);

    // Each pass starts at s = 30 + 21 k: ED at s+1, B0 at s+5, MR 3 at s+8 (reported s+9),
    // MW 5 at s+11 (reported s+12), then 5 internal T-states when it repeats.
    let data: Vec<_> = bus
        .log
        .iter()
        .copied()
        .filter(|a| a.t >= 30 && matches!(a.kind, Kind::Read | Kind::Write))
        .collect();
    let mut expected = Vec::new();
    for k in 0..5u16 {
        let s = 30 + 21 * u64::from(k);
        expected.push(acc(Kind::Read, 0x2000 + k, k as u8 + 1, s + 9));
        expected.push(acc(Kind::Write, 0x3000 + k, k as u8 + 1, s + 12));
    }
    assert_eq!(data, expected);
    let fetches: Vec<_> = bus.of(Kind::Fetch).iter().map(|a| (a.addr, a.t)).collect();
    assert_eq!(&fetches[3..5], &[(0x0109, 31), (0x010A, 35)]);
    assert_eq!(&fetches[5..7], &[(0x0109, 52), (0x010A, 56)]);
}

/// ```text
/// 0100 21 00 20  LD HL,2000h  10
/// 0103 01 08 00  LD BC,8      10
/// 0106 3E 33     LD A,33h      7
/// 0108 ED B1     CPIR         21 x 2 (11h, 22h) + 16 (33h found) = 58
/// 010A 76        HALT          4
///                            ---
///                             89
/// ```
/// Flags: A - 33h = 0: Z 1, S 0, H 0, N 1, P/V 1 (BC = 5), C kept (0); bits 3 and 5 from
/// A - (HL) - H = 0: both 0. F = 46h.
#[test]
fn cpir_stops_on_the_match_in_89_t() {
    let mut bus =
        RecBus::with(0x0100, &[0x21, 0x00, 0x20, 0x01, 0x08, 0x00, 0x3E, 0x33, 0xED, 0xB1, 0x76]);
    bus.load(0x2000, &[0x11, 0x22, 0x33, 0x44]);
    let mut cpu = cpu_at(0x0100, 0x8000);
    assert_eq!(run_to_halt(&mut cpu, &mut bus, 100), 89);
    let r = cpu.regs;
    assert_eq!((r.h, r.l, r.b, r.c), (0x20, 0x03, 0, 5));
    assert_eq!(r.f, 0x46);
}

/// Conditional calls and returns, taken and not, and JP cc (10 T either way).
///
/// ```text
/// 0400 31 00 80  LD SP,8000h    10
/// 0403 01 34 12  LD BC,1234h    10
/// 0406 C5        PUSH BC        11
/// 0407 AF        XOR A           4    Z = 1
/// 0408 C4 20 04  CALL NZ,0420h  10    not taken
/// 040B CC 20 04  CALL Z,0420h   17    taken
/// 0420 C0        RET NZ          5    not taken
/// 0421 C8        RET Z          11    taken
/// 040E D1        POP DE         10
/// 040F CA 18 04  JP Z,0418h     10    taken
/// 0418 C2 00 00  JP NZ,0000h    10    not taken
/// 041B 76        HALT            4
///                              ---
///                              112
/// ```
#[test]
fn call_ret_push_pop_program_takes_112_t() {
    let mut bus = RecBus::with(
        0x0400,
        &[
            0x31, 0x00, 0x80, 0x01, 0x34, 0x12, 0xC5, 0xAF, 0xC4, 0x20, 0x04, 0xCC, 0x20, 0x04,
            0xD1, 0xCA, 0x18, 0x04, 0x76,
        ],
    );
    bus.load(0x0418, &[0xC2, 0x00, 0x00, 0x76]);
    bus.load(0x0420, &[0xC0, 0xC8]);
    let mut cpu = cpu_at(0x0400, 0x0000);
    assert_eq!(run_to_halt(&mut cpu, &mut bus, 100), 112);
    let r = cpu.regs;
    assert_eq!((r.d, r.e, r.sp, r.pc), (0x12, 0x34, 0x8000, 0x041C));
    // The CALL Z pushed its return address 040Eh below the pushed BC.
    assert_eq!(bus.word(0x7FFC), 0x040E);
}

/// PUSH BC: M1 5 (fetch at 1), MW 3 at 5 (high byte to SP-1, reported 6), MW 3 at 8 (low
/// byte to SP-2, reported 9). 11 T.
#[test]
fn push_writes_high_byte_at_t6_and_low_byte_at_t9() {
    let mut bus = RecBus::with(0x0100, &[0xC5]);
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.b = 0x12;
    cpu.regs.c = 0x34;
    assert_eq!(cpu.step_out_of_line(&mut bus), 11);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Fetch, 0x0100, 0xC5, 1),
            acc(Kind::Write, 0x7FFF, 0x12, 6),
            acc(Kind::Write, 0x7FFE, 0x34, 9),
        ]
    );
    assert_eq!(cpu.regs.sp, 0x7FFE);
}

/// POP DE: M1 4, MR 3 at 4 (low, reported 5), MR 3 at 7 (high, reported 8). 10 T.
#[test]
fn pop_reads_at_t5_and_t8() {
    let mut bus = RecBus::with(0x0100, &[0xD1]);
    bus.load(0x7FFE, &[0xCD, 0xAB]);
    let mut cpu = cpu_at(0x0100, 0x7FFE);
    assert_eq!(cpu.step_out_of_line(&mut bus), 10);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Fetch, 0x0100, 0xD1, 1),
            acc(Kind::Read, 0x7FFE, 0xCD, 5),
            acc(Kind::Read, 0x7FFF, 0xAB, 8),
        ]
    );
    assert_eq!((cpu.regs.d, cpu.regs.e, cpu.regs.sp), (0xAB, 0xCD, 0x8000));
}

/// CALL nn: M1 4, MR 3 (low, 5), MR 4 (high, 8), MW 3 (PC high, 12), MW 3 (PC low, 15). 17 T.
#[test]
fn call_bus_cycles() {
    let mut bus = RecBus::with(0x0100, &[0xCD, 0x34, 0x12]);
    let mut cpu = cpu_at(0x0100, 0x8000);
    assert_eq!(cpu.step_out_of_line(&mut bus), 17);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Fetch, 0x0100, 0xCD, 1),
            acc(Kind::Read, 0x0101, 0x34, 5),
            acc(Kind::Read, 0x0102, 0x12, 8),
            acc(Kind::Write, 0x7FFF, 0x01, 12),
            acc(Kind::Write, 0x7FFE, 0x03, 15),
        ]
    );
    assert_eq!((cpu.regs.pc, cpu.regs.wz), (0x1234, 0x1234));
}

/// RET: M1 4, MR 3 (5), MR 3 (8). 10 T.
#[test]
fn ret_bus_cycles() {
    let mut bus = RecBus::with(0x0100, &[0xC9]);
    bus.load(0x7FFE, &[0x34, 0x12]);
    let mut cpu = cpu_at(0x0100, 0x7FFE);
    assert_eq!(cpu.step_out_of_line(&mut bus), 10);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Fetch, 0x0100, 0xC9, 1),
            acc(Kind::Read, 0x7FFE, 0x34, 5),
            acc(Kind::Read, 0x7FFF, 0x12, 8),
        ]
    );
    assert_eq!((cpu.regs.pc, cpu.regs.sp), (0x1234, 0x8000));
}

/// EX (SP),HL: M1 4, MR 3 (SP, 5), MR 4 (SP+1, 8), MW 3 (SP+1 <- H, 12), MW 5 (SP <- L, 15).
/// 19 T.
#[test]
fn ex_sp_hl_bus_cycles() {
    let mut bus = RecBus::with(0x0100, &[0xE3]);
    bus.load(0x8000, &[0xEF, 0xBE]);
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.h = 0x12;
    cpu.regs.l = 0x34;
    assert_eq!(cpu.step_out_of_line(&mut bus), 19);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Fetch, 0x0100, 0xE3, 1),
            acc(Kind::Read, 0x8000, 0xEF, 5),
            acc(Kind::Read, 0x8001, 0xBE, 8),
            acc(Kind::Write, 0x8001, 0x12, 12),
            acc(Kind::Write, 0x8000, 0x34, 15),
        ]
    );
    assert_eq!((cpu.regs.h, cpu.regs.l, cpu.regs.wz), (0xBE, 0xEF, 0xBEEF));
}

/// LD (IX+5),AAh: M1 4 (DD, 1), M1 4 (36, 5), MR 3 (d, 9), MR 5 (n, 12), MW 3 (17). 19 T.
#[test]
fn ld_indexed_immediate_bus_cycles() {
    let mut bus = RecBus::with(0x0100, &[0xDD, 0x36, 0x05, 0xAA]);
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.ix = 0x2000;
    assert_eq!(cpu.step_out_of_line(&mut bus), 19);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Fetch, 0x0100, 0xDD, 1),
            acc(Kind::Fetch, 0x0101, 0x36, 5),
            acc(Kind::Read, 0x0102, 0x05, 9),
            acc(Kind::Read, 0x0103, 0xAA, 12),
            acc(Kind::Write, 0x2005, 0xAA, 17),
        ]
    );
    assert_eq!(cpu.regs.r, 2, "two M1 cycles");
}

/// OUT (n),A: M1 4, MR 3 (n, 5), IO write 4 starting at 7 (reported 9); port A << 8 | n. 11 T.
#[test]
fn out_n_a_bus_cycles() {
    let mut bus = RecBus::with(0x0100, &[0xD3, 0x7F]);
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.a = 0x42;
    assert_eq!(cpu.step_out_of_line(&mut bus), 11);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Fetch, 0x0100, 0xD3, 1),
            acc(Kind::Read, 0x0101, 0x7F, 5),
            acc(Kind::Out, 0x427F, 0x42, 9),
        ]
    );
}

/// IN A,(n): M1 4, MR 3 (n, 5), IO read 4 starting at 7 (reported 9). 11 T.
#[test]
fn in_a_n_bus_cycles() {
    let mut bus = RecBus::with(0x0100, &[0xDB, 0xFE]);
    bus.io_byte = 0x99;
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.a = 0x12;
    cpu.regs.f = 0xFF;
    assert_eq!(cpu.step_out_of_line(&mut bus), 11);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Fetch, 0x0100, 0xDB, 1),
            acc(Kind::Read, 0x0101, 0xFE, 5),
            acc(Kind::In, 0x12FE, 0x99, 9),
        ]
    );
    assert_eq!(cpu.regs.a, 0x99);
    assert_eq!(cpu.regs.f, 0xFF, "IN A,(n) changes no flag");
}

/// The T-state counter carries on across steps: 3 NOPs from T = 1000 end at 1012, and each
/// fetch is stamped on the running clock.
#[test]
fn bus_stamps_follow_the_running_clock() {
    let mut bus = RecBus::with(0x0100, &[0x00, 0x00, 0x00]);
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.t = robo80_z80::Tstates(1000);
    for _ in 0..3 {
        assert_eq!(cpu.step_out_of_line(&mut bus), 4);
    }
    assert_eq!(cpu.t.0, 1012);
    let t: Vec<_> = bus.log.iter().map(|a| a.t).collect();
    assert_eq!(t, [1001, 1005, 1009]);
}

/// A bus that adds `n` wait states to every machine cycle of one kind.
struct Waiting {
    inner: RecBus,
    cycle: robo80_z80::Cycle,
    n: u32,
}

impl robo80_z80::Bus for Waiting {
    const HAS_WAIT_STATES: bool = true;
    fn fetch(&mut self, addr: u16, t: robo80_z80::Tstates) -> u8 {
        self.inner.fetch(addr, t)
    }
    fn read(&mut self, addr: u16, t: robo80_z80::Tstates) -> u8 {
        self.inner.read(addr, t)
    }
    fn write(&mut self, addr: u16, value: u8, t: robo80_z80::Tstates) {
        self.inner.write(addr, value, t)
    }
    fn wait_states(
        &mut self,
        cycle: robo80_z80::Cycle,
        _addr: u16,
        _t: robo80_z80::Tstates,
    ) -> u32 {
        if cycle == self.cycle {
            self.n
        } else {
            0
        }
    }
}

/// One wait state on each memory write: PUSH BC = M1 5 + MW (3 + 1) + MW (3 + 1) = 13 T, the
/// second write strobed one T-state later (at 10, not 9).
#[test]
fn a_wait_state_on_writes_lengthens_push_and_moves_the_second_write() {
    let mut bus =
        Waiting { inner: RecBus::with(0x0100, &[0xC5]), cycle: robo80_z80::Cycle::MemWrite, n: 1 };
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.b = 0x12;
    cpu.regs.c = 0x34;
    assert_eq!(cpu.step_out_of_line(&mut bus), 13);
    assert_eq!(
        bus.inner.log,
        [
            acc(Kind::Fetch, 0x0100, 0xC5, 1),
            acc(Kind::Write, 0x7FFF, 0x12, 6),
            acc(Kind::Write, 0x7FFE, 0x34, 10),
        ]
    );
}

/// Two wait states on each opcode fetch: LD A,n; NOP = (4 + 2 + 3) + (4 + 2) = 15 T; the
/// operand read moves from 5 to 7 and the second fetch from 8 to 10.
#[test]
fn wait_states_on_fetches_delay_everything_after_them() {
    let mut bus = Waiting {
        inner: RecBus::with(0x0100, &[0x3E, 0x42, 0x00]),
        cycle: robo80_z80::Cycle::Fetch,
        n: 2,
    };
    let mut cpu = cpu_at(0x0100, 0x8000);
    assert_eq!(cpu.step_out_of_line(&mut bus), 9);
    assert_eq!(cpu.step_out_of_line(&mut bus), 6);
    assert_eq!(
        bus.inner.log,
        [
            acc(Kind::Fetch, 0x0100, 0x3E, 1),
            acc(Kind::Read, 0x0101, 0x42, 7),
            acc(Kind::Fetch, 0x0102, 0x00, 10),
        ]
    );
    assert_eq!(cpu.regs.a, 0x42);
}
