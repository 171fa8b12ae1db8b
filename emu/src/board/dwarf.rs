//! The Seven Dwarf: no CPU. Two sonar pairs give four bits (direction of the nearest
//! obstacle, three bits of range); with the four mode switches they address a 256-byte
//! EEPROM whose eight data bits drive two 4-bit motor drivers; all of it 40 times a second.
//!
//! ```text
//!   EEPROM address  A7..A4 mode switches | A3 DIR (1 = right nearer) | A2..A0 range code
//!   EEPROM data     D7..D4 left motor    | D3..D0 right motor  (DIR 1 = forward, SPEED 0..7)
//! ```
//!
//! Timing (see [`robo80_peripherals::dwarf`]): cycle c pings both pairs at the Dwarf's crystal
//! tick `c * 200,000` (25 ms), latches the sensor bits at tick `c * 200,000 + 24,320`, and the
//! motor drivers take the EEPROM's output at the same T-state. Where those ticks fall on the
//! simulation's clock is the Dwarf's [`DwarfClock`] (power-on phase, crystal error).

use super::{BoardError, Surroundings};
use crate::time::Tstates;
use robo80_peripherals::dwarf::{
    eeprom_address, split_motor_data, DwarfClock, DwarfSonar, Eeprom256,
};
use robo80_peripherals::motor::{DwarfMotor, MotorParams};
use robo80_peripherals::sonar::SonarSet;

/// One latch of the Dwarf's look-up loop, for traces and tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct DwarfLatch {
    pub t: Tstates,
    pub address: u8,
    pub data: u8,
}

/// Latches a Dwarf keeps for traces and tests (the oldest is dropped for a new one): 4096, about
/// 100 s of its 40 look-ups a second.
pub const LATCH_LIMIT: usize = 4096;

/// A Seven Dwarf's electronics.
#[derive(Clone, Debug)]
pub struct SevenDwarf {
    pub eeprom: Eeprom256,
    pub sonar: DwarfSonar,
    pub left: DwarfMotor,
    pub right: DwarfMotor,
    /// The four mode-select switches.
    pub mode: u8,
    pub(crate) now: Tstates,
    /// The latest latches (bounded).
    pub latches: Vec<DwarfLatch>,
    pub(crate) latch_limit: usize,
}

impl SevenDwarf {
    /// A Dwarf with EEPROM image `image` (exactly 256 bytes) and mode switches `mode`, on the
    /// ideal clock (first ping at T = 0, no crystal error).
    pub fn new(image: &[u8], mode: u8, seed: u64) -> Result<Self, BoardError> {
        Self::with_clock(image, mode, seed, DwarfClock::default())
    }

    /// A Dwarf as [`SevenDwarf::new`], its cycles on `clock` (the simulation gives each Dwarf
    /// its own: [`DwarfClock::power_on`]).
    pub fn with_clock(
        image: &[u8],
        mode: u8,
        seed: u64,
        clock: DwarfClock,
    ) -> Result<Self, BoardError> {
        let eeprom = Eeprom256::from_image(image)
            .map_err(|_| BoardError::EepromSize { len: image.len() })?;
        Ok(SevenDwarf {
            eeprom,
            sonar: DwarfSonar::with_clock(seed, clock),
            left: DwarfMotor::new(MotorParams::sample(seed, 0)),
            right: DwarfMotor::new(MotorParams::sample(seed, 1)),
            mode: mode & 0x0F,
            now: Tstates::ZERO,
            latches: Vec::new(),
            latch_limit: LATCH_LIMIT,
        })
    }

    /// The first field of a restored snapshot the board cannot run with, as (field path,
    /// reason).
    pub fn check_state(&self) -> Result<(), (String, String)> {
        if self.latch_limit == 0 || self.latches.len() > self.latch_limit {
            return Err((
                "latch_limit".into(),
                format!(
                    "{} with {} latches kept: expected at least 1 and at least as many as kept",
                    self.latch_limit,
                    self.latches.len()
                ),
            ));
        }
        self.sonar.clock().check().map_err(|(field, why)| (format!("sonar.clock.{field}"), why))?;
        for (name, m) in [("left", &self.left), ("right", &self.right)] {
            super::check_motor(m.channel(), robo80_peripherals::motor::Pwm::DWARF)
                .map_err(|why| (format!("{name}.channel"), why))?;
        }
        Ok(())
    }

