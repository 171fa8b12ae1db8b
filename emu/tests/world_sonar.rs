//! Sonar echo profiles against known geometry.

use glam::DVec2;
use robo80_emu::world::sonar::{beam_gain, Echo};
use robo80_emu::world::{
    Arena, ArenaShape, Chassis, Obstacle, Pose, SonarParams, Transducer, World,
};

fn rect_world(w: f64, h: f64) -> World {
    World::new(
        vec![Arena {
            shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(w, h) },
            wall_height_mm: 120.0,
        }],
        vec![],
    )
}

fn profile(w: &World, robot: usize, t: &Transducer) -> Vec<Echo> {
    let mut out = Vec::new();
    w.echo_profile(robot, t, &SonarParams::default(), &mut out);
    out
}

fn strongest(echoes: &[Echo]) -> Echo {
    *echoes.iter().max_by(|a, b| a.amplitude.total_cmp(&b.amplitude)).unwrap()
}

#[test]
fn beam_is_minus_6_db_at_its_half_width() {
    // 40 degree beam: 0.5 at +/-20 degrees, 1/16 at +/-40 degrees.
    assert!((beam_gain(20f64.to_radians(), 40.0) - 0.5).abs() < 1e-12);
    assert!((beam_gain(-40f64.to_radians(), 40.0) - 1.0 / 16.0).abs() < 1e-12);
}

#[test]
fn flat_wall_ahead_gives_one_echo_at_its_distance() {
    // 2000 x 2000 box, robot at x = 0 facing +x: forward transducer at x = 100, wall at
    // 1000: 900 mm. Off-axis rays hit at 900 / cos(phi) > 900, so the nearest is the axis.
    let mut w = rect_world(2000.0, 2000.0);
    let r = w.add_robot(Chassis::LEARNING, Pose::default(), 0);
    let e = profile(&w, r, &Transducer::learning_robot()[0]);
    assert_eq!(e.len(), 1, "{e:?}");
    assert!((e[0].range_mm - 900.0).abs() < 1.0, "{e:?}");
    // Amplitude by hand: path 1.8 m -> 1/1.8 = 0.5556; absorption 10^(-1.3 * 1.8 / 20)
    // = 0.7637; surface: lobe 1 + diffuse 0.02 -> 1.02. 0.5556 * 0.7637 * 1.02 = 0.4328.
    assert!((e[0].amplitude - 0.4328).abs() < 1e-3, "{e:?}");
}

#[test]
fn flat_wall_at_several_distances_within_a_millimetre() {
    for (x, expect) in [(-300.0, 1200.0), (250.0, 650.0), (700.0, 200.0), (850.0, 50.0)] {
        let mut w = rect_world(2000.0, 3000.0);
        let r = w.add_robot(Chassis::LEARNING, Pose::new(x, 123.0, 0.0), 0);
        let e = profile(&w, r, &Transducer::learning_robot()[0]);
        assert!((e[0].range_mm - expect).abs() < 1.0, "x {x}: {e:?}");
    }
}

#[test]
fn echo_amplitude_falls_with_spreading_and_absorption() {
    // Ratio for 300 mm vs 600 mm: spreading 2x, absorption 10^(1.3 * 0.6 / 20) = 1.0939:
    // 2.1878.
    let amp = |range: f64| {
        let mut w = rect_world(2000.0, 2000.0);
        let r = w.add_robot(Chassis::LEARNING, Pose::new(900.0 - range, 0.0, 0.0), 0);
        profile(&w, r, &Transducer::learning_robot()[0])[0].amplitude
    };
    assert!((amp(300.0) / amp(600.0) - 2.1878).abs() < 1e-3);
}

#[test]
fn paper_ellipse_from_the_centre_along_the_major_axis() {
    // Robot at the arena centre facing +x: the forward transducer is 100 mm out, the wall
    // 900 mm: the echo at 800 mm. The nearer wall points off-axis (e.g. 855 mm from the
    // centre at 20 degrees) are oblique and return no separate echo.
    let mut w = World::paper_arenas();
    let r = w.add_robot(Chassis::LEARNING, Pose::new(-1000.0, 0.0, 0.0), 0);
    let e = profile(&w, r, &Transducer::learning_robot()[0]);
    assert_eq!(e.len(), 1, "{e:?}");
    assert!((e[0].range_mm - 800.0).abs() < 1.0, "{e:?}");
    // Along the minor axis: 650 - 100 = 550 mm.
    w.robots[r].pose.heading_rad = std::f64::consts::FRAC_PI_2;
    let e = profile(&w, r, &Transducer::learning_robot()[0]);
    assert!((strongest(&e).range_mm - 550.0).abs() < 1.0, "{e:?}");
}

#[test]
fn cylinder_ahead_is_the_nearest_echo_and_the_wall_is_behind_it() {
    // Cylinder r = 50 at (400, 0), transducer at x = 100: echo at 400 - 50 - 100 = 250 mm.
    // The wall at 1000 is seen past the cylinder's edges (off axis: farther than 900).
    let mut w = rect_world(2000.0, 2000.0);
    w.obstacles.push(Obstacle::Cylinder {
        centre: DVec2::new(400.0, 0.0),
        radius_mm: 50.0,
        height_mm: 120.0,
    });
    let r = w.add_robot(Chassis::LEARNING, Pose::default(), 0);
    let e = profile(&w, r, &Transducer::learning_robot()[0]);
    assert!((e[0].range_mm - 250.0).abs() < 1.0, "{e:?}");
    assert!(e.iter().skip(1).all(|x| x.range_mm > 900.0), "{e:?}");
    assert!(e.len() >= 2, "{e:?}");
}

