//! Scenario files: the arenas, obstacles and robots of a run, its seed and its length, in
//! TOML. The paper's set-up is embedded as the default ([`Scenario::paper`], from
//! `emu/scenarios/paper.toml`).
//!
//! ```toml
//! seed = 1998            # the run is a pure function of the scenario and this seed
//! duration_s = 300.0
//!
//! [[arena]]              # index 0; shape = "ellipse" | "rect" | "polygon"
//! shape = "ellipse"
//! x_mm = -1000.0         # centre (polygon: offset added to every vertex)
//! y_mm = 0.0
//! semi_x_mm = 900.0      # ellipse: semi-axes along x and y
//! semi_y_mm = 650.0
//! wall_height_mm = 120.0 # optional, 120 by default
//! material = "painted"   # optional: the sonar's view of the wall, "smooth" | "painted"
//!                        # | "rough" | "fabric" (default "painted", see docs/hardware.md)
//! # rect:    size_x_mm, size_y_mm
//! # polygon: vertices_mm = [[x, y], [x, y], [x, y], ...]
//!
//! [[obstacle]]           # optional; shape = "box" | "cylinder", world coordinates
//! shape = "cylinder"
//! x_mm = -900.0
//! y_mm = 200.0
//! radius_mm = 40.0       # box: size_x_mm, size_y_mm, angle_deg (optional)
//! height_mm = 120.0      # optional, 120 by default
//! material = "painted"   # optional, as for arenas
//!
//! [[robot]]
//! kind = "learning"      # "learning" | "dwarf"
//! rom = "builtin:learner" # "builtin:<name>" (see `firmware`) or a file path (relative
//!                        # to this file); default "builtin:learner", Dwarfs "builtin:paper"
//! mode = 0               # mode switches, 0 to 15 (optional, 0)
//! x_mm = -1000.0         # rear-axle centre, world coordinates
//! y_mm = 0.0
//! heading_deg = 0.0      # counter-clockwise from +x
//! ir_channel = 0         # learning robots: 0 to 4 (220, 265, 310, 355, 400 kHz), unique
//! arena = 0              # the arena it lives in
//! # Dwarfs only, optional (drawn from the seed when absent, docs/hardware.md):
//! # phase_t = 0          # T-states from the start to its first ping, 0 to 199,979
//! # crystal_ppm = 0.0    # its crystal's frequency error, -100 to 100 ppm
//!
//! [infrared]             # optional: the bursty loss process of every link
//! packet_loss = 0.10     # share of 230-bit packets lost to bursts (default: 0.10)
//! mean_burst_bits = 120  # mean fade length in bit periods (default 120 = 100 ms)
//! error_in_bad = 0.5     # bit error probability during a fade (default 0.5)
//! ```
//!
//! Errors name the file, line and column, show the line and say what was expected, both for
//! TOML syntax and types and for the checks made here (shapes, ranges, robots that do not
//! fit their arena or overlap, duplicate channels).

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::DVec2;
use serde::Deserialize;
use toml::Spanned;

use crate::firmware::{self, BuiltinKind};
use crate::world::geometry::polygon_self_intersects;
use crate::world::loss::PAPER_PACKET_BITS;
use crate::world::{
    Arena, ArenaShape, Chassis, GilbertElliott, Material, Materials, Obstacle, Pose, World,
};
use robo80_peripherals::dwarf::{MAX_CRYSTAL_PPB, MAX_PHASE_T};

/// The paper's set-up, as shipped.
pub const PAPER_TOML: &str = include_str!("../scenarios/paper.toml");
/// The name errors in the embedded file would carry.
pub const PAPER_NAME: &str = "builtin:paper.toml";

/// Infrared channels: 0 to 4 (220 to 400 kHz in 45 kHz steps).
pub const IR_CHANNELS: u8 = 5;
/// Default wall and obstacle height (mm): the paper's wall.
pub const DEFAULT_HEIGHT_MM: f64 = 120.0;

/// Every coordinate and length in a scenario lies within this (mm): 1 km, far beyond any
/// arena on a classroom floor, far below where f64 geometry loses millimetres.
pub const MAX_COORD_MM: f64 = 1.0e6;
/// The longest run a scenario may ask for (robot seconds): about 11.6 days.
pub const MAX_DURATION_S: f64 = 1.0e6;
/// Vertices a polygon arena may have (the crossing check is quadratic in them).
pub const MAX_POLYGON_VERTICES: usize = 1000;
/// Smallest area of an arena (mm^2): one robot footprint, 140 x 130 mm.
pub const MIN_ARENA_AREA_MM2: f64 = 140.0 * 130.0;

fn length_ok(v: f64) -> bool {
    v.is_finite() && v > 0.0 && v <= MAX_COORD_MM
}

fn point_ok(p: DVec2) -> bool {
    p.x.abs() <= MAX_COORD_MM && p.y.abs() <= MAX_COORD_MM
}

