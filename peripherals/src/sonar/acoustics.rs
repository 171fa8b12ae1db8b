//! The sonar's analog front end as a model: what the receiver envelope and the decaying
//! threshold look like, and where the comparator first fires.
//!
//! Received envelope (after the fixed-gain amplifier and envelope detector), in mV:
//!
//! ```text
//!   direct cross-talk  X(1 - e^(-t/tr))              0 <= t < Tb      (transmitter -> receiver)
//!   transmit ringing   X(1 - e^(-Tb/tr)) e^(-(t-Tb)/tring)   t >= Tb
//!   each echo (d, A)   A(1 - e^(-(t-te)/tr))         te <= t < te+Tb,  te = 2d/c
//!                      A(1 - e^(-Tb/tr)) e^(-(t-te-Tb)/tr)   after
//!   noise              Gaussian, sigma = noise_rms_mv, one sample per counter tick
//! ```
//!
//! Envelopes add (phases ignored: a conservative model of overlapping echoes), and the sum is
//! clipped at the amplifier's saturation `Vsat`. The comparator threshold is
//! `V(t) = Vmin + (V0 - Vmin) e^(-t/tau)` (GUIDE: tau about 0.2 ms) or `Vmin` when held. Both
//! are evaluated at each counter tick (the comparator output is sampled by the counter
//! clock), so a crossing is latched on the first tick where envelope > threshold.
//!
//! Minimum range: however strong a near echo, the clipped envelope cannot pass the threshold
//! before `V(t) = Vsat`, i.e. before `t_min = tau ln((V0 - Vmin) / (Vsat - Vmin))`; an object
//! nearer than `c t_min / 2` reads as that range while its echo lasts. The paper's 30 mm
//! ("a range of 30mm to 1m") fixes `Vsat` for the learning robot's front end: with V0 = 2 V
//! and tau = 200 us, `Vsat = 20 mV + 1980 mV e^(-175 us / 200 us)` = 845 mV, which is what an
//! LM358-class amplifier biased at mid-supply on 5 V (swing about +/-1.1 V) gives after a
//! small-signal detector diode: the part fits the paper's figure. [`FrontEnd::min_range_mm`].

use crate::error::PeripheralError;
use crate::rng;
use rand_pcg::Pcg32;

/// Speed of sound at 20 C, 343 m/s = 0.343 mm/us (GUIDE physical facts).
pub const SPEED_OF_SOUND_MM_PER_US: f64 = 0.343;
/// Air absorption at 40 kHz, dB per metre of path (GUIDE: about 1.3 dB/m).
pub const ABSORPTION_DB_PER_M: f64 = 1.3;
/// Proposed wall echo: 1000 mV at 100 mm before absorption, falling as 1/r (spherical spread of
/// the image source at 2r, GUIDE "about as 1/(2r)").
pub const WALL_REF_MV: f64 = 1000.0;
/// Range at which a wall echo is [`WALL_REF_MV`].
pub const WALL_REF_MM: f64 = 100.0;

/// The envelope amplitude of a flat wall straight ahead at `range_mm`.
///
/// `A(r) = 1000 mV * (100 mm / r) * 10^(-1.3 dB/m * 2r / 20)`.
pub fn wall_echo_mv(range_mm: f64) -> f64 {
    let path_m = 2.0 * range_mm / 1000.0;
    WALL_REF_MV * (WALL_REF_MM / range_mm) * 10f64.powf(-ABSORPTION_DB_PER_M * path_m / 20.0)
}

/// One echo the world computed for a sonar set: target range and envelope amplitude.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Echo {
    pub range_mm: f64,
    pub amplitude_mv: f64,
}

/// Everything a set would hear from one ping: the world's echo list.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EchoProfile {
    pub echoes: Vec<Echo>,
}

impl EchoProfile {
    /// Nothing to echo.
    pub fn none() -> Self {
        Self::default()
    }

    /// A flat wall at `range_mm` with the proposed amplitude [`wall_echo_mv`].
    pub fn wall(range_mm: f64) -> Self {
        EchoProfile { echoes: vec![Echo { range_mm, amplitude_mv: wall_echo_mv(range_mm) }] }
    }