#[test]
fn another_robot_is_seen_by_the_front_left_set() {
    // Learner at the origin; its front-left set is at body (95, 45) facing +45 degrees, so
    // in the world at (95, 45). Put robot B's flat back facing that set 300 mm out along the
    // 45-degree line: B's back edge (30 mm behind its axle) at distance 300 means B's axle
    // at (95, 45) + 330 (cos 45, sin 45), heading 45 degrees. Reflectivity 0.7.
    let mut w = rect_world(4000.0, 4000.0);
    let a = w.add_robot(Chassis::LEARNING, Pose::default(), 0);
    let d = DVec2::from_angle(std::f64::consts::FRAC_PI_4);
    let axle = DVec2::new(95.0, 45.0) + d * 330.0;
    w.add_robot(Chassis::LEARNING, Pose::new(axle.x, axle.y, std::f64::consts::FRAC_PI_4), 0);
    let e = profile(&w, a, &Transducer::learning_robot()[1]);
    assert!((e[0].range_mm - 300.0).abs() < 1.0, "{e:?}");
    // 0.7 * 1.02 / 0.6 * 10^(-1.3 * 0.6 / 20) = 1.19 * 0.9142 = 1.0879.
    assert!((e[0].amplitude - 1.0879).abs() < 2e-3, "{e:?}");
}

#[test]
fn oblique_wall_outside_the_beam_returns_only_a_weak_echo() {
    // A long corridor (the far walls are beyond the 3 m cut-off), robot facing 50 degrees
    // off the right wall's normal: the specular point is outside the +/-40 degree fan. The
    // strongest ray is the fan's edge (phi = -40, psi = 10 degrees): lobe exp(-(10/8)^2) =
    // 0.2096, diffuse 0.02 cos 10 = 0.0197; gain 1/16; range from the transducer at
    // (64.28, 76.60): (1000 - 64.28) / cos 10 = 950.2 mm; spreading 1 / 1.9004 = 0.5262;
    // absorption 10^(-1.3 * 1.9004 / 20) = 0.7524. 0.2293 / 16 * 0.5262 * 0.7524 = 0.005674.
    let mut w = rect_world(2000.0, 20000.0);
    let r = w.add_robot(Chassis::LEARNING, Pose::from_degrees(0.0, 0.0, 50.0), 0);
    let e = profile(&w, r, &Transducer::learning_robot()[0]);
    let s = strongest(&e);
    assert!((s.amplitude / 0.005674 - 1.0).abs() < 0.01, "{e:?}");
    assert!((s.range_mm - 950.2).abs() < 0.5, "{e:?}");
}

#[test]
fn tilted_walls_read_within_5_mm_of_the_perpendicular_distance() {
    // Robot turned by `tilt` in front of the wall x = 1000: the transducer at
    // (100 cos t, 100 sin t) is 1000 - 100 cos t from the wall along its normal. The echo
    // comes from the strongest ray, a little off the normal, so it reads slightly long
    // (at 20 degrees: d / cos 3 deg, +0.14%); the paper asks for 5 mm.
    for tilt in [0.0f64, 5.0, 10.0, 15.0, 20.0, 25.0] {
        let mut w = rect_world(2000.0, 20000.0);
        let r = w.add_robot(Chassis::LEARNING, Pose::from_degrees(0.0, 0.0, tilt), 0);
        let d = 1000.0 - 100.0 * tilt.to_radians().cos();
        let e = strongest(&profile(&w, r, &Transducer::learning_robot()[0]));
        assert!(e.range_mm >= d - 1e-6 && e.range_mm - d < 5.0, "tilt {tilt}: {e:?} vs {d}");
    }
}

#[test]
fn a_wall_touching_the_nose_gives_a_finite_echo() {
    // Nose at 999 mm, wall at 1000: range 1 mm, spreading held at the 20 mm round trip:
    // 1 / 0.02 = 50, times 1.02 (lobe + diffuse) and absorption over 20 mm (0.997): 50.85.
    let mut w = rect_world(2000.0, 2000.0);
    let r = w.add_robot(Chassis::LEARNING, Pose::new(899.0, 0.0, 0.0), 0);
    let e = profile(&w, r, &Transducer::learning_robot()[0]);
    assert!((e[0].range_mm - 1.0).abs() < 1e-6, "{e:?}");
    assert!((e[0].amplitude - 50.85).abs() < 0.05, "{e:?}");
}

proptest::proptest! {
    /// From any point on the ellipse's major axis, facing either vertex, the vertex is a
    /// specular point (its normal lies along the axis): the echo is at the distance to it.
    #[test]
    fn ellipse_vertex_echo_from_anywhere_on_the_axis(axle in -740.0f64..740.0, backwards: bool) {
        let mut w = World::paper_arenas();
        let heading = if backwards { std::f64::consts::PI } else { 0.0 };
        let r = w.add_robot(Chassis::LEARNING, Pose::new(-1000.0 + axle, 0.0, heading), 0);
        let e = profile(&w, r, &Transducer::learning_robot()[0]);
        // Transducer 100 mm ahead of the axle; the vertex 900 mm from the centre.
        let expect = if backwards { 900.0 + axle - 100.0 } else { 900.0 - axle - 100.0 };
        let s = strongest(&e);
        proptest::prop_assert!((s.range_mm - expect).abs() < 1.0, "{:?} vs {}", e, expect);
    }
}
