//! Contact: sliding along walls, turning on the spot against them, stalling and slipping
//! wheels, collisions counted once, against hand-worked expectations.

use glam::DVec2;
use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Machine, Sim, SimOptions};
use robo80_emu::world::{Arena, ArenaShape, Chassis, Pose, WheelSpeeds, World, TRACTION_LIMIT_N};
use robo80_emu::Tstates;
use robo80_peripherals::motor::driver::MotorDriver;
use robo80_peripherals::motor::MotorParams;
use robo80_peripherals::Device;

const C: Chassis = Chassis::LEARNING;
/// The simulation's world step (one lockstep quantum).
const DT_S: f64 = 0.0004;

/// A 3000 x 1000 mm box centred at the origin: walls at x = +-1500, y = +-500.
fn long_box() -> World {
    World::new(
        vec![Arena {
            shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(3000.0, 1000.0) },
            wall_height_mm: 120.0,
        }],
        vec![],
    )
}

#[test]
fn a_robot_driven_into_a_wall_at_an_angle_slides_along_it() {
    // Heading 30 degrees towards the wall y = 500 at 500 mm/s. The front-left corner meets
    // the wall first, 100 mm ahead of the axle and 70 mm to the left: pushed back there, the
    // robot yaws away from the wall (the corner's normal force has a lever arm about the
    // axle) until its left side lies along the wall, then it runs on at full speed with the
    // side touching: the axle at y = 500 - 70 = 430, heading 0.
    let mut w = long_box();
    let r = w.add_robot(C, Pose::from_degrees(-1200.0, 250.0, 30.0), 0);
    let mut hit_x = None;
    for _ in 0..(3.0 / DT_S) as usize {
        let out = w.step_robot(r, WheelSpeeds::new(500.0, 500.0), DT_S);
        if out.new_collision && hit_x.is_none() {
            hit_x = Some(w.robots[r].pose.x_mm);
        }
        assert!(w.obstruction(r, w.robots[r].pose).is_none());
    }
    let b = &w.robots[r];
    let hit_x = hit_x.expect("it reached the wall");
    assert!(b.pose.heading_wrapped().to_degrees().abs() < 1.0, "{:?}", b.pose);
    assert!((b.pose.y_mm - 430.0).abs() < 0.5, "{:?}", b.pose);
    // It kept going along the wall: from the hit, 3 s at 500 mm/s is 1500 mm less the
    // approach (250 mm of y at 30 degrees is 500 mm of path) and the turn: well over 600 mm.
    assert!(b.pose.x_mm - hit_x > 600.0, "slid {:.0} mm", b.pose.x_mm - hit_x);
    assert_eq!(b.collisions, 1, "sliding along the wall is one contact");
    assert!(b.in_contact);
}

#[test]
fn a_robot_spinning_on_the_spot_against_a_wall_keeps_turning() {
    // Left side flat against the wall y = 500 (axle at 430 - 0.01), spinning left at
    // -300/+300 mm/s: w = 600 / 120 = 5 rad/s, 10 rad in 2 s if nothing held it. The front
    // corner swings into the wall; the contact pushes the body off it (the wheels roll the
    // axle away) and it turns on. It cannot drift far: once the axle is the reach of the
    // footprint (hypot(100, 70) = 122 mm) from the wall it spins free, so the axle stays
    // within 122 mm of the wall. (A rigid robot whose tyres never skidded
    // could not turn left at all here: the front corner moves into the wall whatever the
    // wheels do; the tyres' sideways grip, 2.8 N, gives way to the contact.)
    let mut w = long_box();
    let start = Pose::from_degrees(0.0, 429.99, 0.0);
    let r = w.add_robot(C, start, 0);
    let mut turned = 0.0;
    for _ in 0..(2.0 / DT_S) as usize {
        let before = w.robots[r].pose.heading_rad;
        w.step_robot(r, WheelSpeeds::new(-300.0, 300.0), DT_S);
        turned += w.robots[r].pose.heading_rad - before;
        assert!(w.obstruction(r, w.robots[r].pose).is_none());
    }
    // Held back only while a corner presses the wall: more than a whole turn in 2 s.
    assert!(turned > std::f64::consts::TAU, "turned {turned:.2} rad of 10");
    let y = w.robots[r].pose.y_mm;
    assert!((500.0 - 122.1..430.0).contains(&y), "axle at y {y:.1} mm");
    assert!(w.robots[r].collisions >= 1);
}

