//! Contact between a robot and what it touches: walls, obstacles, other robots.
//!
//! Model: 2-D, rigid, inelastic (no bounce), Coulomb friction, solved at the velocity level
//! once per world step (the time-stepping scheme of D. E. Stewart and J. C. Trinkle, "An
//! implicit time-stepping scheme for rigid body dynamics with inelastic collisions and Coulomb
//! friction", Int. J. Numer. Methods Eng. 39, 1996). A 600 g robot at 1 m/s has 0.6 N s of
//! momentum; a 0.4 ms step absorbs it into a wall in one step, so what is left is the
//! quasi-static balance of the wheels' drive against the contact forces.
//!
//! - **Generalised velocities** are the two wheel speeds `u = (vl, vr)` (the drive wheels do
//!   not slip sideways: rubber on the floor grips far harder than the body on the wall). The
//!   velocity of a body point `c` is `v_c = (vl + vr)/2 f + (vr - vl)/B perp(c - axle)`, linear
//!   in `u`; a contact with normal `n` gives the row `a_n = dv_c/du . n`, its tangent `a_t`.
//! - **Mass**: the motor model lumps half the robot's mass into each wheel (see
//!   `robo80_peripherals::motor::dc_motor`: 0.397 kg at each rim), so the mass matrix in `u` is
//!   a multiple of the identity. (That lumping makes the robot's yaw inertia `m B^2 / 4 =
//!   2.2e-3 kg m^2`; a uniform 140 x 130 mm box of 600 g has 1.8e-3: close.) With equal
//!   masses the constrained velocities do not depend on the mass at all.
//! - **Constraints**: every contact within [`CONTACT_MARGIN_MM`] (or the step's travel) gives
//!   `a_n . u >= -(gap - SKIN_MM) / dt` (a speculative contact: the gap may close in this step,
//!   not more), normal impulse `>= 0`, friction impulse within `+-mu` times it (Coulomb), solved
//!   by projected Gauss-Seidel in a fixed order and a fixed number of sweeps (deterministic).
//! - **Friction coefficient** [`WALL_FRICTION`] 0.3: the robot's body (ABS or acrylic, what a
//!   1997 hobby chassis was made of) on a painted hardboard or wooden wall. Handbook values
//!   for plastics on wood are 0.2-0.5 (e.g. Marks' Standard Handbook for Mechanical Engineers,
//!   table 3.2.1, and the friction tables of the Engineering Toolbox); 0.3 is the middle. It
//!   decides when a corner sticks and the robot swings square to the wall (the friction cone's
//!   half angle is atan 0.3 = 16.7 degrees) and when it slides.
//! - **Other robots** push and are pushed ([`robot_pairs`], [`solve_joint`]): robots within
//!   reach of each other are solved together, a robot-robot contact a row in both bodies'
//!   velocities, in an order fixed by the rows' geometry (not the robots' indices). What each
//!   robot's motors feel (driven, braked or floating, through tyres of limited traction) comes
//!   back through the same ground-speed coupling as against a wall; the model, its reasons and
//!   its hand-computed cases are in docs/hardware.md, "Robots pushing robots".
//!
//! The wheels' side of the contact (the motors see the load, the tyres may slip) is in
//! [`TRACTION_LIMIT_N`] and `MotorChannel::apply_ground_speed`.

use glam::DVec2;

use super::arena::ArenaShape;
use super::geometry::Obb;
use super::grid::RobotGrid;
use super::kinematics::{Chassis, Pose, WheelSpeeds};
use super::obstacle::Obstacle;
use super::{Target, World};

/// Coulomb friction between a robot's body and a wall, obstacle or another robot (see above).
pub const WALL_FRICTION: f64 = 0.3;

/// Contacts are looked for within this gap (mm), plus the step's largest point travel.
pub const CONTACT_MARGIN_MM: f64 = 1.0;

/// The solver aims to leave this gap (mm), so rounding never puts a corner through a wall.
pub const SKIN_MM: f64 = 0.005;

/// A contact begins (and is counted) when the gap has closed to this (mm) while the robot
/// moved towards it...
pub const TOUCH_MM: f64 = 0.05;

/// ...and ends when the gap has opened beyond this (mm). The hysteresis keeps a robot that
/// slides along a wall from counting a new collision at every step.
pub const RELEASE_MM: f64 = 1.0;

/// Deeper than this (mm), an overlap is one the robot was placed in: it moves freely until
/// clear (a scenario error caught elsewhere, or a test's set-up).
const PLACED_OVERLAP_MM: f64 = 1.0;

