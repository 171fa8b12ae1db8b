//! `robo80 run`: the main job.
//!
//! Until the boards and the world are coupled into a simulation, this says what the run will do
//! and runs the CPU self-check, so a fresh clone's `cargo run --release` proves the core.

use std::process::ExitCode;

#[derive(Debug, Default, clap::Args)]
pub struct RunArgs {}

pub fn run(_args: RunArgs) -> ExitCode {
    println!("robo80 run: the paper's set-up — two learning robots, each in its own elliptical");
    println!("arena (4.9 m circumference), learning obstacle avoidance and sharing experiences");
    println!("over the infrared link. The simulation is being assembled; for now, the CPU:");
    match robo80_emu::selfcheck::run() {
        Ok(report) => {
            println!("{report}");
            if report.passed() {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
