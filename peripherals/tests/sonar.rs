//! Sonar controller from first principles: the expected counts below come from solving the
//! front-end model's continuous equations by hand (crossing time t_c, then count = ceil(t_c /
//! 4 us), because the comparator is sampled on each 4 us counter tick).
//!
//! Model (docs/hardware.md): wall echo A(r) = 1000 mV * (100/r) * 10^(-1.3*2r/1000/20),
//! arrival t_e = 2r / 0.343 mm/us, rise A(1 - e^(-(t-t_e)/20us)); threshold
//! V(t) = 20 + 1980 e^(-t/200us); cross-talk 400 mV (1 - e^(-t/20us)) during the 200 us burst.

use robo80_peripherals::sonar::{count_to_mm, Echo, EchoProfile, FrontEnd, Sonar, SonarSet};
use robo80_peripherals::time::Tstates;
use robo80_peripherals::Device;

const START: u8 = 0x04;
const HOLD_MIN: u8 = 0x08;
const IE: u8 = 0x80;

fn quiet() -> FrontEnd {
    FrontEnd { noise_rms_mv: 0.0, ..FrontEnd::default() }
}

/// Ping `set` at T = `t0` with CTRL extra bits, run to completion; (count, status, done_t).
fn ping(sonar: &mut Sonar, set: SonarSet, extra: u8, t0: u64) -> (u16, u8, u64) {
    sonar.write(Sonar::CTRL, START | extra | set as u8, Tstates(t0));
    let done = sonar.next_event_t().expect("a ping is scheduled").0;
    sonar.advance_to(Tstates(done));
    let lo = sonar.read(Sonar::RANGE_LO, Tstates(done));
    let hi = sonar.read(Sonar::RANGE_HI, Tstates(done));
    (u16::from_le_bytes([lo, hi]), sonar.read(Sonar::STATUS, Tstates(done)), done)
}

fn single(range_mm: f64, amplitude_mv: f64) -> EchoProfile {
    EchoProfile { echoes: vec![Echo { range_mm, amplitude_mv }] }
}

#[test]
fn walls_read_back_the_hand_computed_counts() {
    // r     A(r) mV   t_e us     V(t_e) mV  t_c us     count  range mm
    // 30    3303.5    174.927    845.69     177.745    45     30.87  (during the 200 us burst)
    // 100   970.5     583.090    127.28     585.863    147    100.84
    // 500   172.2     2915.452   20.00      2917.921   730    500.78
    // 999   74.2      5825.073   20.00      5831.352   1458   1000.19
    let cases = [(30.0, 45u16), (100.0, 147), (500.0, 730), (999.0, 1458)];
    let mut s = Sonar::new(quiet(), 1);
    let mut t = 0;
    for (r, want) in cases {
        s.set_echo_profile(SonarSet::Forward, EchoProfile::wall(r)).unwrap();
        let (count, status, done) = ping(&mut s, SonarSet::Forward, 0, t);
        assert_eq!(count, want, "wall at {r} mm");
        assert_eq!(done - t, want as u64 * 32, "DONE rises at the latch tick");
        assert_eq!(status & 0xE0, 0x40, "DONE, not BUSY, not TIMEOUT");
        t = done + 1000;
    }
}

#[test]
fn walls_read_back_within_5_mm_with_noise_on_every_set() {
    let mut s = Sonar::new(FrontEnd::default(), 77);
    let mut t = 0;
    for set in SonarSet::ALL {
        for r in [30.0, 100.0, 500.0, 999.0] {
            s.set_echo_profile(set, EchoProfile::wall(r)).unwrap();
            let (count, status, done) = ping(&mut s, set, 0, t);
            let got = count_to_mm(count);
            assert!((got - r).abs() < 5.0, "{set:?} wall {r} mm read {got} mm");
            assert_eq!(status & 0x03, set as u8, "LAST_SET");
            t = done + 80_000; // 10 ms apart
        }
    }
}

#[test]
fn nothing_in_range_times_out_after_6_3_ms() {
    let mut s = Sonar::new(FrontEnd::default(), 5);
    // A wall at 1.2 m: its echo arrives at 2*1200/0.343 = 6997 us, after the 6300 us time-out.
    s.set_echo_profile(SonarSet::FrontLeft, EchoProfile::wall(1200.0)).unwrap();
    let (count, status, done) = ping(&mut s, SonarSet::FrontLeft, IE, 1_000);
    assert_eq!(done, 1_000 + 50_400, "1575 ticks x 32 T = 50,400 T = 6.3 ms");
    assert_eq!(count, 1575);
    assert_eq!(status & 0xE0, 0x60, "DONE and TIMEOUT");
    assert!(s.irq());
    s.write(Sonar::STATUS, 0x40, Tstates(done)); // W1C DONE
    assert!(!s.irq());
    assert_eq!(s.read(Sonar::STATUS, Tstates(done)) & 0x40, 0);
}

