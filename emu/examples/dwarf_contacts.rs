//! Why a Seven Dwarf touched what it touched: runs a scenario and, for every contact robot 0
//! begins with a cylinder obstacle, looks at the Dwarf's last look-up before it (the side and
//! range code it latched, the motor byte the table gave) and where the obstacle stood in the
//! robot's own frame then. Each contact is put in one class:
//!
//! - `spin`: range code 0-1 (the paper's mode 0 turns on the spot there);
//! - `nothing heard`: code 7;
//! - `veer, heard on the other side`: the nearest echo was on the side away from the obstacle;
//! - `veer, obstacle side heard`: it was on the obstacle's side.
//!
//! `cargo run --release -p robo80-emu --example dwarf_contacts -- SCENARIO [--detail N] [--walls]`
//! prints the counts, how many contacts had the obstacle more than 40 degrees off the heading,
//! and with `--detail N` the last eight look-ups before each of the first N contacts; with
//! `--walls` also every wall contact of robot 0 with the last eight look-ups before it. It gave
//! the figures of docs/hardware.md, "What the pairs do not see among poles" (the avoid set-up
//! of `emu/tests/dwarf_modes.rs`, seeds 11-18).
use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Machine, Sim, SimOptions};
use robo80_emu::world::Obstacle;
use std::collections::BTreeMap;

/// One look-up of robot 0: the time (s), its pose (mm, mm, rad), address and data.
struct Lookup {
    t_s: f64,
    x_mm: f64,
    y_mm: f64,
    heading_rad: f64,
    address: u8,
    data: u8,
}

impl Lookup {
    /// `(x, y)` in the robot's frame (x forward, y left), mm.
    fn body(&self, x: f64, y: f64) -> (f64, f64) {
        let (s, c) = self.heading_rad.sin_cos();
        let (dx, dy) = (x - self.x_mm, y - self.y_mm);
        (dx * c + dy * s, -dx * s + dy * c)
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: dwarf_contacts SCENARIO [--detail N]");
        std::process::exit(2);
    };
    let detail: usize = match args.get(2).map(String::as_str) {
        Some("--detail") => args.get(3).and_then(|n| n.parse().ok()).unwrap_or(10),
        _ => 0,
    };
    let walls = args.iter().any(|a| a == "--walls");
    let sc = match Scenario::from_file(std::path::Path::new(path)) {
        Ok(sc) => sc,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let mut sim = match Sim::new(&sc, SimOptions::default()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let centres: Vec<Option<(f64, f64, f64)>> = sim
        .world
        .obstacles
        .iter()
        .map(|o| match o {
            Obstacle::Cylinder { centre, radius_mm, .. } => Some((centre.x, centre.y, *radius_mm)),
            Obstacle::Box { .. } => None,
        })
        .collect();
    let end = robo80_emu::time::Tstates::from_ms((sc.duration_s * 1000.0) as u64);
    let mut lookups: Vec<Lookup> = Vec::new();
    let mut last_latch_t = None;
    let mut seen_events = 0;
    let mut classes: BTreeMap<&str, u32> = BTreeMap::new();
    let (mut contacts, mut wide) = (0, 0);
    while sim.now < end {
        sim.step_quantum();
        let p = sim.world.robots[0].pose;
        if let Machine::Dwarf(d) = &sim.robots[0].machine {
            if let Some(l) = d.latches.last().filter(|l| Some(l.t) != last_latch_t) {
                last_latch_t = Some(l.t);
                lookups.push(Lookup {
                    t_s: l.t.0 as f64 / robo80_emu::time::CPU_CLOCK_HZ as f64,
                    x_mm: p.x_mm,
                    y_mm: p.y_mm,
                    heading_rad: p.heading_rad,
                    address: l.address,
                    data: l.data,
                });
            }
        } else {
            eprintln!("{path}: robot 0 is not a Seven Dwarf");
            std::process::exit(1);
        }
        for e in &sim.events[seen_events..] {
            if walls && e.robot == 0 && e.what.starts_with("collision wall") {
                print_wall_contact(e, &lookups);
            }
            let Some(rest) = e.what.strip_prefix("collision obstacle") else { continue };
            let k: Option<usize> = rest.split_whitespace().next().and_then(|k| k.parse().ok());
            let (Some((ox, oy, r)), Some(last)) =
                (k.and_then(|k| centres.get(k).copied().flatten()), lookups.last())
            else {
                continue;
            };
            if e.robot != 0 {
                continue;
            }
            contacts += 1;
            let (bx, by) = last.body(ox, oy);
            let code = last.address & 7;
            let heard_right = last.address & 8 != 0;
            let class = match code {
                0 | 1 => "spin (code 0-1)",
                7 => "nothing heard",
                _ if (by > 0.0) == heard_right => "veer, heard on the other side",
                _ => "veer, obstacle side heard",
            };
            *classes.entry(class).or_default() += 1;
            if by.atan2(bx).to_degrees().abs() > 40.0 {
                wide += 1;
            }
            if contacts <= detail {
                println!(
                    "{:.3} s: {}",
                    e.t.0 as f64 / robo80_emu::time::CPU_CLOCK_HZ as f64,
                    e.what
                );
                for l in &lookups[lookups.len().saturating_sub(8)..] {
                    let (bx, by) = l.body(ox, oy);
                    println!(
                        "  {:.3} s: obstacle at body ({bx:6.1}, {by:6.1}) mm, {:5.1} mm from the axle's centre to its surface, {:6.1} deg off the heading; latched {}{} -> {:02X}",
                        l.t_s,
                        bx.hypot(by) - r,
                        by.atan2(bx).to_degrees(),
                        if l.address & 8 != 0 { "R" } else { "L" },
                        l.address & 7,
                        l.data
                    );
                }
            }
        }
        seen_events = sim.events.len();
    }
    println!(
        "{path}: {contacts} contacts with cylinders; {classes:?}; the obstacle more than 40 degrees off the heading (from the axle's centre) at the last look-up: {wide}"
    );
}

/// A wall contact of robot 0: where it touched, in the robot's frame at each of the last eight
/// look-ups, and what each latched.
fn print_wall_contact(e: &robo80_emu::sim::Event, lookups: &[Lookup]) {
    println!("{:.3} s: {}", e.t.0 as f64 / robo80_emu::time::CPU_CLOCK_HZ as f64, e.what);
    let at = |key: &str| {
        let mut w = e.what.split_whitespace();
        w.by_ref().find(|t| *t == key);
        w.next().and_then(|v| v.parse::<f64>().ok())
    };
    let (Some(x), Some(y)) = (at("x_mm"), at("y_mm")) else { return };
    for l in &lookups[lookups.len().saturating_sub(8)..] {
        let (bx, by) = l.body(x, y);
        println!(
            "  {:.3} s: contact point at body ({bx:6.1}, {by:6.1}) mm, {:6.1} deg off the heading; latched {}{} -> {:02X}",
            l.t_s,
            by.atan2(bx).to_degrees(),
            if l.address & 8 != 0 { "R" } else { "L" },
            l.address & 7,
            l.data
        );
    }
}
