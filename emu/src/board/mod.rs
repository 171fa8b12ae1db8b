//! The machines: the learning robot (Z80 + ROM + RAM + decoded ports) and the Seven Dwarf
//! (EEPROM look-up table, no CPU). Memory and port maps are tables ([`memory`],
//! [`robo80_peripherals::portmap`]), printed into `docs/hardware.md`.
//!
//! A board meets the simulation through one trait, [`Board`]: run to a T-state (each sonar
//! ping asks the world, through [`Surroundings`], what its set hears at the ping's T-state),
//! then wheels (speeds out, loads in), infrared (bits out, bits in) and sonar (which sets, on
//! which transducers) all cross the same boundary, between runs, the same way for both
//! boards.

pub mod dwarf;
pub mod hw_inc;
pub mod learner;
pub mod memory;
pub(crate) mod spin;

pub use dwarf::{DwarfLatch, SevenDwarf};

use robo80_peripherals::motor::{MotorChannel, Pwm};

/// Whether a motor channel restored from a snapshot is one this board can have: its own PWM
/// timing, and a current and speed a 6 V motor can reach (100 A, 10 m/s at the wheel are
/// far beyond it; the physics would otherwise run on from nonsense).
pub(crate) fn check_motor(c: &MotorChannel, pwm: Pwm) -> Result<(), String> {
    if *c.pwm() != pwm {
        return Err(format!("PWM {:?}, this board's is {pwm:?}", c.pwm()));
    }
    let (i, v, s) = (c.current_a(), c.wheel_speed_mm_s(), c.wheel_travel_mm());
    if !(i.is_finite() && i.abs() <= 100.0 && v.is_finite() && v.abs() <= 10_000.0 && s.is_finite())
    {
        return Err(format!(
            "current {i} A, wheel speed {v} mm/s: not a state the motor can be in"
        ));
    }
    Ok(())
}
pub use learner::{LearnerConfig, LearnerHardware, LearningRobot};

use crate::time::Tstates;
use crate::world::Transducer;
use robo80_peripherals::ir::IrBit;
use robo80_peripherals::sonar::{Echo, EchoProfile, SonarSet};

/// A robot's electronics as the simulation sees them.
pub trait Board {
    /// Runs the electronics until `until`; a sonar ping asks `env` at its own T-state.
    fn run_until<S: Surroundings>(&mut self, until: Tstates, env: &mut S);

    /// The board's time (a CPU's last instruction may end past the `until` it was run to).
    fn now(&self) -> Tstates;

    /// Wheel outputs: the wheels' surface speeds (left, right, mm/s) at the board's time.
    fn wheel_speeds_mm_s(&mut self) -> (f64, f64);

    /// Wheel loads: the world held the robot back, so the ground under the wheels moved at
    /// `ground` (left, right, mm/s) over the last `dt_s`; the tyres pull the wheels towards it
    /// with at most `traction_n` each (see `MotorChannel::apply_ground_speed`).
    fn apply_ground_speeds(&mut self, ground: (f64, f64), traction_n: f64, dt_s: f64);

    /// Infrared out: the bits keyed up to `until`, oldest first (drains). None without a modem.
    fn take_ir_bits(&mut self, _until: Tstates) -> Vec<IrBit> {
        Vec::new()
    }

    /// Infrared in: bits as they reach the photodiodes, the link's errors already applied
    /// (the world's, the only error mechanism). Ignored without a modem.
    fn receive_ir_bits(&mut self, _bits: &[IrBit]) {}

    /// The sonar sets the board pings, in the order of its transducers.
    fn sonar_sets(&self) -> &'static [SonarSet];

    /// Where those sets' transducers sit on the body, in the same order.
    fn transducers(&self) -> Vec<Transducer>;

    /// A byte of the board's memory as its CPU would read it (none without a CPU).
    fn peek(&self, _addr: u16) -> Option<u8> {
        None
    }

    /// The sonar set whose receiver is listening at the board's time, and when its ping
    /// started, if its reading is still open: late echoes ([`Board::hear_late`]) can change
    /// it. None for a board that asks for its echoes only when it needs the reading (the
    /// Dwarf, at its latch).
    fn listening(&self) -> Option<(SonarSet, Tstates)> {
        None
    }

    /// Sound reaching the listening set `set` after the board's time that the world learnt
    /// of only now (pings other sets sent in the quantum just run), as echoes at their
    /// apparent range from that set's ping. Echoes arriving by the board's time cannot be
    /// taken (they could have changed what the board has done) and are dropped.
    fn hear_late(&mut self, _set: SonarSet, _echoes: &[Echo]) {}
}

/// What the world tells a board's sensors.
pub trait Surroundings {
    /// The echoes sonar set `set` hears from a ping starting at `t`.
    fn echo_profile(&mut self, set: SonarSet, t: Tstates) -> EchoProfile;

    /// Set `set` starts a ping at `t` (in the quantum under way): other robots can hear it
    /// (cross-talk, [`crate::world::crosstalk`]). A board calls it once per ping, at the
    /// ping's own time, whenever it asks for the echo profile.
    fn ping(&mut self, _set: SonarSet, _t: Tstates) {}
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