/// What is wrong with an arena, if anything: the one set of rules for the scenario loader,
/// the builder and snapshots.
pub fn arena_problem(a: &Arena) -> Option<String> {
    if !length_ok(a.wall_height_mm) {
        return Some(format!(
            "wall height {} mm: expected a positive length up to {MAX_COORD_MM} mm",
            a.wall_height_mm
        ));
    }
    let area_mm2 = match &a.shape {
        ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => {
            if !point_ok(*centre) {
                return Some(format!("centre outside +/- {MAX_COORD_MM} mm"));
            }
            if !(length_ok(*semi_x_mm) && length_ok(*semi_y_mm)) {
                return Some(format!("semi-axes {semi_x_mm} x {semi_y_mm} mm: expected positive lengths up to {MAX_COORD_MM} mm"));
            }
            std::f64::consts::PI * semi_x_mm * semi_y_mm
        }
        ArenaShape::Rect { centre, size_mm } => {
            if !point_ok(*centre) {
                return Some(format!("centre outside +/- {MAX_COORD_MM} mm"));
            }
            if !(length_ok(size_mm.x) && length_ok(size_mm.y)) {
                return Some(format!(
                    "size {} x {} mm: expected positive lengths up to {MAX_COORD_MM} mm",
                    size_mm.x, size_mm.y
                ));
            }
            size_mm.x * size_mm.y
        }
        ArenaShape::Polygon { vertices } => {
            if vertices.len() < 3 || vertices.len() > MAX_POLYGON_VERTICES {
                return Some(format!(
                    "{} vertices: a polygon needs 3 to {MAX_POLYGON_VERTICES}",
                    vertices.len()
                ));
            }
            if let Some(i) = vertices.iter().position(|p| !point_ok(*p)) {
                return Some(format!("vertex {i} lies outside +/- {MAX_COORD_MM} mm"));
            }
            if polygon_self_intersects(vertices) {
                return Some(
                    "the polygon's edges cross each other: expected a simple polygon".into(),
                );
            }
            polygon_area_mm2(vertices)
        }
    };
    (area_mm2 < MIN_ARENA_AREA_MM2).then(|| {
        format!("an area of {area_mm2:.0} mm^2 (zero-area or collinear outline) cannot hold a robot of 140 x 130 mm")
    })
}

/// The area enclosed by a simple polygon (shoelace formula), either winding.
pub fn polygon_area_mm2(vertices: &[DVec2]) -> f64 {
    let n = vertices.len();
    let twice: f64 = (0..n).map(|i| vertices[i].perp_dot(vertices[(i + 1) % n])).sum();
    twice.abs() / 2.0
}

/// What is wrong with an obstacle, if anything (see [`arena_problem`]).
pub fn obstacle_problem(o: &Obstacle) -> Option<String> {
    match o {
        Obstacle::Box { centre, size_mm, angle_rad, height_mm } => {
            if !point_ok(*centre) {
                return Some(format!("centre outside +/- {MAX_COORD_MM} mm"));
            }
            if !(length_ok(size_mm.x) && length_ok(size_mm.y) && length_ok(*height_mm)) {
                return Some("a box needs positive sizes and height up to 1e6 mm".into());
            }
            if !(angle_rad.is_finite() && angle_rad.abs() <= 1e6) {
                return Some("the angle must be a finite number".into());
            }
        }
        Obstacle::Cylinder { centre, radius_mm, height_mm } => {
            if !point_ok(*centre) {
                return Some(format!("centre outside +/- {MAX_COORD_MM} mm"));
            }
            if !(length_ok(*radius_mm) && length_ok(*height_mm)) {
                return Some("a cylinder needs a positive radius and height up to 1e6 mm".into());
            }
        }
    }
    None
}

/// A loaded, checked scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Where it came from (a path, or [`PAPER_NAME`]).
    pub name: String,
    pub seed: u64,
    pub duration_s: f64,
    pub arenas: Vec<Arena>,
    pub obstacles: Vec<Obstacle>,
    pub robots: Vec<RobotSpec>,
    /// What the walls and obstacles are made of (the sonar's view of them).
    pub materials: Materials,
    /// The loss process each infrared link starts from (in its Good state).
    pub ir_loss: GilbertElliott,
}

/// Which machine a robot is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RobotKind {
    /// The learning robot: Z80, three sonar sets, infrared modem.
    Learning,
    /// A Seven Dwarf: EEPROM look-up table, two sonar pairs, no CPU, no infrared.
    Dwarf,
}

impl RobotKind {
    pub fn chassis(self) -> Chassis {
        match self {
            RobotKind::Learning => Chassis::LEARNING,
            RobotKind::Dwarf => Chassis::DWARF,
        }
    }
}

/// Where a robot's program comes from.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum RomSource {
    /// `builtin:<name>`: shipped with robo80 ([`crate::firmware::builtin`]; checked on load).
    Builtin(String),
    /// A file; relative paths are resolved against the scenario file's folder on load.
    File(PathBuf),
}

/// One robot of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    pub kind: RobotKind,
    pub rom: RomSource,
    /// Mode switches, 0 to 15.
    pub mode: u8,
    pub pose: Pose,
    /// Learning robots: 0 to 4. Dwarfs: none.
    pub ir_channel: Option<u8>,
    /// A Dwarf's power-on phase, T-states from the start to its first ping (0 to
    /// [`robo80_peripherals::dwarf::MAX_PHASE_T`]); none: drawn from the seed.
    pub phase_t: Option<u64>,
    /// A Dwarf's crystal error in parts per billion (the file's `crystal_ppm` x 1000, within
    /// +/-100 ppm); none: drawn from the seed.
    pub crystal_ppb: Option<i64>,
    pub arena: usize,
    /// Line of its `[[robot]]` header in the file (for messages).
    pub line: usize,
}

/// A scenario that could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{file}: cannot read the scenario: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{0}")]
    Invalid(Box<Located>),
}

impl ScenarioError {
    /// The location of a content error (None for I/O errors).
    pub fn located(&self) -> Option<&Located> {
        match self {
            ScenarioError::Invalid(l) => Some(l),
            ScenarioError::Io { .. } => None,
        }
    }
}

