//! Device costs per simulated unit: one sonar ping, one Dwarf latch, one second of a motor
//! channel, one UART byte through a transmitter and a receiver.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use robo80_peripherals::ir::IrModem;
use robo80_peripherals::motor::{MotorDriver, MotorParams};
use robo80_peripherals::sonar::{EchoProfile, FrontEnd, Sonar, SonarSet};
use robo80_peripherals::time::Tstates;
use robo80_peripherals::Device;

fn sonar_ping(c: &mut Criterion) {
    let mut s = Sonar::new(FrontEnd::default(), 1);
    s.set_echo_profile(SonarSet::Forward, EchoProfile::wall(999.0)).unwrap();
    let mut t = 0;
    c.bench_function("sonar ping, wall at 999 mm", |b| {
        b.iter(|| {
            s.write(Sonar::CTRL, 0x04, Tstates(t));
            t = s.next_event_t().unwrap().0;
            s.advance_to(Tstates(t));
            black_box(s.read(Sonar::RANGE_LO, Tstates(t)));
        })
    });
}

/// One Dwarf cycle's latch: both pairs' comparators over the 760-tick window (walls at 400
/// and 250 mm, so each crosses after the transmit ringing has decayed).
fn dwarf_latch(c: &mut Criterion) {
    use robo80_peripherals::dwarf::{DwarfSonar, CYCLE_T, LATCH_OFFSET_T};
    let mut s = DwarfSonar::new(1);
    s.set_echo_profile(0, EchoProfile::wall(400.0)).unwrap();
    s.set_echo_profile(1, EchoProfile::wall(250.0)).unwrap();
    let mut cycle = 0;
    c.bench_function("Dwarf latch, two pairs, walls at 400 and 250 mm", |b| {
        b.iter(|| {
            s.advance_to(cycle * CYCLE_T + LATCH_OFFSET_T);
            cycle += 1;
            black_box(s.nibble());
        })
    });
}

fn motor_second(c: &mut Criterion) {
    let mut d = MotorDriver::new(MotorParams::NOMINAL, MotorParams::NOMINAL);
    d.write(MotorDriver::LEFT, 0x40 | 7, Tstates(0));
    d.write(MotorDriver::RIGHT, 0x80 | 11, Tstates(0));
    let mut t = 0;
    c.bench_function("motor driver, 1 s simulated in 1 ms steps", |b| {
        b.iter(|| {
            for _ in 0..1000 {
                t += 8_000;
                d.advance_to(Tstates(t));
            }
            black_box(d.wheel_speeds_mm_s());
        })
    });
}

/// The first second after a command, from rest (the motor still settling; `motor_second`
/// runs a settled one). Both once measured a memo of the last two steps, which paid only
/// once settled and was removed (`DcMotor::step`): the robots' commands seldom hold a level
/// long enough.
fn motor_first_second(c: &mut Criterion) {
    let mut fresh = MotorDriver::new(MotorParams::NOMINAL, MotorParams::NOMINAL);
    fresh.write(MotorDriver::LEFT, 0x40 | 7, Tstates(0));
    fresh.write(MotorDriver::RIGHT, 0x80 | 11, Tstates(0));
    c.bench_function("motor driver, first 1 s from rest in 1 ms steps", |b| {
        b.iter(|| {
            let mut d = fresh.clone();
            for k in 1..=1000 {
                d.advance_to(Tstates(k * 8_000));
            }
            black_box(d.wheel_speeds_mm_s());
        })
    });
}

fn uart_byte(c: &mut Criterion) {
    let mut a = IrModem::new(0);
    let mut r = IrModem::new(0);
    let mut t = 0;
    c.bench_function("IR modem, one byte tx -> rx", |b| {
        b.iter(|| {
            a.write(IrModem::DATA, 0x5A, Tstates(t));
            r.receive_bits(&a.take_tx_bits());
            t += 70_000;
            r.advance_to(Tstates(t));
            a.advance_to(Tstates(t));
            black_box(r.read(IrModem::DATA, Tstates(t)));
        })
    });
}

criterion_group!(benches, sonar_ping, dwarf_latch, motor_second, motor_first_second, uart_byte);
criterion_main!(benches);
