//! The infrared links' range (`world::infrared`, "Range"): a receiver hears a transmitter
//! only with a clear line of sight and a carrier at or above its squelch (the level of a bit
//! error rate of 1e-3); beyond that nothing arrives. Checked against hand-computed geometry,
//! through the simulation, and for the grid path against the all-pairs reference.

use glam::DVec2;
use robo80_emu::scenario::{RobotSpec, Scenario, ScenarioBuilder};
use robo80_emu::sim::{Link, Sim, SimOptions};
use robo80_emu::world::infrared::{self, max_range_mm, squelch_signal_a, SQUELCH_EB_N0};
use robo80_emu::world::{Arena, ArenaShape, IrParams, Pose};
use robo80_emu::Tstates;

/// Face to face, one LED's axis and one photodiode's on the line: the ring gives
/// I0 (1 + 2 cos^m 30 + 2 cos^m 60) = 10 mW/sr (1 + 1 + 2 * 0.5^4.8188) = 20.7086 mW/sr;
/// i = 0.6 A/W * 7.5e-6 m^2 * 20.7086e-3 W/sr / d^2 = 9.31887e-8 A m^2 / d^2. The squelch:
/// 23.1e-12 * sqrt(2 * 1200 * ln 500) = 2.82114e-9 A, so d = sqrt(9.31887e-8 / 2.82114e-9)
/// = 5.74738 m (the 10 mm height step changes it by under 0.01 mm).
const FACE_TO_FACE_RANGE_MM: f64 = 5747.38;

fn link_at(d_mm: f64, rx_heading_deg: f64) -> infrared::IrLink {
    let p = IrParams::default();
    infrared::link(&Pose::default(), &Pose::from_degrees(d_mm, 0.0, rx_heading_deg), &p, true)
}

#[test]
fn the_squelch_is_at_a_bit_error_rate_of_1e_3() {
    let p = IrParams::default();
    assert!((SQUELCH_EB_N0 - 500f64.ln()).abs() < 1e-12);
    assert!((squelch_signal_a(&p) / 2.82114e-9 - 1.0).abs() < 1e-5);
    // 0.627 mW/m^2 on one photodiode's axis: i / (R A).
    let irradiance_w_m2 = squelch_signal_a(&p) / (0.6 * 7.5e-6);
    assert!((irradiance_w_m2 / 6.2692e-4 - 1.0).abs() < 1e-4, "{irradiance_w_m2}");
}

#[test]
fn just_inside_the_range_is_heard_just_outside_nothing() {
    let inside = link_at(FACE_TO_FACE_RANGE_MM - 10.0, 180.0);
    let outside = link_at(FACE_TO_FACE_RANGE_MM + 10.0, 180.0);
    assert!(inside.heard, "{inside:?}");
    assert!(!outside.heard, "{outside:?}");
    // Just inside, the bit error rate is just under 1e-3: Eb/N0 scales as d^-4, so 10 mm in
    // raises it by 4 * 10 / 5747 = 0.70%: Pe = 0.5 exp(-6.2146 * 1.0070) = 9.57e-4.
    assert!((inside.bit_error_probability / 9.57e-4 - 1.0).abs() < 0.01, "{inside:?}");
    // The receiver turned 45 degrees: two photodiodes at cos 45, sqrt 2 the signal, so
    // 2^(1/4) = 1.18921 the range: 6834.9 mm.
    let r45 = FACE_TO_FACE_RANGE_MM * 2f64.powf(0.25);
    assert!(link_at(r45 - 10.0, 225.0).heard);
    assert!(!link_at(r45 + 10.0, 225.0).heard);
    // A blocked line of sight is silence at any distance.
    let p = IrParams::default();
    let blocked =
        infrared::link(&Pose::default(), &Pose::from_degrees(1000.0, 0.0, 180.0), &p, false);
    assert!(!blocked.heard);
}

#[test]
fn max_range_bounds_every_orientation_and_is_tight() {
    let p = IrParams::default();
    let r = max_range_mm(&p);
    // The best case (receiver at 45 degrees, transmitter between two LEDs: 2.0712 against
    // 2.0709) is 6834.9 * sqrt(2.0712 / 2.07086) = 6835.5 mm; the bound's sampling margin
    // adds under 0.5%.
    assert!((6835.5..6875.0).contains(&r), "{r}");
    for tx_deg in (0..360).step_by(5) {
        for rx_deg in (0..360).step_by(5) {
            let tx = Pose::from_degrees(0.0, 0.0, tx_deg as f64);
            let rx = Pose::from_degrees(r + 0.5, 0.0, rx_deg as f64);
            assert!(!infrared::link(&tx, &rx, &p, true).heard, "tx {tx_deg} rx {rx_deg}");
        }
    }
}