/// An error at a place in a file: 1-based line and column (in characters).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Located {
    pub file: String,
    pub line: usize,
    pub column: usize,
    /// The offending line, without its line break (a window of a very long line).
    pub source_line: String,
    /// Where the caret goes under `source_line` (1-based; `column` unless the line is clipped).
    pub caret_column: usize,
    /// Characters to underline from `column` (at least 1).
    pub width: usize,
    pub message: String,
}

impl fmt::Display for Located {
    /// ```text
    /// paper.toml:12:8: mode 16 is out of range: expected 0 to 15
    ///    |
    /// 12 | mode = 16
    ///    |        ^^
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let num = self.line.to_string();
        let pad = " ".repeat(num.len());
        writeln!(f, "{}:{}:{}: {}", self.file, self.line, self.column, self.message)?;
        writeln!(f, "{pad} |")?;
        writeln!(f, "{num} | {}", self.source_line)?;
        write!(f, "{pad} | {}{}", " ".repeat(self.caret_column - 1), "^".repeat(self.width.max(1)))
    }
}

/// The most characters of a source line an error shows.
const MAX_SHOWN_CHARS: usize = 160;

/// Turns byte spans of one text into located errors.
struct Locator<'a> {
    file: &'a str,
    text: &'a str,
}

impl Locator<'_> {
    fn at(&self, span: Range<usize>, message: impl Into<String>) -> ScenarioError {
        let start = span.start.min(self.text.len());
        let line_start = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = self.text[start..].find('\n').map_or(self.text.len(), |i| start + i);
        let full_line = self.text[line_start..line_end].trim_end_matches('\r');
        let column = self.text[line_start..start].chars().count() + 1;
        let mut caret_column = column;
        let end = span.end.clamp(start, line_end);
        let mut width = self.text[start..end].chars().count().max(1);
        // A huge line (a 7 MB one-line file) is shown as a window around the error.
        let source_line = if full_line.chars().count() > MAX_SHOWN_CHARS {
            let skip = column.saturating_sub(MAX_SHOWN_CHARS / 2);
            let shown: String = full_line.chars().skip(skip).take(MAX_SHOWN_CHARS).collect();
            caret_column -= skip;
            width = width.min(MAX_SHOWN_CHARS + 1 - caret_column);
            let pre = if skip > 0 { "..." } else { "" };
            caret_column += pre.len();
            format!("{pre}{shown}...")
        } else {
            full_line.to_string()
        };
        ScenarioError::Invalid(Box::new(Located {
            file: self.file.to_string(),
            line: self.text[..start].matches('\n').count() + 1,
            column,
            caret_column,
            source_line,
            width,
            message: message.into(),
        }))
    }

    fn line_of(&self, span: &Range<usize>) -> usize {
        self.text[..span.start.min(self.text.len())].matches('\n').count() + 1
    }
}