    /// Checks every echo is finite and non-negative.
    pub fn validate(&self) -> Result<(), PeripheralError> {
        for e in &self.echoes {
            if !(e.range_mm.is_finite() && e.range_mm >= 0.0) {
                return Err(PeripheralError::BadQuantity {
                    what: "echo range_mm",
                    range: "[0, inf)",
                    value: e.range_mm,
                });
            }
            if !(e.amplitude_mv.is_finite() && e.amplitude_mv >= 0.0) {
                return Err(PeripheralError::BadQuantity {
                    what: "echo amplitude_mv",
                    range: "[0, inf)",
                    value: e.amplitude_mv,
                });
            }
        }
        Ok(())
    }
}

/// The front end's parameters (defaults: the learning robot's sonar, see docs/hardware.md).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrontEnd {
    /// Burst length in cycles of 40 kHz (one cycle = 25 us = 200 T).
    pub burst_cycles: u32,
    /// Range counter clock period, T-states (32 T = 4 us = 0.686 mm of range).
    pub tick_t: u64,
    /// Ticks after which the ping gives up (1575 x 4 us = 6.3 ms, 1080 mm).
    pub timeout_ticks: u32,
    /// Threshold at t = 0.
    pub v0_mv: f64,
    /// Threshold floor.
    pub vmin_mv: f64,
    /// Threshold decay time constant.
    pub tau_us: f64,
    /// Direct transmitter-to-receiver cross-talk during the burst.
    pub crosstalk_mv: f64,
    /// Decay of the transmitter's ringing after the burst.
    pub ring_tau_us: f64,
    /// Envelope rise/fall time constant of the receiving transducer and filter.
    pub rise_us: f64,
    /// RMS noise at the comparator input.
    pub noise_rms_mv: f64,
    /// Saturation of the receive amplifier and detector: the envelope is clipped here.
    pub vsat_mv: f64,
}

impl Default for FrontEnd {
    fn default() -> Self {
        FrontEnd {
            burst_cycles: 8,
            tick_t: 32,
            timeout_ticks: 1575,
            v0_mv: 2000.0,
            vmin_mv: 20.0,
            tau_us: 200.0,
            crosstalk_mv: 400.0,
            ring_tau_us: 50.0,
            rise_us: 20.0,
            noise_rms_mv: 2.0,
            vsat_mv: 845.0,
        }
    }
}

/// Decay time constants after which a pulse is left out of the envelope (e^-30 < 1e-13).
pub const NEGLIGIBLE_TAUS: f64 = 30.0;
/// Noise is drawn only where the envelope is within this many sigma of the threshold.
pub const NOISE_SIGMAS: f64 = 8.0;

/// T-states of one 40 kHz cycle: 8 MHz / 40 kHz = 200.
pub const CYCLE_40KHZ_T: u64 = 200;

impl FrontEnd {
    /// Burst length in microseconds (8 cycles = 200 us).
    pub fn burst_us(&self) -> f64 {
        self.burst_cycles as f64 * 25.0
    }

    /// Burst length in T-states (8 cycles = 1,600 T).
    pub fn burst_t(&self) -> u64 {
        self.burst_cycles as u64 * CYCLE_40KHZ_T
    }

    /// The threshold `t_us` after the start of the burst.
    pub fn threshold_mv(&self, t_us: f64, hold_min: bool) -> f64 {
        if hold_min {
            self.vmin_mv
        } else {
            self.vmin_mv + (self.v0_mv - self.vmin_mv) * (-t_us / self.tau_us).exp()
        }
    }

    fn pulse(&self, amp: f64, t_us: f64, decay_us: f64) -> f64 {
        let tb = self.burst_us();
        if t_us < 0.0 {
            0.0
        } else if t_us < tb {
            amp * (1.0 - (-t_us / self.rise_us).exp())
        } else {
            amp * (1.0 - (-tb / self.rise_us).exp()) * (-(t_us - tb) / decay_us).exp()
        }
    }

    /// Noise-free received envelope `t_us` after the start of the burst (clipped at Vsat).
    pub fn envelope_mv(&self, profile: &EchoProfile, t_us: f64) -> f64 {
        let mut e = self.pulse(self.crosstalk_mv, t_us, self.ring_tau_us);
        for echo in &profile.echoes {
            let te = 2.0 * echo.range_mm / SPEED_OF_SOUND_MM_PER_US;
            e += self.pulse(echo.amplitude_mv, t_us - te, self.rise_us);
        }
        e.min(self.vsat_mv)
    }

