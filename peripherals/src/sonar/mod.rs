//! Sonar controller: three ultrasonic sets (forward, front-left, front-right), one ping at a
//! time, with a range counter, a decaying detection threshold and a time-out.
//!
//! Paper: "three sets of ultrasonic sonar transducers ... range of 30mm to 1m with a resolution
//! of better than 5mm ... a varying threshold system ... initially large, but decreases with
//! time to a pre-set minimum. A time-out system is used to determine if there are no objects".
//!
//! Timing of one ping (8 MHz, default [`FrontEnd`]):
//!
//! | what | T-states | time | range |
//! |---|---|---|---|
//! | 40 kHz cycle (8 MHz / 200) | 200 | 25 us | |
//! | burst, 8 cycles | 1,600 | 200 us | (34.3 mm) |
//! | range counter tick (8 MHz / 32) | 32 | 4 us | 0.686 mm |
//! | 1 mm of range (2 mm of path at 343 m/s) | 46.65 | 5.831 us | 1 mm |
//! | 1 m of range | 46,647 | 5.831 ms | 1000 mm |
//! | time-out, 1575 ticks | 50,400 | 6.3 ms | 1080 mm |
//!
//! A ping starts at the T-state of the `OUT` that sets START; the device computes its outcome
//! at once from the echo profile of that set (so the world should refresh profiles every
//! step) and shows it at the latch T-state: `start + ticks * 32`.

pub mod acoustics;

pub use acoustics::{wall_echo_mv, Echo, EchoProfile, FrontEnd};

use crate::device::Device;
use crate::error::PeripheralError;
use crate::regs::RegisterBlock;
use crate::rng;
use crate::time::Tstates;
use rand_pcg::Pcg32;

/// The three sets, numbered as in CTRL.SET.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub enum SonarSet {
    Forward = 0,
    FrontLeft = 1,
    FrontRight = 2,
}

impl SonarSet {
    pub const ALL: [SonarSet; 3] = [SonarSet::Forward, SonarSet::FrontLeft, SonarSet::FrontRight];

    /// The set with number `n` (0..=2).
    pub fn from_index(n: u8) -> Option<SonarSet> {
        Self::ALL.get(n as usize).copied()
    }
}

/// Range in mm per counter count with the default 4 us tick: 4 us * 0.343 mm/us / 2.
pub const MM_PER_COUNT: f64 = 0.686;

/// Range in mm for a RANGE register value (default front end).
pub fn count_to_mm(count: u16) -> f64 {
    count as f64 * MM_PER_COUNT
}

/// `CTRL` (+0): set select, start, threshold mode, interrupt enable.
pub mod ctrl {
    use crate::regs::{Access, Field, FieldValue, Register};
    pub const IE: Field = Field::new("IE", 7, 1, Access::RW, "interrupt when DONE");
    pub const HOLD_MIN: Field =
        Field::new("HOLD_MIN", 3, 1, Access::RW, "1 = hold the threshold at Vmin (test mode)");
    pub const START: Field = Field::new(
        "START",
        2,
        1,
        Access::W,
        "1 = start a ping on SET (ignored while BUSY or SET = 3)",
    );
    pub const SET: Field =
        Field::new("SET", 0, 2, Access::RW, "0 forward, 1 front-left, 2 front-right, 3 none")
            .with_values(&[
                FieldValue { name: "FORWARD", value: super::SonarSet::Forward as u8 },
                FieldValue { name: "LEFT", value: super::SonarSet::FrontLeft as u8 },
                FieldValue { name: "RIGHT", value: super::SonarSet::FrontRight as u8 },
            ]);
    pub const REG: Register = Register::new(
        0,
        "CTRL",
        "set select, start, threshold mode, interrupt enable",
        &[IE, HOLD_MIN, START, SET],
    );
}

/// `STATUS` (+1): ping state.
pub mod status {
    use crate::regs::{Access, Field, Register};
    pub const BUSY: Field = Field::new("BUSY", 7, 1, Access::R, "ping in progress");
    pub const DONE: Field =
        Field::new("DONE", 6, 1, Access::W1C, "a ping ended (echo latched or time-out)");
    pub const TIMEOUT: Field =
        Field::new("TIMEOUT", 5, 1, Access::R, "last ping found nothing within 6.3 ms");
    pub const LAST_SET: Field = Field::new("LAST_SET", 0, 2, Access::R, "set of the last ping");
    pub const REG: Register =
        Register::new(1, "STATUS", "ping state", &[BUSY, DONE, TIMEOUT, LAST_SET]);
}

