//! The replay of a run, for the self-contained HTML page ([`super::html`]).
//!
//! A [`ReplayRecorder`] follows a whole simulation from outside, as the wave recorder follows
//! poses for a VCD: call [`ReplayRecorder::observe`] after every quantum (it reads through
//! shared references only, so it changes nothing). It keeps one [`Frame`] every
//! [`FRAME_PERIOD_T`] of robot time (10 Hz), at the first quantum end at or after each frame
//! time; at quantum ends in between it only watches the sonar, so every set's latched range
//! is caught. What a frame holds, per robot:
//!
//! | field | what | from |
//! |---|---|---|
//! | `x_mm`, `y_mm`, `heading_deg` | pose of the rear-axle centre, to 0.1 mm and 0.1 degree | `World::robots[i].pose` |
//! | `sonar` | each set's latched reading: range to 0.1 mm, `TimeOut`, or `None` yet | learner: the sonar controller's pings; Dwarf: its pairs' last cycle |
//! | `motors` | left, right: drive mode (register encoding 0 coast, 1 forward, 2 reverse, 3 brake) and PWM level (duty = level / `pwm_steps`) | the motor channels |
//! | `prob` | the learner's 5 x 9 table as in RAM (`prob`) | [`read_tables`] |
//! | `fitness_pct` | fitness of that table, to 0.001 % | [`ProbTables::fitness`] (the experiment's) |
//!
//! Sizes are bounded: at most [`MAX_FRAMES`] frames (one hour of robot time at 10 Hz). A
//! replay is a pure function of the simulation: no host time, no host data.

use crate::experiment::fitness::{read_tables, ProbTables, ACTIONS, CASES, IDEAL};
use crate::sim::{Machine, Sim, SimRobot};
use crate::time::{Tstates, CPU_CLOCK_HZ};
use crate::world::ArenaShape;
use crate::world::Obstacle;
use robo80_peripherals::motor::{DriveMode, MotorChannel};
use robo80_peripherals::sonar::{PingRecord, SonarSet};
use serde::ser::{SerializeSeq, Serializer};
use serde::Serialize;

/// Frames per second of robot time.
pub const FRAME_HZ: u64 = 10;
/// Robot time between frames: 0.1 s = 800,000 T = 250 quanta exactly.
pub const FRAME_PERIOD_T: u64 = CPU_CLOCK_HZ / FRAME_HZ;
/// The most frames a replay holds: one hour of robot time at [`FRAME_HZ`] (and the first).
pub const MAX_FRAMES: usize = 36_001;
/// The page's data format (checked by the page).
pub const FORMAT: &str = "robo80-replay-1";

/// What a sonar set latched last.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Latch {
    /// No ping has ended yet.
    None,
    /// The last ping found nothing within the time-out.
    TimeOut,
    /// An echo at this range (mm, to 0.1 mm).
    Echo(f64),
}

impl Serialize for Latch {
    /// As one number: the range (>= 0), -1 for a time-out, -2 for nothing yet.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Latch::None => s.serialize_i8(-2),
            Latch::TimeOut => s.serialize_i8(-1),
            Latch::Echo(mm) => s.serialize_f64(*mm),
        }
    }
}

/// One motor channel at a frame: mode in the register's encoding and the PWM level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Motor {
    /// 0 coast, 1 forward, 2 reverse, 3 brake (the learner's MODE field).
    pub mode: u8,
    /// PWM level: duty = level / the robot's `pwm_steps`.
    pub level: u8,
}

impl Motor {
    fn of(c: &MotorChannel) -> Motor {
        let (mode, level) = c.mode();
        let mode = match mode {
            DriveMode::Coast => 0,
            DriveMode::Forward => 1,
            DriveMode::Reverse => 2,
            DriveMode::Brake => 3,
        };
        Motor { mode, level }
    }
}

/// One robot at one frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobotFrame {
    pub x_mm: f64,
    pub y_mm: f64,
    pub heading_deg: f64,
    /// One reading per sonar set, in the robot's transducer order.
    pub sonar: Vec<Latch>,
    /// Left, right.
    pub motors: [Motor; 2],
    /// The 5 x 9 table, case-major (learning robots whose ROM has `prob`; empty otherwise).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub prob: Vec<i16>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fitness_pct: Option<f64>,
}

/// Every robot at one time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frame {
    /// Robot time, T-states from power-on.
    pub t: u64,
    pub robots: Vec<RobotFrame>,
}

