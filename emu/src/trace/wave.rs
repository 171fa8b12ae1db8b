//! Waveforms of a robot in its world, for a VCD file ([`super::vcd`]).
//!
//! A [`WaveRecorder`] is a [`Probe`] on one learning robot; with [`WaveRecorder::sample_world`]
//! called after each quantum it also follows every robot's pose. [`WaveRecorder::scopes`] turns
//! what it saw into one VCD scope per robot. Signals of the probed robot:
//!
//! | signal | what | source |
//! |---|---|---|
//! | `port`, `data`, `iorq_rd`, `iorq_wr` | each I/O cycle, strobe 1 T wide at its strobe T-state | the bus |
//! | `int_ack` | interrupt acknowledge cycles | the bus |
//! | `int_n` | /INT (active low) as the CPU samples it, at its instruction boundaries | the daisy chain |
//! | `pwm_left`, `pwm_right` | PWM output: on while the free-running counter is below the level | motor register writes, `Pwm::phase_at` |
//! | `hbridge_left`, `hbridge_right` | gates Q4..Q1 (bit 0 = Q1) | `MotorChannel::gates` |
//! | `sonar_tx`, `sonar_set` | burst on (start to burst end), set of the ping | the ping's record |
//! | `sonar_echo` | comparator crossing latched the range (1 from the crossing to the next ping) | the ping's record |
//! | `sonar_range` | the latched count (1 count = 0.686 mm; time-out 1575) | the ping's record |
//! | `ir_tx` | the UART's TX line, bit by bit (1 = mark = idle) | the modem's keyed bits |
//! | `ir_rx` | the RX line as the UART framed it: start, 8 data LSB first, stop, placed back from each received byte's stop-bit sample | the modem's receive log (its last 256 bytes) |
//! | `sonar_threshold_mv` (real) | comparator threshold during a ping, `FrontEnd::threshold_mv`, every 5 us; V0 between pings | front end |
//! | `motor_left_a`, `motor_right_a`, `wheel_left_mm_s`, `wheel_right_mm_s` (real) | every `sample_t` | `MotorChannel::probe_at` (no side effects) |
//!
//! Every robot: `x_mm`, `y_mm`, `heading_deg` (real), once a quantum (0.4 ms).

use super::probe::{Flow, Probe};
use super::vcd::{RealSignal, Scope, Signal};
use super::BusEvent;
use crate::board::LearnerHardware;
use crate::bus::Cycle;
use crate::sim::{Machine, Sim};
use crate::time::Tstates;
use crate::z80::Z80;
use robo80_peripherals::ir::BIT_THIRDS;
use robo80_peripherals::motor::driver::decode;
use robo80_peripherals::motor::{DriveMode, MotorChannel, Pwm};
use robo80_peripherals::sonar::PingRecord;

/// Motor driver ports (LEFT, RIGHT) and the sonar's CTRL port.
const MOTOR_PORTS: [u8; 2] = [0x30, 0x31];
const SONAR_CTRL: u8 = 0x20;
/// Threshold sample period, T-states (5 us).
const THRESHOLD_STEP_T: u64 = 40;

/// Records one robot's signals between `from_t` and `to_t`.
pub struct WaveRecorder {
    pub from_t: u64,
    pub to_t: u64,
    /// Analogue motor sample period, T-states.
    pub sample_t: u64,
    robot: usize,
    io: [Signal; 5],
    int_n: Signal,
    motor_writes: [Vec<(u64, u8)>; 2],
    pings: Vec<PingRecord>,
    analog: [RealSignal; 4],
    next_sample_t: u64,
    poses: Vec<[RealSignal; 3]>,
}

impl WaveRecorder {
    /// A recorder for robot `robot` of a simulation of `robots` robots.
    pub fn new(robot: usize, robots: usize, from_t: u64, to_t: u64, sample_t: u64) -> Self {
        WaveRecorder {
            from_t,
            to_t,
            sample_t: sample_t.max(1),
            robot,
            io: [
                Signal::new("port", 8),
                Signal::new("data", 8),
                Signal::new("iorq_rd", 1),
                Signal::new("iorq_wr", 1),
                Signal::new("int_ack", 1),
            ],
            int_n: Signal::new("int_n", 1),
            motor_writes: [Vec::new(), Vec::new()],
            pings: Vec::new(),
            analog: [
                RealSignal::new("motor_left_a"),
                RealSignal::new("motor_right_a"),
                RealSignal::new("wheel_left_mm_s"),
                RealSignal::new("wheel_right_mm_s"),
            ],
            next_sample_t: from_t,
            poses: (0..robots)
                .map(|_| {
                    [
                        RealSignal::new("x_mm"),
                        RealSignal::new("y_mm"),
                        RealSignal::new("heading_deg"),
                    ]
                })
                .collect(),
        }
    }

