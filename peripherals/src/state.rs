//! The devices' saved state: plain data with public fields, the part of the snapshot file
//! (`docs/snapshots.md`) that lies inside the devices. Only this crate can see inside its
//! devices, so each device converts itself to and from its state here (`state()` and
//! `from_state()` next to its definition); the snapshot schema in `robo80-emu` nests these
//! types. A field of a device can be renamed or restructured freely: only its conversion
//! changes, never these types (changing these is a change of the file format, see the version
//! rule in `robo80_emu::snapshot::VERSION`).
//!
//! Every field's doc comment starts with its unit in brackets (`T` = T-states of the 8 MHz
//! clock, 125 ns; `1` = a plain number; `flag`, `count`, `byte` = register bits as the port
//! map shows them); a test checks `docs/snapshots.md` against these comments.

use rand_pcg::Pcg32;
use serde::{Deserialize, Serialize};

/// A saved state no device can have: the field (a path below the device) and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {why}")]
pub struct StateError {
    pub field: String,
    pub why: String,
}

impl StateError {
    pub fn new(field: impl Into<String>, why: impl Into<String>) -> Self {
        StateError { field: field.into(), why: why.into() }
    }

    /// The same error one level down: `prefix.field`.
    pub fn within(self, prefix: &str) -> Self {
        StateError { field: format!("{prefix}.{}", self.field), why: self.why }
    }
}

/// The IM 2 daisy chain ([`crate::intc::InterruptController`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntcState {
    /// [count] sources wired to the chain, at most 8 (`intc::MAX_SOURCES`)
    pub sources: u32,
    /// [byte] the vector register (the vector of source n is this + 2n)
    pub vector: u8,
    /// [byte] interrupt enable, one bit per source
    pub enable: u8,
    /// [byte] request lines as last copied from the devices, one bit per source
    pub request: u8,
    /// [byte] sources acknowledged and not yet ended by RETI, one bit per source
    pub in_service: u8,
}

/// The front panel: mode switches and LEDs ([`crate::panel::Panel`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PanelState {
    /// [byte] the mode switches as the firmware reads them
    pub switches: u8,
    /// [byte] the LED latch as the firmware last wrote it
    pub leds: u8,
}

/// The four-channel timer ([`crate::timer::Timer`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimerState {
    /// [struct] channels 0 to 3
    pub channels: [TimerChannelState; 4],
    /// [T] the time the timer has been advanced to
    pub now_t: u64,
}

/// One timer channel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimerChannelState {
    /// [byte] the control register
    pub ctrl: u8,
    /// [count] the time constant register (0 means 256)
    pub time_constant: u8,
    /// [flag] counting
    pub running: bool,
    /// [T] timer mode: when the count next reaches zero
    pub next_zero_t: u64,
    /// [count] counter mode: input pulses left until zero (1 to 256)
    pub count: u32,
    /// [flag] the zero-count status bit (the interrupt request when enabled)
    pub zero_flag: bool,
    /// [count] zero counts since power-on
    pub zero_total: u64,
}

/// The sonar controller of the learning robot ([`crate::sonar::Sonar`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarState {
    /// [struct] the analog front end's parameters
    pub front_end: FrontEndState,
    /// [byte] the control register
    pub ctrl: u8,
    /// [byte] the status register
    pub status: u8,
    /// [count] the latched range counter (ticks of `front_end.tick_t`)
    pub range: u16,
    /// [T] the time the controller has been advanced to
    pub now_t: u64,
    /// [struct] the ping under way, if any
    pub active: Option<SonarPingState>,
    /// [struct] the last ping completed, if any
    pub last: Option<SonarPingState>,
    /// [struct] what each set (forward, front left, front right) hears now
    pub profiles: [EchoProfileState; 3],
    /// [rng] the comparator noise stream of each set
    pub noise: [Pcg32; 3],
    /// [rng] while a ping is under way, its set's noise stream as the ping started (a late
    /// echo reruns the comparator from it); `null` otherwise
    pub ping_noise: Option<Pcg32>,
}

