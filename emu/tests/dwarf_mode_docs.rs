//! Seven Dwarf modes 4-15 doing what `asm-learner/dwarfs/paper.dwarf` says of each (modes 0-3
//! have their ten-minute tests in `dwarf_modes.rs`; mode 10 is measured, not tested: see its
//! comment in paper.dwarf). Each test puts one Dwarf where its
//! documented behaviour shows and checks it against what the table's speeds imply; the bars
//! were written from the documentation and the drive's figures before the runs (F7 is about
//! 1 m/s, the wheels 120 mm apart; the pairs latch 40 times a second and see 15-500 mm).

use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Machine, Sim, SimOptions};
use robo80_emu::testing::run_counting_contact;
use robo80_emu::time::Tstates;

const ELLIPSE: &str = "[[arena]]\nshape = \"ellipse\"\nx_mm = 0.0\ny_mm = 0.0\nsemi_x_mm = 900.0\nsemi_y_mm = 650.0\n";

/// A 4 x 4 m room: from its centre nothing is within the pairs' 500 mm.
const ROOM: &str =
    "[[arena]]\nshape = \"rect\"\nx_mm = 0.0\ny_mm = 0.0\nsize_x_mm = 4000.0\nsize_y_mm = 4000.0\n";

fn dwarf(mode: u8, x: f64, y: f64, heading: f64) -> String {
    format!("[[robot]]\nkind = \"dwarf\"\nrom = \"builtin:paper\"\nmode = {mode}\nx_mm = {x:?}\ny_mm = {y:?}\nheading_deg = {heading:?}\narena = 0\n")
}

fn pole(x: f64, y: f64) -> String {
    format!("[[obstacle]]\nshape = \"cylinder\"\nx_mm = {x:?}\ny_mm = {y:?}\nradius_mm = 40.0\n")
}

/// Runs `body` (arenas, obstacles, robots) for `seconds` on seed 5; returns the run and the
/// share of its quanta robot 0 spent in contact.
fn run(body: &str, seconds: u64) -> (Sim, f64) {
    let toml = format!("seed = 5\nduration_s = {seconds}.0\n{body}");
    let sc = Scenario::parse(&toml, "dwarf_mode_docs.toml").unwrap();
    let mut sim = Sim::new(&sc, SimOptions::default()).unwrap();
    let touching = run_counting_contact(&mut sim, Tstates::from_ms(seconds * 1000), 0);
    (sim, touching)
}

/// Robot 0's pose log (100 ms): (t s, x mm, y mm, heading deg).
fn log(sim: &Sim) -> Vec<(f64, f64, f64, f64)> {
    sim.poses
        .iter()
        .filter(|p| p.robot == 0)
        .map(|p| {
            (p.t.0 as f64 / robo80_emu::time::CPU_CLOCK_HZ as f64, p.x_mm, p.y_mm, p.heading_deg)
        })
        .collect()
}

/// Net turn (revolutions, positive anticlockwise) over the log: the heading unwrapped sample
/// to sample (at most 2.7 turns a second, F7 R7 on the spot, so under half a turn between
/// samples).
fn net_turns(log: &[(f64, f64, f64, f64)]) -> f64 {
    log.windows(2).map(|w| (w[1].3 - w[0].3 + 180.0).rem_euclid(360.0) - 180.0).sum::<f64>() / 360.0
}

/// How far robot 0's centre moved from `t0_s` to the end of the log (mm).
fn moved_since(log: &[(f64, f64, f64, f64)], t0_s: f64) -> f64 {
    let from = log.iter().find(|p| p.0 >= t0_s).expect("log reaches t0");
    let to = log.last().unwrap();
    (to.1 - from.1).hypot(to.2 - from.2)
}

/// Mean speed of robot 0's centre over the log (mm/s).
fn mean_speed_mm_s(log: &[(f64, f64, f64, f64)]) -> f64 {
    let path: f64 = log.windows(2).map(|w| (w[1].1 - w[0].1).hypot(w[1].2 - w[0].2)).sum();
    path / (log.last().unwrap().0 - log[0].0)
}

/// Robot 0's last look-up: (range code, motor byte).
fn last_lookup(sim: &Sim) -> (u8, u8) {
    let Machine::Dwarf(d) = &sim.robots[0].machine else { panic!("robot 0 is a Dwarf") };
    let l = d.latches.last().expect("it latched");
    (l.address & 0x07, l.data)
}

/// The front face's centre (100 mm ahead of the axle) at the end of the log.
fn nose(log: &[(f64, f64, f64, f64)]) -> (f64, f64) {
    let &(_, x, y, h) = log.last().unwrap();
    let (s, c) = h.to_radians().sin_cos();
    (x + 100.0 * c, y + 100.0 * s)
}