/// Projected Gauss-Seidel sweeps: two wheels and a few contacts converge in far fewer.
const SWEEPS: usize = 30;

/// Tyre traction per drive wheel (N): rubber on a hard floor, mu about 0.8 (handbook range
/// 0.6-0.9), times the wheel's share of the weight. The 600 g robot stands on its two back
/// wheels (the axle) and the front castor 85 mm ahead of it; with the centre of mass at the
/// middle of the footprint (35 mm ahead of the axle) the axle carries (85 - 35) / 85 = 59 %:
/// 0.6 kg * 9.81 m/s^2 * 0.588 / 2 = 1.73 N per wheel, so 0.8 * 1.73 = 1.38 N.
///
/// The motors can push far harder (about 9.8 N at each rim at full drive, stalled): against a
/// wall at full power the tyres slip and the wheels spin on, at the speed where the motor's
/// torque falls to the traction (857 mm/s for the nominal motor); below about 2/15 duty the
/// motor cannot beat the traction and the wheel stalls.
pub const TRACTION_LIMIT_N: f64 = 0.8 * 0.6 * 9.81 * ((85.0 - 35.0) / 85.0) / 2.0;

/// One point where a robot touches something.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// What is touched.
    pub target: Target,
    /// The robot's touching point (world, mm).
    pub point: DVec2,
    /// Unit normal pushing the robot away from the target.
    pub normal: DVec2,
    /// Gap (mm): positive apart, negative overlapping.
    pub gap_mm: f64,
}

impl Contact {
    /// The rows `dv_n/dq` and `dv_t/dq` of the contact point's normal and tangential
    /// velocity in `q = (vl, vr, vs)` (wheel speeds and the axle's sideways slip), for a
    /// robot at `pose`.
    fn rows(&self, chassis: &Chassis, pose: Pose) -> ([f64; 3], [f64; 3]) {
        let f = pose.forward();
        let r = (self.point - pose.position()).perp() / chassis.wheel_base_mm;
        let (dl, dr, ds) = (f / 2.0 - r, f / 2.0 + r, f.perp());
        let t = self.normal.perp();
        (
            [self.normal.dot(dl), self.normal.dot(dr), self.normal.dot(ds)],
            [t.dot(dl), t.dot(dr), t.dot(ds)],
        )
    }

    /// The normal speed (mm/s) at which the robot's point approaches the target (positive
    /// when closing) for wheel speeds `w` (no sideways slip).
    pub fn approach_mm_s(&self, chassis: &Chassis, pose: Pose, w: WheelSpeeds) -> f64 {
        let (n, _) = self.rows(chassis, pose);
        -(n[0] * w.left_mm_s + n[1] * w.right_mm_s)
    }
}

/// The solved step: the wheel speeds the contacts allow and the sideways slip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    pub speeds: WheelSpeeds,
    /// The axle's sideways speed (mm/s, to the robot's left): the tyres skid when a contact
    /// pushes sideways harder than they grip.
    pub lateral_mm_s: f64,
    /// Some contact pushed back (the wheel speeds were changed).
    pub constrained: bool,
    /// The speeds the tyres pull the rims to (mm/s), for the motors' `apply_ground_speed`:
    /// `speeds` in [`solve`] (the lumped robot); the rims' solved speeds in [`solve_joint`].
    pub rims: WheelSpeeds,
    /// Which tyre rows (left, right, sideways) slid: their impulse reached its bound.
    pub sliding: [bool; 3],
}

/// A robot body's own velocity, carried from world step to world step (docs/hardware.md,
/// "Equal grip"): the ground speeds under its two wheels (mm/s; their mean is the forward
/// speed, their difference over the wheel base the yaw rate), the axle's sideways speed
/// (mm/s, to the robot's left), and whether each tyre row (left, right, sideways) slid at the
/// end of the last step. The coupled solve starts from it; the single-robot path only
/// records it.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct BodyMotion {
    pub left_mm_s: f64,
    pub right_mm_s: f64,
    pub lateral_mm_s: f64,
    pub sliding: [bool; 3],
}

impl BodyMotion {
    /// Some tyre is still sliding: the robot must take the coupled path until it rolls.
    pub fn slides(&self) -> bool {
        self.sliding.iter().any(|&s| s)
    }

