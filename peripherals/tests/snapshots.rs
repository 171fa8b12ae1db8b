//! Timelines a reader can check by eye (insta snapshots): a ping, a UART byte, a PWM period.

use robo80_peripherals::ir::IrModem;
use robo80_peripherals::motor::{MotorChannel, MotorParams, Pwm};
use robo80_peripherals::sonar::{EchoProfile, FrontEnd, Sonar, SonarSet};
use robo80_peripherals::time::t_to_us;
use robo80_peripherals::time::Tstates;
use robo80_peripherals::Device;
use std::fmt::Write as _;

#[test]
fn ping_timeline_wall_at_100_mm() {
    let fe = FrontEnd { noise_rms_mv: 0.0, ..FrontEnd::default() };
    let profile = EchoProfile::wall(100.0);
    let mut s = Sonar::new(fe, 1);
    s.set_echo_profile(SonarSet::Forward, profile.clone()).unwrap();
    s.write(Sonar::CTRL, 0x80 | 0x04, Tstates(0)); // IE, START, set 0
    let p = s.active_ping().unwrap().clone();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "ping on {:?} at T={}, wall at 100 mm (echo {:.1} mV), threshold decaying",
        p.set, p.start_t.0, profile.echoes[0].amplitude_mv
    );
    let _ = writeln!(
        out,
        "{:>6} {:>7} {:>5} {:>9} {:>9} {:>4}",
        "T", "us", "burst", "env_mV", "thr_mV", "cmp"
    );
    let mut times: Vec<u64> = (0..=14).map(|k| k * 400).collect(); // every 50 us to 700 us
    times.extend([145, 146, 147, 148].map(|k| k * 32)); // the ticks around the crossing
    times.sort();
    for t in times {
        let us = t_to_us(Tstates(t));
        let env = fe.envelope_mv(&profile, us);
        let thr = fe.threshold_mv(us, false);
        let burst = if s.transmitting(Tstates(t)).is_some() { "ON" } else { "-" };
        let _ = writeln!(
            out,
            "{t:>6} {us:>7.1} {burst:>5} {env:>9.2} {thr:>9.2} {:>4}",
            (env > thr) as u8
        );
    }
    s.advance_to(p.done_t - 1);
    let _ = writeln!(
        out,
        "T={}: STATUS={:#04x} irq={}",
        (p.done_t - 1).0,
        s.read(Sonar::STATUS, p.done_t - 1),
        s.irq()
    );
    s.advance_to(p.done_t);
    let lo = s.read(Sonar::RANGE_LO, p.done_t);
    let hi = s.read(Sonar::RANGE_HI, p.done_t);
    let count = u16::from_le_bytes([lo, hi]);
    let _ = writeln!(
        out,
        "T={}: latched count {} ({:.2} mm), STATUS={:#04x} irq={}",
        p.done_t.0,
        count,
        robo80_peripherals::sonar::count_to_mm(count),
        s.read(Sonar::STATUS, p.done_t),
        s.irq()
    );
    insta::assert_snapshot!(out);
}

#[test]
fn uart_byte_bit_timeline() {
    let mut a = IrModem::new(1);
    let mut b = IrModem::new(1);
    b.write(IrModem::CTRL, 0x01, Tstates(0));
    a.write(IrModem::DATA, 0x4B, Tstates(2_000));
    let bits = a.take_tx_bits();
    let mut out = String::from("byte 0x4B = 0b01001011 on channel 1 (265 kHz), 8N1 at 1200 baud\n");
    let _ = writeln!(out, "{:>5} {:>7} {:>9} {:>3}", "bit", "T", "us", "lvl");
    let names = ["START", "D0", "D1", "D2", "D3", "D4", "D5", "D6", "D7", "STOP"];
    for (name, bit) in names.iter().zip(&bits) {
        let _ =
            writeln!(out, "{name:>5} {:>7} {:>9.2} {:>3}", bit.t.0, t_to_us(bit.t), bit.bit as u8);
    }
    b.receive_bits(&bits);
    let mut t = 0;
    while let Some(e) = b.next_event_t() {
        t = e.0;
        b.advance_to(e);
        if b.irq() {
            break;
        }
    }
    let st = b.read(IrModem::STATUS, Tstates(t));
    let _ = writeln!(
        out,
        "receiver: RX_FULL and irq at T={t} ({:.2} us), STATUS={st:#04x}, DATA={:#04x}",
        t_to_us(Tstates(t)),
        b.read(IrModem::DATA, Tstates(t))
    );
    insta::assert_snapshot!(out);
}

#[test]
fn pwm_period_level_5_forward() {
    let mut ch = MotorChannel::new(Pwm::LEARNER, MotorParams::NOMINAL, 6000.0);
    ch.set(robo80_peripherals::motor::DriveMode::Forward, 5, Tstates(0));
    let settle = 960 * 8_000; // 8,000 periods = 7.68 M T = 0.96 s: 24 tau_m, settled
    ch.advance_to(Tstates(settle));
    let mut out = String::from(
        "learner PWM, forward, SPEED 5/15, one period after 0.96 s (period 960 T = 120 us)\n",
    );
    let _ =
        writeln!(out, "{:>4} {:>7} {:>8} {:>9} {:>10}", "dT", "us", "gates", "bridge", "current_A");
    for dt in [0u64, 64, 128, 192, 256, 319, 320, 384, 512, 640, 768, 896, 959, 960] {
        let t = settle + dt;
        ch.advance_to(Tstates(t));
        let at = ch.probe_at(Tstates(t)); // the exact state inside the phase
        let g = MotorChannel::gates(ch.mode().0, ch.pwm().phase_at(Tstates(t), 5).0);
        let gates = format!(
            "{}{}{}{}",
            if g.q1 { "1" } else { "." },
            if g.q2 { "2" } else { "." },
            if g.q3 { "3" } else { "." },
            if g.q4 { "4" } else { "." }
        );
        let _ = writeln!(
            out,
            "{dt:>4} {:>7.1} {gates:>8} {:>9} {:>10.4}",
            t_to_us(Tstates(dt)),
            format!("{:?}", ch.bridge_state_at(Tstates(t))),
            at.current_a()
        );
    }
    let _ = writeln!(
        out,
        "wheel speed {:.1} mm/s",
        ch.probe_at(Tstates(settle + 960)).wheel_speed_mm_s()
    );
    insta::assert_snapshot!(out);
}
