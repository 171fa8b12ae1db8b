//! The machines: the learning robot (Z80 + ROM + RAM + decoded ports) and the Seven Dwarf
//! (EEPROM look-up table, no CPU). Memory and port maps are tables ([`memory`],
//! [`robo80_peripherals::portmap`]), printed into `docs/hardware.md`.
//!
//! A board meets the world through [`Surroundings`]: what each sonar set would hear at a given
//! T-state. Motor outputs (wheel speeds) and IR bits are read from the devices by the
//! simulation between runs.

pub mod dwarf;
pub mod learner;
pub mod memory;

pub use dwarf::{DwarfLatch, SevenDwarf};
pub use learner::{LearnerConfig, LearnerHardware, LearningRobot};

use crate::time::Tstates;
use robo80_peripherals::sonar::{EchoProfile, SonarSet};

/// What the world tells a board's sensors.
pub trait Surroundings {
    /// The echoes sonar set `set` hears from a ping starting at `t`.
    fn echo_profile(&mut self, set: SonarSet, t: Tstates) -> EchoProfile;
}

/// Open space: no echo ever comes back.
#[derive(Clone, Copy, Debug, Default)]
pub struct OpenSpace;

impl Surroundings for OpenSpace {
    fn echo_profile(&mut self, _set: SonarSet, _t: Tstates) -> EchoProfile {
        EchoProfile::none()
    }
}

/// Fixed echo profiles per set: for tests and bench set-ups with known geometry.
#[derive(Clone, Debug, Default)]
pub struct FixedEchoes(pub [EchoProfile; 3]);

impl Surroundings for FixedEchoes {
    fn echo_profile(&mut self, set: SonarSet, _t: Tstates) -> EchoProfile {
        self.0[set as usize].clone()
    }
}

/// A board cannot be built as asked.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BoardError {
    #[error("ROM image is {len} bytes; the EPROM holds {max}")]
    RomTooBig { len: usize, max: usize },
    #[error("IR channel {0} does not exist (0..=4)")]
    BadChannel(u8),
    #[error("EEPROM image is {len} bytes; the Dwarf's EEPROM holds 256")]
    EepromSize { len: usize },
}
