//! Known-answer tests for interrupts across instructions: what a single-instruction suite
//! cannot see. Expected values come from the Zilog Z80 CPU User Manual (UM0080, "Interrupt
//! Response" and the instruction tables) and Sean Young, "The Undocumented Z80 Documented"
//! (v0.91, sections 5.x on interrupts, HALT, R and the LD A,I/LD A,R bug).
//!
//! Acceptance cycles (UM0080):
//!
//! | response | machine cycles                                    | T-states |
//! |----------|---------------------------------------------------|----------|
//! | IM 0 RST | acknowledge M1 of 6 (4 + 2 wait), MW 3 + 1, MW 3  | 13       |
//! | IM 0 other | each opcode byte an acknowledge of 6, operands device reads of 3 | n + 2 per opcode byte |
//! | IM 1     | acknowledge M1 of 7 (4 + 2 wait + 1), MW 3, MW 3  | 13       |
//! | IM 2     | acknowledge M1 of 7, MW 3, MW 3, MR 3, MR 3       | 19       |
//! | NMI      | M1 of 5 (byte ignored), MW 3, MW 3                | 11       |
//!
//! so the pushes land at `s + 8` (PC high byte, to SP-1) and `s + 11` (low byte, to SP-2) for
//! IM 0/1/2 and at `s + 6`, `s + 9` for NMI, where `s` is the T-state the response starts and a
//! memory cycle is reported one T-state after it starts (emu/src/bus.rs). The acknowledge is
//! reported at `s + 2`.
//!
//! The interrupt lines change in the middle of machine cycles here, never on an instruction
//! boundary, so whether the core samples at the last T-state of an instruction or at the
//! first of the next makes no difference to the expected answers.

mod kat_support;
use kat_support::{acc, cpu_at, Kind, RecBus};
use robo80_z80::Z80;

const P_V: u8 = 0x04;

fn enable(cpu: &mut Z80, im: u8) {
    cpu.regs.iff1 = true;
    cpu.regs.iff2 = true;
    cpu.regs.im = im;
}

fn steps(cpu: &mut Z80, bus: &mut RecBus, n: usize) -> Vec<u32> {
    (0..n).map(|_| cpu.step_out_of_line(bus)).collect()
}

/// EI; NOP with /INT asserted all along: EI enables, but no maskable interrupt is accepted
/// until the instruction after EI has run (UM0080, EI: "interrupts are not sampled until
/// after the instruction following EI").
#[test]
fn ei_delays_acceptance_until_after_the_next_instruction() {
    let mut bus = RecBus::with(0x0100, &[0xFB, 0x00, 0x00]); // EI; NOP; NOP
    bus.int_from(0);
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.im = 1;

    // EI (4), NOP (4), then IM 1 acceptance (13).
    assert_eq!(steps(&mut cpu, &mut bus, 3), [4, 4, 13]);
    assert_eq!(cpu.t.0, 21);
    assert_eq!(cpu.regs.pc, 0x0038);
    assert_eq!(cpu.regs.sp, 0x7FFE);
    assert_eq!(bus.word(0x7FFE), 0x0102, "pushed the address after the NOP");
    assert!(!cpu.regs.iff1 && !cpu.regs.iff2, "acceptance resets both flip-flops");
    // M1 of EI, M1 of NOP, the acknowledge (an M1 too): R + 3.
    assert_eq!(cpu.regs.r, 3);
    // Bus timing of the response that started at T = 8.
    let tail: Vec<_> = bus.log.iter().copied().filter(|a| a.t >= 8).collect();
    assert_eq!(
        tail,
        [
            acc(Kind::Ack, 0, 0xFF, 10),
            acc(Kind::Write, 0x7FFF, 0x01, 16),
            acc(Kind::Write, 0x7FFE, 0x02, 19)
        ]
    );
}

/// EI; EI; EI; NOP: each EI renews the delay, so the interrupt comes after the NOP.
#[test]
fn a_chain_of_ei_keeps_delaying_acceptance() {
    let mut bus = RecBus::with(0x0100, &[0xFB, 0xFB, 0xFB, 0x00, 0x00]);
    bus.int_from(0);
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.im = 1;

    assert_eq!(steps(&mut cpu, &mut bus, 5), [4, 4, 4, 4, 13]);
    assert_eq!(bus.word(0x7FFE), 0x0104);
    assert_eq!(bus.of(Kind::Ack).len(), 1);
    assert_eq!(bus.of(Kind::Ack)[0].t, 16 + 2);
}

