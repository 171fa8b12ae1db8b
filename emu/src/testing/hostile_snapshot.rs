//! Hand-edited snapshots for the hostile-input test (`emu/tests/snapshot_hostile.rs`) and the
//! `snapshot` fuzz target, from one place: a real snapshot with every kind of robot and
//! something in flight, the places in it to edit (JSON pointers), and hostile values.

use crate::scenario::Scenario;
use crate::sim::{Sim, SimOptions};
use crate::time::Tstates;
use serde_json::{json, Value};

/// Two learning robots in two arenas (one with an obstacle) and a Dwarf: run for a few
/// hundred milliseconds, sonar pings, infrared bytes and motor currents are in flight.
pub const MIXED_SCENARIO: &str = r#"
seed = 5
duration_s = 10.0
[[arena]]
shape = "ellipse"
x_mm = -1000.0
y_mm = 0.0
semi_x_mm = 900.0
semi_y_mm = 650.0
[[arena]]
shape = "rect"
x_mm = 1000.0
y_mm = 0.0
size_x_mm = 1500.0
size_y_mm = 1200.0
[[obstacle]]
shape = "cylinder"
x_mm = -700.0
y_mm = 300.0
radius_mm = 40.0
[[robot]]
kind = "learning"
x_mm = -1000.0
y_mm = 0.0
heading_deg = 0.0
ir_channel = 0
arena = 0
[[robot]]
kind = "learning"
x_mm = 800.0
y_mm = 0.0
heading_deg = 180.0
ir_channel = 1
arena = 1
[[robot]]
kind = "dwarf"
x_mm = 1200.0
y_mm = 300.0
heading_deg = 90.0
arena = 1
"#;

/// The mixed scenario run for `ms` of robot time, as a snapshot's JSON.
pub fn base_snapshot(ms: u64) -> Value {
    let sc = Scenario::parse(MIXED_SCENARIO, "mixed.toml").expect("the mixed scenario loads");
    let mut sim = Sim::new(&sc, SimOptions::default()).expect("the mixed scenario builds");
    sim.run_until(Tstates::from_ms(ms), |_| {});
    serde_json::from_slice(&crate::snapshot::to_bytes(&sim)).expect("a snapshot is JSON")
}

/// Every place to edit, as JSON pointers: every leaf, and every list as a whole. A list of
/// more than 16 items is entered through its first item only (it stands for all of them).
pub fn places(v: &Value) -> Vec<String> {
    fn walk(v: &Value, at: String, out: &mut Vec<String>) {
        match v {
            Value::Object(m) => m.iter().for_each(|(k, x)| walk(x, format!("{at}/{k}"), out)),
            Value::Array(a) => {
                out.push(at.clone());
                let n = if a.len() <= 16 { a.len() } else { 1 };
                a.iter().take(n).enumerate().for_each(|(i, x)| walk(x, format!("{at}/{i}"), out));
            }
            _ => out.push(at),
        }
    }
    let mut out = Vec::new();
    walk(v, String::new(), &mut out);
    out
}

/// Hostile replacements for one value: numbers at every width's edge, flipped flags, empty
/// and odd strings, lists emptied, shortened, lengthened and filled with copies.
pub fn mutants(v: &Value) -> Vec<Value> {
    match v {
        Value::Number(_) => vec![
            json!(0),
            json!(-1),
            json!(1),
            json!(3),
            json!(255),
            json!(65536),
            json!(4294967296u64),
            json!(u64::MAX),
            json!(i64::MIN),
            json!(1e300),
            json!(-1e300),
            json!(1e-300),
            json!(0.5),
        ],
        Value::Bool(b) => vec![json!(!b)],
        Value::String(s) => {
            let mut m = vec![json!(""), json!("x")];
            if s.len() > 2 {
                // A hex image one byte short, and with a non-digit in it.
                m.push(json!(s[2..].to_string()));
                m.push(json!(format!("zz{}", &s[2..])));
            }
            m
        }
        Value::Array(a) => {
            let mut m = vec![json!([])];
            if a.len() > 1 {
                m.push(Value::Array(a[..a.len() - 1].to_vec()));
            }
            if let Some(last) = a.last() {
                let mut longer = a.clone();
                longer.push(last.clone());
                m.push(Value::Array(longer));
                m.push(Value::Array(vec![last.clone(); 3]));
            }
            m
        }
        Value::Null => vec![json!(0), json!([])],
        Value::Object(_) => vec![],
    }
}
