//! What a running simulation can ever hold, checked on a loaded snapshot's schema before
//! anything is built from it: lists a device keeps bounded, counters that count events of
//! the clock, values of a few bits, times that cannot lie ahead of their device's clock.
//! Each bound is derived from the device (the reason is in the check's message and comment);
//! a value past it is refused naming the field by its path in the file
//! (`sim.robots[0].board.learning.ir.tx_out: 11 bits, ...`).
//!
//! A snapshot is written between quanta (`robo80 run --save-snapshot` stops at a quantum's
//! end), so the bounds are those of a simulation at a quantum's end. Clocks against
//! `sim.now_t` are `super::check_device_clocks`'s; lengths of memories, indices and geometry
//! are `super::check`'s.

use super::schema::{BoardState, DwarfState, LearnerState, SimState};
use super::MAX_CLOCK_LEAD_T;
use crate::board::dwarf::LATCH_LIMIT;
use crate::sim::QUANTUM_T;
use robo80_peripherals::ir::{BIT_THIRDS, FRAME_BITS, RX_LOG_MAX};
use robo80_peripherals::state::{EchoProfileState, IrBitState, IrRxState, TimerState};

/// Infrared carrier channels a transmitter keys (0 to 4; `ir::CARRIERS_HZ`).
const IR_CARRIERS: u8 = robo80_peripherals::ir::CARRIERS_HZ.len() as u8;
/// One UART frame on the air: 10 bits at 1200 baud, 66,667 T (in thirds of a T-state:
/// 200,000).
const FRAME_THIRDS: u64 = FRAME_BITS * BIT_THIRDS;
const FRAME_T: u64 = FRAME_THIRDS.div_ceil(3);
/// The timer's longest period: prescaler 256 times a time constant of 256.
const TIMER_MAX_PERIOD_T: u64 = 256 * 256;
/// The timer's shortest period (prescaler 16, time constant 1): a channel counts at most one
/// zero per 16 T (a counter channel counts zeros of the channel before it, no faster).
const TIMER_MIN_PERIOD_T: u64 = 16;
/// A Z80 memory write is a 3 T machine cycle.
const WRITE_CYCLE_T: u64 = 3;
/// A body's own velocity (mm/s) is at most what its wheels may turn at (a motor channel's
/// wheel speed is bounded at 10 m/s): a push shares the bodies' speeds, it never adds to them.
const MAX_BODY_SPEED_MM_S: f64 = 10_000.0;

/// The first value of `s` past what a running simulation can hold, as `path: reason`.
pub(super) fn check(s: &SimState) -> Result<(), String> {
    // Bits stamped by a frame under way: its start is at most a clock lead past sim.now_t.
    let bits_until_t = s.now_t.saturating_add(MAX_CLOCK_LEAD_T).saturating_add(FRAME_T);
    for (i, r) in s.robots.iter().enumerate() {
        let at = format!("sim.robots[{i}]");
        match &r.board {
            BoardState::Learning(l) => {
                let links_in = s.links.iter().filter(|k| k.rx as usize == i).count();
                learner(l, links_in, bits_until_t, &format!("{at}.board.learning"))?;
            }
            BoardState::Dwarf(d) => dwarf(d, &format!("{at}.board.dwarf"))?,
        }
        ir_bits(&r.ir_tx_log, bits_until_t, &format!("{at}.ir_tx_log"))?;
    }
    links(s, bits_until_t)?;
    // A contact begins at most once per quantum with each thing there is.
    let things = s.world.arenas.len() + s.world.obstacles.len() + s.world.bodies.len();
    let contacts = (s.now_t / QUANTUM_T + 1).saturating_mul(things as u64);
    for (i, b) in s.world.bodies.iter().enumerate() {
        for (name, v) in [
            ("motion_left_mm_s", b.motion_left_mm_s),
            ("motion_right_mm_s", b.motion_right_mm_s),
            ("motion_lateral_mm_s", b.motion_lateral_mm_s),
        ] {
            if !(v.is_finite() && v.abs() <= MAX_BODY_SPEED_MM_S) {
                return Err(format!(
                    "sim.world.bodies[{i}].{name}: {v} mm/s, a body moves at most \
                     {MAX_BODY_SPEED_MM_S} mm/s (the bound on a wheel's speed)"
                ));
            }
        }
        if b.collisions > contacts {
            return Err(format!(
                "sim.world.bodies[{i}].collisions: {}, more than one contact begun per quantum \
                 with each of {things} things by sim.now_t ({contacts})",
                b.collisions
            ));
        }
    }
    // The logs are written at a quantum's end, the time the simulation then has.
    for (k, e) in s.events.iter().enumerate() {
        not_after(e.t, s.now_t, &format!("sim.events[{k}].t"), "sim.now_t")?;
    }
    for (k, p) in s.poses.iter().enumerate() {
        not_after(p.t, s.now_t, &format!("sim.poses[{k}].t"), "sim.now_t")?;
    }
    Ok(())
}