/// EI; DI; NOP; NOP with /INT asserted: DI runs inside EI's delay and wins; nothing is taken.
#[test]
fn di_inside_the_ei_delay_blocks_the_interrupt() {
    let mut bus = RecBus::with(0x0100, &[0xFB, 0xF3, 0x00, 0x00]);
    bus.int_from(0);
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.im = 1;

    assert_eq!(steps(&mut cpu, &mut bus, 4), [4, 4, 4, 4]);
    assert_eq!(cpu.regs.pc, 0x0104);
    assert!(!cpu.regs.iff1 && !cpu.regs.iff2);
    assert!(bus.of(Kind::Ack).is_empty());
    assert!(bus.of(Kind::Write).is_empty());
}

/// With IFF1 = 0 an asserted /INT is ignored for good.
#[test]
fn a_disabled_cpu_ignores_int() {
    let mut bus = RecBus::with(0x0100, &[0x00; 8]);
    bus.int_from(0);
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.im = 1;
    assert_eq!(steps(&mut cpu, &mut bus, 8), [4; 8]);
    assert_eq!(cpu.regs.pc, 0x0108);
    assert!(bus.of(Kind::Ack).is_empty());
}

/// HALT, then /INT asserted at T = 18: HALT takes 4 T, then NOP M1 cycles of 4 T each with PC
/// held at HALT + 1 and R counting (Young, 5.4); the cycle 16..20 is the last one, the
/// response starts at 20 and pushes HALT + 1.
#[test]
fn halt_runs_nop_cycles_until_an_interrupt_and_pushes_the_address_after_halt() {
    let mut bus = RecBus::with(0x0100, &[0x76]); // HALT
    bus.int_from(18);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);

    assert_eq!(cpu.step_out_of_line(&mut bus), 4);
    assert!(cpu.regs.halted);
    assert_eq!(cpu.regs.pc, 0x0101);
    for k in 1..=4u8 {
        assert_eq!(cpu.step_out_of_line(&mut bus), 4, "HALT NOP cycle {k}");
        assert!(cpu.regs.halted);
        assert_eq!(cpu.regs.pc, 0x0101, "PC stays at HALT + 1");
        assert_eq!(cpu.regs.r, 1 + k, "R counts every HALT M1 cycle");
    }
    assert_eq!(cpu.t.0, 20);
    assert_eq!(cpu.step_out_of_line(&mut bus), 13);
    assert!(!cpu.regs.halted);
    assert_eq!(cpu.t.0, 33);
    assert_eq!(cpu.regs.pc, 0x0038);
    assert_eq!(bus.word(0x7FFE), 0x0101);
    assert_eq!(cpu.regs.r, 6);
    assert_eq!(
        bus.of(Kind::Write),
        [acc(Kind::Write, 0x7FFF, 0x01, 28), acc(Kind::Write, 0x7FFE, 0x01, 31)]
    );
    assert_eq!(bus.of(Kind::Ack), [acc(Kind::Ack, 0, 0xFF, 22)]);
}

/// IM 1: RST 38h, 13 T; WZ = 0038h like RST (Fuse z80 core: MEMPTR set on every jump).
#[test]
fn im1_acceptance_takes_13_t_and_jumps_to_0038h() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.int_from(0);
    bus.ack_byte = 0x12; // ignored in IM 1
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);

    assert_eq!(cpu.step_out_of_line(&mut bus), 13);
    assert_eq!((cpu.regs.pc, cpu.regs.sp, cpu.regs.wz), (0x0038, 0x7FFE, 0x0038));
    assert_eq!(bus.word(0x7FFE), 0x0100);
    assert_eq!(cpu.regs.r, 1);
    assert_eq!(cpu.regs.im, 1);
}

/// IM 2: the vector is read from I << 8 | (bus byte), 19 T, PC pushed first.
/// I = 80h, bus byte 20h: the table entry at 8020h holds 9000h.
#[test]
fn im2_reads_the_vector_from_i_and_the_bus_byte() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.load(0x8020, &[0x00, 0x90]);
    bus.int_from(0);
    bus.ack_byte = 0x20;
    let mut cpu = cpu_at(0x0100, 0x7000);
    enable(&mut cpu, 2);
    cpu.regs.i = 0x80;

    assert_eq!(cpu.step_out_of_line(&mut bus), 19);
    assert_eq!(cpu.regs.pc, 0x9000);
    // WZ holds the address jumped to (it was loaded through WZ, as for JP nn).
    assert_eq!(cpu.regs.wz, 0x9000);
    assert_eq!(cpu.regs.sp, 0x6FFE);
    assert_eq!(bus.word(0x6FFE), 0x0100);
    assert!(!cpu.regs.iff1 && !cpu.regs.iff2);
    assert_eq!(cpu.regs.r, 1);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Ack, 0, 0x20, 2),
            acc(Kind::Write, 0x6FFF, 0x01, 8),
            acc(Kind::Write, 0x6FFE, 0x00, 11),
            acc(Kind::Read, 0x8020, 0x00, 14),
            acc(Kind::Read, 0x8021, 0x90, 17),
        ]
    );
}

