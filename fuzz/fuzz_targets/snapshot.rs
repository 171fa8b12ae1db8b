//! Hand-edited snapshots: the input is a list of edits (field, new value) applied to a real
//! snapshot (two learning robots and a Dwarf, 0.2 s into a run; the places to edit are the
//! hostile-input test's, `robo80_emu::testing::hostile_snapshot`); the result is refused with
//! a message naming the field or runs for 5 ms of robot time, never a panic, abort or hang.
//! An edit of kind 0xFF is instead one of the snapshot's bounds
//! (`hostile_snapshot::bound_cases`): case n / 2 at its most (n even) or one past it (n odd);
//! the seeds `corpus/snapshot/bound-*` hold each of them.
#![no_main]

use libfuzzer_sys::fuzz_target;
use robo80_emu::sim::QUANTUM_T;
use robo80_emu::testing::hostile_snapshot::{base_snapshot, bound_cases, mutants, places, BoundCase};
use robo80_emu::{snapshot, Tstates};
use serde_json::Value;
use std::sync::OnceLock;

/// The snapshot, the JSON pointers of every place in it and its bounds.
fn base() -> &'static (Value, Vec<String>, Vec<BoundCase>) {
    static BASE: OnceLock<(Value, Vec<String>, Vec<BoundCase>)> = OnceLock::new();
    BASE.get_or_init(|| {
        let v = base_snapshot(200);
        let places = places(&v);
        let bounds = bound_cases(&v);
        (v, places, bounds)
    })
}

/// A value from the input: of any JSON kind, or one of the hostile test's mutants of the
/// value already there.
fn value(kind: u8, n: i64, old: &Value) -> Value {
    match kind % 9 {
        0 => Value::from(n),
        1 => Value::from(n as u64),
        2 => Value::from(f64::from_bits(n as u64)),
        3 => Value::from(n as f64 * 1e10),
        4 => Value::Bool(n & 1 == 1),
        5 => Value::Array(Vec::new()),
        6 => Value::Array(vec![Value::from(n); (n as u64 % 5) as usize]),
        7 => {
            let m = mutants(old);
            m.get(n as u64 as usize % m.len().max(1)).cloned().unwrap_or(Value::Null)
        }
        _ => Value::Null,
    }
}

fuzz_target!(|data: &[u8]| {
    let (doc, places, bounds) = base();
    let mut doc = doc.clone();
    for edit in data.chunks_exact(11).take(8) {
        let n = i64::from_le_bytes(edit[3..11].try_into().unwrap());
        if edit[2] == 0xFF {
            let k = (n as u64 % (2 * bounds.len() as u64)) as usize;
            let c = &bounds[k / 2];
            if let Some(slot) = doc.pointer_mut(&c.pointer) {
                *slot = if k % 2 == 0 { c.fits.clone() } else { c.over.clone() };
            }
            continue;
        }
        let place = &places[u16::from_le_bytes([edit[0], edit[1]]) as usize % places.len()];
        if let Some(slot) = doc.pointer_mut(place) {
            *slot = value(edit[2], n, slot);
        }
    }
    let bytes = serde_json::to_vec(&doc).unwrap();
    match snapshot::from_bytes(&bytes) {
        Err(e) => assert!(!e.to_string().is_empty()),
        Ok(mut sim) => {
            let until = sim.now + Tstates(12 * QUANTUM_T);
            sim.run_until(until, |_| {});
        }
    }
});
