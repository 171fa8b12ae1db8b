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

/// Runs `sim` to `until` one quantum at a time and returns the share of those quanta that
/// ended with robot `robot` in contact (within the release gap of something it touched,
/// `world::contact::RELEASE_MM`). A robot sliding along a wall counts one collision but all
/// of this time: the measure for "does not scrape along things".
pub fn run_counting_contact(sim: &mut Sim, until: Tstates, robot: usize) -> f64 {
    let (mut quanta, mut touching) = (0u64, 0u64);
    while sim.now < until {
        sim.step_quantum();
        quanta += 1;
        touching += sim.world.robots.get(robot).is_some_and(|b| b.in_contact) as u64;
    }
    touching as f64 / quanta.max(1) as f64
}

/// The share of the cells of a `cell_mm` grid over `bounds_mm` (x from, x to, y from, y to)
/// whose centres satisfy `reachable` that `track` (positions, mm) passed through: how much of
/// an arena a robot visited.
pub fn cells_visited(
    track: &[(f64, f64)],
    cell_mm: f64,
    bounds_mm: (f64, f64, f64, f64),
    reachable: impl Fn(f64, f64) -> bool,
) -> f64 {
    let cell = |v: f64| (v / cell_mm).floor() as i64;
    let visited: std::collections::BTreeSet<(i64, i64)> =
        track.iter().map(|&(x, y)| (cell(x), cell(y))).collect();
    let (x0, x1, y0, y1) = bounds_mm;
    let (mut cells, mut seen) = (0usize, 0usize);
    for i in cell(x0)..cell(x1) {
        for j in cell(y0)..cell(y1) {
            let (cx, cy) = ((i as f64 + 0.5) * cell_mm, (j as f64 + 0.5) * cell_mm);
            if reachable(cx, cy) {
                cells += 1;
                seen += visited.contains(&(i, j)) as usize;
            }
        }
    }
    seen as f64 / cells.max(1) as f64
}

/// The three 80 mm poles (centres, mm) of the avoid set-up in the paper's ellipse
/// (`emu/tests/dwarf_modes.rs`, `emu/scenarios/dwarfs-avoid-poles.toml`).
pub const AVOID_POLES: [(f64, f64); 3] = [(-450.0, 150.0), (350.0, 250.0), (100.0, -300.0)];

/// The share of the avoid set-up's 100 mm cells that `track` (positions, mm) passed through:
/// cells whose centres lie inside the paper's ellipse (0.9 x 0.65 m semi-axes) shrunk by
/// 100 mm and more than 140 mm from a pole's centre, where the robot's centre can be.
pub fn avoid_coverage(track: &[(f64, f64)]) -> f64 {
    cells_visited(track, 100.0, (-900.0, 900.0, -700.0, 700.0), |cx, cy| {
        let inside = (cx / 800.0).powi(2) + (cy / 550.0).powi(2) <= 1.0;
        inside && AVOID_POLES.iter().all(|(px, py)| (cx - px).hypot(cy - py) >= 140.0)
    })
}

/// Revolutions `track` (positions, mm) went round the origin, positive anticlockwise: the
/// bearing's change from point to point, each taken the short way round (so samples must be
/// less than half a turn apart as seen from the origin).
pub fn laps_round_origin(track: &[(f64, f64)]) -> f64 {
    let bearings: Vec<f64> = track.iter().map(|(x, y)| y.atan2(*x)).collect();
    let swept: f64 = bearings
        .windows(2)
        .map(|w| {
            let a = w[1] - w[0];
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        })
        .sum();
    swept / std::f64::consts::TAU
}