/// IM 0 with RST 38h (FFh, what an open bus reads) on the data bus: 13 T, like IM 1.
#[test]
fn im0_executes_rst_38h_from_the_bus_in_13_t() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.int_from(0);
    bus.ack_byte = 0xFF;
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 0);

    assert_eq!(cpu.step_out_of_line(&mut bus), 13);
    assert_eq!((cpu.regs.pc, cpu.regs.sp), (0x0038, 0x7FFE));
    assert_eq!(bus.word(0x7FFE), 0x0100);
    assert_eq!(bus.of(Kind::Ack), [acc(Kind::Ack, 0, 0xFF, 2)]);
    assert_eq!(
        bus.of(Kind::Write),
        [acc(Kind::Write, 0x7FFF, 0x01, 8), acc(Kind::Write, 0x7FFE, 0x00, 11)]
    );
    assert!(bus.of(Kind::Fetch).is_empty(), "the instruction comes from the acknowledge");
}

/// IM 0 with RST 10h (D7h) on the bus: the byte decides the target.
#[test]
fn im0_executes_the_rst_the_device_supplies() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.int_from(0);
    bus.ack_byte = 0xD7;
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 0);
    assert_eq!(cpu.step_out_of_line(&mut bus), 13);
    assert_eq!(cpu.regs.pc, 0x0010);
    assert_eq!(bus.word(0x7FFE), 0x0100);
}

/// NMI edge at T = 6 (inside the second NOP): taken after it, 11 T to 0066h; IFF1 reset, IFF2
/// keeps the old IFF1 (UM0080, "Non-maskable interrupt"); RETN copies IFF2 back into IFF1.
#[test]
fn nmi_takes_11_t_and_retn_restores_iff1_from_iff2() {
    let mut bus = RecBus::with(0x0100, &[0x00, 0x00, 0x00]);
    bus.load(0x0066, &[0xED, 0x45]); // RETN
    bus.nmi_at = Some(6);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);

    assert_eq!(steps(&mut cpu, &mut bus, 3), [4, 4, 11]);
    assert_eq!((cpu.regs.pc, cpu.regs.sp), (0x0066, 0x7FFE));
    assert_eq!(bus.word(0x7FFE), 0x0102);
    assert!(!cpu.regs.iff1, "NMI resets IFF1");
    assert!(cpu.regs.iff2, "NMI keeps IFF2");
    assert_eq!(cpu.regs.r, 3);
    assert_eq!(
        bus.of(Kind::Write),
        [acc(Kind::Write, 0x7FFF, 0x01, 14), acc(Kind::Write, 0x7FFE, 0x02, 17)]
    );
    assert!(bus.of(Kind::Ack).is_empty(), "an NMI has no acknowledge cycle");

    // RETN: M1 4 + M1 4 + MR 3 + MR 3 = 14.
    assert_eq!(cpu.step_out_of_line(&mut bus), 14);
    assert_eq!((cpu.regs.pc, cpu.regs.sp), (0x0102, 0x8000));
    assert!(cpu.regs.iff1 && cpu.regs.iff2);
    assert_eq!(cpu.t.0, 8 + 11 + 14);
}

/// NMI during HALT: edge at T = 10 (in the HALT cycle 8..12), response at 12, pushes HALT + 1.
#[test]
fn nmi_wakes_a_halted_cpu() {
    let mut bus = RecBus::with(0x0100, &[0x76, 0x00]); // HALT; NOP
    bus.load(0x0066, &[0xED, 0x45]); // RETN
    bus.nmi_at = Some(10);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);

    assert_eq!(steps(&mut cpu, &mut bus, 4), [4, 4, 4, 11]);
    assert!(!cpu.regs.halted);
    assert_eq!(cpu.regs.pc, 0x0066);
    assert_eq!(bus.word(0x7FFE), 0x0101);
    assert!(!cpu.regs.iff1 && cpu.regs.iff2);
    assert_eq!(
        bus.of(Kind::Write),
        [acc(Kind::Write, 0x7FFF, 0x01, 18), acc(Kind::Write, 0x7FFE, 0x01, 21)]
    );
    // RETN back to the NOP after the HALT, which then runs.
    assert_eq!(steps(&mut cpu, &mut bus, 2), [14, 4]);
    assert_eq!(cpu.regs.pc, 0x0102);
    assert!(cpu.regs.iff1);
    assert!(!cpu.regs.halted);
}

