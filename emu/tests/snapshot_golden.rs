//! The snapshot format as a contract (`docs/snapshots.md`): a snapshot file committed in
//! `emu/tests/golden/` must keep loading, and must keep continuing exactly as a fresh run.
//!
//! The golden file is the paper's set-up (`Scenario::paper()`, seed 1998, default options)
//! saved at 10 s of robot time. A fresh run to 12 s and the golden file loaded and run 2 s
//! more must end in the same state, bit for bit: poses, RAM, CPU registers, firmware
//! counters, and then everything else the file holds.
//!
//! When it fails:
//! - `the_golden_snapshot_loads_and_saves_to_the_same_bytes` fails: the file format changed.
//!   That needs a version bump (`snapshot::VERSION`, the rule is written there), and a new
//!   golden file; an internal rename alone must never get here (fix the conversion instead).
//! - only `..._continues_as_a_fresh_run_does` fails: the emulation changed (a model, the
//!   firmware), or the conversion lost state. If the change was meant, make the golden file
//!   again and say so in the commit: `ROBO80_BLESS_GOLDEN=1 cargo test -p robo80-emu
//!   --release --test snapshot_golden`.

use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Machine, Sim, SimOptions};
use robo80_emu::snapshot::{self, schema::BoardState};
use robo80_emu::Tstates;
use std::path::PathBuf;

/// Robot time at which the golden file was saved, and how much longer both runs go on.
const SAVED_AT_MS: u64 = 10_000;
const MORE_MS: u64 = 2_000;

fn golden_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden/paper-10s.snapshot")
}

fn fresh(until_ms: u64) -> Sim {
    let mut sim = Sim::new(&Scenario::paper(), SimOptions::default()).unwrap();
    sim.run_until(Tstates::from_ms(until_ms), |_| {});
    sim
}

/// The golden file's bytes; with `ROBO80_BLESS_GOLDEN=1`, made again first.
fn golden_bytes() -> Vec<u8> {
    let path = golden_path();
    if std::env::var("ROBO80_BLESS_GOLDEN").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        // Each test thread writes its own copy and renames it into place, so no test reads
        // a half-written file.
        let tmp = path.with_extension(format!("{:?}.partial", std::thread::current().id()));
        std::fs::write(&tmp, snapshot::to_bytes(&fresh(SAVED_AT_MS))).unwrap();
        std::fs::rename(&tmp, &path).unwrap();
    }
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn load_golden() -> Sim {
    snapshot::from_bytes(&golden_bytes()).unwrap_or_else(|e| {
        panic!(
            "the golden snapshot no longer loads ({e}): the file format changed without a \
             version bump, or the loader refuses what it once wrote"
        )
    })
}

#[test]
fn the_golden_snapshot_loads_and_saves_to_the_same_bytes() {
    let bytes = golden_bytes();
    let sim = load_golden();
    // What the file must hold, from the scenario and the time it was saved at.
    let paper = Scenario::paper();
    assert_eq!(sim.now, Tstates::from_ms(SAVED_AT_MS));
    assert_eq!(sim.now.0, 80_000_000, "10 s at 8 MHz");
    assert_eq!(sim.seed, paper.seed);
    assert_eq!(sim.robots.len(), paper.robots.len());
    assert_eq!(sim.world.arenas.len(), paper.arenas.len());
    // 10 s of the pose log at one row per robot every 100 ms (rows at 0, 0.1, ... 9.9 s).
    assert_eq!(sim.poses.len(), 100 * sim.robots.len());
    // Loading and saving again is the identity on the file: every field is converted both
    // ways without loss, and the layout is what this build writes.
    assert!(
        snapshot::to_bytes(&sim) == bytes,
        "the golden snapshot saves to different bytes than it was loaded from: the format changed"
    );
}