#[test]
fn near_object_found_in_the_transmit_but_masked_with_threshold_held_at_min() {
    let mut s = Sonar::new(quiet(), 1);
    s.set_echo_profile(SonarSet::Forward, EchoProfile::wall(30.0)).unwrap();
    let (decaying, ..) = ping(&mut s, SonarSet::Forward, 0, 0);
    // t_c = 177.7 us < 200 us burst end: found during the transmit.
    assert_eq!(decaying, 45);
    assert!(decaying as u64 * 32 < s.front_end().burst_t());
    // Held at Vmin = 20 mV the cross-talk 400 (1 - e^(-4/20)) = 72.5 mV beats it at the first
    // tick: the reading is 1 count (0.69 mm), the 30 mm object is masked.
    let (held, ..) = ping(&mut s, SonarSet::Forward, HOLD_MIN, 100_000);
    assert_eq!(held, 1);
}

#[test]
fn weak_far_echo_found_only_once_the_threshold_has_decayed() {
    let mut s = Sonar::new(quiet(), 1);
    // 40 mV at 100 mm: lasts 583.1..783.1 us, where V(t) >= V(783.1) = 20 + 1980 e^-3.915 = 59.5 mV.
    s.set_echo_profile(SonarSet::FrontRight, single(100.0, 40.0)).unwrap();
    let (_, status, _) = ping(&mut s, SonarSet::FrontRight, 0, 0);
    assert_eq!(status & 0x20, 0x20, "not found while the threshold is high: time-out");
    // The same 40 mV at 500 mm (t_e = 2915.45 us, V = 20.0 mV): crossing after
    // -20 ln(1 - 20/40) = 13.86 us, t_c = 2929.32 us, count = ceil(732.33) = 733.
    s.set_echo_profile(SonarSet::FrontRight, single(500.0, 40.0)).unwrap();
    let (count, status, _) = ping(&mut s, SonarSet::FrontRight, 0, 100_000);
    assert_eq!(status & 0x20, 0);
    assert_eq!(count, 733);
}

#[test]
fn nearest_of_several_echoes_wins() {
    let mut s = Sonar::new(quiet(), 1);
    let mut p = EchoProfile::wall(500.0);
    p.echoes.extend(EchoProfile::wall(100.0).echoes);
    s.set_echo_profile(SonarSet::Forward, p).unwrap();
    let (count, ..) = ping(&mut s, SonarSet::Forward, 0, 0);
    assert_eq!(count, 147, "the 100 mm wall, as alone");
}

#[test]
fn busy_flag_start_while_busy_and_burst_output() {
    let mut s = Sonar::new(quiet(), 1);
    s.set_echo_profile(SonarSet::Forward, EchoProfile::wall(500.0)).unwrap();
    s.set_echo_profile(SonarSet::FrontLeft, EchoProfile::wall(100.0)).unwrap();
    s.write(Sonar::CTRL, START, Tstates(10));
    assert_eq!(s.read(Sonar::STATUS, Tstates(11)) & 0x80, 0x80, "BUSY");
    assert_eq!(s.transmitting(Tstates(10)), Some(SonarSet::Forward));
    assert_eq!(s.transmitting(Tstates(10 + 1_599)), Some(SonarSet::Forward)); // 8 x 200 T burst
    assert_eq!(s.transmitting(Tstates(10 + 1_600)), None);
    s.write(Sonar::CTRL, START | 1, Tstates(20)); // ignored: busy
    assert_eq!(s.next_event_t(), Some(Tstates(10 + 730 * 32)));
    s.advance_to(Tstates(10 + 730 * 32 - 1));
    assert_eq!(
        s.read(Sonar::STATUS, Tstates(10 + 730 * 32 - 1)) & 0xC0,
        0x80,
        "still BUSY one T before"
    );
    // SET = 3: no transducer, START ignored
    s.advance_to(Tstates(100_000));
    s.write(Sonar::CTRL, START | 3, Tstates(100_000));
    assert_eq!(s.next_event_t(), None);
    assert_eq!(s.read(7, Tstates(100_000)), 0xFF);
}

#[test]
fn bad_echo_profiles_are_rejected() {
    let mut s = Sonar::new(quiet(), 1);
    assert!(s.set_echo_profile(SonarSet::Forward, single(f64::NAN, 10.0)).is_err());
    assert!(s.set_echo_profile(SonarSet::Forward, single(100.0, -1.0)).is_err());
}