/// NMI wins over an asserted /INT, even with interrupts enabled.
#[test]
fn nmi_has_priority_over_int() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.int_from(0);
    bus.nmi_at = Some(0);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    assert_eq!(cpu.step_out_of_line(&mut bus), 11);
    assert_eq!(cpu.regs.pc, 0x0066);
    // IFF1 is now 0, so the still-asserted /INT must wait: the next step is the RETN-less NOP
    // at 0066h (memory is 0 there).
    assert_eq!(cpu.step_out_of_line(&mut bus), 4);
    assert_eq!(cpu.regs.pc, 0x0067);
}

/// LD A,I copies IFF2 into P/V; on an NMOS Z80, if an interrupt is accepted right after it,
/// P/V reads 0 instead (Young, 5.x: "interrupt during LD A,I / LD A,R").
/// I = 55h: S 0, Z 0, bits 5 and 3 of 55h are 0, H 0, N 0, C 0 (F was 0): F = P/V only.
#[test]
fn an_interrupt_right_after_ld_a_i_clears_p_v() {
    // Control: no interrupt, P/V = IFF2 = 1.
    let mut bus = RecBus::with(0x0100, &[0xED, 0x57, 0x00]); // LD A,I; NOP
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    cpu.regs.i = 0x55;
    assert_eq!(cpu.step_out_of_line(&mut bus), 9);
    assert_eq!((cpu.regs.a, cpu.regs.f), (0x55, P_V));

    // /INT asserted at T = 4, inside LD A,I (0..9): accepted right after it.
    let mut bus = RecBus::with(0x0100, &[0xED, 0x57, 0x00]);
    bus.int_from(4);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    cpu.regs.i = 0x55;
    assert_eq!(steps(&mut cpu, &mut bus, 2), [9, 13]);
    assert_eq!(cpu.regs.pc, 0x0038);
    assert_eq!(bus.word(0x7FFE), 0x0102);
    assert_eq!((cpu.regs.a, cpu.regs.f), (0x55, 0x00), "P/V cleared by the acceptance");
}

/// The same for LD A,R (ED 5F, 9 T).
#[test]
fn an_interrupt_right_after_ld_a_r_clears_p_v() {
    let mut bus = RecBus::with(0x0100, &[0xED, 0x5F, 0x00]);
    bus.int_from(4);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    assert_eq!(steps(&mut cpu, &mut bus, 2), [9, 13]);
    assert_eq!(cpu.regs.f & P_V, 0);
    // R was 0; LD A,R reads it after its two M1 cycles: A = 2.
    assert_eq!(cpu.regs.a, 2);
}

/// An interrupt after any other instruction leaves F alone: P/V set by SCF-free code stays.
#[test]
fn an_interrupt_after_an_ordinary_instruction_keeps_p_v() {
    // XOR A: A = 0, F = Z | P/V (even parity) = 44h.
    let mut bus = RecBus::with(0x0100, &[0xAF, 0x00]);
    bus.int_from(2);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    assert_eq!(steps(&mut cpu, &mut bus, 2), [4, 13]);
    assert_eq!(cpu.regs.f, 0x44);
}

/// A whole interrupt round trip: HALT, IM 1 response, ISR EI; RETI, back after the HALT.
///
/// ```text
/// 0100 76     HALT          4
///             (HALT M1)     4     /INT asserted at T = 6, released by the acknowledge
///             (IM 1)       13
/// 0038 FB     EI            4
/// 0039 ED 4D  RETI         14     (M1 4, M1 4, MR 3, MR 3)
/// 0101 00     NOP           4
///                         ---
///                          43
/// ```
#[test]
fn reti_returns_to_the_instruction_after_halt() {
    let mut bus = RecBus::with(0x0100, &[0x76, 0x00]);
    bus.load(0x0038, &[0xFB, 0xED, 0x4D]);
    bus.int_from(6);
    bus.ack_releases_int = true;
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);

    assert_eq!(steps(&mut cpu, &mut bus, 5), [4, 4, 13, 4, 14]);
    assert_eq!(cpu.regs.pc, 0x0101);
    assert!(!cpu.regs.halted);
    assert_eq!(cpu.step_out_of_line(&mut bus), 4);
    assert_eq!((cpu.regs.pc, cpu.regs.sp), (0x0102, 0x8000));
    assert!(cpu.regs.iff1 && cpu.regs.iff2);
    assert_eq!(cpu.t.0, 43);
    // M1 cycles: HALT, HALT NOP, acknowledge, EI, ED, 4D, NOP.
    assert_eq!(cpu.regs.r, 7);
    assert_eq!(bus.of(Kind::Ack).len(), 1);
}

