//! The Seven Dwarf's parts: two sonar pairs encoded to 4 bits, the 256-byte EEPROM look-up
//! table and the address/data layout that joins them to the mode switches and the two 4-bit
//! motor drivers ([`crate::motor::DwarfMotor`]).
//!
//! Paper: "two pairs of ultrasonic sonar transducers; each pair has a useful range of about 15
//! to 500mm. Together they produce 4 bits of information; one bit gives the direction of the
//! nearest obstacle (left or right), and the remaining three bits give the range ... Four mode
//! select switches produce another four bits ... used to address an EEPROM ... The sonar
//! sensors and look up table are read forty times a second".
//!
//! Cycle (40 Hz = every 200,000 T = 25 ms): both pairs ping at `25 ms * c`; the comparators run
//! for the 760-tick (3.04 ms, 521 mm) window; at `25 ms * c + 24,320 T` the 4 sensor bits are
//! latched, which addresses the EEPROM, whose data the motor drivers latch at the same T-state.
//!
//! Range code (3 bits, 70 mm bins from 10 mm, 7 = nothing in range):
//!
//! | code | nearest echo |
//! |---|---|
//! | 0 | below 80 mm |
//! | 1 | 80-149 mm |
//! | 2 | 150-219 mm |
//! | 3 | 220-289 mm |
//! | 4 | 290-359 mm |
//! | 5 | 360-429 mm |
//! | 6 | 430 mm and beyond (to the 521 mm window) |
//! | 7 | no echo (time-out) |

use crate::error::PeripheralError;
use crate::regs::RegisterBlock;
use crate::rng;
use crate::sonar::{EchoProfile, FrontEnd};
use crate::time::Tstates;
use rand_pcg::Pcg32;

/// One Dwarf cycle: 8 MHz / 40 Hz.
pub const CYCLE_T: Tstates = Tstates(200_000);

/// The Dwarf's sonar front end: a 4-cycle (100 us) burst so a 15 mm echo (87.5 us round trip)
/// is caught during the transmit, a 760-tick (3.04 ms) window covering 500 mm (2.915 ms).
pub const DWARF_FRONT_END: FrontEnd = FrontEnd {
    burst_cycles: 4,
    tick_t: 32,
    timeout_ticks: 760,
    v0_mv: 2000.0,
    vmin_mv: 20.0,
    tau_us: 200.0,
    crosstalk_mv: 400.0,
    ring_tau_us: 50.0,
    rise_us: 20.0,
    noise_rms_mv: 2.0,
    // The paper's 15 mm minimum range sets the clip as for the learning robot (acoustics.rs):
    // 20 + 1980 e^(-87.5 us / 200 us) = 1298 mV.
    vsat_mv: 1298.0,
};

/// T-state offset of the latch within a cycle: 760 x 32 = 24,320 T.
pub const LATCH_OFFSET_T: Tstates =
    Tstates(DWARF_FRONT_END.timeout_ticks as u64 * DWARF_FRONT_END.tick_t);

/// The 3-bit range code for the nearest echo (`None` = nothing in range).
pub fn range_code(range_mm: Option<f64>) -> u8 {
    match range_mm {
        None => 7,
        Some(r) if r.is_finite() => (((r - 10.0).max(0.0) / 70.0).floor() as u64).min(6) as u8,
        Some(_) => 7,
    }
}

/// The 4 sensor bits from the two pairs' ranges: bit 3 = 1 when the nearest obstacle is on
/// the right (right strictly nearer), bits 2..0 = [`range_code`] of the nearer one.
pub fn sensor_nibble(left_mm: Option<f64>, right_mm: Option<f64>) -> u8 {
    let (dir, near) = match (left_mm, right_mm) {
        (Some(l), Some(r)) if r < l => (1, Some(r)),
        (Some(l), _) => (0, Some(l)),
        (None, Some(r)) => (1, Some(r)),
        (None, None) => (0, None),
    };
    address::DIR.put(address::RANGE.put(0, range_code(near)), dir)
}

