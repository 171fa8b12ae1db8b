//! `paths.svg` in a results folder: the arenas, obstacles and every robot's path, drawn to
//! scale (1 mm = 1 SVG unit, y up as in the world), one colour per robot.

use robo80_emu::sim::Sim;
use robo80_emu::world::{ArenaShape, Obstacle};
use std::fmt::Write as _;

const COLOURS: [&str; 6] = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf"];

/// The SVG text of `sim`'s arenas and robot paths (from its pose log).
pub fn paths_svg(sim: &Sim) -> String {
    // Bounds of everything drawn.
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    let mut grow = |x: f64, y: f64| {
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    };
    for a in &sim.world.arenas {
        match &a.shape {
            ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => {
                grow(centre.x - semi_x_mm, centre.y - semi_y_mm);
                grow(centre.x + semi_x_mm, centre.y + semi_y_mm);
            }
            ArenaShape::Rect { centre, size_mm } => {
                grow(centre.x - size_mm.x / 2.0, centre.y - size_mm.y / 2.0);
                grow(centre.x + size_mm.x / 2.0, centre.y + size_mm.y / 2.0);
            }
            ArenaShape::Polygon { vertices } => vertices.iter().for_each(|v| grow(v.x, v.y)),
        }
    }
    for p in &sim.poses {
        grow(p.x_mm, p.y_mm);
    }
    if x0 > x1 {
        (x0, y0, x1, y1) = (-1000.0, -1000.0, 1000.0, 1000.0);
    }
    let m = 50.0;
    let (w, h) = (x1 - x0 + 2.0 * m, y1 - y0 + 2.0 * m);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"{:.0} {:.0} {w:.0} {h:.0}\" width=\"{:.0}\" height=\"{:.0}\">",
        x0 - m,
        -(y1 + m),
        w / 4.0,
        h / 4.0
    );
    s.push_str("<title>robo80: robot paths (mm, y up)</title>\n<g transform=\"scale(1,-1)\" fill=\"none\" stroke-width=\"8\">\n");
    for a in &sim.world.arenas {
        let _ = match &a.shape {
            ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } => writeln!(
                s,
                "<ellipse cx=\"{:.1}\" cy=\"{:.1}\" rx=\"{semi_x_mm:.1}\" ry=\"{semi_y_mm:.1}\" stroke=\"#555\"/>",
                centre.x, centre.y
            ),
            ArenaShape::Rect { centre, size_mm } => writeln!(
                s,
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" stroke=\"#555\"/>",
                centre.x - size_mm.x / 2.0,
                centre.y - size_mm.y / 2.0,
                size_mm.x,
                size_mm.y
            ),
            ArenaShape::Polygon { vertices } => {
                let pts: Vec<String> = vertices.iter().map(|v| format!("{:.1},{:.1}", v.x, v.y)).collect();
                writeln!(s, "<polygon points=\"{}\" stroke=\"#555\"/>", pts.join(" "))
            }
        };
    }
    for o in &sim.world.obstacles {
        let _ = match o {
            Obstacle::Cylinder { centre, radius_mm, .. } => writeln!(
                s,
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{radius_mm:.1}\" fill=\"#bbb\" stroke=\"#555\"/>",
                centre.x, centre.y
            ),
            Obstacle::Box { centre, size_mm, angle_rad, .. } => writeln!(
                s,
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" transform=\"rotate({:.2} {:.1} {:.1})\" fill=\"#bbb\" stroke=\"#555\"/>",
                centre.x - size_mm.x / 2.0,
                centre.y - size_mm.y / 2.0,
                size_mm.x,
                size_mm.y,
                angle_rad.to_degrees(),
                centre.x,
                centre.y
            ),
        };
    }
    for (i, r) in sim.robots.iter().enumerate() {
        let pts: Vec<String> = sim
            .poses
            .iter()
            .filter(|p| p.robot == i)
            .map(|p| format!("{:.1},{:.1}", p.x_mm, p.y_mm))
            .collect();
        let colour = COLOURS[i % COLOURS.len()];
        let _ = writeln!(
            s,
            "<polyline points=\"{}\" stroke=\"{colour}\" stroke-opacity=\"0.6\"><title>{}</title></polyline>",
            pts.join(" "),
            r.name
        );
    }
    s.push_str("</g>\n</svg>\n");
    s
}