/// EI; HALT with /INT asserted: EI's delay covers the HALT instruction itself, so HALT is
/// entered and the interrupt comes at the end of the HALT instruction, pushing HALT + 1.
#[test]
fn ei_halt_takes_the_interrupt_right_after_the_halt() {
    let mut bus = RecBus::with(0x0100, &[0xFB, 0x76]); // EI; HALT
    bus.int_from(0);
    let mut cpu = cpu_at(0x0100, 0x8000);
    cpu.regs.im = 1;
    assert_eq!(steps(&mut cpu, &mut bus, 3), [4, 4, 13]);
    assert!(!cpu.regs.halted);
    assert_eq!(cpu.regs.pc, 0x0038);
    assert_eq!(bus.word(0x7FFE), 0x0102);
}

/// An interrupt between two passes of LDIR: the pass ends with PC back on the LDIR, so the
/// response pushes the LDIR's own address and, after RETI, the copy carries on.
///
/// ```text
/// 0100 21 00 20  LD HL,2000h  10
/// 0103 11 00 30  LD DE,3000h  10
/// 0106 01 03 00  LD BC,3      10
/// 0109 ED B0     LDIR         21    first pass, /INT asserted at T = 35 (inside it)
///                (IM 1)       13    pushes 0109h
/// 0038 FB        EI            4
/// 0039 ED 4D     RETI         14
/// 0109 ED B0     LDIR         21 + 16   second and last pass
/// 010B 76        HALT          4
///                            ---
///                            123
/// ```
#[test]
fn an_interrupt_between_ldir_passes_resumes_the_copy() {
    let mut bus = RecBus::with(
        0x0100,
        &[0x21, 0x00, 0x20, 0x11, 0x00, 0x30, 0x01, 0x03, 0x00, 0xED, 0xB0, 0x76],
    );
    bus.load(0x2000, &[0xA1, 0xA2, 0xA3]);
    bus.load(0x0038, &[0xFB, 0xED, 0x4D]);
    bus.int_from(35);
    bus.ack_releases_int = true;
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);

    assert_eq!(steps(&mut cpu, &mut bus, 5), [10, 10, 10, 21, 13]);
    assert_eq!(bus.word(0x7FFE), 0x0109, "the interrupted LDIR's address");
    assert_eq!((cpu.regs.b, cpu.regs.c), (0, 2));
    assert_eq!(steps(&mut cpu, &mut bus, 5), [4, 14, 21, 16, 4]);
    assert!(cpu.regs.halted);
    assert_eq!(cpu.t.0, 123);
    assert_eq!(&bus.mem[0x3000..0x3003], &[0xA1, 0xA2, 0xA3]);
    assert_eq!(cpu.regs.sp, 0x8000);
}

// ---- issue 15: NMI after LD A,I, IM 0 multi-byte responses, the transistor-level findings ----

/// LD A,I (I = 55h, IFF2 = 1) then an NMI edge at T = 8, inside LD A,I (0..9): the NMI is
/// taken right after it and P/V keeps IFF2 = 1. The NMOS P/V bug comes from the maskable
/// acknowledge resetting IFF2 before P/V is latched; an NMI leaves IFF2 alone (Zilog Z80 Family
/// Data Book, 1989, pp. 412-413; Young, "The Undocumented Z80 Documented", 5.x, which advises
/// LD A,I in an NMI handler to read IFF2). F: S 0, Z 0, Y X of 55h 0, H N C 0, P/V 1 = 04h.
#[test]
fn an_nmi_right_after_ld_a_i_keeps_p_v() {
    let mut bus = RecBus::with(0x0100, &[0xED, 0x57, 0x00]); // LD A,I; NOP
    bus.nmi_at = Some(8);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    cpu.regs.i = 0x55;
    // LD A,I 4 + 5 = 9; NMI 5 + 3 + 3 = 11.
    assert_eq!(steps(&mut cpu, &mut bus, 2), [9, 11]);
    assert_eq!(cpu.regs.pc, 0x0066);
    assert_eq!(bus.word(0x7FFE), 0x0102);
    assert_eq!((cpu.regs.a, cpu.regs.f), (0x55, P_V), "P/V stays as LD A,I wrote it");
    assert!(!cpu.regs.iff1 && cpu.regs.iff2);
}

/// The same with /INT asserted too (from T = 4): the NMI wins, and P/V still stays set.
#[test]
fn an_nmi_that_wins_over_int_after_ld_a_r_keeps_p_v() {
    let mut bus = RecBus::with(0x0100, &[0xED, 0x5F, 0x00]); // LD A,R; NOP
    bus.nmi_at = Some(8);
    bus.int_from(4);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    assert_eq!(steps(&mut cpu, &mut bus, 2), [9, 11]);
    assert_eq!(cpu.regs.pc, 0x0066);
    // R was 0; LD A,R reads it after its two M1 cycles: A = 2, S Z Y X H N C 0, P/V = 1.
    assert_eq!((cpu.regs.a, cpu.regs.f), (0x02, P_V));
    assert!(bus.of(Kind::Ack).is_empty(), "the NMI was taken, not the INT");
}

