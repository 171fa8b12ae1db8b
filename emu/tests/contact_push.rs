//! Robots pushing robots (issue 8 item 4; the model in docs/hardware.md, "Robots pushing
//! robots"): the world's joint contact solve with each robot's motors feeling the load through
//! its tyres, stepped as `Sim` steps them (motors over a 0.4 ms quantum, then the world, then
//! the ground speeds back to the motors with at most the traction). Nominal motors, so the
//! expectations are the motor model's force balance worked by hand.

use robo80_emu::world::{
    Arena, ArenaShape, Chassis, DVec2, Pose, WheelSpeeds, World, TRACTION_LIMIT_N,
};
use robo80_peripherals::motor::{BridgeState, DcMotor, MotorParams};

const DT_S: f64 = 0.0004;
const P: MotorParams = MotorParams::NOMINAL;

struct Drive {
    motors: [DcMotor; 2],
    state: BridgeState,
    volts: f64,
}

impl Drive {
    /// Both motors forward at a mean `volts` (slow-decay PWM averages to duty times 6 V).
    fn forward(volts: f64) -> Self {
        Drive { motors: [DcMotor::new(P), DcMotor::new(P)], state: BridgeState::Drive(1), volts }
    }
    /// Both motors floating (H-bridge off): an unpowered robot.
    fn coast() -> Self {
        Drive { motors: [DcMotor::new(P), DcMotor::new(P)], state: BridgeState::Coast, volts: 6.0 }
    }
    fn speeds(&self) -> WheelSpeeds {
        WheelSpeeds::new(self.motors[0].wheel_speed_mm_s(), self.motors[1].wheel_speed_mm_s())
    }
}

fn arena() -> World {
    let shape = ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(6000.0, 6000.0) };
    World::new(vec![Arena { shape, wall_height_mm: 120.0 }], vec![])
}

/// One quantum as `Sim::end_quantum` does it.
fn quantum(w: &mut World, drives: &mut [Drive]) {
    for d in drives.iter_mut() {
        for m in &mut d.motors {
            m.step(d.state, d.volts, DT_S);
        }
    }
    let speeds: Vec<WheelSpeeds> = drives.iter().map(Drive::speeds).collect();
    let out = w.step(&speeds, DT_S);
    for (i, d) in drives.iter_mut().enumerate() {
        if out[i].speeds != speeds[i] {
            d.motors[0].apply_ground_speed(out[i].speeds.left_mm_s, TRACTION_LIMIT_N, DT_S);
            d.motors[1].apply_ground_speed(out[i].speeds.right_mm_s, TRACTION_LIMIT_N, DT_S);
        }
    }
}

fn run(w: &mut World, drives: &mut [Drive], seconds: f64) {
    for _ in 0..(seconds / DT_S).round() as usize {
        quantum(w, drives);
    }
}

/// G / r (1/m): rim force per motor torque, motor speed per ground speed.
const K: f64 = 20.0 / 0.025;

/// The rim force (N) of a motor driven at mean `volts` with its wheel rolling at `v` m/s.
fn drive_force(volts: f64, v: f64) -> f64 {
    let w = K * v;
    K * (P.ke_v_s_rad * (volts - P.ke_v_s_rad * w) / P.r_ohm - P.coulomb_nm - P.b_nm_s_rad * w)
}

/// The rim force (N) a floating motor resists with at `v` m/s: gearbox friction only.
fn coast_force(v: f64) -> f64 {
    K * (P.coulomb_nm + P.b_nm_s_rad * K * v)
}

#[test]
fn the_hand_formulas_are_the_documented_numbers() {
    // docs/hardware.md: 9.760 - 9.781 v at full drive, 0.640 + 0.768 v floating.
    assert!((drive_force(6.0, 0.0) - 9.760).abs() < 1e-3);
    assert!((drive_force(6.0, 1.0) - (9.760 - 9.781)).abs() < 1e-3);
    assert!((coast_force(0.0) - 0.640).abs() < 1e-9);
    assert!((coast_force(1.0) - 1.408).abs() < 1e-3);
    assert!((TRACTION_LIMIT_N - 1.385).abs() < 1e-3);
}

