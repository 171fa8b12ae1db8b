//! The 2-D world: arenas bounded by walls, static obstacles, robots that drive on two wheels,
//! and the physics the robots' sensors see (sonar echoes, infrared light).
//!
//! Units: millimetres, seconds, radians inside (degrees only at the scenario file's edge).
//! Every result is a pure function of the inputs: no clocks, no hash maps, robots are moved
//! in index order.
//!
//! The smallest use, one robot driving straight at 1 m/s in the paper's arena:
//!
//! ```
//! use robo80_emu::world::{Arena, Chassis, Pose, WheelSpeeds, World};
//! use glam::DVec2;
//!
//! let mut world = World::new(vec![Arena::paper_ellipse(DVec2::ZERO)], vec![]);
//! let r = world.add_robot(Chassis::LEARNING, Pose::from_degrees(0.0, 0.0, 0.0), 0);
//! for _ in 0..2000 {
//!     world.step_robot(r, WheelSpeeds::new(1000.0, 1000.0), 0.001); // 1 ms steps
//! }
//! // The front corners (100 mm ahead of the axle, 70 mm to each side) stop at the wall:
//! // x = 900 sqrt(1 - (70/650)^2) = 894.77 mm, so the axle is at 794.77 mm. One collision.
//! assert!((world.robots[r].pose.x_mm - 794.77).abs() < 0.01);
//! assert_eq!(world.robots[r].collisions, 1);
//! ```
//!
//! What a simulation does each tick, on the paper's scenario:
//!
//! ```
//! use rand_core::SeedableRng;
//! use robo80_emu::scenario::Scenario;
//! use robo80_emu::world::{IrParams, SonarParams, Transducer, WheelSpeeds};
//!
//! let scenario = Scenario::paper();
//! let mut world = scenario.world(); // robot i of the scenario is robot i of the world
//! // Kinematics: wheel speeds (mm/s) from the motor models, fixed step.
//! world.step(&[WheelSpeeds::new(500.0, 500.0), WheelSpeeds::new(300.0, 400.0)], 0.001);
//! // Sonar: the echo profile for robot 0's forward set, nearest first.
//! let mut echoes = Vec::new();
//! world.echo_profile(0, &Transducer::learning_robot()[0], &SonarParams::default(), &mut echoes);
//! assert!((echoes[0].range_mm - 799.5).abs() < 0.1); // wall 900 mm out, nose 100.5 mm
//! // Infrared: robot 0 to robot 1, the geometry's bit error probability...
//! let link = world.ir_link(0, 1, &IrParams::default());
//! assert!(link.clear && link.bit_error_probability < 1e-30);
//! // ...and the link's bursty loss process, one step per bit period (1/1200 s).
//! let mut loss = scenario.ir_loss;
//! let mut rng = rand_pcg::Pcg64::seed_from_u64(scenario.seed);
//! let bit_corrupted: bool = loss.step(&mut rng, link.bit_error_probability);
//! # let _ = bit_corrupted;
//! ```
//!
//! Contacts: a robot whose step would overlap a wall, an obstacle or another robot stops at
//! the contact (found by bisection inside a sub-step of at most [`MAX_SUBSTEP_TRAVEL_MM`]) and
//! keeps its heading; it does not slide or bounce. Pushing on is one collision; backing off
//! and hitting again is another. Only the robot that moves into something counts it.
//!
//! - [`geometry`]: exact ray, segment, circle, ellipse and rectangle maths.
//! - [`arena`], [`obstacle`]: what stands in the world.
//! - [`kinematics`]: poses, wheel speeds, the chassis and exact arc integration.
//! - [`sonar`]: echo profiles over a transducer's beam.
//! - [`infrared`]: LED ring to photodiodes, line of sight over walls, DPSK bit errors.
//! - [`loss`]: the bursty Gilbert-Elliott loss process per link.

pub mod arena;
pub mod geometry;
pub mod infrared;
pub mod kinematics;
pub mod loss;
pub mod obstacle;
pub mod sonar;

pub use glam::DVec2;

