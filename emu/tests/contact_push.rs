//! Robots pushing robots (issue 8 item 4; the model in docs/hardware.md, "Robots pushing
//! robots"): the world's joint contact solve with each robot's motors feeling the load through
//! its tyres, stepped as `Sim` steps them (motors over a 0.4 ms quantum, then the world, then
//! the rims' speeds the tyres leave back to the motors). Nominal motors, so the expectations
//! are the motor model's force balance worked by hand, with each body's own momentum and the
//! tyres' static and kinetic traction (docs/hardware.md, "Equal grip").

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
    /// Both motors braked (low side on, windings shorted).
    fn brake() -> Self {
        Drive { motors: [DcMotor::new(P), DcMotor::new(P)], state: BridgeState::Brake, volts: 6.0 }
    }
    fn speeds(&self) -> WheelSpeeds {
        WheelSpeeds::new(self.motors[0].wheel_speed_mm_s(), self.motors[1].wheel_speed_mm_s())
    }
}

fn arena() -> World {
    arena_of(6000.0)
}

fn arena_of(side_mm: f64) -> World {
    let shape = ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(side_mm, side_mm) };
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

/// The rim force (N) a braked (shorted) motor resists with at `v` m/s: back-EMF current.
fn brake_force(v: f64) -> f64 {
    K * (P.ke_v_s_rad * P.ke_v_s_rad * K * v / P.r_ohm + P.coulomb_nm + P.b_nm_s_rad * K * v)
}

/// A sliding tyre's traction (N): 0.8 of the static (Serway and Beichner, table 5.2, rubber
/// on concrete 1.0 / 0.8), 1.108 N.
const KINETIC_N: f64 = 0.8 * TRACTION_LIMIT_N;

/// The free speed (mm/s) at full drive: 9.760 / 9.781 m/s = 997.8 mm/s.
fn free_mm_s() -> f64 {
    1000.0 * drive_force(6.0, 0.0) / (drive_force(6.0, 0.0) - drive_force(6.0, 1.0))
}

/// The rim speed (mm/s) of a full-drive motor whose tyre slides: its force equals the kinetic
/// traction, (9.760 - 1.108) / 9.781 = 884.6 mm/s.
fn slide_mm_s() -> f64 {
    1000.0 * (drive_force(6.0, 0.0) - KINETIC_N) / (drive_force(6.0, 0.0) - drive_force(6.0, 1.0))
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
    // The impact at the free speed 997.8 mm/s leaves both equal bodies at half of it and both
    // robots' tyres sliding; the floating robot's rims are pulled up by the kinetic 1.108 N
    // against 0.640 + 0.768 v (1.023 N at 498.9) and catch its body, so its tyres roll again
    // and it resists with its motors only; the pusher, still sliding (its rims at 884.6 mm/s),
    // pushes with 1.108 N a wheel: the pair speeds up to 1.108 = 0.640 + 0.768 v, v = 609.3
    // mm/s, time constant (0.6 + 0.794) kg / (2 x 0.768 N s/m) = 0.91 s (A's body, B lumped
    // with its rims as the motor model has it while its tyres roll). (The no-slip balance
    // 9.760 - 9.781 v = 0.640 + 0.768 v, 864.5 mm/s, is never reached: the kinetic traction
    // cannot bring the pair past 609.3.)
    let (c0, c1) = (coast_force(0.0), coast_force(1.0));
    let v_mm_s = 1000.0 * (KINETIC_N - c0) / (c1 - c0);
    assert!((v_mm_s - 609.3).abs() < 0.1, "{v_mm_s}");
    assert!(coast_force(free_mm_s() / 2000.0) < KINETIC_N && v_mm_s < slide_mm_s());

    // A big arena: 10 s at about 600 mm/s.
    let mut w = arena_of(20_000.0);
    let a = w.add_robot(Chassis::LEARNING, Pose::from_degrees(-9500.0, 0.0, 0.0), 0);
    let b = w.add_robot(Chassis::LEARNING, Pose::from_degrees(-8800.0, 0.0, 180.0), 0);
    let mut d = [Drive::forward(6.0), Drive::coast()];
    run(&mut w, &mut d, 9.0);
    let (xa, xb) = (w.robots[a].pose.x_mm, w.robots[b].pose.x_mm);
    run(&mut w, &mut d, 1.0);
    let (va, vb) = (w.robots[a].pose.x_mm - xa, w.robots[b].pose.x_mm - xb);
    println!("pushing a floating robot: A {va:.2} mm/s, B {vb:.2} mm/s (hand {v_mm_s:.1})");
    assert!((va - v_mm_s).abs() < 2.0, "A {va} against {v_mm_s}");
    assert!((vb - v_mm_s).abs() < 2.0, "B {vb} against {v_mm_s}");
    // Noses together (A's at x + 100, B's at x - 100).
    let gap = (w.robots[b].pose.x_mm - 100.0) - (w.robots[a].pose.x_mm + 100.0);
    assert!((0.0..0.1).contains(&gap), "gap {gap}");
    // A's rims spin at the slide speed, B's roll backwards at the ground speed.
    for m in &d[0].motors {
        assert!((m.wheel_speed_mm_s() - slide_mm_s()).abs() < 2.0, "{}", m.wheel_speed_mm_s());
    }
    for m in &d[1].motors {
        assert!((m.wheel_speed_mm_s() + v_mm_s).abs() < 2.0, "{}", m.wheel_speed_mm_s());
    }
    assert!(w.robots[a].motion.sliding[..2] == [true, true], "{:?}", w.robots[a].motion);
    assert!(!w.robots[b].motion.slides(), "{:?}", w.robots[b].motion);
    // One collision, the pusher's: B's own wheels never drove into A.
    assert_eq!((w.robots[a].collisions, w.robots[b].collisions), (1, 0));
}