/// The EEPROM address: A7..A4 mode switches, A3..A0 sensor nibble.
pub fn eeprom_address(mode: u8, nibble: u8) -> u8 {
    let sensors = address::DIR.mask() | address::RANGE.mask();
    address::MODE.put(nibble & sensors, mode)
}

/// The EEPROM data split into (left, right) motor nibbles: D7..D4 left, D3..D0 right.
pub fn split_motor_data(byte: u8) -> (u8, u8) {
    let left = data::L_DIR.get(byte) << data::R_DIR.lsb | data::L_SPEED.get(byte);
    let right = byte & (data::R_DIR.mask() | data::R_SPEED.mask());
    (left, right)
}

/// Bit layout of the EEPROM address (wired, not a port: the register's offset means nothing).
pub mod address {
    use crate::regs::{Access, Field, Register};
    pub const MODE: Field = Field::new("MODE", 4, 4, Access::R, "mode select switches");
    pub const DIR: Field = Field::new("DIR", 3, 1, Access::R, "1 = nearest obstacle on the right");
    pub const RANGE: Field =
        Field::new("RANGE", 0, 3, Access::R, "range code 0..6, 7 = nothing in range");
    pub const REG: Register =
        Register::new(0, "ADDRESS", "A7..A0 of the EEPROM", &[MODE, DIR, RANGE]);
}

/// Bit layout of the EEPROM data: two 4-bit motor commands, each laid out as
/// [`crate::motor::nibble`] reads it (the right one in place, the left one four bits up).
pub mod data {
    use crate::regs::{Access, Field, Register};
    pub const L_DIR: Field =
        Field::new("L_DIR", 7, 1, Access::R, "left motor: 1 forward, 0 reverse");
    pub const L_SPEED: Field =
        Field::new("L_SPEED", 4, 3, Access::R, "left motor: 0 stop (brake), 1..7 duty/7");
    pub const R_DIR: Field =
        Field::new("R_DIR", 3, 1, Access::R, "right motor: 1 forward, 0 reverse");
    pub const R_SPEED: Field =
        Field::new("R_SPEED", 0, 3, Access::R, "right motor: 0 stop (brake), 1..7 duty/7");
    pub const REG: Register =
        Register::new(0, "DATA", "D7..D0 of the EEPROM", &[L_DIR, L_SPEED, R_DIR, R_SPEED]);
}

/// Bit layout of the EEPROM address (documentation table).
pub static ADDRESS_LAYOUT: RegisterBlock = RegisterBlock {
    device: "dwarf_address",
    title: "Seven Dwarf EEPROM address (wired, not a port)",
    registers: &[address::REG],
};

/// Bit layout of the EEPROM data (documentation table).
pub static DATA_LAYOUT: RegisterBlock = RegisterBlock {
    device: "dwarf_data",
    title: "Seven Dwarf EEPROM data = two 4-bit motor commands (wired, not a port)",
    registers: &[data::REG],
};

/// The 256-byte look-up table. Part: an AT28C16 (2K x 8 parallel EEPROM, 150 ns access) with
/// A8-A10 tied low: a CPU-less board needs parallel outputs, and 150 ns is nothing next to a
/// 25 ms cycle. Programming is done off-board; the model only loads an image.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Eeprom256 {
    #[serde(with = "crate::serde_array")]
    image: [u8; 256],
}

impl Default for Eeprom256 {
    /// Erased: every byte 0xFF.
    fn default() -> Self {
        Eeprom256 { image: [0xFF; 256] }
    }
}

impl Eeprom256 {
    /// Access time of the part, ns.
    pub const ACCESS_NS: u64 = 150;

    /// Load an image of exactly 256 bytes.
    pub fn from_image(image: &[u8]) -> Result<Self, PeripheralError> {
        let image: [u8; 256] = image
            .try_into()
            .map_err(|_| PeripheralError::ImageSize { expected: 256, got: image.len() })?;
        Ok(Eeprom256 { image })
    }