/// The sonar's analog front end ([`crate::sonar::acoustics::FrontEnd`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrontEndState {
    /// [count] burst length in cycles of 40 kHz (one cycle = 200 T)
    pub burst_cycles: u32,
    /// [T] range counter clock period
    pub tick_t: u64,
    /// [count] range counter ticks after which a ping gives up
    pub timeout_ticks: u32,
    /// [mV] detection threshold at the start of the burst
    pub v0_mv: f64,
    /// [mV] threshold floor
    pub vmin_mv: f64,
    /// [us] threshold decay time constant
    pub tau_us: f64,
    /// [mV] direct transmitter-to-receiver cross-talk during the burst
    pub crosstalk_mv: f64,
    /// [us] decay time constant of the transmitter's ringing after the burst
    pub ring_tau_us: f64,
    /// [us] envelope rise and fall time constant of transducer and filter
    pub rise_us: f64,
    /// [mV] RMS noise at the comparator input
    pub noise_rms_mv: f64,
    /// [mV] saturation of the receive amplifier and detector
    pub vsat_mv: f64,
}

/// One sonar ping ([`crate::sonar::PingRecord`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarPingState {
    /// [enum] the set: `forward`, `front_left` or `front_right`
    pub set: SonarSetName,
    /// [T] start of the transmit burst
    pub start_t: u64,
    /// [T] end of the transmit burst
    pub burst_end_t: u64,
    /// [flag] the threshold held at its floor (the HOLD_MIN bit)
    pub hold_min: bool,
    /// [count] the latched counter value (the time-out count on a time-out)
    pub count: u16,
    /// [flag] no echo before the time-out
    pub timed_out: bool,
    /// [T] when DONE rises
    pub done_t: u64,
}

/// A sonar set of the learning robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SonarSetName {
    Forward,
    FrontLeft,
    FrontRight,
}

/// The echoes one sonar set hears ([`crate::sonar::EchoProfile`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EchoProfileState {
    /// [struct] the echoes, nearest first
    pub echoes: Vec<EchoState>,
}

/// One echo at the receiver.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EchoState {
    /// [mm] one-way range (half the path)
    pub range_mm: f64,
    /// [mV] envelope amplitude at the receiver
    pub amplitude_mv: f64,
}

/// The two motor channels of the learning robot ([`crate::motor::MotorDriver`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorDriverState {
    /// [byte] the left and right motor registers as last written
    pub regs: [u8; 2],
    /// [struct] left and right channel
    pub channels: [MotorChannelState; 2],
}

/// A Dwarf's 4-bit motor driver ([`crate::motor::DwarfMotor`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DwarfMotorState {
    /// [struct] the PWM, bridge and motor behind it
    pub channel: MotorChannelState,
    /// [byte] the nibble last latched (bit 3 direction, bits 2..0 speed)
    pub nibble: u8,
}

/// PWM generator, H-bridge and d.c. motor of one wheel ([`crate::motor::MotorChannel`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorChannelState {
    /// [T] length of one PWM step
    pub pwm_step_t: u64,
    /// [count] PWM steps per period (the full-speed level)
    pub pwm_steps: u8,
    /// [count] shoot-through attempts the bridge refused
    pub bridge_faults: u64,
    /// [struct] the motor's parameters and state
    pub motor: DcMotorState,
    /// [enum] the bridge mode: `coast`, `forward`, `reverse` or `brake`
    pub mode: DriveModeName,
    /// [count] the PWM level (0 to `pwm_steps`)
    pub level: u8,
    /// [V] the motor supply
    pub supply_v: f64,
    /// [T] the time the channel has been advanced to
    pub now_t: u64,
}

/// An H-bridge mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveModeName {
    Coast,
    Forward,
    Reverse,
    Brake,
}