/// `RANGE_LO` (+2): latched range count, low byte.
pub mod range_lo {
    use crate::regs::{Access, Field, Register};
    pub const COUNT_L: Field = Field::new("COUNT_L", 0, 8, Access::R, "count bits 7..0");
    pub const REG: Register = Register::new(
        2,
        "RANGE_LO",
        "latched range count, low byte (1 count = 4 us = 0.686 mm)",
        &[COUNT_L],
    );
}

/// `RANGE_HI` (+3): latched range count, high byte.
pub mod range_hi {
    use crate::regs::{Access, Field, Register};
    pub const COUNT_H: Field = Field::new("COUNT_H", 0, 8, Access::R, "count bits 15..8");
    pub const REG: Register = Register::new(
        3,
        "RANGE_HI",
        "latched range count, high byte (time-out latches 1575)",
        &[COUNT_H],
    );
}

/// Register table.
pub static REGISTERS: RegisterBlock = RegisterBlock {
    device: "sonar",
    title: "Sonar controller, three sets",
    registers: &[ctrl::REG, status::REG, range_lo::REG, range_hi::REG],
};

/// What one ping did, for traces and snapshots.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PingRecord {
    pub set: SonarSet,
    pub start_t: Tstates,
    pub burst_end_t: Tstates,
    pub hold_min: bool,
    /// Latched counter value (the time-out count on a time-out).
    pub count: u16,
    pub timed_out: bool,
    /// T-state at which DONE rises.
    pub done_t: Tstates,
}

/// The controller.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Sonar {
    fe: FrontEnd,
    ctrl: u8,
    status: u8,
    range: u16,
    now_t: Tstates,
    active: Option<PingRecord>,
    last: Option<PingRecord>,
    profiles: [EchoProfile; 3],
    noise: [Pcg32; 3],
    /// The listening set's noise stream as its ping started (while a ping is under way): a
    /// late echo ([`Sonar::add_late_echoes`]) reruns the comparator from there.
    ping_noise: Option<Pcg32>,
}

impl Sonar {
    pub const CTRL: u8 = ctrl::REG.offset;
    pub const STATUS: u8 = status::REG.offset;
    pub const RANGE_LO: u8 = range_lo::REG.offset;
    pub const RANGE_HI: u8 = range_hi::REG.offset;

    /// A controller with front end `fe`; noise of set k from stream `SONAR_NOISE + k` of `seed`.
    pub fn new(fe: FrontEnd, seed: u64) -> Self {
        Sonar {
            fe,
            ctrl: 0,
            status: 0,
            range: 0,
            now_t: Tstates::ZERO,
            active: None,
            last: None,
            profiles: Default::default(),
            noise: [0, 1, 2].map(|k| rng::stream(seed, rng::SONAR_NOISE + k)),
            ping_noise: None,
        }
    }

    /// The front end in use.
    pub fn front_end(&self) -> &FrontEnd {
        &self.fe
    }

    /// Physical input: what `set` would hear if it pinged now.
    pub fn set_echo_profile(
        &mut self,
        set: SonarSet,
        profile: EchoProfile,
    ) -> Result<(), PeripheralError> {
        profile.validate()?;
        self.profiles[set as usize] = profile;
        Ok(())
    }

    /// Physical output: the set whose transmitter is bursting at `now_t`, if any.
    pub fn transmitting(&self, now_t: Tstates) -> Option<SonarSet> {
        let p = self.active.as_ref()?;
        (p.start_t..p.burst_end_t).contains(&now_t).then_some(p.set)
    }

    /// The ping in progress, if any.
    pub fn active_ping(&self) -> Option<&PingRecord> {
        self.active.as_ref()
    }

    /// The last completed ping, if any.
    pub fn last_ping(&self) -> Option<&PingRecord> {
        self.last.as_ref()
    }

    /// Whether a START written at `now_t` would start a ping (none under way by then).
    pub fn can_start(&mut self, now_t: Tstates) -> bool {
        self.advance_to(now_t);
        self.active.is_none()
    }