    pub fn read(&self, address: u8) -> u8 {
        self.image[address as usize]
    }

    pub fn image(&self) -> &[u8; 256] {
        &self.image
    }
}

/// The two sonar pairs (0 = left, 1 = right) and their 40 Hz 4-bit encoder.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct DwarfSonar {
    profiles: [EchoProfile; 2],
    noise: [Pcg32; 2],
    /// Next cycle whose latch has not happened.
    cycle: u64,
    nibble: u8,
    ranges_mm: [Option<f64>; 2],
    now_t: Tstates,
}

impl DwarfSonar {
    /// Pairs with noise from streams `DWARF_SONAR_NOISE + k` of `seed`. Before the first latch
    /// the sensor bits read 0b0111 (nothing in range).
    pub fn new(seed: u64) -> Self {
        DwarfSonar {
            profiles: Default::default(),
            noise: [0, 1].map(|k| rng::stream(seed, rng::DWARF_SONAR_NOISE + k)),
            cycle: 0,
            nibble: 0b0111,
            ranges_mm: [None, None],
            now_t: Tstates::ZERO,
        }
    }

    /// Physical input for pair 0 (left) or 1 (right); other indices are ignored.
    pub fn set_echo_profile(
        &mut self,
        pair: usize,
        profile: EchoProfile,
    ) -> Result<(), PeripheralError> {
        profile.validate()?;
        if let Some(p) = self.profiles.get_mut(pair) {
            *p = profile;
        }
        Ok(())
    }

    /// The latched 4 sensor bits.
    pub fn nibble(&self) -> u8 {
        self.nibble
    }

    /// The ranges the pairs measured in the last cycle (left, right).
    pub fn ranges_mm(&self) -> [Option<f64>; 2] {
        self.ranges_mm
    }

    /// Latch T-state of cycle `c`.
    pub fn latch_t(c: u64) -> Tstates {
        CYCLE_T.saturating_mul(c).saturating_add(LATCH_OFFSET_T)
    }

    /// T-state of the next latch.
    pub fn next_event_t(&self) -> Option<Tstates> {
        Some(Self::latch_t(self.cycle))
    }

    /// Catch up to `now_t`; returns true when the nibble was latched at least once.
    pub fn advance_to(&mut self, now_t: Tstates) -> bool {
        self.now_t = self.now_t.max(now_t.min(crate::time::MAX_T));
        let mut latched = false;
        // a long jump measures only the last cycle (the profiles did not change in between)
        let last_due = self.now_t.checked_sub(LATCH_OFFSET_T).map(|t| t / CYCLE_T);
        if let Some(last) = last_due {
            if last >= self.cycle {
                self.cycle = self.cycle.max(last);
            }
        }
        while Self::latch_t(self.cycle) <= self.now_t {
            for k in 0..2 {
                let ticks =
                    DWARF_FRONT_END.first_crossing(&self.profiles[k], false, &mut self.noise[k]);
                self.ranges_mm[k] = ticks.map(|t| DWARF_FRONT_END.ticks_to_mm(t));
            }
            self.nibble = sensor_nibble(self.ranges_mm[0], self.ranges_mm[1]);
            self.cycle += 1;
            latched = true;
        }
        latched
    }
}

impl DwarfSonar {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::DwarfSonarState {
        crate::state::DwarfSonarState {
            profiles: self.profiles.clone().map(|p| p.state()),
            noise: self.noise.clone(),
            cycle: self.cycle,
            nibble: self.nibble,
            ranges_mm: self.ranges_mm,
            now_t: self.now_t.0,
        }
    }

