//! The simulation: the world and every robot advanced in lockstep on one clock.
//!
//! Time advances in quanta of [`QUANTUM_T`] T-states (0.4 ms). In each quantum:
//!
//! 1. every robot's electronics run to the quantum's end; a sonar ping asks the world, at the
//!    ping's own T-state, what the set hears from the robot's pose at the quantum's start
//!    (robots move at most 0.4 mm in a quantum), with the direct pulses of other robots'
//!    pings of earlier quanta in it (cross-talk, [`crate::world::crosstalk`]); when the
//!    quantum ends its pings reach the sets still listening. Robots near each other (within
//!    one quantum's flight, [`NEAR_MM`]) run their quantum again, from a copy, knowing the
//!    pings of this quantum that reach them before it ends ([`QuantumRun::run`]);
//! 2. the infrared bits each transmitter keyed in the quantum go to every robot whose
//!    receiver hears it (clear line of sight, carrier above the squelch:
//!    [`crate::world::infrared`], "Range"), each through its link's error process (the geometry's DPSK bit error
//!    probability and the link's bursty Gilbert-Elliott state). A quantum is shorter than half
//!    a bit (3,333 T), so every bit reaches its receivers before its mid-bit sample: the
//!    lockstep adds no delay to the link;
//! 3. the world moves every robot at its wheel speeds for the quantum, as far as its contacts
//!    allow ([`crate::world::contact`]); a robot held back has the ground speeds under its
//!    wheels applied to its motors (the tyres pull the wheels towards them with at most their
//!    traction), so a robot pushing a wall has slipping or stalled wheels and a raised motor
//!    current. Each contact that begins is a collision event with its point and normal speed.
//!
//! The robots are independent within a quantum but for near robots' pings (they share the
//! world, which only the third phase changes), so phase 1 may run on several threads; the
//! results are the same bit for bit whatever the thread count and the robots' order.
//!
//! Randomness: each robot's devices have their own streams (from the scenario seed and the
//! robot's index), and each link has its own; adding a robot does not shift anyone's stream.

use crate::board::{Board, LearnerConfig, LearningRobot, SevenDwarf, Surroundings};
use crate::firmware::{self, BuiltinKind};
use crate::scenario::{line_note, RobotKind, RomSource, Scenario};
use crate::time::Tstates;
use crate::world::crosstalk::{self, Ping};
use crate::world::{
    self, GilbertElliott, IrParams, RobotGrid, SonarParams, Transducer, WheelSpeeds, World,
};
use glam::DVec2;
use rand_pcg::Pcg32;
use robo80_peripherals::dwarf::DwarfClock;
use robo80_peripherals::ir::IrBit;
use robo80_peripherals::sonar::acoustics::{WALL_REF_MM, WALL_REF_MV};
use robo80_peripherals::sonar::{Echo, EchoProfile, SonarSet};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Fewer robots than this are looked up all-pairs: a grid rebuilt twice per quantum costs
/// more than trying a handful of robots (the results are the same either way).
pub const GRID_MIN_ROBOTS: usize = 8;

/// One lockstep quantum: 3,200 T = 0.4 ms, under half a bit at 1200 baud (3,333 T).
pub const QUANTUM_T: u64 = 3_200;

/// The world's echo amplitude 1.0 is a perfect mirror 0.5 m away without absorption; the
/// sonar front end's wall echo is 1000 mV at 100 mm falling as 1/r, so 200 mV at 0.5 m.
pub const ECHO_MV_PER_UNIT: f64 = WALL_REF_MV * WALL_REF_MM / 500.0;

/// Names of the firmware counters a summary reads (when the ROM's symbols have them): packets
/// sent, received, lost, bad; own evaluations; received records applied (docs/learner.md).
const SUMMARY_COUNTERS: [&str; 6] =
    ["pkt_tx", "pkt_rx", "pkt_lost", "pkt_bad", "evals", "rec_applied"];

/// A robot's electronics. (Not serde: snapshots go through `snapshot::schema`.)
#[derive(Clone, Debug)]
pub enum Machine {
    Learning(Box<LearningRobot>),
    Dwarf(Box<SevenDwarf>),
}

impl Machine {
    fn wheel_speeds(&mut self) -> WheelSpeeds {
        let (l, r) = Board::wheel_speeds_mm_s(self);
        WheelSpeeds::new(l, r)
    }
}

/// Dispatch to the board inside: the simulation sees only [`Board`].
macro_rules! each_board {
    ($self:ident, $b:ident => $e:expr) => {
        match $self {
            Machine::Learning($b) => $e,
            Machine::Dwarf($b) => $e,
        }
    };
}

impl Board for Machine {
    fn run_until<S: Surroundings>(&mut self, until: Tstates, env: &mut S) {
        each_board!(self, b => Board::run_until(b.as_mut(), until, env))
    }
    fn now(&self) -> Tstates {
        each_board!(self, b => Board::now(b.as_ref()))
    }
    fn wheel_speeds_mm_s(&mut self) -> (f64, f64) {
        each_board!(self, b => Board::wheel_speeds_mm_s(b.as_mut()))
    }
    fn apply_ground_speeds(&mut self, ground: (f64, f64), traction_n: f64, dt_s: f64) {
        each_board!(self, b => Board::apply_ground_speeds(b.as_mut(), ground, traction_n, dt_s))
    }
    fn take_ir_bits(&mut self, until: Tstates) -> Vec<IrBit> {
        each_board!(self, b => Board::take_ir_bits(b.as_mut(), until))
    }
    fn receive_ir_bits(&mut self, bits: &[IrBit]) {
        each_board!(self, b => Board::receive_ir_bits(b.as_mut(), bits))
    }
    fn sonar_sets(&self) -> &'static [SonarSet] {
        each_board!(self, b => Board::sonar_sets(b.as_ref()))
    }
    fn transducers(&self) -> Vec<Transducer> {
        each_board!(self, b => Board::transducers(b.as_ref()))
    }
    fn peek(&self, addr: u16) -> Option<u8> {
        each_board!(self, b => Board::peek(b.as_ref(), addr))
    }
    fn listening(&self) -> Option<(SonarSet, Tstates)> {
        each_board!(self, b => Board::listening(b.as_ref()))
    }
    fn hear_late(&mut self, set: SonarSet, echoes: &[Echo]) {
        each_board!(self, b => Board::hear_late(b.as_mut(), set, echoes))
    }
}

/// One robot of the simulation.
#[derive(Clone, Debug)]
pub struct SimRobot {
    pub name: String,
    pub kind: RobotKind,
    pub machine: Machine,
    /// Sonar transducers in the order of the board's sets.
    pub transducers: Vec<Transducer>,
    /// The firmware's symbols (name -> address), for reading its variables.
    pub symbols: BTreeMap<String, u16>,
    /// The infrared bits this robot keyed, oldest first (the first [`IR_LOG_BITS`]).
    pub ir_tx_log: Vec<IrBit>,
}

/// Bits kept in each robot's infrared transmit log (about 100 s of continuous sending).
pub const IR_LOG_BITS: usize = 120_000;

impl SimRobot {
    /// The value of symbol `name` in the ROM's symbol table (an address or an EQU constant).
    pub fn symbol(&self, name: &str) -> Option<u16> {
        self.symbols.get(name).copied()
    }

    /// A 16-bit little-endian firmware variable by name (learning robots only).
    pub fn read_u16(&self, name: &str) -> Option<u16> {
        self.read_u16_array(name, 1).map(|v| v[0])
    }

    /// A signed 16-bit little-endian firmware variable by name.
    pub fn read_i16(&self, name: &str) -> Option<i16> {
        self.read_u16(name).map(|v| v as i16)
    }

