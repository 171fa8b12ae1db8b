//! The Seven Dwarf: sonar bits and mode switches address the EEPROM, 40 times a second, and
//! its data drives the two 4-bit motor drivers. Tables from `asm-learner/dwarfs/paper.dwarf`.

use robo80_emu::board::{FixedEchoes, OpenSpace, SevenDwarf};
use robo80_emu::Tstates;
use robo80_peripherals::sonar::EchoProfile;

fn paper_table() -> [u8; 256] {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../asm-learner/dwarfs/paper.dwarf");
    let text = std::fs::read_to_string(path).unwrap();
    robo80_rom::eeprom::build_table("paper.dwarf", &text).unwrap_or_else(|e| panic!("{e}")).image
}

#[test]
fn the_table_is_read_forty_times_a_second_at_the_latch_tstate() {
    let mut dwarf = SevenDwarf::new(&paper_table(), 0, 7).unwrap();
    dwarf.run_until(Tstates::from_ms(1000), &mut OpenSpace);
    // Latch k at 200,000 k + 24,320 T <= 8,000,000 T: k = 0..=39, 40 latches.
    assert_eq!(dwarf.latches.len(), 40);
    assert_eq!(dwarf.latches[0].t, Tstates(24_320));
    assert_eq!(dwarf.latches[39].t, Tstates(39 * 200_000 + 24_320));
    // Nothing in range, mode 0: address 0000 0 111 = 07h, data F7 F6 = 1111 1110 = FEh
    // (ahead, bearing gently right).
    assert!(dwarf.latches.iter().all(|l| l.address == 0x07 && l.data == 0xFE));
    let (l, r) = dwarf.wheel_speeds_mm_s();
    assert!(l > 800.0 && r > 700.0 && r < l, "ahead, bearing right: {l} {r} mm/s");
}

#[test]
fn an_obstacle_near_on_the_left_turns_the_avoider_right_on_the_spot() {
    let mut dwarf = SevenDwarf::new(&paper_table(), 0, 7).unwrap();
    // Pair 0 (front-left) hears a wall at 100 mm, pair 1 nothing: DIR 0, range code 1
    // (80-149 mm): address 0000 0 001 = 01h -> `L 0-1 F5 R5` = 1101 0101 = D5h.
    let mut env = FixedEchoes([EchoProfile::none(), EchoProfile::wall(100.0), EchoProfile::none()]);
    dwarf.run_until(Tstates::from_ms(500), &mut env);
    let last = dwarf.latches.last().unwrap();
    assert_eq!((last.address, last.data), (0x01, 0xD5));
    let (l, r) = dwarf.wheel_speeds_mm_s();
    assert!(l > 300.0 && r < -300.0, "spin right: {l} {r} mm/s");
    assert!((l + r).abs() < 0.2 * l, "about equal and opposite: {l} {r}");
}

#[test]
fn the_mode_switches_select_the_controller() {
    // Mode 1 (follow) with an object far on the right (400 mm, code 5): `R 4-6 F7 F5`.
    let mut dwarf = SevenDwarf::new(&paper_table(), 1, 7).unwrap();
    let mut env = FixedEchoes([EchoProfile::none(), EchoProfile::none(), EchoProfile::wall(400.0)]);
    dwarf.run_until(Tstates::from_ms(100), &mut env);
    let last = dwarf.latches.last().unwrap();
    // Address 0001 1 101 = 1Dh; data 1111 1101 = FDh (forward 7, forward 5).
    assert_eq!((last.address, last.data), (0x1D, 0xFD));
}

#[test]
fn a_wrong_sized_image_is_an_error() {
    assert!(SevenDwarf::new(&[0; 255], 0, 1).is_err());
}

#[test]
fn each_dwarf_of_a_scenario_gets_its_own_clock_from_the_seed() {
    use robo80_emu::scenario::Scenario;
    use robo80_emu::sim::{Machine, Sim, SimOptions};
    use robo80_peripherals::dwarf::DwarfClock;
    let toml = |seed: u64, second: &str| {
        format!(
            "seed = {seed}\nduration_s = 1.0\n[[arena]]\nshape = \"rect\"\nsize_x_mm = 4000.0\nsize_y_mm = 4000.0\n\
             [[robot]]\nkind = \"dwarf\"\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = 0.0\narena = 0\n\
             [[robot]]\nkind = \"dwarf\"\nx_mm = 800.0\ny_mm = 0.0\nheading_deg = 180.0\narena = 0\n{second}"
        )
    };
    let clocks = |text: &str| -> (Vec<DwarfClock>, Vec<Vec<u64>>) {
        let sc = Scenario::parse(text, "clocks.toml").unwrap();
        let mut sim = Sim::new(&sc, SimOptions::default()).unwrap();
        sim.run_until(Tstates::from_ms(300), |_| {});
        sim.robots
            .iter()
            .map(|r| match &r.machine {
                Machine::Dwarf(d) => (d.sonar.clock(), d.latches.iter().map(|l| l.t.0).collect()),
                _ => unreachable!(),
            })
            .unzip()
    };
    // Same seed, same clocks and same latch instants; the two Dwarfs differ from each other.
    let (a, la) = clocks(&toml(11, ""));
    let (b, lb) = clocks(&toml(11, ""));
    assert_eq!((&a, &la), (&b, &lb));
    assert_ne!(a[0], a[1]);
    // Each latch is at its clock's schedule (12 latches in 300 ms, the first within 28 ms).
    for (c, l) in a.iter().zip(&la) {
        assert!(c.phase_t < 200_000 && c.crystal_ppb.abs() <= 30_000, "{c:?}");
        // 24,320 crystal ticks at +/-30 ppm: 24,320 / (1 -/+ 3e-5) = 24,320.73 .. 24,319.27.
        assert!((24_319..=24_320).contains(&(l[0] - c.phase_t)), "{c:?} {}", l[0]);
        assert_eq!(l[0], c.latch_t(0).0);
        assert!((11..=12).contains(&l.len()), "{}", l.len());
    }
    // Another seed, other phases.
    let (c, _) = clocks(&toml(12, ""));
    assert_ne!(a[0].phase_t, c[0].phase_t);
    assert_ne!(a[1].phase_t, c[1].phase_t);
    // Keys set the clock; the other Dwarf keeps its draw.
    let (d, ld) = clocks(&toml(11, "phase_t = 1000\ncrystal_ppm = 0.0\n"));
    assert_eq!(d[1], DwarfClock { phase_t: 1000, crystal_ppb: 0 });
    assert_eq!(d[0], a[0]);
    // Ideal crystal, phase 1,000: latch k at 1,000 + 200,000 k + 24,320.
    assert_eq!(ld[1][..3], [25_320, 225_320, 425_320]);
}