#[test]
fn a_robot_driving_square_into_a_wall_stops_there_and_backs_away() {
    let mut w = long_box();
    let r = w.add_robot(C, Pose::from_degrees(1300.0, 0.0, 0.0), 0);
    // Nose 100 mm ahead of the axle: it stops with the nose at the wall x = 1500.
    let mut last = WheelSpeeds::default();
    for _ in 0..(1.0 / DT_S) as usize {
        last = w.step_robot(r, WheelSpeeds::new(800.0, 800.0), DT_S).speeds;
    }
    assert!((w.robots[r].pose.x_mm - 1400.0).abs() < 0.05, "{:?}", w.robots[r].pose);
    assert!(w.robots[r].pose.heading_rad.abs() < 1e-9);
    assert!(last.left_mm_s.abs() < 1e-6 && last.right_mm_s.abs() < 1e-6, "{last:?}");
    for _ in 0..(0.5 / DT_S) as usize {
        let s = w.step_robot(r, WheelSpeeds::new(-400.0, -400.0), DT_S).speeds;
        assert_eq!(s, WheelSpeeds::new(-400.0, -400.0), "nothing holds it back");
    }
    assert!((w.robots[r].pose.x_mm - 1200.0).abs() < 0.05, "{:?}", w.robots[r].pose);
    assert!(!w.robots[r].in_contact);
    assert_eq!(w.robots[r].collisions, 1);
}