#[test]
fn the_golden_snapshot_continues_as_a_fresh_run_does() {
    let end = Tstates::from_ms(SAVED_AT_MS + MORE_MS);
    let mut resumed = load_golden();
    resumed.run_until(end, |_| {});
    let straight = fresh(SAVED_AT_MS + MORE_MS);
    let hint = "the golden snapshot's continuation differs from a fresh run: if the emulation \
                was changed on purpose, make the golden file again (ROBO80_BLESS_GOLDEN=1, see \
                the top of this file); otherwise the snapshot lost state";
    assert_eq!(resumed.now, straight.now);
    for (i, (a, b)) in resumed.world.robots.iter().zip(&straight.world.robots).enumerate() {
        let bits = |p: &robo80_emu::world::Pose| {
            [p.x_mm.to_bits(), p.y_mm.to_bits(), p.heading_rad.to_bits()]
        };
        assert_eq!(bits(&a.pose), bits(&b.pose), "robot {i} pose: {hint}");
        assert_eq!(a.distance_mm.to_bits(), b.distance_mm.to_bits(), "robot {i}: {hint}");
    }
    for (i, (a, b)) in resumed.robots.iter().zip(&straight.robots).enumerate() {
        match (&a.machine, &b.machine) {
            (Machine::Learning(x), Machine::Learning(y)) => {
                assert_eq!(x.cpu.regs, y.cpu.regs, "robot {i} CPU registers: {hint}");
                assert_eq!(x.cpu.t, y.cpu.t, "robot {i} CPU clock: {hint}");
                assert!(x.hw.ram() == y.hw.ram(), "robot {i} RAM: {hint}");
            }
            _ => panic!("the paper's robots are learning robots"),
        }
        for counter in ["evals", "pkt_tx", "pkt_rx", "pkt_lost", "pkt_bad", "rec_applied"] {
            assert_eq!(a.read_u16(counter), b.read_u16(counter), "robot {i} {counter}: {hint}");
        }
        assert!(a.read_u16("evals").unwrap() > 0, "the firmware has been evaluating");
    }
    // And everything else a snapshot holds (devices, links, logs, random streams, symbols).
    let (a, b) = (snapshot::to_bytes(&resumed), snapshot::to_bytes(&straight));
    if a != b {
        let a: serde_json::Value = serde_json::from_slice(&a).unwrap();
        let b: serde_json::Value = serde_json::from_slice(&b).unwrap();
        panic!(
            "{}: {hint}",
            first_difference(&a, &b, "").unwrap_or_else(|| "a float's sign".into())
        );
    }
}

/// The path of the first field where two snapshots differ, with both values.
fn first_difference(a: &serde_json::Value, b: &serde_json::Value, at: &str) -> Option<String> {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys = x.keys().chain(y.keys().filter(|k| !x.contains_key(*k)));
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(p), Some(q)) => first_difference(p, q, &format!("{at}.{k}")),
                _ => Some(format!("{at}.{k} is in only one of them")),
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (p, q))| first_difference(p, q, &format!("{at}[{i}]"))),
        _ if a == b => None,
        _ => {
            let short = |v: &Value| v.to_string().chars().take(80).collect::<String>();
            Some(format!("{at}: resumed {} against fresh {}", short(a), short(b)))
        }
    }
}

#[test]
fn a_snapshot_of_another_version_is_refused_naming_both_versions() {
    let text = String::from_utf8(golden_bytes()).unwrap();
    let current = format!("\"version\":{}", snapshot::VERSION);
    assert!(text.contains(&current), "the golden file is of version {}", snapshot::VERSION);
    for found in [1, snapshot::VERSION + 1] {
        let other = text.replacen(&current, &format!("\"version\":{found}"), 1);
        let e = snapshot::from_bytes(other.as_bytes()).expect_err("refused").to_string();
        assert!(
            e.contains(&format!("snapshot version {found}"))
                && e.contains(&format!("reads version {} only", snapshot::VERSION)),
            "{e}"
        );
    }
}

#[test]
fn the_golden_robots_are_learning_boards_with_the_paper_firmware() {
    let file: snapshot::schema::SnapshotFile =
        serde_json::from_slice(&golden_bytes()).expect("the golden file is schema JSON");
    for r in &file.sim.robots {
        let BoardState::Learning(l) = &r.board else { panic!("{}: not a learning board", r.name) };
        // The EPROM holds the learner (its first bytes are the reset code) and the rest of
        // the 32 KB is unprogrammed (FFh).
        let rom = &l.rom;
        assert_eq!(rom.len(), 2 * 32_768);
        assert!(rom.ends_with("ffffffff"), "unprogrammed EPROM reads FFh");
        assert!(r.symbols.contains_key("prob"), "the learner's symbols are saved");
    }
}