/// Distance (mm) from `(x, y)` to the wall of the ellipse with semi-axes `a_mm` (along x) and
/// `b_mm` centred at the origin: the nearest of 1,440 points along it, a quarter degree of
/// its parameter apart (at most 2 mm over the true distance for the paper's 900 x 650 mm).
pub fn ellipse_wall_gap_mm(x: f64, y: f64, a_mm: f64, b_mm: f64) -> f64 {
    (0..1440)
        .map(|k| {
            let t = k as f64 / 1440.0 * std::f64::consts::TAU;
            (a_mm * t.cos() - x).hypot(b_mm * t.sin() - y)
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laps_and_wall_gap_by_hand() {
        // A square about the origin, corner to corner, twice round anticlockwise: 2 laps;
        // backwards -2.
        let sq = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)];
        let track: Vec<(f64, f64)> = sq.iter().cycle().take(9).copied().collect();
        assert!((laps_round_origin(&track) - 2.0).abs() < 1e-12);
        let back: Vec<(f64, f64)> = track.iter().rev().copied().collect();
        assert!((laps_round_origin(&back) + 2.0).abs() < 1e-12);
        // The paper's ellipse: from the centre the nearest wall is the minor semi-axis (650),
        // from (0, 400) 250 mm, from (700, 0) 200 mm.
        for (x, y, gap) in [(0.0, 0.0, 650.0), (0.0, 400.0, 250.0), (700.0, 0.0, 200.0)] {
            let g = ellipse_wall_gap_mm(x, y, 900.0, 650.0);
            assert!((g - gap).abs() < 2.0, "({x}, {y}): {g}");
        }
    }

    #[test]
    fn cells_visited_counts_the_reachable_cells_a_track_entered() {
        // A 4 x 2 grid of 100 mm cells over (0..400, 0..200), the cell at (300..400, 0..100)
        // unreachable: 7 cells. The track enters (0,0), (1,0) twice, (3,0) (unreachable) and
        // (2,1): 3 of the 7.
        let track = [(10.0, 10.0), (150.0, 50.0), (199.0, 99.0), (350.0, 50.0), (250.0, 150.0)];
        let share = cells_visited(&track, 100.0, (0.0, 400.0, 0.0, 200.0), |x, y| {
            !(x > 300.0 && y < 100.0)
        });
        assert_eq!(share, 3.0 / 7.0);
        assert_eq!(cells_visited(&[], 100.0, (0.0, 400.0, 0.0, 200.0), |_, _| true), 0.0);
    }

    #[test]
    fn a_robot_driven_into_a_wall_is_in_contact_from_the_quantum_it_touches() {
        // A Dwarf 600 mm right of the paper's ellipse's centre, facing the wall 300 mm away,
        // both motors F7 whatever it hears: free until it arrives, then pinned there. The
        // expected share comes from the event log (a separate path: the collision event's
        // T-state), within one quantum.
        let dir = std::env::temp_dir().join(format!("robo80-testing-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("ahead.dwarf"), "mode 0 \"ahead\"\nany any F7 F7\n").unwrap();
        let table = dir.join("ahead.dwarf").display().to_string();
        let scenario = |mode: u8| {
            let toml = format!(
                "seed = 1\nduration_s = 2.0\n[[arena]]\nshape = \"ellipse\"\nx_mm = 0.0\ny_mm = 0.0\nsemi_x_mm = 900.0\nsemi_y_mm = 650.0\n[[robot]]\nkind = \"dwarf\"\nrom = {table:?}\nmode = {mode}\nx_mm = 600.0\ny_mm = 0.0\nheading_deg = 0.0\narena = 0\n"
            );
            Scenario::parse(&toml, "t.toml").unwrap()
        };
        let until = Tstates::from_ms(2000);
        let mut sim = Sim::new(&scenario(0), SimOptions::default()).unwrap();
        let share = run_counting_contact(&mut sim, until, 0);
        let hits: Vec<_> = sim.events.iter().filter(|e| e.what.starts_with("collision")).collect();
        assert_eq!(hits.len(), 1, "one contact, held: {hits:?}");
        let t_hit = hits[0].t.0 as f64;
        let expected = 1.0 - t_hit / until.0 as f64;
        assert!((share - expected).abs() < 0.002, "{share} against {expected}");
        // Mode 1 of the same table is undefined (all zero: both motors stopped): never.
        let mut sim = Sim::new(&scenario(1), SimOptions::default()).unwrap();
        assert_eq!(run_counting_contact(&mut sim, until, 0), 0.0);
        // No robot 5: nothing in contact.
        assert_eq!(run_counting_contact(&mut sim, Tstates::from_ms(2100), 5), 0.0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