// ---- the file as written ------------------------------------------------------------------

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    seed: Spanned<u64>,
    duration_s: Spanned<f64>,
    #[serde(default)]
    arena: Vec<Spanned<RawArena>>,
    #[serde(default)]
    obstacle: Vec<Spanned<RawObstacle>>,
    #[serde(default)]
    robot: Vec<Spanned<RawRobot>>,
    infrared: Option<Spanned<RawInfrared>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInfrared {
    packet_loss: Option<Spanned<f64>>,
    mean_burst_bits: Option<Spanned<f64>>,
    error_in_bad: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArena {
    shape: Spanned<String>,
    #[serde(default)]
    x_mm: f64,
    #[serde(default)]
    y_mm: f64,
    semi_x_mm: Option<Spanned<f64>>,
    semi_y_mm: Option<Spanned<f64>>,
    size_x_mm: Option<Spanned<f64>>,
    size_y_mm: Option<Spanned<f64>>,
    vertices_mm: Option<Spanned<Vec<Spanned<Vec<f64>>>>>,
    wall_height_mm: Option<Spanned<f64>>,
    material: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    shape: Spanned<String>,
    x_mm: f64,
    y_mm: f64,
    size_x_mm: Option<Spanned<f64>>,
    size_y_mm: Option<Spanned<f64>>,
    angle_deg: Option<Spanned<f64>>,
    radius_mm: Option<Spanned<f64>>,
    height_mm: Option<Spanned<f64>>,
    material: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    kind: Spanned<RobotKind>,
    rom: Option<Spanned<String>>,
    mode: Option<Spanned<i64>>,
    x_mm: Spanned<f64>,
    y_mm: Spanned<f64>,
    heading_deg: Spanned<f64>,
    ir_channel: Option<Spanned<i64>>,
    arena: Spanned<i64>,
    phase_t: Option<Spanned<i64>>,
    crystal_ppm: Option<Spanned<f64>>,
}

// ---- checks -------------------------------------------------------------------------------

impl Locator<'_> {
    /// A required, positive, finite length.
    fn positive(
        &self,
        v: &Option<Spanned<f64>>,
        name: &str,
        what: &str,
        at: &Range<usize>,
    ) -> Result<f64, ScenarioError> {
        match v {
            None => Err(self.at(at.clone(), format!("{what} needs `{name}`"))),
            Some(s) if !(s.get_ref().is_finite() && *s.get_ref() > 0.0) => Err(self.at(
                s.span(),
                format!("`{name}` must be a positive length in mm, found {}", s.get_ref()),
            )),
            Some(s) => Ok(*s.get_ref()),
        }
    }

    fn optional_positive(
        &self,
        v: &Option<Spanned<f64>>,
        name: &str,
        default: f64,
    ) -> Result<f64, ScenarioError> {
        match v {
            None => Ok(default),
            some => self.positive(some, name, "", &(0..0)),
        }
    }

    /// Fields that make no sense for the chosen shape.
    fn reject(
        &self,
        fields: &[(&str, Option<Range<usize>>)],
        shape: &str,
    ) -> Result<(), ScenarioError> {
        match fields.iter().find(|(_, s)| s.is_some()) {
            Some((name, Some(span))) => {
                Err(self.at(span.clone(), format!("`{name}` does not apply to shape \"{shape}\"")))
            }
            _ => Ok(()),
        }
    }

    /// An optional surface material by name.
    fn material(&self, raw: &Option<Spanned<String>>) -> Result<Material, ScenarioError> {
        let Some(m) = raw else { return Ok(Material::default()) };
        Material::parse(m.get_ref()).ok_or_else(|| {
            let names: Vec<String> =
                Material::ALL.iter().map(|m| format!("\"{}\"", m.name())).collect();
            self.at(
                m.span(),
                format!("unknown material \"{}\": expected {}", m.get_ref(), names.join(", ")),
            )
        })
    }

    fn arena(&self, raw: &Spanned<RawArena>) -> Result<Arena, ScenarioError> {
        let a = raw.get_ref();
        let at = raw.span();
        let centre = DVec2::new(a.x_mm, a.y_mm);
        if !centre.is_finite() {
            return Err(self.at(at, "the arena's `x_mm` and `y_mm` must be finite numbers"));
        }
        let span = |v: &Option<Spanned<f64>>| v.as_ref().map(|s| s.span());
        let wall_height_mm =
            self.optional_positive(&a.wall_height_mm, "wall_height_mm", DEFAULT_HEIGHT_MM)?;
        let shape = match a.shape.get_ref().as_str() {
            "ellipse" => {
                self.reject(
                    &[
                        ("size_x_mm", span(&a.size_x_mm)),
                        ("size_y_mm", span(&a.size_y_mm)),
                        ("vertices_mm", a.vertices_mm.as_ref().map(|s| s.span())),
                    ],
                    "ellipse",
                )?;
                ArenaShape::Ellipse {
                    centre,
                    semi_x_mm: self.positive(&a.semi_x_mm, "semi_x_mm", "an ellipse arena", &at)?,
                    semi_y_mm: self.positive(&a.semi_y_mm, "semi_y_mm", "an ellipse arena", &at)?,
                }
            }
            "rect" => {
                self.reject(
                    &[
                        ("semi_x_mm", span(&a.semi_x_mm)),
                        ("semi_y_mm", span(&a.semi_y_mm)),
                        ("vertices_mm", a.vertices_mm.as_ref().map(|s| s.span())),
                    ],
                    "rect",
                )?;
                ArenaShape::Rect {
                    centre,
                    size_mm: DVec2::new(
                        self.positive(&a.size_x_mm, "size_x_mm", "a rect arena", &at)?,
                        self.positive(&a.size_y_mm, "size_y_mm", "a rect arena", &at)?,
                    ),
                }
            }
            "polygon" => {
                self.reject(
                    &[
                        ("semi_x_mm", span(&a.semi_x_mm)),
                        ("semi_y_mm", span(&a.semi_y_mm)),
                        ("size_x_mm", span(&a.size_x_mm)),
                        ("size_y_mm", span(&a.size_y_mm)),
                    ],
                    "polygon",
                )?;
                let Some(v) = &a.vertices_mm else {
                    return Err(self.at(at, "a polygon arena needs `vertices_mm = [[x, y], ...]`"));
                };
                let mut vertices = Vec::with_capacity(v.get_ref().len());
                for p in v.get_ref() {
                    let &[x, y] = p.get_ref().as_slice() else {
                        return Err(self.at(
                            p.span(),
                            format!("a vertex is [x, y] in mm, found {} numbers", p.get_ref().len()),
                        ));
                    };
                    vertices.push(centre + DVec2::new(x, y));
                }
                if vertices.len() < 3 {
                    return Err(self.at(
                        v.span(),
                        format!("a polygon needs at least 3 vertices, found {}", vertices.len()),
                    ));
                }
                if vertices.len() > MAX_POLYGON_VERTICES {
                    return Err(self.at(
                        v.span(),
                        format!("a polygon may have at most {MAX_POLYGON_VERTICES} vertices, found {}", vertices.len()),
                    ));
                }
                if vertices.iter().any(|p| !p.is_finite()) || polygon_self_intersects(&vertices) {
                    return Err(self.at(v.span(), "the polygon's edges cross each other: expected a simple polygon"));
                }
                ArenaShape::Polygon { vertices }
            }
            other => {
                return Err(self.at(
                    a.shape.span(),
                    format!("unknown arena shape \"{other}\": expected \"ellipse\", \"rect\" or \"polygon\""),
                ))
            }
        };
        Ok(Arena { shape, wall_height_mm })
    }

    fn obstacle(&self, raw: &Spanned<RawObstacle>) -> Result<Obstacle, ScenarioError> {
        let o = raw.get_ref();
        let at = raw.span();
        let centre = DVec2::new(o.x_mm, o.y_mm);
        if !centre.is_finite() {
            return Err(self.at(at, "the obstacle's `x_mm` and `y_mm` must be finite numbers"));
        }
        if let Some(a) = o.angle_deg.as_ref().filter(|a| !a.get_ref().is_finite()) {
            return Err(self.at(a.span(), "`angle_deg` must be a finite number"));
        }
        let span = |v: &Option<Spanned<f64>>| v.as_ref().map(|s| s.span());
        let height_mm = self.optional_positive(&o.height_mm, "height_mm", DEFAULT_HEIGHT_MM)?;
        match o.shape.get_ref().as_str() {
            "box" => {
                self.reject(&[("radius_mm", span(&o.radius_mm))], "box")?;
                Ok(Obstacle::Box {
                    centre,
                    size_mm: DVec2::new(
                        self.positive(&o.size_x_mm, "size_x_mm", "a box obstacle", &at)?,
                        self.positive(&o.size_y_mm, "size_y_mm", "a box obstacle", &at)?,
                    ),
                    angle_rad: o.angle_deg.as_ref().map_or(0.0, |a| a.get_ref().to_radians()),
                    height_mm,
                })
            }
            "cylinder" => {
                self.reject(
                    &[
                        ("size_x_mm", span(&o.size_x_mm)),
                        ("size_y_mm", span(&o.size_y_mm)),
                        ("angle_deg", span(&o.angle_deg)),
                    ],
                    "cylinder",
                )?;
                Ok(Obstacle::Cylinder {
                    centre,
                    radius_mm: self.positive(
                        &o.radius_mm,
                        "radius_mm",
                        "a cylinder obstacle",
                        &at,
                    )?,
                    height_mm,
                })
            }
            other => Err(self.at(
                o.shape.span(),
                format!("unknown obstacle shape \"{other}\": expected \"box\" or \"cylinder\""),
            )),
        }
    }

    fn robot(&self, raw: &Spanned<RawRobot>, arenas: usize) -> Result<RobotSpec, ScenarioError> {
        let r = raw.get_ref();
        let kind = *r.kind.get_ref();
        let mode = match &r.mode {
            None => 0,
            Some(m) => u8::try_from(*m.get_ref()).ok().filter(|m| *m <= 15).ok_or_else(|| {
                self.at(
                    m.span(),
                    format!(
                        "mode {} is out of range: expected 0 to 15 (four switches)",
                        m.get_ref()
                    ),
                )
            })?,
        };
        let ir_channel = match (&r.ir_channel, kind) {
            (None, RobotKind::Dwarf) => None,
            (None, RobotKind::Learning) => {
                return Err(self.at(
                    r.kind.span(),
                    format!("a learning robot needs `ir_channel` (0 to {})", IR_CHANNELS - 1),
                ))
            }
            (Some(c), RobotKind::Dwarf) => {
                return Err(self.at(c.span(), "a dwarf has no infrared link: remove `ir_channel`"))
            }
            (Some(c), RobotKind::Learning) => Some(
                u8::try_from(*c.get_ref()).ok().filter(|c| *c < IR_CHANNELS).ok_or_else(|| {
                    self.at(
                        c.span(),
                        format!(
                            "ir_channel {} is out of range: expected 0 to {}",
                            c.get_ref(),
                            IR_CHANNELS - 1
                        ),
                    )
                })?,
            ),
        };
        let arena =
            usize::try_from(*r.arena.get_ref()).ok().filter(|a| *a < arenas).ok_or_else(|| {
                let have = match arenas {
                    0 => "the file defines no [[arena]]".to_string(),
                    1 => "the file defines 1 arena (index 0)".to_string(),
                    n => format!("the file defines {n} arenas (0 to {})", n - 1),
                };
                self.at(
                    r.arena.span(),
                    format!("arena {} does not exist: {have}", r.arena.get_ref()),
                )
            })?;
        let rom = match &r.rom {
            None => RomSource::Builtin(kind.default_rom().to_string()),
            Some(s) => match s.get_ref().strip_prefix("builtin:") {
                Some("") => return Err(self.at(s.span(), "expected a name after \"builtin:\"")),
                Some(name) => {
                    let want = match kind {
                        RobotKind::Learning => BuiltinKind::Rom,
                        RobotKind::Dwarf => BuiltinKind::Eeprom,
                    };
                    if firmware::builtin(name).is_none_or(|b| b.kind != want) {
                        let names: Vec<String> = firmware::BUILTINS
                            .iter()
                            .filter(|b| b.kind == want)
                            .map(|b| format!("\"builtin:{}\"", b.name))
                            .collect();
                        let what = match kind {
                            RobotKind::Learning => "learning-robot ROM",
                            RobotKind::Dwarf => "Dwarf EEPROM table",
                        };
                        return Err(self.at(
                            s.span(),
                            format!(
                                "no builtin {what} called \"{name}\": expected {}",
                                names.join(", ")
                            ),
                        ));
                    }
                    RomSource::Builtin(name.to_string())
                }
                None if s.get_ref().is_empty() => {
                    return Err(
                        self.at(s.span(), "expected \"builtin:<name>\" or a file path, found \"\"")
                    )
                }
                None => RomSource::File(PathBuf::from(s.get_ref())),
            },
        };
        let dwarf_only = |key: &str, at: Range<usize>| {
            self.at(
                at,
                format!(
                    "`{key}` is a Dwarf's clock; a learning robot's pings are its firmware's: remove `{key}`"
                ),
            )
        };
        let phase_t = match (&r.phase_t, kind) {
            (None, _) => None,
            (Some(p), RobotKind::Learning) => return Err(dwarf_only("phase_t", p.span())),
            (Some(p), RobotKind::Dwarf) => Some(
                u64::try_from(*p.get_ref()).ok().filter(|p| *p <= MAX_PHASE_T).ok_or_else(|| {
                    self.at(
                        p.span(),
                        format!(
                            "phase_t {} is out of range: expected 0 to {MAX_PHASE_T} (T-states to the first ping, below one 25 ms cycle)",
                            p.get_ref()
                        ),
                    )
                })?,
            ),
        };
        let crystal_ppb = match (&r.crystal_ppm, kind) {
            (None, _) => None,
            (Some(e), RobotKind::Learning) => return Err(dwarf_only("crystal_ppm", e.span())),
            (Some(e), RobotKind::Dwarf) => {
                let ppm = *e.get_ref();
                if !(ppm.is_finite() && ppm.abs() <= MAX_CRYSTAL_PPB as f64 / 1000.0) {
                    return Err(self.at(
                        e.span(),
                        format!(
                            "crystal_ppm {ppm} is out of range: expected -{0} to {0} (parts per million)",
                            MAX_CRYSTAL_PPB / 1000
                        ),
                    ));
                }
                Some((ppm * 1000.0).round() as i64)
            }
        };
        for (name, v) in [("x_mm", &r.x_mm), ("y_mm", &r.y_mm), ("heading_deg", &r.heading_deg)] {
            if !v.get_ref().is_finite() {
                return Err(self.at(
                    v.span(),
                    format!("`{name}` must be a finite number, found {}", v.get_ref()),
                ));
            }
        }
        Ok(RobotSpec {
            kind,
            rom,
            mode,
            pose: Pose::from_degrees(
                *r.x_mm.get_ref(),
                *r.y_mm.get_ref(),
                *r.heading_deg.get_ref(),
            ),
            ir_channel,
            phase_t,
            crystal_ppb,
            arena,
            line: self.line_of(&raw.span()),
        })
    }
}

