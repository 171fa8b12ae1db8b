//! Static obstacles standing in an arena: boxes (oriented rectangles) and cylinders.

use glam::DVec2;

use super::geometry::{self, Hit, Obb};

/// A static obstacle and its height (mm); heights matter for the infrared line of sight.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Obstacle {
    /// A box: centre, full size along its own axes, rotation (radians, counter-clockwise).
    Box { centre: DVec2, size_mm: DVec2, angle_rad: f64, height_mm: f64 },
    /// An upright cylinder.
    Cylinder { centre: DVec2, radius_mm: f64, height_mm: f64 },
}

impl Obstacle {
    pub fn height_mm(&self) -> f64 {
        match self {
            Obstacle::Box { height_mm, .. } | Obstacle::Cylinder { height_mm, .. } => *height_mm,
        }
    }

    fn obb(centre: DVec2, size_mm: DVec2, angle_rad: f64) -> Obb {
        Obb::new(centre, angle_rad, size_mm / 2.0)
    }

    /// Whether the obstacle overlaps a rectangle (a robot's footprint).
    pub fn overlaps_obb(&self, body: &Obb) -> bool {
        match self {
            Obstacle::Box { centre, size_mm, angle_rad, .. } => {
                Self::obb(*centre, *size_mm, *angle_rad).overlaps(body)
            }
            Obstacle::Cylinder { centre, radius_mm, .. } => {
                body.overlaps_circle(*centre, *radius_mm)
            }
        }
    }

    /// A ray from outside against the obstacle.
    // Inline: a call per obstacle per ray cast (three poles: 2.4 million calls in 20 s of
    // two Dwarfs); inlined into the cast with `ray_circle`, 2.6 % fewer of their instructions.
    #[inline]
    pub fn ray(&self, origin: DVec2, dir: DVec2) -> Option<Hit> {
        match self {
            Obstacle::Box { centre, size_mm, angle_rad, .. } => {
                Self::obb(*centre, *size_mm, *angle_rad).ray(origin, dir)
            }
            Obstacle::Cylinder { centre, radius_mm, .. } => {
                geometry::ray_circle(origin, dir, *centre, *radius_mm)
            }
        }
    }

    /// The span of `t` in [0, 1] of segment `p0`-`p1` over the obstacle's footprint.
    pub fn segment_span(&self, p0: DVec2, p1: DVec2) -> Option<(f64, f64)> {
        match self {
            Obstacle::Box { centre, size_mm, angle_rad, .. } => {
                Self::obb(*centre, *size_mm, *angle_rad).segment_span(p0, p1)
            }
            Obstacle::Cylinder { centre, radius_mm, .. } => {
                geometry::segment_circle_span(p0, p1, *centre, *radius_mm)
            }
        }
    }
}