    /// The nearest range the decaying threshold lets through: `c t_min / 2` with
    /// `t_min = tau ln((V0 - Vmin) / (Vsat - Vmin))` (0 when Vsat is above V0).
    pub fn min_range_mm(&self) -> f64 {
        let ratio = (self.v0_mv - self.vmin_mv) / (self.vsat_mv - self.vmin_mv);
        self.tau_us * ratio.max(1.0).ln() * SPEED_OF_SOUND_MM_PER_US / 2.0
    }

    /// Runs the comparator over one ping: the first tick (1-based) where the noisy envelope
    /// exceeds the threshold, or `None` for a time-out.
    ///
    /// Cost: a ping is evaluated tick by tick (1,575 ticks), so the work per tick is kept
    /// small. A pulse more than [`NEGLIGIBLE_TAUS`] time constants into its decay adds under
    /// e^-30 of its amplitude (under 1e-10 mV) and is left out; the noise sample of a tick is
    /// drawn only where it could matter, when the envelope is within [`NOISE_SIGMAS`] sigma of
    /// the threshold (a larger excursion has probability 6e-16). The threshold's exponential
    /// is advanced by one multiplication per tick. A tick whose envelope is bounded clear of
    /// the threshold needs no exponential at all: each pulse is bounded by its amplitude, and
    /// once it decays by a running product ([`PulseBound`]), so the transmit ringing (1.5 ms
    /// of tail) and an echo's tail cost a multiplication per tick, not two exponentials (with
    /// the per-front-end tables, one product bounds all the decaying echoes together).
    pub fn first_crossing(
        &self,
        profile: &EchoProfile,
        hold_min: bool,
        noise: &mut Pcg32,
    ) -> Option<u32> {
        match TickTables::of(self) {
            Some(tables) => self.first_crossing_tabled(&tables, profile, hold_min, noise),
            None => self.first_crossing_chained(profile, hold_min, noise),
        }
    }