    /// `n` consecutive 16-bit little-endian words from symbol `name` on.
    pub fn read_u16_array(&self, name: &str, n: usize) -> Option<Vec<u16>> {
        let base = *self.symbols.get(name)?;
        (0..n)
            .map(|k| {
                let a = base.wrapping_add(2 * k as u16);
                Some(u16::from_le_bytes([
                    self.machine.peek(a)?,
                    self.machine.peek(a.wrapping_add(1))?,
                ]))
            })
            .collect()
    }

    /// `n` consecutive signed 16-bit words from symbol `name` on (e.g. the learner's `prob`).
    pub fn read_i16_array(&self, name: &str, n: usize) -> Option<Vec<i16>> {
        self.read_u16_array(name, n).map(|v| v.into_iter().map(|w| w as i16).collect())
    }
}

/// One direction of an infrared link and its error process.
///
/// Links are made when first needed ([`Sim::link`]): a link is the same whenever it is
/// made, since nothing touches it until its first bit (see [`Sim::exchange_ir`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    pub tx: usize,
    pub rx: usize,
    pub loss: GilbertElliott,
    pub(crate) rng: Pcg32,
    /// The bit period the loss chain was last advanced to.
    pub(crate) period: Option<u64>,
    pub bits_sent: u64,
    pub bits_flipped: u64,
}

/// What happened, for the events file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    pub t: Tstates,
    pub robot: usize,
    pub what: String,
}

/// One row of the pose log.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseRecord {
    pub t: Tstates,
    pub robot: usize,
    pub x_mm: f64,
    pub y_mm: f64,
    pub heading_deg: f64,
    pub left_mm_s: f64,
    pub right_mm_s: f64,
}

/// How a run is carried out (none of it changes the results).
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct SimOptions {
    /// Threads for the robots' electronics (1 = all on the caller's thread).
    pub threads: usize,
    /// Pose log period (T-states).
    pub record_period_t: u64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions { threads: 1, record_period_t: Tstates::from_ms(100).0 }
    }
}

/// A scenario that cannot be built into a simulation (the robot's line in its scenario file
/// where it came from one).
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("robot {robot}{}: unknown builtin `{name}`; builtins: {known}", line_note(*.line))]
    UnknownBuiltin { robot: usize, line: usize, name: String, known: String },
    #[error("robot {robot}{}: builtin `{name}` is not a {wanted}", line_note(*.line))]
    WrongBuiltin { robot: usize, line: usize, name: String, wanted: &'static str },
    #[error("robot {robot}{}: {path}: {err}", line_note(*.line))]
    Rom { robot: usize, line: usize, path: String, err: String },
    #[error("robot {robot}{}: {err}", line_note(*.line))]
    Board { robot: usize, line: usize, err: crate::board::BoardError },
}

/// The world and its robots on one clock.
/// (Not serde: a snapshot is `snapshot::schema`, converted in `snapshot::convert`.)
#[derive(Clone, Debug)]
pub struct Sim {
    pub world: World,
    pub robots: Vec<SimRobot>,
    /// The infrared links made so far (every link that has carried a bit; all of them after
    /// [`Sim::set_all_pairs`]), in the order they were made. Every other direction between
    /// two learning robots is in the state [`Sim::link`] makes it in.
    pub links: Vec<Link>,
    /// The scenario's loss process, every link's before its state is drawn
    /// ([`crate::scenario::Scenario::ir_loss`]).
    pub(crate) link_loss: GilbertElliott,
    pub now: Tstates,
    pub sonar_params: SonarParams,
    pub ir_params: IrParams,
    pub events: Vec<Event>,
    pub poses: Vec<PoseRecord>,
    pub options: SimOptions,
    pub seed: u64,
    pub(crate) next_record_t: u64,
    /// Sonar pings of earlier quanta still in flight: every robot's sets hear them
    /// (cross-talk, [`crosstalk`]).
    pub pings: Vec<Ping>,
    /// Pings sent in the quantum under way (audible from the next one).
    pub(crate) new_pings: Vec<Ping>,
    /// The end of a quantum a probed run left open (its robots not all run yet).
    open_quantum_end: Option<Tstates>,
    /// The robots in a grid at the quantum's poses, for the sensors (rebuilt at the start of
    /// every quantum: never saved, never stale).
    sensor_grid: RobotGrid,
    /// The grid the world's step keeps up to date as it moves the robots (rebuilt per step).
    motion_grid: RobotGrid,
    /// Look other robots up by trying every one (the reference path the grid must match;
    /// benches and tests only).
    all_pairs: bool,
    /// The sensors' grid holds this quantum's poses (set when the quantum begins).
    grid_live: bool,
    /// The wheel speeds' buffer, reused every quantum (not state: refilled each time).
    step_speeds: Vec<WheelSpeeds>,
    /// Per transmitter, its links as (receiver, index in `links`), sorted: derived from
    /// `links` (rebuilt when they change), never saved.
    links_by_tx: Vec<Vec<(usize, usize)>>,
    /// [`world::infrared::max_range_mm`] of the model it was computed for.
    ir_range: Option<(IrParams, f64)>,
    /// `pings` by where they were sent, in crowds (none: try every ping; the same echoes).
    ping_index: Option<crosstalk::PingIndex>,
    /// The quantum's near field (who can hear whom within it), made when it begins.
    near: NearField,
    /// Per robot, the other robots' pings of the open quantum its state has already been run
    /// with (a probed robot: [`Sim::run_probed`] looks the quantum ahead); none: nothing.
    known: Vec<Option<Vec<Ping>>>,
}

/// The most a board's run ends past the `until` it was run to: a CPU's last step (one
/// instruction, prefix or interrupt response) is at most 23 T; the Dwarf stops exactly.
pub const MAX_OVERSHOOT_T: u64 = 32;

/// The farthest a pulse sent in a quantum flies before any board's time at that quantum's
/// end: (3,200 + 32) T x 0.0429 mm/T = 138.6 mm. Robots whose transducers are closer than
/// this can hear each other within the quantum (see [`NearField`]).
pub const NEAR_MM: f64 = (QUANTUM_T + MAX_OVERSHOOT_T) as f64 * crosstalk::SOUND_MM_PER_T;

/// Who can hear whom within one quantum. Poses hold still while the electronics run, so
/// every transducer's place is fixed for the quantum; a robot is *near* when another robot
/// has a transducer within [`NEAR_MM`] (plus 1 mm for rounding) of one of its own. A pulse
/// from a far robot's ping of this quantum, direct or off anything (no path is shorter than
/// the straight line), reaches it after its board's time at the quantum's end, where the
/// late delivery hears it exactly; a near robot's quantum is run knowing the pings that can
/// reach it sooner ([`NearField::early`], [`Sim::run_machines`]). Derived, never saved.
#[derive(Clone, Debug, Default)]
struct NearField {
    /// Per robot, its transducers' places (world, mm), in the order of its sets.
    ears: Vec<Vec<DVec2>>,
    /// Per robot, a circle holding its ears: (centre, radius mm), the centre its pose.
    ear_circles: Vec<(DVec2, f64)>,
    near: Vec<bool>,
    /// The grid's candidates (scratch).
    cand: Vec<usize>,
}

