//! The snapshot file's schema, version [`super::VERSION`]: plain data, one type per section of
//! `docs/snapshots.md`, converted from and to the simulation's internal types in
//! [`super::convert`]. The devices' sections are [`robo80_peripherals::state`]. Internal types
//! never appear here, so renaming or restructuring an internal field changes only the
//! conversion; a change to these types is a change of the file format (the bump rule is at
//! [`super::VERSION`]).
//!
//! Every field's doc comment starts with its unit in brackets: `T` = T-states of the 8 MHz
//! clock (125 ns) counted from power-on; `mm`, `mm/s`, `rad`, `deg` as named; `1` = a plain
//! number (a ratio, a probability); `count`, `index`, `flag`, `byte`, `text`, `hex`,
//! `enum`, `struct`, `rng` as `docs/snapshots.md` explains. `tests/snapshot_doc.rs` checks the
//! page against these comments, field by field.

use robo80_peripherals::state::{
    DwarfMotorState, DwarfSonarState, IntcState, IrBitState, IrModemState, MotorDriverState,
    PanelState, SonarSetName, SonarState, TimerState,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SnapshotFile {
    /// [text] always `robo80-snapshot`
    pub format: String,
    /// [count] the schema version (`VERSION`)
    pub version: u32,
    /// [struct] the simulation
    pub sim: SimState,
}

/// The simulation: clock, models, world, robots, links and logs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimState {
    /// [T] the simulation's clock (the end of the last quantum run)
    pub now_t: u64,
    /// [1] the scenario seed every random stream was derived from
    pub seed: u64,
    /// [count] threads for the robots' electronics (a resumed run's `--threads` replaces it)
    pub threads: u32,
    /// [T] the pose log's period
    pub record_period_t: u64,
    /// [T] when the next pose row is written
    pub next_record_t: u64,
    /// [struct] the sonar echo model
    pub sonar_model: SonarModelState,
    /// [struct] the infrared link budget
    pub infrared_model: IrModelState,
    /// [struct] the loss process every infrared link starts from (the scenario's)
    pub link_loss: LinkLossState,
    /// [struct] arenas, obstacles and the robots' bodies
    pub world: WorldState,
    /// [struct] the robots' electronics, in the scenario's order
    pub robots: Vec<RobotState>,
    /// [struct] the infrared links not as they start, by transmitter then receiver (the others are made from `seed` and `link_loss` when first heard)
    pub links: Vec<LinkState>,
    /// [struct] sonar pings of earlier quanta still in flight (cross-talk)
    pub pings: Vec<PingState>,
    /// [struct] pings sent in the quantum under way
    pub new_pings: Vec<PingState>,
    /// [struct] the events log
    pub events: Vec<EventState>,
    /// [struct] the pose log
    pub poses: Vec<PoseRowState>,
}

/// The sonar echo model of the world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarModelState {
    /// [count] rays over a transducer's main lobe
    pub rays: u32,
    /// [dB/m] air absorption per metre of path
    pub absorption_db_per_m: f64,
    /// [mm] range cell of the diffuse echo
    pub diffuse_cell_mm: f64,
    /// [flag] two-bounce paths traced
    pub second_order: bool,
    /// [1] echoes weaker than this amplitude (1 = a mirror at 0.5 m) are dropped
    pub min_amplitude: f64,
    /// [mm] echoes farther than this are dropped
    pub max_range_mm: f64,
}

/// The infrared link budget.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrModelState {
    /// [count] LEDs in the transmit ring
    pub led_count: u32,
    /// [deg] an LED's full angle at half power
    pub led_half_power_full_angle_deg: f64,
    /// [W/sr] an LED's radiant intensity on axis
    pub led_intensity_w_sr: f64,
    /// [mm] height of the LED ring above the floor
    pub led_height_mm: f64,
    /// [count] photodiodes in the receive ring
    pub photodiode_count: u32,
    /// [deg] a photodiode's full angle at half power
    pub photodiode_half_power_full_angle_deg: f64,
    /// [mm^2] a photodiode's active area
    pub photodiode_area_mm2: f64,
    /// [A/W] photodiode responsivity at 950 nm
    pub responsivity_a_w: f64,
    /// [mm] height of the photodiodes above the floor
    pub photodiode_height_mm: f64,
    /// [A/rt(Hz)] noise current density referred to the photodiode
    pub noise_a_rt_hz: f64,
    /// [Hz] bit rate of the link
    pub bit_rate_hz: f64,
}