    /// [`FrontEnd::first_crossing`] with the threshold and the transmit ringing at each tick
    /// read from `tables` (the values the chained loop computes, so the same crossing and
    /// the same noise draws): a ping then costs an exponential only where an echo is near
    /// the threshold, and a tick a few additions (the decaying echoes' bounds are one
    /// running product, see `BOUND_SLACK`).
    fn first_crossing_tabled(
        &self,
        tables: &TickTables,
        profile: &EchoProfile,
        hold_min: bool,
        noise: &mut Pcg32,
    ) -> Option<u32> {
        let tick_us = self.tick_t as f64 / crate::time::T_PER_US as f64;
        let tb = self.burst_us();
        let ring_end_us = tb + NEGLIGIBLE_TAUS * self.ring_tau_us;
        let echo_len_us = tb + NEGLIGIBLE_TAUS * self.rise_us;
        let mut arrivals: Vec<(f64, f64)> = profile
            .echoes
            .iter()
            .map(|e| (2.0 * e.range_mm / SPEED_OF_SOUND_MM_PER_US, e.amplitude_mv))
            .collect();
        arrivals.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut first, mut last) = (0, 0);
        let echo_q = PulseBound::per_tick(tick_us, self.rise_us);
        let rise_gain = 1.0 - (-tb / self.rise_us).exp();
        let margin = NOISE_SIGMAS * self.noise_rms_mv;
        let loud = if hold_min { &tables.loud_held } else { &tables.loud };
        // The echoes' bound in two parts (the chained loop's `PulseBound`s summed, without a
        // product per echo per tick): `arrivals[first..decaying_to]` are past their burst,
        // and all of them decay with the same time constant, so one running product bounds
        // their sum (`decay_bound`: each joins at its amplitude, then shrinks by `Q` a tick,
        // as its own bound would; one that dies away is left in, a bound still); those
        // still in their burst are bounded by their amplitudes. Summed in another order than
        // the envelope, so the sum is widened by `BOUND_SLACK` before the test.
        let (mut decaying_to, mut decay_bound) = (0, 0.0f64);
        let mut k = 0;
        while k < self.timeout_ticks {
            k += 1;
            let (threshold_k, ring_k) =
                (tables.threshold[k as usize - 1], tables.ring[k as usize - 1]);
            let t_us = k as f64 * tick_us;
            let threshold = if hold_min { self.vmin_mv } else { threshold_k };
            while last < arrivals.len() && arrivals[last].0 <= t_us {
                last += 1;
            }
            while first < last && t_us - arrivals[first].0 >= echo_len_us {
                first += 1;
            }
            if first == last {
                // Nothing under way: the decaying part starts again from nothing.
                (decaying_to, decay_bound) = (first, 0.0);
                // No echo under way: up to the next loud tick or the next arrival, whichever
                // comes first, every tick is skipped below without a draw (no state changes).
                let next_loud = loud[k as usize - 1];
                if next_loud > k {
                    let next = arrivals
                        .get(last)
                        .map_or(u32::MAX, |a| first_tick_at_or_after(a.0, tick_us, k));
                    k = next_loud.min(next) - 1;
                    continue;
                }
            }
            // Those decaying since an earlier tick shrink (none below 1e-100, as a
            // `PulseBound`: no product that could reach subnormals); those whose decay
            // begins at this tick join at their amplitude. Arrivals are sorted, so the
            // decaying ones are a prefix of those under way.
            if decay_bound > 1e-100 {
                decay_bound *= echo_q;
            }
            decaying_to = decaying_to.max(first);
            while decaying_to < last && t_us - arrivals[decaying_to].0 >= tb {
                decay_bound += arrivals[decaying_to].1.max(0.0);
                decaying_to += 1;
            }
            // The ringing's own value bounds it.
            let ringing = t_us < ring_end_us;
            let mut bound = if ringing { ring_k } else { 0.0 } + decay_bound;
            for a in &arrivals[decaying_to..last] {
                bound += a.1.max(0.0);
            }
            if bound * BOUND_SLACK + margin <= threshold {
                continue;
            }
            let mut e = 0.0;
            if ringing {
                e += ring_k;
            }
            for &(te, amp) in &arrivals[first..last] {
                e += self.pulse_with(rise_gain, amp, t_us - te, self.rise_us);
            }
            let e = e.min(self.vsat_mv);
            if e + margin <= threshold {
                continue;
            }
            let n = if self.noise_rms_mv > 0.0 {
                self.noise_rms_mv * rng::gaussian(noise)
            } else {
                0.0
            };
            if e + n > threshold {
                return Some(k);
            }
        }
        None
    }

    /// [`FrontEnd::first_crossing`] computing everything as it goes (front ends the tables
    /// do not take: not finite, or a window over [`TickTables::MAX_TICKS`]).
    fn first_crossing_chained(
        &self,
        profile: &EchoProfile,
        hold_min: bool,
        noise: &mut Pcg32,
    ) -> Option<u32> {
        let tick_us = self.tick_t as f64 / crate::time::T_PER_US as f64;
        let tb = self.burst_us();
        let ring_end_us = tb + NEGLIGIBLE_TAUS * self.ring_tau_us;
        let echo_len_us = tb + NEGLIGIBLE_TAUS * self.rise_us;
        // (arrival, amplitude, bound on the pulse from this tick on, decaying)
        let mut arrivals: Vec<(f64, f64, PulseBound)> = profile
            .echoes
            .iter()
            .map(|e| {
                let te = 2.0 * e.range_mm / SPEED_OF_SOUND_MM_PER_US;
                (te, e.amplitude_mv, PulseBound::new(e.amplitude_mv))
            })
            .collect();
        arrivals.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Arrivals before `first` have died away; those from `last` on have not begun.
        let (mut first, mut last) = (0, 0);
        let decay = (-tick_us / self.tau_us).exp();
        // The factor a pulse's bound shrinks by per tick once it decays (see PulseBound).
        let ring_q = PulseBound::per_tick(tick_us, self.ring_tau_us);
        let echo_q = PulseBound::per_tick(tick_us, self.rise_us);
        let mut ring = PulseBound::new(self.crosstalk_mv);
        // `1 - e^(-Tb/tr)` of every decaying pulse, computed once (the same value `pulse` has).
        let rise_gain = 1.0 - (-tb / self.rise_us).exp();
        let mut excess = self.v0_mv - self.vmin_mv;
        let margin = NOISE_SIGMAS * self.noise_rms_mv;
        for k in 1..=self.timeout_ticks {
            let t_us = k as f64 * tick_us;
            excess *= decay;
            let threshold = if hold_min { self.vmin_mv } else { self.vmin_mv + excess };
            while last < arrivals.len() && arrivals[last].0 <= t_us {
                last += 1;
            }
            while first < last && t_us - arrivals[first].0 >= echo_len_us {
                first += 1;
            }
            // Each bound is at least its pulse, and rounding is monotonic, so this sum in the
            // envelope's own order bounds the envelope: where even it stays clear of the
            // threshold, the exponentials are not needed (the same ticks are skipped, the
            // same noise drawn, bit for bit).
            let mut bound = 0.0;
            if t_us < ring_end_us {
                bound += ring.at(t_us >= tb, ring_q);
            }
            for a in &mut arrivals[first..last] {
                bound += a.2.at(t_us - a.0 >= tb, echo_q);
            }
            if bound + margin <= threshold {
                continue;
            }
            let mut e = 0.0;
            if t_us < ring_end_us {
                e += self.pulse_with(rise_gain, self.crosstalk_mv, t_us, self.ring_tau_us);
            }
            for &(te, amp, _) in &arrivals[first..last] {
                e += self.pulse_with(rise_gain, amp, t_us - te, self.rise_us);
            }
            let e = e.min(self.vsat_mv);
            if e + margin <= threshold {
                continue; // no draw: the noise cannot reach the threshold here
            }
            let n = if self.noise_rms_mv > 0.0 {
                self.noise_rms_mv * rng::gaussian(noise)
            } else {
                0.0
            };
            if e + n > threshold {
                return Some(k);
            }
        }
        None
    }

    /// [`FrontEnd::pulse`] with its `1 - e^(-Tb/tr)` given (`rise_gain`): the same value.
    fn pulse_with(&self, rise_gain: f64, amp: f64, t_us: f64, decay_us: f64) -> f64 {
        let tb = self.burst_us();
        if t_us < 0.0 {
            0.0
        } else if t_us < tb {
            amp * (1.0 - (-t_us / self.rise_us).exp())
        } else {
            amp * rise_gain * (-(t_us - tb) / decay_us).exp()
        }
    }

    /// Range in mm that `ticks` counter ticks stand for: ticks x tick x c / 2.
    pub fn ticks_to_mm(&self, ticks: u32) -> f64 {
        ticks as f64
            * (self.tick_t as f64 / crate::time::T_PER_US as f64)
            * SPEED_OF_SOUND_MM_PER_US
            / 2.0
    }
}

