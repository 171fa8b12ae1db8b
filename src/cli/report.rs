//! What a run leaves behind: the summary on the terminal and a results folder of files a user
//! can open (CSV of poses and events, the summary as Markdown, the paths as SVG).

use robo80_emu::sim::{Sim, Summary};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The host-dependent line, printed only (never in a results file): the wall time and the
/// real-time factor over the robot time this run simulated (`ran_s`, not the snapshot's total).
pub fn speed_line(ran_s: f64, wall: Duration) -> String {
    let wall_s = wall.as_secs_f64();
    let rtf = if wall_s > 0.0 { ran_s / wall_s } else { f64::INFINITY };
    format!(
        "simulated {ran_s:.1} s of robot time in {wall_s:.2} s wall, real-time factor {rtf:.1}x"
    )
}

/// Writes `text` to standard output. A closed pipe (`robo80 run | head`) is not an error worth
/// a panic: the rest of the output is dropped quietly.
pub fn say(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
}

/// `say` with a line break.
pub fn say_line(text: &str) {
    say(&format!("{text}\n"));
}

/// The summary as text: robot time, and per robot the distance driven, collisions, packets
/// sent and lost. A pure function of the run (no host time: it goes into `summary.md`).
pub fn summary_text(title: &str, summary: &Summary) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{title}");
    let _ = writeln!(s, "robot time {:.1} s", summary.robot_time_s);
    let _ = writeln!(
        s,
        "{:<8} {:>12} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "robot",
        "distance_m",
        "collisions",
        "pkt_tx",
        "pkt_rx",
        "pkt_lost",
        "pkt_bad",
        "evals",
        "rec_appl"
    );
    let opt = |v: Option<u16>| v.map_or("-".to_string(), |v| v.to_string());
    for r in &summary.robots {
        let _ = writeln!(
            s,
            "{:<8} {:>12.2} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}",
            r.name,
            r.distance_mm / 1000.0,
            r.collisions,
            opt(r.packets_sent),
            opt(r.packets_received),
            opt(r.packets_lost),
            opt(r.packets_bad),
            opt(r.evaluations),
            opt(r.records_applied)
        );
    }
    if let Some(loss) = summary.packet_loss() {
        let _ = writeln!(
            s,
            "packets lost: {:.1}% (lost / (received + lost), from the firmware's ID gaps)",
            100.0 * loss
        );
    }
    s
}

/// Where a run's results will go, checked before the run starts: nothing is created until
/// [`ResultsDir::commit`], which writes into a temporary folder beside the target and renames
/// it when every file is complete (an interrupted run leaves no half-filled `run-NNN`).
#[derive(Debug)]
pub struct ResultsDir {
    /// The folder asked for with `--out`, or None for the next free `robo80-results/run-NNN`.
    out: Option<PathBuf>,
    force: bool,
}

/// The folder `robo80 run` numbers its results in when no `--out` is given.
pub const RESULTS_BASE: &str = "robo80-results";

impl ResultsDir {
    /// Checks that the results can be written: `out` (if given) is a folder or does not
    /// exist, and holds no files unless `force`.
    pub fn plan(out: Option<&Path>, force: bool) -> Result<ResultsDir, String> {
        if let Some(d) = out {
            if d.exists() && !d.is_dir() {
                return Err(format!("--out {}: is a file, not a folder", d.display()));
            }
            let busy = d.read_dir().map(|mut it| it.next().is_some()).unwrap_or(false);
            if busy && !force {
                return Err(format!(
                    "{} already holds files; choose another --out or pass --force to overwrite",
                    d.display()
                ));
            }
            check_parent(d, "--out")?;
        }
        Ok(ResultsDir { out: out.map(Path::to_path_buf), force })
    }

    /// Writes `files` (name, contents) and returns the folder they are in.
    pub fn commit(&self, files: &[(&str, String)]) -> Result<PathBuf, String> {
        let err = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
        let target = match &self.out {
            Some(d) => d.clone(),
            None => next_free_run()?,
        };
        let parent =
            target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(|e| err(parent, e))?;
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        std::fs::create_dir(&tmp).map_err(|e| err(&tmp, e))?;
        for (file, body) in files {
            let path = tmp.join(file);
            std::fs::write(&path, body).map_err(|e| err(&path, e))?;
        }
        if target.is_dir() && target.read_dir().map(|mut it| it.next().is_some()).unwrap_or(false) {
            // --force onto a folder with files: each finished file replaces its old one.
            debug_assert!(self.force || self.out.is_none());
            for (file, _) in files {
                std::fs::rename(tmp.join(file), target.join(file)).map_err(|e| err(&target, e))?;
            }
            let _ = std::fs::remove_dir(&tmp);
        } else {
            if target.is_dir() {
                std::fs::remove_dir(&target).map_err(|e| err(&target, e))?;
            }
            std::fs::rename(&tmp, &target).map_err(|e| err(&target, e))?;
        }
        Ok(target)
    }
}