#[test]
fn a_robot_pushes_an_unpowered_robot_at_the_speed_the_force_balance_gives() {
    // Linear in v: 9.760 - 9.781 v = 0.640 + 0.768 v, v = 864.5 mm/s; the pusher's tyres
    // carry 1.304 N, below the traction, so nothing slips.
    let (f0, f1) = (drive_force(6.0, 0.0), drive_force(6.0, 1.0));
    let (c0, c1) = (coast_force(0.0), coast_force(1.0));
    let v_mm_s = 1000.0 * (f0 - c0) / ((f0 - f1) + (c1 - c0));
    assert!((v_mm_s - 864.5).abs() < 0.1, "{v_mm_s}");
    assert!(coast_force(v_mm_s / 1000.0) < TRACTION_LIMIT_N);

    let mut w = arena();
    let a = w.add_robot(Chassis::LEARNING, Pose::from_degrees(-2500.0, 0.0, 0.0), 0);
    let b = w.add_robot(Chassis::LEARNING, Pose::from_degrees(-2100.0, 0.0, 180.0), 0);
    let mut d = [Drive::forward(6.0), Drive::coast()];
    run(&mut w, &mut d, 1.5);
    let (xa, xb) = (w.robots[a].pose.x_mm, w.robots[b].pose.x_mm);
    run(&mut w, &mut d, 1.0);
    let (va, vb) = (w.robots[a].pose.x_mm - xa, w.robots[b].pose.x_mm - xb);
    println!("pushing a floating robot: A {va:.2} mm/s, B {vb:.2} mm/s (hand {v_mm_s:.1})");
    assert!((va - v_mm_s).abs() < 2.0, "A {va} against {v_mm_s}");
    assert!((vb - v_mm_s).abs() < 2.0, "B {vb} against {v_mm_s}");
    // Noses together (A's at x + 100, B's at x - 100), no slip: rims at the ground speed.
    let gap = (w.robots[b].pose.x_mm - 100.0) - (w.robots[a].pose.x_mm + 100.0);
    assert!((0.0..0.1).contains(&gap), "gap {gap}");
    for m in d[0].motors.iter().chain(&d[1].motors) {
        assert!((m.wheel_speed_mm_s().abs() - v_mm_s).abs() < 2.0, "{}", m.wheel_speed_mm_s());
    }
    assert!(d[1].motors[0].wheel_speed_mm_s() < 0.0, "B is pushed backwards");
    // One collision, the pusher's: B's own wheels never drove into A.
    assert_eq!((w.robots[a].collisions, w.robots[b].collisions), (1, 0));
}

#[test]
fn two_equal_robots_nose_to_nose_stall() {
    // Full drive: neither body moves; each motor's 9.76 N beats its tyres' 1.385 N, so the
    // wheels spin where the force falls to the traction, (9.760 - 1.385) / 9.781 = 856.3 mm/s,
    // drawing (6 - Ke K v) / R = 0.516 A, as against a wall. Duty 1/7 (6/7 V): the stalled
    // motor's 0.846 N is below the traction, the wheels stall, drawing (6/7) / 3 = 0.286 A.
    let slip_mm_s = 1000.0 * (drive_force(6.0, 0.0) - TRACTION_LIMIT_N)
        / (drive_force(6.0, 0.0) - drive_force(6.0, 1.0));
    let slip_a = (6.0 - P.ke_v_s_rad * K * slip_mm_s / 1000.0) / P.r_ohm;
    assert!((slip_mm_s - 856.3).abs() < 0.2 && (slip_a - 0.516).abs() < 1e-3);
    let low_v = 6.0 / 7.0;
    assert!(drive_force(low_v, 0.0) < TRACTION_LIMIT_N);
    let stall_a = low_v / P.r_ohm;
    for (volts, rim_mm_s, amps) in [(6.0, slip_mm_s, slip_a), (low_v, 0.0, stall_a)] {
        let mut w = arena();
        let a = w.add_robot(Chassis::LEARNING, Pose::from_degrees(0.0, 0.0, 0.0), 0);
        let b = w.add_robot(Chassis::LEARNING, Pose::from_degrees(230.0, 0.0, 180.0), 0);
        let mut d = [Drive::forward(volts), Drive::forward(volts)];
        run(&mut w, &mut d, 1.5);
        let (xa, xb) = (w.robots[a].pose.x_mm, w.robots[b].pose.x_mm);
        run(&mut w, &mut d, 1.0);
        println!(
            "nose to nose at {volts:.2} V: A at {:.3}, B at {:.3}; rims {:.1} mm/s, {:.3} A",
            w.robots[a].pose.x_mm,
            w.robots[b].pose.x_mm,
            d[0].motors[0].wheel_speed_mm_s(),
            d[0].motors[0].current_a()
        );
        // They met in the middle (noses at 115) and stay there.
        assert!((w.robots[a].pose.x_mm - 15.0).abs() < 0.05, "{:?}", w.robots[a].pose);
        assert!((w.robots[b].pose.x_mm - 215.0).abs() < 0.05, "{:?}", w.robots[b].pose);
        assert!(
            (w.robots[a].pose.x_mm - xa).abs() < 1e-3 && (w.robots[b].pose.x_mm - xb).abs() < 1e-3
        );
        for m in d.iter().flat_map(|d| &d.motors) {
            assert!((m.wheel_speed_mm_s() - rim_mm_s).abs() < 2.0, "{}", m.wheel_speed_mm_s());
            assert!((m.current_a() - amps).abs() < 0.01, "{} A against {amps}", m.current_a());
        }
        assert_eq!((w.robots[a].collisions, w.robots[b].collisions), (1, 1));
    }
}