#[test]
fn same_seed_same_readings() {
    let run = |seed| {
        let mut s = Sonar::new(FrontEnd { noise_rms_mv: 8.0, ..FrontEnd::default() }, seed);
        s.set_echo_profile(SonarSet::Forward, EchoProfile::wall(990.0)).unwrap();
        (0..20).map(|k| ping(&mut s, SonarSet::Forward, 0, k * 80_000).0).collect::<Vec<_>>()
    };
    assert_eq!(run(9), run(9));
}

#[test]
fn minimum_range_is_where_the_threshold_falls_below_the_clipped_envelope() {
    // t_min = 200 us x ln(1980 / 825) = 175.09 us: 30.03 mm (the paper's 30 mm); the Dwarf's
    // 4-cycle front end: 200 us x ln(1980 / 1278) = 87.56 us: 15.02 mm (the paper's 15 mm).
    assert!((FrontEnd::default().min_range_mm() - 30.03).abs() < 0.01);
    let dwarf = robo80_peripherals::dwarf::DWARF_FRONT_END;
    assert!((dwarf.min_range_mm() - 15.02).abs() < 0.01);
    // A wall 10 mm away: its echo (clipped at 845 mV) is there from 58 us but the threshold
    // holds it off until 175.09 us: tick ceil(175.09 / 4) = 44, 30.2 mm. Nearer reads as 30.
    let mut s = Sonar::new(quiet(), 1);
    s.set_echo_profile(SonarSet::Forward, EchoProfile::wall(10.0)).unwrap();
    let (count, status, _) = ping(&mut s, SonarSet::Forward, 0, 0);
    assert_eq!(status & 0x20, 0, "found, not a time-out");
    assert_eq!(count, 44);
    // At 60 mm (arrival 349.9 us, threshold already down to 364 mV) the reading is the range.
    s.set_echo_profile(SonarSet::Forward, EchoProfile::wall(60.0)).unwrap();
    let (count, ..) = ping(&mut s, SonarSet::Forward, 0, 100_000);
    assert!((count_to_mm(count) - 60.0).abs() < 5.0, "{}", count_to_mm(count));
}

/// Late echoes (another robot's ping the world learnt of while this set listens) give the
/// outcome a ping with them known from its start gives: same count, same DONE time, the
/// noise stream left where it would be. Noisy front end, so the draws matter.
#[test]
fn late_echoes_give_the_outcome_of_knowing_them_from_the_start() {
    let wall = Echo { range_mm: 700.0, amplitude_mv: 140.0 };
    let late = Echo { range_mm: 450.0, amplitude_mv: 60.0 };
    for seed in 0..20 {
        let mut known = Sonar::new(FrontEnd::default(), seed);
        known
            .set_echo_profile(SonarSet::Forward, EchoProfile { echoes: vec![wall, late] })
            .unwrap();
        let (count, status, done) = ping(&mut known, SonarSet::Forward, 0, 1000);

        let mut told = Sonar::new(FrontEnd::default(), seed);
        told.set_echo_profile(SonarSet::Forward, single(wall.range_mm, wall.amplitude_mv)).unwrap();
        told.write(Sonar::CTRL, START | SonarSet::Forward as u8, Tstates(1000));
        // 2 ms in, before the late echo's 2624 us arrival, the ping is still on.
        told.advance_to(Tstates(1000 + 16_000));
        assert!(told.active_ping().is_some());
        assert_eq!(told.add_late_echoes(&[late]), Ok(1));
        let (c2, s2, d2) = {
            let d = told.next_event_t().unwrap();
            told.advance_to(d);
            let lo = told.read(Sonar::RANGE_LO, d);
            let hi = told.read(Sonar::RANGE_HI, d);
            (u16::from_le_bytes([lo, hi]), told.read(Sonar::STATUS, d), d.0)
        };
        assert_eq!((c2, s2, d2), (count, status, done), "seed {seed}");
        // The late echo at 450 mm (2624 us) is what it latched, not the wall at 700 mm.
        assert!((count_to_mm(count) - 450.0).abs() < 3.0, "seed {seed}: {}", count_to_mm(count));
        assert_eq!(told.state().noise, known.state().noise, "seed {seed}: noise streams");
    }
    // An echo that would have arrived by the device's time is refused (it could have
    // changed what the device has shown): 2 ms in, an echo at 300 mm (1749 us).
    let mut s = Sonar::new(FrontEnd::default(), 1);
    s.write(Sonar::CTRL, START | SonarSet::Forward as u8, Tstates(0));
    s.advance_to(Tstates(16_000));
    assert_eq!(s.add_late_echoes(&[Echo { range_mm: 300.0, amplitude_mv: 500.0 }]), Ok(0));
    assert_eq!(s.next_event_t(), Some(Tstates(1575 * 32)), "still a time-out");
}
