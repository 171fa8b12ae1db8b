//! Motor drive: PWM generator -> H-bridge of four MOSFETs -> d.c. motor with in-line gearbox
//! -> wheel speed. Shared by the learning robot's two-channel driver ([`driver`]) and the Seven
//! Dwarf's 4-bit drivers ([`nibble`]).

pub mod dc_motor;
pub mod driver;
pub mod hbridge;
pub mod nibble;
pub mod pwm;

pub use dc_motor::{DcMotor, MotorParams};
pub use driver::MotorDriver;
pub use hbridge::{BridgeState, Gates, HBridge};
pub use nibble::DwarfMotor;
pub use pwm::Pwm;

use crate::error::PeripheralError;
use crate::time::Tstates;

/// Time jumps longer than this (2 s) are shortened, see [`MotorChannel::advance_to`].
pub const LONG_JUMP_T: Tstates = Tstates(16_000_000);

/// What the driver logic asks of its bridge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum DriveMode {
    /// All four switches off.
    Coast,
    Forward,
    Reverse,
    /// Both low-side switches on.
    Brake,
}

/// One motor channel: PWM, bridge, motor, advanced lazily in T-states.
///
/// Sign-magnitude PWM with slow decay: during the on-phase the bridge drives (Q1+Q4 forward,
/// Q3+Q2 reverse); during the off-phase it brakes (Q2+Q4), so the current recirculates
/// through the low side and speed is close to linear in duty. The PWM counter runs free from
/// T = 0, so a period always starts at a multiple of the period.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct MotorChannel {
    pwm: Pwm,
    bridge: HBridge,
    motor: DcMotor,
    mode: DriveMode,
    level: u8,
    supply_v: f64,
    now_t: Tstates,
}

impl MotorChannel {
    /// A channel at rest, coasting, on a `supply_mv` supply.
    pub fn new(pwm: Pwm, params: MotorParams, supply_mv: f64) -> Self {
        MotorChannel {
            pwm,
            bridge: HBridge::default(),
            motor: DcMotor::new(params),
            mode: DriveMode::Coast,
            level: 0,
            supply_v: supply_mv / 1000.0,
            now_t: Tstates::ZERO,
        }
    }

    /// Set mode and speed level at `now_t` (level clamped to the PWM's steps).
    pub fn set(&mut self, mode: DriveMode, level: u8, now_t: Tstates) {
        self.advance_exactly_to(now_t);
        self.mode = mode;
        self.level = level.min(self.pwm.steps);
    }

    /// Physical input: the motor supply (the 6 V step-up regulator).
    pub fn set_supply_mv(&mut self, supply_mv: f64, now_t: Tstates) -> Result<(), PeripheralError> {
        if !(supply_mv.is_finite() && (0.0..=24_000.0).contains(&supply_mv)) {
            return Err(PeripheralError::BadQuantity {
                what: "supply_mv",
                range: "[0, 24000]",
                value: supply_mv,
            });
        }
        self.advance_exactly_to(now_t);
        self.supply_v = supply_mv / 1000.0;
        Ok(())
    }

    /// The gates the driver logic turns on for `mode` in the on- or off-phase of the PWM.
    /// Only the four legal combinations can come out: shoot-through is impossible by design.
    pub fn gates(mode: DriveMode, on_phase: bool) -> Gates {
        match (mode, on_phase) {
            (DriveMode::Forward, true) => Gates { q1: true, q4: true, ..Gates::OFF },
            (DriveMode::Reverse, true) => Gates { q3: true, q2: true, ..Gates::OFF },
            (DriveMode::Coast, _) => Gates::OFF,
            _ => Gates { q2: true, q4: true, ..Gates::OFF },
        }
    }

    /// Catch up to `now_t` for an observer (a register read, the world asking for wheel
    /// speeds): whole PWM phases only, so the channel stops at the last phase boundary at or
    /// before `now_t` and what it computes does not depend on how often it is looked at. A
    /// jump longer than [`LONG_JUMP_T`] (2 s = 49 tau_m, long after the motor settled into its
    /// periodic steady state) runs 1 s, measures one PWM period's travel, skips whole periods
    /// adding that travel, and runs the last second: the cost stays bounded however far the
    /// board jumps.
    pub fn advance_to(&mut self, now_t: Tstates) {
        let now_t = now_t.min(crate::time::MAX_T);
        if now_t.saturating_sub(self.now_t) > LONG_JUMP_T {
            let half = LONG_JUMP_T / 2;
            self.run_to(self.now_t + half, true);
            let p = self.pwm.period_t();
            let before = self.motor.wheel_travel_mm();
            self.run_to(self.now_t + p, true);
            let per_period = self.motor.wheel_travel_mm() - before;
            let periods = now_t.saturating_sub(self.now_t + half) / p;
            self.now_t += periods * p;
            self.motor.add_travel_mm(per_period * periods as f64);
        }
        self.run_to(now_t, true);
    }

