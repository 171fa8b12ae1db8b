//! Sonar physics: the echo profile a transducer pair hears from the world.
//!
//! At 40 kHz the wavelength is 8.6 mm, so walls, boxes and robot bodies are acoustic mirrors
//! with a little roughness. The profile is the sum of five mechanisms (docs/hardware.md,
//! "Sonar physics", says where each comes from and how its parameters were chosen):
//!
//! 1. **Specular echoes** (Kuc & Siegel 1987; Leonard & Durrant-Whyte 1991, "regions of
//!    constant depth"): a surface returns sound only from the points where its normal passes
//!    through the transducer, at that (perpendicular) distance, weighted by the beam pattern
//!    at that direction. Found on a fan of rays: the ray reflected at each hit misses the
//!    transducer by a signed distance `m(phi)`; where `m` changes sign between two rays on one
//!    smooth surface lies a specular point. The spreading is that of the reflected ray tube,
//!    `1 / sqrt(L_v |dm/dphi|)` (vertical spreading over the path `L_v`, horizontal from the
//!    fan's divergence): `1 / (2r)` for a flat wall (image source at 2r), weaker for a convex
//!    cylinder, focused by a concave ellipse (capped where the focus is narrower than the
//!    receiver). Where the transducer sits just off a caustic (a wall curving round it, a
//!    region of constant depth), the miss distance turns without changing sign; a turn within
//!    the return path's first Fresnel zone is heard as a focus, tapered with the distance. The coherent part of a rough surface's reflection is reduced by the
//!    Rayleigh factor `exp(-g/2)`, `g = (2 k sigma)^2` (Beckmann & Spizzichino 1963).
//! 2. **Diffuse backscatter** from roughness: each ray's patch of surface scatters the
//!    incoherent share `1 - exp(-g)` of the reflected energy by Lambert's law (Mackenzie
//!    1961; Urick, Principles of Underwater Sound): backscattering coefficient
//!    `mu = R^2 (1 - e^-g) / pi` (energy conservation over the half space), intensity
//!    `D^4(phi) mu cos^2(psi) dA / r^4`. Contributions are summed as powers within range
//!    cells of one burst length (34.3 mm: echoes closer than that overlap in the receiver)
//!    and each cell becomes one echo.
//! 3. **Concave corners** of about 90 degrees (a rectangular arena's corners) are dihedral
//!    retro-reflectors: two bounces return the sound from any direction inside the corner,
//!    as a mirror at the corner's distance (Leonard & Durrant-Whyte's "corners").
//! 4. **Convex edges** (box and robot corners, a polygon's inward vertices) diffract over all
//!    angles (Leonard & Durrant-Whyte's "edges"): Keller's geometrical theory of diffraction
//!    for an acoustically hard wedge (Keller 1962), amplitude
//!    `|D(phi)| / (sqrt(2 pi k) r sqrt(2r))` for a vertical edge taller than its Fresnel zone.
//!    Wide-angle, but 25-30 dB below a wall at the same range.
//! 5. **Second-order echoes**: each ray is reflected twice (specularly); where the twice
//!    reflected ray's miss distance changes sign a two-bounce path exists; its echo arrives at
//!    half the path length, with both surfaces' reflection factors and the transmit and
//!    receive beam gains at the leaving and returning directions.
//!
//! Common to all: the beam pattern of a baffled circular piston (one-way
//! `D = 2 J1(ka sin phi) / (ka sin phi)`, pulse-echo `D^2`, Kuc & Siegel's transducer
//! model), its radius chosen so that the pulse-echo -6 dB width is the transducer's
//! `beam_width_deg`; rays fill the main lobe out to its first null. Air absorption
//! `alpha` dB/m over the path (1.3 dB/m at 40 kHz, 20 C, 50 % RH: ISO 9613-1). Within 10 mm
//! (inside the piston's near field `a^2 / lambda`) spreading is held at its 20 mm path value.
//!
//! Echo ranges are one-way distances from the transducer (mm, half the path); amplitudes are
//! relative to a perfect mirror 0.5 m away on the axis without absorption (1.0).

use glam::DVec2;

use super::arena::ArenaShape;
use super::geometry::{Hit, Obb};
use super::grid::RobotGrid;
use super::obstacle::Obstacle;
use super::{Target, World};

/// Speed of sound at 20 C (mm/s) and the 40 kHz wavelength (mm).
pub const SPEED_OF_SOUND_MM_S: f64 = 343_000.0;
pub const WAVELENGTH_MM: f64 = SPEED_OF_SOUND_MM_S / 40_000.0;
/// Wavenumber k = 2 pi / lambda (1/mm).
pub const K_PER_MM: f64 = std::f64::consts::TAU / WAVELENGTH_MM;

