//! Infrared links made on first need (`Sim::exchange_ir`) against all of them made with the
//! simulation (`Sim::set_all_pairs`, the reference: as the simulation was built before): the
//! same whole state, the snapshot, bit for bit, and across a save and load.
//!
//! Why they must agree (the expectation is the old construction, not this code's output): a
//! link's loss chain and stream are not touched until its first bit (it waits and catches up
//! in one jump, `GilbertElliott::skip`), so a link made when first heard is in the state one
//! made at the start is in at that moment.

use robo80_emu::scenario::{RobotSpec, Scenario, ScenarioBuilder};
use robo80_emu::sim::{Sim, SimOptions, GRID_MIN_ROBOTS};
use robo80_emu::world::{Arena, ArenaShape, DVec2, Pose};
use robo80_emu::{snapshot, Tstates};

/// Twelve learning robots (dual mode, carriers reused: robot i on channel i mod 5) on a
/// 3 m lattice (4 x 3) in a 12 x 9 m box, headings spread: neighbours hear each other,
/// robots across the box (up to 10.8 m, beyond the receivers' 5.7 to 6.9 m) do not.
fn crowd() -> Scenario {
    let arena = Arena {
        shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(12_000.0, 9_000.0) },
        wall_height_mm: 120.0,
    };
    let spec = |i: usize| {
        let (c, r) = ((i % 4) as f64, (i / 4) as f64);
        let pose =
            Pose::from_degrees(-4500.0 + 3000.0 * c, -3000.0 + 3000.0 * r, (i * 97 % 360) as f64);
        RobotSpec { mode: 4, ..RobotSpec::learning(pose, 0, (i % 5) as u8) }
    };
    let mut sc =
        ScenarioBuilder::new("lazy-links").seed(31).arena(arena).robot(spec(0)).build().unwrap();
    sc.robots.extend((1..12).map(spec));
    sc
}

fn state(sim: &Sim) -> Vec<u8> {
    snapshot::to_bytes(sim)
}

#[test]
fn links_made_when_first_heard_end_as_all_links_made_at_the_start() {
    let sc = crowd();
    assert!(sc.robots.len() >= GRID_MIN_ROBOTS, "a crowd: receivers found through the grid");
    let until = Tstates::from_ms(4_000);
    let run = |all_pairs: bool| {
        let mut sim = Sim::new(&sc, SimOptions::default()).unwrap();
        sim.set_all_pairs(all_pairs);
        sim.run_until(until, |_| {});
        sim
    };
    let lazy = run(false);
    let reference = run(true);
    // Not vacuous: the reference holds every direction (12 x 11), the lazy run only those
    // heard, and some links carried bits (a learner sends its first packet about 2 s in).
    assert_eq!(reference.links.len(), 12 * 11);
    let heard = reference.links.iter().filter(|l| l.bits_sent > 0).count();
    assert!(heard >= 10, "{heard} links carried bits");
    assert_eq!(lazy.links.len(), heard, "a link is made when it is first heard");
    assert!(lazy.links.iter().all(|l| l.bits_sent > 0));
    assert_eq!(lazy.summary(), reference.summary());
    assert_eq!(lazy.all_links(), reference.all_links());
    assert!(state(&lazy) == state(&reference), "lazy links differ from all made at once");
}

#[test]
fn a_resumed_run_makes_the_links_it_needs_as_the_straight_run_does() {
    // Saved at 2.2 s, when only some links have been heard: the rest are made after the load
    // from the saved seed and loss process.
    let sc = crowd();
    let mut straight = Sim::new(&sc, SimOptions::default()).unwrap();
    straight.run_until(Tstates::from_ms(2_200), |_| {});
    let made_at_save = straight.links.len();
    let mut resumed = snapshot::from_bytes(&snapshot::to_bytes(&straight)).unwrap();
    let until = Tstates::from_ms(4_000);
    straight.run_until(until, |_| {});
    resumed.run_until(until, |_| {});
    assert!(straight.links.len() > made_at_save, "links made after the save point");
    assert!(state(&resumed) == state(&straight), "the resumed run differs");
}
