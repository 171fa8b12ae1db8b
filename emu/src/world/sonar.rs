//! Sonar physics: the echo profile a transducer pair hears, by casting rays over its beam.
//!
//! Model (proposed where the paper is silent; see the guide's physical facts):
//! - Rays: `rays` (31) fanned evenly over +/- one -6 dB beam width about the axis.
//! - Beam pattern (pulse-echo, transmitter times receiver, amplitude):
//!   `g(phi) = 2^-((phi / half)^2)`, `half` = half the -6 dB width, so `g = 0.5` (-6 dB) at the
//!   half width and 1/16 (-24 dB) at the fan's edge.
//! - Surface: at 40 kHz (8.6 mm wavelength) walls are mirrors: a specular lobe
//!   `exp(-(psi/psi0)^2)` in the incidence angle `psi` (psi0 = 8 deg), plus a weak diffuse part
//!   `diffuse * cos(psi)` (-34 dB) for edges and rough spots; times the target's reflectivity.
//! - Spreading: the echo of a mirror comes from the image source 2r away: `1 / (2 r)`, with
//!   r in metres, so amplitude 1.0 is a perfect mirror 0.5 m away on the axis.
//!   Closer than 10 mm (the near field) the spreading is held at its 10 mm value.
//! - Air absorption: `alpha` dB/m (1.3) over the 2r round trip.
//! - Grouping: within a run of neighbouring rays on one target, each local maximum of the
//!   amplitude is one echo with that ray's range and amplitude (the specular point, which is
//!   what the threshold detector meets first), so the result hardly depends on the ray count.
//!
//! Echo ranges are one-way distances from the transducer (mm); the round-trip time is
//! `2 range / c`. The board's sonar device turns the profile into a received envelope.

use glam::DVec2;

use super::geometry::Hit;
use super::Target;

/// One echo: one-way range (mm) and amplitude relative to a perfect mirror 0.5 m away on
/// the beam axis without absorption.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Echo {
    pub range_mm: f64,
    pub amplitude: f64,
}

/// A transducer pair's place on the robot (body frame, see [`super::kinematics`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Transducer {
    pub position_mm: DVec2,
    /// Axis relative to the robot's heading (radians, CCW).
    pub angle_rad: f64,
    /// Full -6 dB pulse-echo beam width (degrees).
    pub beam_width_deg: f64,
}

impl Transducer {
    /// The learning robot's three sets: forward on the nose, front-left and front-right at
    /// +/-45 degrees on the front corners (chosen; the paper gives only their directions).
    pub fn learning_robot() -> [Transducer; 3] {
        [
            Transducer::new(100.0, 0.0, 0.0),
            Transducer::new(95.0, 45.0, 45.0),
            Transducer::new(95.0, -45.0, -45.0),
        ]
    }

    /// The Seven Dwarf's two pairs, left and right, 45 degrees off the axis with 50 degree
    /// beams (chosen; the guide's 30-50 degree range at its wide end): between them they
    /// cover +/-95 degrees of wall normals, so a wall met at a grazing angle still returns a
    /// specular echo to one pair. (At +/-30 degrees with 40 degree beams a Dwarf grazing a
    /// wall heard nothing and drove into it.)
    pub fn dwarf() -> [Transducer; 2] {
        let pair = |y_mm: f64, angle_deg: f64| Transducer {
            beam_width_deg: 50.0,
            ..Transducer::new(100.0, y_mm, angle_deg)
        };
        [pair(35.0, 45.0), pair(-35.0, -45.0)]
    }

    /// A transducer at body position (mm) facing `angle_deg` off the heading, 40 degree beam.
    pub fn new(x_mm: f64, y_mm: f64, angle_deg: f64) -> Self {
        Self {
            position_mm: DVec2::new(x_mm, y_mm),
            angle_rad: angle_deg.to_radians(),
            beam_width_deg: 40.0,
        }
    }
}

/// Parameters of the echo model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SonarParams {
    pub rays: usize,
    /// Air absorption (dB/m of path), about 1.3 at 40 kHz.
    pub absorption_db_per_m: f64,
    /// Specular lobe width psi0 (degrees).
    pub specular_lobe_deg: f64,
    /// Diffuse return relative to a mirror at normal incidence.
    pub diffuse: f64,
    /// Echoes weaker than this are dropped.
    pub min_amplitude: f64,
    /// Echoes farther than this are dropped (mm); the device times out before anyway.
    pub max_range_mm: f64,
}