#[test]
fn mode_4_shy_creeps_about_and_keeps_clear() {
    // "Creep about slowly when alone, turn away from anything in range, back away from
    // anything near": F3 is 3/7 of full speed, about 430 mm/s, and the turns are on the spot,
    // so the centre averages at most that; it keeps moving (at least a tenth of it) and out of
    // contact (at most 3 % of the time, the labs' measure).
    let (sim, touching) = run(&format!("{ELLIPSE}{}", dwarf(4, 0.0, 0.0, 30.0)), 300);
    let l = log(&sim);
    let v = mean_speed_mm_s(&l);
    println!("shy: mean {v:.0} mm/s, in contact {:.1} %", 100.0 * touching);
    assert!((43.0..=450.0).contains(&v), "shy moves at {v} mm/s");
    assert!(touching <= 0.03, "shy in contact {touching} of the time");
}

#[test]
fn mode_5_curious_stops_in_front_of_what_it_sees() {
    // A pole 500 mm ahead in an empty room: it closes in and stops with the pole at 150-219 mm
    // from a pair (both sit on the front face), so 110-260 mm from the nose to the pole's
    // surface allows for the pairs' 35 mm offset and the echo's rise; then it stays.
    let (sim, touching) =
        run(&format!("{ROOM}{}{}", pole(600.0, 0.0), dwarf(5, 0.0, 0.0, 0.0)), 30);
    let l = log(&sim);
    let (nx, ny) = nose(&l);
    let gap = (nx - 600.0).hypot(ny) - 40.0;
    let still = moved_since(&l, 20.0);
    let (code, data) = last_lookup(&sim);
    println!(
        "curious: nose {gap:.1} mm from the pole, moved {still:.1} mm in the last 10 s, range code {code}, motors {data:02X}"
    );
    assert_eq!(
        (code, data),
        (2, 0x00),
        "curious is not holding at code 2 with both motors stopped"
    );
    assert!((110.0..=260.0).contains(&gap), "curious stopped {gap} mm from the pole");
    assert!(still < 5.0, "curious still moving: {still} mm in 10 s");
    assert_eq!(touching, 0.0);
}

#[test]
fn mode_7_circles_about_0_4_m_across() {
    // F7 F4 in an empty room: v = (1 + 4/7)/2 m/s = 786 mm/s, w = (3/7 m/s)/120 mm = 3.57
    // rad/s, so the axle's centre runs a circle of v/w = 220 mm radius, 0.44 m across,
    // clockwise (a right turn). The drive's mismatch and friction move that by a few per cent:
    // 0.35-0.55 m, one spot.
    let (sim, _) = run(&format!("{ROOM}{}", dwarf(7, 0.0, 0.0, 0.0)), 30);
    let l: Vec<_> = log(&sim).into_iter().filter(|p| p.0 >= 5.0).collect();
    let (x0, x1) = l.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let (y0, y1) = l.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.2), b.max(p.2)));
    let turns = net_turns(&l);
    println!("circle: {:.0} x {:.0} mm across, {turns:.1} turns in 25 s", x1 - x0, y1 - y0);
    for across in [x1 - x0, y1 - y0] {
        assert!((350.0..=550.0).contains(&across), "circle {across} mm across");
    }
    assert!(turns < -5.0, "circle turned {turns} revolutions (clockwise is negative)");
}

#[test]
fn modes_8_and_9_turn_only_their_own_way() {
    // Avoid by always turning left (8) or right (9): among poles in the ellipse every
    // avoidance turns the same way, so over five minutes the heading winds up many times one
    // way (a symmetric avoider nets out near zero). Five turns at least: far below one turn
    // for every few meetings.
    let body = |mode| {
        format!(
            "{ELLIPSE}{}{}{}{}",
            pole(-450.0, 150.0),
            pole(350.0, 250.0),
            pole(100.0, -300.0),
            dwarf(mode, 0.0, 0.0, 0.0)
        )
    };
    let left = net_turns(&log(&run(&body(8), 300).0));
    let right = net_turns(&log(&run(&body(9), 300).0));
    println!("avoid-left {left:.1} turns, avoid-right {right:.1} turns in 300 s");
    assert!(left > 5.0, "avoid-left wound {left} turns");
    assert!(right < -5.0, "avoid-right wound {right} turns");
}

#[test]
fn mode_11_chase_spins_to_search_when_alone() {
    // Nothing in range: F5 R5, a spin on the spot at (10/7 m/s)/120 mm = 11.9 rad/s, nearly
    // two turns a second clockwise; the centre stays put (within the drive's mismatch).
    let (sim, _) = run(&format!("{ROOM}{}", dwarf(11, 0.0, 0.0, 0.0)), 10);
    let l = log(&sim);
    let turns = net_turns(&l);
    let drift = moved_since(&l, 0.0);
    println!("chase alone: {turns:.1} turns in 10 s, centre moved {drift:.0} mm");
    assert!(turns < -10.0, "chase turned {turns} revolutions");
    assert!(drift < 50.0, "chase drifted {drift} mm while spinning");
}