    /// The motion a step on the single-robot path leaves: rolling on the solved speeds.
    pub fn rolling(speeds: WheelSpeeds, lateral_mm_s: f64) -> Self {
        BodyMotion {
            left_mm_s: speeds.left_mm_s,
            right_mm_s: speeds.right_mm_s,
            lateral_mm_s,
            sliding: [false; 3],
        }
    }
}

/// Mass (kg) behind each wheel speed in the solve: the motor model's rim mass (rotor, gears
/// and half the robot, `J (G / r)^2` with the nominal motor), see the module notes.
pub const WHEEL_MASS_KG: f64 = 0.397;

/// Mass (kg) behind the sideways slip: the whole robot.
pub const ROBOT_MASS_KG: f64 = 0.6;

/// Sideways grip of both tyres together (N): twice [`TRACTION_LIMIT_N`].
pub const LATERAL_GRIP_N: f64 = 2.0 * TRACTION_LIMIT_N;

/// Kinetic over static friction of rubber on a hard dry floor: Serway and Beichner, *Physics
/// for Scientists and Engineers* (5th ed., 2000), table 5.2, rubber on concrete mu_s 1.0,
/// mu_k 0.8. A sliding tyre holds with this fraction of its static traction.
pub const KINETIC_OVER_STATIC: f64 = 0.8;

/// Mass (kg) of the body behind each wheel's ground speed in the coupled solve: half the
/// robot (the rim is a mass of its own there, [`WHEEL_MASS_KG`], joined by the tyre).
pub const BODY_WHEEL_MASS_KG: f64 = ROBOT_MASS_KG / 2.0;

/// The wheel speeds robot `chassis` at `pose` can have over `dt_s` when it wants `free`,
/// given `contacts` (Coulomb friction `mu`). Contacts the robot was placed in are ignored.
///
/// Unknowns `q = (vl, vr, vs)`: the wheels grip lengthwise (what their motors feel of the
/// load is applied on the motors' side, with the traction limit), sideways the tyres hold
/// the body up to [`LATERAL_GRIP_N`] (a friction row with no normal force of its own: the
/// weight gives it), and beyond it the robot skids: a robot spinning with its side against a
/// wall pushes its back away sideways and keeps turning.
pub fn solve(
    chassis: &Chassis,
    pose: Pose,
    free: WheelSpeeds,
    contacts: &[Contact],
    dt_s: f64,
    mu: f64,
) -> Solution {
    struct Row {
        n: [f64; 3],
        t: [f64; 3],
        bias: f64,
        lambda: f64,
        tau: f64,
        nn: f64,
        tt: f64,
    }
    let inv_m = [1.0 / WHEEL_MASS_KG, 1.0 / WHEEL_MASS_KG, 1.0 / ROBOT_MASS_KG];
    let dot = |a: [f64; 3], u: [f64; 3]| a[0] * u[0] + a[1] * u[1] + a[2] * u[2];
    // a M^-1 a
    let eff =
        |a: [f64; 3]| a[0] * a[0] * inv_m[0] + a[1] * a[1] * inv_m[1] + a[2] * a[2] * inv_m[2];
    let mut rows: Vec<Row> = contacts
        .iter()
        .filter(|c| c.gap_mm > -PLACED_OVERLAP_MM)
        .map(|c| {
            let (n, t) = c.rows(chassis, pose);
            Row {
                n,
                t,
                // Close the gap down to the skin this step, and no further.
                bias: -(c.gap_mm - SKIN_MM) / dt_s,
                lambda: 0.0,
                tau: 0.0,
                nn: eff(n),
                tt: eff(t),
            }
        })
        .filter(|r| r.nn > 1e-12)
        .collect();
    let mut u = [free.left_mm_s, free.right_mm_s, 0.0];
    if rows.iter().all(|r| dot(r.n, u) >= r.bias) {
        return Solution {
            speeds: free,
            lateral_mm_s: 0.0,
            constrained: false,
            rims: free,
            sliding: [false; 3],
        };
    }
    // Impulses in kg mm/s; the tyres' sideways grip over the step.
    let grip = LATERAL_GRIP_N * dt_s * 1000.0;
    let mut side = 0.0;
    let apply = |u: &mut [f64; 3], a: [f64; 3], d: f64| {
        for k in 0..3 {
            u[k] += a[k] * d * inv_m[k];
        }
    };
    for _ in 0..SWEEPS {
        for r in &mut rows {
            let lambda = (r.lambda + (r.bias - dot(r.n, u)) / r.nn).max(0.0);
            let d = lambda - r.lambda;
            r.lambda = lambda;
            apply(&mut u, r.n, d);
            if r.tt > 1e-12 {
                let limit = mu * r.lambda;
                let tau = (r.tau - dot(r.t, u) / r.tt).clamp(-limit, limit);
                let d = tau - r.tau;
                r.tau = tau;
                apply(&mut u, r.t, d);
            }
        }
        // The tyres against sideways slip.
        let s = (side - u[2] * ROBOT_MASS_KG).clamp(-grip, grip);
        apply(&mut u, [0.0, 0.0, 1.0], s - side);
        side = s;
    }
    let speeds = WheelSpeeds::new(u[0], u[1]);
    Solution { speeds, lateral_mm_s: u[2], constrained: true, rims: speeds, sliding: [false; 3] }
}