impl Default for SonarParams {
    fn default() -> Self {
        Self {
            rays: 31,
            absorption_db_per_m: 1.3,
            specular_lobe_deg: 8.0,
            diffuse: 0.02,
            min_amplitude: 1e-4,
            max_range_mm: 3000.0,
        }
    }
}

/// How well each kind of target returns sound (chosen: hard walls and boxes are mirrors;
/// a robot's body, with wheels, sensors and gaps, returns less).
pub fn reflectivity(target: Target) -> f64 {
    match target {
        Target::Wall(_) | Target::Obstacle(_) => 1.0,
        Target::Robot(_) => 0.7,
    }
}

/// The pulse-echo beam pattern at `phi_rad` off the axis (amplitude, 1 on the axis).
pub fn beam_gain(phi_rad: f64, beam_width_deg: f64) -> f64 {
    let half = (beam_width_deg / 2.0).to_radians();
    (-(phi_rad / half).powi(2) * std::f64::consts::LN_2).exp()
}

/// The shortest round trip used for spreading (m), see [`ray_amplitude`].
pub const MIN_PATH_M: f64 = 0.02;

/// Amplitude of the return of one ray: beam gain, surface, spreading and absorption.
pub fn ray_amplitude(
    range_mm: f64,
    gain: f64,
    cos_incidence: f64,
    refl: f64,
    p: &SonarParams,
) -> f64 {
    let psi = cos_incidence.clamp(-1.0, 1.0).acos();
    let lobe = p.specular_lobe_deg.to_radians();
    let surface = (-(psi / lobe).powi(2)).exp() + p.diffuse * cos_incidence.max(0.0);
    // Inside the transducer's near field (a 16 mm disc at 8.6 mm wavelength: a^2 / lambda
    // = 7.4 mm) spherical spreading no longer holds: hold the path at 20 mm or more.
    let path_m = (2.0 * range_mm / 1000.0).max(MIN_PATH_M);
    let absorption = 10f64.powf(-p.absorption_db_per_m * path_m / 20.0);
    refl * gain * surface * absorption / path_m
}

/// The echo profile from a transducer at world `origin` with its axis at `axis_rad`;
/// `cast(origin, dir)` returns the first hit along a ray and what was hit.
/// `out` is cleared and filled nearest first.
pub fn echo_profile(
    origin: DVec2,
    axis_rad: f64,
    transducer: &Transducer,
    p: &SonarParams,
    out: &mut Vec<Echo>,
    cast: impl Fn(DVec2, DVec2) -> Option<(Hit, Target)>,
) {
    out.clear();
    let width = transducer.beam_width_deg.to_radians();
    let n = p.rays.max(1);
    // Per ray: what it hit, and the echo it would give.
    let rays: Vec<Option<(Target, Echo)>> = (0..n)
        .map(|k| {
            let phi = if n == 1 { 0.0 } else { -width + 2.0 * width * k as f64 / (n - 1) as f64 };
            let dir = DVec2::from_angle(axis_rad + phi);
            cast(origin, dir).map(|(hit, target)| {
                let amplitude = ray_amplitude(
                    hit.t_mm,
                    beam_gain(phi, transducer.beam_width_deg),
                    -dir.dot(hit.normal),
                    reflectivity(target),
                    p,
                );
                (target, Echo { range_mm: hit.t_mm, amplitude })
            })
        })
        .collect();
    // An echo at each local maximum of amplitude within a run of rays on one target
    // (strictly above the left neighbour, at least the right one: plateaus count once).
    let same = |k: usize, t: Target| matches!(rays.get(k), Some(Some((u, _))) if *u == t);
    for k in 0..n {
        let Some((target, e)) = rays[k] else { continue };
        let amp_at = |j: usize| rays[j].map_or(0.0, |(_, x)| x.amplitude);
        let left_ok = k == 0 || !same(k - 1, target) || e.amplitude > amp_at(k - 1);
        let right_ok = !same(k + 1, target) || e.amplitude >= amp_at(k + 1);
        if left_ok && right_ok && e.amplitude >= p.min_amplitude && e.range_mm <= p.max_range_mm {
            out.push(e);
        }
    }
    out.sort_by(|a, b| a.range_mm.total_cmp(&b.range_mm).then(b.amplitude.total_cmp(&a.amplitude)));
}