/// A front end's comparator inputs that are the same at every ping: per tick (index k - 1
/// for tick k) the decaying threshold (the chained product `(V0 - Vmin) d^k` plus Vmin, as
/// the loop forms it) and the transmit ringing's envelope (`pulse`, as the loop would call
/// it; 0 past the ringing's end, where the loop leaves it out). Pure functions of the front
/// end, kept per thread for the few front ends in use.
#[derive(Debug)]
struct TickTables {
    threshold: Vec<f64>,
    ring: Vec<f64>,
    /// Per tick k (index k - 1): the first tick from k on that is loud, i.e. where the
    /// ringing alone, with no echo under way, is not skipped (`ring + margin > threshold`,
    /// evaluated as the loop does); `timeout_ticks + 1` if none. `loud_held`: the same
    /// against the held threshold `Vmin`.
    loud: Vec<u32>,
    loud_held: Vec<u32>,
}

impl TickTables {
    /// Longer windows are computed as they go (a learning robot's is 1,575 ticks).
    const MAX_TICKS: u32 = 1 << 16;
    /// Front ends kept per thread (a run has one or two).
    const KEPT: usize = 4;

    fn build(fe: &FrontEnd) -> TickTables {
        let tick_us = fe.tick_t as f64 / crate::time::T_PER_US as f64;
        let ring_end_us = fe.burst_us() + NEGLIGIBLE_TAUS * fe.ring_tau_us;
        let decay = (-tick_us / fe.tau_us).exp();
        let mut excess = fe.v0_mv - fe.vmin_mv;
        let n = fe.timeout_ticks as usize;
        let (mut threshold, mut ring) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for k in 1..=fe.timeout_ticks {
            let t_us = k as f64 * tick_us;
            excess *= decay;
            threshold.push(fe.vmin_mv + excess);
            ring.push(if t_us < ring_end_us {
                fe.pulse(fe.crosstalk_mv, t_us, fe.ring_tau_us)
            } else {
                0.0
            });
        }
        let margin = NOISE_SIGMAS * fe.noise_rms_mv;
        let next_loud = |thr: &dyn Fn(usize) -> f64| {
            let mut next = vec![0u32; n];
            let mut after = fe.timeout_ticks + 1;
            for i in (0..n).rev() {
                // The loop's test with no echo: `0 (+ ring) + margin <= threshold`.
                let t_us = (i + 1) as f64 * tick_us;
                let mut bound = 0.0;
                if t_us < ring_end_us {
                    bound += ring[i];
                }
                let quiet = bound + margin <= thr(i);
                if !quiet {
                    after = i as u32 + 1;
                }
                next[i] = after;
            }
            next
        };
        let loud = next_loud(&|i| threshold[i]);
        let loud_held = next_loud(&|_| fe.vmin_mv);
        TickTables { threshold, ring, loud, loud_held }
    }