#[test]
fn a_robot_at_full_drive_pushes_a_braked_robot_at_the_impacts_shared_speed() {
    // Case (a) of docs/hardware.md, "Equal grip". A meets braked B at its free speed 997.8
    // mm/s; equal bodies (0.6 kg each along the push) share it: 498.9 mm/s. B's braked rims
    // are pulled back by the kinetic traction until -(0.640 + 9.781 v) meets it, v = (1.108 -
    // 0.640) / 9.781 = 47.8 mm/s, below 498.9: B's tyres slide on. A's rims settle where
    // 9.760 - 9.781 v = 1.108, 884.6 mm/s, above 498.9: A's tyres slide on. Forces on the
    // pair: 2 x 1.108 N forward, 2 x 1.108 N back: nil, the pair keeps 498.9 mm/s.
    let shared_mm_s = free_mm_s() / 2.0;
    assert!((shared_mm_s - 498.9).abs() < 0.05, "{shared_mm_s}");
    let b_rim_mm_s =
        1000.0 * (KINETIC_N - brake_force(0.0)) / (brake_force(1.0) - brake_force(0.0));
    assert!((b_rim_mm_s - 47.8).abs() < 0.1, "{b_rim_mm_s}");
    assert!((slide_mm_s() - 884.6).abs() < 0.1, "{}", slide_mm_s());
    // The old static balance: B's tyres would hold up to 76 mm/s; below the shared speed.
    assert!(brake_force(0.0765) > TRACTION_LIMIT_N);

    let mut w = arena();
    // Noses 500 mm apart: A is at its free speed long before it meets B.
    let a = w.add_robot(Chassis::LEARNING, Pose::from_degrees(-2500.0, 0.0, 0.0), 0);
    let b = w.add_robot(Chassis::LEARNING, Pose::from_degrees(-1800.0, 0.0, 180.0), 0);
    let mut d = [Drive::forward(6.0), Drive::brake()];
    run(&mut w, &mut d, 1.5);
    let (xa, xb) = (w.robots[a].pose.x_mm, w.robots[b].pose.x_mm);
    run(&mut w, &mut d, 1.0);
    let (va, vb) = (w.robots[a].pose.x_mm - xa, w.robots[b].pose.x_mm - xb);
    println!(
        "pushing a braked robot: A {va:.2} mm/s, B {vb:.2} mm/s (hand {shared_mm_s:.1}); rims \
         A {:.1}, B {:.1} mm/s",
        d[0].motors[0].wheel_speed_mm_s(),
        d[1].motors[0].wheel_speed_mm_s()
    );
    assert!((va - shared_mm_s).abs() < 2.0, "A {va} against {shared_mm_s}");
    assert!((vb - shared_mm_s).abs() < 2.0, "B {vb} against {shared_mm_s}");
    let gap = (w.robots[b].pose.x_mm - 100.0) - (w.robots[a].pose.x_mm + 100.0);
    assert!((0.0..0.1).contains(&gap), "gap {gap}");
    for m in &d[0].motors {
        assert!((m.wheel_speed_mm_s() - slide_mm_s()).abs() < 2.0, "{}", m.wheel_speed_mm_s());
    }
    // B is pushed backwards: its rims turn back, slower than its body.
    for m in &d[1].motors {
        assert!((m.wheel_speed_mm_s() + b_rim_mm_s).abs() < 2.0, "{}", m.wheel_speed_mm_s());
    }
    for r in [a, b] {
        assert_eq!(w.robots[r].motion.sliding[..2], [true, true], "{:?}", w.robots[r].motion);
    }
    assert_eq!((w.robots[a].collisions, w.robots[b].collisions), (1, 0));
}