/// A sonar set's place on a robot, for drawing its beam.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SetInfo {
    pub name: &'static str,
    /// Body frame (x forward from the rear axle, y left), mm.
    pub x_mm: f64,
    pub y_mm: f64,
    /// Axis off the heading, degrees (CCW).
    pub angle_deg: f64,
    /// Full -6 dB beam width, degrees.
    pub beam_deg: f64,
}

/// What does not change during a run, per robot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobotInfo {
    pub name: String,
    /// `learning` or `dwarf`.
    pub kind: &'static str,
    pub arena: usize,
    /// Footprint from the rear axle along the body x axis, and its width (mm).
    pub back_x_mm: f64,
    pub front_x_mm: f64,
    pub width_mm: f64,
    pub sets: Vec<SetInfo>,
    /// The range a time-out stands for (mm): drawn as the dashed beam's length.
    pub max_range_mm: f64,
    /// PWM levels of a motor channel (duty = level / steps).
    pub pwm_steps: u8,
    /// `PROB_TOTAL` when the robot has tables.
    pub prob_total: Option<i64>,
}

/// An arena or obstacle outline, in world mm (y up).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum Outline {
    Ellipse { cx: f64, cy: f64, rx: f64, ry: f64 },
    Rect { cx: f64, cy: f64, w: f64, h: f64, angle_deg: f64 },
    Polygon { points: Vec<[f64; 2]> },
    Circle { cx: f64, cy: f64, r: f64 },
}

impl Outline {
    fn of_arena(a: &ArenaShape) -> Outline {
        match a {
            ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => {
                Outline::Ellipse { cx: centre.x, cy: centre.y, rx: *semi_x_mm, ry: *semi_y_mm }
            }
            ArenaShape::Rect { centre, size_mm } => Outline::Rect {
                cx: centre.x,
                cy: centre.y,
                w: size_mm.x,
                h: size_mm.y,
                angle_deg: 0.0,
            },
            ArenaShape::Polygon { vertices } => {
                Outline::Polygon { points: vertices.iter().map(|v| [v.x, v.y]).collect() }
            }
        }
    }

    fn of_obstacle(o: &Obstacle) -> Outline {
        match o {
            Obstacle::Cylinder { centre, radius_mm, .. } => {
                Outline::Circle { cx: centre.x, cy: centre.y, r: *radius_mm }
            }
            Obstacle::Box { centre, size_mm, angle_rad, .. } => Outline::Rect {
                cx: centre.x,
                cy: centre.y,
                w: size_mm.x,
                h: size_mm.y,
                angle_deg: angle_rad.to_degrees(),
            },
        }
    }

    /// The outline's bounding box (x0, y0, x1, y1), mm.
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        match self {
            Outline::Ellipse { cx, cy, rx, ry } => (cx - rx, cy - ry, cx + rx, cy + ry),
            Outline::Circle { cx, cy, r } => (cx - r, cy - r, cx + r, cy + r),
            Outline::Rect { cx, cy, w, h, angle_deg } => {
                let (s, c) = angle_deg.to_radians().sin_cos();
                let ex = (w * c).abs() / 2.0 + (h * s).abs() / 2.0;
                let ey = (w * s).abs() / 2.0 + (h * c).abs() / 2.0;
                (cx - ex, cy - ey, cx + ex, cy + ey)
            }
            Outline::Polygon { points } => {
                points.iter().fold((f64::MAX, f64::MAX, f64::MIN, f64::MIN), |(a, b, c, d), p| {
                    (a.min(p[0]), b.min(p[1]), c.max(p[0]), d.max(p[1]))
                })
            }
        }
    }
}

/// A whole replay: the page's data.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Replay {
    pub format: &'static str,
    pub title: String,
    pub seed: u64,
    pub frame_hz: u64,
    /// T-states per second (frames carry T-states).
    pub clock_hz: u64,
    pub arenas: Vec<Outline>,
    pub obstacles: Vec<Outline>,
    pub robots: Vec<RobotInfo>,
    /// The ideal table fitness is measured against (outlined on the heat maps).
    pub ideal: [[f64; ACTIONS]; CASES],
    #[serde(serialize_with = "frames_compact")]
    pub frames: Vec<Frame>,
}

