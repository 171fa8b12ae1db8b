//! "What would this set latch here?": the world's echo profile for a robot's sonar sets, fed
//! through the real sonar controller (registers, decaying threshold, clipping, noise) for a
//! number of pings. The engine behind `robo80 sonar`.
//!
//! ```
//! use robo80_emu::sonar_probe::{flat_wall, Probe};
//! use robo80_emu::world::Material;
//!
//! // A painted wall 300 mm in front of the forward set, met head on: it reads 300 mm.
//! let (world, robot) = flat_wall(300.0, 0.0, Material::Painted);
//! let r = Probe::learning().read(&world, robot, 10, 1);
//! assert_eq!(r[0].detected, 10);
//! assert!((r[0].mean_range_mm.unwrap() - 300.0).abs() < 5.0);
//! ```

use crate::sim::ECHO_MV_PER_UNIT;
use crate::time::Tstates;
use crate::world::{Arena, ArenaShape, Chassis, Material, Pose, SonarParams, Transducer, World};
use glam::DVec2;
use robo80_peripherals::dwarf::DWARF_FRONT_END;
use robo80_peripherals::sonar::{Echo, EchoProfile, FrontEnd, Sonar, SonarSet};
use robo80_peripherals::Device;

/// A robot's sonar: where its sets sit, and the front end behind them.
#[derive(Debug, Clone)]
pub struct Probe {
    pub names: Vec<&'static str>,
    pub transducers: Vec<Transducer>,
    pub front_end: FrontEnd,
    pub params: SonarParams,
}

/// What one set latched over a number of pings.
#[derive(Debug, Clone, PartialEq)]
pub struct SetReading {
    pub set: &'static str,
    pub pings: u32,
    /// Pings that latched an echo (the rest timed out).
    pub detected: u32,
    /// Mean, smallest and largest latched range over the detected pings (mm).
    pub mean_range_mm: Option<f64>,
    pub min_range_mm: Option<f64>,
    pub max_range_mm: Option<f64>,
}

impl SetReading {
    /// Share of pings that latched something.
    pub fn detection_rate(&self) -> f64 {
        if self.pings == 0 {
            0.0
        } else {
            f64::from(self.detected) / f64::from(self.pings)
        }
    }
}

impl Probe {
    /// The learning robot's three sets and front end.
    pub fn learning() -> Self {
        Probe {
            names: vec!["forward", "front-left", "front-right"],
            transducers: Transducer::learning_robot().to_vec(),
            front_end: FrontEnd::default(),
            params: SonarParams::default(),
        }
    }

    /// The Seven Dwarf's two pairs and their 4-cycle front end.
    pub fn dwarf() -> Self {
        Probe {
            names: vec!["left", "right"],
            transducers: Transducer::dwarf().to_vec(),
            front_end: DWARF_FRONT_END,
            params: SonarParams::default(),
        }
    }

    /// The echo profile (in mV at the comparator) set `k` of robot `robot` hears.
    pub fn profile(&self, world: &World, robot: usize, k: usize) -> EchoProfile {
        let mut echoes = Vec::new();
        world.echo_profile(robot, &self.transducers[k], &self.params, &mut echoes);
        EchoProfile {
            echoes: echoes
                .iter()
                .map(|e| Echo {
                    range_mm: e.range_mm,
                    amplitude_mv: e.amplitude * ECHO_MV_PER_UNIT,
                })
                .collect(),
        }
    }

    /// Each set pinged `pings` times through the sonar controller, noise from `seed`:
    /// per set, per ping, the latched range (mm) or `None` for a time-out.
    pub fn pings(
        &self,
        world: &World,
        robot: usize,
        pings: u32,
        seed: u64,
    ) -> Vec<Vec<Option<f64>>> {
        let mut sonar = Sonar::new(self.front_end, seed);
        let mut t = Tstates::ZERO;
        (0..self.transducers.len())
            .map(|k| {
                // The controller has three sets; a Dwarf's pairs use the first two.
                let set = SonarSet::ALL[k.min(2)];
                let _ = sonar.set_echo_profile(set, self.profile(world, robot, k));
                (0..pings)
                    .map(|_| {
                        sonar.write(Sonar::CTRL, START | set as u8, t);
                        let done = sonar.next_event_t().unwrap_or(t);
                        sonar.advance_to(done);
                        let status = sonar.read(Sonar::STATUS, done);
                        let lo = sonar.read(Sonar::RANGE_LO, done);
                        let hi = sonar.read(Sonar::RANGE_HI, done);
                        sonar.write(Sonar::STATUS, DONE, done);
                        t = done + 1;
                        (status & TIMEOUT == 0).then(|| {
                            self.front_end.ticks_to_mm(u32::from(u16::from_le_bytes([lo, hi])))
                        })
                    })
                    .collect()
            })
            .collect()
    }

    /// [`Probe::pings`] summed up per set.
    pub fn read(&self, world: &World, robot: usize, pings: u32, seed: u64) -> Vec<SetReading> {
        self.pings(world, robot, pings, seed)
            .iter()
            .enumerate()
            .map(|(k, got)| {
                let ranges: Vec<f64> = got.iter().flatten().copied().collect();
                let n = ranges.len();
                SetReading {
                    set: self.names[k],
                    pings,
                    detected: n as u32,
                    mean_range_mm: (n > 0).then(|| ranges.iter().sum::<f64>() / n as f64),
                    min_range_mm: ranges.iter().copied().reduce(f64::min),
                    max_range_mm: ranges.iter().copied().reduce(f64::max),
                }
            })
            .collect()
    }
}

const START: u8 = 0x04;
const DONE: u8 = 0x40;
const TIMEOUT: u8 = 0x20;