/// Arenas, obstacles and bodies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldState {
    /// [struct] the walled arenas
    pub arenas: Vec<ArenaState>,
    /// [struct] the obstacles
    pub obstacles: Vec<ObstacleState>,
    /// [struct] one body per robot, in the order of `sim.robots`
    pub bodies: Vec<BodyState>,
}

/// One walled arena.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArenaState {
    /// [enum] `ellipse`, `rect` or `polygon`
    pub shape: ArenaShapeState,
    /// [mm] wall height
    pub wall_height_mm: f64,
    /// [enum] what the wall is made of, for the sonar: `smooth`, `painted`, `rough` or `fabric`
    pub material: MaterialName,
}

/// An arena's outline (world coordinates, mm; x east, y north).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ArenaShapeState {
    Ellipse(EllipseState),
    Rect(RectState),
    Polygon(PolygonState),
}

/// An axis-aligned ellipse.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EllipseState {
    /// [mm] centre, `[x, y]`
    pub centre_mm: [f64; 2],
    /// [mm] semi-axis along x
    pub semi_x_mm: f64,
    /// [mm] semi-axis along y
    pub semi_y_mm: f64,
}

/// An axis-aligned rectangle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectState {
    /// [mm] centre, `[x, y]`
    pub centre_mm: [f64; 2],
    /// [mm] full size, `[x, y]`
    pub size_mm: [f64; 2],
}

/// A closed polygon (the last vertex joins the first).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonState {
    /// [mm] the vertices, each `[x, y]`
    pub vertices_mm: Vec<[f64; 2]>,
}

/// A surface material of the sonar model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaterialName {
    Smooth,
    Painted,
    Rough,
    Fabric,
}

/// One obstacle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleState {
    /// [enum] `box` or `cylinder`
    pub shape: ObstacleShapeState,
    /// [enum] what it is made of, for the sonar (as `ArenaState.material`)
    pub material: MaterialName,
}

/// An obstacle's shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleShapeState {
    Box(BoxState),
    Cylinder(CylinderState),
}

/// A box standing on the floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxState {
    /// [mm] centre, `[x, y]`
    pub centre_mm: [f64; 2],
    /// [mm] full size along its own axes, `[x, y]`
    pub size_mm: [f64; 2],
    /// [rad] rotation, counter-clockwise
    pub angle_rad: f64,
    /// [mm] height
    pub height_mm: f64,
}

/// An upright cylinder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderState {
    /// [mm] centre, `[x, y]`
    pub centre_mm: [f64; 2],
    /// [mm] radius
    pub radius_mm: f64,
    /// [mm] height
    pub height_mm: f64,
}

/// A robot's body in the world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyState {
    /// [mm] rear-axle centre, x
    pub x_mm: f64,
    /// [mm] rear-axle centre, y
    pub y_mm: f64,
    /// [rad] heading, counter-clockwise from +x
    pub heading_rad: f64,
    /// [struct] the chassis
    pub chassis: ChassisState,
    /// [index] the arena the robot lives in (into `world.arenas`)
    pub arena: u32,
    /// [count] contacts begun
    pub collisions: u64,
    /// [flag] touching something after the last step
    pub in_contact: bool,
    /// [struct] what the robot touches now, sorted
    pub touching: Vec<TargetState>,
    /// [mm] path length of the rear-axle centre
    pub distance_mm: f64,
    /// [mm/s] the body's own ground speed under its left wheel (its rim may differ)
    pub motion_left_mm_s: f64,
    /// [mm/s] the body's own ground speed under its right wheel
    pub motion_right_mm_s: f64,
    /// [mm/s] the body's sideways speed at the axle, to its left
    pub motion_lateral_mm_s: f64,
    /// [flag] the left tyre slid at the end of the last step
    pub slide_left: bool,
    /// [flag] the right tyre slid at the end of the last step
    pub slide_right: bool,
    /// [flag] the tyres slid sideways at the end of the last step
    pub slide_sideways: bool,
}

/// A chassis: wheels and footprint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChassisState {
    /// [mm] distance between the drive wheels' contact points
    pub wheel_base_mm: f64,
    /// [mm] drive wheel diameter
    pub wheel_diameter_mm: f64,
    /// [mm] back edge of the footprint along the body axis, from the rear axle
    pub back_x_mm: f64,
    /// [mm] front edge of the footprint along the body axis, from the rear axle
    pub front_x_mm: f64,
    /// [mm] footprint width
    pub width_mm: f64,
    /// [mm] body height
    pub height_mm: f64,
}

