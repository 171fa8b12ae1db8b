//! Infrared link budget and line of sight against hand computations.

use glam::DVec2;
use robo80_emu::world::infrared::{self, lambertian_order};
use robo80_emu::world::{Arena, ArenaShape, Chassis, IrParams, Pose, World};

#[test]
fn lambertian_orders_of_the_led_and_the_photodiode() {
    // LED, 60 degrees: -ln 2 / ln cos 30 = 0.693147 / 0.143841 = 4.8188.
    assert!((lambertian_order(60.0) - 4.8188).abs() < 1e-4);
    // Photodiode, 120 degrees: cos 60 = 1/2, so exactly 1 (a cosine response).
    assert!((lambertian_order(120.0) - 1.0).abs() < 1e-12);
}

#[test]
fn face_to_face_at_5_m_is_the_calibrated_range() {
    // Ring towards an LED axis: I0 (1 + 2 cos^m 30 + 2 cos^m 60) = I0 (1 + 1 + 2 * 0.03543)
    // = 20.709 mW/sr. At 5 m: E = 20.709e-3 / 25 = 8.2835e-4 W/m^2; one photodiode faces
    // (its neighbours are at 90 degrees: 0): P = 7.5e-6 * E = 6.2126e-9 W; i = 0.6 P =
    // 3.7276e-9 A. Eb/N0 = (i^2 / 2) / (23.1e-12^2 * 1200) = 6.9475e-18 / 6.4033e-19 = 10.850;
    // Pe = 0.5 exp(-10.850) = 9.70e-6. (The 10 mm height difference changes this by 2e-6.)
    let p = IrParams::default();
    let l = infrared::link(&Pose::default(), &Pose::from_degrees(5000.0, 0.0, 180.0), &p, true);
    assert!((l.signal_a / 3.7276e-9 - 1.0).abs() < 1e-3, "{l:?}");
    assert!((l.eb_n0 - 10.850).abs() < 0.02, "{l:?}");
    assert!((l.bit_error_probability / 9.70e-6 - 1.0).abs() < 0.03, "{l:?}");
    // At 6 m: Eb/N0 falls as d^-4: 10.85 * (5/6)^4 = 5.232, Pe = 0.5 exp(-5.232) = 2.67e-3.
    let l6 = infrared::bit_error_probability(
        &Pose::default(),
        &Pose::from_degrees(6000.0, 0.0, 180.0),
        &p,
    );
    assert!((l6 / 2.67e-3 - 1.0).abs() < 0.03, "{l6}");
}

#[test]
fn led_ring_is_nearly_uniform_and_photodiodes_add_at_45_degrees() {
    let p = IrParams::default();
    let rx = Pose::from_degrees(3000.0, 0.0, 180.0);
    let on_axis = infrared::link(&Pose::default(), &rx, &p, true).signal_a;
    // Between two LEDs (tx turned 15 degrees): 2 cos^m 15 + 2 cos^m 45 + 2 cos^m 75 =
    // 2 (0.84614 + 0.18795 + 0.00149) = 2.0712 vs 2.0709: within 0.05%.
    let between = infrared::link(&Pose::from_degrees(0.0, 0.0, 15.0), &rx, &p, true).signal_a;
    assert!((between / on_axis - 1.0).abs() < 5e-4);
    // Receiver turned 45 degrees: two photodiodes at cos 45 each: sqrt 2 = 1.4142 times.
    let rx45 = Pose::from_degrees(3000.0, 0.0, 225.0);
    let turned = infrared::link(&Pose::default(), &rx45, &p, true).signal_a;
    assert!((turned / on_axis - std::f64::consts::SQRT_2).abs() < 1e-3);
}

#[test]
fn signal_falls_as_inverse_square() {
    let p = IrParams::default();
    let s = |d: f64| {
        infrared::link(&Pose::default(), &Pose::from_degrees(d, 0.0, 180.0), &p, true).signal_a
    };
    // 16 times, less the 10 mm height difference: at 1 m the elevation is 0.01 rad, so
    // LED cos^4.8188 = 0.999759, photodiode cos = 0.99995, distance^2 1.0001: 0.99961; at
    // 4 m the same gives 0.999976. 16 * 0.99961 / 0.999976 = 15.9941.
    let ratio = s(1000.0) / s(4000.0);
    assert!((ratio - 15.9941).abs() < 1e-3, "{ratio}");
}