#[test]
fn mode_12_statue_freezes_near_things() {
    // From the ellipse's centre towards the wall 650 mm away at F5: it stops once the wall is
    // within 220 mm of a pair (both on the front face; the wall is met head-on, so its echo is
    // strong) and stays, untouched: the nose 100-240 mm from the wall.
    let (sim, touching) = run(&format!("{ELLIPSE}{}", dwarf(12, 0.0, 0.0, 90.0)), 20);
    let l = log(&sim);
    let (_, ny) = nose(&l);
    let gap = 650.0 - ny;
    let still = moved_since(&l, 10.0);
    let (code, data) = last_lookup(&sim);
    println!(
        "statue: nose {gap:.1} mm from the wall, moved {still:.1} mm in the last 10 s, range code {code}, motors {data:02X}"
    );
    assert!(code <= 2 && data == 0x00, "statue not frozen near the wall: code {code}, {data:02X}");
    assert!((100.0..=240.0).contains(&gap), "statue froze {gap} mm from the wall");
    assert!(still < 5.0, "statue moved {still} mm");
    assert_eq!(touching, 0.0);
}

#[test]
fn mode_13_search_finds_a_wall_and_holds_off_it() {
    // A board 400 mm wide whose face stands 550 mm to the left in an empty room: it spins
    // right (F3 R3) until a pair hears the face, closes in and holds with it at 290-359 mm,
    // backing off if nearer: facing it, the nose 250-400 mm from the face, still at the end.
    // (Not a pole: an 80 mm pole is heard only within about 250 mm, nearer than the holding
    // distance, so mode 13 spins on beside one; paper.dwarf says so.)
    let board = "[[obstacle]]\nshape = \"box\"\nx_mm = 0.0\ny_mm = 600.0\nsize_x_mm = 400.0\nsize_y_mm = 100.0\n";
    let (sim, touching) = run(&format!("{ROOM}{board}{}", dwarf(13, 0.0, 0.0, 0.0)), 30);
    let l = log(&sim);
    let (_, ny) = nose(&l);
    let gap = 550.0 - ny;
    let still = moved_since(&l, 20.0);
    let spin = net_turns(&l.iter().copied().filter(|p| p.0 >= 20.0).collect::<Vec<_>>());
    let (code, data) = last_lookup(&sim);
    println!(
        "search: nose {gap:.1} mm from the face, moved {still:.1} mm and turned {spin:.2} turns in the last 10 s, range code {code}, motors {data:02X}"
    );
    assert!((250.0..=400.0).contains(&gap), "search holds {gap} mm from the face");
    assert!(still < 5.0 && spin.abs() < 0.01, "search still moving: {still} mm, {spin} turns");
    assert_eq!((code, data), (4, 0x00), "search is not holding at code 4 with both motors stopped");
    assert_eq!(touching, 0.0);
}

#[test]
fn mode_6_cautious_is_mode_9_at_half_speed() {
    // F4 cruising against mode 9's F7: at most 4/7 of mode 9's mean speed (and moving). (Mode
    // 0 was the full-ahead avoider these two compared with until 2026-12-25; it now bears
    // right and slows near things, paper.dwarf.)
    let speed = |mode| {
        mean_speed_mm_s(&log(&run(&format!("{ELLIPSE}{}", dwarf(mode, 0.0, 0.0, 30.0)), 120).0))
    };
    let (cautious, avoid) = (speed(6), speed(9));
    println!("cautious {cautious:.0} mm/s, avoid-right {avoid:.0} mm/s");
    assert!(
        cautious <= avoid * 4.0 / 7.0 + 20.0,
        "cautious {cautious} against avoid-right {avoid}"
    );
    assert!(cautious > 100.0, "cautious crawls at {cautious}");
}

#[test]
fn mode_14_turns_earlier_than_mode_9() {
    // Straight at the wall from the ellipse's centre: mode 9 first veers at 220-289 mm
    // (code 3), mode 14 at 290-429 (codes 4-5, "veer from 360 mm"): mode 14's first turn
    // begins farther from the wall: read at 290 mm or more, less what it drives (about 1 m/s)
    // before its heading has turned 3 degrees, so at least 250 mm from the nose.
    let first_turn_gap = |mode| {
        let l = log(&run(&format!("{ELLIPSE}{}", dwarf(mode, 0.0, 0.0, 90.0)), 3).0);
        let turned = l.iter().find(|p| (p.3 - 90.0).abs() > 3.0).expect("it turns");
        // The nose's distance from the wall straight ahead (y = 650 mm on the minor axis).
        650.0 - (turned.2 + 100.0 * turned.3.to_radians().sin())
    };
    let (fast, avoid) = (first_turn_gap(14), first_turn_gap(9));
    println!("first turn with the nose {fast:.0} mm (avoid-fast) and {avoid:.0} mm (avoid-right) from the wall");
    assert!(fast > avoid, "avoid-fast turned at {fast} mm, avoid-right at {avoid} mm");
    assert!(fast >= 250.0, "avoid-fast turned only {fast} mm from the wall");
}

#[test]
fn mode_15_stop_never_moves() {
    let (sim, _) = run(&format!("{ELLIPSE}{}", dwarf(15, 0.0, 0.0, 0.0)), 10);
    let l = log(&sim);
    assert!(moved_since(&l, 0.0) == 0.0 && net_turns(&l) == 0.0);
}