    /// The board's time.
    pub fn now(&self) -> Tstates {
        self.now
    }

    /// Runs the look-up loop up to `until`: for each latch, the world says what the two pairs
    /// hear at the cycle's ping, the sensor bits and switches address the EEPROM, and the
    /// motors take its data.
    pub fn run_until<S: Surroundings>(&mut self, until: Tstates, env: &mut S) {
        // Both pairs ping at every cycle start: tell the world in the call that covers that
        // T-state, [now, until), so other robots hear the pings from then on (the echo
        // profile is asked for at the latch, LATCH_OFFSET_T later, by when every robot's pings
        // sent before it are known).
        let clock = self.sonar.clock();
        let mut c = clock.first_ping_from(self.now);
        loop {
            let ping_t = clock.ping_t(c);
            if ping_t >= until || ping_t >= robo80_peripherals::time::MAX_T {
                break;
            }
            for set in DWARF_SETS {
                env.ping(set, ping_t);
            }
            c += 1;
        }
        while let Some(latch_t) = self.sonar.next_event_t() {
            if latch_t > until {
                break;
            }
            let ping_t = clock.ping_t(self.sonar.cycle());
            for (pair, set) in DWARF_SETS.into_iter().enumerate() {
                // An invalid profile from the world keeps the last one.
                let _ = self.sonar.set_echo_profile(pair, env.echo_profile(set, ping_t));
            }
            DwarfMotor::advance_pair_to(&mut self.left, &mut self.right, latch_t);
            self.sonar.advance_to(latch_t);
            let address = eeprom_address(self.mode, self.sonar.nibble());
            let data = self.eeprom.read(address);
            let (l, r) = split_motor_data(data);
            self.left.set_nibble(l, latch_t);
            self.right.set_nibble(r, latch_t);
            if self.latches.len() == self.latch_limit {
                self.latches.remove(0);
            }
            self.latches.push(DwarfLatch { t: latch_t, address, data });
        }
        DwarfMotor::advance_pair_to(&mut self.left, &mut self.right, until);
        self.now = self.now.max(until);
    }

    /// The world held the robot back: the ground under the wheels moved at `ground` (left,
    /// right, mm/s) over the last `dt_s`; the tyres grip with at most `traction_n` each.
    pub fn apply_ground_speeds(&mut self, ground: (f64, f64), traction_n: f64, dt_s: f64) {
        let t = self.now;
        self.left.channel_mut().apply_ground_speed(ground.0, traction_n, dt_s, t);
        self.right.channel_mut().apply_ground_speed(ground.1, traction_n, dt_s, t);
    }

    /// Wheel speeds (left, right) in mm/s at the board's time.
    pub fn wheel_speeds_mm_s(&self) -> (f64, f64) {
        (self.left.wheel_speed_mm_s(), self.right.wheel_speed_mm_s())
    }
}

/// The Dwarf's two pairs, in transducer order.
const DWARF_SETS: [SonarSet; 2] = [SonarSet::FrontLeft, SonarSet::FrontRight];

impl super::Board for SevenDwarf {
    fn run_until<S: Surroundings>(&mut self, until: Tstates, env: &mut S) {
        SevenDwarf::run_until(self, until, env)
    }

    fn now(&self) -> Tstates {
        self.now
    }

    fn wheel_speeds_mm_s(&mut self) -> (f64, f64) {
        SevenDwarf::wheel_speeds_mm_s(self)
    }

    fn apply_ground_speeds(&mut self, ground: (f64, f64), traction_n: f64, dt_s: f64) {
        SevenDwarf::apply_ground_speeds(self, ground, traction_n, dt_s)
    }

    fn sonar_sets(&self) -> &'static [SonarSet] {
        &DWARF_SETS
    }

    fn transducers(&self) -> Vec<crate::world::Transducer> {
        crate::world::Transducer::dwarf().to_vec()
    }
}
