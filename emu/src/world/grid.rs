//! A uniform grid over the robots, so that what one robot meets (rays, contacts, edges, the
//! line of sight) is looked for among the robots near it, not among all of them.
//!
//! The grid is a pure accelerator: every query returns a superset of the robots that can
//! pass the exact test its caller then applies to their current footprints, in ascending
//! index order, so the callers' results are those of the all-pairs loops bit for bit (tested
//! in `tests/world_grid.rs` against [`World`] without a grid). It is never saved: the
//! simulation builds it from the poses when it needs it (once per quantum for the sensors;
//! once per world step, kept up to date robot by robot, for the motion), so a loaded
//! snapshot or a pose changed by hand cannot leave it stale.
//!
//! Layout: a robot is registered in every cell that its bounding circle (about the
//! footprint's centre, radius the half diagonal), grown by [`PAD_MM`] and the builder's
//! slack, overlaps; cells are stored compressed (one offsets array, one entries array).
//! A robot that later leaves its registered cells (moved by more than the slack) or whose
//! circle lies outside the grid is an *outlier*, offered to every query.

use glam::DVec2;

use super::geometry::{Hit, Obb};
use super::Body;

/// Registration margin (mm) beyond the bounding circle: rounding in the ray walk is far
/// below it, so a ray through a footprint always visits a cell that lists the robot.
pub const PAD_MM: f64 = 1.0;

/// The smallest cell (mm): about two robot diameters (a 140 x 130 mm footprint has a
/// 191 mm bounding circle), so a robot sits in at most four cells.
pub const MIN_CELL_MM: f64 = 400.0;

/// Cells per robot at most (plus a floor): a sparse crowd in a huge arena gets bigger cells.
const CELLS_PER_ROBOT: usize = 16;
const MIN_CELLS: usize = 16;

/// Robot `i`'s footprint, its bounding circle and its registered cells.
#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    footprint: Option<Obb>,
    radius_mm: f64,
    /// Registered cell range (inclusive), or none for an outlier.
    cells: Option<[usize; 4]>,
    /// The rectangle (world mm) the registered cells cover, shrunk by the pad: while the
    /// bounding circle stays inside it, the registration holds.
    covered: [f64; 4],
}

/// The robots of a world in a uniform grid, with their footprints.
#[derive(Debug, Clone, Default)]
pub struct RobotGrid {
    origin: DVec2,
    cell_mm: f64,
    nx: usize,
    ny: usize,
    /// `entries[offsets[c]..offsets[c + 1]]` are the robots registered in cell `c`.
    offsets: Vec<u32>,
    entries: Vec<u32>,
    slots: Vec<Slot>,
    outliers: Vec<usize>,
    max_radius_mm: f64,
    /// Scratch for the build.
    fill: Vec<u32>,
}

impl RobotGrid {
    /// A grid over `robots` at their current poses; each registration covers `slack_mm` of
    /// later movement.
    pub fn build(robots: &[Body], slack_mm: f64) -> Self {
        let mut g = RobotGrid::default();
        g.rebuild(robots, slack_mm);
        g
    }

    /// [`RobotGrid::build`] into this grid's storage.
    pub fn rebuild(&mut self, robots: &[Body], slack_mm: f64) {
        let slack = if slack_mm.is_finite() { slack_mm.max(0.0) } else { 0.0 };
        self.slots.clear();
        self.outliers.clear();
        self.max_radius_mm = 0.0;
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for b in robots {
            let fp = b.footprint();
            let r = fp.half_mm.length();
            let finite = fp.centre.is_finite() && r.is_finite();
            if finite {
                lo = lo.min(fp.centre - r);
                hi = hi.max(fp.centre + r);
                self.max_radius_mm = self.max_radius_mm.max(r);
            }
            self.slots.push(Slot {
                footprint: finite.then_some(fp),
                radius_mm: r,
                cells: None,
                covered: [0.0; 4],
            });
        }
        let grow = PAD_MM + slack;
        if lo.x > hi.x {
            (lo, hi) = (DVec2::ZERO, DVec2::ONE);
        }
        lo -= grow;
        hi += grow;
        let size = (hi - lo).max(DVec2::ONE);
        let cap = (CELLS_PER_ROBOT * robots.len()).max(MIN_CELLS) as f64;
        let cell = MIN_CELL_MM.max((size.x * size.y / cap).sqrt()).max(size.max_element() / 4096.0);
        self.origin = lo;
        self.cell_mm = cell;
        self.nx = ((size.x / cell).ceil() as usize).max(1);
        self.ny = ((size.y / cell).ceil() as usize).max(1);
        let n_cells = self.nx * self.ny;
        // Count, then fill (a counting sort by cell).
        self.offsets.clear();
        self.offsets.resize(n_cells + 1, 0);
        for i in 0..self.slots.len() {
            let s = &mut self.slots[i];
            let Some(fp) = s.footprint else {
                self.outliers.push(i);
                continue;
            };
            let reg = s.radius_mm + grow;
            let Some(cells) = Self::range(
                self.origin,
                self.cell_mm,
                self.nx,
                self.ny,
                fp.centre - reg,
                fp.centre + reg,
            ) else {
                self.outliers.push(i);
                continue;
            };
            s.cells = Some(cells);
            let [x0, x1, y0, y1] = cells;
            s.covered = [
                self.origin.x + x0 as f64 * cell + PAD_MM,
                self.origin.x + (x1 + 1) as f64 * cell - PAD_MM,
                self.origin.y + y0 as f64 * cell + PAD_MM,
                self.origin.y + (y1 + 1) as f64 * cell - PAD_MM,
            ];
            for y in y0..=y1 {
                for x in x0..=x1 {
                    self.offsets[y * self.nx + x + 1] += 1;
                }
            }
        }
        for c in 0..n_cells {
            self.offsets[c + 1] += self.offsets[c];
        }
        self.entries.clear();
        self.entries.resize(self.offsets[n_cells] as usize, 0);
        let mut fill = std::mem::take(&mut self.fill);
        fill.clear();
        fill.extend_from_slice(&self.offsets[..n_cells]);
        for (i, s) in self.slots.iter().enumerate() {
            let Some([x0, x1, y0, y1]) = s.cells else { continue };
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let c = y * self.nx + x;
                    self.entries[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            }
        }
        self.fill = fill;
    }

