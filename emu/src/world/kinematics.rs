//! Differential drive on the back wheels, a castor in front, integrated exactly.
//!
//! Body frame (mm): origin at the middle of the rear axle, +x forward, +y to the left;
//! headings are counter-clockwise from the world's +x axis.
//!
//! ```text
//!           y
//!           ^        140 mm wide, 130 mm long
//!   +-------|-----------+  y = +70
//!   | [L]   |           |
//!   |  ===  o -------(c)|--> x      o  rear axle centre (pose reference)
//!   | [R]               |          (c) castor, x = +85 (passive: no effect on motion)
//!   +-------------------+  y = -70
//!  x = -30            x = +100
//! ```
//!
//! Chosen where the paper gives nothing: wheel base (track) 120 mm, wheel diameter 50 mm
//! (1 m/s is 382 wheel rpm), rear axle 30 mm in from the back.
//!
//! With constant wheel speeds over a step the robot drives an exact circular arc:
//! `v = (vl + vr) / 2`, `w = (vr - vl) / base`, and
//! `x' = x + v/w (sin(th + w dt) - sin th)`, `y' = y - v/w (cos(th + w dt) - cos th)`.
//! Splitting a step into sub-steps therefore gives the same end pose (to rounding), which
//! lets the world sub-step for collisions without changing the free trajectory.

use std::cell::RefCell;

use glam::DVec2;

use super::geometry::Obb;

/// `x.sin_cos()` for the last few headings asked, remembered: the very same values. A world
/// step asks for the sine and cosine of each robot's heading about seven times (the contact
/// search's footprints of this robot and the others, the arc's start, the sub-step's end pose,
/// whose heading is the next step's start), and the sonar asks again; all but one per robot
/// and step are the same few headings.
pub fn heading_sin_cos(x: f64) -> (f64, f64) {
    thread_local! {
        static MEMO: RefCell<SinCosMemo> = const { RefCell::new(SinCosMemo::EMPTY) };
    }
    MEMO.with(|m| m.borrow_mut().sin_cos(x))
}

/// The memo behind [`heading_sin_cos`]: eight headings, the oldest replaced.
struct SinCosMemo {
    keys: [u64; 8],
    values: [(f64, f64); 8],
    next: usize,
}

impl SinCosMemo {
    /// Every key +0.0, whose sine and cosine are exactly 0 and 1.
    const EMPTY: SinCosMemo = SinCosMemo { keys: [0; 8], values: [(0.0, 1.0); 8], next: 0 };

    fn sin_cos(&mut self, x: f64) -> (f64, f64) {
        let key = x.to_bits();
        if let Some(k) = self.keys.iter().position(|&k| k == key) {
            return self.values[k];
        }
        self.miss(x)
    }

    /// Not inlined: LLVM takes `sin` and `cos` for pure and, with the lookup inlined into a
    /// caller, computed them before looking (the memo then saved nothing: the sensors' near
    /// field paid a `sincos` per robot and quantum, 1.6 % of the default scenario).
    #[cold]
    #[inline(never)]
    fn miss(&mut self, x: f64) -> (f64, f64) {
        let v = x.sin_cos();
        self.keys[self.next] = x.to_bits();
        self.values[self.next] = v;
        self.next = (self.next + 1) % self.keys.len();
        v
    }
}

/// A robot's pose in the world: rear-axle centre (mm) and heading (radians, CCW from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    pub x_mm: f64,
    pub y_mm: f64,
    pub heading_rad: f64,
}

impl Pose {
    pub fn new(x_mm: f64, y_mm: f64, heading_rad: f64) -> Self {
        Self { x_mm, y_mm, heading_rad }
    }

    pub fn from_degrees(x_mm: f64, y_mm: f64, heading_deg: f64) -> Self {
        Self::new(x_mm, y_mm, heading_deg.to_radians())
    }

    pub fn position(&self) -> DVec2 {
        DVec2::new(self.x_mm, self.y_mm)
    }

    /// The unit vector the robot faces.
    pub fn forward(&self) -> DVec2 {
        // DVec2::from_angle's (cos, sin), remembered.
        let (sin, cos) = heading_sin_cos(self.heading_rad);
        DVec2::new(cos, sin)
    }

    /// A point given in the body frame, in world coordinates.
    pub fn to_world(&self, body: DVec2) -> DVec2 {
        self.position() + self.forward().rotate(body)
    }

    /// The heading wrapped into (-pi, pi].
    pub fn heading_wrapped(&self) -> f64 {
        let h = self.heading_rad.rem_euclid(std::f64::consts::TAU);
        if h > std::f64::consts::PI {
            h - std::f64::consts::TAU
        } else {
            h
        }
    }
}

/// Wheel surface speeds (mm/s), positive forward. They come from the motor models.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct WheelSpeeds {
    pub left_mm_s: f64,
    pub right_mm_s: f64,
}

impl WheelSpeeds {
    pub fn new(left_mm_s: f64, right_mm_s: f64) -> Self {
        Self { left_mm_s, right_mm_s }
    }
}

