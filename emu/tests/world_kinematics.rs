//! Differential-drive kinematics and collisions against hand-computed cases.

use glam::DVec2;
use proptest::prelude::*;
use robo80_emu::world::{Arena, ArenaShape, Chassis, Obstacle, Pose, WheelSpeeds, World};

const C: Chassis = Chassis::LEARNING;

fn close(a: Pose, b: Pose, tol: f64) -> bool {
    (a.x_mm - b.x_mm).abs() < tol
        && (a.y_mm - b.y_mm).abs() < tol
        && (a.heading_rad - b.heading_rad).abs() < tol
}

#[test]
fn straight_line_at_one_metre_per_second() {
    // 1000 mm/s for 0.5 s at heading 30 degrees: (500 cos 30, 500 sin 30) = (433.013, 250).
    let p = C.integrate(Pose::from_degrees(0.0, 0.0, 30.0), WheelSpeeds::new(1000.0, 1000.0), 0.5);
    assert!(close(p, Pose::from_degrees(433.0127, 250.0, 30.0), 1e-3), "{p:?}");
}

#[test]
fn spinning_in_place_turns_about_the_axle_centre() {
    // -60 / +60 mm/s on a 120 mm base: w = 120 / 120 = 1 rad/s; after pi s, half a turn.
    let p = C.integrate(Pose::default(), WheelSpeeds::new(-60.0, 60.0), std::f64::consts::PI);
    assert!(close(p, Pose::new(0.0, 0.0, std::f64::consts::PI), 1e-9), "{p:?}");
}

#[test]
fn one_wheel_stopped_pivots_about_that_wheel() {
    // Left wheel still: the robot turns about the left wheel at (0, +60). A quarter turn
    // (right wheel travels 2 pi 120 / 4 = 188.5 mm) takes the axle centre (0, 0) to (60, 60).
    let quarter_mm = std::f64::consts::TAU * 120.0 / 4.0;
    let p = C.integrate(Pose::default(), WheelSpeeds::new(0.0, quarter_mm), 1.0);
    assert!(close(p, Pose::new(60.0, 60.0, std::f64::consts::FRAC_PI_2), 1e-9), "{p:?}");
}

#[test]
fn wheel_speed_from_rpm() {
    // 382 rpm on a 50 mm wheel: 382 / 60 * pi * 50 = 1000.08 mm/s.
    assert!((C.wheel_speed_mm_s(382.0) - 1000.08).abs() < 0.01);
}

proptest! {
    #[test]
    fn arcs_compose(l in -1000.0f64..1000.0, r in -1000.0f64..1000.0, t1 in 0.0f64..0.3, t2 in 0.0f64..0.3) {
        let w = WheelSpeeds::new(l, r);
        let start = Pose::from_degrees(12.0, -34.0, 56.0);
        let two = C.integrate(C.integrate(start, w, t1), w, t2);
        let one = C.integrate(start, w, t1 + t2);
        prop_assert!(close(one, two, 1e-6), "{one:?} {two:?}");
    }
}

fn rect_world(w: f64, h: f64) -> World {
    World::new(
        vec![Arena {
            shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(w, h) },
            wall_height_mm: 120.0,
        }],
        vec![],
    )
}

#[test]
fn robot_stops_at_a_rectangular_wall_and_counts_one_collision() {
    // Facing +y in a 1000 x 1000 box: the front edge (100 mm ahead) meets y = 500, so the
    // axle stops at y = 400, whatever the step (here 40 ms = 40 mm per step at 1 m/s).
    let mut w = rect_world(1000.0, 1000.0);
    let r = w.add_robot(C, Pose::from_degrees(0.0, 0.0, 90.0), 0);
    for _ in 0..50 {
        w.step_robot(r, WheelSpeeds::new(1000.0, 1000.0), 0.04);
    }
    let b = &w.robots[r];
    assert!((b.pose.y_mm - 400.0).abs() < 0.01 && b.pose.x_mm.abs() < 1e-9, "{:?}", b.pose);
    assert_eq!(b.collisions, 1, "pushing on is one contact");
    assert!(b.in_contact);
    assert!((b.distance_mm - 400.0).abs() < 0.01);
    // Back off, drive in again: a second collision.
    w.step_robot(r, WheelSpeeds::new(-500.0, -500.0), 0.2);
    assert!(!w.robots[r].in_contact);
    for _ in 0..10 {
        w.step_robot(r, WheelSpeeds::new(1000.0, 1000.0), 0.04);
    }
    assert_eq!(w.robots[r].collisions, 2);
}

#[test]
fn no_tunnelling_through_a_thin_box_at_one_metre_per_second() {
    // A 4 mm thick plate across the path at x = 398..402; 100 ms steps move 100 mm each.
    // The nose (100 mm ahead of the axle) stops at 398: the axle at 298.
    let mut w = rect_world(2000.0, 2000.0);
    w.obstacles.push(Obstacle::Box {
        centre: DVec2::new(400.0, 0.0),
        size_mm: DVec2::new(4.0, 400.0),
        angle_rad: 0.0,
        height_mm: 120.0,
    });
    let r = w.add_robot(C, Pose::default(), 0);
    for _ in 0..10 {
        w.step_robot(r, WheelSpeeds::new(1000.0, 1000.0), 0.1);
    }
    assert!((w.robots[r].pose.x_mm - 298.0).abs() < 0.01, "{:?}", w.robots[r].pose);
    assert_eq!(w.robots[r].collisions, 1);
}