/// Something a robot touches.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TargetState {
    /// The wall of arena n.
    Wall(u32),
    /// Obstacle n.
    Obstacle(u32),
    /// Robot n.
    Robot(u32),
}

/// A robot: its electronics and what the host knows about it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotState {
    /// [text] the robot's name
    pub name: String,
    /// [enum] `learning` or `dwarf`, with the board's state
    pub board: BoardState,
    /// [struct] sonar transducers in the order of the board's sets
    pub transducers: Vec<TransducerState>,
    /// [map] the firmware's symbols: name to value (an address or an EQU constant)
    pub symbols: BTreeMap<String, u16>,
    /// [struct] the infrared bits this robot keyed, oldest first (the first 120,000)
    pub ir_tx_log: Vec<IrBitState>,
}

/// A board.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum BoardState {
    Learning(Box<LearnerState>),
    Dwarf(Box<DwarfState>),
}

/// The learning robot's board: CPU, memory and devices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerState {
    /// [struct] the Z80
    pub cpu: CpuState,
    /// [hex] the EPROM, 0000h-7FFFh: 32,768 bytes as 65,536 hex digits
    pub rom: String,
    /// [hex] the RAM, 8000h-FFFFh: 32,768 bytes as 65,536 hex digits
    pub ram: String,
    /// [struct] the IM 2 daisy chain
    pub intc: IntcState,
    /// [struct] the four-channel timer
    pub timer: TimerState,
    /// [struct] the sonar controller
    pub sonar: SonarState,
    /// [struct] the motor driver
    pub motors: MotorDriverState,
    /// [struct] the infrared modem
    pub ir: IrModemState,
    /// [struct] the front panel
    pub panel: PanelState,
    /// [count] writes to EPROM addresses (ignored by the chip)
    pub rom_writes: u64,
    /// [flag] the last opcode fetch read an ED prefix (for RETI snooping)
    pub last_fetch_was_ed: bool,
    /// [T] the /INT line cannot change before this time unless a port is touched
    pub int_valid_until_t: u64,
    /// [flag] the /INT line (true = asserted)
    pub int_level: bool,
}

/// The Z80's registers and the state between instructions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CpuState {
    /// [byte] A
    pub a: u8,
    /// [byte] F
    pub f: u8,
    /// [byte] B
    pub b: u8,
    /// [byte] C
    pub c: u8,
    /// [byte] D
    pub d: u8,
    /// [byte] E
    pub e: u8,
    /// [byte] H
    pub h: u8,
    /// [byte] L
    pub l: u8,
    /// [byte] AF' (16 bits)
    pub af_alt: u16,
    /// [byte] BC' (16 bits)
    pub bc_alt: u16,
    /// [byte] DE' (16 bits)
    pub de_alt: u16,
    /// [byte] HL' (16 bits)
    pub hl_alt: u16,
    /// [byte] IX (16 bits)
    pub ix: u16,
    /// [byte] IY (16 bits)
    pub iy: u16,
    /// [byte] SP (16 bits)
    pub sp: u16,
    /// [byte] PC (16 bits)
    pub pc: u16,
    /// [byte] WZ (MEMPTR), the internal address latch (16 bits)
    pub wz: u16,
    /// [byte] I
    pub i: u8,
    /// [byte] R
    pub r: u8,
    /// [flag] IFF1
    pub iff1: bool,
    /// [flag] IFF2
    pub iff2: bool,
    /// [count] interrupt mode (0, 1 or 2)
    pub im: u8,
    /// [flag] the last instruction was EI (interrupts wait one more instruction)
    pub ei_delay: bool,
    /// [flag] a RETI/RETN is completing (the daisy chain sees it)
    pub reti_delay: bool,
    /// [flag] the last instruction was LD A,I or LD A,R (an interrupt now resets P/V)
    pub p: bool,
    /// [byte] Q: the flags the last instruction wrote (0 if none)
    pub q: u8,
    /// [flag] in HALT
    pub halted: bool,
    /// [T] when the next machine cycle starts
    pub t: u64,
    /// [count] a DD/FD prefix fetched whose instruction comes next: 0 none, 1 DD, 2 FD; +4
    /// if it came from the device in an IM 0 response
    pub pending_prefix: u8,
    /// [byte] Q of the previous instruction (SCF and CCF read it)
    pub last_q: u8,
    /// [enum] what the last step was: `instruction`, `prefix`, `halted`, `interrupt`,
    /// `nmi`, or `null` before the first
    pub last_step: Option<StepName>,
}