    /// The channel as it is at exactly `t`, inside a PWM phase too, without touching this one:
    /// for waveforms and timelines (`advance_to` stops at phase boundaries).
    pub fn probe_at(&self, t: Tstates) -> MotorChannel {
        let mut c = self.clone();
        c.advance_exactly_to(t);
        c
    }

    /// Catch up to exactly `now_t`, splitting the PWM phase there: for inputs (a new mode,
    /// level or supply) that take effect at that T-state.
    fn advance_exactly_to(&mut self, now_t: Tstates) {
        let now_t = now_t.min(crate::time::MAX_T);
        self.advance_to(now_t);
        self.run_to(now_t, false);
    }

    /// Integrates phase by phase towards `now_t`; with `whole_phases`, stops at the last
    /// phase boundary not after it.
    fn run_to(&mut self, now_t: Tstates, whole_phases: bool) {
        while self.run_phase(now_t, whole_phases) {}
    }

    /// One step of [`MotorChannel::run_to`]: integrates the PWM phase under way (up to
    /// `now_t`); false when there is nothing more to do before `now_t`.
    #[inline(always)]
    fn run_phase(&mut self, now_t: Tstates, whole_phases: bool) -> bool {
        if self.now_t >= now_t {
            return false;
        }
        if self.motor.at_rest() && matches!(self.mode, DriveMode::Coast | DriveMode::Brake) {
            self.now_t = now_t; // nothing moves
            return false;
        }
        let (on_phase, phase_end_t) = self.pwm.phase_at(self.now_t, self.level);
        if whole_phases && phase_end_t > now_t {
            return false;
        }
        let end_t = phase_end_t.min(now_t);
        let state = self.bridge.apply(Self::gates(self.mode, on_phase));
        let dt_s = (end_t - self.now_t).0 as f64 / crate::time::CLOCK_HZ as f64;
        self.motor.step(state, self.supply_v, dt_s);
        self.now_t = end_t;
        true
    }

    /// [`MotorChannel::advance_to`] for two independent channels (a robot's two wheels):
    /// their phases interleaved, one of each in turn, so the processor overlaps the two
    /// motors' chains of divisions. Each channel does exactly what `advance_to` does (the
    /// same steps in the same order, bit for bit): they share nothing.
    pub fn advance_pair_to(a: &mut MotorChannel, b: &mut MotorChannel, now_t: Tstates) {
        let now_t = now_t.min(crate::time::MAX_T);
        let long = |c: &MotorChannel| now_t.saturating_sub(c.now_t) > LONG_JUMP_T;
        if long(a) || long(b) {
            a.advance_to(now_t);
            b.advance_to(now_t);
            return;
        }
        loop {
            let more_a = a.run_phase(now_t, true);
            let more_b = b.run_phase(now_t, true);
            if !(more_a || more_b) {
                break;
            }
        }
    }

    /// The load side of the channel: at `now_t` the world says the ground under the wheel
    /// moved at `ground_mm_s` over the last `dt_s` (a wall or another robot held the robot
    /// back); the tyre pulls the wheel towards it with at most `traction_n`. Returns the
    /// force (N) the wheel felt. See [`DcMotor::apply_ground_speed`].
    pub fn apply_ground_speed(
        &mut self,
        ground_mm_s: f64,
        traction_n: f64,
        dt_s: f64,
        now_t: Tstates,
    ) -> f64 {
        self.advance_exactly_to(now_t);
        self.motor.apply_ground_speed(ground_mm_s, traction_n, dt_s)
    }

    /// The motor's parameters.
    pub fn params(&self) -> &MotorParams {
        self.motor.params()
    }

    /// Wheel surface speed, mm/s (positive forward).
    pub fn wheel_speed_mm_s(&self) -> f64 {
        self.motor.wheel_speed_mm_s()
    }