/// IM 0 with `CALL 1234h` supplied by the device: CD in the acknowledge (6 T), 34h and 12h
/// in two memory-read cycles the device answers at the unchanged PC (3 T each; plus the CALL's
/// internal T-state after the high byte), PC not advanced, so the push is the interrupted
/// instruction's own address 0100h (Zilog, "Z80 Family Program Interrupt Structure", 1978,
/// pp. 6, 8). 6 + 3 + 4 + 3 + 3 = 19 T, the 17 of CALL nn plus the 2 acknowledge wait states.
///
/// ```text
/// T 0..6   acknowledge, strobe at 2       CD
/// T 6..9   device read at 0100h, at 7     34
/// T 9..13  device read at 0100h, at 10    12  (+1 internal)
/// T 13..16 write 7FFFh, at 14             01
/// T 16..19 write 7FFEh, at 17             00
/// ```
#[test]
fn im0_call_nn_takes_its_operands_from_the_device_and_pushes_the_interrupted_pc() {
    let mut bus = RecBus::with(0x0100, &[0x00, 0x99, 0x99]); // NOP, then bytes never read
    bus.device_bytes = vec![0xCD, 0x34, 0x12];
    bus.int_from(0);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 0);

    assert_eq!(cpu.step_out_of_line(&mut bus), 19);
    assert_eq!((cpu.regs.pc, cpu.regs.wz, cpu.regs.sp), (0x1234, 0x1234, 0x7FFE));
    assert_eq!(bus.word(0x7FFE), 0x0100, "returns to the interrupted instruction");
    assert_eq!(cpu.regs.r, 1, "one M1 (the acknowledge); the operand reads are not M1");
    assert_eq!(
        bus.log,
        [
            acc(Kind::Ack, 0, 0xCD, 2),
            acc(Kind::IntRead, 0x0100, 0x34, 7),
            acc(Kind::IntRead, 0x0100, 0x12, 10),
            acc(Kind::Write, 0x7FFF, 0x01, 14),
            acc(Kind::Write, 0x7FFE, 0x00, 17),
        ]
    );
}

/// IM 0 with `CB 00` (RLC B): the second opcode byte comes in a second acknowledge cycle of
/// 6 T (an M1 plus the two automatic wait states), as every opcode byte of the response does
/// (Visual Z80 Remix, as documented in redcode/Z80 `sources/Z80.c`, "Interrupt Mode 0"): 12 T,
/// R + 2, PC stays, and the interrupted NOP runs next. B = 80h: RLC gives 01h, C = 1, S Z H N
/// 0, parity of 01h odd so P/V 0, Y X 0: F = 01h.
#[test]
fn im0_cb_prefix_fetches_its_opcode_in_a_second_acknowledge() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.device_bytes = vec![0xCB, 0x00];
    bus.int_from(0);
    bus.ack_releases_int = true;
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 0);
    cpu.regs.b = 0x80;

    assert_eq!(cpu.step_out_of_line(&mut bus), 12);
    assert_eq!((cpu.regs.b, cpu.regs.f), (0x01, 0x01));
    assert_eq!(cpu.regs.pc, 0x0100);
    assert_eq!(cpu.regs.r, 2);
    assert_eq!(bus.of(Kind::Ack), [acc(Kind::Ack, 0, 0xCB, 2), acc(Kind::Ack, 0, 0x00, 8)]);
    assert_eq!(cpu.step_out_of_line(&mut bus), 4, "then the interrupted NOP");
    assert_eq!(cpu.regs.pc, 0x0101);
}

/// IM 0 with `ED 43 00 90` (LD (9000h),BC): ED and 43h in acknowledges (6 + 6), the address
/// in two device reads (3 + 3), then the two writes (3 + 3): 24 T (the 20 of the instruction
/// plus 2 per opcode byte). PC stays at 0100h.
#[test]
fn im0_ed_instruction_with_operands() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.device_bytes = vec![0xED, 0x43, 0x00, 0x90];
    bus.int_from(0);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 0);
    cpu.regs.set_bc(0xBEEF);

    assert_eq!(cpu.step_out_of_line(&mut bus), 24);
    assert_eq!(cpu.regs.pc, 0x0100);
    assert_eq!(cpu.regs.wz, 0x9001);
    assert_eq!(cpu.regs.r, 2);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Ack, 0, 0xED, 2),
            acc(Kind::Ack, 0, 0x43, 8),
            acc(Kind::IntRead, 0x0100, 0x00, 13),
            acc(Kind::IntRead, 0x0100, 0x90, 16),
            acc(Kind::Write, 0x9000, 0xEF, 19),
            acc(Kind::Write, 0x9001, 0xBE, 22),
        ]
    );
}

