//! Bistatic echoes: one transmitter's ping reflected by the world into another receiver (a
//! robot hearing another's wall echo, a Dwarf's left pair hearing its right pair's).
//!
//! The monostatic model of [`super::sonar`] with the transmitter A and the receiver B apart
//! (docs/hardware.md, "Cross-talk"; Kuc & Siegel 1987 treat the two as separate pistons, and
//! the image method is theirs); with A and B at one place every formula here is that one:
//! - specular: rays over A's main lobe, each reflected at its hit; a sign change of the
//!   reflected ray's miss distance from B on one smooth surface is a path A -> P -> B with equal
//!   angles, amplitude `D_A(phi_out) D_B(phi_in) R_s / sqrt(L |dm/dphi|)` (`1/L`, the image
//!   source, for a flat wall);
//! - diffuse: Lambert's law with separate angles, `D_A^2 D_B^2 mu cos psi_a cos psi_b dA /
//!   (r_a^2 r_b^2)`, summed as power in range cells;
//! - a right-angled inside corner returns a ray reversed: the path to B's image through the
//!   vertex, `R_s^2`;
//! - convex edges: Keller's coefficient for separate incidence and observation angles,
//!   `D_A D_B R |D_K| / (sqrt(2 pi k) sqrt(r_a r_b (r_a + r_b)))` (Keller 1962);
//! - two bounces: the twice-reflected ray's miss distance from B.
//!
//! Every leg towards B must be in B's sight (nothing in between) and in B's main lobe.
//! A ping that started `lead_mm / c` after B's timer (negative: before) is read at the
//! apparent range `(L + lead_mm) / 2`.

use glam::DVec2;

use super::geometry::Hit;
use super::sonar::{
    air_loss, crossing, directivity, reflect, Echo, Edge, Scene, SonarParams, Transducer, K_PER_MM,
    MAX_RAYS, MIN_PATH_MM, SMOOTH_COS,
};
use super::{Arena, ArenaShape, Obstacle, Target, World};

/// A transducer in the world: place, axis, and its beam.
#[derive(Debug, Clone, Copy)]
pub struct Placed {
    pub origin: DVec2,
    pub axis_rad: f64,
    pub beam_width_deg: f64,
}

impl Placed {
    fn transducer(&self) -> Transducer {
        Transducer { beam_width_deg: self.beam_width_deg, ..Transducer::new(0.0, 0.0, 0.0) }
    }
}

/// What one transmitter's fan of rays met, ray by ray: each ray's first hit and, from there,
/// its once-reflected ray's first hit, each cast the first time a trace asks for it. The
/// casts depend only on the transmitter (its place, axis and beam, the ray count) and on the
/// world it is traced in (the transmitter's own body left out), not on who listens: so the
/// traces of one ping for several receivers, while the world stands still (one robot's run
/// through one quantum: a Dwarf's two pairs hearing the other Dwarf's two pings), share one
/// fan and cast each ray once, with the same hits bit for bit.
#[derive(Clone)]
pub struct TxFan {
    first: [Option<Option<(Hit, Target)>>; MAX_RAYS],
    second: [Option<Option<(Hit, Target)>>; MAX_RAYS],
}

impl Default for TxFan {
    fn default() -> Self {
        TxFan { first: [None; MAX_RAYS], second: [None; MAX_RAYS] }
    }
}

impl TxFan {
    fn first(
        &mut self,
        k: usize,
        cast: impl FnOnce() -> Option<(Hit, Target)>,
    ) -> Option<(Hit, Target)> {
        *self.first[k].get_or_insert_with(cast)
    }

    fn second(
        &mut self,
        k: usize,
        cast: impl FnOnce() -> Option<(Hit, Target)>,
    ) -> Option<(Hit, Target)> {
        *self.second[k].get_or_insert_with(cast)
    }
}