    fn window(&self, t: u64) -> bool {
        (self.from_t..self.to_t).contains(&t)
    }

    /// Every robot's pose at the simulation's time (call after each quantum).
    pub fn sample_world(&mut self, sim: &Sim) {
        let t = sim.now.0;
        if !self.window(t) {
            return;
        }
        for (i, body) in sim.world.robots.iter().enumerate() {
            if let Some(p) = self.poses.get_mut(i) {
                p[0].set(t, body.pose.x_mm);
                p[1].set(t, body.pose.y_mm);
                p[2].set(t, body.pose.heading_wrapped().to_degrees());
            }
        }
    }

    /// One scope per robot (`robot0`, ...), the probed one with all its signals.
    pub fn scopes(&self, sim: &Sim) -> Vec<Scope> {
        let mut scopes = Vec::new();
        for (i, r) in sim.robots.iter().enumerate() {
            let mut scope = Scope { name: r.name.clone(), ..Scope::default() };
            if i == self.robot {
                if let Machine::Learning(m) = &r.machine {
                    self.electronics(&mut scope, &m.hw, &r.ir_tx_log);
                }
            }
            scope.reals.extend(self.poses.get(i).cloned().into_iter().flatten());
            scopes.push(scope);
        }
        scopes
    }

    fn electronics(
        &self,
        scope: &mut Scope,
        hw: &LearnerHardware,
        tx: &[robo80_peripherals::ir::IrBit],
    ) {
        scope.wires.extend(self.io.iter().cloned());
        scope.wires.push(self.int_n.clone());
        for (k, side) in ["left", "right"].iter().enumerate() {
            let (pwm, bridge) = self.pwm_waves(k, side);
            scope.wires.push(pwm);
            scope.wires.push(bridge);
        }
        let (lo, hi) = (self.from_t, self.to_t);
        // Sonar.
        let mut stx = Signal::new("sonar_tx", 1);
        let mut sset = Signal::new("sonar_set", 2);
        let mut echo = Signal::new("sonar_echo", 1);
        let mut range = Signal::new("sonar_range", 16);
        let mut thr = RealSignal::new("sonar_threshold_mv");
        let fe = hw.sonar.front_end();
        thr.set(lo, fe.v0_mv);
        for p in &self.pings {
            // The waveform's times are plain T-state numbers (VCD).
            let (start_t, burst_end_t, done_t) = (p.start_t.0, p.burst_end_t.0, p.done_t.0);
            if done_t < lo || start_t >= hi {
                continue;
            }
            let s = start_t.max(lo);
            stx.set(s, 1);
            sset.set(s, p.set as u64);
            echo.set(s, 0);
            if burst_end_t < hi {
                stx.set(burst_end_t.max(lo), 0);
            }
            let mut t = start_t;
            while t < done_t.min(hi) {
                if t >= lo {
                    let us = (t - start_t) as f64 / 8.0;
                    thr.set(t, fe.threshold_mv(us, p.hold_min));
                }
                t += THRESHOLD_STEP_T;
            }
            if done_t < hi {
                thr.set(done_t.max(lo), fe.v0_mv);
                range.set(done_t, p.count as u64);
                if !p.timed_out {
                    echo.set(done_t, 1);
                }
            }
        }
        // The UART's lines.
        let mut itx = Signal::new("ir_tx", 1);
        itx.set(lo, 1);
        for b in tx.iter().filter(|b| (lo..hi).contains(&b.t.0)) {
            itx.set(b.t.0, b.bit as u64);
        }
        let mut irx = Signal::new("ir_rx", 1);
        irx.set(lo, 1);
        for byte in hw.ir.rx_log() {
            // The stop bit is sampled mid-bit: the start bit began 9.5 bits earlier.
            let stop_sample_thirds = byte.t.0 * 3;
            let Some(start3) = stop_sample_thirds.checked_sub(BIT_THIRDS * 19 / 2) else {
                continue;
            };
            let bits = std::iter::once(false)
                .chain((0..8).map(|i| byte.byte >> i & 1 == 1))
                .chain(std::iter::once(!byte.framing_error));
            for (k, bit) in bits.enumerate() {
                let t = (start3 + k as u64 * BIT_THIRDS) / 3;
                if (lo..hi).contains(&t) {
                    irx.set(t, bit as u64);
                }
            }
            let end = (start3 + 10 * BIT_THIRDS) / 3;
            if (lo..hi).contains(&end) {
                irx.set(end, 1);
            }
        }
        scope.wires.extend([stx, sset, echo, range, itx, irx]);
        scope.reals.push(thr);
        scope.reals.extend(self.analog.iter().cloned());
    }