    /// The inclusive cell range covering the rectangle `lo`..`hi`, if it lies inside the grid.
    fn range(
        origin: DVec2,
        cell: f64,
        nx: usize,
        ny: usize,
        lo: DVec2,
        hi: DVec2,
    ) -> Option<[usize; 4]> {
        let a = (lo - origin) / cell;
        let b = (hi - origin) / cell;
        if !(a.x >= 0.0 && a.y >= 0.0 && b.x < nx as f64 && b.y < ny as f64) {
            return None;
        }
        Some([a.x as usize, b.x as usize, a.y as usize, b.y as usize])
    }

    /// Robot `i` moved to `body`'s pose: its footprint is updated, and it becomes an outlier
    /// when its bounding circle left its registered cells.
    pub fn update(&mut self, i: usize, body: &Body) {
        let Some(s) = self.slots.get_mut(i) else { return };
        let fp = body.footprint();
        let r = fp.half_mm.length();
        let ok = fp.centre.is_finite() && r.is_finite();
        s.footprint = ok.then_some(fp);
        s.radius_mm = r;
        if ok {
            self.max_radius_mm = self.max_radius_mm.max(r);
        }
        let inside = ok
            && s.cells.is_some()
            && fp.centre.x - r >= s.covered[0]
            && fp.centre.x + r <= s.covered[1]
            && fp.centre.y - r >= s.covered[2]
            && fp.centre.y + r <= s.covered[3];
        if !inside && !self.outliers.contains(&i) {
            self.outliers.push(i);
        }
    }

    /// Robot `i`'s footprint at the pose the grid last saw (none when not finite).
    pub fn footprint(&self, i: usize) -> Option<&Obb> {
        self.slots.get(i).and_then(|s| s.footprint.as_ref())
    }

    /// The largest bounding-circle radius of any robot (mm).
    pub fn max_radius_mm(&self) -> f64 {
        self.max_radius_mm
    }

    /// Every robot whose footprint may come within `radius_mm` of `centre`, ascending,
    /// into `out` (cleared first).
    pub fn near(&self, centre: DVec2, radius_mm: f64, out: &mut Vec<usize>) {
        let r = radius_mm.max(0.0);
        self.rect(centre - r, centre + r, out);
    }