    /// The tables of `fe`, or `None` where the chained loop must run (a field not finite,
    /// where a table's sums could order NaNs differently; a window too long to keep).
    fn of(fe: &FrontEnd) -> Option<std::rc::Rc<TickTables>> {
        use std::cell::RefCell;
        use std::rc::Rc;
        thread_local! {
            static KEPT: RefCell<Vec<(FrontEnd, Rc<TickTables>)>> = const { RefCell::new(Vec::new()) };
        }
        let finite = [
            fe.v0_mv,
            fe.vmin_mv,
            fe.tau_us,
            fe.crosstalk_mv,
            fe.ring_tau_us,
            fe.rise_us,
            fe.noise_rms_mv,
            fe.vsat_mv,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !finite || fe.timeout_ticks > Self::MAX_TICKS {
            return None;
        }
        KEPT.with(|kept| {
            let mut kept = kept.borrow_mut();
            if let Some((_, t)) = kept.iter().find(|(f, _)| f == fe) {
                return Some(Rc::clone(t));
            }
            let t = Rc::new(TickTables::build(fe));
            if kept.len() == Self::KEPT {
                kept.remove(0);
            }
            kept.push((*fe, Rc::clone(&t)));
            Some(t)
        })
    }
}

/// The first tick after tick `k` (1-based) whose time `j tick_us` is at or past `te_us`, as
/// the comparator's `arrival <= t_us` test decides it; `u32::MAX` if there is none.
fn first_tick_at_or_after(te_us: f64, tick_us: f64, k: u32) -> u32 {
    let at = |j: u32| te_us <= j as f64 * tick_us;
    if !(te_us.is_finite() && tick_us > 0.0) {
        return if at(k + 1) { k + 1 } else { u32::MAX };
    }
    // A guess from the division, then moved to the exact tick the test picks.
    let mut j = ((te_us / tick_us).ceil().max(0.0) as u32).max(k + 1);
    while j > k + 1 && at(j - 1) {
        j -= 1;
    }
    while j < u32::MAX && !at(j) {
        j += 1;
    }
    j
}

/// How much the tabled comparator widens its sum of the pulses' bounds: summed in another
/// order than the envelope (the ringing, the decaying echoes' running product, then those in
/// their burst), the rounded sum can fall a few units in the last place (relative 1e-13 over
/// a window of running products) under the envelope's when a pulse meets its bound; 1e-9
/// relative covers that many times over, and costs nothing near a threshold it is clear of.
const BOUND_SLACK: f64 = 1.0 + 1e-9;

/// An upper bound on one pulse of the envelope, tick by tick, without an exponential.
///
/// A pulse never exceeds its amplitude `A` (each factor of `pulse` is at most 1). From the
/// first tick of its decay on (the tick where `pulse` takes its decaying branch, whose
/// exponent is then at most 0), it is `A (1 - e^(-Tb/tr)) e^(-(t - te - Tb)/tau)`, which
/// shrinks by exactly `q = e^(-tick/tau)` per tick: so `A Q^n` bounds it n ticks later, with
/// `Q` a little above `q` (1e-9 relative) to cover the rounding of the exponentials and of
/// the running product (under 1e-12 relative over a window). Amplitudes below 1e-100 keep
/// `A` (no product that could reach subnormals).
#[derive(Clone, Copy, Debug)]
struct PulseBound {
    value: f64,
    decaying: bool,
}

impl PulseBound {
    fn new(amp: f64) -> Self {
        PulseBound { value: amp.max(0.0), decaying: false }
    }

    /// `Q` for a pulse decaying with time constant `tau_us`.
    fn per_tick(tick_us: f64, tau_us: f64) -> f64 {
        let q = (-tick_us / tau_us).exp();
        if q.is_finite() && q <= 1.0 {
            q * (1.0 + 1e-9)
        } else {
            1.0 // not a decay (a broken time constant): keep the amplitude as the bound
        }
    }