/// One learning robot whose CPU only halts (DI; HALT), in a 1000 x 1000 box, facing the
/// wall x = +500 with its nose 50 mm from it; the test sets the motor registers itself.
fn halted_robot_facing_a_wall() -> Sim {
    let dir = std::env::temp_dir().join(format!("robo80-contact-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rom = dir.join("halt.bin");
    std::fs::write(&rom, [0xF3, 0x76]).unwrap();
    let toml = format!(
        "seed = 5\nduration_s = 10.0\n\
         [[arena]]\nshape = \"rect\"\nx_mm = 0.0\ny_mm = 0.0\nsize_x_mm = 1000.0\nsize_y_mm = 1000.0\n\
         [[robot]]\nkind = \"learning\"\nrom = {:?}\nx_mm = 350.0\ny_mm = 0.0\nheading_deg = 0.0\nir_channel = 0\narena = 0\n",
        rom.display().to_string()
    );
    let sc = Scenario::parse(&toml, "wall.toml").unwrap_or_else(|e| panic!("{e}"));
    Sim::new(&sc, SimOptions::default()).unwrap()
}

/// Sets both motors' MODE/SPEED register at the simulation's time.
fn drive(sim: &mut Sim, value: u8) {
    let t = sim.now;
    let Machine::Learning(r) = &mut sim.robots[0].machine else { unreachable!() };
    r.hw.motors.write(MotorDriver::LEFT, value, t);
    r.hw.motors.write(MotorDriver::RIGHT, value, t);
}

fn motors(sim: &mut Sim) -> &mut MotorDriver {
    let Machine::Learning(r) = &mut sim.robots[0].machine else { unreachable!() };
    &mut r.hw.motors
}

/// Steady wheel speed (mm/s) of a motor whose tyre slips at `traction_n`, fed `volts`:
/// `Kt (V - Ke w) / R - b w = Tc + F r / G`, solved for w.
fn slipping_speed_mm_s(p: &MotorParams, volts: f64, traction_n: f64) -> f64 {
    let k = p.ke_v_s_rad;
    let load_nm = p.coulomb_nm + traction_n * p.wheel_radius_mm / 1000.0 / p.gear_ratio;
    let w = (k * volts / p.r_ohm - load_nm) / (k * k / p.r_ohm + p.b_nm_s_rad);
    w / p.gear_ratio * p.wheel_radius_mm
}

#[test]
fn pushing_a_wall_at_full_power_the_tyres_slip_at_low_power_the_wheels_stall() {
    const FORWARD: u8 = 0x40;
    const REVERSE: u8 = 0x80;
    let mut sim = halted_robot_facing_a_wall();
    // Full forward (SPEED 15 = 100 % duty, 6 V steady on the motor) for 1.5 s: the nose
    // reaches the wall (x = 500 - 100 = 400 for the axle) within 0.2 s and pushes.
    drive(&mut sim, FORWARD | 15);
    sim.run_until(Tstates::from_ms(1500), |_| {});
    let x = sim.world.robots[0].pose.x_mm;
    assert!((x - 400.0).abs() < 0.05, "axle at {x}");
    assert_eq!(sim.world.robots[0].collisions, 1);
    // The motor could push 9.8 N at the rim; the tyre grips 1.38 N, so the wheel spins on at
    // the speed where the motor's torque has fallen to the traction (about 857 mm/s, 0.52 A,
    // against 998 mm/s and 0.27 A running free, 2 A stalled).
    for k in 0..2 {
        let ch = motors(&mut sim).channel(k).unwrap().clone();
        let p = *ch.params();
        let v = slipping_speed_mm_s(&p, 6.0, TRACTION_LIMIT_N);
        let i = (6.0 - p.ke_v_s_rad * v / p.wheel_radius_mm * p.gear_ratio) / p.r_ohm;
        assert!((ch.wheel_speed_mm_s() - v).abs() < 0.01 * v, "{} vs {v}", ch.wheel_speed_mm_s());
        assert!((ch.current_a() - i).abs() < 0.02 * i, "{} vs {i}", ch.current_a());
        assert!(v < 0.9 * p.steady_speed_mm_s(6.0));
    }
    // SPEED 2 (duty 2/15): the stalled motor's torque, 2/15 * Kt V / R - Tc = 0.93 mN m, gives
    // 0.75 N at the rim, under the traction: the wheel stops; the mean current over a PWM
    // period is then duty * V / R (no back e.m.f.), 0.27 A.
    drive(&mut sim, FORWARD | 2);
    sim.run_until(Tstates::from_ms(2500), |_| {});
    assert!((sim.world.robots[0].pose.x_mm - 400.0).abs() < 0.05);
    for k in 0..2 {
        let ch = motors(&mut sim).channel(k).unwrap().clone();
        let p = *ch.params();
        assert!(ch.wheel_speed_mm_s().abs() < 1.0, "{}", ch.wheel_speed_mm_s());
        let period = ch.pwm().period_t();
        let t0 = sim.now - sim.now % period;
        let mean: f64 =
            (0..period.0).map(|dt| ch.probe_at(t0 + dt).current_a()).sum::<f64>() / period.0 as f64;
        let stall = 2.0 / 15.0 * 6.0 / p.r_ohm;
        assert!((mean - stall).abs() < 0.03 * stall, "{mean} A vs {stall} A");
    }
    // Reversed, it backs away at full speed: 0.5 s later (12 motor time constants) it is
    // about 450 mm back, short of the far wall (axle x = -470).
    drive(&mut sim, REVERSE | 15);
    sim.run_until(Tstates::from_ms(3000), |_| {});
    let x = sim.world.robots[0].pose.x_mm;
    assert!((-470.0..0.0).contains(&x), "axle at {x}");
    let (l, r) = motors(&mut sim).wheel_speeds_mm_s();
    assert!(l < -900.0 && r < -900.0, "{l} {r}");
    assert_eq!(sim.world.robots[0].collisions, 1);
    assert!(!sim.world.robots[0].in_contact);
    // One collision event, with the contact point on the wall and the approach speed.
    let ev: Vec<_> = sim.events.iter().filter(|e| e.what.starts_with("collision")).collect();
    assert_eq!(ev.len(), 1, "{ev:?}");
    assert!(ev[0].what.contains("wall0 at x_mm 500.0"), "{}", ev[0].what);
}
