//! The Seven Dwarf's 4-bit motor driver: 1 direction bit and 3 speed bits straight from the
//! EEPROM's data outputs (paper: "Both motor drivers require four bits of information, one bit
//! for direction and three for speed control").
//!
//! ```text
//!   bit 3    DIR    1 = forward, 0 = reverse
//!   bits 2-0 SPEED  0 = stop (brake), 1..7 = duty SPEED/7 at 8.929 kHz (Pwm::DWARF)
//! ```

use crate::motor::{DriveMode, MotorChannel, MotorParams, Pwm};
use crate::regs::{Access, Field};
use crate::time::Tstates;

/// The command's direction bit.
pub const DIR: Field = Field::new("DIR", 3, 1, Access::W, "1 = forward, 0 = reverse");
/// The command's speed bits.
pub const SPEED: Field =
    Field::new("SPEED", 0, 3, Access::W, "0 = stop (brake), 1..7 = duty SPEED/7");

/// One Dwarf motor channel.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct DwarfMotor {
    channel: MotorChannel,
    nibble: u8,
}

/// Mode and level for a 4-bit command.
pub fn decode_nibble(nibble: u8) -> (DriveMode, u8) {
    let speed = SPEED.get(nibble);
    let mode = match (speed, DIR.get(nibble) == 1) {
        (0, _) => DriveMode::Brake,
        (_, true) => DriveMode::Forward,
        (_, false) => DriveMode::Reverse,
    };
    (mode, speed)
}

impl DwarfMotor {
    /// A channel on the 6 V motor supply.
    pub fn new(params: MotorParams) -> Self {
        DwarfMotor { channel: MotorChannel::new(Pwm::DWARF, params, 6000.0), nibble: 0 }
    }

    /// The EEPROM output latch changed (only the low 4 bits are used).
    pub fn set_nibble(&mut self, nibble: u8, now_t: Tstates) {
        self.nibble = nibble & (DIR.mask() | SPEED.mask());
        let (mode, level) = decode_nibble(self.nibble);
        self.channel.set(mode, level, now_t);
    }

    pub fn nibble(&self) -> u8 {
        self.nibble
    }

    pub fn advance_to(&mut self, now_t: Tstates) {
        self.channel.advance_to(now_t);
    }

    /// [`DwarfMotor::advance_to`] for a robot's two motors at once, their PWM phases
    /// interleaved (see [`MotorChannel::advance_pair_to`]): the same result.
    pub fn advance_pair_to(left: &mut DwarfMotor, right: &mut DwarfMotor, now_t: Tstates) {
        MotorChannel::advance_pair_to(&mut left.channel, &mut right.channel, now_t);
    }

    pub fn channel(&self) -> &MotorChannel {
        &self.channel
    }

    pub fn channel_mut(&mut self) -> &mut MotorChannel {
        &mut self.channel
    }

    pub fn wheel_speed_mm_s(&self) -> f64 {
        self.channel.wheel_speed_mm_s()
    }
}

impl DwarfMotor {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::DwarfMotorState {
        crate::state::DwarfMotorState { channel: self.channel.state(), nibble: self.nibble }
    }

    /// The driver from a saved state.
    pub fn from_state(s: &crate::state::DwarfMotorState) -> Self {
        DwarfMotor { channel: MotorChannel::from_state(&s.channel), nibble: s.nibble }
    }
}
