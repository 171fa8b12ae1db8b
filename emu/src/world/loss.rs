//! A bursty loss process per infrared link: the two-state Gilbert-Elliott channel.
//!
//! ```text
//!            p_gb                     Good: bits fail with the geometry's DPSK probability
//!   Good ----------> Bad              Bad : a fade (someone's hand, a reflection, the other
//!        <----------                        robot's motor noise...): bits fail with e_bad
//!            p_bg
//! ```
//!
//! The chain advances once per bit period (1/1200 s) whether or not a bit is sent, so bursts
//! are in time; [`GilbertElliott::skip`] jumps over idle periods in O(1).
//!
//! Default: mean bad burst 120 bits (100 ms), mean good run 3256 bits (2.7 s), e_bad = 0.5.
//! A packet of 23 bytes (2 sync + 1 id + 6 x 3 records + 2 checksum) is 230 bits with the
//! UART's start and stop bits; the exact probability that such a packet meets at least one
//! error, from the stationary state, is 10.0% ([`GilbertElliott::packet_loss_probability`]),
//! the paper's "about 10%". The bad state's share of time is 120 / (120 + 3256) = 3.55%.
//!
//! Each step draws exactly two numbers from the generator, so the stream's use does not
//! depend on outcomes.

use rand_core::RngCore;

/// The paper's packet on the wire: 23 bytes (2 sync + 1 id + 6 x 3 records + 2 checksum)
/// of 10 UART bits (start, 8 data, stop).
pub const PAPER_PACKET_BITS: u32 = 230;

/// The state and parameters of one link's loss process.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GilbertElliott {
    /// Probability per bit period of Good -> Bad.
    pub p_good_to_bad: f64,
    /// Probability per bit period of Bad -> Good.
    pub p_bad_to_good: f64,
    /// Bit error probability added in the Bad state.
    pub error_in_bad: f64,
    /// In the Bad state now.
    pub bad: bool,
}

impl Default for GilbertElliott {
    fn default() -> Self {
        Self::from_mean_bits(3256.0, 120.0, 0.5)
    }
}

/// A uniform number in [0, 1) with 53 random bits.
pub fn uniform(rng: &mut impl RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

impl GilbertElliott {
    /// From the mean lengths of good runs and bad bursts (bit periods); starts Good.
    pub fn from_mean_bits(mean_good_bits: f64, mean_bad_bits: f64, error_in_bad: f64) -> Self {
        Self {
            p_good_to_bad: 1.0 / mean_good_bits,
            p_bad_to_good: 1.0 / mean_bad_bits,
            error_in_bad,
            bad: false,
        }
    }

    /// The process whose packets of `n_bits` are lost with probability `packet_loss` (no
    /// geometric errors), for a given mean burst: solves for the mean good run by bisection
    /// (the loss grows monotonically with the Good -> Bad rate). `None` if out of reach
    /// (a loss of 1 or more, or more than the bursts can give).
    pub fn calibrated(
        packet_loss: f64,
        n_bits: u32,
        mean_bad_bits: f64,
        error_in_bad: f64,
    ) -> Option<Self> {
        if !(0.0..1.0).contains(&packet_loss) || mean_bad_bits < 1.0 {
            return None;
        }
        let with = |p_gb: f64| Self {
            p_good_to_bad: p_gb,
            ..Self::from_mean_bits(1.0, mean_bad_bits, error_in_bad)
        };
        if packet_loss == 0.0 {
            return Some(with(0.0));
        }
        if with(1.0).packet_loss_probability(n_bits, 0.0) < packet_loss {
            return None;
        }
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..100 {
            let mid = (lo + hi) / 2.0;
            if with(mid).packet_loss_probability(n_bits, 0.0) < packet_loss {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(with((lo + hi) / 2.0))
    }

    /// Long-run share of bit periods spent Bad.
    pub fn stationary_bad(&self) -> f64 {
        self.p_good_to_bad / (self.p_good_to_bad + self.p_bad_to_good)
    }

    /// Puts the chain in a state drawn from its stationary distribution (one draw).
    pub fn randomise(&mut self, rng: &mut impl RngCore) {
        self.bad = uniform(rng) < self.stationary_bad();
    }

    /// Advances one bit period (one draw).
    pub fn advance(&mut self, rng: &mut impl RngCore) {
        let u = uniform(rng);
        self.bad = if self.bad { u >= self.p_bad_to_good } else { u < self.p_good_to_bad };
    }

    /// The error probability of a bit in the current state, given the geometry's own
    /// probability `p_channel` (errors from the two causes are independent).
    pub fn error_probability(&self, p_channel: f64) -> f64 {
        if self.bad {
            1.0 - (1.0 - p_channel) * (1.0 - self.error_in_bad)
        } else {
            p_channel
        }
    }

    /// Advances one bit period and says whether that bit is corrupted (two draws).
    pub fn step(&mut self, rng: &mut impl RngCore, p_channel: f64) -> bool {
        self.advance(rng);
        uniform(rng) < self.error_probability(p_channel)
    }

    /// Jumps `n` bit periods ahead (one draw): `P(Bad after n) = pi + (s - pi) l^n` with
    /// `pi` the stationary share, `s` 1 if Bad now, `l = 1 - p_gb - p_bg`.
    pub fn skip(&mut self, n: u64, rng: &mut impl RngCore) {
        if n == 0 {
            return;
        }
        let pi = self.stationary_bad();
        let s = if self.bad { 1.0 } else { 0.0 };
        let l = 1.0 - self.p_good_to_bad - self.p_bad_to_good;
        // powi for exactness with a negative l (p_gb + p_bg > 1); huge n has decayed anyway.
        let decay = i32::try_from(n).map_or(0.0, |k| l.powi(k));
        let p_bad = pi + (s - pi) * decay;
        self.bad = uniform(rng) < p_bad;
    }

    /// The exact probability that a packet of `n_bits` meets at least one error, starting
    /// from the stationary distribution, with the geometry's per-bit probability `p_channel`
    /// (forward recursion over the two states).
    pub fn packet_loss_probability(&self, n_bits: u32, p_channel: f64) -> f64 {
        let (pgb, pbg) = (self.p_good_to_bad, self.p_bad_to_good);
        let ok_good = 1.0 - p_channel;
        let ok_bad = (1.0 - p_channel) * (1.0 - self.error_in_bad);
        let pi = self.stationary_bad();
        let (mut g, mut b) = (1.0 - pi, pi);
        for _ in 0..n_bits {
            let ng = g * (1.0 - pgb) + b * pbg;
            let nb = g * pgb + b * (1.0 - pbg);
            g = ng * ok_good;
            b = nb * ok_bad;
        }
        1.0 - (g + b)
    }
}
