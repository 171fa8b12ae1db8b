//! Infrared link physics: a ring of 12 LEDs to four photodiodes, distance, line of sight
//! over the walls, a noise floor, and the DPSK bit error probability.
//!
//! Geometry (heights chosen; the paper gives only the 140 mm body and the 120 mm wall):
//! the LED ring sits at 125 mm, the photodiodes at 135 mm, both above the wall top. A straight
//! line between two points above 120 mm stays above 120 mm, so with the paper's walls two
//! robots in neighbouring arenas always see each other; a wall (or box) taller than the line
//! where the line crosses it blocks it completely (at 950 nm the Fresnel zone is about a
//! millimetre, so no diffraction is modelled), and so does a third robot (140 mm) in between.
//! Reflections off walls are not modelled.
//!
//! Link budget:
//! - LED k (k = 0..11) points 30k degrees off the heading, horizontally, with a generalised
//!   Lambertian pattern `I0 cos^m(a)`, `m = -ln 2 / ln cos 30 = 4.82` (60 degree half-power
//!   full angle). `I0` = 10 mW/sr at 50 mA (a typical 950 nm LED; assumed). The ring's sum
//!   varies by under 0.01% with direction: 2.071 I0 = 20.7 mW/sr.
//! - Photodiode j (j = 0..3) points 90j degrees off the heading with a cosine response
//!   (120 degree half-power full angle means m = 1), 7.5 mm^2 area, 0.6 A/W at 950 nm (BPW34
//!   class; assumed); the four are summed.
//! - Photocurrent `i = R A_eff I / d^2` (d in metres); carrier power `i^2 / 2`.
//! - Noise: white, `noise_a_rt_hz` A/sqrt(Hz) referred to the photodiode. Calibrated to the
//!   paper's "range over 5 m": face to face at 5 m, `Eb/N0 = ln(0.5 / 1e-5) = 10.82` (a bit
//!   error rate of 1e-5); this gives 23.1 pA/sqrt(Hz) (receiver front end, FM demodulator and
//!   ambient light lumped together).
//! - `Eb/N0 = (i^2 / 2) / (N0 Rb)`, `Rb` = 1200 bit/s; DPSK: `Pe = 0.5 exp(-Eb/N0)`.
//!
//! Range: the receiver's carrier detect (squelch). The FM/DPSK receiver IC of the period
//! (SA604A-class IF with an RSSI output, or an MC3361 with its squelch comparator) gates its
//! data output with a comparator on the carrier level: below it the slicer holds the line at
//! mark, so the UART sees no edges at all (and the modem's CARRIER bit stays clear), instead
//! of demodulated noise. A designer sets that threshold at the receiver's sensitivity, the
//! level quoted for a data receiver at a bit error rate of 1e-3 (as 1990s data receivers are
//! specified, e.g. RFM's TR1000): a weaker carrier gives mostly garbage (a 230-bit packet
//! fails more than 21% of the time from the geometry alone), and a squelch open on noise
//! would feed the UART false start bits. So a receiver hears a transmitter exactly when the
//! line of sight is clear and `Eb/N0 >= ln(0.5 / 1e-3) = 6.2146` ([`SQUELCH_EB_N0`]), i.e. a
//! photocurrent of at least `23.1 pA/sqrt(Hz) * sqrt(2 * 1200 * 6.2146) = 2.821 nA`
//! ([`squelch_signal_a`]): 0.627 mW/m^2 on one photodiode's axis, the order of an integrated
//! 950 nm receiver of 1997 (Temic/Vishay TSOP17xx: minimum irradiance 0.35 to 0.5 mW/m^2).
//! Face to face (one photodiode on the line) that is `5 m * (10.850 / 6.2146)^(1/4)` = 5.75 m;
//! with the receiver turned 45 degrees (two photodiodes at cos 45) 2^(1/4) further, 6.83 m;
//! never beyond [`max_range_mm`]. Below the threshold nothing arrives: the link costs
//! nothing and its loss process is left alone (it catches up when the link is heard again,
//! [`super::GilbertElliott::skip`]). A blocked line of sight is silence too.

