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
//! Cycle (40 Hz = every 200,000 ticks of the Dwarf's own 8 MHz crystal = 25 ms): both pairs
//! ping at the cycle's start; the comparators run for the 760-tick (3.04 ms, 521 mm) window;
//! 24,320 crystal ticks after the start the 4 sensor bits are latched, which addresses the
//! EEPROM, whose data the motor drivers latch at the same T-state. Where those instants fall on
//! the simulation's clock is the Dwarf's [`DwarfClock`]: its power-on phase and its crystal's
//! frequency error.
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

/// The largest crystal error a Dwarf's clock takes, in parts per billion (+/-100 ppm: an
/// HC-49 crystal's +/-30 ppm tolerance at 25 C, +/-50 ppm over temperature and some years of
/// ageing, all at their worst).
pub const MAX_CRYSTAL_PPB: i64 = 100_000;

/// The crystal error a Dwarf draws when none is given: uniform within +/-30 ppm, the 25 C
/// tolerance of a 1997 HC-49/U 8 MHz crystal (docs/hardware.md, "Seven Dwarf").
pub const DRAWN_CRYSTAL_PPB: i64 = 30_000;

/// The largest power-on phase any allowed crystal error admits: one cycle at +100 ppm is
/// floor(200,000 / 1.0001) = 199,980 T, so a phase is at most 199,979 T.
pub const MAX_PHASE_T: u64 = 199_979;

const PPB: u128 = 1_000_000_000;

/// Where a Dwarf's cycles fall on the simulation's clock (docs/hardware.md, "Seven Dwarf").
///
/// The Dwarf counts ticks of its own crystal, `8 MHz x (1 + crystal_ppb / 10^9)`; its tick k
/// happens at simulation T-state `phase_t + floor(k x 10^9 / (10^9 + crystal_ppb))`. Cycle n
/// pings at its tick `200,000 n` and latches at tick `200,000 n + 24,320`. Exact integer
/// arithmetic (u128): no drift from rounding, a pure function of the two numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct DwarfClock {
    /// T-states from the simulation's start to the first ping (cycle 0).
    pub phase_t: u64,
    /// The crystal's frequency error, parts per billion (positive: fast).
    pub crystal_ppb: i64,
}

impl Default for DwarfClock {
    /// The ideal clock: first ping at T = 0, no crystal error (every Dwarf in lockstep).
    fn default() -> Self {
        DwarfClock { phase_t: 0, crystal_ppb: 0 }
    }
}

impl DwarfClock {
    /// The power-on clock of a Dwarf with `seed`, from its own stream
    /// [`rng::DWARF_CLOCK`] (so no other stream moves): first the crystal error, uniform
    /// within +/-[`DRAWN_CRYSTAL_PPB`], then the phase, uniform over one cycle of that
    /// crystal. A value given (the scenario's `crystal_ppm`, `phase_t`) replaces its draw;
    /// both numbers are drawn either way so one key does not move the other's draw.
    pub fn power_on(seed: u64, phase_t: Option<u64>, crystal_ppb: Option<i64>) -> Self {
        let mut rng = rng::stream(seed, rng::DWARF_CLOCK);
        let (u_ppb, u_phase) = (rng::uniform01(&mut rng), rng::uniform01(&mut rng));
        let span = 2 * DRAWN_CRYSTAL_PPB + 1;
        let drawn_ppb = ((u_ppb * span as f64) as i64).min(span - 1) - DRAWN_CRYSTAL_PPB;
        let crystal_ppb = crystal_ppb.unwrap_or(drawn_ppb).clamp(-MAX_CRYSTAL_PPB, MAX_CRYSTAL_PPB);
        let period = DwarfClock { phase_t: 0, crystal_ppb }.period_floor_t();
        let drawn_phase = ((u_phase * period as f64) as u64).min(period - 1);
        DwarfClock { phase_t: phase_t.unwrap_or(drawn_phase).min(period - 1), crystal_ppb }
    }

