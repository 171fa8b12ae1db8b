//! `robo80 sonar`: what would each sonar set latch here? A flat wall at a distance and
//! incidence, or a robot at a pose in a scenario; N noisy pings through the real sonar
//! controller. `--sweep` tabulates detection rate and mean range over incidence and distance
//! (Markdown or CSV) and draws them as SVG; `--survey N` repeats issue 8's measurement over N
//! random poses in the paper's ellipse.

use robo80_emu::scenario::{RobotKind, Scenario};
use robo80_emu::sonar_probe::{self, Probe, SetReading, Survey, INCIDENCE_BINS_DEG};
use robo80_emu::world::{Material, Pose};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct SonarArgs {
    /// Flat wall: distance of the forward set (a Dwarf: its left pair) from the wall, mm.
    #[arg(long, default_value_t = 300.0)]
    pub distance_mm: f64,
    /// Flat wall: heading off the wall's normal, degrees (positive: wall on the right).
    #[arg(long, default_value_t = 0.0)]
    pub incidence_deg: f64,
    /// Wall material: smooth, painted (default), rough, fabric.
    #[arg(long, default_value = "painted")]
    pub material: String,
    /// Pings per set.
    #[arg(long, default_value_t = 20)]
    pub pings: u32,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Use the Seven Dwarf's two pairs instead of the learning robot's three sets (a flat
    /// wall, a sweep, a survey; with --scenario the robot's own kind decides).
    #[arg(long)]
    pub dwarf: bool,
    /// A scenario file (or `builtin:paper`): read robot --robot where it stands (or at --pose).
    #[arg(long)]
    pub scenario: Option<String>,
    #[arg(long, default_value_t = 0)]
    pub robot: usize,
    /// With --scenario: the robot's pose, `x_mm,y_mm,heading_deg` (a leading minus is taken
    /// as part of the value: `--pose -240,0,0`).
    #[arg(long, allow_hyphen_values = true)]
    pub pose: Option<String>,
    /// Sweep incidence (0 to 90 degrees in --step-deg) at each of --distances.
    #[arg(long)]
    pub sweep: bool,
    #[arg(long, default_value_t = 5.0)]
    pub step_deg: f64,
    /// Distances of the sweep, mm, comma separated.
    #[arg(long, default_value = "100,200,300,500,800")]
    pub distances: String,
    /// Survey N random poses in the paper's ellipse (issue 8's measurement).
    #[arg(long)]
    pub survey: Option<u32>,
    /// Write the sweep as CSV here (default: Markdown to stdout).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write the sweep's plot here (SVG).
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

pub fn run(args: SonarArgs) -> ExitCode {
    match run_inner(&args) {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("robo80 sonar: {e}");
            ExitCode::FAILURE
        }
    }
}

fn material(name: &str) -> Result<Material, String> {
    Material::parse(name).ok_or_else(|| {
        let names: Vec<&str> = Material::ALL.iter().map(|m| m.name()).collect();
        format!("unknown material \"{name}\": expected one of {}", names.join(", "))
    })
}

fn finite(what: &str, v: f64, lo: f64, hi: f64) -> Result<f64, String> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{what} must be between {lo} and {hi}, found {v}"))
    }
}

fn run_inner(a: &SonarArgs) -> Result<String, String> {
    if a.pings == 0 || a.pings > 100_000 {
        return Err(format!("--pings must be 1 to 100000, found {}", a.pings));
    }
    let m = material(&a.material)?;
    let probe = if a.dwarf { Probe::dwarf() } else { Probe::learning() };
    if let Some(n) = a.survey {
        if n == 0 || n > 1_000_000 {
            return Err(format!("--survey must be 1 to 1000000 poses, found {n}"));
        }
        let s = sonar_probe::ellipse_survey(n, a.pings, a.seed, m);
        return Ok(survey_text(&s, m));
    }
    if let Some(path) = &a.scenario {
        return scenario_reading(a, path);
    }
    let distance = finite("--distance-mm", a.distance_mm, 0.0, 5000.0)?;
    if !a.sweep {
        let incidence = finite("--incidence-deg", a.incidence_deg, -180.0, 180.0)?;
        let (w, r) = wall(&probe, distance, incidence, m);
        let readings = probe.read(&w, r, a.pings, a.seed);
        let mut s = format!(
            "flat {} wall, {distance} mm from the {} set, {incidence} degrees off its normal, {} pings:\n",
            m.name(),
            probe.names[0],
            a.pings
        );
        s.push_str(&readings_text(&readings));
        return Ok(s);
    }
    let step = finite("--step-deg", a.step_deg, 0.1, 90.0)?;
    let distances: Vec<f64> = a
        .distances
        .split(',')
        .map(|d| {
            d.trim()
                .parse::<f64>()
                .map_err(|_| format!("--distances: \"{d}\" is not a number"))
                .and_then(|v| finite("--distances", v, 0.0, 5000.0))
        })
        .collect::<Result<_, _>>()?;
    let rows = sweep(&probe, &distances, step, m, a.pings, a.seed);
    let mut out = String::new();
    if let Some(path) = &a.csv {
        std::fs::write(path, sweep_csv(&probe, &rows))
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        let _ = writeln!(out, "wrote {}", path.display());
    } else {
        out.push_str(&sweep_markdown(&probe, &rows, m, a.pings));
    }
    if let Some(path) = &a.svg {
        std::fs::write(path, sweep_svg(&probe, &rows, &distances, m))
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        let _ = writeln!(out, "wrote {}", path.display());
    }
    Ok(out)
}

