//! Motor drivers against the motor model's hand solutions (docs/hardware.md, motor section):
//! steady wheel speed v = (Kt V/R - Tc) / (Kt Ke/R + b) / G * r_wheel and a first-order rise
//! with tau_m = J / (Kt Ke/R + b) = 40.57 ms.

use robo80_peripherals::motor::{DwarfMotor, MotorDriver, MotorParams};
use robo80_peripherals::time::Tstates;
use robo80_peripherals::Device;

const FWD: u8 = 0x40;
const REV: u8 = 0x80;
const BRAKE: u8 = 0xC0;
const SECOND_T: u64 = 8_000_000;

fn nominal() -> MotorDriver {
    MotorDriver::new(MotorParams::NOMINAL, MotorParams::NOMINAL)
}

#[test]
fn full_forward_reaches_997_8_mm_s() {
    // (0.0065*6/3 - 0.0008) / (0.0065^2/3 + 1.2e-6) = 798.26 rad/s; /20 * 25 mm = 997.8 mm/s
    let mut d = nominal();
    d.write(MotorDriver::LEFT, FWD | 15, Tstates(0));
    d.write(MotorDriver::RIGHT, REV | 15, Tstates(0));
    d.advance_to(Tstates(SECOND_T)); // 24.6 tau_m
    let (l, r) = d.wheel_speeds_mm_s();
    assert!((l - 997.8).abs() < 2.0, "{l}");
    assert!((r + 997.8).abs() < 2.0, "{r}");
}

#[test]
fn step_response_is_first_order_with_tau_m() {
    // At t = tau_m = 40.57 ms: 997.8 * (1 - e^-1) = 630.7 mm/s (the 0.2 ms electrical lag
    // shifts this by 0.5 %: 997.8 * (1 - e^-(40.37/40.57)) = 628.9).
    let mut d = nominal();
    d.write(MotorDriver::LEFT, FWD | 15, Tstates(0));
    d.advance_to(Tstates(324_560)); // 40.57 ms
    let (l, _) = d.wheel_speeds_mm_s();
    assert!((l - 629.8).abs() < 6.0, "{l}");
}

#[test]
fn duty_sets_the_average_voltage() {
    // level 6 of 15 = 40 % of 6 V = 2.4 V (slow-decay PWM is linear in the average):
    // (0.0065*2.4/3 - 0.0008) / 1.528333e-5 = 287.9 rad/s -> 359.9 mm/s
    let mut d = nominal();
    d.write(MotorDriver::LEFT, FWD | 6, Tstates(0));
    d.advance_to(Tstates(SECOND_T));
    let (l, _) = d.wheel_speeds_mm_s();
    assert!((l - 359.9).abs() < 4.0, "{l}");
    // level 1 = 0.4 V: Kt*0.4/3 = 0.87 mN m is above Tc = 0.8 mN m only at stall;
    // w = (0.000867 - 0.0008)/1.528e-5 = 4.4 rad/s -> 5.5 mm/s: it barely creeps.
    d.write(MotorDriver::LEFT, FWD | 1, Tstates(SECOND_T));
    d.advance_to(Tstates(3 * SECOND_T));
    let (l, _) = d.wheel_speeds_mm_s();
    assert!(l < 10.0, "{l}");
}

#[test]
fn brake_stops_faster_than_coast() {
    let run = |stop: u8| {
        let mut d = nominal();
        d.write(MotorDriver::LEFT, FWD | 15, Tstates(0));
        d.write(MotorDriver::LEFT, stop, Tstates(SECOND_T));
        d.advance_to(Tstates(SECOND_T + 80_000)); // 10 ms later
        d.wheel_speeds_mm_s().0
    };
    let braked = run(BRAKE);
    let coasted = run(0x00);
    // Brake: the shorted motor decays with tau_m = 40.6 ms toward -Tc/(KtKe/R+b):
    // (997.8 + 65.4) e^(-10/40.57) - 65.4 = 765.2 mm/s. Coast: only friction,
    // dw/dt = -(Tc + b w)/J = -(0.0008 + 0.00096)/6.2e-7 = -2839 rad/s^2 -> about 28 rad/s
    // (35 mm/s) lost in 10 ms.
    assert!((braked - 765.2).abs() < 8.0, "{braked}");
    assert!(coasted > 940.0 && coasted < 975.0, "{coasted}");
}