pub use arena::{Arena, ArenaShape};
pub use geometry::{Hit, Obb};
pub use infrared::{IrLink, IrParams};
pub use kinematics::{Chassis, Pose, WheelSpeeds};
pub use loss::GilbertElliott;
pub use obstacle::Obstacle;
pub use sonar::{Echo, SonarParams, Transducer};

/// The largest distance (mm) any point of a robot may move in one collision sub-step. Walls
/// are region boundaries (nothing to jump over), so this only matters against obstacles and
/// robots, all far thicker than 2 mm: no tunnelling at any speed.
pub const MAX_SUBSTEP_TRAVEL_MM: f64 = 2.0;

/// At most this many sub-steps per step (200 m of travel): beyond that a step is nonsense.
pub const MAX_SUBSTEPS: u32 = 100_000;

/// Bisection rounds that locate the contact inside a blocked sub-step (2 mm / 2^12 < 1 um).
const CONTACT_BISECTIONS: u32 = 12;

/// A robot's body in the world.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Body {
    pub pose: Pose,
    pub chassis: Chassis,
    /// The arena the robot lives in (index into [`World::arenas`]).
    pub arena: usize,
    /// Contacts begun (a robot pushing on against a wall counts once).
    pub collisions: u64,
    /// Touching something after the last step.
    pub in_contact: bool,
    /// Path length of the rear-axle centre (mm).
    pub distance_mm: f64,
}

impl Body {
    pub fn footprint(&self) -> Obb {
        self.chassis.footprint(self.pose)
    }
}

/// What a ray or a robot met.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub enum Target {
    Wall(usize),
    Obstacle(usize),
    Robot(usize),
}

/// What one robot's step did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StepOutcome {
    /// The robot was stopped by something during this step.
    pub blocked: bool,
    /// A new contact began this step (counted in [`Body::collisions`]).
    pub new_collision: bool,
}

/// Arenas, obstacles and robots.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct World {
    pub arenas: Vec<Arena>,
    pub obstacles: Vec<Obstacle>,
    pub robots: Vec<Body>,
}

impl World {
    pub fn new(arenas: Vec<Arena>, obstacles: Vec<Obstacle>) -> Self {
        Self { arenas, obstacles, robots: Vec::new() }
    }

    /// The paper's set-up without robots: two elliptical arenas side by side along x, their
    /// centres 2 m apart (a 200 mm gap between the walls).
    pub fn paper_arenas() -> Self {
        Self::new(
            vec![
                Arena::paper_ellipse(DVec2::new(-1000.0, 0.0)),
                Arena::paper_ellipse(DVec2::new(1000.0, 0.0)),
            ],
            Vec::new(),
        )
    }

    /// Adds a robot and returns its index.
    pub fn add_robot(&mut self, chassis: Chassis, pose: Pose, arena: usize) -> usize {
        self.robots.push(Body {
            pose,
            chassis,
            arena,
            collisions: 0,
            in_contact: false,
            distance_mm: 0.0,
        });
        self.robots.len() - 1
    }

    /// What robot `index` would touch at `pose`: leaving its arena, an obstacle, another
    /// robot (in that order of precedence).
    pub fn obstruction(&self, index: usize, pose: Pose) -> Option<Target> {
        let body = &self.robots[index];
        let fp = body.chassis.footprint(pose);
        if let Some(arena) = self.arenas.get(body.arena) {
            if !arena.contains_obb(&fp) {
                return Some(Target::Wall(body.arena));
            }
        }
        if let Some(i) = self.obstacles.iter().position(|o| o.overlaps_obb(&fp)) {
            return Some(Target::Obstacle(i));
        }
        // Bounding circles about the footprint centres first: most pairs are far apart.
        let reach = fp.half_mm.length();
        self.robots
            .iter()
            .enumerate()
            .find(|(j, other)| {
                if *j == index {
                    return false;
                }
                let ofp = other.footprint();
                let r = reach + ofp.half_mm.length();
                fp.centre.distance_squared(ofp.centre) <= r * r && ofp.overlaps(&fp)
            })
            .map(|(j, _)| Target::Robot(j))
    }

