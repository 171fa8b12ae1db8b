//! `robo80 debug --script`: a script's output, checked line by line against what the ROM and
//! the Z80's reset state say.

use std::process::Command;

#[test]
fn the_boot_script_prints_the_hand_checked_stops() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/debug/boot.dbg");
    let out = Command::new(env!("CARGO_BIN_EXE_robo80"))
        .args(["debug", "--script", script])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // Each command is echoed after the prompt.
    assert_eq!(lines[0], "(robo80) regs");
    // Reset (Zilog UM0080; Young): PC 0, SP and AF FFFFh, interrupts off, IM 0.
    assert_eq!(lines[1], "T=0  PC=0000 reset");
    assert!(lines[2].starts_with("AF=FFFF "), "{}", lines[2]);
    assert!(lines[4].contains("SP=FFFF WZ=0000"), "{}", lines[4]);
    assert_eq!(lines[5], "I=00 R=00 IFF1=0 IFF2=0 IM=0 halted=false");
    // DI 4 + LD SP,nn 10 + LD HL,nn 10 = 24 T; R counts three M1 cycles.
    assert_eq!(lines[6], "(robo80) step 3");
    assert_eq!(lines[7], "stopped (step) at T=24");
    assert!(text.contains("(robo80) break main\n1: pc "), "{text}");
    assert!(text.contains("stopped (breakpoint 1) at T="), "{text}");
    assert!(text.contains("interrupt break 2: ") && text.contains("INTA vector 06h"), "{text}");
    // The timer's registers by name, with their fields.
    assert!(text.contains("10h timer.CTRL0"), "{text}");
    assert!(!text.contains("not run"));
    assert_eq!(text.matches("(robo80) regs").count(), 1);
}

#[test]
fn a_failing_command_fails_the_script_with_its_line() {
    let dir = std::env::temp_dir().join(format!("robo80-dbg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let script = dir.join("bad.dbg");
    std::fs::write(&script, "regs\nbreak nonesuch\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_robo80"))
        .args(["debug", "--script"])
        .arg(&script)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("bad.dbg:2: no symbol `nonesuch`"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_source_roms_code_is_named_by_its_labels_not_by_an_equ_of_the_same_value() {
    // Lab 2's starter waits in `halt` at `main`; after the timer's interrupt the CPU stands at
    // main + 1, which is also the value of the port constant MOTOR_RIGHT (31h) from hw.inc. A
    // student saw `0031 MOTOR_RIGHT` there: the scenario's `.asm` ROM was named from a bare
    // symbol list, kinds unknown. The assembler says which names are labels.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/labs");
    let asm =
        robo80_rom::assemble_file(std::path::Path::new(&format!("{dir}/lab2-sonar.asm"))).unwrap();
    let value = |name: &str| asm.rom.symbols.iter().find(|s| s.name == name).unwrap().value;
    assert_eq!(value("main") + 1, value("MOTOR_RIGHT"), "the clash this test is about");
    let out = Command::new(env!("CARGO_BIN_EXE_robo80"))
        .args(["debug", &format!("{dir}/lab2.toml"), "--script", &format!("{dir}/lab2.dbg")])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let pc = format!("{:04X} ", value("main") + 1);
    let stop = text.lines().find(|l| l.contains(&pc)).unwrap_or_else(|| panic!("{text}"));
    assert!(stop.contains(&format!("{pc}main+1h")), "{stop}");
    assert!(!text.contains("MOTOR_RIGHT"), "{text}");
}