impl NearField {
    /// The field of `robots` at the world's poses; `grid` (the sensors' grid, when live)
    /// only finds candidates faster: the same field. Rebuilt in place every quantum, so its
    /// vectors are allocated once, not four times a quantum for two robots.
    fn rebuild(&mut self, world: &World, robots: &[SimRobot], grid: Option<&RobotGrid>) {
        self.ears.resize_with(robots.len(), Vec::new);
        self.ear_circles.clear();
        for (i, (r, ears)) in robots.iter().zip(&mut self.ears).enumerate() {
            let pose = world.robots[i].pose;
            ears.clear();
            ears.extend(r.transducers.iter().map(|t| pose.to_world(t.position_mm)));
            // (A robot alone has no pair to spare: no circle.)
            if robots.len() > 1 {
                let centre = pose.position();
                let radius = ears.iter().map(|e| (*e - centre).length()).fold(0.0, f64::max);
                self.ear_circles.push((centre, radius));
            }
        }
        let (ears, circles) = (&self.ears, &self.ear_circles);
        let reach = NEAR_MM + 1.0;
        // Two robots whose ear circles are farther apart than `reach` (with a clearance far
        // above the rounding of these lengths: 1e-6 mm and 1e-9 of the distance) have no
        // two ears within it: the pairs are not tried (nine for two learners, every quantum).
        let apart = |i: usize, j: usize| {
            let ((ci, ri), (cj, rj)) = (circles[i], circles[j]);
            let d = (ci - cj).length();
            d > ri + rj + reach + 1e-6 + 1e-9 * d
        };
        let close = |i: usize, j: usize| {
            j != i
                && !apart(i, j)
                && ears[i]
                    .iter()
                    .any(|a| ears[j].iter().any(|b| (*a - *b).length_squared() <= reach * reach))
        };
        let cand = &mut self.cand;
        self.near.clear();
        self.near.extend((0..robots.len()).map(|i| match grid {
            Some(g) => ears[i].iter().any(|&e| {
                // A transducer lies within its body's bounding circle.
                g.near(e, reach + 2.0 * g.max_radius_mm(), cand);
                cand.iter().any(|&j| close(i, j))
            }),
            None => (0..robots.len()).any(|j| close(i, j)),
        }));
    }

    fn is_near(&self, i: usize) -> bool {
        self.near.get(i).copied().unwrap_or(false)
    }

    /// Whether ping `p` of another robot can reach robot `i`'s transducers by `end` plus
    /// [`MAX_OVERSHOOT_T`], i.e. possibly before `i`'s board time at the quantum's end.
    fn early(&self, i: usize, p: &Ping, end: Tstates) -> bool {
        if p.robot == i || !self.is_near(i) {
            return false;
        }
        let d_mm =
            self.ears[i].iter().map(|e| (*e - p.origin).length()).fold(f64::INFINITY, f64::min);
        p.t0 as f64 + d_mm / crosstalk::SOUND_MM_PER_T <= (end.0 + MAX_OVERSHOOT_T) as f64
    }

    /// The pings of `pings` (sorted) robot `i` must know from the quantum's start.
    fn known_for(&self, i: usize, pings: &[Ping], end: Tstates) -> Vec<Ping> {
        pings.iter().filter(|p| self.early(i, p, end)).copied().collect()
    }
}

/// The quantum's pings in one order whatever order the robots ran in.
fn sort_pings(pings: &mut [Ping]) {
    pings.sort_by(|a, b| {
        (a.t0, a.robot, a.set).cmp(&(b.t0, b.robot, b.set)).then(a.axis_rad.total_cmp(&b.axis_rad))
    });
}

/// A transmitter's bits of the quantum into its log (the first [`IR_LOG_BITS`]).
fn log_ir_bits(log: &mut Vec<IrBit>, bits: &[IrBit]) {
    let room = IR_LOG_BITS.saturating_sub(log.len());
    log.extend(bits.iter().take(room));
}

/// Per robot, the links it transmits on as (receiver, index in `links`), sorted.
fn links_by_tx(links: &[Link], robots: usize) -> Vec<Vec<(usize, usize)>> {
    let mut by_tx = vec![Vec::new(); robots];
    for (li, l) in links.iter().enumerate() {
        if let Some(v) = by_tx.get_mut(l.tx) {
            v.push((l.rx, li));
        }
    }
    by_tx.iter_mut().for_each(|v| v.sort_unstable());
    by_tx
}

/// What a snapshot holds of a [`Sim`] (see [`Sim::from_saved`]).
pub(crate) struct SavedSim {
    pub world: World,
    pub robots: Vec<SimRobot>,
    pub links: Vec<Link>,
    pub link_loss: GilbertElliott,
    pub now: Tstates,
    pub sonar_params: SonarParams,
    pub ir_params: IrParams,
    pub events: Vec<Event>,
    pub poses: Vec<PoseRecord>,
    pub options: SimOptions,
    pub seed: u64,
    pub next_record_t: u64,
    pub pings: Vec<Ping>,
    pub new_pings: Vec<Ping>,
}

/// A seed for stream `stream` of `seed`: splitmix64, so nearby seeds give unrelated streams.
pub fn derive_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Stream numbers of the simulation's own generators.
const LINK_STREAM: u64 = 0x1000;
const ROBOT_STREAM: u64 = 0x2000;
/// Links past the first range: from 2^40 on, 2^20 receivers per transmitter.
const LINK_STREAM_WIDE: u64 = 1 << 40;

/// The stream of the link from robot `tx` to robot `rx`: `LINK_STREAM + 256 tx + rx` while
/// that stays below [`ROBOT_STREAM`] (up to 16 transmitters: every scenario the builder
/// takes, so their streams are as they always were), past it a range of its own, so no two
/// links and no link and robot share a stream in a crowd of any size.
fn link_stream(tx: usize, rx: usize) -> u64 {
    let (tx, rx) = (tx as u64, rx as u64);
    if tx < 16 && rx < 256 {
        LINK_STREAM + tx * 256 + rx
    } else {
        LINK_STREAM_WIDE + (tx << 20) + rx
    }
}

/// The link from `tx` to `rx` as it starts: its own stream, the scenario's loss process
/// `loss` in a state drawn from its stationary distribution (one draw), nothing sent.
fn new_link(seed: u64, loss: GilbertElliott, tx: usize, rx: usize) -> Link {
    let stream = link_stream(tx, rx);
    let mut rng = Pcg32::new(derive_seed(seed, stream), stream);
    let mut loss = loss;
    loss.randomise(&mut rng);
    Link { tx, rx, loss, rng, period: None, bits_sent: 0, bits_flipped: 0 }
}

fn load_image(
    spec_rom: &RomSource,
    kind: BuiltinKind,
    robot: usize,
    line: usize,
) -> Result<(Vec<u8>, BTreeMap<String, u16>), SimError> {
    match spec_rom {
        RomSource::Builtin(name) => {
            let b = firmware::builtin(name).ok_or_else(|| SimError::UnknownBuiltin {
                robot,
                line,
                name: name.clone(),
                known: firmware::BUILTINS.iter().map(|b| b.name).collect::<Vec<_>>().join(", "),
            })?;
            if b.kind != kind {
                let wanted = if kind == BuiltinKind::Rom { "ROM" } else { "Dwarf EEPROM table" };
                return Err(SimError::WrongBuiltin { robot, line, name: name.clone(), wanted });
            }
            let syms = b
                .symbols
                .iter()
                .filter_map(|&(n, v)| u16::try_from(v).ok().map(|v| (n.to_string(), v)))
                .collect();
            Ok((b.image.to_vec(), syms))
        }
        RomSource::File(path) => {
            let err = |err| SimError::Rom { robot, line, path: path.display().to_string(), err };
            let (image, symbols) = crate::romfile::load(path, kind).map_err(err)?;
            // Source brings its own symbols; an image may have them in x.sym beside it.
            if symbols.is_empty() {
                return Ok((image, symbol_file(path, robot, line)?));
            }
            Ok((image, symbols))
        }
    }
}

/// The symbols of a ROM file `x.bin` from `x.sym` beside it (the format `robo80 asm
/// --symbols` writes), or none when there is no such file. Values outside 0..=FFFFh (negative
/// constants) are left out: they are not addresses.
fn symbol_file(
    rom: &std::path::Path,
    robot: usize,
    line: usize,
) -> Result<BTreeMap<String, u16>, SimError> {
    let path = rom.with_extension("sym");
    if path == rom || !path.is_file() {
        return Ok(BTreeMap::new());
    }
    let err = |err: String| SimError::Rom { robot, line, path: path.display().to_string(), err };
    let text =
        crate::limits::read_text(&path, crate::limits::SYMBOLS).map_err(|e| err(e.to_string()))?;
    let syms = robo80_rom::parse_symbols(&text).map_err(|e| err(e.to_string()))?;
    Ok(syms.into_iter().filter_map(|(n, v)| u16::try_from(v).ok().map(|v| (n, v))).collect())
}

