//! The learning robot's two-channel motor driver port.
//!
//! One register per motor: MODE (coast, forward, reverse, brake) and a 4-bit SPEED level,
//! duty = SPEED / 15 at 8.333 kHz ([`Pwm::LEARNER`]). The gate decoder (a 74HC139 and
//! two 74HC08 gates per bridge, fed by the PWM comparator) only ever produces the four legal
//! gate patterns, so no register value can turn on both switches of a leg; the FAULTS register
//! still counts any shoot-through the bridge model sees.

use crate::device::Device;
use crate::error::PeripheralError;
use crate::motor::{DriveMode, MotorChannel, MotorParams, Pwm};
use crate::regs::{Register, RegisterBlock};
use crate::time::Tstates;

/// `LEFT` (+0): the left motor's mode and speed.
pub mod left {
    use crate::regs::{Access, Field, FieldValue, Register};
    pub const MODE: Field =
        Field::new("MODE", 6, 2, Access::RW, "0 coast, 1 forward, 2 reverse, 3 brake").with_values(
            &[
                FieldValue { name: "COAST", value: 0 },
                FieldValue { name: "FWD", value: 1 },
                FieldValue { name: "REV", value: 2 },
                FieldValue { name: "BRAKE", value: 3 },
            ],
        );
    pub const SPEED: Field = Field::new(
        "SPEED",
        0,
        4,
        Access::RW,
        "PWM level 0..15, duty = SPEED/15 (forward/reverse only)",
    );
    pub const REG: Register = Register::new(0, "LEFT", "left motor mode and speed", &[MODE, SPEED]);
}

/// `RIGHT` (+1): the right motor's mode and speed (the same fields as `LEFT`).
pub mod right {
    pub use super::left::{MODE, SPEED};
    use crate::regs::Register;
    pub const REG: Register =
        Register::new(1, "RIGHT", "right motor mode and speed", &[MODE, SPEED]);
}

/// `FAULTS` (+2): shoot-through attempts.
pub mod faults {
    use crate::regs::{Access, Field, Register};
    pub const COUNT: Field = Field::new("COUNT", 0, 8, Access::R, "always 0 by design");
    pub const REG: Register = Register::new(
        2,
        "FAULTS",
        "shoot-through attempts seen by both bridges (saturates at 255)",
        &[COUNT],
    );
}

/// Register table.
pub static REGISTERS: RegisterBlock = RegisterBlock {
    device: "motor",
    title: "Motor driver, two channels (left, right)",
    registers: &[left::REG, right::REG, faults::REG],
};

/// Decode a register byte into mode and level.
pub fn decode(value: u8) -> (DriveMode, u8) {
    let mode = match left::MODE.get(value) {
        0 => DriveMode::Coast,
        1 => DriveMode::Forward,
        2 => DriveMode::Reverse,
        _ => DriveMode::Brake,
    };
    (mode, left::SPEED.get(value))
}

/// Left and right channels.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct MotorDriver {
    regs: [u8; 2],
    channels: [MotorChannel; 2],
}

impl MotorDriver {
    pub const LEFT: u8 = left::REG.offset;
    pub const RIGHT: u8 = right::REG.offset;
    pub const FAULTS: u8 = faults::REG.offset;

    /// Two motors with the given parameters on the 6 V motor supply.
    pub fn new(left: MotorParams, right: MotorParams) -> Self {
        MotorDriver {
            regs: [0; 2],
            channels: [
                MotorChannel::new(Pwm::LEARNER, left, 6000.0),
                MotorChannel::new(Pwm::LEARNER, right, 6000.0),
            ],
        }
    }

    /// Two motors sampled with mismatch from `seed` (streams MOTOR_MISMATCH + 0 and + 1).
    pub fn seeded(seed: u64) -> Self {
        Self::new(MotorParams::sample(seed, 0), MotorParams::sample(seed, 1))
    }

    /// Channel 0 (left) or 1 (right).
    pub fn channel(&self, k: usize) -> Option<&MotorChannel> {
        self.channels.get(k)
    }

    /// Physical input: motor supply for both channels.
    pub fn set_supply_mv(&mut self, supply_mv: f64, now_t: Tstates) -> Result<(), PeripheralError> {
        for c in &mut self.channels {
            c.set_supply_mv(supply_mv, now_t)?;
        }
        Ok(())
    }

    /// Physical output: wheel speeds (left, right), mm/s, as of the last advance.
    pub fn wheel_speeds_mm_s(&self) -> (f64, f64) {
        (self.channels[0].wheel_speed_mm_s(), self.channels[1].wheel_speed_mm_s())
    }

    /// Physical input: the ground speeds under the two wheels (left, right) over the last
    /// `dt_s`, with the tyres' traction limit (see [`MotorChannel::apply_ground_speed`]).
    pub fn apply_ground_speeds(
        &mut self,
        ground_mm_s: (f64, f64),
        traction_n: f64,
        dt_s: f64,
        now_t: Tstates,
    ) -> (f64, f64) {
        let [l, r] = &mut self.channels;
        (
            l.apply_ground_speed(ground_mm_s.0, traction_n, dt_s, now_t),
            r.apply_ground_speed(ground_mm_s.1, traction_n, dt_s, now_t),
        )
    }

    /// Motor currents (left, right), A, as of the last advance.
    pub fn currents_a(&self) -> (f64, f64) {
        (self.channels[0].current_a(), self.channels[1].current_a())
    }

    /// Physical output: wheel travel (left, right), mm since power-on.
    pub fn wheel_travel_mm(&self) -> (f64, f64) {
        (self.channels[0].wheel_travel_mm(), self.channels[1].wheel_travel_mm())
    }
}

impl Device for MotorDriver {
    fn registers(&self) -> &'static RegisterBlock {
        &REGISTERS
    }

    fn read(&mut self, offset: u8, now_t: Tstates) -> u8 {
        self.advance_to(now_t);
        match offset {
            Self::LEFT | Self::RIGHT => self.regs[offset as usize],
            Self::FAULTS => (self.channels[0].faults() + self.channels[1].faults()).min(255) as u8,
            _ => 0xFF,
        }
    }

    fn write(&mut self, offset: u8, value: u8, now_t: Tstates) {
        const WRITABLE: [Register; 2] = [left::REG, right::REG];
        if let Some(r) = WRITABLE.get(offset as usize) {
            let k = offset as usize;
            self.regs[k] = r.apply_write(self.regs[k], value);
            let (mode, level) = decode(self.regs[k]);
            let [l, r] = &mut self.channels;
            MotorChannel::advance_pair_to(l, r, now_t);
            self.channels[k].set(mode, level, now_t);
        }
    }

    fn advance_to(&mut self, now_t: Tstates) {
        // Both wheels interleaved (the same result as one after the other).
        let [l, r] = &mut self.channels;
        MotorChannel::advance_pair_to(l, r, now_t);
    }

    fn next_event_t(&self) -> Option<Tstates> {
        None // nothing the CPU can see changes by itself
    }

    fn irq(&self) -> bool {
        false
    }
}

impl MotorDriver {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::MotorDriverState {
        crate::state::MotorDriverState {
            regs: self.regs,
            channels: [self.channels[0].state(), self.channels[1].state()],
        }
    }

    /// The driver from a saved state.
    pub fn from_state(s: &crate::state::MotorDriverState) -> Self {
        MotorDriver {
            regs: s.regs,
            channels: s.channels.clone().map(|c| MotorChannel::from_state(&c)),
        }
    }
}