fn not_after(t: u64, limit: u64, at: &str, what: &str) -> Result<(), String> {
    if t > limit {
        return Err(format!("{at}: T-state {t} is after {what} ({limit})"));
    }
    Ok(())
}

fn at_most(v: u64, max: u64, at: &str, why: &str) -> Result<(), String> {
    if v > max {
        return Err(format!("{at}: {v}, at most {max} ({why})"));
    }
    Ok(())
}

/// Infrared bits on the air: a carrier channel a transmitter keys, a time no later than a
/// frame under way can stamp.
fn ir_bits(bits: &[IrBitState], until_t: u64, at: &str) -> Result<(), String> {
    for (k, b) in bits.iter().enumerate() {
        if b.channel >= IR_CARRIERS {
            return Err(format!(
                "{at}[{k}].channel: {}, a transmitter keys channels 0 to {}",
                b.channel,
                IR_CARRIERS - 1
            ));
        }
        not_after(b.t, until_t, &format!("{at}[{k}].t"), "the end of a frame begun by now")?;
    }
    Ok(())
}

fn learner(l: &LearnerState, links_in: usize, bits_until_t: u64, at: &str) -> Result<(), String> {
    let c = &l.cpu;
    if c.im > 2 {
        return Err(format!("{at}.cpu.im: {}, the Z80 has interrupt modes 0, 1 and 2", c.im));
    }
    // 0 none, 1 DD, 2 FD; +4 only with a prefix (an IM 0 response's).
    if !matches!(c.pending_prefix, 0 | 1 | 2 | 5 | 6) {
        return Err(format!(
            "{at}.cpu.pending_prefix: {}, expected 0, 1 or 2 (+4 with a prefix)",
            c.pending_prefix
        ));
    }
    at_most(
        l.rom_writes,
        c.t / WRITE_CYCLE_T + 1,
        &format!("{at}.rom_writes"),
        "one per 3 T memory write cycle by cpu.t",
    )?;
    timer(&l.timer, &format!("{at}.timer"))?;
    for (k, ch) in l.motors.channels.iter().enumerate() {
        at_most(
            ch.bridge_faults,
            ch.now_t,
            &format!("{at}.motors.channels[{k}].bridge_faults"),
            "one refused command per T-state by the channel's now_t",
        )?;
    }
    for (k, p) in l.sonar.profiles.iter().enumerate() {
        echoes(p, &format!("{at}.sonar.profiles[{k}]"))?;
    }
    let ir = &l.ir;
    let at = format!("{at}.ir");
    // The simulation takes every bit keyed at each quantum's end; a frame (66,667 T) is
    // longer than a quantum (3,200 T), so at most one frame's bits wait.
    if ir.tx_out.len() as u64 > FRAME_BITS {
        return Err(format!(
            "{at}.tx_out: {} bits, at most {FRAME_BITS} (one frame) wait between quanta",
            ir.tx_out.len()
        ));
    }
    ir_bits(&ir.tx_out, bits_until_t, &format!("{at}.tx_out"))?;
    // A bit waits until its mid-bit sample, which each quantum's end takes; a transmitter's
    // next frame starts after its last (stop) bit's sample, so each link brings at most one
    // frame's bits not yet sampled.
    let pending_max = FRAME_BITS as usize * links_in;
    if ir.rx_pending.len() > pending_max {
        return Err(format!(
            "{at}.rx_pending: {} bits, at most {FRAME_BITS} (one frame) per link into the robot \
             ({links_in} links)",
            ir.rx_pending.len()
        ));
    }
    ir_bits(&ir.rx_pending, bits_until_t, &format!("{at}.rx_pending"))?;
    if let Some(k) = ir.rx_pending.windows(2).position(|w| w[1].t < w[0].t) {
        return Err(format!(
            "{at}.rx_pending[{}]: before the bit ahead of it (the receiver keeps them in time order)",
            k + 1
        ));
    }
    // The shift register's frame began by the modem's time.
    at_most(
        ir.tx_busy_until_thirds,
        ir.now_t.saturating_mul(3).saturating_add(FRAME_THIRDS),
        &format!("{at}.tx_busy_until_thirds"),
        "the end of a frame begun by now_t",
    )?;
    if let IrRxState::Frame(f) = &ir.rx {
        if !(1..=9).contains(&f.next_bit) {
            return Err(format!(
                "{at}.rx.frame.next_bit: {}, a frame's bits after the start bit are 1 to 9",
                f.next_bit
            ));
        }
        at_most(
            f.start_thirds,
            ir.now_t.saturating_mul(3),
            &format!("{at}.rx.frame.start_thirds"),
            "its start bit was sampled by now_t",
        )?;
    }
    if let Some(t) = ir.last_carrier_t {
        not_after(t, ir.now_t, &format!("{at}.last_carrier_t"), "the modem's now_t")?;
    }
    // The receiver drops one old byte per new one past RX_LOG_MAX, so a longer loaded log
    // would never come back under its bound.
    if ir.rx_log.len() > RX_LOG_MAX {
        return Err(format!(
            "{at}.rx_log: {} bytes, the receiver keeps at most {RX_LOG_MAX}",
            ir.rx_log.len()
        ));
    }
    Ok(())
}