    /// Why this clock cannot run, if it cannot, as (field, reason): the error beyond
    /// +/-[`MAX_CRYSTAL_PPB`], or the phase not below one cycle of this crystal.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if self.crystal_ppb.unsigned_abs() > MAX_CRYSTAL_PPB as u64 {
            return Err((
                "crystal_ppb",
                format!("{} is beyond +/-{MAX_CRYSTAL_PPB} (100 ppm)", self.crystal_ppb),
            ));
        }
        let period = self.period_floor_t();
        if self.phase_t >= period {
            return Err((
                "phase_t",
                format!("{} is not below one cycle of this crystal, {period} T", self.phase_t),
            ));
        }
        Ok(())
    }

    /// The cycle's length in whole T-states (cycle 1's ping minus cycle 0's).
    pub fn period_floor_t(&self) -> u64 {
        (CYCLE_T.0 as u128 * PPB / self.den()) as u64
    }

    /// 10^9 + the error (the error clamped to its bounds: a positive denominator).
    fn den(&self) -> u128 {
        (PPB as i128 + self.crystal_ppb.clamp(-MAX_CRYSTAL_PPB, MAX_CRYSTAL_PPB) as i128) as u128
    }

    /// Simulation T-state of the Dwarf's crystal tick `k`, saturating at `u64::MAX`: beyond
    /// the end of time ([`crate::time::MAX_T`], where `advance_to` clamps), so a catch-up
    /// loop to `MAX_T` ends. Clamped at `MAX_T` itself, every later cycle's latch would be
    /// due at `MAX_T` and `advance_to(MAX_T)` would never return.
    pub fn tick_t(&self, k: u64) -> Tstates {
        let t = (k as u128 * PPB / self.den()).saturating_add(self.phase_t as u128);
        Tstates(t.min(u64::MAX as u128) as u64)
    }

    /// The last crystal tick at or before simulation T-state `t` (None before tick 0).
    /// Tick k is at or before t when floor(k 10^9 / den) <= t - phase, that is when
    /// k 10^9 < (t - phase + 1) den: k = floor(((t - phase + 1) den - 1) / 10^9).
    pub fn last_tick_by(&self, t: Tstates) -> Option<u64> {
        let u = t.0.checked_sub(self.phase_t)? as u128;
        Some((((u + 1) * self.den() - 1) / PPB).min(u64::MAX as u128) as u64)
    }

    /// T-state of cycle `c`'s ping.
    pub fn ping_t(&self, c: u64) -> Tstates {
        self.tick_t(c.saturating_mul(CYCLE_T.0))
    }

    /// T-state of cycle `c`'s latch.
    pub fn latch_t(&self, c: u64) -> Tstates {
        self.tick_t(c.saturating_mul(CYCLE_T.0).saturating_add(LATCH_OFFSET_T.0))
    }

    /// The first cycle whose ping is at or after `t`.
    pub fn first_ping_from(&self, t: Tstates) -> u64 {
        match t.0.checked_sub(1).and_then(|before| self.last_tick_by(Tstates(before))) {
            None => 0,
            Some(k) => k / CYCLE_T.0 + 1,
        }
    }

    /// The last cycle whose latch is at or before `t` (None before cycle 0's latch).
    pub fn last_latch_by(&self, t: Tstates) -> Option<u64> {
        let k = self.last_tick_by(t)?;
        Some(k.checked_sub(LATCH_OFFSET_T.0)? / CYCLE_T.0)
    }
}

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
    clock: DwarfClock,
}

impl DwarfSonar {
    /// Pairs with noise from streams `DWARF_SONAR_NOISE + k` of `seed`, on the ideal clock
    /// (first ping at T = 0, no crystal error). Before the first latch the sensor bits read
    /// 0b0111 (nothing in range).
    pub fn new(seed: u64) -> Self {
        Self::with_clock(seed, DwarfClock::default())
    }

    /// Pairs as [`DwarfSonar::new`], cycling on `clock`.
    pub fn with_clock(seed: u64, clock: DwarfClock) -> Self {
        DwarfSonar {
            profiles: Default::default(),
            noise: [0, 1].map(|k| rng::stream(seed, rng::DWARF_SONAR_NOISE + k)),
            cycle: 0,
            nibble: 0b0111,
            ranges_mm: [None, None],
            now_t: Tstates::ZERO,
            clock,
        }
    }

    /// The clock the pairs cycle on.
    pub fn clock(&self) -> DwarfClock {
        self.clock
    }

