//! `robo80 bench --world`: how the world's cost grows with the robots in one arena.
//!
//! Robots on a square lattice of 2 m pitch (one per 4 m^2, the 100 robots in 20 m),
//! the square box growing with them (6.3 m at 10, 20 m at 100, 63 m at 1,000), so each robot
//! meets about as many others whatever the crowd: what is linear stays flat per robot-second.
//! Two kinds: Seven Dwarfs (no CPU, no infrared: what is left is the world, the sonar and the
//! contacts) and learning robots (Z80, sonar and the infrared links, dual learning; carriers
//! reused, robot i on channel i mod 5; timed after 2 s untimed, when they have begun to send
//! packets). Each crowd runs through the robot grid and (up to 100
//! robots, where it takes seconds, not minutes) through the all-pairs reference path, in the
//! same run. Printed: wall and CPU time (this thread's, from the kernel: the machine is
//! shared, so CPU time is the steadier figure), CPU ms per robot-second, its growth against
//! the 10-robot grid run of the same kind, the grid's gain, and the share of infrared links
//! that carried any bit while timed (the rest were out of the receivers' range,
//! `world::infrared`, blocked by a robot in between, or their transmitter was silent).

use super::report::say_line;
use robo80_emu::scenario::{RobotKind, RobotSpec, Scenario, ScenarioBuilder};
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::world::{Arena, ArenaShape, DVec2, Pose};
use robo80_emu::Tstates;
use std::process::ExitCode;
use std::time::Instant;

/// Lattice pitch (mm): one robot per 4 m^2.
const PITCH_MM: f64 = 2_000.0;

/// The crowds benched.
const CROWDS: [usize; 3] = [10, 100, 1000];

/// Largest crowd also run all-pairs (1,000 all-pairs takes minutes).
const ALL_PAIRS_MAX: usize = 100;

/// `n` robots of `kind` on the lattice in a box of `ceil(sqrt n)` pitches a side, headings
/// spread. Learning robots run the builtin learner in dual mode (4: transmit and apply).
pub fn crowd(kind: RobotKind, n: usize) -> Result<Scenario, String> {
    let per_row = (n as f64).sqrt().ceil().max(1.0) as usize;
    let side_mm = PITCH_MM * per_row as f64;
    let arena = Arena {
        shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::splat(side_mm) },
        wall_height_mm: 120.0,
    };
    let pose = |i: usize| {
        let (col, row) = ((i % per_row) as f64, (i / per_row) as f64);
        Pose::from_degrees(
            -side_mm / 2.0 + PITCH_MM * (col + 0.5),
            -side_mm / 2.0 + PITCH_MM * (row + 0.5),
            (i * 137 % 360) as f64,
        )
    };
    let b = ScenarioBuilder::new(format!("bench-world-{n}")).seed(14).arena(arena);
    match kind {
        RobotKind::Dwarf => (0..n)
            .fold(b, |b, i| b.robot(RobotSpec::dwarf(pose(i), 0)))
            .build()
            .map_err(|e| e.to_string()),
        RobotKind::Learning => {
            // The builder gives each learning robot its own carrier (the paper's five); a
            // crowd reuses them, which only the range of the links makes workable, so the
            // robots are added past the builder (the simulation takes any channel 0..4).
            let learner =
                |i: usize| RobotSpec { mode: 4, ..RobotSpec::learning(pose(i), 0, (i % 5) as u8) };
            let mut sc = b.robot(learner(0)).build().map_err(|e| e.to_string())?;
            sc.robots.extend((1..n).map(learner));
            Ok(sc)
        }
    }
}

/// This thread's CPU time (s) from `/proc/thread-self/schedstat` (ns on the CPU), if there.
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

/// One timed run.
struct Timing {
    wall_s: f64,
    cpu_s: Option<f64>,
    /// Links that carried at least one bit in the timed part, and all links (one per
    /// direction between two learning robots, made or not: [`Sim::link`]).
    links_heard: usize,
    links: usize,
}

/// Robot time run before the clock starts (s), per kind: a learner sends its first packet
/// about 2 s in (six records of 200 ms actions after its boot), then one every 1.2 s.
fn warm_up_s(kind: RobotKind) -> f64 {
    match kind {
        RobotKind::Learning => 2.0,
        RobotKind::Dwarf => 0.0,
    }
}