fn wall(
    probe: &Probe,
    distance: f64,
    incidence: f64,
    m: Material,
) -> (robo80_emu::world::World, usize) {
    let chassis = if probe.names.len() == 2 {
        robo80_emu::world::Chassis::DWARF
    } else {
        robo80_emu::world::Chassis::LEARNING
    };
    sonar_probe::flat_wall_for(chassis, probe.transducers[0], distance, incidence, m)
}

fn scenario_reading(a: &SonarArgs, path: &str) -> Result<String, String> {
    let sc = if path == "builtin:paper" {
        Scenario::paper()
    } else {
        Scenario::from_file(std::path::Path::new(path)).map_err(|e| e.to_string())?
    };
    let mut w = sc.world();
    if a.robot >= w.robots.len() || a.robot >= sc.robots.len() {
        return Err(format!("--robot {}: the scenario has {} robot(s)", a.robot, w.robots.len()));
    }
    // The robot's own sets and front end: a Dwarf's two pairs, a learning robot's three.
    let probe = match sc.robots[a.robot].kind {
        RobotKind::Dwarf => Probe::dwarf(),
        RobotKind::Learning if a.dwarf => {
            return Err(format!(
                "--dwarf: robot {} of {path} is a learning robot (with --scenario the robot's kind decides its sets)",
                a.robot
            ))
        }
        RobotKind::Learning => Probe::learning(),
    };
    if let Some(p) = &a.pose {
        let v: Vec<f64> = p
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("--pose \"{p}\": expected x_mm,y_mm,heading_deg"))?;
        if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
            return Err(format!(
                "--pose \"{p}\": expected three finite numbers x_mm,y_mm,heading_deg"
            ));
        }
        w.robots[a.robot].pose = Pose::from_degrees(v[0], v[1], v[2]);
    }
    let pose = w.robots[a.robot].pose;
    let mut s = format!(
        "{}: robot {} at x {:.1} mm, y {:.1} mm, heading {:.1} deg, {} pings:\n",
        sc.name,
        a.robot,
        pose.x_mm,
        pose.y_mm,
        pose.heading_rad.to_degrees(),
        a.pings
    );
    s.push_str(&readings_text(&probe.read(&w, a.robot, a.pings, a.seed)));
    Ok(s)
}

fn readings_text(r: &[SetReading]) -> String {
    let mut s =
        String::from("| set | latched | mean mm | min mm | max mm |\n|---|---|---|---|---|\n");
    for x in r {
        let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
        let _ = writeln!(
            s,
            "| {} | {}/{} | {} | {} | {} |",
            x.set,
            x.detected,
            x.pings,
            f(x.mean_range_mm),
            f(x.min_range_mm),
            f(x.max_range_mm)
        );
    }
    s
}

/// One sweep row: distance, incidence, each set's reading.
pub struct Row {
    pub distance_mm: f64,
    pub incidence_deg: f64,
    pub readings: Vec<SetReading>,
}

fn sweep(
    probe: &Probe,
    distances: &[f64],
    step: f64,
    m: Material,
    pings: u32,
    seed: u64,
) -> Vec<Row> {
    let mut rows = Vec::new();
    for &d in distances {
        let n = (90.0 / step).floor() as usize;
        for i in 0..=n {
            let inc = i as f64 * step;
            let (w, r) = wall(probe, d, inc, m);
            rows.push(Row {
                distance_mm: d,
                incidence_deg: inc,
                readings: probe.read(&w, r, pings, seed),
            });
        }
    }
    rows
}

fn sweep_markdown(probe: &Probe, rows: &[Row], m: Material, pings: u32) -> String {
    let mut s = format!(
        "flat {} wall, {pings} pings per set: detection rate (mean latched range, mm)\n\n| distance mm | incidence deg |",
        m.name()
    );
    for n in &probe.names {
        let _ = write!(s, " {n} |");
    }
    s.push_str("\n|---|---|");
    s.push_str(&"---|".repeat(probe.names.len()));
    s.push('\n');
    for r in rows {
        let _ = write!(s, "| {} | {} |", r.distance_mm, r.incidence_deg);
        for x in &r.readings {
            let mean = x.mean_range_mm.map_or("-".into(), |v| format!("{v:.1}"));
            let _ = write!(s, " {:.0} % ({mean}) |", 100.0 * x.detection_rate());
        }
        s.push('\n');
    }
    s
}

fn sweep_csv(probe: &Probe, rows: &[Row]) -> String {
    let mut s = String::from("distance_mm,incidence_deg");
    for n in &probe.names {
        let _ = write!(s, ",{n}_detection_rate,{n}_mean_range_mm");
    }
    s.push('\n');
    for r in rows {
        let _ = write!(s, "{},{}", r.distance_mm, r.incidence_deg);
        for x in &r.readings {
            let mean = x.mean_range_mm.map_or(String::new(), |v| format!("{v:.2}"));
            let _ = write!(s, ",{:.4},{mean}", x.detection_rate());
        }
        s.push('\n');
    }
    s
}

