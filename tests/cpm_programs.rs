//! Small hand-assembled CP/M programs run through `robo80_emu::cpm`, with their console output
//! and T-state totals worked out by hand (Zilog UM0080 timings). The BDOS here is the host
//! plus `JP FF00h` at 0005h and `RET` at FF00h, which the CPU executes: 10 + 10 T-states on
//! top of each `CALL 5` (17). See emu/src/cpm.rs for the memory layout.

use std::path::Path;

use robo80_emu::cpm::{CpmError, CpmMachine, ExitReason};

fn run(program: &[u8], max_tstates: Option<u64>) -> (CpmMachine, robo80_emu::cpm::CpmRun, String) {
    let mut machine = CpmMachine::new(program, Path::new("test.com")).expect("loads");
    let mut out = Vec::new();
    let run = machine.run(&mut out, max_tstates).expect("runs");
    (machine, run, String::from_utf8(out).expect("ASCII output"))
}

/// ```text
/// 0100 11 09 01  LD DE,0109h   10
/// 0103 0E 09     LD C,9         7
/// 0105 CD 05 00  CALL 5        17   + JP FF00h 10 + RET 10
/// 0108 C9        RET           10   pops 0000h: warm boot
/// 0109 "Hello, CP/M!" 0D 0A "$"
///                             ---
///                              64
/// ```
#[test]
fn hello_world_through_bdos_function_9() {
    let mut program = vec![0x11, 0x09, 0x01, 0x0E, 0x09, 0xCD, 0x05, 0x00, 0xC9];
    program.extend_from_slice(b"Hello, CP/M!\r\n$");
    let (_, run, out) = run(&program, None);
    assert_eq!(out, "Hello, CP/M!\r\n");
    assert_eq!(run.exit, ExitReason::WarmBoot);
    assert_eq!(run.tstates.0, 64);
    assert_eq!(run.instructions, 6);
    assert_eq!(run.bdos_calls, 1);
}

/// ```text
/// 0100 0E 02     LD C,2         7
/// 0102 1E 48     LD E,'H'       7
/// 0104 CD 05 00  CALL 5        37   (17 + 10 + 10)
/// 0107 1E 69     LD E,'i'       7   (this BDOS keeps C)
/// 0109 CD 05 00  CALL 5        37
/// 010C C3 00 00  JP 0          10
///                             ---
///                             105
/// ```
#[test]
fn hi_through_bdos_function_2() {
    let program =
        [0x0E, 0x02, 0x1E, 0x48, 0xCD, 0x05, 0x00, 0x1E, 0x69, 0xCD, 0x05, 0x00, 0xC3, 0x00, 0x00];
    let (_, run, out) = run(&program, None);
    assert_eq!(out, "Hi");
    assert_eq!(run.exit, ExitReason::WarmBoot);
    assert_eq!(run.tstates.0, 105);
    assert_eq!(run.bdos_calls, 2);
}

/// Five stars in a DJNZ loop, then BDOS function 0 (system reset) ends the run at 0005h,
/// before the JP there executes.
///
/// ```text
/// 0100 06 05     LD B,5          7
/// 0102 C5        PUSH BC        11  \
/// 0103 0E 02     LD C,2          7   |
/// 0105 1E 2A     LD E,'*'        7   | 72 x 5 = 360
/// 0107 CD 05 00  CALL 5         37   |
/// 010A C1        POP BC         10  /
/// 010B 10 F5     DJNZ 0102h     13 x 4 + 8 = 60
/// 010D 0E 00     LD C,0          7
/// 010F CD 05 00  CALL 5         17   (function 0: the run ends at 0005h)
///                              ---
///                              451
/// ```
#[test]
fn a_loop_prints_five_stars_in_451_t() {
    let program = [
        0x06, 0x05, 0xC5, 0x0E, 0x02, 0x1E, 0x2A, 0xCD, 0x05, 0x00, 0xC1, 0x10, 0xF5, 0x0E, 0x00,
        0xCD, 0x05, 0x00,
    ];
    let (_, run, out) = run(&program, None);
    assert_eq!(out, "*****");
    assert_eq!(run.exit, ExitReason::WarmBoot);
    assert_eq!(run.tstates.0, 451);
    assert_eq!(run.bdos_calls, 6);
}

/// An unknown BDOS function is ignored: nothing printed, registers unchanged, the call returns.
#[test]
fn unknown_bdos_functions_are_ignored() {
    // LD C,63h; LD A,5Ah; CALL 5; JP 0
    let program = [0x0E, 0x63, 0x3E, 0x5A, 0xCD, 0x05, 0x00, 0xC3, 0x00, 0x00];
    let (machine, run, out) = run(&program, None);
    assert_eq!(out, "");
    assert_eq!(run.exit, ExitReason::WarmBoot);
    assert_eq!((machine.cpu.regs.a, machine.cpu.regs.c), (0x5A, 0x63));
    // 7 + 7 + 37 + 10
    assert_eq!(run.tstates.0, 61);
}

/// Programs that find the top of memory at (0006h) get FF00h, like ZEXDOC's `LD HL,(6)`.
#[test]
fn the_bdos_address_at_0006h_is_the_top_of_the_tpa() {
    // LD HL,(0006h); LD SP,HL; PUSH HL; JP 0
    let program = [0x2A, 0x06, 0x00, 0xF9, 0xE5, 0xC3, 0x00, 0x00];
    let (machine, run, _) = run(&program, None);
    assert_eq!(run.exit, ExitReason::WarmBoot);
    assert_eq!(machine.cpu.regs.sp, 0xFEFE);
    assert_eq!(&machine.ram.mem[0xFEFE..0xFF00], &[0x00, 0xFF]);
}

#[test]
fn halt_ends_the_run() {
    // NOP; HALT
    let (_, run, _) = run(&[0x00, 0x76], None);
    assert_eq!(run.exit, ExitReason::Halted { pc: 0x0101 });
    assert_eq!(run.tstates.0, 8);
}

/// JR $ forever: 12 T per pass, the limit of 1000 is first reached after pass 84 (1008 T).
#[test]
fn the_tstate_limit_stops_a_runaway_program() {
    let (_, run, _) = run(&[0x18, 0xFE], Some(1000));
    assert_eq!(run.exit, ExitReason::TstateLimit);
    assert_eq!(run.tstates.0, 1008);
    assert_eq!(run.instructions, 84);
}

#[test]
fn a_file_that_does_not_fit_is_refused_with_its_name() {
    let path = std::env::temp_dir().join(format!("robo80-cpm-big-{}.com", std::process::id()));
    std::fs::write(&path, vec![0u8; 0xFE01]).unwrap();
    let err = CpmMachine::from_file(&path).err().expect("too big");
    std::fs::remove_file(&path).unwrap();
    assert!(matches!(err, CpmError::TooBig { len: 0xFE01, .. }));
    assert!(err.to_string().contains(&*path.to_string_lossy()), "{err}");
}
