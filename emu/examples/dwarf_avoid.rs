//! How a Seven Dwarf table avoids among poles and a second Dwarf: the avoid set-up of
//! `emu/tests/dwarf_modes.rs` (the paper's ellipse, three 80 mm poles, two Dwarfs in `MODE`
//! of `TABLE`, a `.dwarf` source or `builtin:paper`) on each seed, and for robot 0 the four
//! measures of the test's bar: metres driven, contacts begun per 100 m, the share of the
//! reachable 100 mm cells its centre visited, and the share of the time it was in contact.
//!
//! `cargo run --release -p robo80-emu --example dwarf_avoid -- TABLE MODE SECONDS SEEDS`
//! (SEEDS as `1-8`). The bar's thresholds are the test's for ten minutes; a shorter run
//! prints the same measures (metres scaled to 600 s for the distance bar).
use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::testing::{avoid_coverage, run_counting_contact, AVOID_POLES};
use robo80_emu::time::Tstates;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 5 {
        eprintln!("usage: dwarf_avoid TABLE MODE SECONDS SEEDS");
        std::process::exit(2);
    }
    let table = std::fs::canonicalize(&args[1])
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| args[1].clone());
    let (Ok(mode), Ok(seconds)) = (args[2].parse::<u8>(), args[3].parse::<u64>()) else {
        eprintln!("dwarf_avoid: MODE is 0-15, SECONDS a whole number");
        std::process::exit(2);
    };
    let (lo, hi) = args[4].split_once('-').unwrap_or((&args[4], &args[4]));
    let (Ok(lo), Ok(hi)) = (lo.parse::<u64>(), hi.parse::<u64>()) else {
        eprintln!("dwarf_avoid: SEEDS as 1-8 or 3");
        std::process::exit(2);
    };
    let mut obstacles = String::new();
    for (x, y) in AVOID_POLES {
        obstacles += &format!(
            "[[obstacle]]\nshape = \"cylinder\"\nx_mm = {x:?}\ny_mm = {y:?}\nradius_mm = 40.0\n"
        );
    }
    let dwarf = |x: f64, y: f64, heading: f64| {
        format!("[[robot]]\nkind = \"dwarf\"\nrom = \"{table}\"\nmode = {mode}\nx_mm = {x:?}\ny_mm = {y:?}\nheading_deg = {heading:?}\narena = 0\n")
    };
    let robots = dwarf(0.0, 0.0, 0.0) + &dwarf(-500.0, -300.0, 90.0);
    let rows: Vec<Result<(String, bool), String>> = std::thread::scope(|s| {
        let handles: Vec<_> = (lo..=hi)
            .map(|seed| {
                let toml = format!(
                    "seed = {seed}\nduration_s = {seconds}.0\n[[arena]]\nshape = \"ellipse\"\nx_mm = 0.0\ny_mm = 0.0\nsemi_x_mm = 900.0\nsemi_y_mm = 650.0\n{obstacles}{robots}"
                );
                s.spawn(move || {
                    let sc = Scenario::parse(&toml, "dwarf_avoid.toml").map_err(|e| e.to_string())?;
                    let mut sim = Sim::new(&sc, SimOptions::default()).map_err(|e| e.to_string())?;
                    let touching =
                        run_counting_contact(&mut sim, Tstates::from_ms(seconds * 1000), 0);
                    let track: Vec<(f64, f64)> = sim
                        .poses
                        .iter()
                        .filter(|p| p.robot == 0)
                        .map(|p| (p.x_mm, p.y_mm))
                        .collect();
                    let s = sim.summary();
                    let m = s.robots[0].distance_mm / 1000.0;
                    let per_100_m = s.robots[0].collisions as f64 / (m / 100.0).max(1e-9);
                    let cov = avoid_coverage(&track);
                    let hits = |what: &str| {
                        sim.events
                            .iter()
                            .filter(|e| {
                                e.robot == 0 && e.what.starts_with(&format!("collision {what}"))
                            })
                            .count()
                    };
                    let met = m * 600.0 / seconds as f64 >= 300.0
                        && per_100_m <= 10.0
                        && cov >= 0.5
                        && touching <= 0.03;
                    Ok((
                        format!(
                            "seed {seed}: {m:.0} m, {} contacts ({per_100_m:.1} per 100 m; {} wall, {} pole, {} the other Dwarf), {:.0} % of cells, in contact {:.1} % of the time: bar {}",
                            s.robots[0].collisions,
                            hits("wall"),
                            hits("obstacle"),
                            hits("robot"),
                            100.0 * cov,
                            100.0 * touching,
                            if met { "met" } else { "not met" }
                        ),
                        met,
                    ))
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err("a run panicked".into())))
            .collect()
    });
    let mut met = 0;
    for r in &rows {
        match r {
            Ok((line, ok)) => {
                println!("{line}");
                met += *ok as usize;
            }
            Err(e) => {
                eprintln!("dwarf_avoid: {e}");
                std::process::exit(1);
            }
        }
    }
    println!("bar met on {met} of {} seeds", rows.len());
}
