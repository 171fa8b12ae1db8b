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
//! Echoes: every ping in flight but the listener's own is also heard off the world
//! ([`super::bistatic`]): other robots' pings off walls, obstacles and bodies, and the
//! listener's own robot's other sets' pings (a Dwarf's two pairs ping together, so each pair
//! hears the other's wall echo; a learning robot's previous set's far echoes reach the next
//! set). Between two sets of one robot there is no direct path: they sit side by side on one
//! face, 90-135 degrees off both axes, where the piston's pattern is tens of dB down.
//!
//! Lockstep: the robots run a quantum (0.4 ms) independently, so a ping a board announces
//! ([`crate::board::Surroundings::ping`], at the ping's own T-state) is known to the others
//! only when the quantum ends. What a listener hears of it:
//! - A set whose ping starts later hears it from its start (its echo profile includes the
//!   pings of earlier quanta, and its own robot's pings of the quantum under way).
//! - A set already listening when the quantum ends (a learning robot's set: it fixes its
//!   reading when its ping starts) is given the part that reaches its receiver after its
//!   board's time ([`crate::board::Board::hear_late`]); its comparator runs again from the
//!   ping's start with the noise stream it started with, so the reading is the one it would
//!   have latched had it known the ping from its start, exactly (tested).
//! - A Seven Dwarf asks for its echoes at the latch, 3.04 ms after the pings, when every
//!   robot's pings of earlier quanta are known (lockstep Dwarfs hear each other, tested).
//!
//! - A robot near another (a transducer within one quantum's flight, 138.6 mm, of the
//!   other's) can hear a pulse sent within the quantum before the quantum ends: its quantum
//!   is run again from a copy of its state knowing those pings, to a fixed point that does
//!   not depend on the robots' order (`Sim::run_machines`, docs/architecture.md "Near
//!   robots"). Left out: the direct pulse of a transmitter within 1 mm ([`direct_pulse`]'s
//!   cut-off) and a path under 1 mm arriving within a CPU's last step of the quantum before.
//!
use glam::DVec2;
use robo80_peripherals::sonar::SonarSet;

use super::bistatic::{add_bistatic_with, sealed_apart, Placed, TxFan};
use super::grid::RobotGrid;
use super::sonar::{beam_gain, Echo, SonarParams, WorldScene};
use super::{Target, World};

/// Speed of sound, mm per T-state (343 m/s, 8 MHz clock).
pub const SOUND_MM_PER_T: f64 = 0.343 * 0.125;

/// A ping some robot's set sent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ping {
    pub robot: usize,
    /// The set (a Dwarf's pairs are `FrontLeft` and `FrontRight`).
    pub set: SonarSet,
    /// The T-state the transmit burst started.
    pub t0: u64,
    /// The transmitter's place (world, mm) and axis (radians).
    pub origin: DVec2,
    pub axis_rad: f64,
    pub beam_width_deg: f64,
}

/// A set listening: its receiver and the start of its own ping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Listener {
    pub robot: usize,
    pub set: SonarSet,
    /// The receiver's place (world, mm) and axis (radians).
    pub origin: DVec2,
    pub axis_rad: f64,
    pub beam_width_deg: f64,
    /// The T-state its own ping started (its round-trip timer's zero).
    pub t_listen: u64,
}

impl Listener {
    /// Whether `p` is this set's own ping (its echoes are the set's own profile).
    pub fn is_own(&self, p: &Ping) -> bool {
        p.robot == self.robot && p.set == self.set && p.t0 == self.t_listen
    }
}

/// How long a ping stays audible (T-states): 3 m of flight, beyond any set's time-out.
pub const PING_LIFETIME_T: u64 = (3000.0 / SOUND_MM_PER_T) as u64;

/// Whether nothing tall stands between `a` and `b`: no arena wall crossing, no obstacle.
pub fn clear_path(world: &World, a: DVec2, b: DVec2) -> bool {
    world.arenas.iter().all(|ar| ar.segment_crossings(a, b).is_empty())
        && world.obstacles.iter().all(|o| o.segment_span(a, b).is_none())
}

