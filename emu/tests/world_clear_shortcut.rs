//! `World::clear_of_everything` lets a step far from everything skip the contact search and
//! the sub-steps' obstruction tests, and the robot pairs skip the footprints of robots whose
//! reach circles are apart. They are pure shortcuts: worlds stepped with them and with
//! `exhaustive_contacts` (every test run) end in the same state bit for bit, with the same
//! outcomes, in ellipses and rectangles, among obstacles and robots, near walls and touching.

use glam::DVec2;
use proptest::prelude::*;
use robo80_emu::world::{
    Arena, ArenaShape, Chassis, Obstacle, Pose, RobotGrid, WheelSpeeds, World,
};

/// A world from the drawn numbers: an ellipse or a rectangle (centre off the origin), some
/// obstacles, robots anywhere near the arena (inside, against the wall, overlapping it).
fn world(
    ellipse: bool,
    a_mm: f64,
    b_mm: f64,
    obstacles: &[(bool, f64, f64, f64)],
    robots: &[(f64, f64, f64)],
) -> World {
    let centre = DVec2::new(150.0, -80.0);
    let shape = if ellipse {
        ArenaShape::Ellipse { centre, semi_x_mm: a_mm, semi_y_mm: b_mm }
    } else {
        ArenaShape::Rect { centre, size_mm: DVec2::new(2.0 * a_mm, 2.0 * b_mm) }
    };
    let obstacles = obstacles
        .iter()
        .map(|&(cylinder, u, v, size)| {
            let c = centre + DVec2::new(u * a_mm, v * b_mm);
            if cylinder {
                Obstacle::Cylinder { centre: c, radius_mm: size, height_mm: 120.0 }
            } else {
                Obstacle::Box {
                    centre: c,
                    size_mm: DVec2::new(2.0 * size, size),
                    angle_rad: u * 3.0,
                    height_mm: 120.0,
                }
            }
        })
        .collect();
    let mut w = World::new(vec![Arena { shape, wall_height_mm: 120.0 }], obstacles);
    for &(u, v, h) in robots {
        w.add_robot(Chassis::LEARNING, Pose::new(centre.x + u * a_mm, centre.y + v * b_mm, h), 0);
    }
    w
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn stepping_with_the_shortcut_is_stepping_without_it(
        ellipse: bool,
        a_mm in 300.0f64..1500.0,
        b_mm in 300.0f64..1500.0,
        obstacles in prop::collection::vec((any::<bool>(), -0.8f64..0.8, -0.8f64..0.8, 20.0f64..120.0), 0..4),
        robots in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -4.0f64..4.0), 1..6),
        speeds in prop::collection::vec((-1200.0f64..1200.0, -1200.0f64..1200.0), 6),
        dt_ms in prop::sample::select(vec![0.4f64, 2.0, 25.0]),
        use_grid: bool,
    ) {
        let mut fast = world(ellipse, a_mm, b_mm, &obstacles, &robots);
        let mut reference = fast.clone();
        reference.exhaustive_contacts = true;
        let (mut g1, mut g2) = (RobotGrid::default(), RobotGrid::default());
        for step in 0..60 {
            // New wheel speeds every 20 steps: drive, turn on the spot, reverse.
            let w: Vec<WheelSpeeds> = (0..robots.len())
                .map(|i| {
                    let (l, r) = speeds[(i + step / 20) % speeds.len()];
                    WheelSpeeds::new(l, r)
                })
                .collect();
            let dt_s = dt_ms / 1000.0;
            let (o1, o2) = if use_grid {
                (fast.step_grid(&w, dt_s, &mut g1), reference.step_grid(&w, dt_s, &mut g2))
            } else {
                (fast.step(&w, dt_s), reference.step(&w, dt_s))
            };
            // Debug prints every float to the bit (and -0.0 apart from 0.0).
            prop_assert_eq!(format!("{o1:?}"), format!("{o2:?}"), "step {}", step);
            prop_assert_eq!(format!("{:?}", fast.robots), format!("{:?}", reference.robots), "step {}", step);
        }
    }
}

/// The bound by hand: the paper's ellipse (900 x 650 mm semi-axes, centred at the origin), a
/// learning robot (reach about its rear axle `hypot(100, 70)` = 122.07 mm) and a gap of 2 mm
/// asked: it must stand more than 122.07 + 2 + 1 (slack) = 125.07 mm inside by the bound
/// `650 (1 - rho)`. On the minor axis that bound is the exact distance to the wall.
#[test]
fn clear_of_everything_by_hand_in_the_paper_ellipse() {
    let at = |x: f64, y: f64| {
        let mut w = World::new(vec![Arena::paper_ellipse(DVec2::ZERO)], Vec::new());
        w.add_robot(Chassis::LEARNING, Pose::new(x, y, 0.3), 0);
        w.clear_of_everything(0, w.robots[0].pose, 2.0, None)
    };
    assert!(at(0.0, 0.0));
    // y = 524.0: 650 - 524 = 126.0 > 125.07; y = 525.0: 125.0, not clear.
    assert!(at(0.0, 524.0));
    assert!(!at(0.0, 525.0));
    // Along the major axis the bound is conservative: 650 (1 - x / 900) > 125.07 needs
    // x < 726.8 mm, though the wall is 900 - x away there.
    assert!(at(726.0, 0.0));
    assert!(!at(728.0, 0.0));
    // Another robot near, or an obstacle near: not clear.
    let mut w = World::new(vec![Arena::paper_ellipse(DVec2::ZERO)], Vec::new());
    w.add_robot(Chassis::LEARNING, Pose::new(0.0, 0.0, 0.0), 0);
    w.add_robot(Chassis::LEARNING, Pose::new(240.0, 0.0, 0.0), 0);
    // 240 - 122.07 (the other's reach) = 117.9 mm, less than 125.07.
    assert!(!w.clear_of_everything(0, w.robots[0].pose, 2.0, None));
    let grid = RobotGrid::build(&w.robots, 0.0);
    assert!(!w.clear_of_everything(0, w.robots[0].pose, 2.0, Some(&grid)));
    let mut w = World::new(
        vec![Arena::paper_ellipse(DVec2::ZERO)],
        vec![Obstacle::Cylinder {
            centre: DVec2::new(0.0, 160.0),
            radius_mm: 40.0,
            height_mm: 120.0,
        }],
    );
    w.add_robot(Chassis::LEARNING, Pose::new(0.0, 0.0, 0.0), 0);
    // 160 - 40 = 120 mm to the pole's surface, less than 125.07.
    assert!(!w.clear_of_everything(0, w.robots[0].pose, 2.0, None));
    // And with exhaustive_contacts the shortcut is never taken.
    let mut w = World::new(vec![Arena::paper_ellipse(DVec2::ZERO)], Vec::new());
    w.add_robot(Chassis::LEARNING, Pose::new(0.0, 0.0, 0.0), 0);
    w.exhaustive_contacts = true;
    assert!(!w.clear_of_everything(0, w.robots[0].pose, 2.0, None));
}