    /// The sensors from a saved state.
    pub fn from_state(s: &crate::state::DwarfSonarState) -> Self {
        DwarfSonar {
            profiles: s.profiles.clone().map(|p| EchoProfile::from_state(&p)),
            noise: s.noise.clone(),
            cycle: s.cycle,
            nibble: s.nibble,
            ranges_mm: s.ranges_mm,
            now_t: Tstates(s.now_t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_code_bins_by_hand() {
        assert_eq!(range_code(Some(15.0)), 0); // (15-10)/70 = 0.07
        assert_eq!(range_code(Some(79.9)), 0);
        assert_eq!(range_code(Some(80.0)), 1); // 70/70 = 1
        assert_eq!(range_code(Some(219.0)), 2); // 209/70 = 2.99
        assert_eq!(range_code(Some(430.0)), 6); // 420/70 = 6
        assert_eq!(range_code(Some(500.0)), 6); // 7 clamped to 6
        assert_eq!(range_code(None), 7);
        assert_eq!(range_code(Some(f64::NAN)), 7);
    }

    #[test]
    fn nibble_points_at_the_nearer_side() {
        assert_eq!(sensor_nibble(Some(300.0), Some(100.0)), 0b1001); // right, code 1
        assert_eq!(sensor_nibble(Some(100.0), Some(300.0)), 0b0001); // left
        assert_eq!(sensor_nibble(None, Some(460.0)), 0b1110);
        assert_eq!(sensor_nibble(None, None), 0b0111);
        assert_eq!(eeprom_address(0x3, 0b1001), 0x39);
        assert_eq!(split_motor_data(0xF9), (0xF, 0x9));
    }

    #[test]
    fn data_layout_is_two_motor_nibbles() {
        use crate::motor::nibble;
        for (dir, speed, up) in [(data::R_DIR, data::R_SPEED, 0), (data::L_DIR, data::L_SPEED, 4)] {
            assert_eq!((dir.lsb, dir.width), (nibble::DIR.lsb + up, nibble::DIR.width));
            assert_eq!((speed.lsb, speed.width), (nibble::SPEED.lsb + up, nibble::SPEED.width));
        }
        // by hand: 1010_0011 = left forward speed 2, right reverse speed 3
        assert_eq!(split_motor_data(0b1010_0011), (0b1010, 0b0011));
        assert_eq!(eeprom_address(0xF5, 0xFB), 0x5B);
    }

    #[test]
    fn eeprom_loads_only_256_bytes() {
        assert_eq!(
            Eeprom256::from_image(&[0; 10]),
            Err(PeripheralError::ImageSize { expected: 256, got: 10 })
        );
        let img: Vec<u8> = (0..=255).collect();
        let e = Eeprom256::from_image(&img).unwrap();
        assert_eq!(e.read(0x39), 0x39);
        assert_eq!(Eeprom256::default().read(0), 0xFF);
    }

    #[test]
    fn sonar_pairs_latch_40_times_a_second_and_cover_15_to_500_mm() {
        let mut s = DwarfSonar::new(3);
        assert_eq!(s.next_event_t(), Some(Tstates(24_320))); // 760 x 32
                                                             // 15 mm on the left: echo at 2*15/0.343 = 87.5 us, during the 100 us burst; the
                                                             // threshold is 20 + 1980 e^(-87.5/200) = 1298 mV, the echo 1000*100/15 = 6667 mV.
        s.set_echo_profile(0, EchoProfile::wall(15.0)).unwrap();
        s.set_echo_profile(1, EchoProfile::wall(500.0)).unwrap();
        assert!(s.advance_to(Tstates(24_320)));
        let [l, r] = s.ranges_mm();
        assert!((l.unwrap() - 15.0).abs() < 5.0, "{l:?}");
        assert!((r.unwrap() - 500.0).abs() < 5.0, "{r:?}");
        assert_eq!(s.nibble(), 0b0000);
        // one second later: 40 more latches
        let before = s.cycle;
        s.advance_to(Tstates(24_320 + 8_000_000));
        assert_eq!(s.cycle - before, 40);
        s.set_echo_profile(0, EchoProfile::wall(600.0)).unwrap();
        s.set_echo_profile(1, EchoProfile::none()).unwrap();
        s.advance_to(Tstates(24_320 + 8_000_000) + CYCLE_T);
        assert_eq!(s.nibble(), 0b0111, "600 mm is beyond the window: nothing in range");
    }
}