    /// The bound at this tick; `decaying`: the pulse is past its burst at this tick.
    fn at(&mut self, decaying: bool, q: f64) -> f64 {
        if decaying && self.value > 1e-100 {
            if self.decaying {
                self.value *= q;
            }
            self.decaying = true;
        }
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_echo_amplitudes_by_hand() {
        // 1 m: 1000 * 0.1 * 10^(-2.6/20) = 100 * 0.74131 = 74.13 mV
        assert!((wall_echo_mv(1000.0) - 74.13).abs() < 0.01);
        // 500 mm: 1000 * 0.2 * 10^(-1.3/20) = 200 * 0.86099 = 172.20 mV
        assert!((wall_echo_mv(500.0) - 172.20).abs() < 0.01);
    }

    /// The comparator as it was before the envelope bound: every tick's envelope computed.
    fn first_crossing_plain(
        fe: &FrontEnd,
        profile: &EchoProfile,
        hold_min: bool,
        noise: &mut Pcg32,
    ) -> Option<u32> {
        let tick_us = fe.tick_t as f64 / crate::time::T_PER_US as f64;
        let tb = fe.burst_us();
        let ring_end_us = tb + NEGLIGIBLE_TAUS * fe.ring_tau_us;
        let echo_len_us = tb + NEGLIGIBLE_TAUS * fe.rise_us;
        let mut arrivals: Vec<(f64, f64)> = profile
            .echoes
            .iter()
            .map(|e| (2.0 * e.range_mm / SPEED_OF_SOUND_MM_PER_US, e.amplitude_mv))
            .collect();
        arrivals.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut first, mut last) = (0, 0);
        let decay = (-tick_us / fe.tau_us).exp();
        let mut excess = fe.v0_mv - fe.vmin_mv;
        let margin = NOISE_SIGMAS * fe.noise_rms_mv;
        for k in 1..=fe.timeout_ticks {
            let t_us = k as f64 * tick_us;
            excess *= decay;
            let threshold = if hold_min { fe.vmin_mv } else { fe.vmin_mv + excess };
            let mut e = 0.0;
            if t_us < ring_end_us {
                e += fe.pulse(fe.crosstalk_mv, t_us, fe.ring_tau_us);
            }
            while last < arrivals.len() && arrivals[last].0 <= t_us {
                last += 1;
            }
            while first < last && t_us - arrivals[first].0 >= echo_len_us {
                first += 1;
            }
            for &(te, amp) in &arrivals[first..last] {
                e += fe.pulse(amp, t_us - te, fe.rise_us);
            }
            let e = e.min(fe.vsat_mv);
            if e + margin <= threshold {
                continue;
            }
            let n =
                if fe.noise_rms_mv > 0.0 { fe.noise_rms_mv * rng::gaussian(noise) } else { 0.0 };
            if e + n > threshold {
                return Some(k);
            }
        }
        None
    }

    proptest::proptest! {
        #[test]
        fn the_envelope_bound_changes_no_crossing_and_no_noise_draw(
            echoes in proptest::collection::vec((0.0f64..1200.0, 0.0f64..3000.0), 0..8),
            hold_min: bool,
            seed: u64,
            dwarf: bool,
        ) {
            // The learning robot's front end, or one with the Dwarf's burst, window and clip.
            let fe = if dwarf {
                FrontEnd { burst_cycles: 4, timeout_ticks: 760, vsat_mv: 1298.0, ..FrontEnd::default() }
            } else {
                FrontEnd::default()
            };
            let profile = EchoProfile {
                echoes: echoes.iter().map(|&(r, a)| Echo { range_mm: r, amplitude_mv: a }).collect(),
            };
            let (mut a, mut b) = (rng::stream(seed, 1), rng::stream(seed, 1));
            let mut c = rng::stream(seed, 1);
            let plain = first_crossing_plain(&fe, &profile, hold_min, &mut b);
            proptest::prop_assert_eq!(fe.first_crossing(&profile, hold_min, &mut a), plain);
            proptest::prop_assert_eq!(fe.first_crossing_chained(&profile, hold_min, &mut c), plain);
            // The same draws were taken: the streams are at the same place.
            let next = rng::gaussian(&mut b).to_bits();
            proptest::prop_assert_eq!(rng::gaussian(&mut a).to_bits(), next);
            proptest::prop_assert_eq!(rng::gaussian(&mut c).to_bits(), next);
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(512))]
        /// Weak echoes near the late threshold (10..60 mV against 20 mV + noise): the ticks
        /// where only the decaying bounds (not the amplitudes) keep the exponentials away.
        #[test]
        fn decaying_bounds_change_no_crossing_near_the_threshold(
            echoes in proptest::collection::vec((100.0f64..1200.0, 10.0f64..60.0), 1..6),
            seed: u64,
        ) {
            let fe = FrontEnd::default();
            let profile = EchoProfile {
                echoes: echoes.iter().map(|&(r, a)| Echo { range_mm: r, amplitude_mv: a }).collect(),
            };
            let (mut a, mut b) = (rng::stream(seed, 2), rng::stream(seed, 2));
            proptest::prop_assert_eq!(
                fe.first_crossing(&profile, false, &mut a),
                first_crossing_plain(&fe, &profile, false, &mut b)
            );
            proptest::prop_assert_eq!(rng::gaussian(&mut a).to_bits(), rng::gaussian(&mut b).to_bits());
        }