    /// The next cycle whose latch has not happened.
    pub fn cycle(&self) -> u64 {
        self.cycle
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

    /// T-state of the next latch.
    pub fn next_event_t(&self) -> Option<Tstates> {
        Some(self.clock.latch_t(self.cycle))
    }

    /// Catch up to `now_t`; returns true when the nibble was latched at least once.
    pub fn advance_to(&mut self, now_t: Tstates) -> bool {
        self.now_t = self.now_t.max(now_t.min(crate::time::MAX_T));
        let mut latched = false;
        // a long jump measures only the last cycle (the profiles did not change in between)
        if let Some(last) = self.clock.last_latch_by(self.now_t) {
            self.cycle = self.cycle.max(last);
        }
        while self.clock.latch_t(self.cycle) <= self.now_t {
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
            clock: crate::state::DwarfClockState {
                phase_t: self.clock.phase_t,
                crystal_ppb: self.clock.crystal_ppb,
            },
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
            clock: DwarfClock { phase_t: s.clock.phase_t, crystal_ppb: s.clock.crystal_ppb },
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
    fn a_dwarf_clock_pings_and_latches_where_worked_by_hand() {
        // Phase 12,345 T, crystal +25 ppm: tick k at 12,345 + floor(k / 1.000025).
        let c = DwarfClock { phase_t: 12_345, crystal_ppb: 25_000 };
        // Cycle 0: ping at tick 0 = 12,345; latch at tick 24,320: 24,320 / 1.000025 =
        // 24,319.392, floor 24,319, + 12,345 = 36,664.
        assert_eq!(c.ping_t(0), Tstates(12_345));
        assert_eq!(c.latch_t(0), Tstates(36_664));
        // Cycle 1: 200,000 / 1.000025 = 199,995.000125 -> 212,340; 224,320 / 1.000025 =
        // 224,314.392 -> 236,659.
        assert_eq!(c.ping_t(1), Tstates(212_340));
        assert_eq!(c.latch_t(1), Tstates(236_659));
        assert_eq!(c.period_floor_t(), 199_995);
        // Cycle 48,000 (20 minutes): 9.6e9 / 1.000025 = 9.6e9 (1 - x + x^2 - x^3), x = 2.5e-5:
        // 9.6e9 - 240,000 + 6 - 0.00015 = 9,599,760,005.99985 -> 9,599,772,350: 240,000 T
        // (30 ms, 1.2 cycles) ahead of the ideal clock, 25 ppm of 1,200 s. Nothing lost to
        // rounding on the way (a sum of rounded periods, 199,995 x 48,000, would be 6 T early).
        assert_eq!(c.ping_t(48_000), Tstates(9_599_772_350));
        // A slow crystal, -30 ppm, phase 0: 200,000 / 0.99997 = 200,006.00018 -> 200,006.
        let slow = DwarfClock { phase_t: 0, crystal_ppb: -30_000 };
        assert_eq!(slow.ping_t(1), Tstates(200_006));
        // The ideal clock is the old lockstep schedule: c x 200,000 and + 24,320.
        let ideal = DwarfClock::default();
        assert_eq!((ideal.ping_t(7), ideal.latch_t(7)), (Tstates(1_400_000), Tstates(1_424_320)));
        // The inverses agree with the schedule on both sides of every instant.
        for clock in [c, slow, ideal] {
            for n in [0, 1, 2, 47_999, 48_000] {
                let (p, l) = (clock.ping_t(n), clock.latch_t(n));
                assert_eq!(clock.first_ping_from(p), n);
                assert_eq!(clock.first_ping_from(p + Tstates(1)), n + 1);
                assert_eq!(clock.last_latch_by(l), Some(n));
                assert_eq!(clock.last_latch_by(l - Tstates(1)), n.checked_sub(1));
            }
        }
        assert_eq!(c.first_ping_from(Tstates(0)), 0);
        assert_eq!(c.last_latch_by(Tstates(12_344)), None);
        // The sensors latch on this clock.
        let mut s = DwarfSonar::with_clock(3, c);
        assert_eq!(s.next_event_t(), Some(Tstates(36_664)));
        assert!(!s.advance_to(Tstates(36_663)));
        assert!(s.advance_to(Tstates(36_664)));
        assert_eq!(s.next_event_t(), Some(Tstates(236_659)));
    }

    #[test]
    fn a_dwarf_clock_is_refused_out_of_its_bounds() {
        assert!(DwarfClock { phase_t: 199_994, crystal_ppb: 25_000 }.check().is_ok());
        // one cycle of this crystal is 199,995 T
        let e = DwarfClock { phase_t: 199_995, crystal_ppb: 25_000 }.check().unwrap_err();
        assert_eq!(e.0, "phase_t");
        let e = DwarfClock { phase_t: 0, crystal_ppb: -100_001 }.check().unwrap_err();
        assert_eq!(e.0, "crystal_ppb");
        // MAX_PHASE_T is below one cycle at the fastest allowed crystal: 200,000 / 1.0001 =
        // 199,980.002 -> 199,980.
        let fastest = DwarfClock { phase_t: MAX_PHASE_T, crystal_ppb: MAX_CRYSTAL_PPB };
        assert_eq!(fastest.period_floor_t(), 199_980);
        assert!(fastest.check().is_ok());
        // A hostile phase saturates, never overflows.
        assert!(DwarfClock { phase_t: 0, crystal_ppb: i64::MIN }.check().is_err());
        let far = DwarfClock { phase_t: u64::MAX, crystal_ppb: 0 };
        assert!(far.check().is_err());
        assert_eq!(far.ping_t(u64::MAX), Tstates(u64::MAX));
    }

    #[test]
    fn a_jump_to_the_end_of_time_returns_on_any_crystal() {
        // advance_to clamps at MAX_T; every cycle's latch past it must lie beyond MAX_T, or
        // the catch-up loop would latch forever (it did while tick_t clamped at MAX_T: the
        // no_panic proptest's jump to u64::MAX - 1 hung on a fast crystal).
        for ppb in [-MAX_CRYSTAL_PPB, -1, 0, 1, 25_000, MAX_CRYSTAL_PPB] {
            let mut s = DwarfSonar::with_clock(3, DwarfClock { phase_t: 12_345, crystal_ppb: ppb });
            assert!(s.advance_to(Tstates(u64::MAX - 1)), "{ppb} ppb: it latched on the way");
            let next = s.next_event_t().unwrap();
            assert!(next > crate::time::MAX_T, "{ppb} ppb: next latch {next:?} past the end");
            assert!(!s.advance_to(crate::time::MAX_T), "{ppb} ppb: nothing more is due");
        }
    }

    #[test]
    fn power_on_draws_are_repeatable_bounded_and_per_seed() {
        assert_eq!(DwarfClock::power_on(11, None, None), DwarfClock::power_on(11, None, None));
        // 2,000 seeds: the error uniform within +/-30 ppm (mean 0, standard deviation
        // 30,000 / sqrt 3 = 17,321 ppb: the mean's standard error 387), the phase uniform
        // over one cycle (mean 100,000 T, standard error 57,735 / sqrt 2,000 = 1,291).
        let clocks: Vec<DwarfClock> =
            (0..2000).map(|s| DwarfClock::power_on(s, None, None)).collect();
        let phases: std::collections::BTreeSet<u64> = clocks.iter().map(|c| c.phase_t).collect();
        assert!(phases.len() > 1990, "different seeds, different phases: {}", phases.len());
        assert!(clocks.iter().all(|c| c.crystal_ppb.abs() <= 30_000 && c.check().is_ok()));
        let mean_ppb = clocks.iter().map(|c| c.crystal_ppb as f64).sum::<f64>() / 2000.0;
        let mean_phase = clocks.iter().map(|c| c.phase_t as f64).sum::<f64>() / 2000.0;
        assert!(mean_ppb.abs() < 4.0 * 387.0, "{mean_ppb}");
        assert!((mean_phase - 100_000.0).abs() < 4.0 * 1_291.0, "{mean_phase}");
        assert!(clocks.iter().any(|c| c.crystal_ppb > 25_000));
        assert!(clocks.iter().any(|c| c.crystal_ppb < -25_000));
        // A given value replaces its own draw only.
        let drawn = DwarfClock::power_on(5, None, None);
        assert_eq!(DwarfClock::power_on(5, Some(7), None).crystal_ppb, drawn.crystal_ppb);
        assert_eq!(DwarfClock::power_on(5, Some(7), None).phase_t, 7);
        assert_eq!(DwarfClock::power_on(5, Some(0), Some(0)), DwarfClock::default());
        // The draw uses its own stream: the pairs' noise is what it was.
        let before = DwarfSonar::new(5).state().noise;
        assert_eq!(DwarfSonar::with_clock(5, drawn).state().noise, before);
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
