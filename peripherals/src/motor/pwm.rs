//! PWM generator: a free-running counter of `steps` steps of `step_t` T-states each; the output
//! is on while the counter is below the speed level.
//!
//! Learning robot: 15 steps x 64 T (8 MHz / 64 = 125 kHz count clock) = 960 T = 120 us,
//! 8.333 kHz; level 0..=15, duty = level / 15 (level 15 = 100 %).
//! Seven Dwarf: 7 steps x 128 T = 896 T = 112 us, 8.929 kHz; level 0..=7, duty = level / 7.
//! Both sit above the motor's electrical time constant (L/R = 0.2 ms) by less than a factor of
//! two, so the current ripple stays small with slow-decay braking, and a 1997 74HC4040 or
//! 74HC161 counter with a 4-bit comparator (74HC85) makes them.

use crate::time::Tstates;

/// The generator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Pwm {
    pub step_t: Tstates,
    pub steps: u8,
}

impl Pwm {
    /// The learning robot's PWM (15 x 64 T).
    pub const LEARNER: Pwm = Pwm { step_t: Tstates(64), steps: 15 };
    /// The Seven Dwarf's PWM (7 x 128 T).
    pub const DWARF: Pwm = Pwm { step_t: Tstates(128), steps: 7 };

    /// Period in T-states.
    pub fn period_t(&self) -> Tstates {
        self.step_t * self.steps.max(1) as u64
    }

    /// Frequency in Hz.
    pub fn frequency_hz(&self) -> f64 {
        crate::time::CLOCK_HZ as f64 / self.period_t().0 as f64
    }

    /// Whether the output is on at `t` for `level`, and the T-state at which that phase ends.
    pub fn phase_at(&self, t: Tstates, level: u8) -> (bool, Tstates) {
        let period = self.period_t().max(Tstates(1));
        let start = t - t % period;
        let on_end = (start + self.step_t * level.min(self.steps) as u64).min(start + period);
        if t < on_end {
            (true, on_end)
        } else {
            (false, start + period)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learner_pwm_period_and_phases_by_hand() {
        let p = Pwm::LEARNER;
        assert_eq!(p.period_t(), Tstates(960)); // 15 x 64
        assert!((p.frequency_hz() - 8333.333).abs() < 0.001); // 8e6 / 960
                                                              // level 5: on for 5 x 64 = 320 T of each 960
        assert_eq!(p.phase_at(Tstates(0), 5), (true, Tstates(320)));
        assert_eq!(p.phase_at(Tstates(319), 5), (true, Tstates(320)));
        assert_eq!(p.phase_at(Tstates(320), 5), (false, Tstates(960)));
        assert_eq!(p.phase_at(Tstates(960 * 7 + 10), 5), (true, Tstates(960 * 7 + 320)));
        // level 15: on all period; level 0: off all period
        assert_eq!(p.phase_at(Tstates(100), 15), (true, Tstates(960)));
        assert_eq!(p.phase_at(Tstates(100), 0), (false, Tstates(960)));
    }

    #[test]
    fn dwarf_pwm_by_hand() {
        assert_eq!(Pwm::DWARF.period_t(), Tstates(896)); // 7 x 128
        assert!((Pwm::DWARF.frequency_hz() - 8928.571).abs() < 0.001);
    }
}