/// The contacts of robot `index` at `pose` with gaps below `margin_mm`, in a fixed order
/// (walls, obstacles, robots; feature by feature).
pub fn find(world: &World, index: usize, pose: Pose, margin_mm: f64, out: &mut Vec<Contact>) {
    find_in(world, index, pose, margin_mm, None, out);
}

/// [`find`], other robots looked up in `grid` (the same contacts in the same order).
pub fn find_in(
    world: &World,
    index: usize,
    pose: Pose,
    margin_mm: f64,
    grid: Option<&RobotGrid>,
    out: &mut Vec<Contact>,
) {
    out.clear();
    let body = &world.robots[index];
    let fp = body.chassis.footprint(pose);
    let corners = fp.corners();
    env_contacts(world, body.arena, &fp, &corners, margin_mm, out);
    let pair = |j: usize, ofp: &Obb, out: &mut Vec<Contact>| {
        if j == index
            || fp.centre.distance(ofp.centre)
                > fp.half_mm.length() + ofp.half_mm.length() + margin_mm
        {
            return;
        }
        obb_pair(&fp, &corners, ofp, Target::Robot(j), margin_mm, out);
    };
    match grid {
        Some(g) => {
            let mut near = Vec::new();
            g.near(fp.centre, fp.half_mm.length() + g.max_radius_mm() + margin_mm, &mut near);
            for j in near {
                if let Some(ofp) = g.footprint(j) {
                    pair(j, ofp, out);
                }
            }
        }
        None => {
            for (j, other) in world.robots.iter().enumerate() {
                pair(j, &other.footprint(), out);
            }
        }
    }
}

/// The contacts of robot `index` at `pose` with its arena's wall and the obstacles (no
/// robots), gaps below `margin_mm`, in [`find`]'s order.
pub fn find_env(world: &World, index: usize, pose: Pose, margin_mm: f64, out: &mut Vec<Contact>) {
    out.clear();
    let body = &world.robots[index];
    let fp = body.chassis.footprint(pose);
    env_contacts(world, body.arena, &fp, &fp.corners(), margin_mm, out);
}

/// The wall and obstacle contacts of footprint `fp` (corners `corners`) in arena `arena`.
fn env_contacts(
    world: &World,
    arena: usize,
    fp: &Obb,
    corners: &[DVec2; 4],
    margin_mm: f64,
    out: &mut Vec<Contact>,
) {
    let fp = *fp;
    if let Some(a) = world.arenas.get(arena) {
        arena_contacts(&a.shape, Target::Wall(arena), &fp, corners, margin_mm, out);
    }
    for (i, o) in world.obstacles.iter().enumerate() {
        let target = Target::Obstacle(i);
        match o {
            Obstacle::Box { centre, size_mm, angle_rad, .. } => {
                let ob = Obb::new(*centre, *angle_rad, *size_mm / 2.0);
                if fp.centre.distance(ob.centre)
                    > fp.half_mm.length() + ob.half_mm.length() + margin_mm
                {
                    continue;
                }
                obb_pair(&fp, corners, &ob, target, margin_mm, out);
            }
            Obstacle::Cylinder { centre, radius_mm, .. } => {
                let (d, n_out) = fp.signed_distance(*centre);
                let gap = d - radius_mm;
                if gap < margin_mm {
                    // The robot's nearest outline point, pushed away from the axis.
                    out.push(Contact {
                        target,
                        point: *centre - n_out * d,
                        normal: -n_out,
                        gap_mm: gap,
                    });
                }
            }
        }
    }
}

