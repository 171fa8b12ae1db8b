//! Time: T-states of the 8 MHz clock, counted from power-on.
//!
//! One T-state is one period of the CPU clock: at the robots' 8 MHz, 125 ns. `Tstates` is a
//! `u64`: at 8 MHz it wraps after 73,000 years, so nothing ever wraps.

use core::fmt;
use core::ops::{Add, AddAssign, Div, Mul, Rem, Sub, SubAssign};

/// The learning robot's CPU clock (paper: "a single 8MHz Z80 CPU").
pub const CPU_CLOCK_HZ: u64 = 8_000_000;

/// A point in time (or a duration) in T-states of the CPU clock.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(transparent))]
pub struct Tstates(pub u64);

impl Tstates {
    pub const ZERO: Tstates = Tstates(0);
    pub const MAX: Tstates = Tstates(u64::MAX);

    /// T-states in `ns` nanoseconds at the CPU clock, rounded down.
    pub const fn from_ns(ns: u64) -> Tstates {
        Tstates(ns * CPU_CLOCK_HZ / 1_000_000_000)
    }

    /// T-states in `us` microseconds at the CPU clock.
    pub const fn from_us(us: u64) -> Tstates {
        Tstates(us * (CPU_CLOCK_HZ / 1_000_000))
    }

    /// T-states in `ms` milliseconds at the CPU clock.
    pub const fn from_ms(ms: u64) -> Tstates {
        Tstates(ms * (CPU_CLOCK_HZ / 1_000))
    }

    /// This time in seconds.
    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 / CPU_CLOCK_HZ as f64
    }

    /// `self - rhs`, or zero if `rhs` is later.
    #[inline]
    pub const fn saturating_sub(self, rhs: Tstates) -> Tstates {
        Tstates(self.0.saturating_sub(rhs.0))
    }

    /// `self + rhs`, or [`Tstates::MAX`] on overflow.
    #[inline]
    pub const fn saturating_add(self, rhs: Tstates) -> Tstates {
        Tstates(self.0.saturating_add(rhs.0))
    }

    /// `n` times this duration, or [`Tstates::MAX`] on overflow.
    #[inline]
    pub const fn saturating_mul(self, n: u64) -> Tstates {
        Tstates(self.0.saturating_mul(n))
    }

    /// `self - rhs`, or `None` if `rhs` is later.
    #[inline]
    pub const fn checked_sub(self, rhs: Tstates) -> Option<Tstates> {
        match self.0.checked_sub(rhs.0) {
            Some(t) => Some(Tstates(t)),
            None => None,
        }
    }

    /// How many periods `rhs` it takes to cover `self`, rounded up.
    #[inline]
    pub const fn div_ceil(self, rhs: Tstates) -> u64 {
        self.0.div_ceil(rhs.0)
    }
}

impl Add for Tstates {
    type Output = Tstates;
    #[inline]
    fn add(self, rhs: Tstates) -> Tstates {
        Tstates(self.0 + rhs.0)
    }
}

impl Add<u64> for Tstates {
    type Output = Tstates;
    #[inline]
    fn add(self, rhs: u64) -> Tstates {
        Tstates(self.0 + rhs)
    }
}

impl AddAssign for Tstates {
    #[inline]
    fn add_assign(&mut self, rhs: Tstates) {
        self.0 += rhs.0;
    }
}

impl AddAssign<u64> for Tstates {
    #[inline]
    fn add_assign(&mut self, rhs: u64) {
        self.0 += rhs;
    }
}

impl Sub for Tstates {
    type Output = Tstates;
    #[inline]
    fn sub(self, rhs: Tstates) -> Tstates {
        Tstates(self.0 - rhs.0)
    }
}

impl Sub<u64> for Tstates {
    type Output = Tstates;
    #[inline]
    fn sub(self, rhs: u64) -> Tstates {
        Tstates(self.0 - rhs)
    }
}

impl SubAssign for Tstates {
    #[inline]
    fn sub_assign(&mut self, rhs: Tstates) {
        self.0 -= rhs.0;
    }
}

/// A duration `n` times over.
impl Mul<u64> for Tstates {
    type Output = Tstates;
    #[inline]
    fn mul(self, n: u64) -> Tstates {
        Tstates(self.0 * n)
    }
}

/// A duration `n` times over.
impl Mul<Tstates> for u64 {
    type Output = Tstates;
    #[inline]
    fn mul(self, t: Tstates) -> Tstates {
        Tstates(self * t.0)
    }
}

/// How many whole `rhs` fit in `self` (a count, not a time).
impl Div for Tstates {
    type Output = u64;
    #[inline]
    fn div(self, rhs: Tstates) -> u64 {
        self.0 / rhs.0
    }
}

/// A `n`-th of a duration, rounded down.
impl Div<u64> for Tstates {
    type Output = Tstates;
    #[inline]
    fn div(self, n: u64) -> Tstates {
        Tstates(self.0 / n)
    }
}

/// What is left of `self` after whole periods `rhs` (the phase within a period).
impl Rem for Tstates {
    type Output = Tstates;
    #[inline]
    fn rem(self, rhs: Tstates) -> Tstates {
        Tstates(self.0 % rhs.0)
    }
}

impl fmt::Display for Tstates {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}T", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_tstate_is_125_ns_at_8_mhz() {
        assert_eq!(Tstates::from_ns(125), Tstates(1));
        assert_eq!(Tstates::from_us(1), Tstates(8));
        // One UART byte at 1200 baud (10 bits) is 8.333 ms = 66,666.7 T-states.
        assert_eq!(Tstates::from_ms(1), Tstates(8_000));
        assert!((Tstates(8_000_000).as_secs_f64() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn arithmetic_is_the_u64_arithmetic_by_hand() {
        let (a, b) = (Tstates(1000), Tstates(300));
        assert_eq!(a + b, Tstates(1300));
        assert_eq!(a - b, Tstates(700));
        assert_eq!(a - 1, Tstates(999));
        assert_eq!(b * 3, Tstates(900));
        assert_eq!(3 * b, Tstates(900));
        assert_eq!(a / b, 3); // whole periods
        assert_eq!(a / 4, Tstates(250));
        assert_eq!(a % b, Tstates(100)); // 1000 = 3 * 300 + 100
        assert_eq!(a.div_ceil(b), 4);
        assert_eq!(b.saturating_sub(a), Tstates::ZERO);
        assert_eq!(b.checked_sub(a), None);
        assert_eq!(a.checked_sub(b), Some(Tstates(700)));
        assert_eq!(Tstates::MAX.saturating_add(b), Tstates::MAX);
        assert_eq!(Tstates::MAX.saturating_mul(2), Tstates::MAX);
        let mut t = a;
        t += b;
        t += 5;
        t -= Tstates(5);
        assert_eq!(t, Tstates(1300));
    }
}