impl Locator<'_> {
    fn infrared(
        &self,
        raw: &Option<Spanned<RawInfrared>>,
    ) -> Result<GilbertElliott, ScenarioError> {
        let Some(raw) = raw else { return Ok(GilbertElliott::default()) };
        let ir = raw.get_ref();
        let check = |v: &Option<Spanned<f64>>,
                     default: f64,
                     ok: &dyn Fn(f64) -> bool,
                     want: &str| match v {
            None => Ok(default),
            Some(s) if ok(*s.get_ref()) => Ok(*s.get_ref()),
            Some(s) => Err(self.at(s.span(), format!("expected {want}, found {}", s.get_ref()))),
        };
        let loss = check(
            &ir.packet_loss,
            0.10,
            &|x| (0.0..1.0).contains(&x),
            "a packet loss from 0 up to (not including) 1",
        )?;
        let burst = check(
            &ir.mean_burst_bits,
            120.0,
            &|x| x.is_finite() && x >= 1.0,
            "a mean burst of at least 1 bit",
        )?;
        let e_bad = check(
            &ir.error_in_bad,
            0.5,
            &|x| (0.0..=1.0).contains(&x),
            "a probability from 0 to 1",
        )?;
        if loss > 0.0 && e_bad == 0.0 {
            let at = ir.error_in_bad.as_ref().map_or(raw.span(), |s| s.span());
            return Err(self
                .at(at, "error_in_bad = 0 cannot lose packets: raise it or set packet_loss = 0"));
        }
        GilbertElliott::calibrated(loss, PAPER_PACKET_BITS, burst, e_bad).ok_or_else(|| {
            let at = ir.packet_loss.as_ref().map_or(raw.span(), |s| s.span());
            self.at(at, format!("bursts of {burst} bits with error_in_bad = {e_bad} cannot lose {loss} of the packets"))
        })
    }
}

