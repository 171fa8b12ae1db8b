//! `robo80 trace`: the port accesses of a test ROM, each at its hand-computed T-state.

use std::process::Command;

#[test]
fn the_first_ping_lands_at_the_hand_computed_tstate() {
    let rom = concat!(env!("CARGO_MANIFEST_DIR"), "/asm-learner/tests/sonar_report.asm");
    let vcd = std::env::temp_dir().join(format!("robo80-trace-{}.vcd", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_robo80"))
        .args(["trace", rom, "--ms", "30", "--walls", "300,500,150", "--vcd"])
        .arg(&vcd)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    // DI 0-3, LD SP,nn 4-13, LD B,n 14-20, LD A,B 21-24, OR n 25-31, OUT (n),A: M1 32-35,
    // n 36-38, I/O cycle 39-42 with its strobe at 39 + 2 = 41. START | set 0 = 04h to port 20h.
    assert_eq!(text.lines().next(), Some("          41 OUT  port 20h = 04h"));
    // The next access polls the status: IN A,(n) right after: M1 43-46, n 47-49, I/O 50-53.
    assert_eq!(text.lines().nth(1), Some("          52 IN   port 21h = 80h"));
    let vcd_text = std::fs::read_to_string(&vcd).unwrap();
    // 41 T = 5,125 ns: the port bus shows 20h and the write strobe rises.
    assert!(vcd_text.contains("#5125\nb100000 !\nb100 \"\n1$\n"), "{vcd_text:.600}");
    // Refuses to overwrite the waveform without --force.
    let again = Command::new(env!("CARGO_BIN_EXE_robo80"))
        .args(["trace", rom, "--ms", "1", "--vcd"])
        .arg(&vcd)
        .output()
        .unwrap();
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    std::fs::remove_file(&vcd).unwrap();
}

#[test]
fn a_bad_rom_path_is_an_error_not_a_panic() {
    let out = Command::new(env!("CARGO_BIN_EXE_robo80"))
        .args(["trace", "/nonexistent/rom.bin"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/rom.bin"));
}
