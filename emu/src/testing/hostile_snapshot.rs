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
    let mut doc: Value =
        serde_json::from_slice(&crate::snapshot::to_bytes(&sim)).expect("a snapshot is JSON");
    // Every link, also those still as they start (a file may hold them; a save leaves them
    // out, and early in a run no link has been heard), so the links' fields are edited too.
    let links: Vec<_> = sim.all_links().iter().map(crate::snapshot::convert::link).collect();
    doc["sim"]["links"] = serde_json::to_value(links).expect("links are JSON");
    doc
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

/// A bounded value of the snapshot: at `pointer`, `fits` is the most a running simulation can
/// hold there (it loads), `over` one step past it (refused with a message containing
/// `names`, the field's path and the value).
#[derive(Clone, Debug)]
pub struct BoundCase {
    pub pointer: String,
    pub fits: Value,
    pub over: Value,
    pub names: String,
}

/// The bounds of `snapshot::bounds` on the mixed scenario's snapshot `doc` (robot 0 and 1
/// learning robots with one link each way, robot 2 a Dwarf), each derived by hand from the
/// device in its comment. Values are read from `doc` where the bound is relative to a clock,
/// so the cases hold at any `base_snapshot(ms)`. New cases go at the end (the fuzz seeds
/// name them by position).
pub fn bound_cases(doc: &Value) -> Vec<BoundCase> {
    const L: &str = "/sim/robots/0/board/learning";
    const D: &str = "/sim/robots/2/board/dwarf";
    let num = |p: &str| doc.pointer(p).and_then(Value::as_u64).expect("a number in the snapshot");
    let now = num("/sim/now_t");
    let ir_now = num(&format!("{L}/ir/now_t"));
    let cpu_t = num(&format!("{L}/cpu/t"));
    let timer_now = num(&format!("{L}/timer/now_t"));
    let motor_now = num(&format!("{L}/motors/channels/0/now_t"));
    let dwarf_now = num(&format!("{D}/now_t"));
    let bit = |t: u64, channel: u64| json!({"t": t, "channel": channel, "bit": true});
    let bits = |n: usize| Value::Array((0..n as u64).map(|k| bit(now + k, 0)).collect());
    let mut cases = Vec::new();
    let mut case = |pointer: String, fits: Value, over: Value, names: &str| {
        cases.push(BoundCase { pointer, fits, over, names: names.to_string() })
    };
    let lp = "sim.robots[0].board.learning";
    let dp = "sim.robots[2].board.dwarf";
    // A frame is 10 bits and lasts 10/1200 s = 66,667 T, longer than a quantum (3,200 T):
    // between two quanta at most one frame's bits wait to be taken.
    case(format!("{L}/ir/tx_out"), bits(10), bits(11), &format!("{lp}.ir.tx_out: 11 bits"));
    // Robot 0 hears one link (from robot 1): at most one frame not yet sampled.
    case(format!("{L}/ir/rx_pending"), bits(10), bits(11), &format!("{lp}.ir.rx_pending: 11 bits"));
    // The receiver keeps them in time order.
    case(
        format!("{L}/ir/rx_pending"),
        json!([bit(now, 0), bit(now + 1, 0)]),
        json!([bit(now + 1, 0), bit(now, 0)]),
        &format!("{lp}.ir.rx_pending[1]"),
    );
    // Carrier channels 0 to 4 (220 to 400 kHz).
    case(
        format!("{L}/ir/tx_out"),
        json!([bit(now, 4)]),
        json!([bit(now, 5)]),
        &format!("{lp}.ir.tx_out[0].channel: 5"),
    );
    // A bit is stamped at most a frame (66,667 T) after its frame's start, which is at most
    // a clock lead (4 quanta, 12,800 T) past sim.now_t.
    let last_bit_t = now + 12_800 + 66_667;
    case(
        "/sim/robots/1/ir_tx_log".into(),
        json!([bit(last_bit_t, 0)]),
        json!([bit(last_bit_t + 1, 0)]),
        &format!("sim.robots[1].ir_tx_log[0].t: T-state {}", last_bit_t + 1),
    );
    // The UART's frame: bits 1 to 9 after the start bit, the start bit sampled by now.
    let frame =
        |next: u64| json!({"frame": {"start_thirds": 3 * ir_now, "next_bit": next, "shift": 0}});
    case(format!("{L}/ir/rx"), frame(9), frame(10), &format!("{lp}.ir.rx.frame.next_bit: 10"));
    case(format!("{L}/ir/rx"), frame(1), frame(0), &format!("{lp}.ir.rx.frame.next_bit: 0"));
    // The shift register's frame began by the modem's time: 200,000 thirds (66,667 T) on.
    let busy = 3 * ir_now + 200_000;
    case(
        format!("{L}/ir/tx_busy_until_thirds"),
        json!(busy),
        json!(busy + 1),
        &format!("{lp}.ir.tx_busy_until_thirds: {}", busy + 1),
    );
    case(
        format!("{L}/ir/last_carrier_t"),
        json!(ir_now),
        json!(ir_now + 1),
        &format!("{lp}.ir.last_carrier_t: T-state {}", ir_now + 1),
    );
    let log_byte = json!({"t": 1000, "byte": 0x55, "framing_error": false, "overrun": false});
    case(
        format!("{L}/ir/rx_log"),
        Value::Array(vec![log_byte.clone(); 256]),
        Value::Array(vec![log_byte; 257]),
        &format!("{lp}.ir.rx_log: 257 bytes"),
    );
    // The Dwarf keeps 4096 latches.
    case(format!("{D}/latch_limit"), json!(4096), json!(4097), &format!("{dp}.latch_limit: 4097"));
    // Four mode switches; a 4-bit sensor nibble and motor nibbles.
    case(format!("{D}/mode"), json!(15), json!(16), &format!("{dp}.mode: 16"));
    case(format!("{D}/sonar/nibble"), json!(15), json!(16), &format!("{dp}.sonar.nibble: 16"));
    case(format!("{D}/right/nibble"), json!(15), json!(16), &format!("{dp}.right.nibble: 16"));
    // A latch happened by the board's time.
    let latches = doc.pointer(&format!("{D}/latches")).and_then(Value::as_array).expect("latches");
    let last = latches.len() - 1;
    case(
        format!("{D}/latches/{last}/t"),
        json!(dwarf_now),
        json!(dwarf_now + 1),
        &format!("{dp}.latches[{last}].t: T-state {}", dwarf_now + 1),
    );
    // Oldest first, one per 25 ms cycle.
    case(
        format!("{D}/latches/{last}/t"),
        latches[last]["t"].clone(),
        latches[last - 1]["t"].clone(),
        &format!("{dp}.latches[{last}]: not after"),
    );
    // The Z80's interrupt modes 0, 1, 2; a pending prefix 0, 1 (DD), 2 (FD), +4 with one.
    case(format!("{L}/cpu/im"), json!(2), json!(3), &format!("{lp}.cpu.im: 3"));
    case(
        format!("{L}/cpu/pending_prefix"),
        json!(6),
        json!(4),
        &format!("{lp}.cpu.pending_prefix: 4"),
    );
    // A write to EPROM is a memory write cycle of 3 T.
    let writes = cpu_t / 3 + 1;
    case(
        format!("{L}/rom_writes"),
        json!(writes),
        json!(writes + 1),
        &format!("{lp}.rom_writes: {}", writes + 1),
    );
    // The timer: an 8-bit count (0 = 256); a zero count at most every 16 T; in timer mode
    // the next zero at most the longest period (256 x 256 = 65,536 T) ahead.
    let ch = format!("{L}/timer/channels/0");
    let tp = format!("{lp}.timer.channels[0]");
    case(format!("{ch}/count"), json!(256), json!(257), &format!("{tp}.count: 257"));
    let zeros = timer_now / 16 + 1;
    case(
        format!("{ch}/zero_total"),
        json!(zeros),
        json!(zeros + 1),
        &format!("{tp}.zero_total: {}", zeros + 1),
    );
    let next = timer_now + 65_536;
    case(
        format!("{ch}/next_zero_t"),
        json!(next),
        json!(next + 1),
        &format!("{tp}.next_zero_t: {}", next + 1),
    );
    // A bridge refuses at most one command per T-state.
    case(
        format!("{L}/motors/channels/0/bridge_faults"),
        json!(motor_now),
        json!(motor_now + 1),
        &format!("{lp}.motors.channels[0].bridge_faults: {}", motor_now + 1),
    );
    // An echo's amplitude is not negative.
    let echo = |mv: f64| json!([{"range_mm": 100.0, "amplitude_mv": mv}]);
    case(
        format!("{L}/sonar/profiles/0/echoes"),
        echo(0.0),
        echo(-1.0),
        &format!("{lp}.sonar.profiles[0].echoes[0]"),
    );
    // One link per direction.
    let links = doc.pointer("/sim/links").and_then(Value::as_array).expect("links").clone();
    let mut doubled = links.clone();
    doubled.push(links[0].clone());
    case(
        "/sim/links".into(),
        Value::Array(links),
        Value::Array(doubled),
        "sim.links[2]: a second link",
    );
    // A link sends one bit per bit period (6,666.7 T: 20,000 thirds) up to the last bit a
    // frame under way can stamp.
    let periods = 3 * last_bit_t / 20_000 + 1;
    case(
        "/sim/links/0/bits_sent".into(),
        json!(periods),
        json!(periods + 1),
        &format!("sim.links[0].bits_sent: {}", periods + 1),
    );
    let sent = num("/sim/links/0/bits_sent");
    case(
        "/sim/links/0/bits_flipped".into(),
        json!(sent),
        json!(sent + 1),
        &format!("sim.links[0].bits_flipped: {}", sent + 1),
    );
    // A contact begins at most once a quantum (3,200 T) with each of the 6 things (2 arenas,
    // 1 obstacle, 3 robots).
    let contacts = (now / 3_200 + 1) * 6;
    case(
        "/sim/world/bodies/0/collisions".into(),
        json!(contacts),
        json!(contacts + 1),
        &format!("sim.world.bodies[0].collisions: {}", contacts + 1),
    );
    // The pose log is written at the simulation's time.
    case(
        "/sim/poses/0/t".into(),
        json!(now),
        json!(now + 1),
        &format!("sim.poses[0].t: T-state {}", now + 1),
    );
    // A body's own velocity: at most a wheel's 10 m/s (a push shares speeds, never adds).
    for (field, sign) in [("motion_left_mm_s", 1.0), ("motion_lateral_mm_s", -1.0)] {
        case(
            format!("/sim/world/bodies/0/{field}"),
            json!(sign * 10_000.0),
            json!(sign * 10_000.5),
            &format!("sim.world.bodies[0].{field}"),
        );
    }
    cases
}