/// A contact between two robots: a corner of robot `a` near robot `b`'s outline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairContact {
    /// The robot whose corner it is.
    pub a: usize,
    /// The robot whose outline the corner is near.
    pub b: usize,
    /// `a`'s corner; the normal pushes `a` away from `b` (target `Robot(b)`).
    pub contact: Contact,
}

/// Every contact between two robots with a gap below `CONTACT_MARGIN_MM` plus both robots'
/// `travel_mm` (their largest point travel in the step), from the robots' current poses: for
/// each pair, the corners of each against the other's outline. Each contact comes from one
/// signed-distance call that does not depend on which robot has the lower index, so swapping
/// two robots' indices gives the same contacts with `a` and `b` swapped.
pub fn robot_pairs(world: &World, travel_mm: &[f64], grid: Option<&RobotGrid>) -> Vec<PairContact> {
    let n = world.robots.len();
    // Without a grid, no two robots within reach (the usual case: the paper's two learners
    // live in two arenas) make no footprint and no pair below: nothing to build.
    if grid.is_none() && !(0..n).any(|i| (i + 1..n).any(|j| within_reach(world, travel_mm, i, j))) {
        return Vec::new();
    }
    // Footprints made when a pair first needs one (most robots are far from every other).
    let mut fps: super::PerRobot<Option<Obb>> = smallvec::smallvec![None; n];
    for (i, f) in fps.iter_mut().enumerate() {
        // With a grid, each robot's footprint centre is looked up; without, only the pairs
        // whose reach circles come within the margin look at footprints.
        if grid.is_some() || (0..n).any(|j| j != i && within_reach(world, travel_mm, i, j)) {
            *f = Some(world.robots[i].footprint());
        }
    }
    let max_travel = travel_mm.iter().copied().fold(0.0, f64::max);
    let mut out = Vec::new();
    let mut near = Vec::new();
    for i in 0..n {
        let Some(fi) = &fps[i] else { continue };
        let others: &[usize] = match grid {
            Some(g) => {
                let reach = fi.half_mm.length() + g.max_radius_mm() + CONTACT_MARGIN_MM;
                g.near(fi.centre, reach + travel_mm[i] + max_travel, &mut near);
                &near
            }
            None => &[],
        };
        let mut pair = |j: usize| {
            if j <= i || !within_reach(world, travel_mm, i, j) {
                return;
            }
            let Some(fj) = &fps[j] else { return };
            let margin = CONTACT_MARGIN_MM + travel_mm[i] + travel_mm[j];
            if fi.centre.distance(fj.centre) > fi.half_mm.length() + fj.half_mm.length() + margin {
                return;
            }
            for (a, b, fa, fb) in [(i, j, fi, fj), (j, i, fj, fi)] {
                for c in fa.corners() {
                    let (gap, n) = fb.signed_distance(c);
                    if gap < margin {
                        let contact =
                            Contact { target: Target::Robot(b), point: c, normal: n, gap_mm: gap };
                        out.push(PairContact { a, b, contact });
                    }
                }
            }
        };
        if grid.is_some() {
            others.iter().for_each(|&j| pair(j));
        } else {
            (0..n).for_each(&mut pair);
        }
    }
    out
}

/// Whether robots `i` and `j` may come within [`robot_pairs`]' margin of each other: false
/// only where their reach circles about the rear axles (which hold the footprints) are
/// farther apart than the margin, so no corner of one can be within it of the other (always
/// true with [`World::exhaustive_contacts`], the reference path).
fn within_reach(world: &World, travel_mm: &[f64], i: usize, j: usize) -> bool {
    if world.exhaustive_contacts {
        return true;
    }
    let (a, b) = (&world.robots[i], &world.robots[j]);
    let margin = CONTACT_MARGIN_MM + travel_mm[i] + travel_mm[j];
    let reach = a.chassis.reach_mm() + b.chassis.reach_mm() + margin + 1.0;
    // NaN (a broken pose) is "may": the footprints' own tests decide.
    let d2 = a.pose.position().distance_squared(b.pose.position());
    d2.partial_cmp(&(reach * reach)) != Some(std::cmp::Ordering::Greater)
}

/// One robot in a joint solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointBody {
    pub chassis: Chassis,
    pub pose: Pose,
    /// The wheel speeds its motors give: the rims' speeds.
    pub free: WheelSpeeds,
    /// The body's own velocity at the start of the step.
    pub motion: BodyMotion,
    /// Cannot move (its step is not finite): an infinite mass.
    pub fixed: bool,
}

