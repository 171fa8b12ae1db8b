//! Snapshots: the whole simulation (CPUs, devices, bits in flight, world, random streams,
//! logs) saved to a versioned file and restored, so that running T1 + T2 equals running T1,
//! saving, loading and running T2, bit for bit.
//!
//! The file is a contract, documented field by field in `docs/snapshots.md` (checked against
//! the code by `tests/snapshot_doc.rs`): JSON (floats written so that they read back to the
//! same bits) of the [`schema`] types, an object `{"format": "robo80-snapshot", "version": 2,
//! "sim": {...}}`. The schema is not the internal state: [`convert`] maps one to the other, so
//! renaming an internal field never changes the file. A golden snapshot
//! (`emu/tests/golden/`) must still load and continue exactly as a fresh run does.
//!
//! A loaded snapshot is untrusted input: its size is bounded ([`crate::limits::SNAPSHOT`]),
//! every index, length, clock and geometry is checked, and a refusal names the field by its
//! path in the file (`sim.robots[0].board.learning.ram: ...`). A file of another format or
//! version is refused with an error that says which, never half-loaded.

mod bounds;
pub mod convert;
pub mod schema;

use crate::board::memory::{RAM_SIZE, ROM_SIZE};
use crate::board::{LearningRobot, SevenDwarf};
use crate::scenario::RobotKind;
use crate::sim::{Machine, Sim, IR_LOG_BITS, QUANTUM_T};
use crate::time::Tstates;
use crate::world::{GilbertElliott, Target, World};
use schema::{BoardState, SimState, SnapshotFile};
use serde::Deserialize;
use std::path::Path;

/// The `format` field of every snapshot.
pub const FORMAT: &str = "robo80-snapshot";

/// The schema version this build writes and reads.
///
/// **Bump rule.** Bump it (and say so in `docs/snapshots.md`) for any change that makes a file
/// written by one build mean something else to, or fail to load in, the other: a field of
/// [`schema`] or [`robo80_peripherals::state`] added, removed, renamed or retyped; a unit or a
/// meaning changed; an enum variant added or removed. No bump for a change of the internal
/// types alone (only [`convert`] changes), nor for a change of the emulation that leaves the
/// file's meaning alone (then the golden snapshot is made again, see `docs/snapshots.md`).
/// Older versions are not migrated: a file of any other version is refused with an error
/// naming the version found and the one supported ([`SnapshotError::Version`]); snapshots
/// are for resuming runs of the same build, the scenario and seed make any run again.
///
/// History: 1 = serde of the internal types (up to December 2026); 2 = this schema; 3 = a
/// ping in flight names its set, the sonar keeps its listening set's noise at the ping's start
/// (cross-talk heard while listening); 4 = a Dwarf's sonar keeps its clock (power-on phase,
/// crystal error); 5 = links are made when first heard: `link_loss` (the process each starts
/// from) and only the links not as they start; 6 = a robot's body keeps its own velocity and
/// its tyres' sliding (docs/hardware.md, "Equal grip").
pub const VERSION: u32 = 6;

#[derive(Deserialize)]
struct Header {
    format: String,
    version: u32,
}

/// A snapshot that cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    #[error("{path}: {err}")]
    Io { path: String, err: std::io::Error },
    #[error("not a robo80 snapshot ({0})")]
    NotASnapshot(String),
    #[error(
        "snapshot version {found}, this robo80 reads version {VERSION} only (no migration: \
         make the run again from its scenario and seed)"
    )]
    Version { found: u32 },
    #[error("damaged snapshot: {0}")]
    Damaged(String),
    /// Well-formed JSON holding something the simulation cannot run: `path: reason`.
    #[error("impossible snapshot: {0}")]
    Invalid(String),
}

/// The simulation as a snapshot file's schema.
pub fn to_file(sim: &Sim) -> SnapshotFile {
    SnapshotFile { format: FORMAT.into(), version: VERSION, sim: convert::sim_state(sim) }
}

/// The simulation as snapshot bytes.
pub fn to_bytes(sim: &Sim) -> Vec<u8> {
    // Serialising plain data into memory cannot fail.
    serde_json::to_vec(&to_file(sim)).unwrap_or_default()
}

