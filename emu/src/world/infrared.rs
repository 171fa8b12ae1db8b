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
    }
}

/// Per-bit error probability from `tx` to `rx` in free space (nothing in between).
/// For a world with walls, obstacles and other robots use [`super::World::ir_link`].
pub fn bit_error_probability(tx: &Pose, rx: &Pose, p: &IrParams) -> f64 {
    link(tx, rx, p, true).bit_error_probability
}