/// What a surface is made of, as the sonar sees it: RMS roughness and energy absorption.
///
/// Roughness: typical RMS heights of the finish (smooth: glass, acrylic, melamine laminate,
/// under a micrometre, taken as 5 um; painted: painted hardboard or plywood, 10-50 um; rough:
/// unfinished chipboard, textured plaster, corrugated card, about 0.5 mm; fabric: cloth or
/// carpet over a board, about 1 mm). Absorption at 40 kHz: hard finishes absorb a few per
/// cent (Kuttruff, Room Acoustics, tables at 4 kHz, where hard surfaces are already flat in
/// frequency); porous fabric absorbs more the higher the frequency, 0.6 taken.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Default,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Material {
    Smooth,
    /// The default for walls and obstacles: the paper's arena wall is taken to be painted
    /// hardboard (docs/hardware.md says why).
    #[default]
    Painted,
    Rough,
    Fabric,
}

impl Material {
    pub const ALL: [Material; 4] =
        [Material::Smooth, Material::Painted, Material::Rough, Material::Fabric];

    pub fn name(self) -> &'static str {
        match self {
            Material::Smooth => "smooth",
            Material::Painted => "painted",
            Material::Rough => "rough",
            Material::Fabric => "fabric",
        }
    }

    /// The material called `name` (as in scenario files).
    pub fn parse(name: &str) -> Option<Material> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// RMS roughness (mm).
    pub fn roughness_mm(self) -> f64 {
        match self {
            Material::Smooth => 0.005,
            Material::Painted => 0.03,
            Material::Rough => 0.5,
            Material::Fabric => 1.0,
        }
    }

    /// Share of the incident energy absorbed.
    pub fn absorption(self) -> f64 {
        match self {
            Material::Smooth => 0.02,
            Material::Painted => 0.05,
            Material::Rough => 0.10,
            Material::Fabric => 0.60,
        }
    }

    /// Rayleigh roughness parameter at normal incidence, `g = (2 k sigma)^2`.
    pub fn rayleigh_g(self) -> f64 {
        (2.0 * K_PER_MM * self.roughness_mm()).powi(2)
    }

    /// Amplitude reflection factor of the surface, `R = sqrt(1 - absorption)`.
    pub fn reflection(self) -> f64 {
        (1.0 - self.absorption()).sqrt()
    }

    /// Amplitude of the coherent (specular) reflection: `R exp(-g / 2)`.
    pub fn specular(self) -> f64 {
        self.constants().0
    }

    /// Lambert backscattering coefficient `mu = R^2 (1 - e^-g) / pi`.
    pub fn lambert_mu(self) -> f64 {
        self.constants().1
    }

    /// (specular, lambert_mu), computed once per material: the echo model asks for them
    /// on every ray, and each costs an exponential.
    fn constants(self) -> (f64, f64) {
        static TABLE: std::sync::OnceLock<[(f64, f64); 4]> = std::sync::OnceLock::new();
        let table = TABLE.get_or_init(|| {
            Material::ALL.map(|m| {
                let specular = m.reflection() * (-m.rayleigh_g() / 2.0).exp();
                let mu =
                    m.reflection().powi(2) * (1.0 - (-m.rayleigh_g()).exp()) / std::f64::consts::PI;
                (specular, mu)
            })
        });
        table[self as usize]
    }
}

/// The materials of a world's surfaces: arena `i`'s wall is `arenas[i]`, obstacle `j` is
/// `obstacles[j]`; missing entries are [`Material::default`].
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Materials {
    pub arenas: Vec<Material>,
    pub obstacles: Vec<Material>,
}

impl Materials {
    pub fn arena(&self, i: usize) -> Material {
        self.arenas.get(i).copied().unwrap_or_default()
    }

    pub fn obstacle(&self, i: usize) -> Material {
        self.obstacles.get(i).copied().unwrap_or_default()
    }
}

/// How a target returns sound: its material, its height (the diffuse patch cannot be taller)
/// and a factor for what is not surface (a robot's wheels, sensors and gaps: 0.7, chosen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    pub material: Material,
    pub height_mm: f64,
    pub fill: f64,
}

/// A learning robot's body: 140 mm high, painted, 70 % solid side.
pub const ROBOT_SURFACE: Surface =
    Surface { material: Material::Painted, height_mm: 140.0, fill: 0.7 };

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

