//! The polling-loop skip (`board::spin`) is exact: every firmware ROM and every test ROM runs
//! on two boards side by side, one skipping proved idle turns and one stepping every
//! instruction, and the whole machine (CPU with its clock, R and hidden latches, RAM, every
//! device's state, the infrared bits sent) must agree after every quantum. The learner runs in
//! pairs that hear each other, so receive interrupts land inside its polling loops.

use robo80_emu::board::{LearnerConfig, LearningRobot, Surroundings};
use robo80_emu::firmware::builtin;
use robo80_emu::Tstates;
use robo80_peripherals::ir::IrBit;
use robo80_peripherals::sonar::{EchoProfile, SonarSet};
use std::path::Path;

/// Walls that move between pings: ranges from 120 mm (near) to 1 m, and silence (time-out),
/// so pings end at many different T-states.
struct Walls(u64);

impl Surroundings for Walls {
    fn echo_profile(&mut self, set: SonarSet, t: Tstates) -> EchoProfile {
        let k = (t.0 / 310_000 + set as u64 * 5 + self.0) % 14;
        if k == 13 {
            EchoProfile::none()
        } else {
            EchoProfile::wall(120.0 + 67.0 * k as f64)
        }
    }
}

fn test_rom(dir: &str, name: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir).join(name);
    robo80_rom::assemble_file(&path).unwrap_or_else(|e| panic!("{e}")).rom.image
}

/// A board's devices: the Debug print of every device's registers, clocks, pending events
/// and random streams (the CPU and RAM are compared directly).
fn devices(r: &LearningRobot) -> String {
    let h = &r.hw;
    format!("{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}", h.intc, h.timer, h.sonar, h.motors, h.ir, h.panel)
}

/// Runs `pairs` of boards (skip on, skip off) for `quanta` quanta of 3,200 T (and, every
/// seventh quantum, an odd length, so runs also end inside loop turns), handing each robot's
/// infrared bits to the others, and compares them after every quantum. Returns the loop turns
/// the skipping boards skipped.
fn run_side_by_side(name: &str, roms: &[Vec<u8>], switches: u8, quanta: u64) -> u64 {
    let mut skipped = 0;
    let make = |k: usize| {
        let cfg = LearnerConfig { switches, ir_channel: k as u8, seed: 40 + k as u64 };
        LearningRobot::new(&roms[k], cfg).unwrap()
    };
    let mut fast: Vec<LearningRobot> = (0..roms.len()).map(make).collect();
    let mut slow: Vec<LearningRobot> = (0..roms.len()).map(make).collect();
    let mut envs_f: Vec<Walls> = (0..roms.len() as u64).map(Walls).collect();
    let mut envs_s: Vec<Walls> = (0..roms.len() as u64).map(Walls).collect();
    let mut t = 0u64;
    for q in 0..quanta {
        t += if q % 7 == 6 { 3_200 + 1_013 } else { 3_200 };
        let mut bits_f: Vec<Vec<IrBit>> = Vec::new();
        let mut bits_s: Vec<Vec<IrBit>> = Vec::new();
        for k in 0..roms.len() {
            skipped += fast[k].run_until_with(Tstates(t), &mut envs_f[k], true);
            assert_eq!(slow[k].run_until_with(Tstates(t), &mut envs_s[k], false), 0);
            assert_eq!(fast[k].wheel_speeds_mm_s(), slow[k].wheel_speeds_mm_s());
            bits_f.push(robo80_emu::board::Board::take_ir_bits(&mut fast[k], Tstates(t)));
            bits_s.push(robo80_emu::board::Board::take_ir_bits(&mut slow[k], Tstates(t)));
            assert_eq!(bits_f[k], bits_s[k], "{name}: robot {k}'s IR bits, quantum {q}");
            assert_eq!(fast[k].cpu, slow[k].cpu, "{name}: robot {k}'s CPU, quantum {q}");
            assert!(fast[k].hw.ram() == slow[k].hw.ram(), "{name}: robot {k}'s RAM, quantum {q}");
            assert_eq!(fast[k].hw.rom_writes, slow[k].hw.rom_writes);
            assert_eq!(fast[k].hw.bus_latches(), slow[k].hw.bus_latches(), "{name}: quantum {q}");
            // The devices' print is long: every 16th quantum, and the last.
            if q % 16 != 0 && q + 1 != quanta {
                continue;
            }
            let (a, b) = (devices(&fast[k]), devices(&slow[k]));
            if a != b {
                let line = a.lines().zip(b.lines()).position(|(x, y)| x != y);
                panic!("{name}: robot {k} differs after quantum {q} (t = {t}), line {line:?}:\n{a}\n---\n{b}");
            }
        }
        for k in 0..roms.len() {
            for j in 0..roms.len() {
                if j != k {
                    fast[j].hw.receive_ir_bits(&bits_f[k]);
                    slow[j].hw.receive_ir_bits(&bits_s[k]);
                }
            }
        }
    }
    skipped
}

#[test]
fn the_learner_pair_in_every_mode_is_the_same_with_and_without_the_skip() {
    let rom = builtin("learner").unwrap().image.to_vec();
    // 8 s of robot time per mode: 80 scans, 240 pings a robot, packets both ways.
    for switches in 0..8 {
        let name = format!("learner mode {switches}");
        let skipped = run_side_by_side(&name, &[rom.clone(), rom.clone()], switches, 20_000);
        // Each ping's wait is 27 T a turn for 0.7 to 9 ms: most of 480 waits' turns go.
        assert!(skipped > 480 * 100, "{name}: {skipped} turns skipped");
    }
}

#[test]
fn the_other_firmware_is_the_same_with_and_without_the_skip() {
    for name in ["avoider", "boot", "spin"] {
        let rom = builtin(name).unwrap().image.to_vec();
        let skipped = run_side_by_side(name, &[rom.clone(), rom], 4, 10_000);
        // The avoider polls the sonar as the learner does; boot halts, spin reads no port.
        assert_eq!(skipped > 0, name == "avoider", "{name}: {skipped} turns skipped");
    }
}

#[test]
fn the_test_roms_are_the_same_with_and_without_the_skip() {
    let mut roms: Vec<(String, Vec<u8>)> = Vec::new();
    for dir in ["../asm-learner/tests", "tests/roms"] {
        let mut names: Vec<String> =
            std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(dir))
                .unwrap()
                .map(|e| e.unwrap().file_name().into_string().unwrap())
                .filter(|n| n.ends_with(".asm"))
                .collect();
        names.sort();
        roms.extend(names.into_iter().map(|n| (n.clone(), test_rom(dir, &n))));
    }
    assert!(roms.len() >= 7, "the test ROMs are there: {}", roms.len());
    for (name, rom) in &roms {
        run_side_by_side(name, &[rom.clone(), rom.clone()], 0, 5_000);
    }
}