    /// The PWM output and bridge gates of channel `k` from its register writes.
    fn pwm_waves(&self, k: usize, side: &str) -> (Signal, Signal) {
        let mut pwm = Signal::new(&format!("pwm_{side}"), 1);
        let mut gates = Signal::new(&format!("hbridge_{side}"), 4);
        let p = Pwm::LEARNER;
        let period = p.period_t();
        let (lo, hi) = (self.from_t, self.to_t);
        // Segments of constant register value; the channel starts coasting at level 0.
        let mut segs: Vec<(u64, u8)> = vec![(0, 0)];
        segs.extend(self.motor_writes[k].iter().copied());
        for (i, &(start, value)) in segs.iter().enumerate() {
            let end = segs.get(i + 1).map_or(hi, |&(t, _)| t).min(hi);
            let (mode, level) = decode(value);
            let mut t = start.max(lo);
            while t < end {
                let (on, phase_end) = p.phase_at(Tstates(t), level);
                let on = on && level > 0;
                pwm.set(t, on as u64);
                gates.set(t, gate_bits(mode, on));
                // Constant levels need no edges: jump to the segment's end.
                t = if level == 0 || level >= p.steps { end } else { phase_end.0.min(end) };
                debug_assert!(period > Tstates::ZERO);
            }
        }
        (pwm, gates)
    }
}

fn gate_bits(mode: DriveMode, on: bool) -> u64 {
    let g = MotorChannel::gates(mode, on);
    g.q1 as u64 | (g.q2 as u64) << 1 | (g.q3 as u64) << 2 | (g.q4 as u64) << 3
}

impl Probe for WaveRecorder {
    fn after(&mut self, cpu: &Z80, hw: &LearnerHardware, cycles: &[BusEvent]) -> Flow {
        for e in cycles {
            let port = e.addr as u8;
            match e.cycle {
                Cycle::IoWrite => {
                    if let Some(k) = MOTOR_PORTS.iter().position(|&p| p == port) {
                        self.motor_writes[k].push((e.t.0, e.value));
                    }
                    if port == SONAR_CTRL {
                        if let Some(p) = hw.sonar.active_ping() {
                            if self.pings.last().is_none_or(|l| l.start_t != p.start_t) {
                                self.pings.push(p.clone());
                            }
                        }
                    }
                }
                Cycle::IoRead | Cycle::IntAck => {}
                _ => continue,
            }
            if !self.window(e.t.0) {
                continue;
            }
            let t = e.t.0;
            let [port_s, data, rd, wr, ack] = &mut self.io;
            let strobe = match e.cycle {
                Cycle::IoRead => rd,
                Cycle::IoWrite => wr,
                _ => ack,
            };
            if e.cycle != Cycle::IntAck {
                port_s.set(t, port as u64);
                data.set(t, e.value as u64);
            }
            strobe.set(t, 1);
            strobe.set(t + 1, 0);
        }
        let t = cpu.t.0;
        if self.window(t) {
            self.int_n.set(t, !hw.intc.int_line() as u64);
        }
        while self.next_sample_t <= t && self.next_sample_t < self.to_t {
            let s = self.next_sample_t;
            for k in 0..2 {
                if let Some(ch) = hw.motors.channel(k) {
                    let c = ch.probe_at(Tstates(s));
                    self.analog[k].set(s, c.current_a());
                    self.analog[2 + k].set(s, c.wheel_speed_mm_s());
                }
            }
            self.next_sample_t += self.sample_t;
        }
        Flow::Go
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pwm_edges_of_level_5_by_hand() {
        let mut r = WaveRecorder::new(0, 1, 0, 3_000, 800);
        // Forward (mode 1 in bits 7..6), level 5, written at T 1000; coast (00h) at 2500.
        r.motor_writes[0] = vec![(1_000, 0x45), (2_500, 0x00)];
        let (pwm, gates) = r.pwm_waves(0, "left");
        // Period 15 x 64 = 960 T from T 0; level 5 is on for 5 x 64 = 320 T of each: on at the
        // write (inside 960..1280), off at 1280, on at 1920, off at 2240, coast from 2500.
        assert_eq!(pwm.changes, [(0, 0), (1_000, 1), (1_280, 0), (1_920, 1), (2_240, 0)]);
        // Forward on-phase: Q1 + Q4 = 9; off-phase brakes on the low side: Q2 + Q4 = 10.
        assert_eq!(
            gates.changes,
            [(0, 0), (1_000, 9), (1_280, 10), (1_920, 9), (2_240, 10), (2_500, 0)]
        );
    }
}