/// How far each Dwarf pair looks off the heading (degrees): half its 50 degree beam, so the
/// two beams meet at their -6 dB edges straight ahead and nothing in front falls between them.
/// The paper's Dwarfs aim "to stay further away from all stationary and moving obstacles than
/// a pre-defined minimum distance", from one bit saying whether the nearest is left or right:
/// that needs the front covered, with the left/right boundary on the centre line. (Revised
/// from 45 degrees, chosen first to catch walls met at grazing angles, after issue 8's
/// measurements showed Dwarfs driving full ahead into 80 mm poles that stood in the 40 degree
/// gap between the beams, unheard: `asm-learner/dwarfs/paper.dwarf`, mode 0. Walls now return
/// a specular echo while their normal is within +/-50 degrees of the heading, and a diffuse
/// one beyond.)
pub const DWARF_PAIR_AXIS_DEG: f64 = 25.0;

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

    /// The Seven Dwarf's two pairs, left and right, [`DWARF_PAIR_AXIS_DEG`] off the axis
    /// with 50 degree beams (chosen; the guide's 30-50 degree range at its wide end).
    pub fn dwarf() -> [Transducer; 2] {
        let pair = |y_mm: f64, angle_deg: f64| Transducer {
            beam_width_deg: 50.0,
            ..Transducer::new(100.0, y_mm, angle_deg)
        };
        [pair(35.0, DWARF_PAIR_AXIS_DEG), pair(-35.0, -DWARF_PAIR_AXIS_DEG)]
    }

    /// A transducer at body position (mm) facing `angle_deg` off the heading, 40 degree beam.
    pub fn new(x_mm: f64, y_mm: f64, angle_deg: f64) -> Self {
        Self {
            position_mm: DVec2::new(x_mm, y_mm),
            angle_rad: angle_deg.to_radians(),
            beam_width_deg: 40.0,
        }
    }

    /// `ka` of the piston whose pulse-echo pattern is -6 dB at half the beam width:
    /// `D(x6) = 1/sqrt 2` at `x6 = 1.61634`, so `ka = x6 / sin(width / 2)`.
    pub fn ka(&self) -> f64 {
        PISTON_X_6DB / (self.beam_width_deg / 2.0).to_radians().sin().max(1e-6)
    }

    /// The piston's diameter (mm): 12.9 mm for a 40 degree beam.
    pub fn diameter_mm(&self) -> f64 {
        2.0 * self.ka() / K_PER_MM
    }

    /// The half angle of the main lobe (to the first null, at most 80 degrees).
    pub fn main_lobe_rad(&self) -> f64 {
        (PISTON_FIRST_NULL / self.ka()).min(1.0).asin().min(80f64.to_radians())
    }
}

/// `2 J1(x) / x = 1 / sqrt 2` here (one-way -3 dB, pulse-echo -6 dB).
pub const PISTON_X_6DB: f64 = 1.616_34;
/// First zero of J1: the piston's first null.
pub const PISTON_FIRST_NULL: f64 = 3.831_706;

/// Bessel J1 by its power series (|x| <= 5 here: 14 terms leave under 1e-12).
pub fn bessel_j1(x: f64) -> f64 {
    let q = -(x * x) / 4.0;
    let mut term = x / 2.0;
    let mut sum = term;
    for m in 1..14 {
        term *= q / (m as f64 * (m + 1) as f64);
        sum += term;
    }
    sum
}

/// One-way directivity of the piston, `2 J1(ka sin phi) / (ka sin phi)` (1 on the axis).
pub fn directivity(phi_rad: f64, ka: f64) -> f64 {
    let x = ka * phi_rad.sin();
    if x.abs() < 1e-9 {
        1.0
    } else {
        2.0 * bessel_j1(x) / x
    }
}

/// [`directivity`] at each ray of a fan, `phi_k = -lobe + step k` for k in 0..n (index k;
/// 0 past n): what a transducer's every ping asks for, ray by ray, the same each time. Kept
/// per thread for the few fans in use (a sine and a 13-term Bessel series a ray saved).
pub(crate) fn fan_directivity(ka: f64, lobe: f64, step: f64, n: usize) -> FanDirectivity {
    use std::cell::RefCell;
    const KEPT: usize = 8;
    type Key = (u64, u64, u64, usize);
    thread_local! {
        static FANS: RefCell<Vec<(Key, FanDirectivity)>> = const { RefCell::new(Vec::new()) };
    }
    let key = (ka.to_bits(), lobe.to_bits(), step.to_bits(), n);
    FANS.with(|fans| {
        let mut fans = fans.borrow_mut();
        if let Some((_, d)) = fans.iter().find(|(k, _)| *k == key) {
            return std::rc::Rc::clone(d);
        }
        let mut d = [0.0; MAX_RAYS];
        for (k, v) in d.iter_mut().enumerate().take(n.min(MAX_RAYS)) {
            *v = directivity(-lobe + step * k as f64, ka);
        }
        let d = std::rc::Rc::new(d);
        if fans.len() == KEPT {
            fans.remove(0);
        }
        fans.push((key, std::rc::Rc::clone(&d)));
        d
    })
}

