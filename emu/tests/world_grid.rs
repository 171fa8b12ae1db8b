//! The robot grid is a pure accelerator: every world query answered through it equals the
//! all-pairs answer bit for bit (the all-pairs loops are the reference), and a whole crowded
//! simulation gives the same poses, events and summary either way.

use glam::DVec2;
use proptest::prelude::*;
use robo80_emu::scenario::{RobotSpec, ScenarioBuilder};
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::world::contact;
use robo80_emu::world::{
    Arena, ArenaShape, Chassis, IrParams, Obstacle, Pose, RobotGrid, SonarParams, Transducer,
    WheelSpeeds, World,
};
use robo80_emu::Tstates;

/// A 4 x 3 m box with a box and a cylinder, and `n` robots on a jittered lattice (some
/// touching, some overlapping the walls' neighbourhood), learning and Dwarf chassis mixed.
fn crowd(n: usize, jitter: &[f64]) -> World {
    let mut w = World::new(
        vec![Arena {
            shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(4000.0, 3000.0) },
            wall_height_mm: 120.0,
        }],
        vec![
            Obstacle::Box {
                centre: DVec2::new(700.0, -300.0),
                size_mm: DVec2::new(200.0, 120.0),
                angle_rad: 0.4,
                height_mm: 120.0,
            },
            Obstacle::Cylinder {
                centre: DVec2::new(-900.0, 800.0),
                radius_mm: 70.0,
                height_mm: 150.0,
            },
        ],
    );
    for i in 0..n {
        let j = |k: usize| jitter[(3 * i + k) % jitter.len()];
        let (col, row) = ((i % 16) as f64, (i / 16) as f64);
        let pose = Pose::new(
            -1850.0 + col * 240.0 + 60.0 * j(0),
            -1350.0 + row * 230.0 + 60.0 * j(1),
            std::f64::consts::PI * j(2),
        );
        let chassis = if i % 3 == 0 { Chassis::LEARNING } else { Chassis::DWARF };
        w.add_robot(chassis, pose, 0);
    }
    w
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn grid_queries_equal_all_pairs_queries(
        n in 1usize..150,
        jitter in prop::collection::vec(-1.0f64..1.0, 30),
        probes in prop::collection::vec((-2100.0f64..2100.0, -1600.0f64..1600.0, -4.0f64..4.0), 12),
    ) {
        let w = crowd(n, &jitter);
        let grid = RobotGrid::build(&w.robots, 0.0);
        let params = SonarParams::default();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for (k, &(x, y, h)) in probes.iter().enumerate() {
            let origin = DVec2::new(x, y);
            let dir = DVec2::from_angle(h);
            let ex = (k < n).then_some(k);
            prop_assert_eq!(w.cast_ray(origin, dir, ex), w.cast_ray_in(origin, dir, ex, Some(&grid)));
            let i = k % n;
            let pose = Pose::new(x, y, h);
            prop_assert_eq!(w.obstruction(i, pose), w.obstruction_in(i, pose, Some(&grid)));
            for margin in [1.0, 40.0] {
                contact::find(&w, i, pose, margin, &mut a);
                contact::find_in(&w, i, pose, margin, Some(&grid), &mut b);
                prop_assert_eq!(&a, &b);
            }
            let tr = if w.robots[i].chassis == Chassis::LEARNING {
                Transducer::learning_robot()[k % 3]
            } else {
                Transducer::dwarf()[k % 2]
            };
            let (mut e1, mut e2) = (Vec::new(), Vec::new());
            w.echo_profile(i, &tr, &params, &mut e1);
            w.echo_profile_in(i, &tr, &params, Some(&grid), &mut e2);
            prop_assert_eq!(e1, e2);
            let rx = (i + 1 + k) % n;
            if rx != i {
                let ir = IrParams::default();
                prop_assert_eq!(w.ir_link(i, rx, &ir), w.ir_link_in(i, rx, &ir, Some(&grid)));
            }
        }
    }
}

#[test]
fn a_grid_world_step_equals_the_all_pairs_step_even_when_robots_outrun_the_slack() {
    // 120 robots driving hard (some at 30 m/s: 12 mm a step, beyond the grid's slack, so
    // they become outliers) into each other and the walls, 400 steps.
    let jitter: Vec<f64> = (0..30).map(|k| ((k * 7919) % 200) as f64 / 100.0 - 1.0).collect();
    let mut plain = crowd(120, &jitter);
    let mut fast = plain.clone();
    let mut grid = RobotGrid::default();
    for step in 0..400 {
        let speeds: Vec<WheelSpeeds> = (0..120)
            .map(|i| {
                let s = if i % 17 == 0 { 30_000.0 } else { 900.0 };
                let turn = ((i * 31 + step / 50) % 7) as f64 / 7.0;
                WheelSpeeds::new(s, s * (1.0 - turn))
            })
            .collect();
        let a = plain.step(&speeds, 0.0004);
        let b = fast.step_grid(&speeds, 0.0004, &mut grid);
        assert_eq!(a, b, "step {step}");
        assert_eq!(plain, fast, "step {step}");
    }
    let collisions: u64 = plain.robots.iter().map(|r| r.collisions).sum();
    assert!(collisions > 50, "the crowd should collide: {collisions}");
}

#[test]
fn a_crowded_simulation_is_the_same_through_the_grid_as_all_pairs() {
    // Three learners (sonar cross-talk, infrared through a crowd) and 40 Dwarfs in a 3 m box.
    let mut b = ScenarioBuilder::new("grid crowd").seed(11).duration_s(2.0).arena(Arena {
        shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(3000.0, 3000.0) },
        wall_height_mm: 120.0,
    });
    for i in 0..43u32 {
        let (col, row) = ((i % 7) as f64, (i / 7) as f64);
        let pose =
            Pose::from_degrees(-1200.0 + col * 400.0, -1200.0 + row * 400.0, f64::from(i * 47));
        b = b.robot(if i < 3 {
            RobotSpec::learning(pose, 0, i as u8)
        } else {
            RobotSpec { mode: (i % 8) as u8, ..RobotSpec::dwarf(pose, 0) }
        });
    }
    let sc = b.build().expect("scenario");
    let run = |all_pairs: bool| {
        let mut sim = Sim::new(&sc, SimOptions::default()).expect("sim");
        sim.set_all_pairs(all_pairs);
        sim.run_until(Tstates::from_ms(2000), |_| {});
        sim
    };
    // The two runs side by side (the slowest test of the suite; independent runs).
    let (a, b) = std::thread::scope(|s| {
        let all_pairs = s.spawn(|| run(true));
        let grid = run(false);
        (all_pairs.join().expect("all-pairs run"), grid)
    });
    assert_eq!(a.world, b.world);
    assert_eq!(a.poses, b.poses);
    assert_eq!(a.events, b.events);
    assert_eq!(a.pings, b.pings);
    assert_eq!(a.summary(), b.summary());
    assert!(a.events.len() > 5, "the crowd should collide: {} events", a.events.len());
}