/// What one CPU step did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepName {
    Instruction,
    Prefix,
    Halted,
    Interrupt,
    Nmi,
}

/// A Seven Dwarf's board: EEPROM, sensors, two 4-bit motor drivers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DwarfState {
    /// [hex] the EEPROM: 256 bytes as 512 hex digits
    pub eeprom: String,
    /// [struct] the two sonar pairs and range comparators
    pub sonar: DwarfSonarState,
    /// [struct] the left motor driver
    pub left: DwarfMotorState,
    /// [struct] the right motor driver
    pub right: DwarfMotorState,
    /// [byte] the four mode switches (bits 3..0)
    pub mode: u8,
    /// [T] the board's time
    pub now_t: u64,
    /// [struct] the latest look-up latches, oldest first
    pub latches: Vec<LatchState>,
    /// [count] how many latches are kept
    pub latch_limit: u32,
}

/// One look-up of the Dwarf's EEPROM.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatchState {
    /// [T] when it latched
    pub t: u64,
    /// [byte] the EEPROM address (mode switches and sensor nibble)
    pub address: u8,
    /// [byte] the data (left nibble, right nibble)
    pub data: u8,
}

/// A sonar transducer on a robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransducerState {
    /// [mm] position from the rear-axle centre in body coordinates, `[forward, left]`
    pub position_mm: [f64; 2],
    /// [rad] axis relative to the robot's heading, counter-clockwise
    pub angle_rad: f64,
    /// [deg] full -6 dB pulse-echo beam width
    pub beam_width_deg: f64,
}

/// The loss process of a link as it starts, before its state is drawn from the stationary
/// distribution on its own stream.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkLossState {
    /// [1] Gilbert-Elliott: probability per bit period of Good to Bad
    pub p_good_to_bad: f64,
    /// [1] Gilbert-Elliott: probability per bit period of Bad to Good
    pub p_bad_to_good: f64,
    /// [1] bit error probability added in the Bad state
    pub error_in_bad: f64,
}

/// One direction of an infrared link and its error process.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkState {
    /// [index] the transmitting robot
    pub tx: u32,
    /// [index] the receiving robot
    pub rx: u32,
    /// [1] Gilbert-Elliott: probability per bit period of Good to Bad
    pub p_good_to_bad: f64,
    /// [1] Gilbert-Elliott: probability per bit period of Bad to Good
    pub p_bad_to_good: f64,
    /// [1] bit error probability added in the Bad state
    pub error_in_bad: f64,
    /// [flag] in the Bad state now
    pub bad: bool,
    /// [rng] the link's error stream
    pub rng: rand_pcg::Pcg32,
    /// [count] the bit period the loss chain was last advanced to (`null`: never)
    pub period: Option<u64>,
    /// [count] bits sent over the link
    pub bits_sent: u64,
    /// [count] bits the link flipped
    pub bits_flipped: u64,
}

/// A sonar ping in flight, heard by every robot (cross-talk).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PingState {
    /// [index] the robot that sent it
    pub robot: u32,
    /// [enum] its set: `forward`, `front_left` or `front_right` (a Dwarf's pairs: `front_left`, `front_right`)
    pub set: SonarSetName,
    /// [T] start of the transmit burst
    pub t0: u64,
    /// [mm] the transmitter's place in the world, `[x, y]`
    pub origin_mm: [f64; 2],
    /// [rad] the transmitter's axis in the world, counter-clockwise from +x
    pub axis_rad: f64,
    /// [deg] the transmitter's full -6 dB beam width
    pub beam_width_deg: f64,
}

/// One row of the events log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventState {
    /// [T] when it happened
    pub t: u64,
    /// [index] the robot
    pub robot: u32,
    /// [text] what happened
    pub what: String,
}

/// One row of the pose log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseRowState {
    /// [T] time of the row
    pub t: u64,
    /// [index] the robot
    pub robot: u32,
    /// [mm] rear-axle centre, x
    pub x_mm: f64,
    /// [mm] rear-axle centre, y
    pub y_mm: f64,
    /// [deg] heading, counter-clockwise from +x
    pub heading_deg: f64,
    /// [mm/s] left wheel speed
    pub left_mm_s: f64,
    /// [mm/s] right wheel speed
    pub right_mm_s: f64,
}
