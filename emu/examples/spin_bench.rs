//! The polling-loop skip's gain, same binary: two learner boards (dual mode, hearing each
//! other, walls that move between pings) for SECONDS of robot time, with the skip on and off,
//! interleaved, best of REPS each. Only the boards run (no world, no motors' load): this is
//! the CPU side of the default scenario.
//! `cargo run --release -p robo80-emu --example spin_bench -- [SECONDS] [REPS]` (60, 3).
use robo80_emu::board::{Board, LearnerConfig, LearningRobot, Surroundings};
use robo80_emu::firmware::builtin;
use robo80_emu::Tstates;
use robo80_peripherals::sonar::{EchoProfile, SonarSet};
use std::time::Instant;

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

fn run(seconds: f64, skip: bool) -> f64 {
    let rom = builtin("learner").expect("the learner is builtin").image;
    let mut robots: Vec<LearningRobot> = (0..2)
        .map(|k| {
            let cfg = LearnerConfig { switches: 4, ir_channel: k, seed: 7 + k as u64 };
            LearningRobot::new(rom, cfg).expect("a valid board")
        })
        .collect();
    let mut envs = [Walls(0), Walls(1)];
    let end = (seconds * 8e6) as u64;
    let t0 = Instant::now();
    let mut t = 0;
    while t < end {
        t += 3_200;
        let mut bits = Vec::new();
        for (r, env) in robots.iter_mut().zip(envs.iter_mut()) {
            r.run_until_with(Tstates(t), env, skip);
            r.wheel_speeds_mm_s();
            bits.push(r.take_ir_bits(Tstates(t)));
        }
        robots[0].receive_ir_bits(&bits[1]);
        robots[1].receive_ir_bits(&bits[0]);
    }
    t0.elapsed().as_secs_f64()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let reps: u32 = args.next().and_then(|s| s.parse().ok()).unwrap_or(3);
    let (mut on, mut off) = (f64::MAX, f64::MAX);
    for _ in 0..reps {
        off = off.min(run(seconds, false));
        on = on.min(run(seconds, true));
    }
    println!("two learner boards, {seconds} s of robot time, best of {reps}:");
    println!("  skip off {off:.3} s ({:.0}x real time)", seconds / off);
    println!("  skip on  {on:.3} s ({:.0}x real time), {:.2}x faster", seconds / on, off / on);
}