/// The first `robo80-results/run-NNN` that does not exist.
fn next_free_run() -> Result<PathBuf, String> {
    let base = Path::new(RESULTS_BASE);
    (1..10_000)
        .map(|n| base.join(format!("run-{n:03}")))
        .find(|d| !d.exists())
        .ok_or_else(|| format!("{}: no free run-NNN folder", base.display()))
}

/// The nearest existing ancestor of `path` must be a folder (so the path can be created).
pub fn check_parent(path: &Path, option: &str) -> Result<(), String> {
    let mut p = path.parent();
    while let Some(d) = p.filter(|d| !d.as_os_str().is_empty()) {
        if d.exists() {
            return if d.is_dir() {
                Ok(())
            } else {
                Err(format!("{option} {}: {} is a file, not a folder", path.display(), d.display()))
            };
        }
        p = d.parent();
    }
    Ok(())
}

/// Checks an output file before a run: not a folder, its folder exists, and it does not exist
/// yet unless `force`.
pub fn check_output_file(path: &Path, force: bool, option: &str) -> Result<(), String> {
    if path.is_dir() {
        return Err(format!(
            "{option} {}: is a folder; name a file in it, e.g. {}",
            path.display(),
            path.join(if option == "--html" { "replay.html" } else { "robo80.snapshot" }).display()
        ));
    }
    if path.exists() && !force {
        return Err(format!(
            "{option} {}: exists; choose another name or pass --force to overwrite",
            path.display()
        ));
    }
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !parent.is_dir() {
        return Err(format!(
            "{option} {}: the folder {} does not exist",
            path.display(),
            parent.display()
        ));
    }
    Ok(())
}

/// The results files of a run: `poses.csv`, `events.csv`, `summary.md` and `paths.svg`
/// (a pure function of the simulation and the summary text).
/// What each file of a results folder is.
const RESULTS_README: &str = "# robo80 results

| file | what it is |
|---|---|
| `summary.md` | the run's summary: robot time, per robot the distance driven, collisions and the firmware's packet counters |
| `poses.csv` | every robot's pose and wheel speeds every 100 ms of robot time: `t_s`, `robot`, `x_mm`, `y_mm`, `heading_deg`, `left_mm_s`, `right_mm_s` |
| `events.csv` | what happened when (collisions, ...): `t_s`, `tstate` (8 MHz T-states from power-on), `robot`, `event` |
| `paths.svg` | the arenas, obstacles and each robot's path (open in a browser) |
| `README.md` | this file |

The run is a pure function of its scenario and seed: `robo80 run` with the same ones writes
the same files.
";

pub fn results_files(sim: &Sim, summary_txt: &str) -> Vec<(&'static str, String)> {
    let mut poses = String::from("t_s,robot,x_mm,y_mm,heading_deg,left_mm_s,right_mm_s\n");
    for p in &sim.poses {
        let _ = writeln!(
            poses,
            "{:.4},{},{:.2},{:.2},{:.2},{:.1},{:.1}",
            p.t.as_secs_f64(),
            sim.robots[p.robot].name,
            p.x_mm,
            p.y_mm,
            p.heading_deg,
            p.left_mm_s,
            p.right_mm_s
        );
    }
    let mut events = String::from("t_s,tstate,robot,event\n");
    for e in &sim.events {
        let _ = writeln!(
            events,
            "{:.6},{},{},{}",
            e.t.as_secs_f64(),
            e.t.0,
            sim.robots[e.robot].name,
            e.what
        );
    }
    let summary = format!("# robo80 run\n\nseed {}\n\n```text\n{summary_txt}```\n", sim.seed);
    let svg = super::plot::paths_svg(sim);
    vec![
        ("poses.csv", poses),
        ("events.csv", events),
        ("summary.md", summary),
        ("paths.svg", svg),
        ("README.md", RESULTS_README.to_string()),
    ]
}

/// A progress bar on a terminal; hidden when stderr is piped.
pub fn progress_bar(total_t: u64, quiet: bool) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(total_t);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {percent:>3}% robot time {msg} (eta {eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb
}
