//! `robo80 dwarfs`: a Seven Dwarf in the paper's elliptical arena, running the shipped table
//! (`asm-learner/dwarfs/paper.dwarf`: sixteen modes, 0 avoid, 1 follow, 2 wall, ...) or your own
//! (`--table`), with the same summary
//! and results folder as `robo80 run`.

use super::run::{run_scenario, RunArgs};
use robo80_emu::scenario::{RobotSpec, RomSource, Scenario, ScenarioBuilder};
use robo80_emu::world::{Arena, DVec2, Pose};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct DwarfsArgs {
    /// Mode switches, 0 to 15 (0 avoid, 1 follow, 2 wall-left, 3 wall-right, 4 shy, 5 curious, ...; see paper.dwarf).
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u8).range(0..16))]
    pub mode: u8,
    /// Robot time to simulate, seconds.
    #[arg(long, default_value_t = 600.0, allow_negative_numbers = true, value_parser = super::args::run_seconds)]
    pub seconds: f64,
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Results folder (default: robo80-results/run-NNN).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite the files in an existing --out folder and an existing --html file.
    #[arg(long)]
    pub force: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Also write a replay page (see `robo80 run --html`).
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
    /// The EEPROM table: table source (*.dwarf, the format of asm-learner/dwarfs/paper.dwarf)
    /// or a 256-byte image (default: the builtin paper table).
    #[arg(long, value_name = "FILE")]
    pub table: Option<PathBuf>,
}

/// The set-up: one Dwarf in one of the paper's ellipses, starting at the centre, running
/// `table` (a file) or the builtin paper table.
pub fn scenario(
    mode: u8,
    seed: u64,
    seconds: f64,
    table: Option<&std::path::Path>,
) -> Result<Scenario, String> {
    let mut dwarf = RobotSpec { mode, ..RobotSpec::dwarf(Pose::from_degrees(0.0, 0.0, 30.0), 0) };
    if let Some(path) = table {
        dwarf.rom = RomSource::File(path.to_path_buf());
    }
    ScenarioBuilder::new(format!("dwarfs (mode {mode})"))
        .seed(seed)
        .duration_s(seconds)
        .arena(Arena::paper_ellipse(DVec2::ZERO))
        .robot(dwarf)
        .build()
        .map_err(|e| e.to_string())
}

pub fn run(args: DwarfsArgs) -> ExitCode {
    let sc = match scenario(args.mode, args.seed, args.seconds, args.table.as_deref()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("robo80 dwarfs: {e}");
            return ExitCode::FAILURE;
        }
    };
    let run_args = RunArgs {
        scenario: None,
        seconds: Some(args.seconds),
        seed: Some(args.seed),
        out: args.out,
        force: args.force,
        threads: 1,
        quiet: args.quiet,
        save_snapshot: None,
        resume: None,
        html: args.html,
    };
    match run_scenario(sc, &run_args, &format!("robo80 dwarfs (mode {})", args.mode)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("robo80 dwarfs: {e}");
            ExitCode::FAILURE
        }
    }
}
