//! Arenas: regions bounded by walls that keep a robot in. The paper's arena is an ellipse of
//! 4.9 m circumference and 120 mm height; rectangles and polygons are there for other set-ups.
//!
//! Ellipses and rectangles are axis-aligned about their centre; a polygon takes any vertices
//! (simple, either winding, convex or not).

use glam::DVec2;

use super::geometry::{self, Hit, Obb};

/// The paper's wall height (mm).
pub const PAPER_WALL_HEIGHT_MM: f64 = 120.0;
/// The paper's ellipse semi-axes (mm): Ramanujan's formula gives 4.901 m circumference.
pub const PAPER_SEMI_MAJOR_MM: f64 = 900.0;
pub const PAPER_SEMI_MINOR_MM: f64 = 650.0;

/// The outline of an arena's wall.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ArenaShape {
    /// Axis-aligned ellipse with semi-axes along x and y.
    Ellipse { centre: DVec2, semi_x_mm: f64, semi_y_mm: f64 },
    /// Axis-aligned rectangle of the given full size.
    Rect { centre: DVec2, size_mm: DVec2 },
    /// Closed polygon (the last vertex joins the first).
    Polygon { vertices: Vec<DVec2> },
}

/// An arena: a wall outline and its height.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Arena {
    pub shape: ArenaShape,
    pub wall_height_mm: f64,
}

impl Arena {
    /// The paper's elliptical arena (0.90 m x 0.65 m semi-axes, 120 mm wall) centred at `centre`.
    pub fn paper_ellipse(centre: DVec2) -> Self {
        Self {
            shape: ArenaShape::Ellipse {
                centre,
                semi_x_mm: PAPER_SEMI_MAJOR_MM,
                semi_y_mm: PAPER_SEMI_MINOR_MM,
            },
            wall_height_mm: PAPER_WALL_HEIGHT_MM,
        }
    }

    /// The wall's length (mm); Ramanujan's approximation for the ellipse.
    pub fn perimeter_mm(&self) -> f64 {
        match &self.shape {
            ArenaShape::Ellipse { semi_x_mm, semi_y_mm, .. } => {
                geometry::ellipse_perimeter_mm(*semi_x_mm, *semi_y_mm)
            }
            ArenaShape::Rect { size_mm, .. } => 2.0 * (size_mm.x + size_mm.y),
            ArenaShape::Polygon { vertices } => {
                let n = vertices.len();
                (0..n).map(|i| vertices[i].distance(vertices[(i + 1) % n])).sum()
            }
        }
    }

    /// The wall's segments (rectangles and polygons; empty for the ellipse).
    fn edges(&self) -> Vec<(DVec2, DVec2)> {
        match &self.shape {
            ArenaShape::Ellipse { .. } => Vec::new(),
            ArenaShape::Rect { centre, size_mm } => {
                let c = Obb::new(*centre, 0.0, *size_mm / 2.0).corners();
                (0..4).map(|i| (c[i], c[(i + 1) % 4])).collect()
            }
            ArenaShape::Polygon { vertices } => {
                let n = vertices.len();
                (0..n).map(|i| (vertices[i], vertices[(i + 1) % n])).collect()
            }
        }
    }

    /// Whether a point is inside the wall (on the wall counts as inside).
    pub fn contains_point(&self, p: DVec2) -> bool {
        match &self.shape {
            ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => {
                let d = p - *centre;
                (d.x / semi_x_mm).powi(2) + (d.y / semi_y_mm).powi(2) <= 1.0
            }
            ArenaShape::Rect { centre, size_mm } => {
                let d = (p - *centre).abs();
                d.x <= size_mm.x / 2.0 && d.y <= size_mm.y / 2.0
            }
            ArenaShape::Polygon { vertices } => geometry::point_in_polygon(p, vertices),
        }
    }

    /// Whether a rectangle lies wholly inside the wall. For the convex shapes its corners
    /// decide; a concave polygon must also have no edge crossing the rectangle's sides.
    pub fn contains_obb(&self, obb: &Obb) -> bool {
        let corners = obb.corners();
        if !corners.iter().all(|c| self.contains_point(*c)) {
            return false;
        }
        match &self.shape {
            ArenaShape::Polygon { .. } => self.edges().iter().all(|(a, b)| {
                (0..4).all(|i| {
                    geometry::segment_segment(*a, *b, corners[i], corners[(i + 1) % 4]).is_none()
                })
            }),
            _ => true,
        }
    }

    /// A ray from inside the arena against its wall: the nearest hit.
    pub fn ray(&self, origin: DVec2, dir: DVec2) -> Option<Hit> {
        match &self.shape {
            ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => {
                geometry::ray_ellipse(origin, dir, *centre, *semi_x_mm, *semi_y_mm)
            }
            // The segments of `edges`, in its order, without building its list (a ray per
            // sonar ray and bounce).
            ArenaShape::Rect { centre, size_mm } => {
                let c = Obb::new(*centre, 0.0, *size_mm / 2.0).corners();
                geometry::nearest(
                    (0..4).filter_map(|i| geometry::ray_segment(origin, dir, c[i], c[(i + 1) % 4])),
                )
            }
            ArenaShape::Polygon { vertices } => {
                let n = vertices.len();
                geometry::nearest((0..n).filter_map(|i| {
                    geometry::ray_segment(origin, dir, vertices[i], vertices[(i + 1) % n])
                }))
            }
        }
    }

    /// Parameters `t` in [0, 1] where segment `p0`-`p1` crosses the wall, ascending.
    pub fn segment_crossings(&self, p0: DVec2, p1: DVec2) -> Vec<f64> {
        let mut ts = match &self.shape {
            ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => {
                geometry::segment_ellipse_crossings(p0, p1, *centre, *semi_x_mm, *semi_y_mm)
            }
            _ => self
                .edges()
                .into_iter()
                .filter_map(|(a, b)| geometry::segment_segment(p0, p1, a, b))
                .collect(),
        };
        ts.sort_by(f64::total_cmp);
        ts
    }
}
