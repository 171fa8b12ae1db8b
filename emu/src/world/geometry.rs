//! Exact 2-D geometry in millimetres (f64): rays against segments, circles and ellipses,
//! oriented rectangles, point-in-polygon, and the ellipse's perimeter.
//!
//! Everything here is closed-form (a quadratic at most), so results are deterministic and
//! independent of step sizes. Rays are `origin + t * dir` with `dir` a unit vector and `t` in mm.

use glam::DVec2;

/// A ray hit: distance along the ray (mm) and the outward unit normal of the surface hit,
/// pointing back towards the side the ray came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub t_mm: f64,
    pub normal: DVec2,
}

/// Ray against the segment `a`-`b`. Returns the hit with the normal facing the ray origin.
pub fn ray_segment(origin: DVec2, dir: DVec2, a: DVec2, b: DVec2) -> Option<Hit> {
    let e = b - a;
    let denom = dir.perp_dot(e);
    if denom.abs() < 1e-12 {
        return None; // parallel: a grazing ray returns nothing
    }
    let w = a - origin;
    let t = w.perp_dot(e) / denom;
    let u = w.perp_dot(dir) / denom;
    if t <= 1e-9 || !(0.0..=1.0).contains(&u) {
        return None;
    }
    let mut n = e.perp().normalize();
    if n.dot(dir) > 0.0 {
        n = -n;
    }
    Some(Hit { t_mm: t, normal: n })
}

/// Ray against a circle (from outside: the first crossing; from inside: the exit).
#[inline]
pub fn ray_circle(origin: DVec2, dir: DVec2, centre: DVec2, radius_mm: f64) -> Option<Hit> {
    let oc = origin - centre;
    let b = oc.dot(dir);
    let c = oc.length_squared() - radius_mm * radius_mm;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let t = if -b - s > 1e-9 { -b - s } else { -b + s };
    if t <= 1e-9 {
        return None;
    }
    let p = origin + dir * t;
    let mut n = (p - centre) / radius_mm;
    if n.dot(dir) > 0.0 {
        n = -n;
    }
    Some(Hit { t_mm: t, normal: n })
}

/// Ray against an axis-aligned ellipse (semi-axes `a_mm` along x, `b_mm` along y) centred at
/// `centre`. Solves `((ox + t dx)/a)^2 + ((oy + t dy)/b)^2 = 1`; the normal is the gradient
/// `(x/a^2, y/b^2)` normalised, turned to face the ray.
pub fn ray_ellipse(origin: DVec2, dir: DVec2, centre: DVec2, a_mm: f64, b_mm: f64) -> Option<Hit> {
    let o = origin - centre;
    let inv = DVec2::new(1.0 / a_mm, 1.0 / b_mm);
    let os = o * inv;
    let ds = dir * inv;
    let qa = ds.length_squared();
    let qb = os.dot(ds);
    let qc = os.length_squared() - 1.0;
    let disc = qb * qb - qa * qc;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let t1 = (-qb - s) / qa;
    let t2 = (-qb + s) / qa;
    let t = if t1 > 1e-9 { t1 } else { t2 };
    if t <= 1e-9 {
        return None;
    }
    let p = o + dir * t;
    let mut n = (p * inv * inv).normalize();
    if n.dot(dir) > 0.0 {
        n = -n;
    }
    Some(Hit { t_mm: t, normal: n })
}

/// Parameters `t` in [0, 1] where the segment `p0`-`p1` crosses the ellipse boundary.
pub fn segment_ellipse_crossings(
    p0: DVec2,
    p1: DVec2,
    centre: DVec2,
    a_mm: f64,
    b_mm: f64,
) -> Vec<f64> {
    let inv = DVec2::new(1.0 / a_mm, 1.0 / b_mm);
    let os = (p0 - centre) * inv;
    let ds = (p1 - p0) * inv;
    let qa = ds.length_squared();
    if qa < 1e-18 {
        return Vec::new();
    }
    let qb = os.dot(ds);
    let qc = os.length_squared() - 1.0;
    let disc = qb * qb - qa * qc;
    if disc < 0.0 {
        return Vec::new();
    }
    let s = disc.sqrt();
    [(-qb - s) / qa, (-qb + s) / qa].into_iter().filter(|t| (0.0..=1.0).contains(t)).collect()
}