/// One ray of A's fan: its first hit and what B makes of it.
#[derive(Clone, Copy)]
struct Ray {
    target: Target,
    normal: DVec2,
    point: DVec2,
    /// A -> P + P -> B (mm).
    path_mm: f64,
    /// Signed miss distance of the reflected ray from B (None: B is behind it or behind the
    /// surface).
    miss_mm: Option<f64>,
    second: Option<Second>,
}

#[derive(Clone, Copy)]
struct Second {
    target: Target,
    normal: DVec2,
    point: DVec2,
    /// A -> P -> Q -> the point of the twice-reflected ray nearest B (mm).
    path_mm: f64,
    miss_mm: f64,
}

/// Whether B at `from` sees `to`: nothing in `scene` nearer along the line.
fn in_sight<S: Scene + ?Sized>(scene: &S, from: DVec2, to: DVec2) -> bool {
    let d = to - from;
    let r = d.length();
    r < 1e-6 || !scene.cast(from, d / r).is_some_and(|(h, _)| h.t_mm < r - 1.0)
}

/// How far apart (mm) two arenas' bounding boxes must be for [`sealed_apart`]: far above
/// the 1 mm by which [`in_sight`] lets a point past a wall count as seen, and rounding.
pub const SEAL_GAP_MM: f64 = 10.0;

/// How far inside its arena (mm) a transducer must stand for [`sealed_apart`], so that every
/// ray it casts meets its own arena's wall from the inside.
pub const SEAL_INSET_MM: f64 = 1.0;

/// Whether [`add_bistatic`] can hear nothing of robot `a`'s ping (transmitter at `a_at`) at
/// robot `b`'s receiver (at `b_at`), so it need not run. True only when:
/// - `a_at` and `b_at` stand at least [`SEAL_INSET_MM`] inside two different convex arenas
///   (ellipse or rectangle) whose bounding boxes are [`SEAL_GAP_MM`] apart; and
/// - no obstacle and no robot but these two reaches into both boxes.
///
/// Why that is exact: every echo `add_bistatic` reports needs B to see a point of A's side.
/// A's rays (and their second bounces) end at their first hit, at the latest A's own wall,
/// so every hit, and every chord between two hits of one surface (the specular and
/// two-bounce crossings), lies in A's arena, a convex set inside A's box; B, inside its own
/// convex arena, sees nothing outside its own box, as its wall is met first (`in_sight`
/// fails). A convex edge must be seen from both A and B, so it would lie in both boxes. A
/// corner needs A's and B's casts to meet the same target first: one thing in both arenas,
/// which only an obstacle or a third robot reaching into both boxes could be. (B's body is
/// never a target of A's rays; A's body is not in A's scene.) Tested: the full trace finds
/// nothing wherever this says so (`emu/tests/world_crosstalk.rs`).
pub fn sealed_apart(world: &World, a: usize, a_at: DVec2, b: usize, b_at: DVec2) -> bool {
    let inside = |at: DVec2| {
        world.arenas.iter().position(|ar| convex_box(ar).is_some() && inset_contains(ar, at))
    };
    let (Some(i), Some(j)) = (inside(a_at), inside(b_at)) else { return false };
    let (Some(bi), Some(bj)) = (convex_box(&world.arenas[i]), convex_box(&world.arenas[j])) else {
        return false;
    };
    let apart = |p: (DVec2, DVec2), q: (DVec2, DVec2)| {
        let gap = (q.0 - p.1).max(p.0 - q.1).max_element();
        gap > SEAL_GAP_MM
    };
    if i == j || !apart(bi, bj) {
        return false;
    }
    // A thing whose bounding box (grown by the gap) meets both boxes could link them.
    let meets = |c: DVec2, r: f64, bx: (DVec2, DVec2)| {
        let grow = r + SEAL_GAP_MM;
        // A thing whose place or size is not finite may reach anywhere.
        let finite = r.is_finite() && c.is_finite();
        !(finite && apart((c - DVec2::splat(grow), c + DVec2::splat(grow)), bx))
    };
    let links = |c: DVec2, r: f64| meets(c, r, bi) && meets(c, r, bj);
    let obstacle_links = world.obstacles.iter().any(|o| {
        let (c, r) = match *o {
            Obstacle::Box { centre, size_mm, .. } => (centre, size_mm.length() / 2.0),
            Obstacle::Cylinder { centre, radius_mm, .. } => (centre, radius_mm),
        };
        links(c, r)
    });
    let robot_links = world.robots.iter().enumerate().any(|(k, body)| {
        k != a && k != b && links(body.pose.position(), body.chassis.reach_mm() + 1.0)
    });
    !obstacle_links && !robot_links
}