/// A fan's directivities (see [`fan_directivity`]).
pub(crate) type FanDirectivity = std::rc::Rc<[f64; MAX_RAYS]>;

/// The pulse-echo beam pattern at `phi_rad` off the axis (amplitude, 1 on the axis; 0.5 at
/// half the -6 dB width).
pub fn beam_gain(phi_rad: f64, beam_width_deg: f64) -> f64 {
    let t = Transducer { beam_width_deg, ..Transducer::new(0.0, 0.0, 0.0) };
    directivity(phi_rad, t.ka()).powi(2)
}

/// Parameters of the echo model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SonarParams {
    /// Rays over the main lobe.
    pub rays: usize,
    /// Air absorption (dB/m of path), about 1.3 at 40 kHz.
    pub absorption_db_per_m: f64,
    /// Range cell of the diffuse part (mm): one 8-cycle burst, 200 us x c / 2.
    pub diffuse_cell_mm: f64,
    /// Trace two-bounce paths.
    pub second_order: bool,
    /// Echoes weaker than this are dropped.
    pub min_amplitude: f64,
    /// Echoes farther than this are dropped (mm): beyond the learning robot's 1080 mm
    /// time-out (the longest) nothing can be latched.
    pub max_range_mm: f64,
}

impl Default for SonarParams {
    fn default() -> Self {
        Self {
            rays: 37,
            absorption_db_per_m: 1.3,
            diffuse_cell_mm: 34.3,
            second_order: true,
            min_amplitude: 1e-4,
            max_range_mm: 1100.0,
        }
    }
}

/// The most rays a profile uses (they live on the stack).
pub const MAX_RAYS: usize = 64;

/// The shortest round trip used for spreading (mm): inside the piston's near field
/// (`a^2 / lambda` = 4.8 mm for 12.9 mm) spherical spreading does not hold.
pub const MIN_PATH_MM: f64 = 20.0;
/// [`MIN_PATH_MM`] in metres (used by the cross-talk model).
pub const MIN_PATH_M: f64 = MIN_PATH_MM / 1000.0;

/// Smallest ray-tube divergence `|dm/dphi|` (mm/rad) at a focus: the returning energy of
/// the -6 dB lobe cannot land on less than the receiver's width, so
/// `|dm/dphi| >= diameter / width` (with the 12.9 mm piston and 40 degree beam: 18.5 mm).
pub(crate) fn min_divergence_mm(t: &Transducer) -> f64 {
    t.diameter_mm() / t.beam_width_deg.to_radians()
}

/// Air absorption over `path_mm` as an amplitude factor.
pub fn air_loss(path_mm: f64, p: &SonarParams) -> f64 {
    10f64.powf(-p.absorption_db_per_m * path_mm / 1000.0 / 20.0)
}

/// The echo of a flat mirror of amplitude reflection `r` at perpendicular `range_mm`, seen
/// `phi_rad` off the axis: `D^2(phi) r (1000 mm / 2 range) absorption`.
pub fn mirror_amplitude(
    range_mm: f64,
    phi_rad: f64,
    r: f64,
    t: &Transducer,
    p: &SonarParams,
) -> f64 {
    let path = (2.0 * range_mm).max(MIN_PATH_MM);
    directivity(phi_rad, t.ka()).powi(2) * r * 1000.0 / path * air_loss(2.0 * range_mm, p)
}

/// Keller's diffraction coefficient (dimensionless part) of an acoustically hard wedge whose
/// air side spans `n pi`, for backscatter at `phi` from one face (Keller 1962):
/// `sin(pi/n)/n [1/(cos(pi/n) - 1) + 1/(cos(pi/n) - cos(2 phi / n))]`, capped at 2 where it
/// diverges (the faces' specular directions, where the face's own echo takes over).
pub fn keller_backscatter(n: f64, phi_rad: f64) -> f64 {
    let c = (std::f64::consts::PI / n).cos();
    let s = (std::f64::consts::PI / n).sin() / n;
    let d = s * (1.0 / (c - 1.0) + 1.0 / (c - (2.0 * phi_rad / n).cos()));
    d.abs().min(2.0)
}

/// The echo amplitude of a vertical convex edge at `range_mm` (GTD, before the beam gain).
pub fn edge_amplitude(range_mm: f64, n: f64, phi_rad: f64, p: &SonarParams) -> f64 {
    let r = range_mm.max(MIN_PATH_MM / 2.0);
    1000.0 * keller_backscatter(n, phi_rad)
        / ((std::f64::consts::TAU * K_PER_MM).sqrt() * r * (2.0 * r).sqrt())
        * air_loss(2.0 * range_mm, p)
}

