//! `robo80 run` and `robo80 dwarfs` end to end: summary, results folder, no overwriting,
//! located scenario errors.

use std::path::PathBuf;
use std::process::Command;

fn robo80(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_robo80")).args(args).output().unwrap()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("robo80-run-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn a_run_prints_its_summary_and_writes_a_results_folder_it_will_not_overwrite() {
    let out_dir = temp("paper");
    let out = robo80(&["run", "--seconds", "2", "--quiet", "--out", out_dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("robot time 2.0 s"), "{text}");
    assert!(text.contains("robot0") && text.contains("robot1"), "{text}");
    let poses = std::fs::read_to_string(out_dir.join("poses.csv")).unwrap();
    // A pose per robot every 100 ms from t = 0: 20 each in 2 s (the 2.0 s one is the end).
    assert_eq!(poses.lines().count(), 1 + 2 * 20, "{poses:.300}");
    let svg = std::fs::read_to_string(out_dir.join("paths.svg")).unwrap();
    assert_eq!(svg.matches("<ellipse").count(), 2);
    assert_eq!(svg.matches("<polyline").count(), 2);
    assert!(out_dir.join("events.csv").exists() && out_dir.join("summary.md").exists());
    // Again into the same folder: refused, nothing touched.
    let before = std::fs::read(out_dir.join("poses.csv")).unwrap();
    let again = robo80(&["run", "--seconds", "1", "--quiet", "--out", out_dir.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert_eq!(std::fs::read(out_dir.join("poses.csv")).unwrap(), before);
    std::fs::remove_dir_all(&out_dir).unwrap();
}

/// `robo80 run --scenario file --quiet --out out`.
fn run_scenario_file(file: &std::path::Path, out: &std::path::Path) -> std::process::Output {
    robo80(&[
        "run",
        "--scenario",
        file.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn a_bad_scenario_file_gets_a_located_error() {
    let dir = temp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(&file, "seed = 1\nduration_s = 10.0\n[[arena]]\nshape = \"triangle\"\n")
        .unwrap();
    let out = run_scenario_file(&file, &dir.join("o"));
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:4:"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `robo80 dwarfs ARGS --seconds 5 --quiet --out out`.
fn dwarfs_5_s(args: &[&str], out: &std::path::Path) -> std::process::Output {
    let tail = ["--seconds", "5", "--quiet", "--out", out.to_str().unwrap()];
    robo80(&[&["dwarfs"], args, &tail].concat())
}

#[test]
fn a_dwarf_runs_from_the_command_line() {
    let out_dir = temp("dwarf");
    let out = dwarfs_5_s(&["--mode", "2"], &out_dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("dwarf0"));
    let bad = robo80(&["dwarfs", "--mode", "16"]);
    assert_eq!(bad.status.code(), Some(2), "clap rejects a mode out of range");
    std::fs::remove_dir_all(&out_dir).unwrap();
}

#[test]
fn robo80_with_no_arguments_runs_the_papers_setup_for_300_s() {
    // `cargo run --release`, the README's main command, in a fresh folder.
    let dir = temp("main-job");
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_robo80")).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("robot time 300.0 s"), "{text}");
    assert!(text.contains("packets lost:"), "{text}");
    assert!(dir.join("robo80-results/run-001/poses.csv").exists());
    // A second run takes the next folder and leaves the first alone.
    let first = std::fs::read(dir.join("robo80-results/run-001/poses.csv")).unwrap();
    let out = robo80_in(&dir, &["run", "--seconds", "1", "--quiet"]);
    assert!(out.status.success());
    assert!(dir.join("robo80-results/run-002/poses.csv").exists());
    assert_eq!(std::fs::read(dir.join("robo80-results/run-001/poses.csv")).unwrap(), first);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn robo80_in(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_robo80")).current_dir(dir).args(args).output().unwrap()
}

#[test]
fn a_dwarf_runs_a_table_of_your_own_from_source() {
    let dir = temp("table");
    std::fs::create_dir_all(&dir).unwrap();
    let run = |table: &str, mode: &str, out: &str| {
        dwarfs_5_s(&["--table", table, "--mode", mode], &dir.join(out))
    };
    // The shipped source, loaded from its file, is the builtin (built from that same file at
    // build time): the same run, byte for byte.
    let paper = concat!(env!("CARGO_MANIFEST_DIR"), "/asm-learner/dwarfs/paper.dwarf");
    let out = run(paper, "2", "from-source");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let builtin = dwarfs_5_s(&["--mode", "2"], &dir.join("builtin"));
    assert!(builtin.status.success());
    let poses = |d: &str| std::fs::read_to_string(dir.join(d).join("poses.csv")).unwrap();
    assert_eq!(poses("from-source"), poses("builtin"));
    // A table of one mode with both motors stopped: the Dwarf never leaves its place.
    let parked = dir.join("parked.dwarf");
    std::fs::write(&parked, "mode 0 \"parked\"\nany any S S\n").unwrap();
    let out = run(parked.to_str().unwrap(), "0", "parked");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = poses("parked");
    let places: std::collections::BTreeSet<String> =
        text.lines().skip(1).map(|l| l.split(',').skip(2).collect::<Vec<_>>().join(",")).collect();
    assert_eq!(places.len(), 1, "a parked Dwarf moved: {places:?}");
    // A malformed table: refused, located at file, line and column.
    let bad = dir.join("bad.dwarf");
    std::fs::write(&bad, "mode 0 \"bad\"\nany any F7 Q2\n").unwrap();
    let out = run(bad.to_str().unwrap(), "0", "bad");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.dwarf:2:12"), "{err}");
    assert!(!dir.join("bad").exists(), "no results folder for a refused table");
    // A learning robot runs Z80 code, not a table.
    let sc = dir.join("learner.toml");
    std::fs::write(
        &sc,
        "seed = 1\nduration_s = 1.0\n[[arena]]\nshape = \"ellipse\"\nx_mm = 0.0\ny_mm = 0.0\nsemi_x_mm = 900.0\nsemi_y_mm = 650.0\n[[robot]]\nkind = \"learning\"\nrom = \"parked.dwarf\"\nir_channel = 0\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = 0.0\narena = 0\n",
    )
    .unwrap();
    let out = run_scenario_file(&sc, &dir.join("l"));
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("Seven Dwarf's table source"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
