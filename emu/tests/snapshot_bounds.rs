//! A snapshot's IR receiver log beyond what the run keeps (256 bytes) is refused with the
//! field named: the receiver drops one old byte per new one, so a longer loaded log would
//! never shrink back under its bound.

use robo80_emu::snapshot;
use robo80_emu::testing::hostile_snapshot::base_snapshot;
use serde_json::{json, Value};

const RX_LOG: &str = "/sim/robots/0/board/learning/ir/rx_log";

fn load(doc: &Value) -> Result<(), String> {
    let bytes = serde_json::to_vec(doc).expect("JSON");
    snapshot::from_bytes(&bytes).map(|_| ()).map_err(|e| e.to_string())
}

fn with_log(base: &Value, n: usize) -> Value {
    let byte = json!({"t": 1000, "byte": 0x55, "framing_error": false, "overrun": false});
    let mut doc = base.clone();
    *doc.pointer_mut(RX_LOG).expect("robot 0 is a learning robot with a receiver log") =
        Value::Array(vec![byte; n]);
    doc
}

#[test]
fn an_ir_byte_log_longer_than_the_receivers_256_bytes_is_refused() {
    let base = base_snapshot(300);
    load(&with_log(&base, 256)).expect("a log of the receiver's own 256 bytes loads");
    let msg = load(&with_log(&base, 257)).expect_err("257 bytes are refused");
    assert!(msg.contains("sim.robots[0].board.learning.ir.rx_log: 257 bytes"), "{msg}");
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
