//! robo80-peripherals: the devices of the learning robot and the Seven Dwarf, seen the way a
//! firmware engineer sees them (port registers, bits, interrupt lines, timing in T-states) and
//! driven by plain physical data on the other side.
//!
//! The crate knows no CPU behaviour and no world. Every device:
//! - declares its port registers as data ([`regs::RegisterBlock`]), printed into
//!   `docs/hardware.md` by [`docs`];
//! - is advanced lazily: [`Device::advance_to`] catches it up to a T-state, and
//!   [`Device::next_event_t`] says when it next changes something the CPU can see, so a CPU in
//!   HALT can skip straight there;
//! - raises a level interrupt line ([`Device::irq`]) that the board feeds into the
//!   [`intc::InterruptController`].
//!
//! Time is [`time::Tstates`], T-states of the 8 MHz clock (1 T = 125 ns), see [`time`]: every
//! T-state the API takes or returns (`now_t`, `next_event_t`, a ping's `done_t`, a bit's `t`)
//! is one. The type is the core's (`robo80_z80::Tstates`, re-exported as
//! [`time::Tstates`]): the bus stamps each cycle with it and the board hands that stamp to the
//! device unchanged, so CPU and devices share one clock type and nothing converts between
//! them. The crate depends on `robo80-z80` for this type only; that crate has no dependency
//! of its own (serde behind its feature, on here because the devices' state types derive
//! serde), so the devices pull in nothing else. A third crate holding only the clock would
//! have made the core depend on something for its own `Tstates`. Inside a device, sub-T-state
//! fractions (the UART's thirds) and counts stay plain `u64`. The saved state
//! ([`state`]) keeps plain `u64` fields: the snapshot file does not change with the type.
//! Randomness comes only from seeded generators, one stream per source, see [`rng`].
//!
//! ```
//! use robo80_peripherals::{Device, sonar::{Sonar, SonarSet, EchoProfile, Echo}, time::Tstates};
//! let mut sonar = Sonar::new(Default::default(), 42);
//! sonar.set_echo_profile(SonarSet::Forward, EchoProfile::wall(500.0));
//! sonar.write(Sonar::CTRL, 0x04 | SonarSet::Forward as u8, Tstates::ZERO); // START on set 0
//! let done_t = sonar.next_event_t().unwrap();
//! sonar.advance_to(done_t);
//! let count = u16::from_le_bytes([sonar.read(Sonar::RANGE_LO, done_t), sonar.read(Sonar::RANGE_HI, done_t)]);
//! let range_mm = robo80_peripherals::sonar::count_to_mm(count);
//! assert!((range_mm - 500.0).abs() < 5.0);
//! ```

pub mod device;
pub mod docs;
pub mod dwarf;
pub mod error;
pub mod intc;
pub mod ir;
pub mod motor;
pub mod panel;
pub mod portmap;
pub mod regs;
pub mod rng;
mod serde_array;
pub mod sonar;
pub mod state;
pub mod time;
pub mod timer;

pub use device::Device;
pub use error::PeripheralError;