    /// Advances every robot by `dt_s` at its wheel speeds, in index order.
    pub fn step(&mut self, speeds: &[WheelSpeeds], dt_s: f64) {
        for (i, w) in speeds.iter().enumerate().take(self.robots.len()) {
            self.step_robot(i, *w, dt_s);
        }
    }

    /// Advances one robot by `dt_s` at constant wheel speeds. The step is cut into sub-steps
    /// of at most [`MAX_SUBSTEP_TRAVEL_MM`]; at the first blocked sub-step the contact is
    /// found by bisection and the robot stops there for the rest of the step.
    /// A robot that starts overlapping something moves freely until it is clear.
    pub fn step_robot(&mut self, index: usize, w: WheelSpeeds, dt_s: f64) -> StepOutcome {
        let chassis = self.robots[index].chassis;
        let travel = chassis.max_point_travel_mm(w, dt_s);
        // Not finite (a NaN or infinite speed from a broken model): the robot stays put.
        if travel == 0.0 || dt_s <= 0.0 || !travel.is_finite() || !dt_s.is_finite() {
            return StepOutcome { blocked: self.robots[index].in_contact, new_collision: false };
        }
        let n = (travel / MAX_SUBSTEP_TRAVEL_MM).ceil().clamp(1.0, f64::from(MAX_SUBSTEPS)) as u32;
        let sub_dt = dt_s / f64::from(n);
        let mut pose = self.robots[index].pose;
        let mut blocked = false;
        for done in 0..n {
            let next = chassis.integrate(pose, w, sub_dt);
            // Blocked, unless already overlapping at the sub-step's start (a robot placed
            // in a wall moves freely until clear); that rare case is checked only here.
            if self.obstruction(index, next).is_none() || self.obstruction(index, pose).is_some() {
                self.robots[index].distance_mm += next.position().distance(pose.position());
                pose = next;
                continue;
            }
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..CONTACT_BISECTIONS {
                let mid = (lo + hi) / 2.0;
                if self.obstruction(index, chassis.integrate(pose, w, sub_dt * mid)).is_none() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let stop = chassis.integrate(pose, w, sub_dt * lo);
            self.robots[index].distance_mm += stop.position().distance(pose.position());
            pose = stop;
            blocked = true;
            // The wheels keep pushing: a corner against a wall acts as a pivot, and the body
            // swings about it until it is clear (a robot grazing a wall turns along it
            // rather than sticking to it). The swing for the rest of the step is the travel
            // left over the chassis length.
            let left_mm =
                chassis.max_point_travel_mm(w, dt_s) * (1.0 - (done as f64 + lo) / n as f64);
            pose = self.pivot_clear(index, pose, w, left_mm);
            break;
        }
        let body = &mut self.robots[index];
        body.pose = pose;
        let new_collision = blocked && !body.in_contact;
        if new_collision {
            body.collisions += 1;
        }
        body.in_contact = blocked;
        StepOutcome { blocked, new_collision }
    }

    /// A robot blocked at `pose` while its wheels push (`w`) swings about its heading by up
    /// to `travel_mm / chassis length` radians, to the side that leaves it the longer free run
    /// ahead: a corner that grazes a wall deflects the robot off it, as a real chassis is
    /// turned by the contact. It stays at `pose` when neither side is free.
    fn pivot_clear(&self, index: usize, pose: Pose, w: WheelSpeeds, travel_mm: f64) -> Pose {
        let chassis = self.robots[index].chassis;
        let (v, _) = chassis.twist(w);
        if v == 0.0 || !travel_mm.is_finite() || travel_mm <= 0.0 {
            return pose;
        }
        let length_mm = chassis.front_x_mm - chassis.back_x_mm;
        let swing = (travel_mm / length_mm).min(0.2);
        // Free run ahead, probed at 2, 8, 32 and 128 mm of travel.
        let run = |p: Pose| -> u32 {
            [2.0, 8.0, 32.0, 128.0]
                .iter()
                .take_while(|&&mm| {
                    self.obstruction(index, chassis.integrate(p, w, mm / v.abs())).is_none()
                })
                .count() as u32
        };
        let mut best: Option<(u32, Pose)> = None;
        for sign in [1.0, -1.0] {
            let turned = Pose { heading_rad: pose.heading_rad + sign * swing, ..pose };
            if self.obstruction(index, turned).is_some() {
                continue;
            }
            let r = run(turned);
            if best.is_none_or(|(b, _)| r > b) {
                best = Some((r, turned));
            }
        }
        best.map_or(pose, |(_, p)| p)
    }

    /// The nearest thing a ray meets: walls of every arena, obstacles, robots other than
    /// `exclude_robot`. Ties go to the first in (walls, obstacles, robots) order.
    pub fn cast_ray(
        &self,
        origin: DVec2,
        dir: DVec2,
        exclude_robot: Option<usize>,
    ) -> Option<(Hit, Target)> {
        let mut best: Option<(Hit, Target)> = None;
        let mut offer = |hit: Option<Hit>, target: Target| {
            if let Some(h) = hit {
                if best.is_none_or(|(b, _)| h.t_mm < b.t_mm) {
                    best = Some((h, target));
                }
            }
        };
        for (i, a) in self.arenas.iter().enumerate() {
            offer(a.ray(origin, dir), Target::Wall(i));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            offer(o.ray(origin, dir), Target::Obstacle(i));
        }
        for (i, r) in self.robots.iter().enumerate() {
            if Some(i) != exclude_robot {
                offer(r.footprint().ray(origin, dir), Target::Robot(i));
            }
        }
        best
    }

    /// The echo profile one of robot `index`'s transducers hears, nearest first.
    /// `out` is cleared and refilled (reuse it to avoid allocation).
    pub fn echo_profile(
        &self,
        index: usize,
        transducer: &Transducer,
        params: &SonarParams,
        out: &mut Vec<Echo>,
    ) {
        let pose = self.robots[index].pose;
        let origin = pose.to_world(transducer.position_mm);
        let axis = pose.heading_rad + transducer.angle_rad;
        sonar::echo_profile(origin, axis, transducer, params, out, |o, d| {
            self.cast_ray(o, d, Some(index))
        });
    }

    /// Whether the infrared line of sight from robot `tx`'s LED ring to robot `rx`'s
    /// photodiodes clears every wall, obstacle and third robot (3-D: heights count).
    pub fn ir_line_of_sight(&self, tx: usize, rx: usize, params: &IrParams) -> bool {
        let p0 = self.robots[tx].pose.position();
        let p1 = self.robots[rx].pose.position();
        let (h0, h1) = (params.led_height_mm, params.photodiode_height_mm);
        let height_at = |t: f64| h0 + (h1 - h0) * t;
        let walls_clear = self.arenas.iter().all(|a| {
            a.segment_crossings(p0, p1).into_iter().all(|t| height_at(t) > a.wall_height_mm)
        });
        let over = |span: Option<(f64, f64)>, h: f64| {
            span.is_none_or(|(t0, t1)| height_at(t0).min(height_at(t1)) > h)
        };
        let obstacles_clear =
            self.obstacles.iter().all(|o| over(o.segment_span(p0, p1), o.height_mm()));
        let robots_clear = self.robots.iter().enumerate().all(|(i, r)| {
            i == tx || i == rx || over(r.footprint().segment_span(p0, p1), r.chassis.height_mm)
        });
        walls_clear && obstacles_clear && robots_clear
    }

    /// The infrared link budget from robot `tx` to robot `rx`, line of sight included.
    /// About 1 us: poses change slowly, so evaluate it once per world step (or per byte),
    /// not per bit, and feed its `bit_error_probability` to the link's [`GilbertElliott`].
    pub fn ir_link(&self, tx: usize, rx: usize, params: &IrParams) -> IrLink {
        let clear = self.ir_line_of_sight(tx, rx, params);
        infrared::link(&self.robots[tx].pose, &self.robots[rx].pose, params, clear)
    }
}
