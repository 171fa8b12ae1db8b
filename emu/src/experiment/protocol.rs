//! The protocols: which runs an experiment is made of, their seeds and their scenarios.
//!
//! The paper's protocol ("Results"): for each Alpha factor (normal, half, double) and each
//! mode (single, dual), `tests` tests of two robots learning at the same time, each in its own
//! elliptical arena. The sharing protocol goes past the paper: 1 to N robots sharing, each in
//! its own arena, every one hearing the others' carriers.
//!
//! Seeds: run (condition c, test k) has seed `derive_seed(base_seed, c << 16 | k)`, so adding
//! tests or conditions does not change the seeds of the others, and any slice of the runs
//! (a shard) is run exactly as in the whole.
//!
//! Placement (not in the paper): each robot starts at its arena's centre, facing a direction
//! drawn from the run's seed (uniform in whole degrees), so tests do not all start alike.

use crate::scenario::{RobotKind, RobotSpec, RomSource, Scenario};
use crate::sim::derive_seed;
use crate::world::{Arena, Pose};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The paper's Alpha factor settings, by their names in the paper (Alpha = e^x / Factor).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Factor {
    /// "normal Alpha": Factor 2.
    Normal,
    /// "half normal Alpha": Factor 4.
    Half,
    /// "twice normal Alpha": Factor 1.
    Double,
}

impl Factor {
    /// In the paper's table order.
    pub const ALL: [Factor; 3] = [Factor::Normal, Factor::Half, Factor::Double];

    /// Mode-switch bits 1..0 (docs/learner.md): 0 normal, 1 half, 2 double.
    pub fn switch_bits(self) -> u8 {
        match self {
            Factor::Normal => 0,
            Factor::Half => 1,
            Factor::Double => 2,
        }
    }

    /// The divisor the paper calls Factor.
    pub fn divisor(self) -> u32 {
        match self {
            Factor::Normal => 2,
            Factor::Half => 4,
            Factor::Double => 1,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Factor::Normal => "normal",
            Factor::Half => "half",
            Factor::Double => "double",
        }
    }

    pub fn parse(s: &str) -> Option<Factor> {
        Factor::ALL.into_iter().find(|f| f.name() == s)
    }
}

/// Single learning (IR silent) or dual (shared) learning: mode-switch bit 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    Single,
    Dual,
}

impl Mode {
    pub const ALL: [Mode; 2] = [Mode::Single, Mode::Dual];

    pub fn name(self) -> &'static str {
        match self {
            Mode::Single => "single",
            Mode::Dual => "dual",
        }
    }
}

/// One test condition: Factor, mode and the number of robots learning at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Condition {
    pub factor: Factor,
    pub mode: Mode,
    pub robots: usize,
}

impl Condition {
    /// The four mode switches of every robot in this condition.
    pub fn switches(&self) -> u8 {
        self.factor.switch_bits() | if self.mode == Mode::Dual { 4 } else { 0 }
    }

    /// e.g. `normal-dual-2`.
    pub fn label(&self) -> String {
        format!("{}-{}-{}", self.factor.name(), self.mode.name(), self.robots)
    }
}

/// Which experiment.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", tag = "kind")]
pub enum Design {
    /// The paper's: 3 Factors x 2 modes, two robots per test.
    Paper,
    /// Beyond the paper: 1 to `max_robots` robots sharing (dual mode) at one Factor.
    Sharing { max_robots: usize, factor: Factor },
}

/// Most robots the sharing protocol places (five carriers, five arenas).
pub const MAX_ROBOTS: usize = 5;

/// Everything that decides an experiment's results.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Protocol {
    pub design: Design,
    /// Robot time of each run, s.
    pub seconds: u32,
    /// Tests per condition.
    pub tests: u32,
    pub base_seed: u64,
    /// The learning robots' ROM: a builtin's name.
    pub rom: String,
}

impl Protocol {
    /// The paper's protocol with the paper's numbers: 300 s (figures 4-6 run to 300 s), 3 tests.
    pub fn paper() -> Protocol {
        Protocol {
            design: Design::Paper,
            seconds: 300,
            tests: 3,
            base_seed: 1998,
            rom: "learner".into(),
        }
    }

    /// The conditions in order.
    pub fn conditions(&self) -> Vec<Condition> {
        match self.design {
            Design::Paper => Factor::ALL
                .into_iter()
                .flat_map(|factor| Mode::ALL.map(|mode| Condition { factor, mode, robots: 2 }))
                .collect(),
            Design::Sharing { max_robots, factor } => (1..=max_robots)
                .map(|robots| Condition { factor, mode: Mode::Dual, robots })
                .collect(),
        }
    }

    /// Every run, in order; `index` numbers them from 0.
    pub fn runs(&self) -> Vec<RunSpec> {
        let mut out = Vec::new();
        for (c, condition) in self.conditions().into_iter().enumerate() {
            for test in 0..self.tests {
                let seed = derive_seed(self.base_seed, ((c as u64) << 16) | test as u64);
                out.push(RunSpec { index: out.len(), condition, test, seed });
            }
        }
        out
    }