/// Parameter `t` in [0, 1] along `p0`-`p1` where it crosses segment `a`-`b`, if it does.
pub fn segment_segment(p0: DVec2, p1: DVec2, a: DVec2, b: DVec2) -> Option<f64> {
    let d = p1 - p0;
    let e = b - a;
    let denom = d.perp_dot(e);
    if denom.abs() < 1e-12 {
        return None;
    }
    let w = a - p0;
    let t = w.perp_dot(e) / denom;
    let u = w.perp_dot(d) / denom;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some(t)
}

/// Even-odd point-in-polygon test (vertices in order, either winding).
pub fn point_in_polygon(p: DVec2, vertices: &[DVec2]) -> bool {
    let mut inside = false;
    let n = vertices.len();
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (vi, vj) = (vertices[i], vertices[j]);
        if (vi.y > p.y) != (vj.y > p.y) {
            let x = vj.x + (p.y - vj.y) * (vi.x - vj.x) / (vi.y - vj.y);
            if p.x < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Whether a simple polygon's edges cross each other (non-adjacent edges only).
pub fn polygon_self_intersects(vertices: &[DVec2]) -> bool {
    let n = vertices.len();
    for i in 0..n {
        let (a0, a1) = (vertices[i], vertices[(i + 1) % n]);
        for j in (i + 1)..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                continue;
            }
            let (b0, b1) = (vertices[j], vertices[(j + 1) % n]);
            if segment_segment(a0, a1, b0, b1).is_some() {
                return true;
            }
        }
    }
    false
}

/// Ramanujan's second approximation of an ellipse's perimeter (relative error ~ h^5 / 2^17,
/// far below a micrometre for the paper's arena):
/// `C = pi (a + b) (1 + 3h / (10 + sqrt(4 - 3h)))`, `h = ((a - b) / (a + b))^2`.
pub fn ellipse_perimeter_mm(a_mm: f64, b_mm: f64) -> f64 {
    let h = ((a_mm - b_mm) / (a_mm + b_mm)).powi(2);
    std::f64::consts::PI * (a_mm + b_mm) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()))
}

/// An oriented rectangle: centre, unit axis `u` (along `half_mm.x`) and half extents.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Obb {
    pub centre: DVec2,
    pub axis: DVec2,
    pub half_mm: DVec2,
}

impl Obb {
    pub fn new(centre: DVec2, angle_rad: f64, half_mm: DVec2) -> Self {
        Self { centre, axis: DVec2::from_angle(angle_rad), half_mm }
    }

    /// Corners in counter-clockwise order.
    pub fn corners(&self) -> [DVec2; 4] {
        let u = self.axis * self.half_mm.x;
        let v = self.axis.perp() * self.half_mm.y;
        let c = self.centre;
        [c + u + v, c - u + v, c - u - v, c + u - v]
    }

    /// The point expressed in the rectangle's own frame.
    pub fn to_local(&self, p: DVec2) -> DVec2 {
        let d = p - self.centre;
        DVec2::new(d.dot(self.axis), d.dot(self.axis.perp()))
    }

    pub fn contains(&self, p: DVec2) -> bool {
        let l = self.to_local(p);
        l.x.abs() <= self.half_mm.x && l.y.abs() <= self.half_mm.y
    }

    /// Separating-axis test between two oriented rectangles (touching counts as overlap).
    pub fn overlaps(&self, other: &Obb) -> bool {
        let axes = [self.axis, self.axis.perp(), other.axis, other.axis.perp()];
        let (ca, cb) = (self.corners(), other.corners());
        axes.iter().all(|ax| {
            let (amin, amax) = project(&ca, *ax);
            let (bmin, bmax) = project(&cb, *ax);
            amin <= bmax && bmin <= amax
        })
    }

