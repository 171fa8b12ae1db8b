//! robo80: the command line.
//!
//! `robo80` with no subcommand is `robo80 run`: the main job on the embedded default scenario.

mod cli;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// mimalloc, not the system's malloc: a simulation makes and drops a few small vectors every
/// quantum (the world step, the near field, the robots' runs), and glibc's malloc and free
/// were about a tenth of the default run's host instructions. The allocator decides no
/// result: nothing iterates by address.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "robo80",
    version,
    about = "Cycle-exact emulator of the Kelly & Keating (1998) learning robots",
    long_about = "Cycle-exact emulator of the Kelly & Keating (1998) learning robots: Z80 \
boards with sonar, motors and an infrared link, driving in walled arenas.\n\n\
`robo80` alone runs the paper's set-up (two learning robots, each in its own elliptical \
arena, 300 s of robot time), prints a summary and writes a results folder \
(robo80-results/run-NNN: poses.csv, events.csv, summary.md, paths.svg). A run is a pure \
function of its scenario and seed: the same inputs give the same folder, byte for byte.",
    after_help = "Examples:\n  \
robo80                                    the paper's two robots for 300 s\n  \
robo80 run --seconds 60 --seed 3          a minute, another seed\n  \
robo80 run --scenario my.toml --out r1    your own arena (keys: docs/scenarios.md)\n  \
robo80 dwarfs --mode 2                    a Seven Dwarf following the wall\n  \
robo80 asm prog.asm -o prog.bin           assemble Z80 source\n  \
robo80 trace prog.asm --ms 50             every port access of a ROM, with its T-state\n\n\
Docs: README.md, docs/tutorial.md (a first ROM), docs/scenarios.md (scenario files), \
docs/hardware.md (memory and port maps)."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (the default: the paper's two learning robots in their arenas).
    Run(cli::run::RunArgs),
    /// Run a Seven Dwarf in the paper's arena.
    Dwarfs(cli::dwarfs::DwarfsArgs),
    /// Measure the simulation's real-time factor (idle, busy, Dwarf, default scenario).
    Bench(cli::bench::BenchArgs),
    /// Run a ROM on the learning robot's board and show every port access with its T-state.
    Trace(cli::trace::TraceArgs),
    /// Debug one learning robot of a running scenario (a prompt, or --script FILE).
    Debug(cli::debug::DebugArgs),
    /// Run a CP/M program (.COM) on the Z80 core, e.g. ZEXDOC or ZEXALL.
    Cpm(cli::cpm::CpmArgs),
    /// Assemble Z80 source into a ROM image (with listing and symbols on request).
    Asm(cli::asm::AsmArgs),
    /// Disassemble a ROM image.
    Disasm(cli::disasm::DisasmArgs),
    /// The paper's experiments (fitness against time, learning rates, findings), sharing
    /// among more robots, shards and their merge.
    Experiment(cli::experiment::ExperimentArgs),
    /// What would each sonar set latch here? A flat wall, a scenario pose, a sweep, a survey.
    Sonar(cli::sonar::SonarArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        None => cli::run::run(cli::run::RunArgs::default()),
        Some(Command::Run(args)) => cli::run::run(args),
        Some(Command::Dwarfs(args)) => cli::dwarfs::run(args),
        Some(Command::Bench(args)) => cli::bench::run(args),
        Some(Command::Trace(args)) => cli::trace::run(args),
        Some(Command::Cpm(args)) => cli::cpm::run(args),
        Some(Command::Debug(args)) => cli::debug::run(args),
        Some(Command::Asm(args)) => cli::asm::run(args),
        Some(Command::Disasm(args)) => cli::disasm::run(args),
        Some(Command::Experiment(args)) => cli::experiment::run(args),
        Some(Command::Sonar(args)) => cli::sonar::run(args),
    }
}