// ---- the builder: the one set of defaults and rules ----------------------------------------

/// The default seed and length of a built scenario (the paper's file sets its own).
pub const DEFAULT_SEED: u64 = 1998;
pub const DEFAULT_DURATION_S: f64 = 300.0;

/// Which part of a scenario a [`BuildError`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    Duration,
    /// The scenario as a whole (no arenas, no robots).
    Whole,
    Arena(usize),
    Obstacle(usize),
    /// A robot; the field is the key a file would spell it with.
    Robot(usize, RobotField),
}

/// The field of a robot an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotField {
    Pose,
    Mode,
    IrChannel,
    Arena,
    PhaseT,
    CrystalPpm,
}

/// A scenario the builder refuses: which part, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct BuildError {
    pub part: Part,
    pub message: String,
}

impl RobotSpec {
    /// A learning robot running the builtin learner, mode 0, at `pose` in `arena`.
    pub fn learning(pose: Pose, arena: usize, ir_channel: u8) -> RobotSpec {
        RobotSpec {
            kind: RobotKind::Learning,
            rom: RomSource::Builtin(RobotKind::Learning.default_rom().to_string()),
            mode: 0,
            pose,
            ir_channel: Some(ir_channel),
            phase_t: None,
            crystal_ppb: None,
            arena,
            line: 0,
        }
    }

    /// A Seven Dwarf running the builtin paper table, mode 0, at `pose` in `arena`.
    pub fn dwarf(pose: Pose, arena: usize) -> RobotSpec {
        RobotSpec {
            kind: RobotKind::Dwarf,
            rom: RomSource::Builtin(RobotKind::Dwarf.default_rom().to_string()),
            mode: 0,
            pose,
            ir_channel: None,
            phase_t: None,
            crystal_ppb: None,
            arena,
            line: 0,
        }
    }
}

impl RobotKind {
    /// The builtin a robot of this kind runs when no `rom` is given.
    pub fn default_rom(self) -> &'static str {
        match self {
            RobotKind::Learning => "learner",
            RobotKind::Dwarf => "paper",
        }
    }
}

/// Builds a [`Scenario`] in Rust; [`ScenarioBuilder::build`] makes every check the file
/// loader makes (the loader is one front end to it).
///
/// ```
/// use robo80_emu::scenario::{RobotSpec, ScenarioBuilder};
/// use robo80_emu::world::{Arena, DVec2, Pose};
/// let sc = ScenarioBuilder::new("one dwarf")
///     .seed(u64::MAX)
///     .arena(Arena::paper_ellipse(DVec2::ZERO))
///     .robot(RobotSpec::dwarf(Pose::from_degrees(0.0, 0.0, 30.0), 0))
///     .build()
///     .unwrap();
/// assert_eq!(sc.robots.len(), 1);
/// ```
#[derive(Debug, Clone)]
pub struct ScenarioBuilder {
    name: String,
    seed: u64,
    duration_s: f64,
    arenas: Vec<Arena>,
    obstacles: Vec<Obstacle>,
    robots: Vec<RobotSpec>,
    ir_loss: GilbertElliott,
}

