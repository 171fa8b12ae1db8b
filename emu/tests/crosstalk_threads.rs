//! A crowd's sonar cross-talk is the same on two threads as on one, bit for bit. In a crowd
//! (`sim::GRID_MIN_ROBOTS` robots and more) the pings in flight are looked up in
//! `crosstalk::PingIndex`, both while the robots' electronics run (split between threads)
//! and when the quantum's pings reach the sets still listening; the thread count must change
//! nothing, and the all-pairs path (no index, one thread) is the reference both must equal.

use robo80_emu::scenario::{RobotSpec, ScenarioBuilder};
use robo80_emu::sim::{Sim, SimOptions, GRID_MIN_ROBOTS};
use robo80_emu::world::{Arena, ArenaShape, DVec2, Pose};
use robo80_emu::{snapshot, Tstates};
use std::collections::BTreeSet;

/// The whole state, the thread count aside (it is saved in the snapshot).
fn state(sim: &Sim) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(&snapshot::to_bytes(sim)).unwrap();
    v["sim"]["threads"] = 0.into();
    v
}

#[test]
fn a_crowds_cross_talk_is_the_same_on_two_threads_as_on_one() {
    // Two learners and eight Dwarfs 400 mm apart in a 2 x 1.2 m box, facing every way: each
    // hears its neighbours' pings (a Dwarf's and a learner's sonar reach well past 1 m).
    let mut b = ScenarioBuilder::new("cross-talk crowd").seed(23).duration_s(1.0).arena(Arena {
        shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(2000.0, 1200.0) },
        wall_height_mm: 120.0,
    });
    for i in 0..10u32 {
        let (col, row) = ((i % 5) as f64, (i / 5) as f64);
        let pose =
            Pose::from_degrees(-800.0 + col * 400.0, -200.0 + row * 400.0, f64::from(i * 71));
        b = b.robot(if i < 2 {
            RobotSpec::learning(pose, 0, i as u8)
        } else {
            RobotSpec { mode: (i % 4) as u8, ..RobotSpec::dwarf(pose, 0) }
        });
    }
    let sc = b.build().expect("scenario");
    assert!(sc.robots.len() >= GRID_MIN_ROBOTS, "a crowd: the ping index is used");
    let run = |threads: usize, all_pairs: bool| {
        let mut sim = Sim::new(&sc, SimOptions { threads, ..SimOptions::default() }).unwrap();
        sim.set_all_pairs(all_pairs);
        sim.run_until(Tstates::from_ms(402), |_| {});
        sim
    };
    let one = run(1, false);
    let two = run(2, false);
    let reference = run(1, true);
    // Pings of several robots in flight at the end (the Dwarfs pinged at 400 ms): the
    // cross-talk is there to be heard.
    let senders: BTreeSet<usize> = one.pings.iter().map(|p| p.robot).collect();
    assert!(senders.len() >= 5, "pings in flight from robots {senders:?}");
    assert_eq!(one.pings, two.pings);
    assert_eq!(one.summary(), two.summary());
    assert!(state(&one) == state(&two), "2 threads differ from 1");
    assert!(state(&one) == state(&reference), "the ping index differs from all pairs");
}
