//! A snapshot holding more than a running simulation can (a list longer than its device
//! keeps, a counter past what its clock allows, a 4-bit value over 15, a time ahead of its
//! device) is refused with the field named; the most the simulation can hold loads. The
//! cases and the hand derivation of each bound are `testing::hostile_snapshot::bound_cases`
//! (the `snapshot` fuzz target starts from them too).
//!
//! Before these checks such a file loaded: an IR receiver log of 257 bytes never came back
//! under its bound (one old byte dropped per new one), a Dwarf kept more latches than the
//! board's 4096, pending IR bits without end stayed in the receiver.

use robo80_emu::snapshot;
use robo80_emu::testing::hostile_snapshot::{base_snapshot, bound_cases};
use serde_json::{json, Value};

fn load(doc: &Value) -> Result<(), String> {
    let bytes = serde_json::to_vec(doc).expect("JSON");
    snapshot::from_bytes(&bytes).map(|_| ()).map_err(|e| e.to_string())
}

fn with(base: &Value, pointer: &str, v: &Value) -> Value {
    let mut doc = base.clone();
    *doc.pointer_mut(pointer).unwrap_or_else(|| panic!("{pointer} is in the snapshot")) = v.clone();
    doc
}

#[test]
fn every_bound_holds_its_most_and_refuses_one_more_naming_the_field() {
    let base = base_snapshot(300);
    load(&base).expect("the base snapshot loads");
    let cases = bound_cases(&base);
    assert!(cases.len() >= 25, "{} cases", cases.len());
    let mut wrong = Vec::new();
    for c in &cases {
        if let Err(e) = load(&with(&base, &c.pointer, &c.fits)) {
            wrong
                .push(format!("{} = {}: the most it can hold was refused: {e}", c.pointer, c.fits));
        }
        match load(&with(&base, &c.pointer, &c.over)) {
            Ok(()) => wrong.push(format!("{}: one past its bound loaded", c.pointer)),
            Err(e) if !e.contains(&c.names) => {
                wrong.push(format!("{}: refused, but not naming `{}`: {e}", c.pointer, c.names))
            }
            Err(_) => {}
        }
    }
    assert!(wrong.is_empty(), "{} of {} cases:\n{}", wrong.len(), cases.len(), wrong.join("\n"));
}

#[test]
fn the_cases_hold_at_another_point_of_the_run_too() {
    // The fuzz target's base is 200 ms in; the cases are read from the snapshot's clocks.
    let base = base_snapshot(200);
    for c in bound_cases(&base) {
        load(&with(&base, &c.pointer, &c.fits)).unwrap_or_else(|e| panic!("{}: {e}", c.pointer));
        let e = load(&with(&base, &c.pointer, &c.over)).expect_err(&c.pointer);
        assert!(e.contains(&c.names), "{}: {e}", c.pointer);
    }
}

/// The mixed scenario's robot 2 is a Seven Dwarf.
const DWARF_CLOCK: &str = "/sim/robots/2/board/dwarf/sonar/clock";

fn with_clock(base: &Value, phase_t: u64, crystal_ppb: i64) -> Value {
    let mut doc = base.clone();
    *doc.pointer_mut(DWARF_CLOCK).expect("robot 2 is a Dwarf with a clock") =
        json!({"phase_t": phase_t, "crystal_ppb": crystal_ppb});
    doc
}

#[test]
fn a_dwarf_clock_out_of_its_bounds_is_refused_naming_the_field() {
    let base = base_snapshot(300);
    // +25 ppm: one cycle is floor(200,000 / 1.000025) = 199,995 T, so the phase is below it.
    load(&with_clock(&base, 199_994, 25_000)).expect("a phase within one cycle loads");
    let msg = load(&with_clock(&base, 199_995, 25_000)).expect_err("a phase of a whole cycle");
    assert!(msg.contains("sim.robots[2].board.dwarf.sonar.clock.phase_t: 199995"), "{msg}");
    load(&with_clock(&base, 0, -100_000)).expect("-100 ppm loads");
    let msg = load(&with_clock(&base, 0, -100_001)).expect_err("beyond 100 ppm");
    assert!(msg.contains("sim.robots[2].board.dwarf.sonar.clock.crystal_ppb: -100001"), "{msg}");
}
