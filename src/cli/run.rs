//! `robo80 run`: the main job. Runs a scenario (the paper's set-up when
//! none is given) with a progress bar, prints the summary, and writes a results folder (and,
//! with `--html`, a replay page: `robo80_emu::trace::replay`, docs/replay.md).

use super::report;
use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::trace::html::replay_html;
use robo80_emu::trace::replay::{ReplayRecorder, FRAME_HZ};
use robo80_emu::Tstates;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scenario file (TOML); the paper's set-up when omitted.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Robot time to simulate, seconds (default: the scenario's duration; with --resume, 60).
    #[arg(long, allow_negative_numbers = true, value_parser = super::args::run_seconds)]
    pub seconds: Option<f64>,
    /// Seed for every random stream (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Results folder (default: robo80-results/run-NNN, a new one each run).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite the files in an existing --out folder and an existing --save-snapshot or
    /// --html file.
    #[arg(long)]
    pub force: bool,
    /// Threads for the robots' electronics, synchronised every 0.4 ms quantum: with two
    /// robots that costs more than it gains on common machines (measure yours with `robo80
    /// bench --threads`). Results are identical for any count.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Save the whole simulation to this file at the end (resume it with --resume).
    #[arg(long, value_name = "FILE")]
    pub save_snapshot: Option<PathBuf>,
    /// Continue a saved simulation for --seconds more, 60 s when --seconds is not given (the
    /// scenario and seed come from the snapshot).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["scenario", "seed"])]
    pub resume: Option<PathBuf>,
    /// Also write a replay page: one self-contained HTML file (no network) that plays the run
    /// back, 10 frames per second of robot time (arenas, robots, trails, sonar, motors, the
    /// learner's tables and fitness). At most 3600 s of robot time.
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
}

impl Default for RunArgs {
    /// What `robo80` with no subcommand does: the paper's set-up for its 300 s.
    fn default() -> Self {
        RunArgs {
            scenario: None,
            seconds: None,
            seed: None,
            out: None,
            force: false,
            threads: 1,
            quiet: false,
            save_snapshot: None,
            resume: None,
            html: None,
        }
    }
}

pub fn run(args: RunArgs) -> ExitCode {
    if let Some(path) = &args.resume {
        let result = robo80_emu::snapshot::load(path)
            .map_err(|e| match e {
                robo80_emu::snapshot::SnapshotError::Io { .. } => e.to_string(),
                _ => format!("{}: {e}", path.display()),
            })
            .and_then(|sim| {
                let seconds = args.seconds.unwrap_or(60.0);
                let title = format!("robo80 run (resumed from {})", path.display());
                run_sim(sim, seconds, &args, &title)
            });
        return match result {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("robo80 run: {e}");
                ExitCode::FAILURE
            }
        };
    }
    let scenario = match &args.scenario {
        None => Scenario::paper(),
        Some(path) => match Scenario::from_file(path) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::FAILURE;
            }
        },
    };
    match run_scenario(scenario, &args, "robo80 run") {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("robo80 run: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Runs `scenario` as `args` say and reports; shared with `robo80 dwarfs`.
pub fn run_scenario(mut scenario: Scenario, args: &RunArgs, title: &str) -> Result<(), String> {
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let seconds = args.seconds.unwrap_or(scenario.duration_s);
    if args.threads == 0 {
        return Err("--threads must be at least 1".into());
    }
    let options = SimOptions { threads: args.threads, ..SimOptions::default() };
    let sim = Sim::new(&scenario, options).map_err(|e| format!("{}: {e}", scenario.name))?;
    let title =
        format!("{title}: {} ({} robots, seed {})", scenario.name, sim.robots.len(), scenario.seed);
    run_sim(sim, seconds, args, &title)
}

/// Checks every output `args` name before a run starts (a bad path fails now, not after
/// the whole run).
fn check_outputs(args: &RunArgs) -> Result<report::ResultsDir, String> {
    if let Some(path) = &args.save_snapshot {
        report::check_output_file(path, args.force, "--save-snapshot")?;
    }
    if let Some(path) = &args.html {
        report::check_output_file(path, args.force, "--html")?;
    }
    report::ResultsDir::plan(args.out.as_deref(), args.force)
}

/// Runs `sim` for `seconds` more of robot time, with progress, summary, results folder and
/// the snapshot if asked.
fn run_sim(mut sim: Sim, seconds: f64, args: &RunArgs, title: &str) -> Result<(), String> {
    let results = check_outputs(args)?;
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= robo80_emu::scenario::MAX_DURATION_S) {
        return Err(format!(
            "--seconds must be a positive number of seconds up to {:e}, not {seconds}",
            robo80_emu::scenario::MAX_DURATION_S
        ));
    }
    sim.options.threads = args.threads.max(1);
    if sim.options.threads > 1 {
        eprintln!(
            "robo80 run: note: --threads {} synchronises the threads every 0.4 ms quantum, which \
             usually costs more than it gains (compare with `robo80 bench --threads`)",
            sim.options.threads
        );
    }
    let start = sim.now;
    let until = start + Tstates((seconds * robo80_emu::time::CPU_CLOCK_HZ as f64).round() as u64);
    let mut replay = match &args.html {
        Some(_) => {
            Some(ReplayRecorder::new(&sim, title, until).map_err(|e| format!("--html: {e}"))?)
        }
        None => None,
    };
    let pb = report::progress_bar(until.0 - start.0, args.quiet);
    let started = Instant::now();
    let mut next_tick = 0u64;
    // Sim::run_until's loop, with the replay watching after every quantum.
    while sim.now < until {
        sim.step_quantum();
        if let Some(r) = &mut replay {
            r.observe(&sim);
        }
        let now = sim.now;
        if now.0 >= next_tick {
            pb.set_position(now.0.min(until.0) - start.0);
            pb.set_message(format!("{:.1} s", now.as_secs_f64()));
            next_tick = now.0 + 8_000_000;
        }
    }
    let wall = started.elapsed();
    pb.finish_and_clear();
    let text = report::summary_text(title, &sim.summary());
    report::say(&text);
    // Host time is printed, never written: a results folder is a pure function of the inputs.
    report::say_line(&report::speed_line((sim.now - start).as_secs_f64(), wall));
    let dir = results.commit(&report::results_files(&sim, &text))?;
    report::say_line(&format!("results in {}", dir.display()));
    if let Some(path) = &args.save_snapshot {
        robo80_emu::snapshot::save(&sim, path).map_err(|e| e.to_string())?;
        report::say_line(&format!(
            "snapshot in {} (robot time {:.3} s)",
            path.display(),
            sim.now.as_secs_f64()
        ));
    }
    if let (Some(path), Some(r)) = (&args.html, replay) {
        let replay = r.finish();
        let page = replay_html(&replay);
        std::fs::write(path, &page).map_err(|e| format!("--html {}: {e}", path.display()))?;
        report::say_line(&format!(
            "replay in {} ({} frames at {} Hz, {} KB)",
            path.display(),
            replay.frames.len(),
            FRAME_HZ,
            page.len().div_ceil(1024)
        ));
    }
    Ok(())
}