/// Appends to `out` what `listener` hears of `pings` other than its own, as echoes at their
/// apparent range: the direct pulses of other robots' transmitters, and every ping's echoes
/// off the world into its receiver ([`super::bistatic`]: other robots' pings, and its own
/// robot's other sets' pings); then sorts `out` nearest first. `grid` holds the robots at
/// their current poses, if given.
pub fn add_heard<'p>(
    world: &World,
    grid: Option<&RobotGrid>,
    pings: impl IntoIterator<Item = &'p Ping>,
    listener: &Listener,
    params: &SonarParams,
    out: &mut Vec<Echo>,
) {
    add_heard_sharing(&mut FanMemo::default(), world, grid, pings, listener, params, out);
}

/// The fans of rays ([`TxFan`]) of the pings traced so far, by ping: what several listeners
/// hearing one ping can share. Valid only while the world and grid they were traced in stand
/// still, and for one [`SonarParams`]: one robot's run through one quantum (a Dwarf's two
/// pairs latch together and both hear the other Dwarf's pings). An accelerator, not state:
/// [`add_heard_sharing`] gives the same echoes with a memo new or used (tested,
/// `emu/tests/world_crosstalk.rs`).
#[derive(Clone, Default)]
pub struct FanMemo {
    fans: Vec<(Ping, Box<TxFan>)>,
}

impl FanMemo {
    fn fan(&mut self, p: &Ping) -> &mut TxFan {
        let k = match self.fans.iter().position(|(q, _)| q == p) {
            Some(k) => k,
            None => {
                self.fans.push((*p, Box::default()));
                self.fans.len() - 1
            }
        };
        &mut self.fans[k].1
    }
}

/// [`add_heard`], each ping's rays cast once across the calls sharing `memo` (which must
/// hold only fans traced in this `world` and `grid` with these `params`).
pub fn add_heard_sharing<'p>(
    memo: &mut FanMemo,
    world: &World,
    grid: Option<&RobotGrid>,
    pings: impl IntoIterator<Item = &'p Ping>,
    listener: &Listener,
    params: &SonarParams,
    out: &mut Vec<Echo>,
) {
    let before = out.len();
    let rx = Placed {
        origin: listener.origin,
        axis_rad: listener.axis_rad,
        beam_width_deg: listener.beam_width_deg,
    };
    let rx_scene = WorldScene { world, exclude: Some(listener.robot), grid };
    for p in pings.into_iter().filter(|p| !listener.is_own(p)) {
        let lead_mm = (p.t0 as f64 - listener.t_listen as f64) * SOUND_MM_PER_T;
        // No path is shorter than the straight line: too far (or too late) to be heard.
        if (listener.origin - p.origin).length() + lead_mm > 2.0 * params.max_range_mm {
            continue;
        }
        if p.robot != listener.robot {
            if let Some(e) = direct_pulse(world, p, listener, params) {
                out.push(e);
            }
        }
        // Robots in two separate arenas hear nothing of each other off the world.
        if p.robot != listener.robot
            && sealed_apart(world, p.robot, p.origin, listener.robot, listener.origin)
        {
            continue;
        }
        let tx =
            Placed { origin: p.origin, axis_rad: p.axis_rad, beam_width_deg: p.beam_width_deg };
        let tx_scene = WorldScene { world, exclude: Some(p.robot), grid };
        let rx_body = (p.robot != listener.robot).then_some(Target::Robot(listener.robot));
        // A robot's own other set's ping: its other sets do not listen to it in the same
        // quantum (a Dwarf's two pairs each hear the other's), so nothing to share, and a
        // fan is not worth making (a learner hears only these: the default scenario's two
        // robots are sealed apart).
        let fan = (p.robot != listener.robot).then(|| memo.fan(p));
        add_bistatic_with(fan, &tx_scene, &rx_scene, rx_body, &tx, &rx, lead_mm, params, out);
    }
    if out.len() > before {
        out.sort_by(|a, b| a.range_mm.total_cmp(&b.range_mm));
    }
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
    let l = Listener {
        robot: listener,
        set: SonarSet::Forward,
        origin,
        axis_rad,
        beam_width_deg,
        t_listen,
    };
    let before = out.len();
    for p in pings.iter().filter(|p| p.robot != l.robot) {
        if let Some(e) = direct_pulse(world, p, &l, params) {
            out.push(e);
        }
    }
    if out.len() > before {
        out.sort_by(|a, b| a.range_mm.total_cmp(&b.range_mm));
    }
}