    /// Checks the numbers a user gave.
    pub fn validate(&self) -> Result<(), String> {
        if self.seconds == 0 || self.seconds > 100_000 {
            return Err(format!("seconds must be 1 to 100000, not {}", self.seconds));
        }
        if self.tests == 0 || self.tests > 1000 {
            return Err(format!("tests must be 1 to 1000, not {}", self.tests));
        }
        if let Design::Sharing { max_robots, .. } = self.design {
            if !(1..=MAX_ROBOTS).contains(&max_robots) {
                return Err(format!("robots must be 1 to {MAX_ROBOTS}, not {max_robots}"));
            }
        }
        match crate::firmware::builtin(&self.rom) {
            Some(b) if b.kind == crate::firmware::BuiltinKind::Rom => Ok(()),
            _ => Err(format!("`{}` is not a builtin ROM", self.rom)),
        }
    }
}

/// One run of a protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunSpec {
    pub index: usize,
    pub condition: Condition,
    pub test: u32,
    pub seed: u64,
}

/// Centres of the arenas (mm): the paper's two side by side 2 m apart (as the embedded
/// scenario), a second row 1.5 m above, a fifth centred below. Walls stay at least 200 mm
/// apart and every pair of robots within 4.3 m, inside the link's 5 m range.
pub const ARENA_CENTRES_MM: [(f64, f64); MAX_ROBOTS] =
    [(-1000.0, 0.0), (1000.0, 0.0), (-1000.0, 1500.0), (1000.0, 1500.0), (0.0, -1500.0)];

/// Stream of a robot's start heading.
const HEADING_STREAM: u64 = 0xE000;

impl RunSpec {
    /// The scenario of this run: the embedded paper scenario (its infrared loss setting and
    /// arenas) with this run's seed, robots, switches and start headings.
    pub fn scenario(&self, protocol: &Protocol) -> Scenario {
        let mut s = Scenario::paper();
        s.name = format!("experiment run {} ({})", self.index, self.condition.label());
        s.seed = self.seed;
        s.duration_s = protocol.seconds as f64;
        let n = self.condition.robots.min(MAX_ROBOTS);
        s.arenas = ARENA_CENTRES_MM[..n]
            .iter()
            .map(|&(x, y)| Arena::paper_ellipse(DVec2::new(x, y)))
            .collect();
        s.robots = (0..n)
            .map(|i| {
                let (x, y) = ARENA_CENTRES_MM[i];
                let heading_deg = (derive_seed(self.seed, HEADING_STREAM + i as u64) % 360) as f64;
                RobotSpec {
                    kind: RobotKind::Learning,
                    rom: RomSource::Builtin(protocol.rom.clone()),
                    mode: self.condition.switches(),
                    pose: Pose::from_degrees(x, y, heading_deg),
                    ir_channel: Some(i as u8),
                    phase_t: None,
                    crystal_ppb: None,
                    arena: i,
                    line: 0,
                }
            })
            .collect();
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_protocol_has_18_runs_with_distinct_stable_seeds() {
        let p = Protocol::paper();
        let runs = p.runs();
        assert_eq!(runs.len(), 3 * 2 * 3);
        let mut seeds: Vec<u64> = runs.iter().map(|r| r.seed).collect();
        seeds.sort();
        seeds.dedup();
        assert_eq!(seeds.len(), 18);
        // More tests leave the first tests' seeds alone.
        let more = Protocol { tests: 5, ..p.clone() }.runs();
        for r in &runs {
            let same = more.iter().find(|m| m.condition == r.condition && m.test == r.test);
            assert_eq!(same.unwrap().seed, r.seed);
        }
        // Mode switches per the host contract: dual normal is 4, single double 2.
        let c = Condition { factor: Factor::Normal, mode: Mode::Dual, robots: 2 };
        assert_eq!(c.switches(), 4);
        let c = Condition { factor: Factor::Double, mode: Mode::Single, robots: 2 };
        assert_eq!(c.switches(), 2);
        let c = Condition { factor: Factor::Half, mode: Mode::Dual, robots: 2 };
        assert_eq!(c.switches(), 5);
    }

    #[test]
    fn scenarios_place_robots_on_their_own_channels_and_arenas() {
        let p = Protocol {
            design: Design::Sharing { max_robots: 5, factor: Factor::Normal },
            ..Protocol::paper()
        };
        let runs = p.runs();
        assert_eq!(runs.len(), 5 * 3);
        let five = runs.iter().find(|r| r.condition.robots == 5).unwrap();
        let s = five.scenario(&p);
        assert_eq!(s.robots.len(), 5);
        assert_eq!(s.arenas.len(), 5);
        for (i, r) in s.robots.iter().enumerate() {
            assert_eq!(r.ir_channel, Some(i as u8));
            assert_eq!(r.arena, i);
            assert_eq!(r.mode, 4);
        }
        // The world accepts the placement: each robot fits in its arena.
        let w = s.world();
        for i in 0..5 {
            assert!(w.obstruction(i, s.robots[i].pose).is_none());
        }
        // Every pair within the link's 5 m.
        for a in ARENA_CENTRES_MM {
            for b in ARENA_CENTRES_MM {
                assert!(((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt() < 4300.0);
            }
        }
    }
}