/// Frames as arrays, not objects: `[t, [[x, y, heading, [sonar...], [lmode, llevel, rmode,
/// rlevel], [prob...]?, fitness?], ...]]` keeps a 300 s run near a megabyte.
fn frames_compact<S: Serializer>(frames: &[Frame], s: S) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct Row<'a>(u64, Vec<RobotRow<'a>>);
    struct RobotRow<'a>(&'a RobotFrame);
    impl Serialize for RobotRow<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let f = self.0;
            let mut seq = s.serialize_seq(None)?;
            seq.serialize_element(&f.x_mm)?;
            seq.serialize_element(&f.y_mm)?;
            seq.serialize_element(&f.heading_deg)?;
            seq.serialize_element(&f.sonar)?;
            let m = &f.motors;
            seq.serialize_element(&[m[0].mode, m[0].level, m[1].mode, m[1].level])?;
            if let Some(fit) = f.fitness_pct {
                seq.serialize_element(&f.prob)?;
                seq.serialize_element(&fit)?;
            }
            seq.end()
        }
    }
    let mut seq = s.serialize_seq(Some(frames.len()))?;
    for f in frames {
        seq.serialize_element(&Row(f.t, f.robots.iter().map(RobotRow).collect()))?;
    }
    seq.end()
}

/// Rounds to `1 / scale` (e.g. 10.0: to 0.1): what the page shows, and no more digits.
pub fn quantize(v: f64, scale: f64) -> f64 {
    (v * scale).round() / scale
}

fn set_name(s: SonarSet) -> &'static str {
    match s {
        SonarSet::Forward => "forward",
        SonarSet::FrontLeft => "front-left",
        SonarSet::FrontRight => "front-right",
    }
}

/// Why a replay cannot be recorded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReplayError {
    #[error(
        "a replay holds at most {max} frames ({hz} per second of robot time: {s} s); this run \
         needs {frames}: shorten --seconds",
        max = MAX_FRAMES,
        hz = FRAME_HZ,
        s = (MAX_FRAMES - 1) as u64 / FRAME_HZ
    )]
    TooLong { frames: u64 },
}

/// The number of frames a run from `from` to `until` gives (the first at `from`).
pub fn frame_count(from: Tstates, until: Tstates) -> u64 {
    until.0.saturating_sub(from.0) / FRAME_PERIOD_T + 1
}

/// Records a [`Replay`] of a simulation, frame by frame.
pub struct ReplayRecorder {
    replay: Replay,
    next_frame_t: u64,
    /// Per robot, per set: the latest ping that ended (learning robots).
    latched: Vec<Vec<Option<PingRecord>>>,
}

impl ReplayRecorder {
    /// A recorder of `sim` from its present time to `until`; the first frame is taken now.
    pub fn new(sim: &Sim, title: &str, until: Tstates) -> Result<Self, ReplayError> {
        let frames = frame_count(sim.now, until);
        if frames > MAX_FRAMES as u64 {
            return Err(ReplayError::TooLong { frames });
        }
        let robots =
            sim.robots.iter().enumerate().map(|(i, r)| robot_info(sim, i, r)).collect::<Vec<_>>();
        let replay = Replay {
            format: FORMAT,
            title: title.to_string(),
            seed: sim.seed,
            frame_hz: FRAME_HZ,
            clock_hz: CPU_CLOCK_HZ,
            arenas: sim.world.arenas.iter().map(|a| Outline::of_arena(&a.shape)).collect(),
            obstacles: sim.world.obstacles.iter().map(Outline::of_obstacle).collect(),
            robots,
            ideal: IDEAL,
            frames: Vec::with_capacity(frames as usize),
        };
        let latched = sim.robots.iter().map(|r| vec![None; r.transducers.len()]).collect();
        let mut rec = ReplayRecorder { replay, next_frame_t: sim.now.0, latched };
        rec.observe(sim);
        Ok(rec)
    }

    /// Call after every quantum: watches the sonar, and takes a frame when one is due.
    pub fn observe(&mut self, sim: &Sim) {
        for (i, r) in sim.robots.iter().enumerate() {
            if let Machine::Learning(m) = &r.machine {
                let sets = sets_of(r);
                for p in [m.hw.sonar.last_ping(), m.hw.sonar.active_ping()].into_iter().flatten() {
                    // A ping is latched from its DONE T-state on (the device catches up lazily).
                    if p.done_t > sim.now {
                        continue;
                    }
                    if let Some(k) = sets.iter().position(|&s| s == p.set) {
                        let slot = &mut self.latched[i][k];
                        if slot.as_ref().is_none_or(|l| l.start_t < p.start_t) {
                            *slot = Some(p.clone());
                        }
                    }
                }
            }
        }
        if sim.now.0 >= self.next_frame_t && self.replay.frames.len() < MAX_FRAMES {
            let frame = self.frame(sim);
            self.replay.frames.push(frame);
            self.next_frame_t += FRAME_PERIOD_T;
        }
    }

