//! The ray cast's robot cull (`Body::may_meet_line`): a robot is left out of a ray only where
//! its footprint cannot be met, so casts (and every echo) are unchanged.

use glam::DVec2;
use proptest::prelude::*;
use robo80_emu::world::{Chassis, Pose, World};

fn one_robot(pose: Pose) -> World {
    let mut w = World::new(Vec::new(), Vec::new());
    w.add_robot(Chassis::LEARNING, pose, 0);
    w
}

#[test]
fn a_line_is_culled_only_beyond_the_reach_circle() {
    // The learning chassis: back -30, front 100, width 140 about the rear axle, so its reach
    // is hypot(100, 70) = 122.066 mm; the cull keeps 1 mm (and 1e-9 of the coordinates) more.
    let w = one_robot(Pose::new(0.0, 0.0, 0.0));
    let body = &w.robots[0];
    let along_x = DVec2::X;
    // Lines y = c parallel to x, from far left.
    let line = |y: f64| body.may_meet_line(DVec2::new(-1000.0, y), along_x);
    assert!(line(0.0));
    assert!(line(70.0)); // the footprint's side itself
    assert!(line(122.0)); // inside the circle, outside the footprint: kept (a bound)
    assert!(line(123.0)); // within the 1 mm clearance: kept
    assert!(!line(123.1));
    assert!(!line(-124.0));
    // A direction that is not a unit vector is judged by the line's distance all the same.
    assert!(!body.may_meet_line(DVec2::new(-1000.0, 130.0), along_x * 3.0));
    assert!(body.may_meet_line(DVec2::new(-1000.0, 100.0), along_x * 3.0));
    // Nothing is culled on a NaN.
    assert!(body.may_meet_line(DVec2::new(f64::NAN, 500.0), along_x));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]
    /// Wherever the footprint's own ray test finds a hit, the line is kept: rays from anywhere
    /// within 3 m, aimed at points within 250 mm of the robot (hits, grazes of the corners,
    /// near misses) or anywhere.
    #[test]
    fn every_hit_line_is_kept(
        x in -2000.0f64..2000.0, y in -2000.0f64..2000.0, heading in -7.0f64..7.0,
        ox in -3000.0f64..3000.0, oy in -3000.0f64..3000.0,
        ax in -250.0f64..250.0, ay in -250.0f64..250.0,
        free_angle in -7.0f64..7.0, aimed: bool,
    ) {
        let w = one_robot(Pose::new(x, y, heading));
        let body = &w.robots[0];
        let origin = DVec2::new(ox, oy);
        let dir = if aimed {
            let to = DVec2::new(x + ax, y + ay) - origin;
            prop_assume!(to.length() > 1e-3);
            to.normalize()
        } else {
            DVec2::from_angle(free_angle)
        };
        if body.footprint().ray(origin, dir).is_some() {
            prop_assert!(body.may_meet_line(origin, dir));
        }
        // And through the world's cast, which culls.
        let reference = body.footprint().ray(origin, dir);
        prop_assert_eq!(w.cast_ray(origin, dir, None).map(|(h, _)| h), reference);
    }
}