const COLOURS: [&str; 6] = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf"];

/// Two panels per set: detection rate and mean range against incidence, a line per distance.
fn sweep_svg(probe: &Probe, rows: &[Row], distances: &[f64], m: Material) -> String {
    let (pw, ph, gap) = (360.0, 220.0, 70.0);
    let sets = probe.names.len();
    let width = 60.0 + sets as f64 * (pw + gap);
    let height = 2.0 * (ph + gap) + 40.0;
    let max_range = distances.iter().copied().fold(100.0, f64::max) * 1.5;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" font-family=\"sans-serif\" font-size=\"12\">\n<title>robo80 sonar sweep: flat {} wall</title>\n",
        m.name()
    );
    let _ = writeln!(
        s,
        "<text x=\"20\" y=\"20\" font-size=\"14\">flat {} wall: detection rate and mean latched range against incidence, one line per distance</text>",
        m.name()
    );
    for (k, name) in probe.names.iter().enumerate() {
        for panel in 0..2 {
            let x0 = 60.0 + k as f64 * (pw + gap);
            let y0 = 40.0 + panel as f64 * (ph + gap);
            let (ymax, label) =
                if panel == 0 { (1.0, "detection rate") } else { (max_range, "mean range mm") };
            let _ = writeln!(s, "<rect x=\"{x0}\" y=\"{y0}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"#555\"/>");
            let _ = writeln!(s, "<text x=\"{}\" y=\"{}\">{name}: {label}</text>", x0, y0 - 6.0);
            for t in 0..=3 {
                let xv = 30.0 * t as f64;
                let px = x0 + pw * xv / 90.0;
                let _ = writeln!(
                    s,
                    "<text x=\"{px:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{xv:.0}</text>",
                    y0 + ph + 14.0
                );
                let yv = ymax * t as f64 / 3.0;
                let py = y0 + ph - ph * t as f64 / 3.0;
                let txt = if panel == 0 { format!("{yv:.2}") } else { format!("{yv:.0}") };
                let _ = writeln!(
                    s,
                    "<text x=\"{:.1}\" y=\"{py:.1}\" text-anchor=\"end\">{txt}</text>",
                    x0 - 4.0
                );
            }
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">incidence, degrees</text>",
                x0 + pw / 2.0,
                y0 + ph + 30.0
            );
            for (j, &d) in distances.iter().enumerate() {
                let pts: Vec<String> = rows
                    .iter()
                    .filter(|r| r.distance_mm == d)
                    .filter_map(|r| {
                        let x = &r.readings[k];
                        let v = if panel == 0 { Some(x.detection_rate()) } else { x.mean_range_mm };
                        v.map(|v| {
                            format!(
                                "{:.1},{:.1}",
                                x0 + pw * r.incidence_deg / 90.0,
                                y0 + ph - ph * (v / ymax).min(1.0)
                            )
                        })
                    })
                    .collect();
                let c = COLOURS[j % COLOURS.len()];
                let _ = writeln!(s, "<polyline points=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"2\"><title>{d} mm</title></polyline>", pts.join(" "));
                if k == 0 && panel == 0 {
                    let _ = writeln!(
                        s,
                        "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{c}\">{d} mm</text>",
                        x0 + pw - 60.0,
                        y0 + 16.0 + 14.0 * j as f64
                    );
                }
            }
        }
    }
    s.push_str("</svg>\n");
    s
}

fn survey_text(s: &Survey, m: Material) -> String {
    let mut t = format!(
        "the paper's ellipse ({} wall), {} random poses, {} pings per set:\n\n| forward-axis incidence | poses | forward set timed out | poses with the wall within 1 m on the axis | of those, timed out |\n|---|---|---|---|---|\n",
        m.name(),
        s.poses,
        s.pings
    );
    for (i, b) in s.bins.iter().enumerate() {
        let label = match INCIDENCE_BINS_DEG.get(i + 1) {
            Some(hi) => format!("{}-{} deg", INCIDENCE_BINS_DEG[i], hi),
            None => format!("over {} deg", INCIDENCE_BINS_DEG[i]),
        };
        let pct = |b: &(u32, u32, u32)| {
            if b.1 == 0 {
                0.0
            } else {
                100.0 * f64::from(b.2) / f64::from(b.1)
            }
        };
        let r = &s.bins_in_range[i];
        let _ = writeln!(t, "| {label} | {} | {:.0} % | {} | {:.0} % |", b.0, pct(b), r.0, pct(r));
    }
    let near = if s.near_scans == 0 {
        0.0
    } else {
        100.0 * f64::from(s.near_silent_scans) / f64::from(s.near_scans)
    };
    let _ = writeln!(
        t,
        "\nwithin 200 mm of the wall ({} poses): all three sets hear nothing in {near:.1} % of scans",
        s.near_poses
    );
    t
}