/// A d.c. motor with gearbox and wheel ([`crate::motor::DcMotor`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DcMotorState {
    /// [ohm] armature resistance
    pub r_ohm: f64,
    /// [H] armature inductance
    pub l_h: f64,
    /// [V s/rad] back-EMF (and torque) constant
    pub ke_v_s_rad: f64,
    /// [kg m^2] rotor inertia with gearbox and wheel, at the motor shaft
    pub j_kg_m2: f64,
    /// [N m s/rad] viscous friction at the motor shaft
    pub b_nm_s_rad: f64,
    /// [N m] Coulomb friction at the motor shaft
    pub coulomb_nm: f64,
    /// [1] gearbox reduction
    pub gear_ratio: f64,
    /// [mm] wheel radius
    pub wheel_radius_mm: f64,
    /// [V] drop of a bridge's freewheel diode
    pub diode_v: f64,
    /// [A] armature current
    pub current_a: f64,
    /// [rad/s] motor shaft speed
    pub speed_rad_s: f64,
    /// [mm] distance the wheel's rim has turned through
    pub travel_mm: f64,
}

/// The infrared modem and UART ([`crate::ir::IrModem`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrModemState {
    /// [T] the time the modem has been advanced to
    pub now_t: u64,
    /// [byte] the control register
    pub ctrl: u8,
    /// [byte] the channel register (carrier select)
    pub channel: u8,
    /// [byte] the status register
    pub status: u8,
    /// [byte] the receive data register
    pub rx_data: u8,
    /// [byte] the transmit holding register, if full
    pub tx_holding: Option<u8>,
    /// [T/3] end of the frame in the transmit shift register, in thirds of a T-state
    pub tx_busy_until_thirds: u64,
    /// [struct] bits keyed and not yet taken by the simulation
    pub tx_out: Vec<IrBitState>,
    /// [struct] bits received and not yet sampled
    pub rx_pending: Vec<IrBitState>,
    /// [enum] the receiver: `idle`, or `frame` in a frame
    pub rx: IrRxState,
    /// [T] the last time a carrier was heard, if ever
    pub last_carrier_t: Option<u64>,
    /// [struct] bytes received, oldest first (bounded by the modem)
    pub rx_log: Vec<RxByteState>,
}

/// The UART receiver.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum IrRxState {
    Idle,
    Frame(IrFrameState),
}

/// A frame being received.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrFrameState {
    /// [T/3] start of the start bit, in thirds of a T-state
    pub start_thirds: u64,
    /// [index] the next bit to sample (1 to 9; 9 is the stop bit)
    pub next_bit: u64,
    /// [byte] data bits so far, LSB first
    pub shift: u8,
}

/// One infrared bit on the air ([`crate::ir::IrBit`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrBitState {
    /// [T] start of the bit
    pub t: u64,
    /// [index] carrier channel (0 to 4)
    pub channel: u8,
    /// [flag] the bit's value
    pub bit: bool,
}

/// One byte the UART received ([`crate::ir::RxByte`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RxByteState {
    /// [T] the stop bit's sample (when RX_FULL rose)
    pub t: u64,
    /// [byte] the byte
    pub byte: u8,
    /// [flag] the stop bit was 0
    pub framing_error: bool,
    /// [flag] the previous byte had not been read
    pub overrun: bool,
}

/// A Dwarf's two sonar pairs and range comparators ([`crate::dwarf::DwarfSonar`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DwarfSonarState {
    /// [struct] what the left and right pair hear now
    pub profiles: [EchoProfileState; 2],
    /// [rng] the noise stream of each pair
    pub noise: [Pcg32; 2],
    /// [count] the next sensing cycle (of `dwarf::CYCLE_T`) whose latch has not happened
    pub cycle: u64,
    /// [byte] the sensor nibble last latched (bit 3 side, bits 2..0 range code)
    pub nibble: u8,
    /// [mm] the ranges last measured by the left and right pair (`null`: no echo)
    pub ranges_mm: [Option<f64>; 2],
    /// [T] the time the sensors have been advanced to
    pub now_t: u64,
    /// [struct] where the Dwarf's cycles fall on the simulation's clock
    pub clock: DwarfClockState,
}

/// A Dwarf's clock ([`crate::dwarf::DwarfClock`]): cycle n pings at
/// `phase_t + floor(200,000 n x 10^9 / (10^9 + crystal_ppb))`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DwarfClockState {
    /// [T] from the simulation's start to the first ping (below one cycle of this crystal)
    pub phase_t: u64,
    /// [ppb] the crystal's frequency error, parts per billion (-100,000 to 100,000)
    pub crystal_ppb: i64,
}
