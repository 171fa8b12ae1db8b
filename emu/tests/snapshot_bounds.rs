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