impl ScenarioBuilder {
    /// An empty scenario called `name`, with the default seed, length and infrared loss.
    pub fn new(name: impl Into<String>) -> Self {
        ScenarioBuilder {
            name: name.into(),
            seed: DEFAULT_SEED,
            duration_s: DEFAULT_DURATION_S,
            arenas: Vec::new(),
            obstacles: Vec::new(),
            robots: Vec::new(),
            ir_loss: GilbertElliott::default(),
        }
    }
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    pub fn duration_s(mut self, seconds: f64) -> Self {
        self.duration_s = seconds;
        self
    }
    pub fn arena(mut self, arena: Arena) -> Self {
        self.arenas.push(arena);
        self
    }
    pub fn obstacle(mut self, obstacle: Obstacle) -> Self {
        self.obstacles.push(obstacle);
        self
    }
    pub fn robot(mut self, robot: RobotSpec) -> Self {
        self.robots.push(robot);
        self
    }
    pub fn ir_loss(mut self, loss: GilbertElliott) -> Self {
        self.ir_loss = loss;
        self
    }

    /// The checked scenario, or the first thing wrong with it.
    pub fn build(self) -> Result<Scenario, BuildError> {
        let fail = |part, message: String| Err(BuildError { part, message });
        let d = self.duration_s;
        if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION_S) {
            return fail(
                Part::Duration,
                format!("duration_s must be a positive number of seconds up to {MAX_DURATION_S:e}, found {d}"),
            );
        }
        if self.arenas.is_empty() {
            return fail(Part::Whole, "the scenario has no arena: add an [[arena]]".into());
        }
        if self.robots.is_empty() {
            return fail(Part::Whole, "the scenario has no robot: add a [[robot]]".into());
        }
        for (i, a) in self.arenas.iter().enumerate() {
            if let Some(why) = arena_problem(a) {
                return fail(Part::Arena(i), format!("arena {i}: {why}"));
            }
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            if let Some(why) = obstacle_problem(o) {
                return fail(Part::Obstacle(i), format!("obstacle {i}: {why}"));
            }
            let centre = match o {
                Obstacle::Box { centre, .. } | Obstacle::Cylinder { centre, .. } => *centre,
            };
            if !self.arenas.iter().any(|a| a.contains_point(centre)) {
                return fail(
                    Part::Obstacle(i),
                    format!("obstacle {i} at x {} mm, y {} mm stands outside every arena: no robot can meet it", centre.x, centre.y),
                );
            }
        }
        let mut world = World::new(self.arenas.clone(), self.obstacles.clone());
        for (i, spec) in self.robots.iter().enumerate() {
            let at = |f| Part::Robot(i, f);
            if spec.mode > 15 {
                return fail(
                    at(RobotField::Mode),
                    format!("mode {} is out of range: expected 0 to 15 (four switches)", spec.mode),
                );
            }
            match (spec.kind, spec.ir_channel) {
                (RobotKind::Learning, None) => {
                    return fail(
                        at(RobotField::IrChannel),
                        format!("a learning robot needs `ir_channel` (0 to {})", IR_CHANNELS - 1),
                    )
                }
                (RobotKind::Dwarf, Some(_)) => {
                    return fail(
                        at(RobotField::IrChannel),
                        "a dwarf has no infrared link: remove `ir_channel`".into(),
                    )
                }
                (_, Some(c)) if c >= IR_CHANNELS => {
                    return fail(
                        at(RobotField::IrChannel),
                        format!(
                            "ir_channel {c} is out of range: expected 0 to {}",
                            IR_CHANNELS - 1
                        ),
                    )
                }
                (_, Some(c)) => {
                    if let Some((j, first)) =
                        self.robots[..i].iter().enumerate().find(|(_, o)| o.ir_channel == Some(c))
                    {
                        return fail(
                            at(RobotField::IrChannel),
                            format!(
                                "ir_channel {c} is already used by robot {j}{}: each learning robot needs its own channel",
                                line_note(first.line)
                            ),
                        );
                    }
                }
                (_, None) => {}
            }
            if let Some(p) = spec.phase_t {
                if spec.kind != RobotKind::Dwarf || p > MAX_PHASE_T {
                    return fail(
                        at(RobotField::PhaseT),
                        format!("phase_t {p}: a Dwarf's phase is 0 to {MAX_PHASE_T} T; a learning robot has none"),
                    );
                }
            }
            if let Some(e) = spec.crystal_ppb {
                if spec.kind != RobotKind::Dwarf || e.unsigned_abs() > MAX_CRYSTAL_PPB as u64 {
                    return fail(
                        at(RobotField::CrystalPpm),
                        format!(
                            "crystal error {e} ppb: a Dwarf's is within +/-{MAX_CRYSTAL_PPB} ppb (100 ppm); a learning robot has none"
                        ),
                    );
                }
            }
            if spec.arena >= self.arenas.len() {
                let have = match self.arenas.len() {
                    1 => "the file defines 1 arena (index 0)".to_string(),
                    n => format!("the file defines {n} arenas (0 to {})", n - 1),
                };
                return fail(
                    at(RobotField::Arena),
                    format!("arena {} does not exist: {have}", spec.arena),
                );
            }
            let p = spec.pose;
            if !(p.x_mm.abs() <= MAX_COORD_MM
                && p.y_mm.abs() <= MAX_COORD_MM
                && p.heading_rad.is_finite())
            {
                return fail(
                    at(RobotField::Pose),
                    format!(
                        "the pose must be finite numbers, coordinates within +/- {MAX_COORD_MM} mm"
                    ),
                );
            }
            let index = world.add_robot(spec.kind.chassis(), p, spec.arena);
            match world.obstruction(index, p) {
                None => {}
                Some(crate::world::Target::Wall(a)) => {
                    return fail(
                        at(RobotField::Pose),
                        format!(
                            "robot {i} at x {} mm, y {} mm, heading {} deg does not fit inside arena {a}: its 140 x 130 mm footprint crosses the wall",
                            p.x_mm,
                            p.y_mm,
                            p.heading_rad.to_degrees()
                        ),
                    )
                }
                Some(crate::world::Target::Obstacle(o)) => {
                    return fail(at(RobotField::Pose), format!("robot {i} overlaps obstacle {o}"))
                }
                Some(crate::world::Target::Robot(j)) => {
                    return fail(
                        at(RobotField::Pose),
                        format!("robot {i} overlaps robot {j}{}", line_note(self.robots[j].line)),
                    )
                }
            }
        }
        Ok(Scenario {
            name: self.name,
            seed: self.seed,
            duration_s: d,
            arenas: self.arenas,
            obstacles: self.obstacles,
            robots: self.robots,
            materials: Materials::default(),
            ir_loss: self.ir_loss,
        })
    }
}