    /// Physical input arriving late: echoes that reach the listening set after the device's
    /// time, which the world learnt of only now (another robot's ping sent while this one
    /// listens, see the cross-talk model of the world). The comparator is run again from the
    /// ping's start, over the whole profile, from the noise stream as it was then: the ping's
    /// outcome is the one it would have had with `extra` known from the start. Nothing the
    /// device has shown changes: before an echo's arrival the envelope, the noise draws and
    /// so the comparator are as they were. Echoes arriving by the device's time (they could
    /// have changed what it has shown) are refused; the number taken is returned.
    pub fn add_late_echoes(&mut self, extra: &[Echo]) -> Result<usize, PeripheralError> {
        EchoProfile { echoes: extra.to_vec() }.validate()?;
        let (Some(p), Some(start_noise)) = (self.active.as_mut(), self.ping_noise.as_ref()) else {
            return Ok(0);
        };
        let elapsed_us = (self.now_t - p.start_t).0 as f64 / crate::time::T_PER_US as f64;
        let k = p.set as usize;
        let before = self.profiles[k].echoes.len();
        // The comparator's own arrival time (`first_crossing`): a pulse adds nothing at or
        // before it, so ticks up to the device's time are untouched.
        self.profiles[k].echoes.extend(
            extra
                .iter()
                .filter(|e| 2.0 * e.range_mm / acoustics::SPEED_OF_SOUND_MM_PER_US >= elapsed_us),
        );
        let taken = self.profiles[k].echoes.len() - before;
        if taken > 0 {
            let mut noise = start_noise.clone();
            let crossing = self.fe.first_crossing(&self.profiles[k], p.hold_min, &mut noise);
            let ticks = crossing.unwrap_or(self.fe.timeout_ticks);
            p.count = ticks.min(u16::MAX as u32) as u16;
            p.timed_out = crossing.is_none();
            p.done_t = p.start_t + ticks as u64 * self.fe.tick_t;
            self.noise[k] = noise;
        }
        Ok(taken)
    }

    fn start(&mut self, set: SonarSet, now_t: Tstates) {
        let hold_min = ctrl::HOLD_MIN.get(self.ctrl) == 1;
        let k = set as usize;
        self.ping_noise = Some(self.noise[k].clone());
        let crossing = self.fe.first_crossing(&self.profiles[k], hold_min, &mut self.noise[k]);
        let ticks = crossing.unwrap_or(self.fe.timeout_ticks);
        self.active = Some(PingRecord {
            set,
            start_t: now_t,
            burst_end_t: now_t + self.fe.burst_t(),
            hold_min,
            count: ticks.min(u16::MAX as u32) as u16,
            timed_out: crossing.is_none(),
            done_t: now_t + ticks as u64 * self.fe.tick_t,
        });
        self.status = status::BUSY.put(self.status, 1);
        self.status = status::LAST_SET.put(self.status, set as u8);
    }
}

impl Device for Sonar {
    fn registers(&self) -> &'static RegisterBlock {
        &REGISTERS
    }

    fn read(&mut self, offset: u8, now_t: Tstates) -> u8 {
        self.advance_to(now_t);
        match offset {
            Self::CTRL => self.ctrl,
            Self::STATUS => self.status,
            Self::RANGE_LO => self.range as u8,
            Self::RANGE_HI => (self.range >> 8) as u8,
            _ => 0xFF,
        }
    }

    fn write(&mut self, offset: u8, value: u8, now_t: Tstates) {
        self.advance_to(now_t);
        let now_t = self.now_t;
        match offset {
            Self::CTRL => {
                self.ctrl = ctrl::REG.apply_write(self.ctrl, value);
                if ctrl::START.get(value) == 1 && self.active.is_none() {
                    if let Some(set) = SonarSet::from_index(ctrl::SET.get(value)) {
                        self.start(set, now_t);
                    }
                }
            }
            Self::STATUS => self.status = status::REG.apply_write(self.status, value),
            _ => {}
        }
    }

    fn advance_to(&mut self, now_t: Tstates) {
        self.now_t = self.now_t.max(now_t.min(crate::time::MAX_T));
        if let Some(p) = self.active.take_if(|p| p.done_t <= self.now_t) {
            self.ping_noise = None;
            self.range = p.count;
            self.status = status::BUSY.put(self.status, 0);
            self.status = status::DONE.put(self.status, 1);
            self.status = status::TIMEOUT.put(self.status, p.timed_out as u8);
            self.last = Some(p);
        }
    }

    fn next_event_t(&self) -> Option<Tstates> {
        self.active.as_ref().map(|p| p.done_t)
    }

    fn irq(&self) -> bool {
        ctrl::IE.get(self.ctrl) == 1 && status::DONE.get(self.status) == 1
    }
}

