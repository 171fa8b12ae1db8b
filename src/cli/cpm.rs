//! `robo80 cpm FILE.COM`: run a CP/M program (ZEXDOC, ZEXALL, your own) on the Z80 core.
//!
//! The program's console output goes to stdout; then one line on stderr tells the T-states
//! executed, the host time and the emulated clock rate. Exit status: 0 when the program
//! warm-boots, 1 on an error, 2 when it halted or ran out of T-states.

use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use robo80_emu::cpm::{CpmMachine, ExitReason};

/// Run a CP/M .COM program (loaded at 0100h; BDOS functions 2 and 9 print; 0000h ends it).
#[derive(Debug, clap::Args)]
pub struct CpmArgs {
    /// The program: a CP/M .COM file.
    pub file: PathBuf,
    /// Stop after this many T-states (checked between instructions); by default the program
    /// runs until it warm-boots or halts.
    #[arg(long, value_name = "N")]
    pub max_tstates: Option<u64>,
}

pub fn run(args: CpmArgs) -> ExitCode {
    let mut machine = match CpmMachine::from_file(&args.file) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("robo80 cpm: {e}");
            return ExitCode::from(1);
        }
    };
    let stdout = io::stdout();
    let mut out = io::LineWriter::new(stdout.lock());
    let started = Instant::now();
    let result = machine.run(&mut out, args.max_tstates);
    let host_s = started.elapsed().as_secs_f64();
    drop(out);
    let run = match result {
        Ok(run) => run,
        Err(e) => {
            eprintln!("robo80 cpm: {}: {e}", args.file.display());
            return ExitCode::from(1);
        }
    };
    let mhz = if host_s > 0.0 { run.tstates.0 as f64 / host_s / 1e6 } else { f64::INFINITY };
    let _ = io::stdout().flush();
    eprintln!(
        "robo80 cpm: {} T-states, {} instructions, {host_s:.3} s host time, {mhz:.1} MHz emulated",
        run.tstates.0, run.instructions
    );
    match run.exit {
        ExitReason::WarmBoot => ExitCode::SUCCESS,
        ExitReason::Halted { pc } => {
            eprintln!("robo80 cpm: the program halted at {pc:04X}h (no interrupt can wake it)");
            ExitCode::from(2)
        }
        ExitReason::TstateLimit => {
            eprintln!(
                "robo80 cpm: stopped at the --max-tstates limit before the program warm-booted"
            );
            ExitCode::from(2)
        }
    }
}
