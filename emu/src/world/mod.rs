//! The 2-D world: arenas bounded by walls, static obstacles, robots that drive on two wheels,
//! and the physics the robots' sensors see (sonar echoes, infrared light).
//!
//! Units: millimetres, seconds, radians inside (degrees only at the scenario file's edge).
//! Every result is a pure function of the inputs: no clocks, no hash maps, robots are moved
//! from the poses at the start of a step and committed together.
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
//! // Sonar: the echo profile for robot 0's forward set, nearest first; the strongest is
//! // the wall's specular point (weak diffuse returns come from the wall off the axis).
//! let mut echoes = Vec::new();
//! world.echo_profile(0, &Transducer::learning_robot()[0], &SonarParams::default(), &mut echoes);
//! let s = echoes.iter().max_by(|a, b| a.amplitude.total_cmp(&b.amplitude)).unwrap();
//! assert!((s.range_mm - 799.5).abs() < 0.1); // wall 900 mm out, nose 100.5 mm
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
//! Contacts ([`contact`]): a robot that meets a wall, an obstacle or another robot is held
//! back by it, inelastically (no bounce), and slides along it with Coulomb friction; it turns
//! on the spot where its footprint allows. The wheel speeds the contact allows go back to the
//! motor models (the wheels stall or their tyres slip). Robots within reach of each other are
//! solved together, so a robot pushes another as far as their motors and tyres allow, the
//! same whatever their order. Pushing on is one collision; backing off and hitting again is
//! another. A robot counts it when its own wheels carry its point into the target.
//!
//! - [`geometry`]: exact ray, segment, circle, ellipse and rectangle maths.
//! - [`arena`], [`obstacle`]: what stands in the world.
//! - [`crosstalk`]: other robots' sonar pings heard directly.
//! - [`contact`]: contact points, the inelastic Coulomb contact solve, tyre traction.
//! - [`kinematics`]: poses, wheel speeds, the chassis and exact arc integration.
//! - [`sonar`]: echo profiles: specular, diffuse, corners, edges, two bounces; materials.
//! - [`infrared`]: LED ring to photodiodes, line of sight over walls, DPSK bit errors.
//! - [`loss`]: the bursty Gilbert-Elliott loss process per link.

pub mod arena;
pub mod bistatic;
pub mod contact;
pub mod crosstalk;
pub mod geometry;
pub mod grid;
pub mod infrared;
pub mod kinematics;
pub mod loss;
pub mod obstacle;
pub mod sonar;

pub use glam::DVec2;

pub use arena::{Arena, ArenaShape};
pub use contact::{BodyMotion, Contact, TRACTION_LIMIT_N, WALL_FRICTION};
pub use geometry::{Hit, Obb};
pub use grid::RobotGrid;
pub use infrared::{IrLink, IrParams};
pub use kinematics::{Chassis, Pose, WheelSpeeds};
pub use loss::GilbertElliott;
pub use obstacle::Obstacle;
pub use sonar::{Echo, Material, Materials, SonarParams, Transducer};

/// The largest distance (mm) any point of a robot may move in one collision sub-step. Walls
/// are region boundaries (nothing to jump over), so this only matters against obstacles and
/// robots, all far thicker than 2 mm: no tunnelling at any speed.
pub const MAX_SUBSTEP_TRAVEL_MM: f64 = 2.0;

/// At most this many sub-steps per step (200 m of travel): beyond that a step is nonsense.
pub const MAX_SUBSTEPS: u32 = 100_000;

/// Bisection rounds that locate the contact inside a blocked sub-step (2 mm / 2^12 < 1 um).
const CONTACT_BISECTIONS: u32 = 12;

/// How far (mm) a robot may move in one world step before the grid offers it to every
/// query instead of by its cells: a 0.4 ms quantum at 1 m/s is 0.4 mm.
const GRID_SLACK_MM: f64 = 4.0;

/// A step is solved again from a contact it met at most this many times.
pub const CONTACT_ROUNDS: u32 = 4;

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
    /// What the robot touches now, sorted (see [`contact`] for when a contact begins and
    /// ends).
    #[serde(default)]
    pub touching: Vec<Target>,
    /// Path length of the rear-axle centre (mm).
    pub distance_mm: f64,
    /// The body's own velocity and its tyres' sliding (see [`BodyMotion`]).
    #[serde(default)]
    pub motion: BodyMotion,
}