/// Half the side of the box that holds the flat wall (mm): its other walls are 10 m away,
/// beyond anything the model traces.
const FAR_MM: f64 = 10_000.0;

/// A flat wall of `material` with the learning robot in front of it: its forward set
/// `distance_mm` from the wall along the wall's normal, its heading `incidence_deg` off the
/// normal (positive: turned counter-clockwise, so the wall lies to its right). The wall is
/// the line x = 0, the robot on the negative side. Returns the world and the robot's index.
pub fn flat_wall(distance_mm: f64, incidence_deg: f64, material: Material) -> (World, usize) {
    flat_wall_for(
        Chassis::LEARNING,
        Transducer::learning_robot()[0],
        distance_mm,
        incidence_deg,
        material,
    )
}

/// [`flat_wall`] for any chassis; `reference` is the transducer whose distance is given.
pub fn flat_wall_for(
    chassis: Chassis,
    reference: Transducer,
    distance_mm: f64,
    incidence_deg: f64,
    material: Material,
) -> (World, usize) {
    let mut world = World::new(
        vec![Arena {
            shape: ArenaShape::Rect {
                centre: DVec2::new(-FAR_MM, 0.0),
                size_mm: DVec2::splat(2.0 * FAR_MM),
            },
            wall_height_mm: 120.0,
        }],
        vec![],
    );
    world.materials.arenas = vec![material];
    let heading = incidence_deg.to_radians();
    let at = DVec2::new(-distance_mm, 0.0);
    let axle = at - DVec2::from_angle(heading).rotate(reference.position_mm);
    let robot = world.add_robot(chassis, Pose::new(axle.x, axle.y, heading), 0);
    (world, robot)
}

/// Incidence bins of [`ellipse_survey`] (degrees, lower edges; the last is open).
pub const INCIDENCE_BINS_DEG: [f64; 5] = [0.0, 10.0, 20.0, 30.0, 40.0];

/// The paper's ellipse, surveyed from random poses (the measurement of issue 8).
#[derive(Debug, Clone, PartialEq)]
pub struct Survey {
    pub poses: u32,
    pub pings: u32,
    /// Per incidence bin: poses in it, forward pings, forward pings that timed out.
    pub bins: [(u32, u32, u32); 5],
    /// The same for the poses whose forward axis meets the wall within the paper's 1 m
    /// range (farther, a time-out is what the set should report).
    pub bins_in_range: [(u32, u32, u32); 5],
    /// Poses whose body centre is within 200 mm of the wall, and among their scans (one
    /// ping of each set) those where all three sets timed out.
    pub near_poses: u32,
    pub near_scans: u32,
    pub near_silent_scans: u32,
}

/// Random poses (uniform over the paper's ellipse, the footprint inside the wall, any
/// heading) of a learning robot; at each, `pings` pings of every set. The incidence is the
/// angle between the forward set's axis and the wall's normal where that axis meets the wall.
pub fn ellipse_survey(poses: u32, pings: u32, seed: u64, material: Material) -> Survey {
    use rand_core::{RngCore, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut uniform = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let arena = Arena::paper_ellipse(DVec2::ZERO);
    let mut world = World::new(vec![arena.clone()], vec![]);
    world.materials.arenas = vec![material];
    let robot = world.add_robot(Chassis::LEARNING, Pose::default(), 0);
    let probe = Probe::learning();
    let mut s = Survey {
        poses,
        pings,
        bins: [(0, 0, 0); 5],
        bins_in_range: [(0, 0, 0); 5],
        near_poses: 0,
        near_scans: 0,
        near_silent_scans: 0,
    };
    let mut done = 0;
    let mut k = 0u64;
    while done < poses {
        k += 1;
        let x = (uniform() * 2.0 - 1.0) * 900.0;
        let y = (uniform() * 2.0 - 1.0) * 650.0;
        let pose = Pose::new(x, y, uniform() * std::f64::consts::TAU);
        if world.obstruction(robot, pose).is_some() || !arena.contains_point(pose.position()) {
            continue;
        }
        world.robots[robot].pose = pose;
        done += 1;
        let fwd = probe.transducers[0];
        let origin = pose.to_world(fwd.position_mm);
        let dir = DVec2::from_angle(pose.heading_rad + fwd.angle_rad);
        let hit = arena.ray(origin, dir);
        let incidence =
            hit.map_or(90.0, |h| (-dir.dot(h.normal)).clamp(-1.0, 1.0).acos().to_degrees());
        let in_range = hit.is_some_and(|h| h.t_mm <= 1000.0);
        let bin = INCIDENCE_BINS_DEG.iter().rposition(|&b| incidence >= b).unwrap_or(0);
        let got = probe.pings(&world, robot, pings, seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        s.bins[bin].0 += 1;
        s.bins[bin].1 += pings;
        let timeouts = got[0].iter().filter(|r| r.is_none()).count() as u32;
        s.bins[bin].2 += timeouts;
        if in_range {
            s.bins_in_range[bin].0 += 1;
            s.bins_in_range[bin].1 += pings;
            s.bins_in_range[bin].2 += timeouts;
        }
        let centre = world.robots[robot].footprint().centre;
        let near = (0..72).any(|i| {
            let d = DVec2::from_angle(f64::from(i) * 5f64.to_radians());
            arena.ray(centre, d).is_some_and(|h| h.t_mm <= 200.0)
        });
        if near {
            s.near_poses += 1;
            s.near_scans += pings;
            s.near_silent_scans += (0..pings as usize)
                .filter(|&p| got.iter().all(|set| set[p].is_none()))
                .count() as u32;
        }
    }
    s
}