/// A row of the joint solve: a contact of body `a` with a wall or obstacle (`b` None) or
/// with body `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRow {
    pub a: usize,
    pub b: Option<usize>,
    pub contact: Contact,
}

/// [`solve`] for several robots whose contacts couple them: a robot-robot row constrains the
/// two bodies' relative normal speed at the point (Coulomb friction on their relative
/// tangential speed), a wall or obstacle row one body's, as in [`solve`]. The rows are swept
/// in the order of their geometry (point, then normal, then gap), never of the bodies'
/// indices, and each body's tyre rows touch only that body and its rims, so the solution
/// does not depend on how the bodies are numbered.
///
/// Each body starts from its own velocity (`motion`, masses [`BODY_WHEEL_MASS_KG`] per wheel
/// and [`ROBOT_MASS_KG`] sideways) and each rim from its motor's speed ([`WHEEL_MASS_KG`]); a
/// tyre row per wheel pulls rim and ground together, and the sideways row the axle to the
/// floor, with up to the static traction where the tyre rolled at the end of the last step
/// and at most the kinetic ([`KINETIC_OVER_STATIC`]) where it slid (docs/hardware.md, "Equal
/// grip").
pub fn solve_joint(bodies: &[JointBody], rows: &[JointRow], dt_s: f64, mu: f64) -> Vec<Solution> {
    struct Row {
        a: usize,
        b: Option<usize>,
        na: [f64; 3],
        ta: [f64; 3],
        nb: [f64; 3],
        tb: [f64; 3],
        bias: f64,
        lambda: f64,
        tau: f64,
        nn: f64,
        tt: f64,
    }
    let inv = |k: usize| {
        if bodies[k].fixed {
            [0.0; 3]
        } else {
            [1.0 / BODY_WHEEL_MASS_KG, 1.0 / BODY_WHEEL_MASS_KG, 1.0 / ROBOT_MASS_KG]
        }
    };
    let dot = |a: [f64; 3], u: [f64; 3]| a[0] * u[0] + a[1] * u[1] + a[2] * u[2];
    let eff =
        |a: [f64; 3], m: [f64; 3]| a[0] * a[0] * m[0] + a[1] * a[1] * m[1] + a[2] * a[2] * m[2];
    let neg = |a: [f64; 3]| [-a[0], -a[1], -a[2]];
    let mut sorted: Vec<&JointRow> =
        rows.iter().filter(|r| r.contact.gap_mm > -PLACED_OVERLAP_MM).collect();
    sorted.sort_by(|x, y| {
        let (p, q) = (&x.contact, &y.contact);
        p.point
            .x
            .total_cmp(&q.point.x)
            .then(p.point.y.total_cmp(&q.point.y))
            .then(p.normal.x.total_cmp(&q.normal.x))
            .then(p.normal.y.total_cmp(&q.normal.y))
            .then(p.gap_mm.total_cmp(&q.gap_mm))
    });
    let mut rows: Vec<Row> = sorted
        .into_iter()
        .map(|r| {
            let c = &r.contact;
            let ba = &bodies[r.a];
            let (na, ta) = c.rows(&ba.chassis, ba.pose);
            let (nb, tb) = match r.b {
                Some(b) => {
                    let (n, t) = c.rows(&bodies[b].chassis, bodies[b].pose);
                    (neg(n), neg(t))
                }
                None => ([0.0; 3], [0.0; 3]),
            };
            let mb = r.b.map_or([0.0; 3], inv);
            Row {
                a: r.a,
                b: r.b,
                na,
                ta,
                nb,
                tb,
                bias: -(c.gap_mm - SKIN_MM) / dt_s,
                lambda: 0.0,
                tau: 0.0,
                nn: eff(na, inv(r.a)) + eff(nb, mb),
                tt: eff(ta, inv(r.a)) + eff(tb, mb),
            }
        })
        .filter(|r| r.nn > 1e-12)
        .collect();
    let mut u: Vec<[f64; 3]> = bodies
        .iter()
        .map(|b| {
            // A tyre that rolled moved with its rim in the motor's step (the motor model
            // lumps half the robot into the rim): its ground starts at the rim's speed, the
            // sideways at rest, and the rim in the solve is the drive train alone. One that
            // slid keeps the body's own speed.
            let m = &b.motion;
            let own = |row: usize, own: f64, rolled: f64| if m.sliding[row] { own } else { rolled };
            if b.fixed {
                [0.0; 3]
            } else {
                [
                    own(0, m.left_mm_s, b.free.left_mm_s),
                    own(1, m.right_mm_s, b.free.right_mm_s),
                    own(2, m.lateral_mm_s, 0.0),
                ]
            }
        })
        .collect();
    let mut rim: Vec<[f64; 2]> =
        bodies.iter().map(|b| [b.free.left_mm_s, b.free.right_mm_s]).collect();
    let vel = |u: &[[f64; 3]], r: &Row, n: [f64; 3], nb: [f64; 3]| {
        dot(n, u[r.a]) + r.b.map_or(0.0, |b| dot(nb, u[b]))
    };
    // The tyres' bounds over the step (kg mm/s): static where the row rolled, kinetic where
    // it slid.
    let impulse = |n: f64| n * dt_s * 1000.0;
    let bound = |k: usize, row: usize| {
        let full = if row < 2 { TRACTION_LIMIT_N } else { LATERAL_GRIP_N };
        let f = if bodies[k].motion.sliding[row] { KINETIC_OVER_STATIC * full } else { full };
        impulse(f)
    };
    // The rim behind a rolling tyre: the motor's rim mass less the body's share lumped into
    // it (0.097 kg), so rim and body together are the lumped robot of the motor model; behind
    // a sliding tyre: the motor's rim mass, which the motor goes on integrating alone.
    let rim_mass = |k: usize, w: usize| {
        if bodies[k].motion.sliding[w] {
            WHEEL_MASS_KG
        } else {
            WHEEL_MASS_KG - BODY_WHEEL_MASS_KG
        }
    };
    // Accumulated tyre impulses on each body (left, right, sideways).
    let mut tyre = vec![[0.0f64; 3]; bodies.len()];
    let apply = |u: &mut [[f64; 3]], k: usize, a: [f64; 3], d: f64| {
        let m = inv(k);
        for i in 0..3 {
            u[k][i] += a[i] * d * m[i];
        }
    };
    for _ in 0..SWEEPS {
        for r in &mut rows {
            let lambda = (r.lambda + (r.bias - vel(&u, r, r.na, r.nb)) / r.nn).max(0.0);
            let d = lambda - r.lambda;
            r.lambda = lambda;
            apply(&mut u, r.a, r.na, d);
            if let Some(b) = r.b {
                apply(&mut u, b, r.nb, d);
            }
            if r.tt > 1e-12 {
                let limit = mu * r.lambda;
                let tau = (r.tau - vel(&u, r, r.ta, r.tb) / r.tt).clamp(-limit, limit);
                let d = tau - r.tau;
                r.tau = tau;
                apply(&mut u, r.a, r.ta, d);
                if let Some(b) = r.b {
                    apply(&mut u, b, r.tb, d);
                }
            }
        }
        // Each body's tyres (touch that body and its rims only).
        for k in 0..bodies.len() {
            if bodies[k].fixed {
                continue;
            }
            for w in 0..2 {
                let lim = bound(k, w);
                let m_rim = rim_mass(k, w);
                let eff = 1.0 / (1.0 / BODY_WHEEL_MASS_KG + 1.0 / m_rim);
                let p = (tyre[k][w] + eff * (rim[k][w] - u[k][w])).clamp(-lim, lim);
                let d = p - tyre[k][w];
                tyre[k][w] = p;
                u[k][w] += d / BODY_WHEEL_MASS_KG;
                rim[k][w] -= d / m_rim;
            }
            let lim = bound(k, 2);
            let s = (tyre[k][2] - u[k][2] * ROBOT_MASS_KG).clamp(-lim, lim);
            u[k][2] += (s - tyre[k][2]) / ROBOT_MASS_KG;
            tyre[k][2] = s;
        }
    }
    let mut pushed = vec![false; bodies.len()];
    for r in &rows {
        if r.lambda > 0.0 {
            pushed[r.a] = true;
            if let Some(b) = r.b {
                pushed[b] = true;
            }
        }
    }
    (0..bodies.len())
        .map(|k| {
            let rims = WheelSpeeds::new(rim[k][0], rim[k][1]);
            let free = [bodies[k].free.left_mm_s, bodies[k].free.right_mm_s];
            // A row slid if its impulse reached its bound, or (a wheel) if the motor's rim,
            // lumped with half the robot, cannot follow the rim's solved speed within the
            // static traction (the motor's `apply_ground_speed` will let it slip).
            let slid = |row: usize| {
                !bodies[k].fixed
                    && (tyre[k][row].abs() >= bound(k, row) * (1.0 - 1e-12)
                        || (row < 2
                            && WHEEL_MASS_KG * (rim[k][row] - free[row]).abs()
                                > impulse(TRACTION_LIMIT_N) * (1.0 + 1e-12)))
            };
            Solution {
                speeds: WheelSpeeds::new(u[k][0], u[k][1]),
                lateral_mm_s: u[k][2],
                constrained: pushed[k] || rims != bodies[k].free,
                rims,
                sliding: [slid(0), slid(1), slid(2)],
            }
        })
        .collect()
}