    /// Signed distance from `p` to the rectangle's outline (negative inside) and the outward
    /// unit normal there: from the closest outline point towards `p` outside; inside, the
    /// normal of the side nearest to `p`.
    pub fn signed_distance(&self, p: DVec2) -> (f64, DVec2) {
        let l = self.to_local(p);
        let q = DVec2::new(
            l.x.clamp(-self.half_mm.x, self.half_mm.x),
            l.y.clamp(-self.half_mm.y, self.half_mm.y),
        );
        let d = l - q;
        let local_n = if d.length_squared() > 0.0 {
            d.normalize()
        } else {
            // Inside (or on the outline): the nearer of the two slabs decides.
            let (gx, gy) = (self.half_mm.x - l.x.abs(), self.half_mm.y - l.y.abs());
            if gx <= gy {
                return (-gx, self.axis * l.x.signum_or_one());
            }
            return (-gy, self.axis.perp() * l.y.signum_or_one());
        };
        (d.length(), self.axis * local_n.x + self.axis.perp() * local_n.y)
    }

    /// Whether the rectangle overlaps a disc.
    pub fn overlaps_circle(&self, centre: DVec2, radius_mm: f64) -> bool {
        let l = self.to_local(centre);
        let q = DVec2::new(
            l.x.clamp(-self.half_mm.x, self.half_mm.x),
            l.y.clamp(-self.half_mm.y, self.half_mm.y),
        );
        (l - q).length_squared() <= radius_mm * radius_mm
    }

    /// Ray against the rectangle's four sides: the nearest hit.
    pub fn ray(&self, origin: DVec2, dir: DVec2) -> Option<Hit> {
        let c = self.corners();
        nearest((0..4).filter_map(|i| ray_segment(origin, dir, c[i], c[(i + 1) % 4])))
    }

    /// The span of `t` in [0, 1] of segment `p0`-`p1` inside the rectangle (slab method).
    pub fn segment_span(&self, p0: DVec2, p1: DVec2) -> Option<(f64, f64)> {
        let a = self.to_local(p0);
        let b = self.to_local(p1);
        let d = b - a;
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for k in 0..2 {
            let (o, dk, h) = (a[k], d[k], self.half_mm[k]);
            if dk.abs() < 1e-12 {
                if o.abs() > h {
                    return None;
                }
            } else {
                let (mut lo, mut hi) = ((-h - o) / dk, (h - o) / dk);
                if lo > hi {
                    std::mem::swap(&mut lo, &mut hi);
                }
                t0 = t0.max(lo);
                t1 = t1.min(hi);
                if t0 > t1 {
                    return None;
                }
            }
        }
        Some((t0, t1))
    }
}

/// `signum` that takes 0 as +1 (a point on an axis picks one side deterministically).
trait SignumOrOne {
    fn signum_or_one(self) -> f64;
}

impl SignumOrOne for f64 {
    fn signum_or_one(self) -> f64 {
        if self < 0.0 {
            -1.0
        } else {
            1.0
        }
    }
}

fn project(corners: &[DVec2; 4], axis: DVec2) -> (f64, f64) {
    corners.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
        let p = c.dot(axis);
        (lo.min(p), hi.max(p))
    })
}

/// The span of `t` in [0, 1] of segment `p0`-`p1` inside a disc.
pub fn segment_circle_span(
    p0: DVec2,
    p1: DVec2,
    centre: DVec2,
    radius_mm: f64,
) -> Option<(f64, f64)> {
    let d = p1 - p0;
    let qa = d.length_squared();
    let oc = p0 - centre;
    let qc = oc.length_squared() - radius_mm * radius_mm;
    if qa < 1e-18 {
        return (qc <= 0.0).then_some((0.0, 1.0));
    }
    let qb = oc.dot(d);
    let disc = qb * qb - qa * qc;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let (t0, t1) = (((-qb - s) / qa).max(0.0), ((-qb + s) / qa).min(1.0));
    (t0 <= t1).then_some((t0, t1))
}

/// The nearest of several hits.
pub fn nearest(hits: impl Iterator<Item = Hit>) -> Option<Hit> {
    hits.fold(None, |best: Option<Hit>, h| match best {
        Some(b) if b.t_mm <= h.t_mm => Some(b),
        _ => Some(h),
    })
}
