//! Whole-world behaviour: a sonar-driven avoider (a Dwarf-like rule written in Rust, not
//! the EEPROM) wanders the paper's arena; the run is bit-for-bit repeatable.

use robo80_emu::scenario::Scenario;
use robo80_emu::world::{Echo, SonarParams, Transducer, WheelSpeeds, World};

/// Nearest echo over `threshold` within `max_mm`, like a Dwarf pair with a fixed threshold.
fn nearest(echoes: &[Echo], threshold: f64, max_mm: f64) -> Option<f64> {
    echoes.iter().find(|e| e.amplitude >= threshold && e.range_mm <= max_mm).map(|e| e.range_mm)
}

/// Ten minutes of robot time, 1 ms steps, the rule read 40 times a second: forward at
/// 600 mm/s; an echo nearer than 250 mm on one side: spin away from it.
fn wander(mut w: World, seconds: u32) -> World {
    let sets = Transducer::dwarf();
    let p = SonarParams::default();
    let mut left = Vec::new();
    let mut right = Vec::new();
    let mut speeds = vec![WheelSpeeds::default(); w.robots.len()];
    for ms in 0..seconds * 1000 {
        if ms % 25 == 0 {
            for (i, s) in speeds.iter_mut().enumerate() {
                w.echo_profile(i, &sets[0], &p, &mut left);
                w.echo_profile(i, &sets[1], &p, &mut right);
                let l = nearest(&left, 0.05, 500.0).unwrap_or(f64::INFINITY);
                let r = nearest(&right, 0.05, 500.0).unwrap_or(f64::INFINITY);
                *s = if l.min(r) > 250.0 {
                    WheelSpeeds::new(600.0, 600.0)
                } else if l < r {
                    WheelSpeeds::new(400.0, -400.0) // obstacle left: turn right
                } else {
                    WheelSpeeds::new(-400.0, 400.0)
                };
            }
        }
        w.step(&speeds, 0.001);
        for b in &w.robots {
            assert!(w.arenas[b.arena].contains_obb(&b.footprint()), "left the arena at {ms} ms");
        }
    }
    w
}

#[test]
fn avoider_wanders_the_paper_arena_for_ten_minutes() {
    let w = wander(Scenario::paper().world(), 600);
    for (i, b) in w.robots.iter().enumerate() {
        eprintln!("robot {i}: {:.1} m driven, {} collisions", b.distance_mm / 1000.0, b.collisions);
        // At most 600 mm/s for 600 s is 360 m; it must have spent a good part going forward.
        assert!(b.distance_mm > 50_000.0 && b.distance_mm <= 360_000.0 + 1.0, "{}", b.distance_mm);
    }
}

#[test]
fn a_run_is_bit_for_bit_repeatable() {
    let a = wander(Scenario::paper().world(), 20);
    let b = wander(Scenario::paper().world(), 20);
    for (x, y) in a.robots.iter().zip(&b.robots) {
        assert_eq!(x.pose.x_mm.to_bits(), y.pose.x_mm.to_bits());
        assert_eq!(x.pose.y_mm.to_bits(), y.pose.y_mm.to_bits());
        assert_eq!(x.pose.heading_rad.to_bits(), y.pose.heading_rad.to_bits());
        assert_eq!(x.collisions, y.collisions);
    }
}
