//! Snapshot testing of ROM behaviour: run a scenario for a while and get a stable text record
//! of what one robot did, to hand to `insta::assert_snapshot!` (or any diff).
//!
//! ```
//! use robo80_emu::scenario::Scenario;
//! use robo80_emu::testing::{record, Recording};
//! use robo80_emu::Tstates;
//!
//! let scenario = Scenario::paper();
//! let rec = Recording { ports: Some(vec![0x30, 0x31]), ram: vec![("evals".into(), 2)], ..Recording::new(0, Tstates::from_ms(300)) };
//! let text = record(&scenario, &rec).unwrap();
//! assert!(text.starts_with("robot 0 (robot0), 0 to 2400000 T\n"));
//! ```
//!
//! The record has three parts, each line stable for a given scenario and seed (the
//! simulation is deterministic; numbers are printed with fixed precision):
//! - `ports`: the robot's I/O cycles (all, or `ports`), one line each as in `robo80 trace`
//!   (T-state, direction, port, value, register name); a Dwarf's EEPROM latches instead;
//! - `ram`: each named variable's bytes at the end, looked up in the ROM's symbols;
//! - `poses`: every robot's pose every `pose_every_ms` (x, y in 0.1 mm, heading in 0.1 degree).
//!
//! See `docs/testing.md` for using it from your own crate.

pub mod hostile_snapshot;

use crate::scenario::Scenario;
use crate::sim::{Machine, Sim, SimOptions};
use crate::time::Tstates;
use crate::trace::symbols::SymbolMap;
use crate::trace::tracer::{TraceOptions, Tracer};
use std::fmt::Write as _;

/// What to record.
#[derive(Clone, Debug)]
pub struct Recording {
    /// The robot whose ports and RAM are recorded.
    pub robot: usize,
    /// How long to run.
    pub until: Tstates,
    /// I/O cycles only on these ports (low address byte); `None`: all.
    pub ports: Option<Vec<u8>>,
    /// Stop listing port cycles after this many (the run goes on).
    pub max_port_lines: u64,
    /// RAM variables by symbol and length in bytes, shown at the end.
    pub ram: Vec<(String, u16)>,
    /// Pose period, milliseconds (0: no poses).
    pub pose_every_ms: u64,
}

impl Recording {
    /// Robot `robot` until `until`: all ports (at most 200 lines), no RAM, poses every 100 ms.
    pub fn new(robot: usize, until: Tstates) -> Self {
        Recording {
            robot,
            until,
            ports: None,
            max_port_lines: 200,
            ram: Vec::new(),
            pose_every_ms: 100,
        }
    }
}

/// Runs `scenario` as `rec` says and returns the record (or why it cannot).
pub fn record(scenario: &Scenario, rec: &Recording) -> Result<String, String> {
    let options = SimOptions {
        record_period_t: Tstates::from_ms(rec.pose_every_ms.max(1)).0,
        ..SimOptions::default()
    };
    let mut sim = Sim::new(scenario, options).map_err(|e| format!("{}: {e}", scenario.name))?;
    let robot = sim.robots.get(rec.robot).ok_or_else(|| format!("no robot {}", rec.robot))?;
    let name = robot.name.clone();
    let symbols = SymbolMap::for_robot(scenario, &sim, rec.robot)?;
    let mut out = format!("robot {} ({name}), 0 to {} T\n", rec.robot, rec.until.0);
    out.push_str("ports:\n");
    let opts = TraceOptions {
        instructions: false,
        interrupts: false,
        ports: rec.ports.clone(),
        max_lines: rec.max_port_lines,
        ..TraceOptions::default()
    };
    let mut tracer = Tracer::new(opts, &symbols, Vec::new());
    sim.run_probed(rec.robot, rec.until, &mut tracer);
    // Finish the open quantum, so every robot and the world stand at the same time.
    if sim.now < rec.until {
        sim.step_quantum();
    }
    let (lines, more) = (tracer.lines, tracer.suppressed);
    let text = tracer.finish().map_err(|e| e.to_string())?;
    out.push_str(&String::from_utf8_lossy(&text));
    if let Machine::Dwarf(d) = &sim.robots[rec.robot].machine {
        for l in d.latches.iter().take(rec.max_port_lines as usize) {
            let _ =
                writeln!(out, "{:>12} LATCH address {:02X}h -> {:02X}h", l.t.0, l.address, l.data);
        }
    }
    if more > 0 {
        let _ = writeln!(out, "... {more} more after {lines}");
    }
    out.push_str("ram:\n");
    for (sym, len) in &rec.ram {
        let addr = symbols.value(sym).ok_or_else(|| format!("no symbol `{sym}` in the ROM"))?;
        let Machine::Learning(m) = &sim.robots[rec.robot].machine else {
            return Err("a Dwarf has no RAM".into());
        };
        let bytes: Vec<String> =
            (0..*len).map(|k| format!("{:02X}", m.hw.peek(addr.wrapping_add(k)))).collect();
        let _ = writeln!(out, "{sym} ({addr:04X}h): {}", bytes.join(" "));
    }
    if rec.pose_every_ms > 0 {
        out.push_str("poses:\n");
        for p in &sim.poses {
            let _ = writeln!(
                out,
                "{:>12} robot{} x={:.1} y={:.1} heading={:.1}",
                p.t.0, p.robot, p.x_mm, p.y_mm, p.heading_deg
            );
        }
    }
    Ok(out)
}
