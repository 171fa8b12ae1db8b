//! Looking at a motor does not change it: a channel read at arbitrary moments (register
//! reads, the world asking for wheel speeds) ends bit-identical to one read only at the end,
//! given the same inputs at the same T-states.

use robo80_peripherals::motor::{DriveMode, MotorChannel, MotorParams, Pwm};
use robo80_peripherals::time::Tstates;

fn drive(observe_every_t: Option<u64>) -> (u64, u64) {
    let mut ch = MotorChannel::new(Pwm::LEARNER, MotorParams::NOMINAL, 6000.0);
    // Inputs: full forward at 1,000 T, level 7 at 3 ms, reverse 4 at 9 ms, brake at 15 ms.
    let inputs = [
        (1_000, DriveMode::Forward, 15),
        (24_000, DriveMode::Forward, 7),
        (72_000, DriveMode::Reverse, 4),
        (120_000, DriveMode::Brake, 0),
    ];
    let end_t = 200_000;
    let mut next_input = 0;
    let mut t = 0;
    while t < end_t {
        let step = observe_every_t.unwrap_or(end_t);
        let next_t = (t + step).min(end_t);
        while next_input < inputs.len() && inputs[next_input].0 <= next_t {
            let (at, mode, level) = inputs[next_input];
            ch.set(mode, level, Tstates(at));
            next_input += 1;
        }
        ch.advance_to(Tstates(next_t));
        t = next_t;
    }
    ch.advance_to(Tstates(end_t));
    (ch.wheel_travel_mm().to_bits(), ch.wheel_speed_mm_s().to_bits())
}

#[test]
fn observing_a_motor_often_or_never_gives_the_same_bits() {
    let never = drive(None);
    for every in [7, 100, 333, 960, 4_001] {
        assert_eq!(drive(Some(every)), never, "observed every {every} T");
    }
}