/// The bounding box (min, max) of a convex arena; `None` for a polygon (it may be concave).
fn convex_box(ar: &Arena) -> Option<(DVec2, DVec2)> {
    match ar.shape {
        ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => {
            let h = DVec2::new(semi_x_mm, semi_y_mm);
            Some((centre - h, centre + h))
        }
        ArenaShape::Rect { centre, size_mm } => {
            Some((centre - size_mm / 2.0, centre + size_mm / 2.0))
        }
        ArenaShape::Polygon { .. } => None,
    }
}

/// Whether `at` is at least [`SEAL_INSET_MM`] inside a convex arena. For the ellipse: inside
/// the copy scaled about its centre by `s = 1 - inset / min semi-axis`, which lies at least
/// `(1 - s) min semi-axis = inset` inside it (the support function of the copy is `s` times
/// the ellipse's, which is at least the minor semi-axis in every direction).
fn inset_contains(ar: &Arena, at: DVec2) -> bool {
    match ar.shape {
        ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => {
            let s = 1.0 - SEAL_INSET_MM / semi_x_mm.min(semi_y_mm);
            let d = at - centre;
            s > 0.0 && (d.x / semi_x_mm).powi(2) + (d.y / semi_y_mm).powi(2) < s * s
        }
        ArenaShape::Rect { centre, size_mm } => {
            let d = (at - centre).abs();
            d.x < size_mm.x / 2.0 - SEAL_INSET_MM && d.y < size_mm.y / 2.0 - SEAL_INSET_MM
        }
        ArenaShape::Polygon { .. } => false,
    }
}

/// Keller's diffraction coefficient (dimensionless part) of a hard wedge whose air side spans
/// `n pi`, for incidence at `th_i` and observation at `th_o` (both from face a):
/// `sin(pi/n)/n [1/(cos(pi/n) - cos((th_o - th_i)/n)) + 1/(cos(pi/n) - cos((th_o + th_i)/n))]`,
/// capped at 2 as the monostatic one ([`super::sonar::keller_backscatter`] when equal).
pub fn keller_bistatic(n: f64, th_i: f64, th_o: f64) -> f64 {
    let c = (std::f64::consts::PI / n).cos();
    let s = (std::f64::consts::PI / n).sin() / n;
    let d = s * (1.0 / (c - ((th_o - th_i) / n).cos()) + 1.0 / (c - ((th_o + th_i) / n).cos()));
    if d.is_finite() {
        d.abs().min(2.0)
    } else {
        2.0
    }
}

/// Appends to `out` the echoes of A's ping that B hears, at their apparent range.
/// `tx_scene` is the world without A's body, `rx_scene` without B's; `rx_body` is B's body
/// as a target of A's rays (dropped: B's receiver cannot hear its own sides).
#[allow(clippy::too_many_arguments)]
pub fn add_bistatic<S: Scene + ?Sized>(
    tx_scene: &S,
    rx_scene: &S,
    rx_body: Option<Target>,
    a: &Placed,
    b: &Placed,
    lead_mm: f64,
    p: &SonarParams,
    out: &mut Vec<Echo>,
) {
    add_bistatic_with(None, tx_scene, rx_scene, rx_body, a, b, lead_mm, p, out);
}