/// A box of `w_mm` x `h_mm` with learning robots (dual mode) at `poses`, carriers reused
/// (robot i on channel i mod 5): the builder gives each learner its own, a crowd cannot
/// have that, so the rest are added past it.
fn learners(w_mm: f64, h_mm: f64, poses: &[Pose]) -> Scenario {
    let arena = Arena {
        shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(w_mm, h_mm) },
        wall_height_mm: 120.0,
    };
    let spec = |i: usize| RobotSpec { mode: 4, ..RobotSpec::learning(poses[i], 0, (i % 5) as u8) };
    let mut sc =
        ScenarioBuilder::new("ir-range").seed(77).arena(arena).robot(spec(0)).build().unwrap();
    sc.robots.extend((1..poses.len()).map(spec));
    sc
}

/// The link from `tx` to `rx`, made or (never heard yet) as it starts.
fn link(sim: &Sim, tx: usize, rx: usize) -> Link {
    sim.link(tx, rx).unwrap()
}

/// Runs `sim` to `until_ms`, putting robot i back at `hold[i]` (when given) every quantum,
/// so the geometry stays as set (a robot moves at most 0.4 mm in a quantum).
fn run_held(sim: &mut Sim, until_ms: u64, hold: &[Option<Pose>]) {
    while sim.now < Tstates::from_ms(until_ms) {
        for (i, p) in hold.iter().enumerate() {
            if let Some(p) = p {
                sim.world.robots[i].pose = *p;
            }
        }
        sim.step_quantum();
    }
}

#[test]
fn in_the_simulation_a_receiver_just_inside_hears_every_bit_and_just_outside_none() {
    for (d_mm, heard) in
        [(FACE_TO_FACE_RANGE_MM - 10.0, true), (FACE_TO_FACE_RANGE_MM + 10.0, false)]
    {
        let (a, b) =
            (Pose::from_degrees(-d_mm / 2.0, 0.0, 0.0), Pose::from_degrees(d_mm / 2.0, 0.0, 180.0));
        let mut sim = Sim::new(&learners(8000.0, 2000.0, &[a, b]), SimOptions::default()).unwrap();
        run_held(&mut sim, 4000, &[Some(a), Some(b)]);
        let keyed = sim.robots[0].ir_tx_log.len() as u64;
        assert!(keyed > 230, "robot 0 sent a packet in 4 s ({keyed} bits)");
        let l = link(&sim, 0, 1);
        if heard {
            assert_eq!(l.bits_sent, keyed, "just inside: every bit reaches the receiver");
        } else {
            assert_eq!(l.bits_sent, 0, "just outside: nothing arrives");
            assert_eq!(sim.robots[1].read_u16("pkt_rx"), Some(0));
            assert_eq!(sim.robots[1].read_u16("pkt_bad"), Some(0));
        }
    }
}

/// Everything a link holds.
fn link_state(l: &Link) -> String {
    format!("{l:?}")
}

/// Twelve learners held on a 3 m lattice (4 x 3) in a 12 x 9 m box: neighbours 3 m apart
/// hear each other, robots across the box (up to 10.8 m) do not, and a robot between two
/// others on a row silences them.
fn lattice() -> Vec<Pose> {
    (0..12)
        .map(|i| {
            let (c, r) = ((i % 4) as f64, (i / 4) as f64);
            Pose::from_degrees(-4500.0 + 3000.0 * c, -3000.0 + 3000.0 * r, (i * 97 % 360) as f64)
        })
        .collect()
}

