//! `robo80 bench`: the real-time factor of the simulation, measured side by side on three
//! set-ups: one robot idle in HALT (the floor: the CPU skips to each device event), one robot
//! whose CPU never rests (every T-state emulated), and the default scenario (two robots
//! running the builtin learner). Wall times are the host's: compare the ratios of one run
//! (`vs_idle`), not figures across machines or loads.

use super::dwarfs;
use super::report::say_line;
use robo80_emu::scenario::{RobotSpec, RomSource, Scenario, ScenarioBuilder};
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::world::{Arena, DVec2, Pose};
use robo80_emu::Tstates;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Robot time per set-up, seconds (up to 3600).
    #[arg(long, default_value_t = 300.0, allow_negative_numbers = true, value_parser = super::args::bench_seconds)]
    pub seconds: f64,
    /// Instead: robo80's Z80 core against iz80 on the same programs (instructions per second,
    /// emulated MHz, the ratio), fastest of this many runs each.
    #[arg(long, value_name = "REPS")]
    pub cpu: Option<u32>,
    /// Instead: the paper's experiment protocol (3 Factors x 2 modes x --tests, two robots,
    /// --seconds each) on --jobs threads, against one default run, and where the time goes.
    #[arg(long)]
    pub experiment: bool,
    /// Tests per condition for --experiment.
    #[arg(long, default_value_t = 3)]
    pub tests: u32,
    /// Threads for --experiment (default: the available cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Instead: the default scenario with the robots' electronics on 1 and on 2 threads (the
    /// ratio is what `robo80 run --threads 2` gains or loses on this machine).
    #[arg(long)]
    pub threads: bool,
    /// Instead: 10, 100 and 1,000 Seven Dwarfs, then learning robots, one per 4 m^2 in a box
    /// growing with them, through the robot grid and the all-pairs reference, SECONDS of robot
    /// time each (default 0.5): the world's scaling.
    #[arg(long, value_name = "SECONDS", num_args = 0..=1, default_missing_value = "0.5", value_parser = super::args::bench_seconds)]
    pub world: Option<f64>,
}

fn one_robot(rom: &str) -> Result<Scenario, String> {
    let robot = RobotSpec {
        rom: RomSource::Builtin(rom.to_string()),
        ..RobotSpec::learning(Pose::from_degrees(0.0, 0.0, 0.0), 0, 0)
    };
    ScenarioBuilder::new(format!("bench-{rom}"))
        .seed(1)
        .arena(Arena::paper_ellipse(DVec2::ZERO))
        .robot(robot)
        .build()
        .map_err(|e| e.to_string())
}

/// Wall seconds to run `scenario` for `seconds` of robot time on one thread.
fn time_it(scenario: &Scenario, seconds: f64) -> Result<f64, String> {
    time_threads(scenario, seconds, 1)
}

/// Wall seconds to run `scenario` for `seconds` of robot time on `threads` threads.
fn time_threads(scenario: &Scenario, seconds: f64, threads: usize) -> Result<f64, String> {
    let options = SimOptions { threads, ..SimOptions::default() };
    let mut sim = Sim::new(scenario, options).map_err(|e| e.to_string())?;
    let until = Tstates((seconds * robo80_emu::time::CPU_CLOCK_HZ as f64) as u64);
    let t0 = Instant::now();
    sim.run_until(until, |_| {});
    Ok(t0.elapsed().as_secs_f64())
}

pub fn run(args: BenchArgs) -> ExitCode {
    if args.experiment {
        return match super::experiment::bench(args.seconds, args.tests, args.jobs) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("robo80 bench --experiment: {e}");
                ExitCode::FAILURE
            }
        };
    }
    if let Some(reps) = args.cpu {
        return cpu(reps);
    }
    if args.threads {
        return bench_threads(args.seconds);
    }
    if let Some(seconds) = args.world {
        return super::bench_world::run(seconds);
    }
    let setups: Vec<(&str, Result<Scenario, String>)> = vec![
        ("one robot idle in HALT (builtin:boot)", one_robot("boot")),
        ("one robot busy, never halting (builtin:spin)", one_robot("spin")),
        ("a Seven Dwarf, avoid mode", dwarfs::scenario(0, 7, args.seconds, None)),
        ("default scenario: two learning robots", Ok(Scenario::paper())),
    ];
    say_line(&format!("robo80 bench: {:.0} s of robot time per set-up, one thread", args.seconds));
    say_line(&format!("{:<48} {:>10} {:>14} {:>12}", "set-up", "wall_s", "real_time_x", "vs_idle"));
    let mut idle_wall = None;
    for (name, sc) in setups {
        let wall = match sc.and_then(|sc| time_it(&sc, args.seconds)) {
            Ok(w) => w,
            Err(e) => {
                eprintln!("robo80 bench: {name}: {e}");
                return ExitCode::FAILURE;
            }
        };
        let base = *idle_wall.get_or_insert(wall);
        say_line(&format!(
            "{:<48} {:>10.3} {:>14.1} {:>11.1}x",
            name,
            wall,
            args.seconds / wall,
            wall / base
        ));
    }
    say_line(
        "real_time_x: robot seconds per wall second; vs_idle: wall time over the idle robot's",
    );
    ExitCode::SUCCESS
}

/// The default scenario on 1 and 2 threads, side by side.
fn bench_threads(seconds: f64) -> ExitCode {
    let sc = Scenario::paper();
    say_line(&format!("robo80 bench --threads: default scenario, {seconds:.0} s of robot time"));
    say_line(&format!("{:<10} {:>10} {:>14} {:>12}", "threads", "wall_s", "real_time_x", "vs_1"));
    let mut one = None;
    for threads in [1, 2] {
        let wall = match time_threads(&sc, seconds, threads) {
            Ok(w) => w,
            Err(e) => {
                eprintln!("robo80 bench --threads: {e}");
                return ExitCode::FAILURE;
            }
        };
        let base = *one.get_or_insert(wall);
        say_line(&format!(
            "{threads:<10} {wall:>10.3} {:>14.1} {:>11.2}x",
            seconds / wall,
            wall / base
        ));
    }
    ExitCode::SUCCESS
}

/// robo80's core against iz80 (the `cpubench` feature brings in the z80-bench crate).
#[cfg(feature = "cpubench")]
fn cpu(reps: u32) -> ExitCode {
    match z80_bench::cpubench::compare(reps.max(1)) {
        Ok(f) => {
            super::report::say(&z80_bench::cpubench::table(&f, reps.max(1)));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("robo80 bench --cpu: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(not(feature = "cpubench"))]
fn cpu(_reps: u32) -> ExitCode {
    eprintln!(
        "robo80 bench --cpu: this robo80 was built without the `cpubench` feature; \
         run `cargo bench -p z80-bench --bench race` (or build with --features cpubench)"
    );
    ExitCode::FAILURE
}