/// A point of the robot against a point of the target, both ways: the robot's corners
/// against the target's outline, and the target's corners against the robot's.
fn obb_pair(
    fp: &Obb,
    corners: &[DVec2; 4],
    other: &Obb,
    target: Target,
    margin_mm: f64,
    out: &mut Vec<Contact>,
) {
    for c in corners {
        let (gap, n) = other.signed_distance(*c);
        if gap < margin_mm {
            out.push(Contact { target, point: *c, normal: n, gap_mm: gap });
        }
    }
    for c in other.corners() {
        point_against_robot(fp, c, target, margin_mm, out);
    }
}

/// A corner `p` of something else against the robot's outline.
fn point_against_robot(fp: &Obb, p: DVec2, target: Target, margin_mm: f64, out: &mut Vec<Contact>) {
    let (gap, n_out) = fp.signed_distance(p);
    if gap < margin_mm {
        out.push(Contact { target, point: p - n_out * gap, normal: -n_out, gap_mm: gap });
    }
}

/// The robot's corners against an arena's wall (from inside), and a polygon's vertices
/// against the robot (a concave corner of the wall poking at its side).
fn arena_contacts(
    shape: &ArenaShape,
    target: Target,
    fp: &Obb,
    corners: &[DVec2; 4],
    margin_mm: f64,
    out: &mut Vec<Contact>,
) {
    match shape {
        ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => {
            for c in corners {
                // f = (x/a)^2 + (y/b)^2 - 1 < 0 inside. Near the wall its first-order distance
                // -f / |grad f| is within gap^2 / (radius of curvature) of the exact one (the
                // exact containment test still guards every step).
                let d = *c - *centre;
                let (a2, b2) = (semi_x_mm * semi_x_mm, semi_y_mm * semi_y_mm);
                let f = d.x * d.x / a2 + d.y * d.y / b2 - 1.0;
                let grad = DVec2::new(2.0 * d.x / a2, 2.0 * d.y / b2);
                let g = grad.length();
                if g < 1e-12 {
                    continue;
                }
                let gap = -f / g;
                if gap < margin_mm {
                    out.push(Contact { target, point: *c, normal: -grad / g, gap_mm: gap });
                }
            }
        }
        ArenaShape::Rect { centre, size_mm } => {
            let v = Obb::new(*centre, 0.0, *size_mm / 2.0).corners();
            polygon_contacts(&v, target, fp, corners, margin_mm, out);
        }
        ArenaShape::Polygon { vertices } => {
            polygon_contacts(vertices, target, fp, corners, margin_mm, out);
        }
    }
}

