//! Sonar cross-talk: a set listening hears the direct 40 kHz pulse of another robot's
//! transmitter (all robots share the frequency, as the paper's did).
//!
//! A ping sent by robot A's transmitter at `t0` from `p_a` along `axis_a` reaches robot B's
//! receiver at `p_b` at `t0 + d / c` (`d = |p_b - p_a|`). B's set started listening at `t_b`
//! and times everything as a round trip, so the pulse looks like an echo at range
//! `(t0 + d/c - t_b) c / 2 = (d + c (t0 - t_b)) / 2`: a set listening at the moment the other
//! pings latches half the separation (the time of the one-way flight).
//!
//! Amplitude, in the echo units of [`super::sonar`] (1.0 = a perfect mirror 0.5 m away on the
//! axis, i.e. 1 / path in metres): the one-way beam gains of both transducers (the square
//! root of the pulse-echo pattern [`super::sonar::beam_gain`] at each one's off-axis angle),
//! spherical spreading over the direct path `1 / d`, and air absorption over `d`.
//!
//! Line of sight: the 120 mm arena wall and obstacles (120 mm) are taken as tall as the
//! transducers' height on the 140 mm robot (they sit on the front face, below its top): a
//! wall or obstacle between the two blocks the pulse (diffraction over a 14-wavelength edge
//! is tens of dB down; left out). So robots in the paper's two arenas do not hear each other;
//! robots in one arena do.
//!
//! Not modelled: a foreign ping's echoes off walls (only the direct path), and a Dwarf's
//! own second pair (its two pairs ping together and face 90 degrees apart: the direct path
//! from one transmitter to the other receiver runs 135 degrees off both axes, where the beam
//! is over 100 dB down; what is left is the echo of one pair's ping in the other, not done).
//!
//! Lockstep: the robots run a quantum (0.4 ms) independently, so a ping a board announces
//! ([`crate::board::Surroundings::ping`], at the ping's own T-state) is audible to the others
//! from the next quantum on. What that costs depends on when a board asks for its echoes:
//! - A Seven Dwarf pings both pairs at every cycle start and asks for the echoes at the latch,
//!   3.04 ms later: by then every robot's pings of that cycle are known, so Dwarfs pinging in
//!   lockstep hear each other's pulses exactly (tested: two Dwarfs facing each other).
//! - A learning robot's set fixes its echoes when its ping starts (the firmware may read the
//!   latch at any time). A pulse from a ping that starts up to one quantum before the
//!   listener's and arrives within its window is therefore heard only if the ping fell in an
//!   earlier quantum; pings that start after the listener's ping started are never heard.
//!   The bound: pings starting less than 3,200 T (0.4 ms, 69 mm of apparent range) before the
//!   listener's may be missed, and any ping starting within its listening window (up to its
//!   6.3 ms time-out) is missed. (Hearing those would need the set's latch to be recomputed as
//!   pulses arrive: a pulse from a robot more than 137 mm away arrives after the quantum it was
//!   sent in ends, so it could be added then, exactly. Not done.)

use glam::DVec2;

use super::sonar::{beam_gain, Echo, SonarParams};
use super::World;

/// Speed of sound, mm per T-state (343 m/s, 8 MHz clock).
pub const SOUND_MM_PER_T: f64 = 0.343 * 0.125;

/// A ping some robot's set sent.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ping {
    pub robot: usize,
    /// The T-state the transmit burst started.
    pub t0: u64,
    /// The transmitter's place (world, mm) and axis (radians).
    pub origin: DVec2,
    pub axis_rad: f64,
    pub beam_width_deg: f64,
}

/// How long a ping stays audible (T-states): 3 m of flight, beyond any set's time-out.
pub const PING_LIFETIME_T: u64 = (3000.0 / SOUND_MM_PER_T) as u64;

/// Whether nothing tall stands between `a` and `b`: no arena wall crossing, no obstacle.
pub fn clear_path(world: &World, a: DVec2, b: DVec2) -> bool {
    world.arenas.iter().all(|ar| ar.segment_crossings(a, b).is_empty())
        && world.obstacles.iter().all(|o| o.segment_span(a, b).is_none())
}

/// Appends to `out` the direct pulses of `pings` (robots other than `listener`) that a
/// receiver at `origin` with axis `axis_rad` and `beam_width_deg`, listening from `t_listen`,
/// hears, as echoes at their apparent range; then sorts `out` nearest first.
#[allow(clippy::too_many_arguments)]
pub fn add_direct_pulses(
    world: &World,
    pings: &[Ping],
    listener: usize,
    origin: DVec2,
    axis_rad: f64,
    beam_width_deg: f64,
    t_listen: u64,
    params: &SonarParams,
    out: &mut Vec<Echo>,
) {
    let before = out.len();
    for p in pings.iter().filter(|p| p.robot != listener) {
        let d_vec = origin - p.origin;
        let d_mm = d_vec.length();
        if d_mm < 1.0 {
            continue;
        }
        // Apparent range: (d + c (t0 - t_listen)) / 2; only arrivals after listening began.
        let lead_mm = (p.t0 as f64 - t_listen as f64) * SOUND_MM_PER_T;
        let range_mm = (d_mm + lead_mm) / 2.0;
        if range_mm <= 0.0 || range_mm > params.max_range_mm {
            continue;
        }
        let off_tx = angle_between(DVec2::from_angle(p.axis_rad), d_vec);
        let off_rx = angle_between(DVec2::from_angle(axis_rad), -d_vec);
        let gain = (beam_gain(off_tx, p.beam_width_deg) * beam_gain(off_rx, beam_width_deg)).sqrt();
        let path_m = (d_mm / 1000.0).max(super::sonar::MIN_PATH_M);
        let absorption = 10f64.powf(-params.absorption_db_per_m * path_m / 20.0);
        let amplitude = gain * absorption / path_m;
        if amplitude < params.min_amplitude || !clear_path(world, p.origin, origin) {
            continue;
        }
        out.push(Echo { range_mm, amplitude });
    }
    if out.len() > before {
        out.sort_by(|a, b| a.range_mm.total_cmp(&b.range_mm));
    }
}

/// The unsigned angle (radians) between two vectors.
fn angle_between(a: DVec2, b: DVec2) -> f64 {
    a.perp_dot(b).atan2(a.dot(b)).abs()
}