impl Sim {
    /// Builds the simulation of `scenario`.
    pub fn new(scenario: &Scenario, options: SimOptions) -> Result<Sim, SimError> {
        let world = scenario.world();
        let mut robots = Vec::new();
        for (i, spec) in scenario.robots.iter().enumerate() {
            let seed = derive_seed(scenario.seed, ROBOT_STREAM + i as u64);
            let board = |err| SimError::Board { robot: i, line: spec.line, err };
            let robot = match spec.kind {
                RobotKind::Learning => {
                    let (image, symbols) = load_image(&spec.rom, BuiltinKind::Rom, i, spec.line)?;
                    let cfg = LearnerConfig {
                        switches: spec.mode,
                        ir_channel: spec.ir_channel.unwrap_or(0),
                        seed,
                    };
                    let machine = Machine::Learning(Box::new(
                        LearningRobot::new(&image, cfg).map_err(board)?,
                    ));
                    SimRobot {
                        name: format!("robot{i}"),
                        kind: spec.kind,
                        transducers: machine.transducers(),
                        machine,
                        symbols,
                        ir_tx_log: Vec::new(),
                    }
                }
                RobotKind::Dwarf => {
                    let (image, symbols) =
                        load_image(&spec.rom, BuiltinKind::Eeprom, i, spec.line)?;
                    let machine = Machine::Dwarf(Box::new(
                        SevenDwarf::with_clock(
                            &image,
                            spec.mode,
                            seed,
                            DwarfClock::power_on(seed, spec.phase_t, spec.crystal_ppb),
                        )
                        .map_err(board)?,
                    ));
                    SimRobot {
                        name: format!("dwarf{i}"),
                        kind: spec.kind,
                        transducers: machine.transducers(),
                        machine,
                        symbols,
                        ir_tx_log: Vec::new(),
                    }
                }
            };
            robots.push(robot);
        }
        Ok(Sim {
            world,
            robots,
            // Made as they are first heard ([`Sim::exchange_ir`]).
            links: Vec::new(),
            // The scenario's loss process ([infrared], default: 10% of packets).
            link_loss: scenario.ir_loss,
            now: Tstates::ZERO,
            sonar_params: SonarParams::default(),
            ir_params: IrParams::default(),
            events: Vec::new(),
            poses: Vec::new(),
            options,
            seed: scenario.seed,
            next_record_t: 0,
            pings: Vec::new(),
            new_pings: Vec::new(),
            open_quantum_end: None,
            sensor_grid: RobotGrid::default(),
            motion_grid: RobotGrid::default(),
            all_pairs: false,
            grid_live: false,
            step_speeds: Vec::new(),
            links_by_tx: Vec::new(),
            ir_range: None,
            ping_index: None,
            near: NearField::default(),
            known: Vec::new(),
        })
    }

    /// A simulation from the state a snapshot holds (`snapshot::convert`); what is derived
    /// from it (the robot grids, an open quantum) starts as [`Sim::new`] leaves it.
    pub(crate) fn from_saved(saved: SavedSim) -> Sim {
        Sim {
            world: saved.world,
            robots: saved.robots,
            links: saved.links,
            link_loss: saved.link_loss,
            now: saved.now,
            sonar_params: saved.sonar_params,
            ir_params: saved.ir_params,
            events: saved.events,
            poses: saved.poses,
            options: saved.options,
            seed: saved.seed,
            next_record_t: saved.next_record_t,
            pings: saved.pings,
            new_pings: saved.new_pings,
            open_quantum_end: None,
            sensor_grid: RobotGrid::default(),
            motion_grid: RobotGrid::default(),
            all_pairs: false,
            grid_live: false,
            step_speeds: Vec::new(),
            links_by_tx: Vec::new(),
            ir_range: None,
            ping_index: None,
            near: NearField::default(),
            known: Vec::new(),
        }
    }

    /// Runs to `until` (rounded up to whole quanta), calling `progress` after each quantum.
    pub fn run_until(&mut self, until: Tstates, mut progress: impl FnMut(Tstates)) {
        while self.now < until {
            self.step_quantum();
            progress(self.now);
        }
    }

    /// Advances everything by one quantum (finishing one a probed run left half done).
    pub fn step_quantum(&mut self) {
        let end = self.begin_quantum();
        self.run_machines(end);
        self.end_quantum(end);
    }

    /// Starts a quantum (or returns the end of the one under way): the pose log, then its end.
    fn begin_quantum(&mut self) -> Tstates {
        if let Some(end) = self.open_quantum_end {
            return end;
        }
        if self.now.0 >= self.next_record_t {
            self.record_poses();
            self.next_record_t = self.now.0 + self.options.record_period_t.max(1);
        }
        let end = self.now + QUANTUM_T;
        self.open_quantum_end = Some(end);
        // Poses hold still while the electronics run: the sensors' grid is exact for the
        // whole quantum.
        self.grid_live = !self.all_pairs && self.world.robots.len() >= GRID_MIN_ROBOTS;
        if self.grid_live {
            self.sensor_grid.rebuild(&self.world.robots, 0.0);
        }
        let grid = self.grid_live.then_some(&self.sensor_grid);
        self.near.rebuild(&self.world, &self.robots, grid);
        self.known.clear();
        self.known.resize(self.robots.len(), None);
        end
    }

    /// Other robots looked up by trying every one (`true`) or in a grid (`false`, the
    /// default): the results are identical (tested); the all-pairs path is the reference
    /// and the baseline of `robo80 bench --world`.
    /// The all-pairs path also makes every link at once, as the simulation did before links
    /// were made on first need (the reference the lazy links must match).
    pub fn set_all_pairs(&mut self, all_pairs: bool) {
        self.all_pairs = all_pairs;
        if all_pairs {
            let made: std::collections::BTreeSet<(usize, usize)> =
                self.links.iter().map(|l| (l.tx, l.rx)).collect();
            let n = self.robots.len();
            for tx in 0..n {
                for rx in 0..n {
                    if self.may_link(tx, rx) && !made.contains(&(tx, rx)) {
                        self.links.push(new_link(self.seed, self.link_loss, tx, rx));
                    }
                }
            }
        }
    }

    /// Whether robot `tx` can send to robot `rx` by infrared (two learning robots).
    fn may_link(&self, tx: usize, rx: usize) -> bool {
        let learning = |i: usize| self.robots.get(i).is_some_and(|r| r.kind == RobotKind::Learning);
        tx != rx && learning(tx) && learning(rx)
    }

    /// The link from robot `tx` to robot `rx` as it is now: the one made, or (not yet
    /// needed) the link as it starts, which is the state it is in (a link is not touched
    /// before its first bit). `None` between robots that cannot link.
    pub fn link(&self, tx: usize, rx: usize) -> Option<Link> {
        match self.links.iter().find(|l| l.tx == tx && l.rx == rx) {
            Some(l) => Some(l.clone()),
            None => self.may_link(tx, rx).then(|| new_link(self.seed, self.link_loss, tx, rx)),
        }
    }

    /// Every link, made or not, by transmitter then receiver (the all-pairs view: n^2 of
    /// them; for tests and reports).
    pub fn all_links(&self) -> Vec<Link> {
        let made: BTreeMap<(usize, usize), &Link> =
            self.links.iter().rev().map(|l| ((l.tx, l.rx), l)).collect();
        let n = self.robots.len();
        let fresh = |tx, rx| new_link(self.seed, self.link_loss, tx, rx);
        (0..n)
            .flat_map(|tx| (0..n).map(move |rx| (tx, rx)))
            .filter(|&(tx, rx)| self.may_link(tx, rx))
            .map(|(tx, rx)| made.get(&(tx, rx)).map_or_else(|| fresh(tx, rx), |l| (*l).clone()))
            .collect()
    }