fn two_boxes(wall_mm: f64) -> World {
    // Arena A: [-500, 500]^2; arena B: [1500, 2500] x [-500, 500].
    let rect = |cx: f64| Arena {
        shape: ArenaShape::Rect { centre: DVec2::new(cx, 0.0), size_mm: DVec2::splat(1000.0) },
        wall_height_mm: wall_mm,
    };
    let mut w = World::new(vec![rect(0.0), rect(2000.0)], vec![]);
    w.add_robot(Chassis::LEARNING, Pose::default(), 0);
    w.add_robot(Chassis::LEARNING, Pose::from_degrees(2000.0, 0.0, 180.0), 1);
    w
}

#[test]
fn walls_below_the_line_of_sight_do_not_block() {
    // LED 125 mm, photodiode 135 mm: the line is above 120 mm everywhere.
    let w = two_boxes(120.0);
    let p = IrParams::default();
    assert!(w.ir_line_of_sight(0, 1, &p));
    assert!(w.ir_link(0, 1, &p).bit_error_probability < 1e-100);
}

#[test]
fn a_wall_higher_than_the_line_where_it_crosses_blocks() {
    // The line crosses x = 500 at t = 0.25 (height 125 + 10 * 0.25 = 127.5 mm) and x = 1500
    // at t = 0.75 (132.5 mm). A 128 mm wall blocks at the first crossing; a 127 mm wall
    // does not block either way; in the reverse direction (LED at 2000) the 128 mm wall at
    // x = 1500 is crossed at 127.5 mm: blocked too.
    let p = IrParams::default();
    assert!(!two_boxes(128.0).ir_line_of_sight(0, 1, &p));
    assert!(!two_boxes(128.0).ir_line_of_sight(1, 0, &p));
    assert!(two_boxes(127.0).ir_line_of_sight(0, 1, &p));
    let l = two_boxes(128.0).ir_link(0, 1, &p);
    assert_eq!(l.bit_error_probability, 0.5);
}

#[test]
fn a_third_robot_in_between_blocks() {
    // Robots are 140 mm high, above both the LED ring and the photodiodes.
    let mut w = two_boxes(120.0);
    w.robots[1].arena = 0;
    w.robots[1].pose = Pose::from_degrees(400.0, 0.0, 180.0);
    w.robots[0].pose = Pose::from_degrees(-400.0, 0.0, 0.0);
    let p = IrParams::default();
    assert!(w.ir_line_of_sight(0, 1, &p));
    w.add_robot(Chassis::LEARNING, Pose::from_degrees(0.0, 0.0, 90.0), 0);
    assert!(!w.ir_line_of_sight(0, 1, &p));
}

#[test]
fn paper_set_up_links_are_clear_and_practically_error_free() {
    // Robots anywhere in the two ellipses are at most 3.8 m apart; Eb/N0 there is at least
    // 10.85 * (5 / 3.8)^4 = 32.5, Pe below 5e-15.
    let mut w = World::paper_arenas();
    w.add_robot(Chassis::LEARNING, Pose::from_degrees(-1800.0, 0.0, 0.0), 0);
    w.add_robot(Chassis::LEARNING, Pose::from_degrees(1750.0, 0.0, 90.0), 1);
    let p = IrParams::default();
    let l = w.ir_link(0, 1, &p);
    assert!(l.clear);
    assert!(l.bit_error_probability < 5e-15, "{l:?}");
}

#[test]
fn a_box_taller_than_the_line_blocks_and_a_low_one_does_not() {
    // A 150 mm high box between the two arenas (x = 950..1050) is above the line (about
    // 130 mm there): blocked. A 100 mm box is below it: clear.
    let mut w = two_boxes(120.0);
    let p = IrParams::default();
    let post = |h: f64| robo80_emu::world::Obstacle::Box {
        centre: DVec2::new(1000.0, 0.0),
        size_mm: DVec2::splat(100.0),
        angle_rad: 0.0,
        height_mm: h,
    };
    w.obstacles.push(post(150.0));
    assert!(!w.ir_line_of_sight(0, 1, &p));
    w.obstacles[0] = post(100.0);
    assert!(w.ir_line_of_sight(0, 1, &p));
    // 5 m face to face: Eb/N0 = 10.85 -> 10 log10 = 10.35 dB.
    let l = infrared::link(&Pose::default(), &Pose::from_degrees(5000.0, 0.0, 180.0), &p, true);
    assert!((l.eb_n0_db() - 10.35).abs() < 0.01);
}