impl Body {
    pub fn footprint(&self) -> Obb {
        self.chassis.footprint(self.pose)
    }

    /// Whether the line through `origin` along `dir` may meet the body: false only where it
    /// passes the chassis' reach circle about the rear axle (which holds the footprint) with
    /// a clearance far above rounding (1 mm, and 1e-9 of the coordinates), where
    /// `footprint().ray` finds nothing. Spares a sine, a cosine and four segment tests for
    /// each ray past a robot (the sonar's 37 a ping and their bounces).
    pub fn may_meet_line(&self, origin: DVec2, dir: DVec2) -> bool {
        let to = self.pose.position() - origin;
        let clear = self.chassis.reach_mm()
            + 1.0
            + 1e-9 * (to.abs().max_element() + origin.abs().max_element());
        let cross = dir.perp_dot(to); // the line's distance from the axle, times |dir|
        let clears_it = cross * cross > clear * clear * dir.length_squared();
        !clears_it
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

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Target::Wall(i) => write!(f, "wall{i}"),
            Target::Obstacle(i) => write!(f, "obstacle{i}"),
            Target::Robot(i) => write!(f, "robot{i}"),
        }
    }
}

/// What one robot's step did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepOutcome {
    /// Something held the robot back during this step.
    pub blocked: bool,
    /// A new contact began this step (counted in [`Body::collisions`]).
    pub new_collision: bool,
    /// The wheel speeds the contacts allowed (mm/s): what the ground under each drive wheel
    /// did. Equal to the wheels' own speeds when nothing was touched.
    pub speeds: WheelSpeeds,
    /// The contacts that began.
    pub collisions: Vec<Collision>,
}

/// A contact that began: what was hit, where, how fast.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Collision {
    pub target: Target,
    /// The robot's touching point (world, mm).
    pub point: DVec2,
    /// The speed (mm/s) at which that point was driving into the target along the normal.
    pub normal_mm_s: f64,
}

/// What a sweep checks a robot's path against.
#[derive(Clone, Copy)]
enum Against<'a> {
    /// Walls, obstacles and the other robots where they stand.
    Robots(Option<&'a RobotGrid>),
    /// Walls and obstacles only (the robots are rows of the joint solve).
    Env,
    /// Nothing within reach ([`World::clear_of_everything`]): no sub-step is tested.
    Nothing,
}

/// Where one robot goes in a step, before the step is committed.
#[derive(Debug, Clone, Copy)]
struct Plan {
    start: Pose,
    pose: Pose,
    /// The path (mm) of each contact round, added to the odometer one by one.
    path_mm: [f64; CONTACT_ROUNDS as usize],
    rounds: usize,
    blocked: bool,
    speeds: WheelSpeeds,
    /// What the motors' rims are pulled to (the outcome's speeds).
    rims: WheelSpeeds,
    /// The body's velocity after the step.
    motion: BodyMotion,
    /// Contacts were found near the robot (bookkeeping must look).
    near: bool,
}

impl Plan {
    fn new(start: Pose, speeds: WheelSpeeds) -> Self {
        Plan {
            start,
            pose: start,
            path_mm: [0.0; CONTACT_ROUNDS as usize],
            rounds: 0,
            blocked: false,
            speeds,
            rims: speeds,
            motion: BodyMotion::rolling(speeds, 0.0),
            near: false,
        }
    }
}

/// Arenas, obstacles and robots.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct World {
    pub arenas: Vec<Arena>,
    pub obstacles: Vec<Obstacle>,
    pub robots: Vec<Body>,
    /// What the walls and obstacles are made of, for the sonar.
    #[serde(default)]
    pub materials: Materials,
    /// Look for contacts on every step, even where [`World::clear_of_everything`] proves
    /// there are none, and test every pair of robots' footprints, even where their reach
    /// circles are apart (the reference path the shortcuts must match; tests and benches
    /// only; never saved).
    #[serde(skip)]
    pub exhaustive_contacts: bool,
}

/// Per-robot lists every step makes: on the stack up to this many robots (an allocation
/// each was a few per cent of a small scenario's host instructions).
const INLINE_ROBOTS: usize = 4;

/// A per-robot list of one step (see [`INLINE_ROBOTS`]).
pub(crate) type PerRobot<T> = smallvec::SmallVec<[T; INLINE_ROBOTS]>;