    /// The links a snapshot holds: those whose state differs from how they start, by
    /// transmitter then receiver (the rest are made again as they start when needed), so a
    /// run with its links made lazily and one with all made at once save the same.
    pub(crate) fn saved_links(&self) -> Vec<&Link> {
        let mut v: Vec<&Link> = self
            .links
            .iter()
            .filter(|l| **l != new_link(self.seed, self.link_loss, l.tx, l.rx))
            .collect();
        v.sort_by_key(|l| (l.tx, l.rx));
        v
    }

    /// Runs the simulation to `until` while `probe` watches learning robot `robot` step by
    /// step (see [`crate::trace::probe`]). The robot runs its part of each quantum first, the
    /// others after it: they share nothing within a quantum, so the results are those of
    /// [`Sim::run_until`] (tested). When the probe stops (or `until` falls inside a quantum)
    /// the quantum stays open, the other robots and the world wait, and the next call or
    /// [`Sim::step_quantum`] carries on. A Dwarf has no CPU to probe: it just runs.
    pub fn run_probed<P: crate::trace::probe::Probe + ?Sized>(
        &mut self,
        robot: usize,
        until: Tstates,
        probe: &mut P,
    ) -> crate::trace::probe::Stopped {
        use crate::trace::probe::Stopped;
        loop {
            if self.open_quantum_end.is_none() && self.now >= until {
                return Stopped::Time;
            }
            let end = self.begin_quantum();
            if self.near.is_near(robot) && self.known.get(robot).is_some_and(Option::is_none) {
                self.look_ahead(robot, end);
            }
            let world = &self.world;
            let grid = self.grid_live.then_some(&self.sensor_grid);
            let known = self.known.get(robot).and_then(Option::as_deref).unwrap_or(&[]);
            if let Some(r) = self.robots.get_mut(robot) {
                let sets = r.machine.sonar_sets();
                let mut view = WorldView::new(
                    world,
                    grid,
                    robot,
                    sets,
                    &r.transducers,
                    &self.sonar_params,
                    Heard { pings: &self.pings, index: self.ping_index.as_ref() },
                    known,
                );
                let to = until.min(end);
                let stopped = match &mut r.machine {
                    Machine::Learning(m) => m.run_probed(to, &mut view, probe),
                    Machine::Dwarf(d) => {
                        d.run_until(to, &mut view);
                        Stopped::Time
                    }
                };
                self.new_pings.append(&mut view.sent);
                if stopped == Stopped::Probe || until < end {
                    return stopped;
                }
            }
            self.run_machines(end);
            self.end_quantum(end);
        }
    }

    /// The robot time of robot `robot`'s electronics (inside an open quantum it runs ahead of
    /// [`Sim::now`]).
    pub fn robot_time(&self, robot: usize) -> Option<Tstates> {
        self.robots.get(robot).map(|r| r.machine.now())
    }

    /// Ends a quantum whose electronics have run: IR exchange, then the world moves.
    fn end_quantum(&mut self, end: Tstates) {
        self.open_quantum_end = None;
        self.commit_pings(end);
        self.known.clear();
        self.exchange_ir(end);
        let mut speeds = std::mem::take(&mut self.step_speeds);
        speeds.clear();
        speeds.extend(self.robots.iter_mut().map(|r| r.machine.wheel_speeds()));
        let dt_s = QUANTUM_T as f64 / crate::time::CPU_CLOCK_HZ as f64;
        let grid = if self.all_pairs || self.world.robots.len() < GRID_MIN_ROBOTS {
            None
        } else {
            Some(&mut self.motion_grid)
        };
        let outcomes = self.world.step_robots(&speeds, dt_s, grid);
        for (i, out) in outcomes.iter().enumerate() {
            if out.speeds != speeds[i] {
                // Held back: the wheels feel it (they stall, or their tyres slip).
                let ground = (out.speeds.left_mm_s, out.speeds.right_mm_s);
                self.robots[i].machine.apply_ground_speeds(ground, world::TRACTION_LIMIT_N, dt_s);
            }
            for c in &out.collisions {
                self.events.push(Event {
                    t: end,
                    robot: i,
                    what: format!(
                        "collision {} at x_mm {:.1} y_mm {:.1} normal_mm_s {:.1}",
                        c.target, c.point.x, c.point.y, c.normal_mm_s
                    ),
                });
            }
        }
        self.step_speeds = speeds;
        self.now = end;
    }

    /// Phase 1: every robot's electronics to `end`, knowing the pings of other robots of this
    /// quantum that can reach them before then ([`QuantumRun::run`]).
    fn run_machines(&mut self, end: Tstates) {
        let start_known = self.start_known();
        let (q, robots, earlier) = self.quantum_parts(end);
        let mut seats: PerRobot<Seat<'_>> =
            robots.iter_mut().map(|r| (&mut r.machine, r.transducers.as_slice())).collect();
        let sent = q.run(&mut seats, earlier, &start_known);
        drop(seats);
        self.new_pings.extend(sent);
    }

    /// The open quantum's run, sharing the world, the pings and the near field, beside the
    /// robots (borrowed apart, for their machines) and the quantum's pings so far: one
    /// borrow of the `Sim` split by field, which a method returning only the run could not.
    fn quantum_parts(&mut self, end: Tstates) -> (QuantumRun<'_>, &mut [SimRobot], &[Ping]) {
        let Sim {
            world,
            robots,
            sonar_params,
            options,
            pings,
            new_pings,
            sensor_grid,
            grid_live,
            ping_index,
            near,
            ..
        } = self;
        let q = QuantumRun {
            world,
            grid: grid_live.then_some(&*sensor_grid),
            params: sonar_params,
            heard: Heard { pings, index: ping_index.as_ref() },
            near,
            end,
            threads: options.threads,
        };
        (q, robots, new_pings)
    }

    /// Per robot, the other robots' pings of the open quantum its state was run with.
    fn start_known(&self) -> PerRobot<Vec<Ping>> {
        (0..self.robots.len())
            .map(|i| self.known.get(i).cloned().flatten().unwrap_or_default())
            .collect()
    }

    /// Before robot `robot` runs its part of the open quantum under a probe (a probed run
    /// cannot be run again), the quantum is run on copies of every machine: the other
    /// robots' pings that can reach it early are known, its listening set hears them now and
    /// its run knows them, so it runs as [`Sim::run_machines`] would run it.
    fn look_ahead(&mut self, robot: usize, end: Tstates) {
        let start_known = self.start_known();
        let (q, robots, earlier) = self.quantum_parts(end);
        let mut machines: Vec<Machine> = robots.iter().map(|r| r.machine.clone()).collect();
        let mut seats: Vec<Seat<'_>> = machines
            .iter_mut()
            .zip(robots.iter())
            .map(|(m, r)| (m, r.transducers.as_slice()))
            .collect();
        let mut all = q.run(&mut seats, earlier, &start_known);
        drop(seats);
        all.extend_from_slice(earlier);
        sort_pings(&mut all);
        let known = q.near.known_for(robot, &all, end);
        let deliver: Vec<Ping> =
            known.iter().filter(|p| !start_known[robot].contains(p)).copied().collect();
        if let Some(r) = robots.get_mut(robot) {
            q.hear_now(robot, &mut r.machine, &r.transducers, &deliver);
        }
        if let Some(k) = self.known.get_mut(robot) {
            *k = Some(known);
        }
    }