#[test]
fn a_robot_at_full_drive_pushes_a_floating_robot_side_on_at_the_impacts_shared_speed() {
    // Case (b). B stands heading +x at the origin (its left side at y = 70, from x = -30 to
    // 100); A comes down at it heading -y along x = 0, so the push line runs through both
    // axles (the model's centres of mass) and neither body turns. A's 0.6 kg forward meets
    // B's 0.6 kg sideways: 997.8 / 2 = 498.9 mm/s. B skids sideways (2 x 1.108 N kinetic), A's
    // tyres slide (rims at 884.6 mm/s, above 498.9): 2 x 1.108 N forward: the pair keeps
    // 498.9 mm/s. B's wheels do not turn: the push is square to them.
    let shared_mm_s = free_mm_s() / 2.0;
    let mut w = arena();
    let b = w.add_robot(Chassis::LEARNING, Pose::from_degrees(0.0, 0.0, 0.0), 0);
    // A's nose (100 mm ahead of its axle) 500 mm above B's side.
    let a = w.add_robot(Chassis::LEARNING, Pose::from_degrees(0.0, 670.0, -90.0), 0);
    let mut d = [Drive::coast(), Drive::forward(6.0)];
    run(&mut w, &mut d, 1.5);
    let (ya, yb) = (w.robots[a].pose.y_mm, w.robots[b].pose.y_mm);
    run(&mut w, &mut d, 1.0);
    let (va, vb) = (ya - w.robots[a].pose.y_mm, yb - w.robots[b].pose.y_mm);
    let (pa, pb) = (w.robots[a].pose, w.robots[b].pose);
    println!(
        "pushing side-on: A {va:.2} mm/s, B {vb:.2} mm/s (hand {shared_mm_s:.1}); A {pa:?}, \
         B {pb:?}; A's rims {:.1} mm/s",
        d[1].motors[0].wheel_speed_mm_s()
    );
    assert!((va - shared_mm_s).abs() < 2.0, "A {va} against {shared_mm_s}");
    assert!((vb - shared_mm_s).abs() < 2.0, "B {vb} against {shared_mm_s}");
    // Square, on the line, touching.
    assert!(
        pb.heading_rad.abs() < 1e-3 && (pa.heading_rad + std::f64::consts::FRAC_PI_2).abs() < 1e-3
    );
    assert!(pa.x_mm.abs() < 0.1 && pb.x_mm.abs() < 0.1, "{pa:?} {pb:?}");
    let gap = (pa.y_mm - 100.0) - (pb.y_mm + 70.0);
    assert!((0.0..0.1).contains(&gap), "gap {gap}");
    for m in &d[1].motors {
        assert!((m.wheel_speed_mm_s() - slide_mm_s()).abs() < 2.0, "{}", m.wheel_speed_mm_s());
    }
    for m in &d[0].motors {
        assert!(m.wheel_speed_mm_s().abs() < 1.0, "{}", m.wheel_speed_mm_s());
    }
    assert_eq!(w.robots[a].motion.sliding[..2], [true, true], "{:?}", w.robots[a].motion);
    assert!(w.robots[b].motion.sliding[2], "{:?}", w.robots[b].motion);
}

#[test]
fn two_equal_robots_nose_to_nose_stall() {
    // Full drive: the bodies stop at the impact (equal and opposite momenta); the rims spin on,
    // the tyres slide, the wheels spin where the motor's force falls to the kinetic traction,
    // (9.760 - 1.108) / 9.781 = 884.6 mm/s, drawing (6 - Ke K v) / R = 0.467 A. Duty 1/7
    // (6/7 V): the stalled motor's 0.846 N is below the kinetic traction, the rims stop, the
    // tyres roll again, the wheels stall, drawing (6/7) / 3 = 0.286 A.
    let slip_mm_s = slide_mm_s();
    let slip_a = (6.0 - P.ke_v_s_rad * K * slip_mm_s / 1000.0) / P.r_ohm;
    assert!((slip_mm_s - 884.6).abs() < 0.1 && (slip_a - 0.467).abs() < 1e-3, "{slip_a}");
    let low_v = 6.0 / 7.0;
    assert!(drive_force(low_v, 0.0) < KINETIC_N);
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
    // nose at full power: B goes back the 1 mm and no further, A stops at B's nose, its tyres
    // slide and its wheels spin where the motor's force is the kinetic traction, 884.6 mm/s.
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
        assert!((m.wheel_speed_mm_s() - 884.6).abs() < 2.0, "{}", m.wheel_speed_mm_s());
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
    // B was really pushed (it has no drive of its own). Not far: A meets B's side obliquely,
    // both slide after the impact, contact friction and the turn take the pair's momentum,
    // and once B's sideways skid stops its static grip (2.77 N) holds against A's sliding
    // tyres (2 x 1.108 N): about 22 mm (more than 100 mm before the bodies had their own
    // velocity and the tyres a kinetic traction).
    assert!(reference[1].0.position().distance(DVec2::new(0.0, 120.0)) > 10.0, "{reference:?}");
}