fn timer(t: &TimerState, at: &str) -> Result<(), String> {
    for (k, c) in t.channels.iter().enumerate() {
        let at = format!("{at}.channels[{k}]");
        at_most(c.count as u64, 256, &format!("{at}.count"), "an 8-bit count, 0 meaning 256")?;
        at_most(
            c.zero_total,
            t.now_t / TIMER_MIN_PERIOD_T + 1,
            &format!("{at}.zero_total"),
            "one zero count per 16 T by the timer's now_t",
        )?;
        let counter_mode = robo80_peripherals::timer::ctrl::COUNTER.get(c.ctrl) == 1;
        if c.running && !counter_mode {
            at_most(
                c.next_zero_t,
                t.now_t.saturating_add(TIMER_MAX_PERIOD_T),
                &format!("{at}.next_zero_t"),
                "at most the longest period, 65,536 T, after the timer's now_t",
            )?;
        }
    }
    Ok(())
}

fn echoes(p: &EchoProfileState, at: &str) -> Result<(), String> {
    for (k, e) in p.echoes.iter().enumerate() {
        let ok = e.range_mm.is_finite()
            && e.range_mm >= 0.0
            && e.amplitude_mv.is_finite()
            && e.amplitude_mv >= 0.0;
        if !ok {
            return Err(format!(
                "{at}.echoes[{k}]: range {} mm, amplitude {} mV: expected both finite and not negative",
                e.range_mm, e.amplitude_mv
            ));
        }
    }
    Ok(())
}

fn dwarf(d: &DwarfState, at: &str) -> Result<(), String> {
    at_most(
        d.latch_limit as u64,
        LATCH_LIMIT as u64,
        &format!("{at}.latch_limit"),
        "the latches the board keeps",
    )?;
    for (name, v) in [
        ("mode", d.mode),
        ("sonar.nibble", d.sonar.nibble),
        ("left.nibble", d.left.nibble),
        ("right.nibble", d.right.nibble),
    ] {
        at_most(v as u64, 0x0F, &format!("{at}.{name}"), "four bits")?;
    }
    for (k, l) in d.latches.iter().enumerate() {
        not_after(l.t, d.now_t, &format!("{at}.latches[{k}].t"), "the board's now_t")?;
    }
    if let Some(k) = d.latches.windows(2).position(|w| w[1].t <= w[0].t) {
        return Err(format!(
            "{at}.latches[{}]: not after the latch before it (one latch per 25 ms cycle, oldest first)",
            k + 1
        ));
    }
    for (name, m) in [("left", &d.left), ("right", &d.right)] {
        at_most(
            m.channel.bridge_faults,
            m.channel.now_t,
            &format!("{at}.{name}.channel.bridge_faults"),
            "one refused command per T-state by the channel's now_t",
        )?;
    }
    for (k, p) in d.sonar.profiles.iter().enumerate() {
        echoes(p, &format!("{at}.sonar.profiles[{k}]"))?;
    }
    Ok(())
}

/// Links: one per direction between two robots; a link's counters count bit periods.
fn links(s: &SimState, bits_until_t: u64) -> Result<(), String> {
    // One bit per bit period (a third of a T-state each BIT_THIRDS) up to a frame under way.
    let periods = bits_until_t.saturating_mul(3) / BIT_THIRDS + 1;
    let mut seen = std::collections::BTreeSet::new();
    for (k, l) in s.links.iter().enumerate() {
        let at = format!("sim.links[{k}]");
        if !seen.insert((l.tx, l.rx)) {
            return Err(format!(
                "{at}: a second link from robot {} to robot {} (one per direction)",
                l.tx, l.rx
            ));
        }
        let why = "one bit per bit period up to a frame begun by sim.now_t";
        at_most(l.bits_sent, periods, &format!("{at}.bits_sent"), why)?;
        if let Some(p) = l.period {
            at_most(p, periods, &format!("{at}.period"), why)?;
        }
        at_most(l.bits_flipped, l.bits_sent, &format!("{at}.bits_flipped"), "bits_sent")?;
    }
    Ok(())
}