/// A simulation from snapshot bytes.
pub fn from_bytes(bytes: &[u8]) -> Result<Sim, SnapshotError> {
    let header: Header =
        serde_json::from_slice(bytes).map_err(|e| SnapshotError::NotASnapshot(e.to_string()))?;
    if header.format != FORMAT {
        return Err(SnapshotError::NotASnapshot(format!("format `{}`", header.format)));
    }
    if header.version != VERSION {
        return Err(SnapshotError::Version { found: header.version });
    }
    // A value of the wrong type or range is named by its path in the file.
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let file: SnapshotFile = serde_path_to_error::deserialize(&mut de)
        .map_err(|e| SnapshotError::Damaged(format!("{}: {}", e.path(), e.inner())))?;
    check_device_clocks(&file.sim).map_err(SnapshotError::Invalid)?;
    bounds::check(&file.sim).map_err(SnapshotError::Invalid)?;
    let sim = convert::sim(&file.sim).map_err(SnapshotError::Invalid)?;
    check(&sim).map_err(SnapshotError::Invalid)?;
    Ok(sim)
}

/// Device clocks: every device's `now_t` at most [`MAX_CLOCK_LEAD_T`] past `sim.now_t`, and a
/// Dwarf's sonar cycle count no further than its clock allows. A clock in the far future
/// would make a device catch up forever.
fn check_device_clocks(s: &SimState) -> Result<(), String> {
    let limit = s.now_t.saturating_add(MAX_CLOCK_LEAD_T);
    let late = |at: String, t: u64| {
        if t > limit {
            Err(format!("{at}: {t} is beyond sim.now_t + {MAX_CLOCK_LEAD_T} T-states"))
        } else {
            Ok(())
        }
    };
    for (i, r) in s.robots.iter().enumerate() {
        match &r.board {
            BoardState::Learning(l) => {
                let at = format!("sim.robots[{i}].board.learning");
                late(format!("{at}.timer.now_t"), l.timer.now_t)?;
                late(format!("{at}.sonar.now_t"), l.sonar.now_t)?;
                late(format!("{at}.ir.now_t"), l.ir.now_t)?;
                for (k, c) in l.motors.channels.iter().enumerate() {
                    late(format!("{at}.motors.channels[{k}].now_t"), c.now_t)?;
                }
            }
            BoardState::Dwarf(d) => {
                let at = format!("sim.robots[{i}].board.dwarf");
                late(format!("{at}.sonar.now_t"), d.sonar.now_t)?;
                late(format!("{at}.left.channel.now_t"), d.left.channel.now_t)?;
                late(format!("{at}.right.channel.now_t"), d.right.channel.now_t)?;
                let clock = robo80_peripherals::dwarf::DwarfClock {
                    phase_t: d.sonar.clock.phase_t,
                    crystal_ppb: d.sonar.clock.crystal_ppb,
                };
                clock.check().map_err(|(field, why)| format!("{at}.sonar.clock.{field}: {why}"))?;
                let cycles = clock.last_latch_by(Tstates(limit)).unwrap_or(0) + 2;
                if d.sonar.cycle > cycles {
                    return Err(format!(
                        "{at}.sonar.cycle: {} is beyond sim.now_t + {MAX_CLOCK_LEAD_T} T-states",
                        d.sonar.cycle
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Writes a snapshot to `path` (through a temporary file, so a failed write leaves no half
/// file under that name).
pub fn save(sim: &Sim, path: &Path) -> Result<(), SnapshotError> {
    let io = |err| SnapshotError::Io { path: path.display().to_string(), err };
    let tmp = path.with_extension("snapshot-partial");
    std::fs::write(&tmp, to_bytes(sim)).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Reads a snapshot from `path`.
pub fn load(path: &Path) -> Result<Sim, SnapshotError> {
    let bytes = crate::limits::read(path, crate::limits::SNAPSHOT)
        .map_err(|err| SnapshotError::Io { path: path.display().to_string(), err })?;
    from_bytes(&bytes)
}

// ---- validation: a snapshot is untrusted input ---------------------------------------------

/// The longest simulated time a snapshot may hold: [`crate::scenario::MAX_DURATION_S`] of
/// robot time, twice over (a run resumed to its limit and then some).
const MAX_NOW_T: u64 = 2 * crate::scenario::MAX_DURATION_S as u64 * crate::time::CPU_CLOCK_HZ;
/// A board's clock is within a quantum or so of the simulation's (a Z80 instruction may
/// straddle the quantum's end), never farther than this.
const MAX_CLOCK_LEAD_T: u64 = 4 * QUANTUM_T;
/// Sonar rays per echo profile and LEDs/photodiodes per ring: far above any sensible model,
/// far below an allocation that could fail.
const MAX_RAYS: usize = 4096;
const MAX_RING: usize = 256;
/// Sonar pings one robot can have in flight (three sets, a ping lives about 9 ms): generous.
const MAX_PINGS_PER_ROBOT: usize = 64;
/// Threads a snapshot may ask for (the run's `--threads` replaces it anyway).
const MAX_THREADS: usize = 1024;

/// The first thing wrong with a deserialised simulation, as `path: reason`.
fn check(sim: &Sim) -> Result<(), String> {
    let n = sim.robots.len();
    let fail = |path: String, why: String| Err(format!("{path}: {why}"));
    if n == 0 {
        return fail("sim.robots".into(), "no robots".into());
    }
    if sim.now.0 > MAX_NOW_T {
        return fail(
            "sim.now_t".into(),
            format!("{} T-states is beyond the limit of {MAX_NOW_T}", sim.now.0),
        );
    }
    if sim.world.robots.len() != n {
        return fail(
            "sim.world.bodies".into(),
            format!("{} bodies for {n} robots in sim.robots", sim.world.robots.len()),
        );
    }
    check_world(&sim.world)?;
    for (i, r) in sim.robots.iter().enumerate() {
        let at = format!("sim.robots[{i}]");
        let (kind, sets) = match &r.machine {
            Machine::Learning(m) => {
                check_learner(m, sim.now, &format!("{at}.board.learning"))?;
                (RobotKind::Learning, 3)
            }
            Machine::Dwarf(d) => {
                check_dwarf(d, sim.now, &format!("{at}.board.dwarf"))?;
                (RobotKind::Dwarf, 2)
            }
        };
        if sim.world.robots[i].chassis != kind.chassis() {
            return fail(
                format!("sim.world.bodies[{i}].chassis"),
                format!("not the {kind:?} robot's chassis ({:?})", kind.chassis()),
            );
        }
        if r.transducers.len() != sets {
            return fail(
                format!("{at}.transducers"),
                format!("{} transducers, a {kind:?} robot has {sets}", r.transducers.len()),
            );
        }
        for (k, t) in r.transducers.iter().enumerate() {
            let ok = t.position_mm.is_finite()
                && t.position_mm.length() <= 1000.0
                && t.angle_rad.is_finite()
                && t.beam_width_deg > 0.0
                && t.beam_width_deg <= 360.0;
            if !ok {
                return fail(
                    format!("{at}.transducers[{k}]"),
                    "expected a position within 1 m of the axle, a finite angle and a beam of 0 to 360 degrees".into(),
                );
            }
        }
        if r.ir_tx_log.len() > IR_LOG_BITS {
            return fail(
                format!("{at}.ir_tx_log"),
                format!("{} bits, at most {IR_LOG_BITS} are kept", r.ir_tx_log.len()),
            );
        }
    }
    for (i, l) in sim.links.iter().enumerate() {
        for (end, v) in [("tx", l.tx), ("rx", l.rx)] {
            if v >= n {
                return fail(
                    format!("sim.links[{i}].{end}"),
                    format!("robot {v} does not exist ({n} robots)"),
                );
            }
            if sim.robots[v].kind != RobotKind::Learning {
                return fail(
                    format!("sim.links[{i}].{end}"),
                    format!("robot {v} has no infrared modem"),
                );
            }
        }
        if l.tx == l.rx {
            return fail(format!("sim.links[{i}].rx"), "a link from a robot to itself".into());
        }
        check_loss(&l.loss, &format!("sim.links[{i}]"))?;
    }
    check_loss(&sim.link_loss, "sim.link_loss")?;
    for (list, pings) in [("pings", &sim.pings), ("new_pings", &sim.new_pings)] {
        if pings.len() > MAX_PINGS_PER_ROBOT * n {
            return fail(
                format!("sim.{list}"),
                format!("{} pings in flight for {n} robots", pings.len()),
            );
        }
        for (k, p) in pings.iter().enumerate() {
            let ok = p.robot < n
                && p.t0 <= sim.now.0 + MAX_CLOCK_LEAD_T
                && p.origin.is_finite()
                && p.origin.x.abs() <= crate::scenario::MAX_COORD_MM
                && p.origin.y.abs() <= crate::scenario::MAX_COORD_MM
                && p.axis_rad.is_finite()
                && p.beam_width_deg > 0.0
                && p.beam_width_deg <= 360.0;
            if !ok {
                return fail(
                    format!("sim.{list}[{k}]"),
                    "expected an existing robot, a time not after sim.now_t, a place in the world and a beam of 0 to 360 degrees".into(),
                );
            }
        }
    }
    for (i, e) in sim.events.iter().enumerate() {
        if e.robot >= n {
            return fail(
                format!("sim.events[{i}].robot"),
                format!("robot {} does not exist", e.robot),
            );
        }
    }
    for (i, p) in sim.poses.iter().enumerate() {
        if p.robot >= n {
            return fail(
                format!("sim.poses[{i}].robot"),
                format!("robot {} does not exist", p.robot),
            );
        }
    }
    let s = &sim.sonar_params;
    if !(1..=MAX_RAYS).contains(&s.rays) {
        return fail(
            "sim.sonar_model.rays".into(),
            format!("{} rays, expected 1 to {MAX_RAYS}", s.rays),
        );
    }
    let sonar_floats = [
        ("absorption_db_per_m", s.absorption_db_per_m),
        ("diffuse_cell_mm", s.diffuse_cell_mm),
        ("min_amplitude", s.min_amplitude),
        ("max_range_mm", s.max_range_mm),
    ];
    for (name, v) in sonar_floats {
        if !(v.is_finite() && (0.0..=1e6).contains(&v)) {
            return fail(
                format!("sim.sonar_model.{name}"),
                format!("{v} is not a finite number from 0 to 1e6"),
            );
        }
    }
    let p = &sim.ir_params;
    for (name, v) in [("led_count", p.led_count), ("photodiode_count", p.photodiode_count)] {
        if !(1..=MAX_RING).contains(&v) {
            return fail(
                format!("sim.infrared_model.{name}"),
                format!("{v}, expected 1 to {MAX_RING}"),
            );
        }
    }
    let ir_floats = [
        ("led_half_power_full_angle_deg", p.led_half_power_full_angle_deg),
        ("led_intensity_w_sr", p.led_intensity_w_sr),
        ("led_height_mm", p.led_height_mm),
        ("photodiode_half_power_full_angle_deg", p.photodiode_half_power_full_angle_deg),
        ("photodiode_area_mm2", p.photodiode_area_mm2),
        ("responsivity_a_w", p.responsivity_a_w),
        ("photodiode_height_mm", p.photodiode_height_mm),
        ("noise_a_rt_hz", p.noise_a_rt_hz),
        ("bit_rate_hz", p.bit_rate_hz),
    ];
    for (name, v) in ir_floats {
        if !(v.is_finite() && v > 0.0 && v <= 1e6) {
            return fail(
                format!("sim.infrared_model.{name}"),
                format!("{v} is not a positive number up to 1e6"),
            );
        }
    }
    if !(1..=MAX_THREADS).contains(&sim.options.threads) {
        return fail(
            "sim.threads".into(),
            format!("{}, expected 1 to {MAX_THREADS}", sim.options.threads),
        );
    }
    let period = sim.options.record_period_t;
    if !(QUANTUM_T..=MAX_NOW_T).contains(&period) {
        return fail(
            "sim.record_period_t".into(),
            format!("{period} T-states, expected {QUANTUM_T} (one quantum) to {MAX_NOW_T}"),
        );
    }
    if sim.next_record_t > sim.now.0 + period {
        return fail(
            "sim.next_record_t".into(),
            "more than one record period ahead of sim.now_t".into(),
        );
    }
    Ok(())
}

/// Arenas, obstacles and bodies, by the scenario loader's rules.
fn check_world(w: &World) -> Result<(), String> {
    if w.arenas.is_empty() {
        return Err("sim.world.arenas: no arenas".into());
    }
    for (i, a) in w.arenas.iter().enumerate() {
        if let Some(why) = crate::scenario::arena_problem(a) {
            return Err(format!("sim.world.arenas[{i}]: {why}"));
        }
    }
    for (i, o) in w.obstacles.iter().enumerate() {
        if let Some(why) = crate::scenario::obstacle_problem(o) {
            return Err(format!("sim.world.obstacles[{i}]: {why}"));
        }
    }
    for (i, b) in w.robots.iter().enumerate() {
        let at = format!("sim.world.bodies[{i}]");
        if b.arena >= w.arenas.len() {
            return Err(format!(
                "{at}.arena: arena {} does not exist ({} arenas)",
                b.arena,
                w.arenas.len()
            ));
        }
        let c = &b.chassis;
        for (name, v) in [
            ("wheel_base_mm", c.wheel_base_mm),
            ("wheel_diameter_mm", c.wheel_diameter_mm),
            ("width_mm", c.width_mm),
            ("height_mm", c.height_mm),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 10_000.0) {
                return Err(format!(
                    "{at}.chassis.{name}: {v} is not a positive length up to 10 m"
                ));
            }
        }
        if !(c.back_x_mm.is_finite() && c.front_x_mm.is_finite() && c.back_x_mm < c.front_x_mm) {
            return Err(format!("{at}.chassis: back_x_mm must lie behind front_x_mm"));
        }
        let p = b.pose;
        let bound = crate::scenario::MAX_COORD_MM;
        if !(p.x_mm.abs() <= bound && p.y_mm.abs() <= bound && p.heading_rad.abs() <= 1e6) {
            return Err(format!(
                "{at}.x_mm, y_mm, heading_rad: expected coordinates within {bound} mm and a finite heading"
            ));
        }
        let things = w.arenas.len() + w.obstacles.len() + w.robots.len();
        if b.touching.len() > things {
            return Err(format!(
                "{at}.touching: {} contacts among {things} things",
                b.touching.len()
            ));
        }
        for (k, t) in b.touching.iter().enumerate() {
            let ok = match *t {
                Target::Wall(a) => a < w.arenas.len(),
                Target::Obstacle(o) => o < w.obstacles.len(),
                Target::Robot(r) => r < w.robots.len() && r != i,
            };
            if !ok {
                return Err(format!("{at}.touching[{k}]: {t:?} does not exist"));
            }
        }
        if !(b.distance_mm.is_finite() && b.distance_mm >= 0.0) {
            return Err(format!("{at}.distance_mm: {} is not a distance", b.distance_mm));
        }
        if !w.arenas[b.arena].contains_obb(&b.footprint()) {
            return Err(format!(
                "{at}.x_mm, y_mm: the robot's footprint crosses the wall of arena {}",
                b.arena
            ));
        }
    }
    Ok(())
}

fn check_loss(g: &GilbertElliott, at: &str) -> Result<(), String> {
    for (name, v) in [
        ("p_good_to_bad", g.p_good_to_bad),
        ("p_bad_to_good", g.p_bad_to_good),
        ("error_in_bad", g.error_in_bad),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(format!("{at}.{name}: {v} is not a probability"));
        }
    }
    Ok(())
}

fn check_clock(t: Tstates, now: Tstates, at: &str) -> Result<(), String> {
    if t.0 > now.0 + MAX_CLOCK_LEAD_T || t.0 + MAX_CLOCK_LEAD_T < now.0 {
        return Err(format!(
            "{at}: T-state {} is more than {MAX_CLOCK_LEAD_T} from sim.now_t ({})",
            t.0, now.0
        ));
    }
    Ok(())
}

fn check_learner(m: &LearningRobot, now: Tstates, at: &str) -> Result<(), String> {
    check_clock(m.cpu.t, now, &format!("{at}.cpu.t"))?;
    let (rom, ram) = m.hw.memory_sizes();
    if rom != ROM_SIZE {
        return Err(format!("{at}.rom: {rom} bytes, the board's ROM has {ROM_SIZE}"));
    }
    if ram != RAM_SIZE {
        return Err(format!("{at}.ram: {ram} bytes, the board's RAM has {RAM_SIZE}"));
    }
    m.hw.check_state().map_err(|(field, why)| format!("{at}.{field}: {why}"))
}

fn check_dwarf(d: &SevenDwarf, now: Tstates, at: &str) -> Result<(), String> {
    check_clock(d.now(), now, &format!("{at}.now_t"))?;
    d.check_state().map_err(|(field, why)| format!("{at}.{field}: {why}"))
}