/// How far beyond the bounds [`World::clear_of_everything`] adds up a robot must be from
/// everything for the shortcut (mm): far above the rounding of the contact tests it stands
/// for (their distances are within 1e-9 mm of exact at arena scales).
const CLEAR_SLACK_MM: f64 = 1.0;

impl World {
    pub fn new(arenas: Vec<Arena>, obstacles: Vec<Obstacle>) -> Self {
        Self {
            arenas,
            obstacles,
            robots: Vec::new(),
            materials: Materials::default(),
            exhaustive_contacts: false,
        }
    }

    /// Whether robot `index` standing at `pose` is provably more than `gap_mm` from its
    /// arena's wall, from every obstacle and from every other robot, whatever its heading
    /// (false where that cannot be shown cheaply: a polygon arena, a robot near). Then a step
    /// whose points travel at most `gap_mm - CONTACT_MARGIN_MM` meets nothing: `find_in`
    /// with that margin finds no contact and no sub-step is obstructed, so the step needs
    /// neither. Bounds, from the rear axle's position `p` and the chassis' reach `r` about
    /// it (which holds the footprint):
    ///
    /// - ellipse (semi-axes `a`, `b`): with `rho(q) = |(qx/a, qy/b)|`, a norm with
    ///   `rho(v) <= |v| / min(a, b)`, every corner has `rho <= rho(p) + r / min(a, b)`, and
    ///   the contact test's first-order gap `(1 - rho^2) / |grad rho^2|` is at least
    ///   `min(a, b) (1 - rho)` (as `|grad rho^2| <= 2 rho / min(a, b)`), so at least
    ///   `min(a, b) (1 - rho(p)) - r`; that also keeps every footprint of the step inside;
    /// - rectangle: the distance to the nearer side, less `r`;
    /// - cylinder: centre distance less radius and `r`; box: less its half diagonal and `r`;
    /// - robots: none whose footprint may come within `gap_mm + r` of `p` (in `grid`), or
    ///   centre distance less both reaches.
    pub fn clear_of_everything(
        &self,
        index: usize,
        pose: Pose,
        gap_mm: f64,
        grid: Option<&RobotGrid>,
    ) -> bool {
        if self.exhaustive_contacts {
            return false;
        }
        let Some(body) = self.robots.get(index) else { return false };
        let p = pose.position();
        let reach = body.chassis.reach_mm();
        let need = gap_mm + reach + CLEAR_SLACK_MM;
        if !(need.is_finite() && p.is_finite()) {
            return false;
        }
        // Room to spare (false for a NaN too: then the tests decide).
        let roomy = |room_mm: f64| room_mm > need;
        match self.arenas.get(body.arena).map(|a| &a.shape) {
            Some(ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm }) => {
                let d = p - *centre;
                let rho = ((d.x / semi_x_mm).powi(2) + (d.y / semi_y_mm).powi(2)).sqrt();
                if !roomy(semi_x_mm.min(*semi_y_mm) * (1.0 - rho)) {
                    return false;
                }
            }
            Some(ArenaShape::Rect { centre, size_mm }) => {
                let d = (p - *centre).abs();
                if !roomy((size_mm.x / 2.0 - d.x).min(size_mm.y / 2.0 - d.y)) {
                    return false;
                }
            }
            Some(ArenaShape::Polygon { .. }) => return false,
            None => {}
        }
        for o in &self.obstacles {
            let (c, r) = match o {
                Obstacle::Cylinder { centre, radius_mm, .. } => (*centre, *radius_mm),
                Obstacle::Box { centre, size_mm, .. } => (*centre, (*size_mm / 2.0).length()),
            };
            if !roomy(p.distance(c) - r) {
                return false;
            }
        }
        match grid {
            Some(g) => {
                let mut near = Vec::new();
                g.near(p, need, &mut near);
                near.iter().all(|&j| j == index)
            }
            None => self.robots.iter().enumerate().all(|(j, other)| {
                j == index || p.distance(other.pose.position()) - other.chassis.reach_mm() > need
            }),
        }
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
            touching: Vec::new(),
            distance_mm: 0.0,
            motion: BodyMotion::default(),
        });
        self.robots.len() - 1
    }

    /// What robot `index` would touch at `pose`: leaving its arena, an obstacle, another
    /// robot (in that order of precedence).
    pub fn obstruction(&self, index: usize, pose: Pose) -> Option<Target> {
        self.obstruction_in(index, pose, None)
    }

    /// What robot `index` would touch at `pose` of its arena's wall and the obstacles.
    fn obstruction_env(&self, index: usize, pose: Pose) -> Option<Target> {
        let body = &self.robots[index];
        let fp = body.chassis.footprint(pose);
        if let Some(arena) = self.arenas.get(body.arena) {
            if !arena.contains_obb(&fp) {
                return Some(Target::Wall(body.arena));
            }
        }
        self.obstacles.iter().position(|o| o.overlaps_obb(&fp)).map(Target::Obstacle)
    }

    /// [`World::obstruction`], other robots looked up in `grid` (the same answer).
    pub fn obstruction_in(
        &self,
        index: usize,
        pose: Pose,
        grid: Option<&RobotGrid>,
    ) -> Option<Target> {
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
        if let Some(g) = grid {
            // The first in index order: the lowest index among the near robots that overlap.
            let mut near = Vec::new();
            g.near(fp.centre, reach + g.max_radius_mm(), &mut near);
            return near
                .into_iter()
                .find(|&j| {
                    j != index
                        && g.footprint(j).is_some_and(|ofp| {
                            let r = reach + ofp.half_mm.length();
                            fp.centre.distance_squared(ofp.centre) <= r * r && ofp.overlaps(&fp)
                        })
                })
                .map(Target::Robot);
        }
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

    /// Advances every robot by `dt_s` at its wheel speeds; what each step did (the wheel
    /// speeds the contacts allowed, new collisions), robot by robot. Robots within reach of
    /// each other are solved together (they push each other, see [`contact::solve_joint`]),
    /// every robot moves from the poses at the start of the step, and the poses are committed
    /// together: the result does not depend on the robots' order.
    pub fn step(&mut self, speeds: &[WheelSpeeds], dt_s: f64) -> Vec<StepOutcome> {
        self.step_all(speeds, dt_s, None).into_vec()
    }

    /// [`World::step`] with the other robots looked up in a grid (rebuilt into `grid` from
    /// the poses, then kept up to date as the robots move): the same result, at a cost that
    /// grows with the robots near each one instead of all of them.
    pub fn step_grid(
        &mut self,
        speeds: &[WheelSpeeds],
        dt_s: f64,
        grid: &mut RobotGrid,
    ) -> Vec<StepOutcome> {
        grid.rebuild(&self.robots, GRID_SLACK_MM);
        self.step_all(speeds, dt_s, Some(grid)).into_vec()
    }

    /// [`World::step`] (no grid) or [`World::step_grid`], the outcomes in a list that holds
    /// a few robots without allocating (the simulation's step every quantum).
    pub(crate) fn step_robots(
        &mut self,
        speeds: &[WheelSpeeds],
        dt_s: f64,
        mut grid: Option<&mut RobotGrid>,
    ) -> PerRobot<StepOutcome> {
        if let Some(g) = grid.as_deref_mut() {
            g.rebuild(&self.robots, GRID_SLACK_MM);
        }
        self.step_all(speeds, dt_s, grid)
    }

    fn step_all(
        &mut self,
        speeds: &[WheelSpeeds],
        dt_s: f64,
        mut grid: Option<&mut RobotGrid>,
    ) -> PerRobot<StepOutcome> {
        let n = speeds.len().min(self.robots.len());
        let valid = dt_s > 0.0 && dt_s.is_finite();
        // A robot whose step is not finite (a NaN or infinite speed) stays put: in the joint
        // solve it is an infinite mass.
        // Each robot's largest point travel this step (0 for one that stays put), and whether
        // it stays put: not stepped, or its step is not finite.
        let (travel, is_fixed): (PerRobot<f64>, PerRobot<bool>) = (0..self.robots.len())
            .map(|i| {
                if i < n && valid {
                    let t = self.robots[i].chassis.max_point_travel_mm(speeds[i], dt_s);
                    if t.is_finite() {
                        (t, false)
                    } else {
                        (0.0, true)
                    }
                } else {
                    (0.0, true)
                }
            })
            .unzip();
        let fixed = |i: usize| is_fixed[i];
        let pairs = if valid && n > 1 {
            contact::robot_pairs(self, &travel, grid.as_deref())
        } else {
            Vec::new()
        };
        let mut coupled: PerRobot<bool> = smallvec::smallvec![false; self.robots.len()];
        for p in &pairs {
            coupled[p.a] = true;
            coupled[p.b] = true;
        }
        // A robot whose tyres still slide from a push goes on in the coupled solve until they
        // roll (a robot that never touched another never slides there).
        for (i, c) in coupled.iter_mut().enumerate().take(n) {
            if !fixed(i) && self.robots[i].motion.slides() {
                *c = true;
            }
        }
        // Filled in place: collecting them moved each Plan (a memcpy per robot per step),
        // and `smallvec![None; n]` returned its whole inline array by value (another).
        let mut plans: PerRobot<Option<Plan>> = PerRobot::new();
        plans.resize_with(n, || None);
        for (i, plan) in plans.iter_mut().enumerate() {
            if !(fixed(i) || coupled[i]) {
                self.plan_alone(i, speeds[i], dt_s, grid.as_deref(), plan);
            }
        }
        if coupled.iter().any(|&c| c) {
            // Robots beyond the speeds given are not stepped: held, an infinite mass.
            let group: Vec<usize> = (0..self.robots.len()).filter(|&i| coupled[i]).collect();
            let local = |i: usize| group.binary_search(&i).ok();
            let mut rows = Vec::new();
            let mut env = Vec::new();
            let bodies: Vec<contact::JointBody> = group
                .iter()
                .map(|&i| contact::JointBody {
                    chassis: self.robots[i].chassis,
                    pose: self.robots[i].pose,
                    free: speeds.get(i).copied().unwrap_or_default(),
                    motion: self.robots[i].motion,
                    fixed: fixed(i),
                })
                .collect();
            for (k, &i) in group.iter().enumerate() {
                if bodies[k].fixed {
                    continue;
                }
                let margin = contact::CONTACT_MARGIN_MM + travel[i];
                contact::find_env(self, i, self.robots[i].pose, margin, &mut env);
                rows.extend(env.iter().map(|c| contact::JointRow { a: k, b: None, contact: *c }));
            }
            for p in &pairs {
                if let (Some(a), Some(b)) = (local(p.a), local(p.b)) {
                    rows.push(contact::JointRow { a, b: Some(b), contact: p.contact });
                }
            }
            let solved = contact::solve_joint(&bodies, &rows, dt_s, contact::WALL_FRICTION);
            for (k, &i) in group.iter().enumerate() {
                if !bodies[k].fixed {
                    plans[i] = Some(self.plan_coupled(i, speeds[i], solved[k], dt_s));
                }
            }
        }
        // Commit every pose, then book the contacts against the new poses.
        for (i, plan) in plans.iter().enumerate() {
            match plan {
                Some(p) => {
                    self.robots[i].pose = p.pose;
                    self.robots[i].motion = p.motion;
                    for d in &p.path_mm[..p.rounds] {
                        self.robots[i].distance_mm += d;
                    }
                }
                // Stays put (its step is not finite): at rest.
                None if i < n => self.robots[i].motion = BodyMotion::default(),
                None => {}
            }
        }
        if let Some(g) = grid.as_deref_mut() {
            for i in 0..n {
                g.update(i, &self.robots[i]);
            }
        }
        // By reference: moving each Plan out was a memcpy per robot per step.
        plans
            .iter()
            .enumerate()
            .map(|(i, plan)| match plan {
                None => StepOutcome {
                    blocked: self.robots[i].in_contact,
                    speeds: WheelSpeeds::default(),
                    ..StepOutcome::default()
                },
                Some(p) => {
                    let collisions = self.book(i, p.start, speeds[i], p.near, grid.as_deref());
                    StepOutcome {
                        blocked: p.blocked,
                        new_collision: !collisions.is_empty(),
                        speeds: p.rims,
                        collisions,
                    }
                }
            })
            .collect()
    }

    /// Advances one robot by `dt_s` with its wheels wanting speeds `w`, the other robots held
    /// where they are. The contacts near the robot limit the speeds ([`contact::solve`]:
    /// inelastic, Coulomb friction); the robot then drives the resulting arc in sub-steps of
    /// at most [`MAX_SUBSTEP_TRAVEL_MM`], and a sub-step that still meets something (a long
    /// step the linearised contacts did not foresee) ends at the contact, found by bisection,
    /// and the rest of the step is solved again from there (up to [`CONTACT_ROUNDS`] times).
    /// A robot that starts overlapping something moves freely until it is clear.
    pub fn step_robot(&mut self, index: usize, w: WheelSpeeds, dt_s: f64) -> StepOutcome {
        self.step_robot_in(index, w, dt_s, None)
    }

    /// [`World::step_robot`] with the other robots looked up in `grid` (its footprints must
    /// be those of the robots' current poses, see [`RobotGrid::update`]).
    pub fn step_robot_in(
        &mut self,
        index: usize,
        w: WheelSpeeds,
        dt_s: f64,
        grid: Option<&RobotGrid>,
    ) -> StepOutcome {
        let travel = self.robots[index].chassis.max_point_travel_mm(w, dt_s);
        // Not finite (a NaN or infinite speed from a broken model): the robot stays put.
        if dt_s <= 0.0 || !travel.is_finite() || !dt_s.is_finite() {
            return StepOutcome {
                blocked: self.robots[index].in_contact,
                speeds: WheelSpeeds::default(),
                ..StepOutcome::default()
            };
        }
        let mut slot = None;
        let p = self.plan_alone(index, w, dt_s, grid, &mut slot);
        self.robots[index].pose = p.pose;
        self.robots[index].motion = p.motion;
        for d in &p.path_mm[..p.rounds] {
            self.robots[index].distance_mm += d;
        }
        let collisions = self.book(index, p.start, w, p.near, grid);
        StepOutcome {
            blocked: p.blocked,
            new_collision: !collisions.is_empty(),
            speeds: p.rims,
            collisions,
        }
    }

    /// Where robot `index` goes in `dt_s` wanting `w`, every other robot held where it is.
    ///
    /// The plan is built in `slot` (and returned from there): returned by value it was
    /// copied twice on its way into the caller's list, two `memcpy`s of 200 bytes per robot
    /// per step.
    fn plan_alone<'s>(
        &self,
        index: usize,
        w: WheelSpeeds,
        dt_s: f64,
        grid: Option<&RobotGrid>,
        slot: &'s mut Option<Plan>,
    ) -> &'s Plan {
        let chassis = self.robots[index].chassis;
        let start = self.robots[index].pose;
        let plan = slot.insert(Plan::new(start, w));
        let mut left_s = dt_s;
        let mut contacts = Vec::new();
        for _ in 0..CONTACT_ROUNDS {
            let margin = contact::CONTACT_MARGIN_MM + chassis.max_point_travel_mm(w, left_s);
            // Far from everything (the usual case): no contact to find, nothing in the way
            // (the same plan as the tests would give, bit for bit).
            let clear = self.clear_of_everything(index, plan.pose, margin, grid);
            if clear {
                contacts.clear();
            } else {
                contact::find_in(self, index, plan.pose, margin, grid, &mut contacts);
            }
            let solution =
                contact::solve(&chassis, plan.pose, w, &contacts, left_s, contact::WALL_FRICTION);
            plan.speeds = solution.speeds;
            plan.rims = solution.speeds;
            plan.motion = BodyMotion::rolling(solution.speeds, solution.lateral_mm_s);
            plan.blocked |= solution.constrained;
            let (end, done) = self.sweep(
                index,
                plan.pose,
                plan.speeds,
                solution.lateral_mm_s,
                left_s,
                if clear { Against::Nothing } else { Against::Robots(grid) },
            );
            plan.path_mm[plan.rounds] = end.1;
            plan.rounds += 1;
            plan.pose = end.0;
            if done >= 1.0 {
                break;
            }
            plan.blocked = true;
            left_s *= 1.0 - done;
        }
        plan.near = !contacts.is_empty();
        plan
    }

    /// Where coupled robot `index` goes in `dt_s` with the joint solve's `first` solution:
    /// the arc swept against walls and obstacles (the other robots' rows are in the solve);
    /// a sweep that meets a wall or obstacle the linearised rows did not foresee is solved
    /// again from there against walls and obstacles.
    fn plan_coupled(
        &self,
        index: usize,
        w: WheelSpeeds,
        first: contact::Solution,
        dt_s: f64,
    ) -> Plan {
        let chassis = self.robots[index].chassis;
        let start = self.robots[index].pose;
        let mut plan = Plan {
            blocked: first.constrained,
            near: true,
            rims: first.rims,
            motion: BodyMotion {
                left_mm_s: first.speeds.left_mm_s,
                right_mm_s: first.speeds.right_mm_s,
                lateral_mm_s: first.lateral_mm_s,
                sliding: first.sliding,
            },
            ..Plan::new(start, first.speeds)
        };
        let mut solution = first;
        let mut left_s = dt_s;
        let mut contacts = Vec::new();
        for round in 0..CONTACT_ROUNDS {
            if round > 0 {
                let margin = contact::CONTACT_MARGIN_MM + chassis.max_point_travel_mm(w, left_s);
                contact::find_env(self, index, plan.pose, margin, &mut contacts);
                let wish = plan.speeds;
                solution = contact::solve(
                    &chassis,
                    plan.pose,
                    wish,
                    &contacts,
                    left_s,
                    contact::WALL_FRICTION,
                );
                plan.speeds = solution.speeds;
                // The wall took the body's speed: what is left of it goes on.
                plan.motion.left_mm_s = solution.speeds.left_mm_s;
                plan.motion.right_mm_s = solution.speeds.right_mm_s;
                plan.motion.lateral_mm_s = solution.lateral_mm_s;
            }
            let (end, done) = self.sweep(
                index,
                plan.pose,
                plan.speeds,
                solution.lateral_mm_s,
                left_s,
                Against::Env,
            );
            plan.path_mm[plan.rounds] = end.1;
            plan.rounds += 1;
            plan.pose = end.0;
            if done >= 1.0 {
                break;
            }
            plan.blocked = true;
            left_s *= 1.0 - done;
        }
        plan
    }

    /// Contact bookkeeping for robot `index`, moved from `approach_pose` wanting `w`: a target
    /// is touched when a gap closes to TOUCH_MM while the robot moves towards it (one
    /// collision), untouched when all its gaps exceed RELEASE_MM. `near`: the step's search
    /// found something (it reached at least RELEASE_MM, so nothing found and nothing touched
    /// means nothing to book).
    fn book(
        &mut self,
        index: usize,
        approach_pose: Pose,
        w: WheelSpeeds,
        near: bool,
        grid: Option<&RobotGrid>,
    ) -> Vec<Collision> {
        let chassis = self.robots[index].chassis;
        let pose = self.robots[index].pose;
        let mut contacts = Vec::new();
        if near || !self.robots[index].touching.is_empty() {
            contact::find_in(self, index, pose, contact::RELEASE_MM, grid, &mut contacts);
        }
        let mut collisions = Vec::new();
        let body = &mut self.robots[index];
        body.touching.retain(|t| contacts.iter().any(|c| c.target == *t));
        for c in &contacts {
            if c.gap_mm > contact::TOUCH_MM
                || c.gap_mm < -contact::RELEASE_MM
                || body.touching.contains(&c.target)
            {
                continue;
            }
            // The speed the robot's point came at: the wheels' wish before the contact.
            let approach = c.approach_mm_s(&chassis, approach_pose, w);
            if approach <= 0.0 {
                continue;
            }
            body.touching.push(c.target);
            body.collisions += 1;
            collisions.push(Collision { target: c.target, point: c.point, normal_mm_s: approach });
        }
        body.touching.sort();
        body.in_contact = !body.touching.is_empty();
        collisions
    }

    /// Drives robot `index` from `pose` along the arc of `w` for `dt_s`, sub-step by
    /// sub-step; stops at the first obstruction (bisection). Returns the end pose, the path
    /// length and the fraction of `dt_s` driven.
    fn sweep(
        &self,
        index: usize,
        pose: Pose,
        w: WheelSpeeds,
        lateral_mm_s: f64,
        dt_s: f64,
        against: Against<'_>,
    ) -> ((Pose, f64), f64) {
        let chassis = self.robots[index].chassis;
        let travel = chassis.max_point_travel_mm(w, dt_s) + lateral_mm_s.abs() * dt_s;
        // The arc, then the sideways skid (at most a few mm/s, so the order does not matter).
        let integrate = |p: Pose, dt: f64| {
            let mut q = chassis.integrate(p, w, dt);
            if lateral_mm_s != 0.0 {
                let side = DVec2::from_angle((p.heading_rad + q.heading_rad) / 2.0).perp();
                q.x_mm += side.x * lateral_mm_s * dt;
                q.y_mm += side.y * lateral_mm_s * dt;
            }
            q
        };
        if travel == 0.0 || !travel.is_finite() {
            return ((pose, 0.0), 1.0);
        }
        let n = (travel / MAX_SUBSTEP_TRAVEL_MM).ceil().clamp(1.0, f64::from(MAX_SUBSTEPS)) as u32;
        let sub_dt = dt_s / f64::from(n);
        let mut pose = pose;
        let mut path_mm = 0.0;
        for done in 0..n {
            let next = integrate(pose, sub_dt);
            // Blocked, unless already overlapping at the sub-step's start (a robot placed
            // in a wall moves freely until clear); that rare case is checked only here.
            let blocked = |p: Pose| match against {
                Against::Robots(grid) => self.obstruction_in(index, p, grid),
                Against::Env => self.obstruction_env(index, p),
                Against::Nothing => None,
            };
            if blocked(next).is_none() || blocked(pose).is_some() {
                path_mm += next.position().distance(pose.position());
                pose = next;
                continue;
            }
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..CONTACT_BISECTIONS {
                let mid = (lo + hi) / 2.0;
                if blocked(integrate(pose, sub_dt * mid)).is_none() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let stop = integrate(pose, sub_dt * lo);
            path_mm += stop.position().distance(pose.position());
            return ((stop, path_mm), (done as f64 + lo) / n as f64);
        }
        ((pose, path_mm), 1.0)
    }

    /// The nearest thing a ray meets: walls of every arena, obstacles, robots other than
    /// `exclude_robot`. Ties go to the first in (walls, obstacles, robots) order.
    pub fn cast_ray(
        &self,
        origin: DVec2,
        dir: DVec2,
        exclude_robot: Option<usize>,
    ) -> Option<(Hit, Target)> {
        self.cast_ray_in(origin, dir, exclude_robot, None)
    }

    /// [`World::cast_ray`], the robots walked cell by cell along the ray in `grid` (the same
    /// answer).
    pub fn cast_ray_in(
        &self,
        origin: DVec2,
        dir: DVec2,
        exclude_robot: Option<usize>,
        grid: Option<&RobotGrid>,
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
        if let Some(g) = grid {
            // A robot wins only when strictly nearer than every wall and obstacle.
            let limit = best.map_or(f64::INFINITY, |(b, _)| b.t_mm);
            if let Some((h, i)) = g.ray(origin, dir, exclude_robot, limit) {
                best = Some((h, Target::Robot(i)));
            }
            return best;
        }
        for (i, r) in self.robots.iter().enumerate() {
            if Some(i) != exclude_robot && r.may_meet_line(origin, dir) {
                offer(r.footprint().ray(origin, dir), Target::Robot(i));
            }
        }
        best
    }

    /// Whether the infrared line of sight from robot `tx`'s LED ring to robot `rx`'s
    /// photodiodes clears every wall, obstacle and third robot (3-D: heights count).
    pub fn ir_line_of_sight(&self, tx: usize, rx: usize, params: &IrParams) -> bool {
        self.ir_line_of_sight_in(tx, rx, params, None)
    }

    /// [`World::ir_line_of_sight`], third robots looked up in `grid` (the same answer).
    pub fn ir_line_of_sight_in(
        &self,
        tx: usize,
        rx: usize,
        params: &IrParams,
        grid: Option<&RobotGrid>,
    ) -> bool {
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
        let robots_clear = match grid {
            Some(g) => {
                let mut near = Vec::new();
                let r = g.max_radius_mm();
                g.rect(p0.min(p1) - r, p0.max(p1) + r, &mut near);
                near.into_iter().all(|i| {
                    i == tx
                        || i == rx
                        || g.footprint(i).is_none_or(|fp| {
                            over(fp.segment_span(p0, p1), self.robots[i].chassis.height_mm)
                        })
                })
            }
            None => self.robots.iter().enumerate().all(|(i, r)| {
                i == tx || i == rx || over(r.footprint().segment_span(p0, p1), r.chassis.height_mm)
            }),
        };
        walls_clear && obstacles_clear && robots_clear
    }

    /// The infrared link budget from robot `tx` to robot `rx`, line of sight included.
    /// About 1 us: poses change slowly, so evaluate it once per world step (or per byte),
    /// not per bit, and feed its `bit_error_probability` to the link's [`GilbertElliott`].
    pub fn ir_link(&self, tx: usize, rx: usize, params: &IrParams) -> IrLink {
        self.ir_link_in(tx, rx, params, None)
    }

    /// [`World::ir_link`], third robots looked up in `grid` (the same answer).
    pub fn ir_link_in(
        &self,
        tx: usize,
        rx: usize,
        params: &IrParams,
        grid: Option<&RobotGrid>,
    ) -> IrLink {
        let clear = self.ir_line_of_sight_in(tx, rx, params, grid);
        infrared::link(&self.robots[tx].pose, &self.robots[rx].pose, params, clear)
    }
}
