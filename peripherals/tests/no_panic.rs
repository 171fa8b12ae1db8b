//! Nothing panics, whatever the firmware writes and however time steps: random register
//! write/read sequences and time steps for every device. Each case also checks the lazy-time
//! contract: `next_event_t`, when given, is never in the device's past.

use proptest::prelude::*;
use robo80_peripherals::dwarf::DwarfSonar;
use robo80_peripherals::intc::InterruptController;
use robo80_peripherals::ir::{IrBit, IrModem};
use robo80_peripherals::motor::{DwarfMotor, MotorDriver, MotorParams};
use robo80_peripherals::panel::Panel;
use robo80_peripherals::sonar::{Echo, EchoProfile, FrontEnd, Sonar, SonarSet};
use robo80_peripherals::time::Tstates;
use robo80_peripherals::time::MAX_T;
use robo80_peripherals::timer::Timer;
use robo80_peripherals::Device;

#[derive(Clone, Debug)]
enum Op {
    Write(u8, u8),
    Read(u8),
    Step(u64),
    /// Step back in time (must be treated as "now").
    Back(u64),
    /// Jump to the end of time.
    Far(u64),
}

fn op(max_step: u64) -> impl Strategy<Value = Op> {
    prop_oneof![
        4 => (0u8..20, any::<u8>()).prop_map(|(o, v)| Op::Write(o, v)),
        2 => (0u8..20).prop_map(Op::Read),
        3 => (0..max_step).prop_map(Op::Step),
        1 => (0u64..1000).prop_map(Op::Back),
        1 => (0u64..1_000_000).prop_map(Op::Far),
    ]
}

fn run(dev: &mut dyn Device, ops: &[Op], mut extra: impl FnMut(&mut dyn Device, u64)) {
    let mut t = 0u64;
    for o in ops {
        match *o {
            Op::Write(off, v) => dev.write(off, v, Tstates(t)),
            Op::Read(off) => {
                dev.read(off, Tstates(t));
            }
            Op::Step(dt) => {
                t = t.saturating_add(dt);
                dev.advance_to(Tstates(t));
                if t <= MAX_T.0 {
                    if let Some(e) = dev.next_event_t().map(|e| e.0) {
                        assert!(e > t, "next event {e} not after now {t}");
                    }
                }
            }
            Op::Far(back) => {
                t = t.max(u64::MAX - back);
                dev.advance_to(Tstates(t));
                let _ = dev.next_event_t();
            }
            Op::Back(dt) => {
                dev.read(0, Tstates(t.saturating_sub(dt)));
            }
        }
        let _ = dev.irq();
        extra(dev, t);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn timer_never_panics(ops in prop::collection::vec(op(2_000_000), 0..60)) {
        run(&mut Timer::new(), &ops, |_, _| {});
    }

    #[test]
    fn intc_never_panics(ops in prop::collection::vec(op(10), 0..60), reqs in prop::collection::vec((0usize..12, any::<bool>()), 0..60)) {
        let mut c = InterruptController::new(6);
        run(&mut c, &ops, |_, _| {});
        for (i, (s, l)) in reqs.into_iter().enumerate() {
            c.set_request(s, l);
            if i % 3 == 0 { c.acknowledge(); } else if i % 3 == 1 { c.reti(); }
        }
    }

    #[test]
    fn sonar_never_panics(ops in prop::collection::vec(op(100_000), 0..60),
                          echoes in prop::collection::vec((0.0f64..5_000.0, 0.0f64..1e6), 0..5),
                          noise in 0.0f64..500.0) {
        let mut s = Sonar::new(FrontEnd { noise_rms_mv: noise, ..FrontEnd::default() }, 3);
        let profile = EchoProfile { echoes: echoes.into_iter().map(|(range_mm, amplitude_mv)| Echo { range_mm, amplitude_mv }).collect() };
        for set in SonarSet::ALL {
            s.set_echo_profile(set, profile.clone()).unwrap();
        }
        run(&mut s, &ops, |_, _| {});
    }

    #[test]
    fn motor_driver_never_panics_and_never_faults(ops in prop::collection::vec(op(400_000), 0..40), seed in any::<u64>()) {
        let mut d = MotorDriver::seeded(seed);
        run(&mut d, &ops, |_, _| {});
        prop_assert_eq!(d.read(MotorDriver::FAULTS, Tstates(1 << 40)), 0); // a 38-hour jump
        let (l, r) = d.wheel_speeds_mm_s();
        prop_assert!(l.is_finite() && r.is_finite() && l.abs() < 1_500.0 && r.abs() < 1_500.0);
    }

    #[test]
    fn ir_modem_never_panics(ops in prop::collection::vec(op(200_000), 0..60),
                             bits in prop::collection::vec((0u64..3_000_000, 0u8..8, any::<bool>()), 0..80)) {
        let mut m = IrModem::new(0);
        let bits: Vec<IrBit> = bits.into_iter().map(|(t, channel, bit)| IrBit { t: Tstates(t), channel, bit }).collect();
        m.receive_bits(&bits);
        run(&mut m, &ops, |d, _| { let _ = d.next_event_t(); });
        let _ = m.take_tx_bits();
    }

    #[test]
    fn panel_never_panics(ops in prop::collection::vec(op(10), 0..40), sw in any::<u8>()) {
        let mut p = Panel::new(sw);
        run(&mut p, &ops, |_, _| {});
        prop_assert!(p.leds() <= 0x0F);
    }

    #[test]
    fn dwarf_parts_never_panic(nibbles in prop::collection::vec((any::<u8>(), 0u64..300_000), 0..40),
                               l in prop::option::of(0.0f64..2_000.0), seed in any::<u64>()) {
        let mut m = DwarfMotor::new(MotorParams::NOMINAL);
        let mut s = DwarfSonar::new(seed);
        if let Some(r) = l { s.set_echo_profile(0, EchoProfile::wall(r.max(1.0))).unwrap(); }
        let mut t = 0;
        for (n, dt) in nibbles {
            t += dt;
            m.set_nibble(n, Tstates(t));
            s.advance_to(Tstates(t));
            prop_assert!(s.nibble() <= 0x0F);
        }
        s.advance_to(Tstates(u64::MAX - 1));
        prop_assert!(m.wheel_speed_mm_s().is_finite());
    }
}