/// Diffuse intensity (amplitude^2, in the echo units) of one patch: `D^4 mu cos^2 psi dA / r^4`
/// with `dA = h ds` (mm^2), times 1000^2 for the units.
pub fn diffuse_intensity(range_mm: f64, d4: f64, mu: f64, cos_psi: f64, area_mm2: f64) -> f64 {
    let r = range_mm.max(MIN_PATH_MM / 2.0);
    1e6 * d4 * mu * cos_psi * cos_psi * area_mm2 / r.powi(4)
}

/// A vertical edge of the world: where two faces meet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    pub at: DVec2,
    pub target: Target,
    /// Unit vector along the face from which the air side is measured.
    pub face_a: DVec2,
    /// Angle of the air side (radians, counter-clockwise from `face_a`): 90 degrees for a
    /// rectangle's inside corner, 270 for a box's corner.
    pub air_rad: f64,
}

/// What the echo model needs to know of the world.
pub trait Scene {
    /// The nearest thing a ray meets.
    fn cast(&self, origin: DVec2, dir: DVec2) -> Option<(Hit, Target)>;
    /// How the target returns sound.
    fn surface(&self, target: Target) -> Surface;
    /// Every vertical edge (calls `f` once per edge).
    fn edges(&self, f: &mut dyn FnMut(Edge));
    /// At least every vertical edge within `radius_mm` of `origin` (others may come too).
    fn edges_within(&self, origin: DVec2, radius_mm: f64, f: &mut dyn FnMut(Edge)) {
        let _ = (origin, radius_mm);
        self.edges(f)
    }
}

/// The world as robot `exclude` hears it (its own body is not in the way).
pub struct WorldScene<'a> {
    pub world: &'a World,
    pub exclude: Option<usize>,
    /// The robots in a grid at their current poses (the same echoes, found faster).
    pub grid: Option<&'a RobotGrid>,
}

/// The air-side corners of a closed outline: `solid_inside` for an obstacle's outline (air
/// outside), false for an arena (air inside).
fn outline_edges(pts: &[DVec2], target: Target, solid_inside: bool, f: &mut dyn FnMut(Edge)) {
    let n = pts.len();
    if n < 3 {
        return;
    }
    let area2: f64 = (0..n).map(|i| pts[i].perp_dot(pts[(i + 1) % n])).sum();
    let ccw = area2 > 0.0;
    for i in 0..n {
        let (prev, v, next) = (pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]);
        let (to_next, to_prev) = ((next - v).normalize(), (prev - v).normalize());
        // For a CCW outline the inside lies counter-clockwise from `to_next` to `to_prev`.
        let (a, b) = if ccw == solid_inside { (to_prev, to_next) } else { (to_next, to_prev) };
        let mut air = a.angle_to(b);
        if air <= 0.0 {
            air += std::f64::consts::TAU;
        }
        f(Edge { at: v, target, face_a: a, air_rad: air });
    }
}

impl Scene for WorldScene<'_> {
    fn cast(&self, origin: DVec2, dir: DVec2) -> Option<(Hit, Target)> {
        self.world.cast_ray_in(origin, dir, self.exclude, self.grid)
    }

    fn surface(&self, target: Target) -> Surface {
        let w = self.world;
        match target {
            Target::Wall(i) => Surface {
                material: w.materials.arena(i),
                height_mm: w.arenas.get(i).map_or(120.0, |a| a.wall_height_mm),
                fill: 1.0,
            },
            Target::Obstacle(i) => Surface {
                material: w.materials.obstacle(i),
                height_mm: w.obstacles.get(i).map_or(120.0, |o| o.height_mm()),
                fill: 1.0,
            },
            Target::Robot(_) => ROBOT_SURFACE,
        }
    }

    fn edges(&self, f: &mut dyn FnMut(Edge)) {
        self.edges_within(DVec2::ZERO, f64::INFINITY, f)
    }

    fn edges_within(&self, origin: DVec2, radius_mm: f64, f: &mut dyn FnMut(Edge)) {
        let w = self.world;
        for (i, a) in w.arenas.iter().enumerate() {
            match &a.shape {
                ArenaShape::Ellipse { .. } => {}
                ArenaShape::Rect { centre, size_mm } => {
                    let c = Obb::new(*centre, 0.0, *size_mm / 2.0).corners();
                    outline_edges(&c, Target::Wall(i), false, f);
                }
                ArenaShape::Polygon { vertices } => {
                    outline_edges(vertices, Target::Wall(i), false, f)
                }
            }
        }
        for (i, o) in w.obstacles.iter().enumerate() {
            if let Obstacle::Box { centre, size_mm, angle_rad, .. } = o {
                let c = Obb::new(*centre, *angle_rad, *size_mm / 2.0).corners();
                outline_edges(&c, Target::Obstacle(i), true, f);
            }
        }
        match self.grid {
            // The order of the edges does not change the profile (it is sorted by range and
            // amplitude), but index order is kept anyway.
            Some(g) => {
                let mut near = Vec::new();
                g.near(origin, radius_mm + g.max_radius_mm(), &mut near);
                for i in near {
                    if Some(i) != self.exclude {
                        if let Some(fp) = g.footprint(i) {
                            outline_edges(&fp.corners(), Target::Robot(i), true, f);
                        }
                    }
                }
            }
            None => {
                for (i, r) in w.robots.iter().enumerate() {
                    if Some(i) != self.exclude {
                        outline_edges(&r.footprint().corners(), Target::Robot(i), true, f);
                    }
                }
            }
        }
    }
}