fn polygon_contacts(
    v: &[DVec2],
    target: Target,
    fp: &Obb,
    corners: &[DVec2; 4],
    margin_mm: f64,
    out: &mut Vec<Contact>,
) {
    let n = v.len();
    if n < 3 {
        return;
    }
    // Twice the signed area: positive for counter-clockwise vertices, whose inside is on the
    // left of each edge.
    let area2: f64 = (0..n).map(|i| v[i].perp_dot(v[(i + 1) % n])).sum();
    let side = if area2 >= 0.0 { 1.0 } else { -1.0 };
    for i in 0..n {
        let (a, b) = (v[i], v[(i + 1) % n]);
        let e = b - a;
        let len2 = e.length_squared();
        if len2 < 1e-12 {
            continue;
        }
        let inward = e.perp().normalize() * side;
        for c in corners {
            let s = (*c - a).dot(e) / len2;
            if !(0.0..=1.0).contains(&s) {
                continue; // the vertices are handled below
            }
            let gap = (*c - a).dot(inward);
            if gap < margin_mm && gap > -margin_mm - PLACED_OVERLAP_MM {
                out.push(Contact { target, point: *c, normal: inward, gap_mm: gap });
            }
        }
        point_against_robot(fp, a, target, margin_mm, out);
    }
}