    /// Wheel travel since power-on, mm (what the world integrates odometry from).
    pub fn wheel_travel_mm(&self) -> f64 {
        self.motor.wheel_travel_mm()
    }

    /// Motor current, A.
    pub fn current_a(&self) -> f64 {
        self.motor.current_a()
    }

    /// Duty cycle asked of the PWM, 0..=1.
    pub fn duty(&self) -> f64 {
        self.level as f64 / self.pwm.steps as f64
    }

    /// The mode and level last set.
    pub fn mode(&self) -> (DriveMode, u8) {
        (self.mode, self.level)
    }

    /// Bridge state at `now_t` (after `advance_to`).
    pub fn bridge_state_at(&self, t: Tstates) -> BridgeState {
        let (on, _) = self.pwm.phase_at(t, self.level);
        HBridge::decode(Self::gates(self.mode, on)).unwrap_or(BridgeState::Coast)
    }

    /// Shoot-through attempts the bridge saw (always 0 through the driver logic).
    pub fn faults(&self) -> u64 {
        self.bridge.faults()
    }

    /// The PWM generator.
    pub fn pwm(&self) -> &Pwm {
        &self.pwm
    }
}

impl MotorChannel {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::MotorChannelState {
        use crate::state::DriveModeName;
        crate::state::MotorChannelState {
            pwm_step_t: self.pwm.step_t.0,
            pwm_steps: self.pwm.steps,
            bridge_faults: self.bridge.faults(),
            motor: self.motor.state(),
            mode: match self.mode {
                DriveMode::Coast => DriveModeName::Coast,
                DriveMode::Forward => DriveModeName::Forward,
                DriveMode::Reverse => DriveModeName::Reverse,
                DriveMode::Brake => DriveModeName::Brake,
            },
            level: self.level,
            supply_v: self.supply_v,
            now_t: self.now_t.0,
        }
    }

    /// The channel from a saved state.
    pub fn from_state(s: &crate::state::MotorChannelState) -> Self {
        use crate::state::DriveModeName;
        MotorChannel {
            pwm: Pwm { step_t: Tstates(s.pwm_step_t), steps: s.pwm_steps },
            bridge: HBridge::with_faults(s.bridge_faults),
            motor: DcMotor::from_state(&s.motor),
            mode: match s.mode {
                DriveModeName::Coast => DriveMode::Coast,
                DriveModeName::Forward => DriveMode::Forward,
                DriveModeName::Reverse => DriveMode::Reverse,
                DriveModeName::Brake => DriveMode::Brake,
            },
            level: s.level,
            supply_v: s.supply_v,
            now_t: Tstates(s.now_t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// Two channels advanced together end exactly where each advanced alone ends: the
        /// same steps, bit for bit (states compared field by field, floats by ==, which for
        /// these finite values means the same bits but for the sign of zero, checked too).
        #[test]
        fn advancing_a_pair_is_advancing_each(
            ops in proptest::collection::vec(
                (0u64..6_000, 0u8..4, 0u8..8, 0u8..4, 0u8..8, proptest::bool::weighted(0.05)),
                1..60,
            ),
            seed: u64,
        ) {
            let modes = [DriveMode::Coast, DriveMode::Forward, DriveMode::Reverse, DriveMode::Brake];
            let new = |k| MotorChannel::new(Pwm::DWARF, MotorParams::sample(seed, k), 6000.0);
            let (mut a, mut b) = (new(0), new(1));
            let (mut a2, mut b2) = (a.clone(), b.clone());
            let mut t = Tstates::ZERO;
            for (dt, ma, la, mb, lb, long) in ops {
                t += if long { LONG_JUMP_T + 3 * dt } else { Tstates(dt) };
                MotorChannel::advance_pair_to(&mut a, &mut b, t);
                a2.advance_to(t);
                b2.advance_to(t);
                for (x, y) in [(&a, &a2), (&b, &b2)] {
                    proptest::prop_assert_eq!(x.state(), y.state());
                    proptest::prop_assert_eq!(
                        x.wheel_speed_mm_s().to_bits(),
                        y.wheel_speed_mm_s().to_bits()
                    );
                    proptest::prop_assert_eq!(x.current_a().to_bits(), y.current_a().to_bits());
                }
                for (c, m, l) in [(&mut a, ma, la), (&mut b, mb, lb), (&mut a2, ma, la), (&mut b2, mb, lb)] {
                    c.set(modes[m as usize], l, t);
                }
            }
        }
    }
}