impl World {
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
        let scene = WorldScene { world: self, exclude: Some(index), grid: None };
        echo_profile(&scene, origin, axis, transducer, params, out);
    }

    /// [`World::echo_profile`] with the other robots looked up in `grid`, which must hold
    /// the robots' current poses (the same profile, bit for bit).
    pub fn echo_profile_in(
        &self,
        index: usize,
        transducer: &Transducer,
        params: &SonarParams,
        grid: Option<&RobotGrid>,
        out: &mut Vec<Echo>,
    ) {
        let pose = self.robots[index].pose;
        let origin = pose.to_world(transducer.position_mm);
        let axis = pose.heading_rad + transducer.angle_rad;
        let scene = WorldScene { world: self, exclude: Some(index), grid };
        echo_profile(&scene, origin, axis, transducer, params, out);
    }
}

/// One ray's first (and second) bounce.
#[derive(Clone, Copy)]
struct RayPath {
    target: Target,
    normal: DVec2,
    /// Perpendicular distance from the transducer to the surface's tangent at the hit.
    perp_mm: f64,
    /// Signed miss distance of the once-reflected ray from the transducer (mm).
    miss1_mm: f64,
    second: Option<Bounce2>,
}

#[derive(Clone, Copy)]
struct Bounce2 {
    target: Target,
    normal: DVec2,
    /// Total path transducer -> hit 1 -> hit 2 -> transducer's line (mm).
    path_mm: f64,
    miss2_mm: f64,
    /// The second hit (its direction off the axis is worked out only where a path is found).
    point: DVec2,
}

pub(crate) fn reflect(d: DVec2, n: DVec2) -> DVec2 {
    d - 2.0 * d.dot(n) * n
}

/// Normals of neighbouring rays closer than this belong to one smooth surface.
pub(crate) const SMOOTH_COS: f64 = 0.866; // 30 degrees

