//! `robo80 bench --world`: how the world's cost grows with the robots in one arena. Seven
//! Dwarfs (no CPU: what is left is the world and the sonar) on a lattice in a 20 x 20 m box,
//! 10, 100 and 1,000 of them, each run through the robot grid and (up to 100 robots, where it
//! takes seconds, not minutes) through the all-pairs reference path, in the same run: wall
//! time per robot-second, its growth against the 10-robot figure, and the grid's gain.

use super::report::say_line;
use robo80_emu::scenario::{RobotSpec, Scenario, ScenarioBuilder};
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::world::{Arena, ArenaShape, DVec2, Pose};
use robo80_emu::Tstates;
use std::process::ExitCode;
use std::time::Instant;

/// The arena's side (mm): the 20 m.
const SIDE_MM: f64 = 20_000.0;

/// `n` Dwarfs in avoid mode on a square lattice filling the 20 m box, headings spread.
pub fn crowd(n: usize) -> Result<Scenario, String> {
    let per_row = (n as f64).sqrt().ceil().max(1.0) as usize;
    let pitch = SIDE_MM / per_row as f64;
    let mut b = ScenarioBuilder::new(format!("bench-world-{n}")).seed(14).arena(Arena {
        shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::splat(SIDE_MM) },
        wall_height_mm: 120.0,
    });
    for i in 0..n {
        let (col, row) = ((i % per_row) as f64, (i / per_row) as f64);
        let pose = Pose::from_degrees(
            -SIDE_MM / 2.0 + pitch * (col + 0.5),
            -SIDE_MM / 2.0 + pitch * (row + 0.5),
            (i * 137 % 360) as f64,
        );
        b = b.robot(RobotSpec::dwarf(pose, 0));
    }
    b.build().map_err(|e| e.to_string())
}

/// Wall seconds for `seconds` of robot time of `sc`, through the grid or all pairs.
fn time_world(sc: &Scenario, seconds: f64, all_pairs: bool) -> Result<f64, String> {
    let mut sim = Sim::new(sc, SimOptions::default()).map_err(|e| e.to_string())?;
    sim.set_all_pairs(all_pairs);
    let until = Tstates((seconds * robo80_emu::time::CPU_CLOCK_HZ as f64) as u64);
    let t0 = Instant::now();
    sim.run_until(until, |_| {});
    Ok(t0.elapsed().as_secs_f64())
}

pub fn run(seconds: f64) -> ExitCode {
    say_line(&format!(
        "robo80 bench --world: Seven Dwarfs in a 20 m x 20 m box, {seconds} s of robot time each"
    ));
    say_line(&format!(
        "{:>6} {:<10} {:>9} {:>14} {:>11} {:>12}",
        "robots", "path", "wall_s", "ms/robot_s", "vs_10", "grid_gain"
    ));
    let mut base = None;
    for n in [10usize, 100, 1000] {
        let sc = match crowd(n) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("robo80 bench --world: {e}");
                return ExitCode::FAILURE;
            }
        };
        let mut grid_per = None;
        let paths: &[bool] = if n <= 100 { &[false, true] } else { &[false] };
        for &all_pairs in paths {
            let wall = match time_world(&sc, seconds, all_pairs) {
                Ok(w) => w,
                Err(e) => {
                    eprintln!("robo80 bench --world: {e}");
                    return ExitCode::FAILURE;
                }
            };
            let per = wall * 1000.0 / (n as f64 * seconds);
            let b = *base.get_or_insert(per);
            let gain = match (all_pairs, grid_per) {
                (true, Some(g)) => format!("{:.2}x", per / g),
                _ => "-".to_string(),
            };
            if !all_pairs {
                grid_per = Some(per);
            }
            say_line(&format!(
                "{n:>6} {:<10} {wall:>9.3} {per:>14.3} {:>10.2}x {gain:>12}",
                if all_pairs { "all-pairs" } else { "grid" },
                per / b
            ));
        }
    }
    say_line("vs_10: time per robot-second against the 10-robot grid run (1.0 = linear)");
    say_line("grid_gain: the all-pairs reference path's time over the grid's, same robots");
    ExitCode::SUCCESS
}