        /// The bound is at least the pulse at every tick of its window, for the ring and echoes.
        #[test]
        fn a_pulse_bound_is_never_below_its_pulse(amp in 0.0f64..5000.0, te in 0.0f64..3000.0) {
            let fe = FrontEnd::default();
            let tick_us = 4.0;
            let tb = fe.burst_us();
            for (decay_us, te) in [(fe.ring_tau_us, 0.0), (fe.rise_us, te)] {
                let q = PulseBound::per_tick(tick_us, decay_us);
                let mut bound = PulseBound::new(amp);
                for k in 1..=fe.timeout_ticks {
                    let t_us = k as f64 * tick_us;
                    if t_us < te {
                        continue;
                    }
                    let b = bound.at(t_us - te >= tb, q);
                    let p = fe.pulse(amp, t_us - te, decay_us);
                    proptest::prop_assert!(p <= b, "tick {k}: pulse {p} above bound {b}");
                }
            }
        }
    }

    proptest::proptest! {
        /// The skip's arrival tick is the first tick a linear scan with the loop's own test
        /// (`te <= j tick`) finds after tick k.
        #[test]
        fn the_next_arrival_tick_is_the_scans(te in -100.0f64..7000.0, k in 0u32..1800, dwarf: bool) {
            let tick_us = if dwarf { 4.0 } else { 32.0 / 8.0 * 1.25 };
            let scan = (k + 1..=4000).find(|&j| te <= j as f64 * tick_us).unwrap();
            proptest::prop_assert_eq!(first_tick_at_or_after(te, tick_us, k), scan);
        }
    }

    #[test]
    fn next_arrival_tick_by_hand() {
        // 4 us ticks: an echo arriving at 10 us is first seen at tick 3 (12 us), at 8 us at
        // tick 2 (8 <= 8); after tick 5 the next is tick 6; never for NaN or infinity.
        assert_eq!(first_tick_at_or_after(10.0, 4.0, 0), 3);
        assert_eq!(first_tick_at_or_after(8.0, 4.0, 0), 2);
        assert_eq!(first_tick_at_or_after(8.0, 4.0, 5), 6);
        assert_eq!(first_tick_at_or_after(f64::NAN, 4.0, 0), u32::MAX);
        assert_eq!(first_tick_at_or_after(f64::INFINITY, 4.0, 0), u32::MAX);
        assert_eq!(first_tick_at_or_after(f64::NEG_INFINITY, 4.0, 7), 8);
    }

    #[test]
    fn threshold_by_hand() {
        let fe = FrontEnd::default();
        assert_eq!(fe.threshold_mv(0.0, false), 2000.0);
        // t = tau: 20 + 1980 e^-1 = 20 + 728.40 = 748.40
        assert!((fe.threshold_mv(200.0, false) - 748.40).abs() < 0.01);
        // 3 ms = 15 tau: 20 + 1980 * 3.06e-7 = 20.0006
        assert!((fe.threshold_mv(3000.0, false) - 20.0).abs() < 0.001);
        assert_eq!(fe.threshold_mv(0.0, true), 20.0);
    }

    #[test]
    fn cross_talk_and_ringing_stay_below_the_decaying_threshold() {
        // The design condition for V0: without echoes, nothing may cross. X = 400 mV < V(200 us)
        // = 748 mV at the end of the burst, and the ringing (tau 50 us) falls faster than V.
        let fe = FrontEnd { noise_rms_mv: 0.0, ..FrontEnd::default() };
        let mut r = rng::stream(0, 0);
        assert_eq!(fe.first_crossing(&EchoProfile::none(), false, &mut r), None);
    }
}