impl SonarSet {
    /// The name in a saved state.
    pub fn state(self) -> crate::state::SonarSetName {
        match self {
            SonarSet::Forward => crate::state::SonarSetName::Forward,
            SonarSet::FrontLeft => crate::state::SonarSetName::FrontLeft,
            SonarSet::FrontRight => crate::state::SonarSetName::FrontRight,
        }
    }

    /// The set a saved name names.
    pub fn from_state(s: crate::state::SonarSetName) -> Self {
        match s {
            crate::state::SonarSetName::Forward => SonarSet::Forward,
            crate::state::SonarSetName::FrontLeft => SonarSet::FrontLeft,
            crate::state::SonarSetName::FrontRight => SonarSet::FrontRight,
        }
    }
}

impl EchoProfile {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::EchoProfileState {
        crate::state::EchoProfileState {
            echoes: self
                .echoes
                .iter()
                .map(|e| crate::state::EchoState {
                    range_mm: e.range_mm,
                    amplitude_mv: e.amplitude_mv,
                })
                .collect(),
        }
    }

    /// The profile from a saved state.
    pub fn from_state(s: &crate::state::EchoProfileState) -> Self {
        EchoProfile {
            echoes: s
                .echoes
                .iter()
                .map(|e| Echo { range_mm: e.range_mm, amplitude_mv: e.amplitude_mv })
                .collect(),
        }
    }
}

impl FrontEnd {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::FrontEndState {
        crate::state::FrontEndState {
            burst_cycles: self.burst_cycles,
            tick_t: self.tick_t,
            timeout_ticks: self.timeout_ticks,
            v0_mv: self.v0_mv,
            vmin_mv: self.vmin_mv,
            tau_us: self.tau_us,
            crosstalk_mv: self.crosstalk_mv,
            ring_tau_us: self.ring_tau_us,
            rise_us: self.rise_us,
            noise_rms_mv: self.noise_rms_mv,
            vsat_mv: self.vsat_mv,
        }
    }

    /// The front end from a saved state.
    pub fn from_state(s: &crate::state::FrontEndState) -> Self {
        FrontEnd {
            burst_cycles: s.burst_cycles,
            tick_t: s.tick_t,
            timeout_ticks: s.timeout_ticks,
            v0_mv: s.v0_mv,
            vmin_mv: s.vmin_mv,
            tau_us: s.tau_us,
            crosstalk_mv: s.crosstalk_mv,
            ring_tau_us: s.ring_tau_us,
            rise_us: s.rise_us,
            noise_rms_mv: s.noise_rms_mv,
            vsat_mv: s.vsat_mv,
        }
    }
}

impl PingRecord {
    fn state(&self) -> crate::state::SonarPingState {
        crate::state::SonarPingState {
            set: self.set.state(),
            start_t: self.start_t.0,
            burst_end_t: self.burst_end_t.0,
            hold_min: self.hold_min,
            count: self.count,
            timed_out: self.timed_out,
            done_t: self.done_t.0,
        }
    }

    fn from_state(s: &crate::state::SonarPingState) -> Self {
        PingRecord {
            set: SonarSet::from_state(s.set),
            start_t: Tstates(s.start_t),
            burst_end_t: Tstates(s.burst_end_t),
            hold_min: s.hold_min,
            count: s.count,
            timed_out: s.timed_out,
            done_t: Tstates(s.done_t),
        }
    }
}

impl Sonar {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::SonarState {
        crate::state::SonarState {
            front_end: self.fe.state(),
            ctrl: self.ctrl,
            status: self.status,
            range: self.range,
            now_t: self.now_t.0,
            active: self.active.as_ref().map(PingRecord::state),
            last: self.last.as_ref().map(PingRecord::state),
            profiles: self.profiles.clone().map(|p| p.state()),
            noise: self.noise.clone(),
            ping_noise: self.ping_noise.clone(),
        }
    }

    /// The controller from a saved state.
    pub fn from_state(s: &crate::state::SonarState) -> Self {
        Sonar {
            fe: FrontEnd::from_state(&s.front_end),
            ctrl: s.ctrl,
            status: s.status,
            range: s.range,
            now_t: Tstates(s.now_t),
            active: s.active.as_ref().map(PingRecord::from_state),
            last: s.last.as_ref().map(PingRecord::from_state),
            profiles: s.profiles.clone().map(|p| EchoProfile::from_state(&p)),
            noise: s.noise.clone(),
            ping_noise: s.ping_noise.clone(),
        }
    }
}