    /// The pings sent in the quantum just run become audible to everyone (cross-talk); pings
    /// too old to be heard go. Sorted, so the order the robots ran in does not matter.
    ///
    /// First the sets still listening hear them: what reaches a receiver after its board's
    /// time is added to its ping, which reruns its comparator from the ping's start
    /// ([`Board::hear_late`]): the reading is the one the set would have latched had it known
    /// the pings from its start. The pings that could reach it sooner (from a near robot,
    /// [`NearField::early`]) its run knew already ([`QuantumRun::run`]): they are not given
    /// again.
    fn commit_pings(&mut self, end: Tstates) {
        let oldest = end.0.saturating_sub(crosstalk::PING_LIFETIME_T);
        self.pings.retain(|p| p.t0 >= oldest);
        sort_pings(&mut self.new_pings);
        let crowd = !self.all_pairs && self.world.robots.len() >= GRID_MIN_ROBOTS;
        self.deliver_late_pings(crowd, end);
        self.pings.append(&mut self.new_pings);
        self.ping_index = crowd.then(|| crosstalk::PingIndex::build(&self.pings));
    }

    /// The quantum's new pings to every set still listening (robots in index order); in a
    /// crowd the pings near each listener are looked up in an index (the same echoes).
    fn deliver_late_pings(&mut self, crowd: bool, end: Tstates) {
        if self.new_pings.is_empty() {
            return;
        }
        let index = crowd.then(|| crosstalk::PingIndex::build(&self.new_pings));
        let (mut heard, mut near) = (Vec::new(), Vec::new());
        for (i, r) in self.robots.iter_mut().enumerate() {
            let Some((set, start)) = r.machine.listening() else { continue };
            let sets = r.machine.sonar_sets();
            let Some(tr) = sets.iter().position(|s| *s == set).and_then(|k| r.transducers.get(k))
            else {
                continue;
            };
            let listener = listener_at(&self.world, i, set, tr, start.0);
            match &index {
                Some(ix) => ix.candidates(&listener, &self.sonar_params, &mut near),
                None => {
                    near.clear();
                    near.extend(0..self.new_pings.len());
                }
            }
            // Its own earlier pings it heard from its start (they were known then), and the
            // pings that could reach it before its time, which its run knew.
            let field = &self.near;
            let fresh = near
                .iter()
                .map(|&k| &self.new_pings[k])
                .filter(|p| (p.robot != i || p.t0 > start.0) && !field.early(i, p, end));
            heard.clear();
            let grid = self.grid_live.then_some(&self.sensor_grid);
            crosstalk::add_heard(
                &self.world,
                grid,
                fresh,
                &listener,
                &self.sonar_params,
                &mut heard,
            );
            if !heard.is_empty() {
                r.machine.hear_late(set, &to_profile(&heard).echoes);
            }
        }
    }

    /// Phase 2: each transmitter's bits of the quantum go to the receivers that hear it
    /// (clear line of sight, carrier above the squelch: [`world::infrared`]), each through its
    /// link's error process. Receivers beyond [`world::infrared::max_range_mm`] are not
    /// looked at (found through the sensors' grid); the all-pairs path tries every robot.
    /// Both visit the heard receivers in ascending order, so the results are the same
    /// (tested). A link not heard is not touched: its loss chain and stream wait, and catch
    /// up in one jump when it is heard again. So a link is made when it is first heard, in
    /// the state it was made in (its own stream, one draw): the state a link made with the
    /// simulation has then, since nothing touched it before ([`Sim::set_all_pairs`] makes
    /// them all at once; tested equal).
    fn exchange_ir(&mut self, end: Tstates) {
        // Whether each robot can link, made at the first bits of the quantum.
        let mut learning: Option<Vec<bool>> = None;
        for tx in 0..self.robots.len() {
            let bits = self.robots[tx].machine.take_ir_bits(end);
            if bits.is_empty() {
                continue;
            }
            log_ir_bits(&mut self.robots[tx].ir_tx_log, &bits);
            let learning = learning.get_or_insert_with(|| {
                self.robots.iter().map(|r| r.kind == RobotKind::Learning).collect()
            });
            for (rx, delivered) in self.route_ir(tx, &bits, learning) {
                self.robots[rx].machine.receive_ir_bits(&delivered);
            }
        }
    }

    /// Robot `tx`'s bits of the quantum to the receivers that hear it, each through its
    /// link (made here when first heard): the bits as each receiver gets them, by receiver.
    /// `learning[i]`: robot `i` has a modem.
    fn route_ir(
        &mut self,
        tx: usize,
        bits: &[IrBit],
        learning: &[bool],
    ) -> Vec<(usize, Vec<IrBit>)> {
        let n = learning.len();
        if self.links_by_tx.len() != n
            || self.links_by_tx.iter().map(Vec::len).sum::<usize>() != self.links.len()
        {
            self.links_by_tx = links_by_tx(&self.links, n);
        }
        // The range bound costs some 10^4 pows: computed again only when the model changes.
        let max_range_mm = match self.ir_range {
            Some((p, r)) if p == self.ir_params => r,
            _ => {
                let r = world::infrared::max_range_mm(&self.ir_params);
                self.ir_range = Some((self.ir_params, r));
                r
            }
        };
        let may_link = |tx: usize, rx: usize| tx != rx && learning[tx] && learning[rx];
        let mut near = Vec::new();
        let grid = self.grid_live.then_some(&self.sensor_grid);
        match grid {
            Some(g) if max_range_mm.is_finite() => {
                // A robot's pose lies inside its footprint's bounding circle.
                let r = max_range_mm + 2.0 * g.max_radius_mm();
                g.near(self.world.robots[tx].pose.position(), r, &mut near);
            }
            _ => near.extend(0..n),
        }
        let from = &self.links_by_tx[tx];
        let mut heard_rx = Vec::new();
        for &rx in &near {
            let at = from.partition_point(|&(r, _)| r < rx);
            let made = from.get(at).is_some_and(|&(r, _)| r == rx);
            if !made && !may_link(tx, rx) {
                continue;
            }
            let (a, b) = (&self.world.robots[tx].pose, &self.world.robots[rx].pose);
            // The free-space budget first: the line of sight only where it could matter.
            let free = world::infrared::link(a, b, &self.ir_params, true);
            if free.heard && self.world.ir_line_of_sight_in(tx, rx, &self.ir_params, grid) {
                heard_rx.push((rx, free.bit_error_probability));
            }
        }
        let mut heard = Vec::new();
        for &(rx, p_channel) in &heard_rx {
            let from = &mut self.links_by_tx[tx];
            let at = from.partition_point(|&(r, _)| r < rx);
            if from.get(at).is_none_or(|&(r, _)| r != rx) {
                from.insert(at, (rx, self.links.len()));
                self.links.push(new_link(self.seed, self.link_loss, tx, rx));
            }
            heard.extend(
                from[at..].iter().take_while(|&&(r, _)| r == rx).map(|&(_, li)| (li, p_channel)),
            );
        }
        let mut out = Vec::with_capacity(heard.len());
        for &(li, p_channel) in &heard {
            let link = &mut self.links[li];
            let mut delivered = bits.to_vec();
            for b in &mut delivered {
                // The chain runs once per bit period, sent or not.
                let period = b.t.0 * 3 / robo80_peripherals::ir::BIT_THIRDS;
                if let Some(last) = link.period {
                    link.loss.skip(period.saturating_sub(last + 1), &mut link.rng);
                }
                link.period = Some(period);
                if link.loss.step(&mut link.rng, p_channel) {
                    b.bit = !b.bit;
                    link.bits_flipped += 1;
                }
                link.bits_sent += 1;
            }
            out.push((link.rx, delivered));
        }
        out
    }

    fn record_poses(&mut self) {
        for (i, r) in self.robots.iter_mut().enumerate() {
            let w = r.machine.wheel_speeds();
            let p = self.world.robots[i].pose;
            self.poses.push(PoseRecord {
                t: self.now,
                robot: i,
                x_mm: p.x_mm,
                y_mm: p.y_mm,
                heading_deg: p.heading_wrapped().to_degrees(),
                left_mm_s: w.left_mm_s,
                right_mm_s: w.right_mm_s,
            });
        }
    }