#[test]
fn grid_and_all_pairs_links_are_identical_and_out_of_range_links_carry_nothing() {
    let poses = lattice();
    let sc = learners(12_000.0, 9_000.0, &poses);
    let hold: Vec<Option<Pose>> = poses.iter().copied().map(Some).collect();
    let run = |all_pairs: bool, threads: usize| {
        let mut sim = Sim::new(&sc, SimOptions { threads, ..SimOptions::default() }).unwrap();
        sim.set_all_pairs(all_pairs);
        run_held(&mut sim, 3000, &hold);
        sim
    };
    let grid = run(false, 1);
    for other in [run(true, 1), run(false, 2)] {
        let (ga, oa) = (grid.all_links(), other.all_links());
        assert_eq!(ga.len(), 12 * 11, "one link per direction between two learners");
        assert_eq!(ga.len(), oa.len());
        for (a, b) in ga.iter().zip(&oa) {
            assert_eq!(link_state(a), link_state(b));
        }
        for (a, b) in grid.robots.iter().zip(&other.robots) {
            assert_eq!(a.read_i16_array("prob", 45), b.read_i16_array("prob", 45));
            assert_eq!(a.read_u16("pkt_rx"), b.read_u16("pkt_rx"));
        }
    }
    // Not vacuous, and the range as computed: neighbours hear every bit, robots beyond
    // the range (or behind a third robot) nothing.
    let max = max_range_mm(&IrParams::default());
    let (mut near, mut far) = (0, 0);
    for l in &grid.all_links() {
        let d = poses[l.tx].position().distance(poses[l.rx].position());
        let keyed = grid.robots[l.tx].ir_tx_log.len() as u64;
        assert!(keyed > 0, "robot {} sent in 3 s", l.tx);
        if (d - 3000.0).abs() < 1.0 {
            assert_eq!(l.bits_sent, keyed, "{} -> {} at {d:.0} mm", l.tx, l.rx);
            near += 1;
        } else if d > max {
            assert_eq!(l.bits_sent, 0, "{} -> {} at {d:.0} mm", l.tx, l.rx);
            far += 1;
        }
    }
    assert_eq!(near, 2 * 17, "17 neighbour pairs on a 4 x 3 lattice");
    assert!(far >= 20, "far {far}");
    // Robots 0 and 2 are 6 m apart on a row with robot 1 between them.
    assert_eq!(link(&grid, 0, 2).bits_sent, 0);
    assert_eq!(link(&grid, 2, 0).bits_sent, 0);
}

#[test]
fn a_link_out_of_range_and_back_is_deterministic_and_independent_of_the_crowd() {
    // Robots 0 and 1 face to face 2 m apart; robot 1 is carried 10 m away from 3 s to 5 s,
    // then back until 8 s (a learner sends a packet every 1.2 s or so). Variants: alone (all pairs: under 8 robots), with ten more learners 20 m
    // away (through the grid, on 1 and 2 threads, and all pairs). The link 0 -> 1 must end
    // the same in all: its stream is its own, and while unheard it is left alone.
    let (a, b) = (Pose::from_degrees(-1000.0, 0.0, 0.0), Pose::from_degrees(1000.0, 0.0, 180.0));
    let away = Pose::from_degrees(11_000.0, 0.0, 180.0);
    let mut poses = vec![a, b];
    poses
        .extend((0..10).map(|k| Pose::from_degrees(-12_000.0 + 2500.0 * k as f64, 20_000.0, 90.0)));
    let run = |n: usize, all_pairs: bool, threads: usize| {
        let options = SimOptions { threads, ..SimOptions::default() };
        let mut sim = Sim::new(&learners(30_000.0, 44_000.0, &poses[..n]), options).unwrap();
        sim.set_all_pairs(all_pairs);
        run_held(&mut sim, 3000, &[Some(a), Some(b)]);
        let before = link(&sim, 0, 1).bits_sent;
        let keyed_before = sim.robots[0].ir_tx_log.len();
        run_held(&mut sim, 5000, &[Some(a), Some(away)]);
        let during = link(&sim, 0, 1).bits_sent;
        assert!(sim.robots[0].ir_tx_log.len() > keyed_before, "robot 0 sent while away");
        run_held(&mut sim, 8000, &[Some(a), Some(b)]);
        let l = link(&sim, 0, 1);
        (before, during, l.bits_sent, link_state(&l), sim.robots[0].ir_tx_log.clone())
    };
    let alone = run(2, false, 1);
    let (before, during, after, _, _) = &alone;
    assert!(*before > 0, "robot 0 sent before 3 s");
    assert_eq!(before, during, "out of range nothing arrives");
    assert!(after > during, "back in range the link carries bits again");
    for variant in [run(12, false, 1), run(12, false, 2), run(12, true, 1)] {
        assert_eq!(variant, alone);
    }
}