/// [`add_bistatic`] casting A's rays through `fan` if given, which must hold only casts of
/// this same transmitter `a` in this same `tx_scene` with these same `p.rays` (or be new):
/// the echoes are the same bit for bit, and the rays already cast are not cast again.
#[allow(clippy::too_many_arguments)]
pub fn add_bistatic_with<S: Scene + ?Sized>(
    mut fan: Option<&mut TxFan>,
    tx_scene: &S,
    rx_scene: &S,
    rx_body: Option<Target>,
    a: &Placed,
    b: &Placed,
    lead_mm: f64,
    p: &SonarParams,
    out: &mut Vec<Echo>,
) {
    // Paths shorter than this arrived before B listened, longer ones after its window.
    let min_path = -lead_mm;
    let max_path = 2.0 * p.max_range_mm - lead_mm;
    if max_path <= 0.0 {
        return;
    }
    let heard = |path: f64| path > min_path && path <= max_path;
    let push = |out: &mut Vec<Echo>, path: f64, amp: f64| {
        let range_mm = (path + lead_mm) / 2.0;
        if range_mm > 0.0 && range_mm <= p.max_range_mm && amp >= p.min_amplitude && amp.is_finite()
        {
            out.push(Echo { range_mm, amplitude: amp });
        }
    };
    let (ta, tb) = (a.transducer(), b.transducer());
    let (ka_a, ka_b) = (ta.ka(), tb.ka());
    let (lobe_a, lobe_b) = (ta.main_lobe_rad(), tb.main_lobe_rad());
    let n = p.rays.clamp(3, MAX_RAYS);
    let step = 2.0 * lobe_a / (n - 1) as f64;
    let axis_a = DVec2::from_angle(a.axis_rad);
    let axis_b = DVec2::from_angle(b.axis_rad);
    let wv = 0.75 * ta.beam_width_deg.to_radians();
    // The returning lobe cannot land on less than B's width (the monostatic cap).
    let min_div = tb.diameter_mm() / ta.beam_width_deg.to_radians();
    let fan_d = super::sonar::fan_directivity(ka_a, lobe_a, step, n);
    let mut rays: [Option<Ray>; MAX_RAYS] = [None; MAX_RAYS];
    let mut cells: [(i64, f64, f64); MAX_RAYS] = [(0, 0.0, 0.0); MAX_RAYS];
    let mut n_cells = 0;
    for (k, slot) in rays.iter_mut().enumerate().take(n) {
        let phi = -lobe_a + step * k as f64;
        let dir = DVec2::from_angle(a.axis_rad + phi);
        let cast = || tx_scene.cast(a.origin, dir);
        let first = match fan.as_deref_mut() {
            Some(f) => f.first(k, cast),
            None => cast(),
        };
        let Some((hit, target)) = first else { continue };
        if Some(target) == rx_body || hit.t_mm > max_path {
            continue;
        }
        let pt = a.origin + dir * hit.t_mm;
        let to_b = b.origin - pt;
        let r_b = to_b.length().max(1e-9);
        let path = hit.t_mm + r_b;
        let cos_a = (-dir.dot(hit.normal)).clamp(0.0, 1.0);
        let cos_b = to_b.dot(hit.normal) / r_b;
        let surf = tx_scene.surface(target);
        // Diffuse: this ray's patch, lit by A, seen by B. Only a face turned to B makes an
        // echo of either kind, and B's angle to P is worked out only where the patch's echo
        // would be heard (the specular crossing below works out its own, at a crossing).
        let phi_in = (cos_b > 0.0 && heard(path)).then(|| axis_b.angle_to(pt - b.origin));
        if let Some(phi_in) = phi_in.filter(|p| p.abs() <= lobe_b) {
            let (d_a, d_b) = (fan_d[k], directivity(phi_in, ka_b)); // d_a: directivity(phi, ka_a)
            let ds = hit.t_mm * step / cos_a.max(0.1);
            let area = surf.height_mm.min(hit.t_mm * wv) * ds;
            let mu = surf.material.lambert_mu() * surf.fill * surf.fill;
            let (ra, rb) = (hit.t_mm.max(MIN_PATH_MM / 2.0), r_b.max(MIN_PATH_MM / 2.0));
            let i = 1e6 * (d_a * d_b).powi(2) * mu * cos_a * cos_b * area / (ra * ra * rb * rb)
                * air_loss(path, p).powi(2);
            // A patch under the floor's power shared over every ray cannot make an echo.
            let floor = p.min_amplitude * p.min_amplitude / n as f64;
            if i > floor && in_sight(rx_scene, b.origin, pt) {
                let range = (path + lead_mm) / 2.0;
                let cell = (range / p.diffuse_cell_mm).floor() as i64;
                match cells[..n_cells].iter_mut().find(|c| c.0 == cell) {
                    Some(c) => {
                        c.1 += i;
                        c.2 += i * range;
                    }
                    None => {
                        cells[n_cells] = (cell, i, i * range);
                        n_cells += 1;
                    }
                }
            }
        }
        let d1 = reflect(dir, hit.normal);
        let miss_mm = (cos_b > 0.0 && d1.dot(to_b) > 0.0).then(|| d1.perp_dot(to_b));
        let second = if p.second_order {
            let cast = || tx_scene.cast(pt + d1 * 1e-6, d1);
            let second = match fan.as_deref_mut() {
                Some(f) => f.second(k, cast),
                None => cast(),
            };
            second.and_then(|(h2, t2)| {
                let q = pt + d1 * h2.t_mm;
                let d2 = reflect(d1, h2.normal);
                let back = b.origin - q;
                (Some(t2) != rx_body && d2.dot(back) > 0.0).then(|| Second {
                    target: t2,
                    normal: h2.normal,
                    point: q,
                    path_mm: hit.t_mm + h2.t_mm + d2.dot(back),
                    miss_mm: d2.perp_dot(back),
                })
            })
        } else {
            None
        };
        *slot = Some(Ray { target, normal: hit.normal, point: pt, path_mm: path, miss_mm, second });
    }
    for k in 0..n - 1 {
        let (Some(r0), Some(r1)) = (rays[k], rays[k + 1]) else { continue };
        if r0.target != r1.target || r0.normal.dot(r1.normal) < SMOOTH_COS {
            continue;
        }
        // Specular: A -> P -> B with equal angles.
        if let (Some(m0), Some(m1)) = (r0.miss_mm, r1.miss_mm) {
            if let Some(f) = crossing(m0, m1) {
                let phi_out = -lobe_a + step * (k as f64 + f);
                // B's angles to the two points (both faces are turned to B: m0, m1 exist).
                let (r0_in, r1_in) =
                    (axis_b.angle_to(r0.point - b.origin), axis_b.angle_to(r1.point - b.origin));
                let phi_in = r0_in + (r1_in - r0_in) * f;
                let path = r0.path_mm + (r1.path_mm - r0.path_mm) * f;
                let at = r0.point + (r1.point - r0.point) * f;
                if phi_in.abs() <= lobe_b && heard(path) && in_sight(rx_scene, b.origin, at) {
                    let div = ((m1 - m0) / step).abs().max(min_div);
                    let surf = tx_scene.surface(r0.target);
                    let amp = directivity(phi_out, ka_a)
                        * directivity(phi_in, ka_b)
                        * surf.material.specular()
                        * surf.fill
                        * 1000.0
                        / (path.max(MIN_PATH_MM) * div.max(MIN_PATH_MM)).sqrt()
                        * air_loss(path, p);
                    push(out, path, amp);
                }
            }
        }
        // Two bounces on the same pair of smooth surfaces.
        let (Some(s0), Some(s1)) = (r0.second, r1.second) else { continue };
        if s0.target != s1.target || s0.normal.dot(s1.normal) < SMOOTH_COS {
            continue;
        }
        if let Some(f) = crossing(s0.miss_mm, s1.miss_mm) {
            let phi_out = -lobe_a + step * (k as f64 + f);
            // B's angles to the two second hits, worked out only here, where a path is found.
            let (s0_in, s1_in) =
                (axis_b.angle_to(s0.point - b.origin), axis_b.angle_to(s1.point - b.origin));
            let phi_in = s0_in + (s1_in - s0_in) * f;
            let path = s0.path_mm + (s1.path_mm - s0.path_mm) * f;
            let at = s0.point + (s1.point - s0.point) * f;
            if phi_in.abs() > lobe_b || !heard(path) || !in_sight(rx_scene, b.origin, at) {
                continue;
            }
            let div = ((s1.miss_mm - s0.miss_mm) / step).abs().max(min_div);
            let (r1s, r2s) = (tx_scene.surface(r0.target), tx_scene.surface(s0.target));
            let amp = directivity(phi_out, ka_a)
                * directivity(phi_in, ka_b)
                * r1s.material.specular()
                * r1s.fill
                * r2s.material.specular()
                * r2s.fill
                * 1000.0
                / (path * div).sqrt()
                * air_loss(path, p);
            push(out, path, amp);
        }
    }
    for c in &cells[..n_cells] {
        let (range, amp) = (c.2 / c.1, c.1.sqrt());
        push(out, 2.0 * range - lead_mm, amp);
    }
    // Corners and edges.
    tx_scene.edges_within(a.origin, max_path, &mut |e: Edge| {
        if Some(e.target) == rx_body {
            return;
        }
        let (to_a, to_b) = (e.at - a.origin, e.at - b.origin);
        let (r_a, r_b) = (to_a.length(), to_b.length());
        if r_a < 1e-6 || r_b < 1e-6 {
            return;
        }
        // Where A and B stand seen from the edge, counter-clockwise from face a.
        let seen = |to: DVec2| {
            let mut at = e.face_a.angle_to(-to);
            if at < 0.0 {
                at += std::f64::consts::TAU;
            }
            (at > 0.0 && at < e.air_rad).then_some(at)
        };
        let (Some(th_a), Some(th_b)) = (seen(to_a), seen(to_b)) else { return };
        let surf = tx_scene.surface(e.target);
        let quarter = std::f64::consts::FRAC_PI_2;
        if (e.air_rad - quarter).abs() < 3f64.to_radians() {
            // Dihedral: the ray comes back reversed, from B's image through the vertex.
            let image = 2.0 * e.at - b.origin;
            let u = image - a.origin;
            let path = u.length();
            if path < 1e-6 || !heard(path) {
                return;
            }
            let u = u / path;
            let (phi_out, phi_in) = (axis_a.angle_to(u), axis_b.angle_to(u));
            let hits_corner =
                |scene: &S, from: DVec2| scene.cast(from, u).is_some_and(|(_, t)| t == e.target);
            if phi_out.abs() > lobe_a
                || phi_in.abs() > lobe_b
                || !hits_corner(tx_scene, a.origin)
                || !hits_corner(rx_scene, b.origin)
            {
                return;
            }
            let amp = directivity(phi_out, ka_a)
                * directivity(phi_in, ka_b)
                * surf.material.specular().powi(2)
                * surf.fill
                * 1000.0
                / path.max(MIN_PATH_MM)
                * air_loss(path, p);
            push(out, path, amp);
        } else if e.air_rad > std::f64::consts::PI + 1e-6 {
            let path = r_a + r_b;
            let (phi_a, phi_b) = (axis_a.angle_to(to_a), axis_b.angle_to(to_b));
            if !heard(path)
                || phi_a.abs() > lobe_a
                || phi_b.abs() > lobe_b
                || !in_sight(tx_scene, a.origin, e.at)
                || !in_sight(rx_scene, b.origin, e.at)
            {
                return;
            }
            let (ra, rb) = (r_a.max(MIN_PATH_MM / 2.0), r_b.max(MIN_PATH_MM / 2.0));
            let d_k = keller_bistatic(e.air_rad / std::f64::consts::PI, th_a, th_b);
            let amp = directivity(phi_a, ka_a)
                * directivity(phi_b, ka_b)
                * surf.material.reflection()
                * surf.fill
                * 1000.0
                * d_k
                / ((std::f64::consts::TAU * K_PER_MM).sqrt() * (ra * rb * (ra + rb)).sqrt())
                * air_loss(path, p);
            push(out, path, amp);
        }
    });
}