    /// Per-robot figures at this point of the run.
    pub fn summary(&self) -> Summary {
        let robots = self
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let counters = SUMMARY_COUNTERS.map(|n| r.read_u16(n));
                RobotSummary {
                    name: r.name.clone(),
                    kind: r.kind,
                    distance_mm: self.world.robots[i].distance_mm,
                    collisions: self.world.robots[i].collisions,
                    packets_sent: counters[0],
                    packets_received: counters[1],
                    packets_lost: counters[2],
                    packets_bad: counters[3],
                    evaluations: counters[4],
                    records_applied: counters[5],
                }
            })
            .collect();
        Summary { robot_time_s: self.now.as_secs_f64(), robots }
    }
}

/// One robot's figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobotSummary {
    pub name: String,
    #[serde(skip)]
    pub kind: RobotKind,
    pub distance_mm: f64,
    pub collisions: u64,
    /// Firmware counters, where the ROM's symbol table has them.
    pub packets_sent: Option<u16>,
    pub packets_received: Option<u16>,
    pub packets_lost: Option<u16>,
    pub packets_bad: Option<u16>,
    /// The learner's own evaluations and the received records it applied.
    pub evaluations: Option<u16>,
    pub records_applied: Option<u16>,
}

/// A run's figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub robot_time_s: f64,
    pub robots: Vec<RobotSummary>,
}

impl Summary {
    /// Packets lost / (received + lost), over all robots that count them.
    pub fn packet_loss(&self) -> Option<f64> {
        let (mut rx, mut lost) = (0u64, 0u64);
        for r in &self.robots {
            if let (Some(a), Some(b)) = (r.packets_received, r.packets_lost) {
                rx += a as u64;
                lost += b as u64;
            }
        }
        (rx + lost > 0).then(|| lost as f64 / (rx + lost) as f64)
    }
}

/// The world's echoes as the front end's profile (mV).
fn to_profile(echoes: &[world::Echo]) -> EchoProfile {
    EchoProfile {
        echoes: echoes
            .iter()
            .map(|e| Echo { range_mm: e.range_mm, amplitude_mv: e.amplitude * ECHO_MV_PER_UNIT })
            .collect(),
    }
}

/// Robot `body`'s set `set` on transducer `tr`, listening from `t_listen`, at its pose now.
fn listener_at(
    world: &World,
    body: usize,
    set: SonarSet,
    tr: &Transducer,
    t_listen: u64,
) -> crosstalk::Listener {
    let pose = world.robots[body].pose;
    crosstalk::Listener {
        robot: body,
        set,
        origin: pose.to_world(tr.position_mm),
        axis_rad: pose.heading_rad + tr.angle_rad,
        beam_width_deg: tr.beam_width_deg,
        t_listen,
    }
}

/// The pings of earlier quanta, and their index in crowds.
#[derive(Clone, Copy)]
struct Heard<'a> {
    pings: &'a [Ping],
    index: Option<&'a crosstalk::PingIndex>,
}

/// A robot's machine and its transducers, for one quantum's run.
type Seat<'m> = (&'m mut Machine, &'m [Transducer]);

/// Per-robot lists made every quantum: on the stack up to this many robots (an allocation
/// each, four a quantum, was 4 % of the default scenario's host instructions).
const INLINE_ROBOTS: usize = 4;

/// A per-robot list of one quantum (see [`INLINE_ROBOTS`]).
type PerRobot<T> = smallvec::SmallVec<[T; INLINE_ROBOTS]>;

/// Rounds of [`QuantumRun::run`] at most: each settles the quantum's pings up to a later
/// T-state than the last (see there), so it cannot take more.
const MAX_ROUNDS: usize = (QUANTUM_T + MAX_OVERSHOOT_T + 2) as usize;

/// What every robot's run of one quantum shares, borrowed from the [`Sim`].
#[derive(Clone, Copy)]
struct QuantumRun<'a> {
    world: &'a World,
    grid: Option<&'a RobotGrid>,
    params: &'a SonarParams,
    heard: Heard<'a>,
    near: &'a NearField,
    end: Tstates,
    threads: usize,
}

