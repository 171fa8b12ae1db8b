//! Geometry against hand-computed cases.

use glam::DVec2;
use robo80_emu::world::geometry::{self, Obb};
use robo80_emu::world::{Arena, ArenaShape};

#[test]
fn paper_ellipse_circumference_is_4_9_m_by_ramanujan() {
    // Hand: h = (250/1550)^2 = 0.0260146; 3h = 0.0780437; sqrt(4 - 3h) = 1.9803929;
    // C = pi * 1550 * (1 + 0.0780437 / 11.9803929) = 4869.469 * 1.0065143 = 4901.19 mm.
    let c = Arena::paper_ellipse(DVec2::ZERO).perimeter_mm();
    assert!((c - 4901.19).abs() < 0.05, "{c}");
    // The paper: 4.9 m.
    assert!((c - 4900.0).abs() < 4900.0 * 0.001);
}

#[test]
fn ramanujan_agrees_with_a_polyline_of_the_ellipse() {
    // Independent: sum of 200 000 chords of (900 cos t, 650 sin t); the chord sum is short
    // of the arc by about C * (dt)^2 / 24 * (curvature term), far under 0.001 mm.
    let n = 200_000;
    let pt = |k: usize| {
        let t = std::f64::consts::TAU * k as f64 / n as f64;
        DVec2::new(900.0 * t.cos(), 650.0 * t.sin())
    };
    let chords: f64 = (0..n).map(|k| pt(k).distance(pt(k + 1))).sum();
    assert!((chords - geometry::ellipse_perimeter_mm(900.0, 650.0)).abs() < 0.01);
}

#[test]
fn ray_from_the_ellipse_centre_meets_the_wall_at_the_polar_radius() {
    // r(theta) = a b / sqrt(b^2 cos^2 + a^2 sin^2): 900 on x, 650 on y, and at 45 degrees
    // 900 * 650 / sqrt(0.5 * 650^2 + 0.5 * 900^2) = 585000 / 785.0159 = 745.208 mm.
    let c = DVec2::new(300.0, -200.0);
    let hit = |deg: f64| {
        geometry::ray_ellipse(c, DVec2::from_angle(f64::to_radians(deg)), c, 900.0, 650.0).unwrap()
    };
    assert!((hit(0.0).t_mm - 900.0).abs() < 1e-9);
    assert!((hit(90.0).t_mm - 650.0).abs() < 1e-9);
    assert!((hit(45.0).t_mm - 745.208).abs() < 1e-3);
    // On the axis the wall's normal points straight back at the centre.
    assert!((hit(180.0).normal - DVec2::X).length() < 1e-12);
}

#[test]
fn ray_segment_hits_inside_and_misses_past_the_ends() {
    let (a, b) = (DVec2::new(10.0, -5.0), DVec2::new(10.0, 5.0));
    let h = geometry::ray_segment(DVec2::ZERO, DVec2::X, a, b).unwrap();
    assert_eq!(h.t_mm, 10.0);
    assert_eq!(h.normal, DVec2::new(-1.0, 0.0)); // facing the ray's origin
                                                 // Towards (10, 6): past the end at y = 5.
    assert!(geometry::ray_segment(DVec2::ZERO, DVec2::new(10.0, 6.0).normalize(), a, b).is_none());
    // Pointing away.
    assert!(geometry::ray_segment(DVec2::ZERO, -DVec2::X, a, b).is_none());
}

#[test]
fn ray_circle_from_outside_and_inside() {
    let c = DVec2::new(100.0, 0.0);
    assert!(
        (geometry::ray_circle(DVec2::ZERO, DVec2::X, c, 30.0).unwrap().t_mm - 70.0).abs() < 1e-12
    );
    // From the centre: the exit at the radius.
    assert!((geometry::ray_circle(c, DVec2::Y, c, 30.0).unwrap().t_mm - 30.0).abs() < 1e-12);
    // Passing 31 mm from the centre misses a 30 mm circle.
    assert!(geometry::ray_circle(DVec2::new(0.0, 31.0), DVec2::X, c, 30.0).is_none());
}