/// IM 0 with `DD CB 05 06` (RLC (IX+5)): DD and CB in acknowledges (6 + 6), the displacement
/// and the final opcode in device reads (3 at 12..15, then 3 + 2 internal at 15..20), the
/// read of (IX+5) (3 + 1 at 20..24) and the write (24..27): 6 + 6 + 3 + 5 + 4 + 3 = 27 T
/// (23 + 2 + 2); reads and writes are strobed one T-state after their cycle starts. IX = 9000h, (9005h) = 80h:
/// RLC gives 01h.
#[test]
fn im0_ddcb_instruction_takes_displacement_and_opcode_from_the_device() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.load(0x9005, &[0x80]);
    bus.device_bytes = vec![0xDD, 0xCB, 0x05, 0x06];
    bus.int_from(0);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 0);
    cpu.regs.ix = 0x9000;

    assert_eq!(cpu.step_out_of_line(&mut bus), 27);
    assert_eq!(bus.mem[0x9005], 0x01);
    assert_eq!((cpu.regs.pc, cpu.regs.wz), (0x0100, 0x9005));
    assert_eq!(cpu.regs.r, 2, "two M1 cycles: DD and CB");
    assert_eq!(
        bus.log,
        [
            acc(Kind::Ack, 0, 0xDD, 2),
            acc(Kind::Ack, 0, 0xCB, 8),
            acc(Kind::IntRead, 0x0100, 0x05, 13),
            acc(Kind::IntRead, 0x0100, 0x06, 16),
            acc(Kind::Read, 0x9005, 0x80, 21),
            acc(Kind::Write, 0x9005, 0x01, 25),
        ]
    );
}

/// IM 0 with `DD FD 21 34 12`: a DD followed by FD is dropped, and LD IY,1234h runs. Each
/// opcode byte comes in an acknowledge of 6 T (DD at 0..6, FD at 6..12, 21h at 12..18) and
/// the operands in two device reads (18..21, 21..24), each strobed one T-state after its
/// cycle starts: 24 T in all (LD IY,nn's 14, an extra prefix's 4, plus 2 per opcode byte),
/// R + 3, PC stays at 0100h. The core stops between the two prefixes (a DD DD chain is a
/// step of its own, as in SingleStepTests), and the next step must still be the response:
/// its opcode from the device, not from memory at PC.
#[test]
fn im0_prefix_chain_keeps_the_response_going_across_steps() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.device_bytes = vec![0xDD, 0xFD, 0x21, 0x34, 0x12];
    bus.int_from(0);
    bus.ack_releases_int = true;
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 0);

    let first = cpu.step_out_of_line(&mut bus);
    let second = cpu.step_out_of_line(&mut bus);
    assert_eq!(first + second, 24);
    assert_eq!(cpu.regs.iy, 0x1234);
    assert_eq!(cpu.regs.pc, 0x0100);
    assert_eq!(cpu.regs.r, 3);
    assert_eq!(
        bus.log,
        [
            acc(Kind::Ack, 0, 0xDD, 2),
            acc(Kind::Ack, 0, 0xFD, 8),
            acc(Kind::Ack, 0, 0x21, 14),
            acc(Kind::IntRead, 0x0100, 0x34, 19),
            acc(Kind::IntRead, 0x0100, 0x12, 22),
        ]
    );
    assert_eq!(cpu.step_out_of_line(&mut bus), 4, "then the interrupted NOP");
    assert_eq!(cpu.regs.pc, 0x0101);
}

/// IM 0 with `JR -2` (18h FEh): PC does not advance in the response, so the jump is relative
/// to the interrupted PC: 0100h - 2 = 00FEh. 6 + 3 + 5 = 14 T (JR's 12 plus 2).
#[test]
fn im0_jr_is_relative_to_the_interrupted_pc() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.device_bytes = vec![0x18, 0xFE];
    bus.int_from(0);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 0);
    assert_eq!(cpu.step_out_of_line(&mut bus), 14);
    assert_eq!(cpu.regs.pc, 0x00FE);
}