use glam::DVec3;

use super::kinematics::Pose;

/// Parameters of the infrared link.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IrParams {
    pub led_count: usize,
    pub led_half_power_full_angle_deg: f64,
    /// Radiant intensity on axis of one LED at its 50 mA drive (W/sr).
    pub led_intensity_w_sr: f64,
    pub led_height_mm: f64,
    pub photodiode_count: usize,
    pub photodiode_half_power_full_angle_deg: f64,
    pub photodiode_area_mm2: f64,
    pub responsivity_a_w: f64,
    pub photodiode_height_mm: f64,
    /// Noise current spectral density referred to the photodiode (A/sqrt(Hz)).
    pub noise_a_rt_hz: f64,
    pub bit_rate_hz: f64,
}

impl Default for IrParams {
    fn default() -> Self {
        Self {
            led_count: 12,
            led_half_power_full_angle_deg: 60.0,
            led_intensity_w_sr: 0.010,
            led_height_mm: 125.0,
            photodiode_count: 4,
            photodiode_half_power_full_angle_deg: 120.0,
            photodiode_area_mm2: 7.5,
            responsivity_a_w: 0.6,
            photodiode_height_mm: 135.0,
            noise_a_rt_hz: 23.1e-12,
            bit_rate_hz: 1200.0,
        }
    }
}

/// One direction of a link, evaluated.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IrLink {
    /// Straight-line (3-D) distance between LED ring and photodiodes (mm).
    pub distance_mm: f64,
    /// The line of sight clears walls, obstacles and other robots.
    pub clear: bool,
    /// Photocurrent amplitude (A); 0 when blocked.
    pub signal_a: f64,
    /// Energy per bit over noise density (linear).
    pub eb_n0: f64,
    /// Per-bit error probability of the DPSK demodulator (0.5 when blocked).
    pub bit_error_probability: f64,
    /// The receiver's carrier detect opens: the line of sight is clear and the carrier is at
    /// or above the squelch ([`SQUELCH_EB_N0`]). When false the receiver hears nothing.
    pub heard: bool,
}

/// The bit error rate at which the receiver's squelch opens (its sensitivity, see the
/// module's "Range").
pub const SQUELCH_BIT_ERROR_PROBABILITY: f64 = 1e-3;

/// `Eb/N0` at which the squelch opens: `ln(0.5 / 1e-3)` = 6.2146 (DPSK, `Pe = 0.5 e^-x`).
pub const SQUELCH_EB_N0: f64 = 6.214_608_098_422_191;

/// The photocurrent amplitude (A) at which the squelch opens: `Eb/N0 = SQUELCH_EB_N0`.
pub fn squelch_signal_a(p: &IrParams) -> f64 {
    p.noise_a_rt_hz * (2.0 * p.bit_rate_hz * SQUELCH_EB_N0).sqrt()
}

/// An upper bound of [`ring_response`] over every direction: the largest of 1,024 samples
/// over one period of the ring (`2 pi / count`), plus the most the sum can change between
/// samples (each `cos^m` term's slope is at most `m` for `m >= 1`, and at most `count`
/// terms; for `m < 1` each term is just bounded by 1).
fn ring_response_bound(count: usize, m: f64) -> f64 {
    if count == 0 {
        return 0.0;
    }
    if m.is_nan() || m < 1.0 {
        return count as f64;
    }
    const SAMPLES: usize = 1024;
    let period = std::f64::consts::TAU / count as f64;
    let step = period / SAMPLES as f64;
    let max = (0..=SAMPLES)
        .map(|k| {
            let a = k as f64 * step;
            ring_response(0.0, count, m, DVec3::new(a.cos(), a.sin(), 0.0))
        })
        .fold(0.0, f64::max);
    max + count as f64 * m * step / 2.0
}