    /// Every robot whose footprint may overlap the rectangle `lo`..`hi`, ascending, into
    /// `out` (cleared first).
    pub fn rect(&self, lo: DVec2, hi: DVec2, out: &mut Vec<usize>) {
        out.clear();
        out.extend_from_slice(&self.outliers);
        if self.nx == 0 || !(lo.is_finite() && hi.is_finite()) {
            if !(lo.is_finite() && hi.is_finite()) {
                out.clear();
                out.extend(0..self.slots.len()); // no bound: everyone
            }
            return;
        }
        let a = ((lo - self.origin) / self.cell_mm).floor();
        let b = ((hi - self.origin) / self.cell_mm).floor();
        let clampx = |v: f64| v.clamp(0.0, (self.nx - 1) as f64) as usize;
        let clampy = |v: f64| v.clamp(0.0, (self.ny - 1) as f64) as usize;
        if b.x < 0.0 || b.y < 0.0 || a.x >= self.nx as f64 || a.y >= self.ny as f64 {
            out.sort_unstable();
            out.dedup();
            return;
        }
        let (x0, x1, y0, y1) = (clampx(a.x), clampx(b.x), clampy(a.y), clampy(b.y));
        for y in y0..=y1 {
            for x in x0..=x1 {
                let c = y * self.nx + x;
                let (s, e) = (self.offsets[c] as usize, self.offsets[c + 1] as usize);
                out.extend(self.entries[s..e].iter().map(|&i| i as usize));
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    /// The nearest robot footprint a ray from `origin` along unit `dir` meets closer than
    /// `limit_mm` (robot `exclude` left out); ties go to the lowest index, as in an
    /// all-pairs loop in index order with a strict `<`.
    pub fn ray(
        &self,
        origin: DVec2,
        dir: DVec2,
        exclude: Option<usize>,
        limit_mm: f64,
    ) -> Option<(Hit, usize)> {
        let mut best: Option<(Hit, usize)> = None;
        let offer = |i: usize, best: &mut Option<(Hit, usize)>| {
            if Some(i) == exclude {
                return;
            }
            let Some(h) = self.slots[i].footprint.and_then(|fp| fp.ray(origin, dir)) else {
                return;
            };
            if h.t_mm.partial_cmp(&limit_mm) != Some(std::cmp::Ordering::Less) {
                return;
            }
            let better = match best {
                None => true,
                Some((b, j)) => h.t_mm < b.t_mm || (h.t_mm == b.t_mm && i < *j),
            };
            if better {
                *best = Some((h, i));
            }
        };
        for &i in &self.outliers {
            offer(i, &mut best);
        }
        if self.nx == 0 || !(origin.is_finite() && dir.is_finite()) {
            if !(origin.is_finite() && dir.is_finite()) {
                for i in 0..self.slots.len() {
                    offer(i, &mut best);
                }
            }
            return best;
        }
        // Clip the ray to the grid's box (slabs).
        let lo = self.origin;
        let hi = self.origin + DVec2::new(self.nx as f64, self.ny as f64) * self.cell_mm;
        let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
        for (o, d, l, h) in [(origin.x, dir.x, lo.x, hi.x), (origin.y, dir.y, lo.y, hi.y)] {
            if d == 0.0 {
                if o < l || o > h {
                    return best;
                }
            } else {
                let (a, b) = ((l - o) / d, (h - o) / d);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        if t0 > t1 {
            return best;
        }
        // Amanatides & Woo's cell walk ("A fast voxel traversal algorithm", Eurographics 1987).
        let p = origin + dir * t0;
        let cell_of = |v: f64, o: f64, n: usize| {
            (((v - o) / self.cell_mm).floor()).clamp(0.0, (n - 1) as f64) as usize
        };
        let (mut cx, mut cy) = (cell_of(p.x, lo.x, self.nx), cell_of(p.y, lo.y, self.ny));
        let axis = |d: f64, c: usize, o: f64| -> (i64, f64, f64) {
            if d > 0.0 {
                let edge = o + (c + 1) as f64 * self.cell_mm;
                (1, edge, self.cell_mm / d)
            } else if d < 0.0 {
                let edge = o + c as f64 * self.cell_mm;
                (-1, edge, -self.cell_mm / d)
            } else {
                (0, f64::INFINITY, f64::INFINITY)
            }
        };
        let (sx, ex, dtx) = axis(dir.x, cx, lo.x);
        let (sy, ey, dty) = axis(dir.y, cy, lo.y);
        let mut tx = if sx == 0 { f64::INFINITY } else { (ex - origin.x) / dir.x };
        let mut ty = if sy == 0 { f64::INFINITY } else { (ey - origin.y) / dir.y };
        let mut entry = t0;
        loop {
            // A hit in a later cell lies at or beyond that cell's entry.
            if best.is_some_and(|(b, _)| entry > b.t_mm) || entry >= limit_mm {
                break;
            }
            let c = cy * self.nx + cx;
            let (s, e) = (self.offsets[c] as usize, self.offsets[c + 1] as usize);
            for &i in &self.entries[s..e] {
                offer(i as usize, &mut best);
            }
            if tx <= ty {
                entry = tx;
                tx += dtx;
                let n = cx as i64 + sx;
                if n < 0 || n >= self.nx as i64 || entry > t1 {
                    break;
                }
                cx = n as usize;
            } else {
                entry = ty;
                ty += dty;
                let n = cy as i64 + sy;
                if n < 0 || n >= self.ny as i64 || entry > t1 {
                    break;
                }
                cy = n as usize;
            }
        }
        best
    }
}