#[test]
fn rotated_rectangles_overlap_by_the_separating_axis_test() {
    let square = Obb::new(DVec2::ZERO, 0.0, DVec2::splat(10.0));
    // A diamond (45 degrees) of half side 10 reaches 10 * sqrt(2) = 14.142 mm along x:
    // centred at 24.0 its tip is at 9.858 (< 10: overlap); at 24.2 it is at 10.058 (clear).
    let diamond =
        |x: f64| Obb::new(DVec2::new(x, 0.0), std::f64::consts::FRAC_PI_4, DVec2::splat(10.0));
    assert!(square.overlaps(&diamond(24.0)));
    assert!(!square.overlaps(&diamond(24.2)));
    // Disc: the nearest point of the square to (15, 15) is the corner (10, 10), 7.071 away.
    assert!(square.overlaps_circle(DVec2::new(15.0, 15.0), 7.2));
    assert!(!square.overlaps_circle(DVec2::new(15.0, 15.0), 7.0));
}

#[test]
fn segment_spans_over_a_box_and_a_disc() {
    let square = Obb::new(DVec2::new(50.0, 0.0), 0.0, DVec2::splat(10.0));
    // Segment from x = 0 to 100 along y = 0 is over the box from x = 40 to 60.
    let (t0, t1) = square.segment_span(DVec2::ZERO, DVec2::new(100.0, 0.0)).unwrap();
    assert!((t0 - 0.4).abs() < 1e-12 && (t1 - 0.6).abs() < 1e-12);
    let (t0, t1) = geometry::segment_circle_span(
        DVec2::ZERO,
        DVec2::new(100.0, 0.0),
        DVec2::new(50.0, 0.0),
        20.0,
    )
    .unwrap();
    assert!((t0 - 0.3).abs() < 1e-12 && (t1 - 0.7).abs() < 1e-12);
    assert!(square.segment_span(DVec2::new(0.0, 20.0), DVec2::new(100.0, 20.0)).is_none());
}

#[test]
fn concave_polygon_contains_points_and_rectangles_correctly() {
    // An L: the square [0, 1000]^2 without its top-right quarter [500, 1000]^2.
    let l: Vec<DVec2> =
        [(0., 0.), (1000., 0.), (1000., 500.), (500., 500.), (500., 1000.), (0., 1000.)]
            .iter()
            .map(|&(x, y)| DVec2::new(x, y))
            .collect();
    assert!(geometry::point_in_polygon(DVec2::new(250.0, 750.0), &l));
    assert!(!geometry::point_in_polygon(DVec2::new(750.0, 750.0), &l));
    assert!(!geometry::polygon_self_intersects(&l));
    let arena = Arena { shape: ArenaShape::Polygon { vertices: l }, wall_height_mm: 120.0 };
    assert!(arena.contains_obb(&Obb::new(DVec2::new(250.0, 250.0), 0.0, DVec2::splat(100.0))));
    // A thin bar along the anti-diagonal through (510, 510), 566 mm long and 10 mm wide:
    // its ends, near (710, 310) and (310, 710), are inside the L, but its middle lies in the
    // missing quarter. Corners alone would accept it; the edge-crossing check must not.
    let bar =
        Obb::new(DVec2::new(510.0, 510.0), -std::f64::consts::FRAC_PI_4, DVec2::new(283.0, 5.0));
    let vertices = match &arena.shape {
        ArenaShape::Polygon { vertices } => vertices.clone(),
        _ => unreachable!(),
    };
    assert!(bar.corners().iter().all(|c| geometry::point_in_polygon(*c, &vertices)));
    assert!(!arena.contains_obb(&bar));
    assert!(!arena.contains_obb(&Obb::new(DVec2::new(500.0, 500.0), 0.0, DVec2::splat(50.0))));
    // A bow tie crosses itself.
    let bow: Vec<DVec2> = [(0., 0.), (10., 10.), (10., 0.), (0., 10.)]
        .iter()
        .map(|&(x, y)| DVec2::new(x, y))
        .collect();
    assert!(geometry::polygon_self_intersects(&bow));
}