/// Ping `p`'s pulse straight from its transmitter to the listener's receiver.
fn direct_pulse(world: &World, p: &Ping, l: &Listener, params: &SonarParams) -> Option<Echo> {
    let d_vec = l.origin - p.origin;
    let d_mm = d_vec.length();
    if d_mm < 1.0 {
        return None;
    }
    // Apparent range: (d + c (t0 - t_listen)) / 2; only arrivals after listening began.
    let lead_mm = (p.t0 as f64 - l.t_listen as f64) * SOUND_MM_PER_T;
    let range_mm = (d_mm + lead_mm) / 2.0;
    if range_mm <= 0.0 || range_mm > params.max_range_mm {
        return None;
    }
    let off_tx = angle_between(DVec2::from_angle(p.axis_rad), d_vec);
    let off_rx = angle_between(DVec2::from_angle(l.axis_rad), -d_vec);
    let gain = (beam_gain(off_tx, p.beam_width_deg) * beam_gain(off_rx, l.beam_width_deg)).sqrt();
    let path_m = (d_mm / 1000.0).max(super::sonar::MIN_PATH_M);
    let absorption = 10f64.powf(-params.absorption_db_per_m * path_m / 20.0);
    let amplitude = gain * absorption / path_m;
    if amplitude < params.min_amplitude || !clear_path(world, p.origin, l.origin) {
        return None;
    }
    Some(Echo { range_mm, amplitude })
}

/// The unsigned angle (radians) between two vectors.
fn angle_between(a: DVec2, b: DVec2) -> f64 {
    a.perp_dot(b).atan2(a.dot(b)).abs()
}

/// Pings by where they were sent, for crowds: the pings a listener can hear are looked up in
/// the cells near it instead of tried one by one. An accelerator, not state: built from a
/// ping list, it returns a superset of the pings [`add_heard`] keeps (no path is shorter
/// than the straight line), in the list's order, so the echoes are the same bit for bit
/// (tested against the plain list, `emu/tests/world_grid.rs`).
#[derive(Debug, Clone, Default)]
pub struct PingIndex {
    cells: std::collections::BTreeMap<(i64, i64), Vec<u32>>,
    oldest_t0: u64,
}

/// The index's cell (mm): about half the farthest a ping can be heard from (2.2 m).
pub const PING_CELL_MM: f64 = 1000.0;

fn ping_cell(at: DVec2) -> (i64, i64) {
    ((at.x / PING_CELL_MM).floor() as i64, (at.y / PING_CELL_MM).floor() as i64)
}

impl PingIndex {
    /// An index over `pings` (their positions in the slice).
    pub fn build(pings: &[Ping]) -> Self {
        let mut cells = std::collections::BTreeMap::<(i64, i64), Vec<u32>>::new();
        for (k, p) in pings.iter().enumerate() {
            cells.entry(ping_cell(p.origin)).or_default().push(k as u32);
        }
        let oldest_t0 = pings.iter().map(|p| p.t0).min().unwrap_or(0);
        PingIndex { cells, oldest_t0 }
    }

    /// Positions (ascending) of every indexed ping `listener` might hear: those sent within
    /// `2 max_range - lead` of its receiver, `lead` the oldest ping's start less its own.
    pub fn candidates(&self, listener: &Listener, params: &SonarParams, out: &mut Vec<usize>) {
        out.clear();
        let lead_mm = (self.oldest_t0 as f64 - listener.t_listen as f64) * SOUND_MM_PER_T;
        let reach_mm = 2.0 * params.max_range_mm - lead_mm;
        if reach_mm.is_nan() || reach_mm <= 0.0 || self.cells.is_empty() {
            return;
        }
        let (lo, hi) = (
            ping_cell(listener.origin - DVec2::splat(reach_mm)),
            ping_cell(listener.origin + DVec2::splat(reach_mm)),
        );
        if (hi.0 - lo.0 + 1).saturating_mul(hi.1 - lo.1 + 1) > self.cells.len() as i64 {
            // A reach wider than the crowd: every ping.
            self.cells.values().for_each(|v| out.extend(v.iter().map(|&k| k as usize)));
        } else {
            for x in lo.0..=hi.0 {
                for (_, v) in self.cells.range((x, lo.1)..=(x, hi.1)) {
                    out.extend(v.iter().map(|&k| k as usize));
                }
            }
        }
        out.sort_unstable();
    }
}