/// The echo profile from a transducer at world `origin` with its axis at `axis_rad`.
/// `out` is cleared and filled nearest first.
pub fn echo_profile<S: Scene + ?Sized>(
    scene: &S,
    origin: DVec2,
    axis_rad: f64,
    transducer: &Transducer,
    p: &SonarParams,
    out: &mut Vec<Echo>,
) {
    out.clear();
    let ka = transducer.ka();
    let lobe = transducer.main_lobe_rad();
    let n = p.rays.clamp(3, MAX_RAYS);
    let step = 2.0 * lobe / (n - 1) as f64;
    let axis = DVec2::from_angle(axis_rad);
    let wv = 0.75 * transducer.beam_width_deg.to_radians();
    let min_div = min_divergence_mm(transducer);
    let fan_d = fan_directivity(ka, lobe, step, n);
    let mut rays: [Option<RayPath>; MAX_RAYS] = [None; MAX_RAYS];
    // Diffuse range cells: (cell index, summed intensity, intensity-weighted range).
    let mut cells: [(i64, f64, f64); MAX_RAYS] = [(0, 0.0, 0.0); MAX_RAYS];
    let mut n_cells = 0;
    for (k, slot) in rays.iter_mut().enumerate().take(n) {
        let phi = -lobe + step * k as f64;
        let dir = DVec2::from_angle(axis_rad + phi);
        let Some((hit, target)) = scene.cast(origin, dir) else { continue };
        let pt = origin + dir * hit.t_mm;
        let surf = scene.surface(target);
        let cos_psi = (-dir.dot(hit.normal)).clamp(0.0, 1.0);
        // Diffuse: this ray's patch of surface, `ds = r dphi / cos psi` wide.
        let d = fan_d[k]; // directivity(phi, ka)
        let ds = hit.t_mm * step / cos_psi.max(0.1);
        let area = surf.height_mm.min(hit.t_mm * wv) * ds;
        let mu = surf.material.lambert_mu() * surf.fill * surf.fill;
        let i = diffuse_intensity(hit.t_mm, d.powi(4), mu, cos_psi, area)
            * air_loss(2.0 * hit.t_mm, p).powi(2);
        if i > 0.0 && hit.t_mm <= p.max_range_mm {
            let cell = (hit.t_mm / p.diffuse_cell_mm).floor() as i64;
            match cells[..n_cells].iter_mut().find(|c| c.0 == cell) {
                Some(c) => {
                    c.1 += i;
                    c.2 += i * hit.t_mm;
                }
                None => {
                    cells[n_cells] = (cell, i, i * hit.t_mm);
                    n_cells += 1;
                }
            }
        }
        let d1 = reflect(dir, hit.normal);
        let to_origin = origin - pt;
        // A two-bounce path is at least twice the first leg.
        let second = if p.second_order && hit.t_mm <= p.max_range_mm {
            scene.cast(pt + d1 * 1e-6, d1).and_then(|(h2, t2)| {
                let q = pt + d1 * h2.t_mm;
                let d2 = reflect(d1, h2.normal);
                let back = origin - q;
                (d2.dot(back) > 0.0).then(|| Bounce2 {
                    target: t2,
                    normal: h2.normal,
                    path_mm: hit.t_mm + h2.t_mm + d2.dot(back),
                    miss2_mm: d2.perp_dot(back),
                    point: q,
                })
            })
        } else {
            None
        };
        *slot = Some(RayPath {
            target,
            normal: hit.normal,
            perp_mm: to_origin.dot(hit.normal).abs(),
            miss1_mm: d1.perp_dot(to_origin),
            second,
        });
    }
    // Specular points: sign changes of the miss distance between neighbours on one surface.
    for k in 0..n - 1 {
        let (Some(a), Some(b)) = (rays[k], rays[k + 1]) else { continue };
        if a.target != b.target || a.normal.dot(b.normal) < SMOOTH_COS {
            continue;
        }
        if let Some(f) = crossing(a.miss1_mm, b.miss1_mm) {
            let phi = -lobe + step * (k as f64 + f);
            let range = a.perp_mm + (b.perp_mm - a.perp_mm) * f;
            let div = ((b.miss1_mm - a.miss1_mm) / step).abs().max(min_div);
            let path = (2.0 * range).max(MIN_PATH_MM);
            let surf = scene.surface(a.target);
            let amp = directivity(phi, ka).powi(2) * surf.material.specular() * surf.fill * 1000.0
                / (path * div.max(MIN_PATH_MM)).sqrt()
                * air_loss(2.0 * range, p);
            push(out, range, amp, p);
        }
        // A caustic brushing the transducer: the miss distance turns without changing sign.
        // Rays are fuzzy on the scale of the return path's first Fresnel zone,
        // `r_F = sqrt(lambda L / 4)` (64 mm over a 1.9 m path): a turn closer than that is
        // heard as a focus, tapered as `exp(-(m / r_F)^2)` (standing in for the Airy tail
        // of the caustic's dark side).
        if k > 0 {
            if let Some(z) = rays[k - 1] {
                let (ma, mb, mz) = (a.miss1_mm, b.miss1_mm, z.miss1_mm);
                let path = (2.0 * a.perp_mm).max(MIN_PATH_MM);
                let fresnel = (WAVELENGTH_MM * path / 4.0).sqrt();
                let same_side = (ma < 0.0) == (mb < 0.0) && (ma < 0.0) == (mz < 0.0);
                if same_side
                    && z.target == a.target
                    && z.normal.dot(a.normal) >= SMOOTH_COS
                    && ma.abs() <= mz.abs()
                    && ma.abs() < mb.abs()
                    && ma.abs() < fresnel
                {
                    let phi = -lobe + step * k as f64;
                    let surf = scene.surface(a.target);
                    let amp = directivity(phi, ka).powi(2)
                        * surf.material.specular()
                        * surf.fill
                        * 1000.0
                        / (path * min_div.max(MIN_PATH_MM)).sqrt()
                        * air_loss(2.0 * a.perp_mm, p)
                        * (-(ma / fresnel).powi(2)).exp();
                    push(out, a.perp_mm, amp, p);
                }
            }
        }
        // Two bounces on the same pair of smooth surfaces.
        let (Some(a2), Some(b2)) = (a.second, b.second) else { continue };
        if a2.target != b2.target || a2.normal.dot(b2.normal) < SMOOTH_COS {
            continue;
        }
        if let Some(f) = crossing(a2.miss2_mm, b2.miss2_mm) {
            let phi_out = -lobe + step * (k as f64 + f);
            let (a2_in, b2_in) =
                (axis.angle_to(a2.point - origin), axis.angle_to(b2.point - origin));
            let phi_in = a2_in + (b2_in - a2_in) * f;
            if phi_in.abs() > lobe {
                continue;
            }
            let path = a2.path_mm + (b2.path_mm - a2.path_mm) * f;
            let div = ((b2.miss2_mm - a2.miss2_mm) / step).abs().max(min_div);
            let r1 = scene.surface(a.target);
            let r2 = scene.surface(a2.target);
            let amp = directivity(phi_out, ka)
                * directivity(phi_in, ka)
                * r1.material.specular()
                * r1.fill
                * r2.material.specular()
                * r2.fill
                * 1000.0
                / (path * div).sqrt()
                * air_loss(path, p);
            push(out, path / 2.0, amp, p);
        }
    }
    for c in &cells[..n_cells] {
        push(out, c.2 / c.1, c.1.sqrt(), p);
    }
    // Corners and edges.
    scene.edges_within(origin, p.max_range_mm, &mut |e: Edge| {
        let to = e.at - origin;
        let r = to.length();
        if r < 1e-6 || r > p.max_range_mm {
            return;
        }
        let phi = axis.angle_to(to);
        if phi.abs() > lobe {
            return;
        }
        // Where the transducer stands seen from the edge, counter-clockwise from face a.
        let mut at = e.face_a.angle_to(-to);
        if at < 0.0 {
            at += std::f64::consts::TAU;
        }
        if at <= 0.0 || at >= e.air_rad {
            return; // behind the faces
        }
        // In sight: nothing nearer than the edge along the line to it.
        if scene.cast(origin, to / r).is_some_and(|(h, _)| h.t_mm < r - 1.0) {
            return;
        }
        let surf = scene.surface(e.target);
        let quarter = std::f64::consts::FRAC_PI_2;
        let amp = if (e.air_rad - quarter).abs() < 3f64.to_radians() {
            // Dihedral retro-reflector: two reflections, a mirror image at the corner.
            mirror_amplitude(r, phi, surf.material.specular().powi(2) * surf.fill, transducer, p)
        } else if e.air_rad > std::f64::consts::PI + 1e-6 {
            let d = directivity(phi, ka).powi(2);
            d * surf.material.reflection()
                * surf.fill
                * edge_amplitude(r, e.air_rad / std::f64::consts::PI, at, p)
        } else {
            return;
        };
        push(out, r, amp, p);
    });
    out.sort_by(|a, b| a.range_mm.total_cmp(&b.range_mm).then(b.amplitude.total_cmp(&a.amplitude)));
}