/// A horizontal distance (mm) beyond which no receiver hears any transmitter, whatever
/// their headings: the squelch's photocurrent reached with both rings at their bounds
/// ([`ring_response_bound`]), the distance no shorter than its horizontal part. About 6.9 m
/// with the defaults. Infinite when the parameters give no bound (no noise, say).
pub fn max_range_mm(p: &IrParams) -> f64 {
    let i_led = p.led_intensity_w_sr
        * ring_response_bound(p.led_count, lambertian_order(p.led_half_power_full_angle_deg));
    let area_m2 = p.photodiode_area_mm2
        * 1e-6
        * ring_response_bound(
            p.photodiode_count,
            lambertian_order(p.photodiode_half_power_full_angle_deg),
        );
    let d_m = (p.responsivity_a_w * area_m2 * i_led / squelch_signal_a(p)).sqrt();
    let d_mm = d_m * 1000.0;
    if d_mm.is_finite() {
        d_mm
    } else {
        f64::INFINITY
    }
}

impl IrLink {
    /// Eb/N0 in decibels (minus infinity when blocked).
    pub fn eb_n0_db(&self) -> f64 {
        10.0 * self.eb_n0.log10()
    }
}

/// The Lambertian order `m` for a half-power full angle: `cos^m(half) = 1/2`.
pub fn lambertian_order(half_power_full_angle_deg: f64) -> f64 {
    -std::f64::consts::LN_2 / (half_power_full_angle_deg / 2.0).to_radians().cos().ln()
}

/// Sum over `count` elements spaced evenly round the heading of `cos^m` of the angle between
/// each element's (horizontal) axis and the unit direction `dir`.
fn ring_response(heading_rad: f64, count: usize, m: f64, dir: DVec3) -> f64 {
    (0..count)
        .map(|k| {
            let a = heading_rad + std::f64::consts::TAU * k as f64 / count as f64;
            let c = a.cos() * dir.x + a.sin() * dir.y;
            if c > 0.0 {
                c.powf(m)
            } else {
                0.0
            }
        })
        .sum()
}

/// DPSK bit error probability: `0.5 exp(-Eb/N0)`.
pub fn dpsk_bit_error_probability(eb_n0: f64) -> f64 {
    0.5 * (-eb_n0).exp()
}

/// The link budget from `tx` to `rx`; `clear` is the line-of-sight verdict (see
/// [`super::World::ir_line_of_sight`]).
pub fn link(tx: &Pose, rx: &Pose, p: &IrParams, clear: bool) -> IrLink {
    let from = DVec3::new(tx.x_mm, tx.y_mm, p.led_height_mm);
    let to = DVec3::new(rx.x_mm, rx.y_mm, p.photodiode_height_mm);
    let d = to - from;
    let distance_mm = d.length();
    if !clear || distance_mm < 1e-9 {
        return IrLink {
            distance_mm,
            clear,
            signal_a: 0.0,
            eb_n0: 0.0,
            bit_error_probability: 0.5,
            heard: false,
        };
    }
    let dir = d / distance_mm;
    let m_led = lambertian_order(p.led_half_power_full_angle_deg);
    let m_pd = lambertian_order(p.photodiode_half_power_full_angle_deg);
    let intensity_w_sr =
        p.led_intensity_w_sr * ring_response(tx.heading_rad, p.led_count, m_led, dir);
    let area_m2 = p.photodiode_area_mm2
        * 1e-6
        * ring_response(rx.heading_rad, p.photodiode_count, m_pd, -dir);
    let d_m = distance_mm / 1000.0;
    let signal_a = p.responsivity_a_w * area_m2 * intensity_w_sr / (d_m * d_m);
    let eb_n0 = (signal_a * signal_a / 2.0) / (p.noise_a_rt_hz.powi(2) * p.bit_rate_hz);
    IrLink {
        distance_mm,
        clear,
        signal_a,
        eb_n0,
        bit_error_probability: dpsk_bit_error_probability(eb_n0),
        heard: eb_n0 >= SQUELCH_EB_N0,
    }
}

/// Per-bit error probability from `tx` to `rx` in free space (nothing in between).
/// For a world with walls, obstacles and other robots use [`super::World::ir_link`].
pub fn bit_error_probability(tx: &Pose, rx: &Pose, p: &IrParams) -> f64 {
    link(tx, rx, p, true).bit_error_probability
}
