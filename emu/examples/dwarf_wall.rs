//! How a Seven Dwarf table follows the paper's ellipse wall: runs one Dwarf in `MODE` of
//! `TABLE` (a `.dwarf` source or `builtin:paper`) alone in the ellipse (0.9 x 0.65 m
//! semi-axes) on each seed, and prints the laps it went round (negative: clockwise), the mean
//! elliptical radius of its centre (1 on the wall), the share of the time it was in contact,
//! and the share of the time its centre was 150-300 mm inside the wall and its mean distance
//! (the wall modes' "about 150-220 mm" is the pair's range; the pair stands 100 mm ahead of
//! the axle and 35 mm in from the centre line).
//!
//! `cargo run --release -p robo80-emu --example dwarf_wall -- TABLE MODE SECONDS SEEDS [MATERIAL]`
//! (SEEDS as `1-8`; MATERIAL painted by default).
use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::testing::{ellipse_wall_gap_mm, laps_round_origin, run_counting_contact};
use robo80_emu::time::Tstates;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 5 {
        eprintln!("usage: dwarf_wall TABLE MODE SECONDS SEEDS [MATERIAL]");
        std::process::exit(2);
    }
    let table = std::fs::canonicalize(&args[1])
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| args[1].clone());
    let mode: u8 = args[2].parse().expect("MODE: 0-15");
    let seconds: u64 = args[3].parse().expect("SECONDS");
    let (lo, hi) = args[4].split_once('-').unwrap_or((&args[4], &args[4]));
    let seeds: Vec<u64> = (lo.parse().expect("SEEDS")..=hi.parse().expect("SEEDS")).collect();
    let material = args.get(5).cloned().unwrap_or_else(|| "painted".into());
    let rows: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = seeds
            .iter()
            .map(|&seed| {
                let (table, material) = (table.clone(), material.clone());
                s.spawn(move || {
                    let toml = format!(
                        "seed = {seed}\nduration_s = {seconds}.0\n[[arena]]\nshape = \"ellipse\"\nx_mm = 0.0\ny_mm = 0.0\nsemi_x_mm = 900.0\nsemi_y_mm = 650.0\nmaterial = \"{material}\"\n[[robot]]\nkind = \"dwarf\"\nrom = \"{table}\"\nmode = {mode}\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = 90.0\narena = 0\n"
                    );
                    let sc = Scenario::parse(&toml, "dwarf_wall.toml").expect("scenario");
                    let mut sim = Sim::new(&sc, SimOptions::default()).expect("sim");
                    let touching =
                        run_counting_contact(&mut sim, Tstates::from_ms(seconds * 1000), 0);
                    let t: Vec<(f64, f64)> = sim.poses.iter().map(|p| (p.x_mm, p.y_mm)).collect();
                    let laps = laps_round_origin(&t);
                    let rho = t
                        .iter()
                        .map(|(x, y)| ((x / 900.0).powi(2) + (y / 650.0).powi(2)).sqrt())
                        .sum::<f64>()
                        / t.len() as f64;
                    let gaps: Vec<f64> = t.iter().map(|(x, y)| ellipse_wall_gap_mm(*x, *y, 900.0, 650.0)).collect();
                    let band = gaps.iter().filter(|g| (150.0..=300.0).contains(*g)).count()
                        as f64
                        / t.len() as f64;
                    let mean_gap = gaps.iter().sum::<f64>() / gaps.len() as f64;
                    let s = sim.summary();
                    format!(
                        "seed {seed}: {laps:.1} laps, mean radius {rho:.2}, in contact {:.1} %, centre 150-300 mm from the wall {:.1} % (mean {mean_gap:.0} mm), {:.0} m, {} contacts",
                        100.0 * touching,
                        100.0 * band,
                        s.robots[0].distance_mm / 1000.0,
                        s.robots[0].collisions
                    )
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("run")).collect()
    });
    for r in rows {
        println!("{r}");
    }
}