/// `seconds` of robot time of `sc` after its warm-up, through the grid or all pairs.
fn time_world(
    sc: &Scenario,
    kind: RobotKind,
    seconds: f64,
    all_pairs: bool,
) -> Result<Timing, String> {
    let mut sim = Sim::new(sc, SimOptions::default()).map_err(|e| e.to_string())?;
    sim.set_all_pairs(all_pairs);
    let t = |s: f64| Tstates((s * robo80_emu::time::CPU_CLOCK_HZ as f64) as u64);
    sim.run_until(t(warm_up_s(kind)), |_| {});
    let sent_before: Vec<u64> = sim.links.iter().map(|l| l.bits_sent).collect();
    let (t0, c0) = (Instant::now(), thread_cpu_s());
    sim.run_until(t(warm_up_s(kind) + seconds), |_| {});
    let cpu_s = thread_cpu_s().zip(c0).map(|(b, a)| b - a);
    Ok(Timing {
        wall_s: t0.elapsed().as_secs_f64(),
        cpu_s,
        // Links are made as they are first heard: one made while timed had sent nothing before.
        links_heard: sim
            .links
            .iter()
            .enumerate()
            .filter(|&(k, l)| l.bits_sent > sent_before.get(k).copied().unwrap_or(0))
            .count(),
        links: {
            let learners = sc.robots.iter().filter(|r| r.kind == RobotKind::Learning).count();
            learners * learners.saturating_sub(1)
        },
    })
}

pub fn run(seconds: f64) -> ExitCode {
    say_line(&format!(
        "robo80 bench --world: {seconds} s of robot time per row (learners after 2 s untimed: \
         their first packets), one thread; robots on a 2 m lattice, the box growing with them \
         (6.3 m at 10, 20 m at 100, 63 m at 1,000)"
    ));
    say_line(&format!(
        "{:<8} {:>6} {:<10} {:>8} {:>8} {:>13} {:>8} {:>10} {:>12}",
        "kind",
        "robots",
        "path",
        "wall_s",
        "cpu_s",
        "ms/robot_s",
        "vs_10",
        "grid_gain",
        "links_heard"
    ));
    for kind in [RobotKind::Dwarf, RobotKind::Learning] {
        let mut base = None;
        for n in CROWDS {
            let sc = match crowd(kind, n) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("robo80 bench --world: {e}");
                    return ExitCode::FAILURE;
                }
            };
            let mut grid_per = None;
            let paths: &[bool] = if n <= ALL_PAIRS_MAX { &[false, true] } else { &[false] };
            for &all_pairs in paths {
                let t = match time_world(&sc, kind, seconds, all_pairs) {
                    Ok(t) => t,
                    Err(e) => {
                        eprintln!("robo80 bench --world: {e}");
                        return ExitCode::FAILURE;
                    }
                };
                // CPU time where the kernel tells it, else wall time.
                let used = t.cpu_s.unwrap_or(t.wall_s);
                let per = used * 1000.0 / (n as f64 * seconds);
                let b = *base.get_or_insert(per);
                let gain = match (all_pairs, grid_per) {
                    (true, Some(g)) => format!("{:.2}x", per / g),
                    _ => "-".to_string(),
                };
                if !all_pairs {
                    grid_per = Some(per);
                }
                let heard = if t.links == 0 {
                    "-".to_string()
                } else {
                    format!("{:.1}%", 100.0 * t.links_heard as f64 / t.links as f64)
                };
                say_line(&format!(
                    "{:<8} {n:>6} {:<10} {:>8.3} {:>8} {per:>13.3} {:>7.2}x {gain:>10} {heard:>12}",
                    if kind == RobotKind::Dwarf { "dwarf" } else { "learner" },
                    if all_pairs { "all-pairs" } else { "grid" },
                    t.wall_s,
                    t.cpu_s.map_or("-".to_string(), |c| format!("{c:.3}")),
                    per / b
                ));
            }
        }
    }
    say_line("ms/robot_s: CPU (else wall) ms per robot-second of robot time");
    say_line("vs_10: that against the 10-robot grid run of the same kind (1.0 = linear)");
    say_line("grid_gain: the all-pairs reference path's time over the grid's, same robots");
    say_line("links_heard: infrared links that carried any bit while timed (the others were out of range, blocked or idle)");
    ExitCode::SUCCESS
}
