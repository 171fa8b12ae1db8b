//! `robo80 cpm FILE.COM` end to end: the program's output on stdout, the figures on stderr,
//! the exit status.

use std::path::PathBuf;
use std::process::Command;

fn com_file(name: &str, bytes: &[u8]) -> PathBuf {
    let path = std::env::temp_dir().join(format!("robo80-cli-{}-{name}", std::process::id()));
    std::fs::write(&path, bytes).unwrap();
    path
}

fn robo80(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_robo80")).args(args).output().expect("robo80 runs")
}

/// The hello-world of tests/cpm_programs.rs: 64 T-states by hand.
#[test]
fn cpm_prints_the_program_output_and_the_tstates() {
    let mut program = vec![0x11, 0x09, 0x01, 0x0E, 0x09, 0xCD, 0x05, 0x00, 0xC9];
    program.extend_from_slice(b"Hello, CP/M!\r\n$");
    let path = com_file("hello.com", &program);
    let out = robo80(&["cpm", path.to_str().unwrap()]);
    std::fs::remove_file(&path).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert_eq!(out.stdout, b"Hello, CP/M!\r\n");
    assert!(stderr.contains(" 64 T-states,"), "{stderr}");
    assert!(stderr.contains(" s host time, "), "{stderr}");
    assert!(stderr.contains(" MHz emulated"), "{stderr}");
}

#[test]
fn cpm_exits_2_when_the_tstate_limit_comes_first() {
    let path = com_file("spin.com", &[0x18, 0xFE]); // JR $
    let out = robo80(&["cpm", "--max-tstates", "1000", path.to_str().unwrap()]);
    std::fs::remove_file(&path).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(" 1008 T-states,"), "{stderr}");
    assert!(stderr.contains("--max-tstates"), "{stderr}");
}

#[test]
fn cpm_reports_a_missing_file_by_name_without_panicking() {
    let out = robo80(&["cpm", "/nonexistent/robo80/zexdoc.com"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("/nonexistent/robo80/zexdoc.com: cannot read the program"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