#[test]
fn a_robot_driving_into_another_pushes_it_inelastically() {
    // A at x = 0 facing +x, B at x = 400 facing -x (its nose at 300, its back at 430).
    // A's nose meets B's nose after 200 mm (20 steps of 10 mm). From then on every step is an
    // inelastic contact of two equal bodies (no motors here: B's wheels want 0 each step, A's
    // 1000 mm/s), so the pair goes at 500 mm/s: 80 more steps of 5 mm, 400 mm. A's axle ends
    // at 200 + 400 = 600, B's at 400 + 400 = 800, noses still touching. Only A drove into B.
    let mut w = rect_world(2000.0, 2000.0);
    let a = w.add_robot(C, Pose::default(), 0);
    let b = w.add_robot(C, Pose::from_degrees(400.0, 0.0, 180.0), 0);
    for _ in 0..100 {
        w.step(&[WheelSpeeds::new(1000.0, 1000.0), WheelSpeeds::default()], 0.01);
    }
    assert!((w.robots[a].pose.x_mm - 600.0).abs() < 0.05, "{:?}", w.robots[a].pose);
    assert!((w.robots[b].pose.x_mm - 800.0).abs() < 0.05, "{:?}", w.robots[b].pose);
    assert!(w.robots[a].pose.y_mm.abs() < 1e-6 && w.robots[b].pose.y_mm.abs() < 1e-6);
    assert_eq!(w.robots[a].collisions, 1);
    assert_eq!(w.robots[b].collisions, 0);
}

#[test]
fn cylinder_stops_the_robot_at_its_surface() {
    // Cylinder r = 50 at (400, 0): its nearest point to the approaching flat nose is x = 350,
    // so the axle stops at 250.
    let mut w = rect_world(2000.0, 2000.0);
    w.obstacles.push(Obstacle::Cylinder {
        centre: DVec2::new(400.0, 0.0),
        radius_mm: 50.0,
        height_mm: 120.0,
    });
    let r = w.add_robot(C, Pose::default(), 0);
    for _ in 0..100 {
        w.step_robot(r, WheelSpeeds::new(800.0, 800.0), 0.01);
    }
    assert!((w.robots[r].pose.x_mm - 250.0).abs() < 0.01, "{:?}", w.robots[r].pose);
}

#[test]
fn robot_in_paper_arena_stays_inside_while_driving_arcs_for_a_minute() {
    // Whatever it does, every footprint corner stays inside the ellipse.
    let mut w = World::paper_arenas();
    let r = w.add_robot(C, Pose::from_degrees(-1000.0, 0.0, 10.0), 0);
    for k in 0..60_000 {
        let turn = if (k / 700) % 2 == 0 { 300.0 } else { -200.0 };
        w.step_robot(r, WheelSpeeds::new(1000.0 - turn, 1000.0), 0.001);
        let fp = w.robots[r].footprint();
        assert!(w.arenas[0].contains_obb(&fp), "left the arena at step {k}");
    }
    assert!(w.robots[r].collisions > 0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Whatever the wheel speeds (up to 1 m/s) and step (up to 0.2 s, i.e. 200 mm), the robot
    /// never ends a step outside the paper ellipse or overlapping the 10 mm post in it.
    #[test]
    fn no_step_ends_in_a_wall_or_an_obstacle(
        cmds in proptest::collection::vec((-1000.0f64..1000.0, -1000.0f64..1000.0, 0.001f64..0.2), 1..60)
    ) {
        let mut w = World::paper_arenas();
        w.obstacles.push(Obstacle::Cylinder { centre: DVec2::new(-700.0, 0.0), radius_mm: 5.0, height_mm: 120.0 });
        let r = w.add_robot(C, Pose::from_degrees(-1000.0, 0.0, 0.0), 0);
        for (l, rr, dt) in cmds {
            w.step_robot(r, WheelSpeeds::new(l, rr), dt);
            prop_assert!(w.obstruction(r, w.robots[r].pose).is_none(), "{:?}", w.robots[r].pose);
        }
    }
}

#[test]
fn broken_speeds_leave_the_robot_where_it_is() {
    let mut w = World::paper_arenas();
    let r = w.add_robot(C, Pose::from_degrees(-1000.0, 0.0, 0.0), 0);
    for s in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        w.step_robot(r, WheelSpeeds::new(s, 100.0), 0.01);
        assert_eq!(w.robots[r].pose, Pose::from_degrees(-1000.0, 0.0, 0.0));
    }
}

#[test]
fn a_robot_placed_overlapping_moves_freely_until_clear() {
    // A post (r = 20) at (50, 0) stands inside the footprint (x from -30 to 100). Backing
    // 200 mm is free; driving forward again, the nose stops at the post's face x = 30, so
    // the axle at -70.
    let mut w = rect_world(2000.0, 2000.0);
    w.obstacles.push(Obstacle::Cylinder {
        centre: DVec2::new(50.0, 0.0),
        radius_mm: 20.0,
        height_mm: 120.0,
    });
    let r = w.add_robot(C, Pose::default(), 0);
    for _ in 0..100 {
        w.step_robot(r, WheelSpeeds::new(-200.0, -200.0), 0.01);
    }
    assert!((w.robots[r].pose.x_mm + 200.0).abs() < 1e-9, "{:?}", w.robots[r].pose);
    assert_eq!(w.robots[r].collisions, 0);
    for _ in 0..100 {
        w.step_robot(r, WheelSpeeds::new(500.0, 500.0), 0.01);
    }
    assert!((w.robots[r].pose.x_mm + 70.0).abs() < 0.01, "{:?}", w.robots[r].pose);
    assert_eq!(w.robots[r].collisions, 1);
}