/// " (line N)" for a robot read from a file, nothing for one built in Rust.
pub(crate) fn line_note(line: usize) -> String {
    if line > 0 {
        format!(" (line {line})")
    } else {
        String::new()
    }
}

impl Scenario {
    /// The paper's set-up: two learning robots, each in its own ellipse, side by side.
    pub fn paper() -> Scenario {
        Self::parse(PAPER_TOML, PAPER_NAME).expect("the embedded paper.toml is checked by tests")
    }

    /// Reads and checks a scenario file; relative ROM paths become relative to its folder.
    pub fn from_file(path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = crate::limits::read_text(path, crate::limits::SCENARIO)
            .map_err(|source| ScenarioError::Io { file: file.clone(), source })?;
        let mut s = Self::parse(&text, &file)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        for r in &mut s.robots {
            if let RomSource::File(p) = &mut r.rom {
                if p.is_relative() {
                    *p = dir.join(&*p);
                }
            }
        }
        Ok(s)
    }

    /// Parses and checks scenario text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let loc = Locator { file, text };
        let raw: RawScenario = toml::from_str(text).map_err(|e| {
            let msg = e.message().trim_end().lines().collect::<Vec<_>>().join(": ");
            loc.at(e.span().unwrap_or(0..0), msg)
        })?;
        let arenas = raw.arena.iter().map(|a| loc.arena(a)).collect::<Result<Vec<_>, _>>()?;
        let obstacles =
            raw.obstacle.iter().map(|o| loc.obstacle(o)).collect::<Result<Vec<_>, _>>()?;
        let ir_loss = loc.infrared(&raw.infrared)?;
        let materials = Materials {
            arenas: raw
                .arena
                .iter()
                .map(|a| loc.material(&a.get_ref().material))
                .collect::<Result<_, _>>()?,
            obstacles: raw
                .obstacle
                .iter()
                .map(|o| loc.material(&o.get_ref().material))
                .collect::<Result<_, _>>()?,
        };
        let mut b = ScenarioBuilder::new(file)
            .seed(*raw.seed.get_ref())
            .duration_s(*raw.duration_s.get_ref())
            .ir_loss(ir_loss);
        for a in arenas {
            b = b.arena(a);
        }
        for o in obstacles {
            b = b.obstacle(o);
        }
        for r in &raw.robot {
            b = b.robot(loc.robot(r, raw.arena.len())?);
        }
        b.build()
            .map(|mut s| {
                s.materials = materials;
                s
            })
            .map_err(|e| {
                // The builder's verdict, located at the key it is about.
                let span = match e.part {
                    Part::Duration => raw.duration_s.span(),
                    Part::Whole => 0..0,
                    Part::Arena(i) => raw.arena[i].span(),
                    Part::Obstacle(i) => raw.obstacle[i].span(),
                    Part::Robot(i, f) => {
                        let r = raw.robot[i].get_ref();
                        match f {
                            RobotField::Pose => r.x_mm.span(),
                            RobotField::Mode => {
                                r.mode.as_ref().map_or(raw.robot[i].span(), |m| m.span())
                            }
                            RobotField::IrChannel => {
                                r.ir_channel.as_ref().map_or(r.kind.span(), |c| c.span())
                            }
                            RobotField::Arena => r.arena.span(),
                            RobotField::PhaseT => {
                                r.phase_t.as_ref().map_or(r.kind.span(), |p| p.span())
                            }
                            RobotField::CrystalPpm => {
                                r.crystal_ppm.as_ref().map_or(r.kind.span(), |e| e.span())
                            }
                        }
                    }
                };
                loc.at(span, e.message)
            })
    }

    /// The world at the start: arenas, obstacles, and robot `i` of the scenario as robot `i`
    /// of the world.
    pub fn world(&self) -> World {
        let mut w = World::new(self.arenas.clone(), self.obstacles.clone());
        w.materials = self.materials.clone();
        for r in &self.robots {
            w.add_robot(r.kind.chassis(), r.pose, r.arena);
        }
        w
    }
}