    fn frame(&self, sim: &Sim) -> Frame {
        let robots = sim
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let pose = sim.world.robots[i].pose;
                let (sonar, motors) = match &r.machine {
                    Machine::Learning(m) => (
                        {
                            let fe = m.hw.sonar.front_end();
                            self.latched[i]
                                .iter()
                                .map(|p| match p {
                                    None => Latch::None,
                                    Some(p) if p.timed_out => Latch::TimeOut,
                                    Some(p) => Latch::Echo(quantize(
                                        fe.ticks_to_mm(u32::from(p.count)),
                                        10.0,
                                    )),
                                })
                                .collect()
                        },
                        [0, 1].map(|k| {
                            m.hw.motors.channel(k).map_or(Motor { mode: 0, level: 0 }, Motor::of)
                        }),
                    ),
                    Machine::Dwarf(d) => (
                        d.sonar
                            .ranges_mm()
                            .iter()
                            .map(|r| match r {
                                // Before the first latch and after a time-out alike: nothing in range.
                                None => Latch::TimeOut,
                                Some(mm) => Latch::Echo(quantize(*mm, 10.0)),
                            })
                            .collect(),
                        [Motor::of(d.left.channel()), Motor::of(d.right.channel())],
                    ),
                };
                let tables = self.replay.robots[i].prob_total.and_then(|_| read_tables(r).ok());
                RobotFrame {
                    x_mm: quantize(pose.x_mm, 10.0),
                    y_mm: quantize(pose.y_mm, 10.0),
                    heading_deg: quantize(pose.heading_wrapped().to_degrees(), 10.0),
                    sonar,
                    motors,
                    fitness_pct: tables.as_ref().map(|t| quantize(t.fitness(), 1000.0)),
                    prob: tables.map(|t| flatten(&t)).unwrap_or_default(),
                }
            })
            .collect();
        Frame { t: sim.now.0, robots }
    }

    /// The replay so far.
    pub fn replay(&self) -> &Replay {
        &self.replay
    }

    /// The replay recorded.
    pub fn finish(self) -> Replay {
        self.replay
    }
}

fn flatten(t: &ProbTables) -> Vec<i16> {
    let mut v = Vec::with_capacity(CASES * ACTIONS);
    for row in &t.prob {
        v.extend_from_slice(row);
    }
    v
}

/// The robot's sonar sets, in its transducers' order.
fn sets_of(r: &SimRobot) -> &'static [SonarSet] {
    crate::board::Board::sonar_sets(&r.machine)
}

fn robot_info(sim: &Sim, i: usize, r: &SimRobot) -> RobotInfo {
    let body = &sim.world.robots[i];
    let sets = sets_of(r)
        .iter()
        .zip(&r.transducers)
        .map(|(s, t)| SetInfo {
            name: set_name(*s),
            x_mm: t.position_mm.x,
            y_mm: t.position_mm.y,
            angle_deg: t.angle_rad.to_degrees(),
            beam_deg: t.beam_width_deg,
        })
        .collect();
    let (kind, max_range_mm, pwm_steps) = match &r.machine {
        Machine::Learning(m) => {
            let fe = m.hw.sonar.front_end();
            let steps = m.hw.motors.channel(0).map_or(15, |c| c.pwm().steps);
            ("learning", fe.ticks_to_mm(fe.timeout_ticks), steps)
        }
        Machine::Dwarf(d) => {
            let fe = robo80_peripherals::dwarf::DWARF_FRONT_END;
            ("dwarf", fe.ticks_to_mm(fe.timeout_ticks), d.left.channel().pwm().steps)
        }
    };
    RobotInfo {
        name: r.name.clone(),
        kind,
        arena: body.arena,
        back_x_mm: body.chassis.back_x_mm,
        front_x_mm: body.chassis.front_x_mm,
        width_mm: body.chassis.width_mm,
        sets,
        max_range_mm,
        pwm_steps,
        prob_total: read_tables(r).ok().map(|t| t.total),
    }
}