#[test]
fn mismatched_motors_drift_apart_deterministically() {
    let run = |seed| {
        let mut d = MotorDriver::seeded(seed);
        d.write(MotorDriver::LEFT, FWD | 15, Tstates(0));
        d.write(MotorDriver::RIGHT, FWD | 15, Tstates(0));
        d.advance_to(Tstates(SECOND_T));
        d.wheel_speeds_mm_s()
    };
    let (l, r) = run(11);
    assert_eq!(run(11), (l, r));
    assert!(l != r, "two sampled motors differ");
    assert!((l - 997.8).abs() < 150.0 && (r - 997.8).abs() < 150.0, "{l} {r}");
}

#[test]
fn supply_voltage_scales_speed_and_bad_values_are_rejected() {
    // 4.8 V battery straight on the motor: (0.0065*4.8/3 - 0.0008)/1.528333e-5 = 628.1 rad/s -> 785.1 mm/s
    let mut d = nominal();
    d.set_supply_mv(4800.0, Tstates(0)).unwrap();
    d.write(MotorDriver::LEFT, FWD | 15, Tstates(0));
    d.advance_to(Tstates(SECOND_T));
    assert!((d.wheel_speeds_mm_s().0 - 785.1).abs() < 2.0);
    assert!(d.set_supply_mv(f64::NAN, Tstates(0)).is_err());
    assert!(d.set_supply_mv(-5.0, Tstates(0)).is_err());
}

#[test]
fn registers_read_back_and_no_register_value_makes_a_fault() {
    let mut d = nominal();
    let mut t = 0;
    for v in 0..=255u8 {
        d.write(MotorDriver::LEFT, v, Tstates(t));
        d.write(MotorDriver::RIGHT, v.rotate_left(3), Tstates(t));
        t += 977; // not a multiple of the PWM period: every phase gets visited
        assert_eq!(
            d.read(MotorDriver::LEFT, Tstates(t)),
            v & 0xCF,
            "MODE and SPEED read back, bits 5..4 read 0"
        );
    }
    assert_eq!(d.read(MotorDriver::FAULTS, Tstates(t)), 0);
}

#[test]
fn wheel_travel_integrates_speed() {
    // From rest, full forward for 1 s: travel = v_ss (t - tau_m (1 - e^(-t/tau_m)))
    // = 997.8 * (1 - 0.04057) = 957.3 mm
    let mut d = nominal();
    d.write(MotorDriver::LEFT, FWD | 15, Tstates(0));
    d.advance_to(Tstates(SECOND_T));
    let (l, _) = d.wheel_travel_mm();
    assert!((l - 957.3).abs() < 3.0, "{l}");
}

#[test]
fn dwarf_nibble_drives_the_same_motor() {
    let mut m = DwarfMotor::new(MotorParams::NOMINAL);
    m.set_nibble(0xF, Tstates(0)); // forward, speed 7 = 100 %
    m.advance_to(Tstates(SECOND_T));
    assert!((m.wheel_speed_mm_s() - 997.8).abs() < 2.0);
    // reverse, speed 3 = 3/7 of 6 V = 2.571 V:
    // (0.0065*2.5714/3 - 0.0008)/1.528333e-5 = 312.2 rad/s -> 390.3 mm/s backwards
    m.set_nibble(0x3, Tstates(SECOND_T));
    m.advance_to(Tstates(3 * SECOND_T));
    assert!((m.wheel_speed_mm_s() + 390.3).abs() < 4.0, "{}", m.wheel_speed_mm_s());
    // speed 0 = brake, whatever the direction bit
    m.set_nibble(0x8, Tstates(3 * SECOND_T));
    m.advance_to(Tstates(4 * SECOND_T));
    assert_eq!(m.wheel_speed_mm_s(), 0.0);
}

#[test]
fn a_long_jump_keeps_the_travel() {
    // 100 s at full forward from rest: travel = 997.8 * (100 - 0.04057) = 99,739.5 mm. The
    // jump skips whole PWM periods of settled motion; the result must match the hand value.
    let mut d = nominal();
    d.write(MotorDriver::LEFT, FWD | 15, Tstates(0));
    d.advance_to(Tstates(100 * SECOND_T));
    let (l, _) = d.wheel_travel_mm();
    assert!((l - 99_739.5).abs() < 30.0, "{l}");
    assert!((d.wheel_speeds_mm_s().0 - 997.8).abs() < 2.0);
}