impl QuantumRun<'_> {
    /// Runs every robot from its state now to the quantum's end as if each knew from the
    /// start the other robots' pings of this quantum that can reach it before the end; the
    /// robots' pings of the run. `earlier`: the quantum's pings sent before (by a probed
    /// robot's part), `start_known[i]`: the pings robot `i`'s state was run with.
    ///
    /// Every robot runs once knowing `start_known` (the plain lockstep: bit for bit the old
    /// run for a robot no other is near). Then, in rounds, every near robot whose early
    /// pings ([`NearField::known_for`]) are not those its run knew is run again from a copy
    /// of its state at the start, knowing them; all reruns of a round use the pings of the
    /// round before, so the robots' order cannot matter. It ends when no robot's early pings
    /// change: every run then knew what reaches it before the quantum's end. Why it ends,
    /// at the one causal outcome: a ping reaches a receiver only after it is sent, and the
    /// comparator moves only after an arrival (`Sonar::add_late_echoes`), so a robot's
    /// pings up to time t depend on other robots' pings before t. If the first ping that
    /// differs from the causal outcome after a round is sent at t, every robot's input
    /// before t is right in the next round, so its pings up to t are: the first difference
    /// moves later each round, through the quantum's T-states ([`MAX_ROUNDS`]); in practice
    /// one rerun settles it.
    fn run(
        &self,
        seats: &mut [Seat<'_>],
        earlier: &[Ping],
        start_known: &[Vec<Ping>],
    ) -> Vec<Ping> {
        let saved: PerRobot<Option<Machine>> = seats
            .iter()
            .enumerate()
            .map(|(i, (m, _))| self.near.is_near(i).then(|| (**m).clone()))
            .collect();
        let mut sent = self.first_pass(seats, start_known);
        if saved.iter().any(Option::is_some) {
            let mut used = start_known.to_vec();
            let mut all = Vec::new();
            for _ in 0..MAX_ROUNDS {
                all.clear();
                all.extend_from_slice(earlier);
                all.extend(sent.iter().flatten().copied());
                sort_pings(&mut all);
                let stale: Vec<(usize, Vec<Ping>)> = (0..seats.len())
                    .filter(|&i| saved[i].is_some())
                    .filter_map(|i| {
                        let known = self.near.known_for(i, &all, self.end);
                        (known != used[i]).then_some((i, known))
                    })
                    .collect();
                if stale.is_empty() {
                    break;
                }
                for (i, known) in stale {
                    let (m, tr) = &mut seats[i];
                    if let Some(s) = &saved[i] {
                        **m = s.clone();
                    }
                    let deliver: Vec<Ping> =
                        known.iter().filter(|p| !start_known[i].contains(p)).copied().collect();
                    sent[i] = self.run_robot(i, m, tr, &known, &deliver);
                    used[i] = known;
                }
            }
        }
        sent.into_iter().flatten().collect()
    }

    /// Every robot once, knowing `known[i]` (on `threads` threads: the same results).
    fn first_pass(&self, seats: &mut [Seat<'_>], known: &[Vec<Ping>]) -> PerRobot<Vec<Ping>> {
        let threads = self.threads.clamp(1, seats.len().max(1));
        if threads == 1 {
            return seats
                .iter_mut()
                .enumerate()
                .map(|(i, (m, tr))| self.run_robot(i, m, tr, &known[i], &[]))
                .collect();
        }
        let chunk = seats.len().div_ceil(threads);
        std::thread::scope(|s| {
            let handles: Vec<_> = seats
                .chunks_mut(chunk)
                .enumerate()
                .map(|(c, part)| {
                    s.spawn(move || {
                        part.iter_mut()
                            .enumerate()
                            .map(|(k, (m, tr))| {
                                let i = c * chunk + k;
                                self.run_robot(i, m, tr, &known[i], &[])
                            })
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect()
        })
    }

    /// Robot `i` from its state now to the quantum's end knowing `known`; first its
    /// listening set hears `deliver` (pings its state was not run with). Its pings.
    fn run_robot(
        &self,
        i: usize,
        m: &mut Machine,
        tr: &[Transducer],
        known: &[Ping],
        deliver: &[Ping],
    ) -> Vec<Ping> {
        self.hear_now(i, m, tr, deliver);
        let sets = m.sonar_sets();
        let mut view =
            WorldView::new(self.world, self.grid, i, sets, tr, self.params, self.heard, known);
        m.run_until(self.end, &mut view);
        view.sent
    }

    /// The set listening at robot `i`'s time hears what of `pings` reaches it: they can
    /// reach it only after its time (robots' times are at or past the quantum's start, a
    /// ping of the quantum is sent at or after it), so its comparator takes them all.
    fn hear_now(&self, i: usize, m: &mut Machine, tr: &[Transducer], pings: &[Ping]) {
        if pings.is_empty() {
            return;
        }
        let Some((set, start)) = m.listening() else { return };
        let sets = m.sonar_sets();
        let Some(t) = sets.iter().position(|s| *s == set).and_then(|k| tr.get(k)) else {
            return;
        };
        let listener = listener_at(self.world, i, set, t, start.0);
        let mut heard = Vec::new();
        crosstalk::add_heard(self.world, self.grid, pings, &listener, self.params, &mut heard);
        if !heard.is_empty() {
            m.hear_late(set, &to_profile(&heard).echoes);
        }
    }
}

/// What one robot's sensors see of the world during a quantum.
struct WorldView<'a> {
    world: &'a World,
    /// The robots in a grid at the quantum's poses (none: try every robot).
    grid: Option<&'a RobotGrid>,
    body: usize,
    /// The board's sonar sets, in the order of `transducers` ([`Board::sonar_sets`]).
    sets: &'static [SonarSet],
    transducers: &'a [Transducer],
    params: &'a SonarParams,
    /// Other robots' pings of earlier quanta (cross-talk).
    heard: Heard<'a>,
    /// Other robots' pings of this quantum that can reach it before the quantum's end
    /// ([`NearField::early`]; empty for a robot no other is near).
    quantum: &'a [Ping],
    /// This robot's pings in this quantum.
    sent: Vec<Ping>,
    scratch: Vec<world::Echo>,
    /// The rays of the pings heard so far in this quantum, shared by this robot's sets (the
    /// world stands still while the view lives).
    fans: crosstalk::FanMemo,
}

impl<'a> WorldView<'a> {
    #[allow(clippy::too_many_arguments)]
    fn new(
        world: &'a World,
        grid: Option<&'a RobotGrid>,
        body: usize,
        sets: &'static [SonarSet],
        transducers: &'a [Transducer],
        params: &'a SonarParams,
        heard: Heard<'a>,
        quantum: &'a [Ping],
    ) -> Self {
        WorldView {
            world,
            grid,
            body,
            sets,
            transducers,
            params,
            heard,
            quantum,
            sent: Vec::new(),
            scratch: Vec::new(),
            fans: crosstalk::FanMemo::default(),
        }
    }
}

impl Surroundings for WorldView<'_> {
    fn echo_profile(&mut self, set: SonarSet, t: Tstates) -> EchoProfile {
        let Some(k) = self.sets.iter().position(|s| *s == set) else {
            return EchoProfile::none(); // a set the board does not have
        };
        let Some(tr) = self.transducers.get(k) else { return EchoProfile::none() };
        self.world.echo_profile_in(self.body, tr, self.params, self.grid, &mut self.scratch);
        let listener = listener_at(self.world, self.body, set, tr, t.0);
        let (world, grid, params) = (self.world, self.grid, self.params);
        let (fans, out) = (&mut self.fans, &mut self.scratch);
        match self.heard.index {
            Some(index) => {
                let mut near = Vec::new();
                index.candidates(&listener, params, &mut near);
                let pings = near.iter().map(|&k| &self.heard.pings[k]);
                crosstalk::add_heard_sharing(fans, world, grid, pings, &listener, params, out);
            }
            None => crosstalk::add_heard_sharing(
                fans,
                world,
                grid,
                self.heard.pings,
                &listener,
                params,
                out,
            ),
        }
        // Near robots' pings of the quantum under way, as its run knows them.
        crosstalk::add_heard_sharing(fans, world, grid, self.quantum, &listener, params, out);
        // This robot's own pings of the quantum under way are known already.
        crosstalk::add_heard_sharing(fans, world, grid, &self.sent, &listener, params, out);
        to_profile(&self.scratch)
    }

    fn ping(&mut self, set: SonarSet, t: Tstates) {
        let Some(k) = self.sets.iter().position(|s| *s == set) else { return };
        let Some(tr) = self.transducers.get(k) else { return };
        let pose = self.world.robots[self.body].pose;
        self.sent.push(Ping {
            robot: self.body,
            set,
            t0: t.0,
            origin: pose.to_world(tr.position_mm),
            axis_rad: pose.heading_rad + tr.angle_rad,
            beam_width_deg: tr.beam_width_deg,
        });
    }
}

#[cfg(test)]
mod near_field_tests {
    use super::*;
    use crate::scenario::Scenario;
    use crate::world::Pose;

    /// The near field with its ear-circle shortcut against every pair of ears tried, at
    /// poses strewn about the distance where a learner and a Dwarf start to be near (their
    /// centres about `NEAR_MM` plus both ear radii apart), both outcomes met many times.
    #[test]
    fn the_ear_circle_shortcut_changes_no_near_field() {
        let toml = r#"
seed = 5
duration_s = 1
[[arena]]
shape = "rect"
size_x_mm = 6000
size_y_mm = 6000
[[robot]]
kind = "learning"
rom = "builtin:learner"
ir_channel = 0
x_mm = -1000.0
y_mm = 0.0
heading_deg = 0.0
arena = 0
[[robot]]
kind = "dwarf"
rom = "builtin:paper"
x_mm = 1000.0
y_mm = 0.0
heading_deg = 0.0
arena = 0
"#;
        let sc = Scenario::parse(toml, "near.toml").unwrap();
        let mut sim = Sim::new(&sc, SimOptions::default()).unwrap();
        let radius = |r: usize| {
            sim.robots[r].transducers.iter().map(|t| t.position_mm.length()).fold(0.0, f64::max)
        };
        let centres_mm = NEAR_MM + 1.0 + radius(0) + radius(1);
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut near, mut far) = (0, 0);
        for _ in 0..2000 {
            let d = centres_mm * (0.5 + uniform());
            let bearing = std::f64::consts::TAU * uniform();
            sim.world.robots[0].pose = Pose::new(0.0, 0.0, std::f64::consts::TAU * uniform());
            sim.world.robots[1].pose =
                Pose::new(d * bearing.cos(), d * bearing.sin(), std::f64::consts::TAU * uniform());
            let mut field = NearField::default();
            field.rebuild(&sim.world, &sim.robots, None);
            let reach = NEAR_MM + 1.0;
            let any_pair = field.ears[0]
                .iter()
                .any(|a| field.ears[1].iter().any(|b| (*a - *b).length_squared() <= reach * reach));
            assert_eq!(field.is_near(0), any_pair, "robot 1 {:?}", sim.world.robots[1].pose);
            assert_eq!(field.is_near(1), any_pair);
            if any_pair {
                near += 1;
            } else {
                far += 1;
            }
        }
        assert!(near > 200 && far > 200, "near {near}, far {far}");
    }
}