#[test]
fn a_robot_pushing_a_robot_into_a_wall_stalls() {
    // B (floating) stands with its back 1 mm from the east wall (x = 3000), A drives into its
    // nose at full power: B goes back the 1 mm and no further, A stops at B's nose and its
    // wheels slip at 856.3 mm/s as against a wall.
    let mut w = arena();
    let a = w.add_robot(Chassis::LEARNING, Pose::from_degrees(2739.0, 0.0, 0.0), 0);
    let b = w.add_robot(Chassis::LEARNING, Pose::from_degrees(2969.0, 0.0, 180.0), 0);
    let mut d = [Drive::forward(6.0), Drive::coast()];
    run(&mut w, &mut d, 1.5);
    let xa = w.robots[a].pose.x_mm;
    run(&mut w, &mut d, 1.0);
    let (pa, pb) = (w.robots[a].pose, w.robots[b].pose);
    println!(
        "into the wall: A at {:.3}, B at {:.3}, A's rims {:.1} mm/s",
        pa.x_mm,
        pb.x_mm,
        d[0].motors[0].wheel_speed_mm_s()
    );
    assert!(pb.x_mm + 30.0 < 3000.0 && pb.x_mm + 30.0 > 2999.9, "B's back at {}", pb.x_mm + 30.0);
    assert!(((pb.x_mm - 100.0) - (pa.x_mm + 100.0)).abs() < 0.1, "noses {pa:?} {pb:?}");
    assert!((pa.x_mm - xa).abs() < 1e-3, "A moved {}", pa.x_mm - xa);
    for m in &d[0].motors {
        assert!((m.wheel_speed_mm_s() - 856.3).abs() < 2.0, "{}", m.wheel_speed_mm_s());
    }
    // A met B once; B, its rims turned backwards by the push, met the wall once.
    assert_eq!((w.robots[a].collisions, w.robots[b].collisions), (1, 1));
    assert_eq!(w.robots[b].touching, vec![robo80_emu::world::Target::Wall(0)]);
}

/// Three robots: A drives obliquely into floating B's side, C turns into both; `order` says
/// which world index each gets. Returns every pose and wheel speed by role, after 2 s.
fn three(order: [usize; 3]) -> Vec<(Pose, WheelSpeeds, u64)> {
    let poses = [
        Pose::from_degrees(-300.0, 0.0, 20.0),
        Pose::from_degrees(0.0, 120.0, 90.0),
        Pose::from_degrees(150.0, 300.0, -120.0),
    ];
    let mut w = arena();
    let mut make = [Some(Drive::forward(6.0)), Some(Drive::coast()), Some(Drive::forward(4.0))];
    // Add in world-index order.
    let mut drives = Vec::new();
    for idx in 0..3 {
        let role = order.iter().position(|&o| o == idx).unwrap();
        w.add_robot(Chassis::LEARNING, poses[role], 0);
        drives.push(make[role].take().unwrap());
    }
    // C turns: its right motor at 2 V.
    let c = order[2];
    let mut contacts = 0;
    for _ in 0..5000 {
        // C's two motors at different voltages: step its right one separately.
        for (i, d) in drives.iter_mut().enumerate() {
            for (k, m) in d.motors.iter_mut().enumerate() {
                let v = if i == c && k == 1 { 2.0 } else { d.volts };
                m.step(d.state, v, DT_S);
            }
        }
        let speeds: Vec<WheelSpeeds> = drives.iter().map(Drive::speeds).collect();
        let out = w.step(&speeds, DT_S);
        for (i, d) in drives.iter_mut().enumerate() {
            if out[i].speeds != speeds[i] {
                contacts += 1;
                d.motors[0].apply_ground_speed(out[i].speeds.left_mm_s, TRACTION_LIMIT_N, DT_S);
                d.motors[1].apply_ground_speed(out[i].speeds.right_mm_s, TRACTION_LIMIT_N, DT_S);
            }
        }
    }
    assert!(contacts > 1000, "the robots should push each other: {contacts}");
    order.iter().map(|&i| (w.robots[i].pose, drives[i].speeds(), w.robots[i].collisions)).collect()
}

#[test]
fn swapping_the_robots_indices_gives_the_same_motion_bit_for_bit() {
    let reference = three([0, 1, 2]);
    println!("{reference:?}");
    for order in [[1, 0, 2], [2, 1, 0], [0, 2, 1], [1, 2, 0], [2, 0, 1]] {
        assert_eq!(three(order), reference, "order {order:?}");
    }
    // B was really pushed (it has no drive of its own).
    assert!(reference[1].0.position().distance(DVec2::new(0.0, 120.0)) > 100.0, "{reference:?}");
}