/// NMI edges at T = 0 and T = 5: the first is taken (0..11); the second came during that
/// response and is lost, so the handler's NOPs at 0066h and 0067h run and nothing more is
/// pushed (Sainz de Baranda 2022, on Visual Z80 Remix, as cited in redcode/Z80 `sources/Z80.c`,
/// "NMI Response": a second NMI is not accepted during the NMI response).
#[test]
fn an_nmi_edge_during_an_nmi_response_is_lost() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.nmi_edges = vec![0, 5];
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    assert_eq!(steps(&mut cpu, &mut bus, 3), [11, 4, 4]);
    assert_eq!((cpu.regs.pc, cpu.regs.sp), (0x0068, 0x7FFE));
    assert_eq!(bus.of(Kind::Write).len(), 2, "one push only");
    assert!(bus.nmi_edges.is_empty(), "the edge was latched and dropped");
}

/// Control: an edge at T = 12, during the handler's first instruction (11..15), is taken
/// after it, pushing 0067h.
#[test]
fn an_nmi_edge_after_the_response_is_taken_after_one_instruction() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.nmi_edges = vec![0, 12];
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    assert_eq!(steps(&mut cpu, &mut bus, 3), [11, 4, 11]);
    assert_eq!((cpu.regs.pc, cpu.regs.sp), (0x0066, 0x7FFC));
    assert_eq!(bus.word(0x7FFC), 0x0067);
}

/// NMI at T = 0 (IFF1 = 1 -> 0, IFF2 = 1), handler RETN with /INT asserted from T = 2: RETN
/// sets IFF1 from 0 to 1 and, like EI, lets no maskable interrupt in right after it, so the
/// NOP at 0100h runs and the IM 1 response pushes 0101h (Sainz de Baranda, "New discovery on
/// Z80 interrupts", World of Spectrum, 2022, on Visual Z80 Remix; Weissflog 2021, floooh/chips
/// z80.h: RETN/RETI sample the interrupt before IFF1 = IFF2).
///
/// ```text
/// T 0..11   NMI response, pushes 0100h
/// T 11..25  RETN (4, 4, 3, 3)      IFF1 0 -> 1: no INT after it
/// T 25..29  NOP at 0100h
/// T 29..42  IM 1 response, pushes 0101h
/// ```
#[test]
fn retn_that_sets_iff1_delays_a_pending_int_by_one_instruction() {
    let mut bus = RecBus::with(0x0100, &[0x00, 0x00]);
    bus.load(0x0066, &[0xED, 0x45]);
    bus.nmi_at = Some(0);
    bus.int_from(2);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    assert_eq!(steps(&mut cpu, &mut bus, 4), [11, 14, 4, 13]);
    assert_eq!(cpu.t.0, 42);
    assert_eq!((cpu.regs.pc, cpu.regs.sp), (0x0038, 0x7FFE));
    assert_eq!(bus.word(0x7FFE), 0x0101);
}

/// Control: RETI with IFF1 = IFF2 = 1 already (no NMI before it), /INT asserted from T = 3:
/// the interrupt is taken right after the RETI and pushes its return address 0100h.
#[test]
fn reti_that_leaves_iff1_set_takes_a_pending_int_at_once() {
    let mut bus = RecBus::with(0x0200, &[0xED, 0x4D]);
    bus.load(0x7FFE, &[0x00, 0x01]);
    bus.int_from(3);
    let mut cpu = cpu_at(0x0200, 0x7FFE);
    enable(&mut cpu, 1);
    assert_eq!(steps(&mut cpu, &mut bus, 2), [14, 13]);
    assert_eq!(cpu.regs.pc, 0x0038);
    assert_eq!(bus.word(0x7FFE), 0x0100);
}

/// A chain RETN; RETN after an NMI: only the first sees IFF1 != IFF2, so the INT comes right
/// after the second (Sainz de Baranda 2022: "a sequence of RETI/RETN instructions will not
/// prevent an INT request from being accepted").
#[test]
fn a_chain_of_retn_delays_the_int_only_once() {
    let mut bus = RecBus::with(0x0100, &[0x00]);
    bus.load(0x0066, &[0xED, 0x45]); // RETN back to 0100h...
    bus.load(0x0100, &[0xED, 0x45]); // ...where a second RETN pops 3000h
    bus.load(0x8000, &[0x00, 0x30]);
    bus.nmi_at = Some(0);
    bus.int_from(2);
    let mut cpu = cpu_at(0x0100, 0x8000);
    enable(&mut cpu, 1);
    assert_eq!(steps(&mut cpu, &mut bus, 4), [11, 14, 14, 13]);
    assert_eq!((cpu.regs.pc, cpu.regs.sp), (0x0038, 0x8000));
    // The INT response (from T = 39) pushed the second RETN's target 3000h.
    let writes = bus.of(Kind::Write);
    assert_eq!(
        writes[2..],
        [acc(Kind::Write, 0x8001, 0x30, 47), acc(Kind::Write, 0x8000, 0x00, 50)]
    );
}