/// The drive train and footprint of a robot.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Chassis {
    /// Distance between the two drive wheels' contact points (mm).
    pub wheel_base_mm: f64,
    pub wheel_diameter_mm: f64,
    /// Footprint extent along the body x axis, from the rear axle (mm): back edge, front edge.
    pub back_x_mm: f64,
    pub front_x_mm: f64,
    /// Footprint width (mm).
    pub width_mm: f64,
    /// Body height (mm): blocks infrared between other robots.
    pub height_mm: f64,
}

impl Chassis {
    /// The learning robot: 140 mm wide, 130 mm long, 140 mm high (paper).
    pub const LEARNING: Chassis = Chassis {
        wheel_base_mm: 120.0,
        wheel_diameter_mm: 50.0,
        back_x_mm: -30.0,
        front_x_mm: 100.0,
        width_mm: 140.0,
        height_mm: 140.0,
    };

    /// The Seven Dwarfs: the paper gives no size; taken the same as the learning robot.
    pub const DWARF: Chassis = Chassis::LEARNING;

    /// Body speed (mm/s) and turn rate (rad/s) for given wheel speeds.
    pub fn twist(&self, w: WheelSpeeds) -> (f64, f64) {
        ((w.left_mm_s + w.right_mm_s) / 2.0, (w.right_mm_s - w.left_mm_s) / self.wheel_base_mm)
    }

    /// Wheel surface speed (mm/s) for a wheel turning at `rpm`.
    pub fn wheel_speed_mm_s(&self, rpm: f64) -> f64 {
        rpm / 60.0 * std::f64::consts::PI * self.wheel_diameter_mm
    }

    /// The pose after driving `dt_s` seconds at constant wheel speeds (exact arc).
    pub fn integrate(&self, pose: Pose, w: WheelSpeeds, dt_s: f64) -> Pose {
        let (v, omega) = self.twist(w);
        let th = pose.heading_rad;
        let dth = omega * dt_s;
        let (dx, dy) = if dth.abs() < 1e-9 {
            // Straight (or nearly): second-order expansion of the arc, exact to rounding.
            let mid = th + dth / 2.0;
            (v * dt_s * mid.cos(), v * dt_s * mid.sin())
        } else {
            let r = v / omega;
            // The start heading's pair is the footprint's, the end's the next step's.
            let (sin0, cos0) = heading_sin_cos(th);
            let (sin1, cos1) = heading_sin_cos(th + dth);
            (r * (sin1 - sin0), -r * (cos1 - cos0))
        };
        Pose { x_mm: pose.x_mm + dx, y_mm: pose.y_mm + dy, heading_rad: th + dth }
    }

    /// The footprint rectangle at a pose.
    pub fn footprint(&self, pose: Pose) -> Obb {
        let mid_x = (self.back_x_mm + self.front_x_mm) / 2.0;
        // One sine and cosine for the centre and the axis (`to_world` and `Obb::new` would
        // each take the same pair).
        let axis = pose.forward();
        Obb {
            centre: pose.position() + axis.rotate(DVec2::new(mid_x, 0.0)),
            axis,
            half_mm: DVec2::new((self.front_x_mm - self.back_x_mm) / 2.0, self.width_mm / 2.0),
        }
    }

    /// The farthest footprint point from the rear axle centre (mm): bounds how far any point
    /// of the body moves for a given turn.
    pub fn reach_mm(&self) -> f64 {
        // Every robot so far has this chassis: its reach is worked out once (a hypot per
        // call was 3 % of a Dwarf's run; the same value).
        static LEARNING_REACH_MM: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
        if *self == Chassis::LEARNING {
            return *LEARNING_REACH_MM.get_or_init(|| Chassis::LEARNING.reach_uncached_mm());
        }
        self.reach_uncached_mm()
    }

    fn reach_uncached_mm(&self) -> f64 {
        let x = self.back_x_mm.abs().max(self.front_x_mm.abs());
        x.hypot(self.width_mm / 2.0)
    }

    /// An upper bound on how far any point of the body moves in `dt_s` (mm).
    pub fn max_point_travel_mm(&self, w: WheelSpeeds, dt_s: f64) -> f64 {
        let (v, omega) = self.twist(w);
        (v.abs() + omega.abs() * self.reach_mm()) * dt_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The memo hands back `sin_cos` to the bit through hits and evictions (more headings than
    /// it keeps, repeated, +0.0 and -0.0 apart: the empty slots' key is +0.0).
    #[test]
    fn the_heading_memo_returns_exactly_sin_cos() {
        let xs = [0.0, -0.0, 0.5, 1.0, -2.5, 3.0, 0.5, 1e-300, 7.0, -7.0, 1.0, 0.25, 100.0, 0.0];
        for _ in 0..3 {
            for x in xs {
                let (s, c) = heading_sin_cos(x);
                let (s0, c0) = x.sin_cos();
                assert_eq!((s.to_bits(), c.to_bits()), (s0.to_bits(), c0.to_bits()), "{x}");
            }
        }
    }
}