/// Where between two samples a signed quantity crosses zero (0..1), if it does.
/// Zero counts as positive, so a zero sample is one crossing, not two.
pub(crate) fn crossing(a: f64, b: f64) -> Option<f64> {
    ((a < 0.0) != (b < 0.0)).then(|| a / (a - b))
}

fn push(out: &mut Vec<Echo>, range_mm: f64, amplitude: f64, p: &SonarParams) {
    if amplitude >= p.min_amplitude && range_mm <= p.max_range_mm && amplitude.is_finite() {
        out.push(Echo { range_mm, amplitude });
    }
}

#[cfg(test)]
mod fan_directivity_tests {
    use super::*;

    /// The kept fans are the directivities the rays would compute, bit for bit, whichever
    /// fan was asked for last, with more fans in turn than are kept (each is evicted and
    /// built again), and nothing past the fan's last ray.
    #[test]
    fn a_kept_fan_is_each_rays_own_directivity() {
        let fans: Vec<(f64, f64, usize)> = (0..11)
            .map(|i| {
                let t = Transducer {
                    beam_width_deg: 20.0 + 7.0 * i as f64,
                    ..Transducer::new(0.0, 0.0, 0.0)
                };
                (t.ka(), t.main_lobe_rad(), 3 + 6 * i)
            })
            .collect();
        for round in 0..3 {
            for &(ka, lobe, n) in fans.iter().cycle().skip(round).take(2 * fans.len()) {
                let step = 2.0 * lobe / (n - 1) as f64;
                let d = fan_directivity(ka, lobe, step, n);
                for k in 0..MAX_RAYS {
                    let want = if k < n { directivity(-lobe + step * k as f64, ka) } else { 0.0 };
                    assert_eq!(d[k].to_bits(), want.to_bits(), "ka {ka}, n {n}, ray {k}");
                }
            }
        }
    }
}
