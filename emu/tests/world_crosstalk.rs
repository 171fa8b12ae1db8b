//! Sonar cross-talk: a set hears another robot's ping directly, at the apparent range and
//! amplitude worked out by hand.

use glam::DVec2;
use robo80_emu::world::crosstalk::{add_direct_pulses, add_heard, Listener, Ping, SOUND_MM_PER_T};
use robo80_emu::world::{Arena, ArenaShape, Echo, SonarParams, World};
use robo80_peripherals::sonar::SonarSet;

fn open_floor() -> World {
    World::new(
        vec![Arena {
            shape: ArenaShape::Rect { centre: DVec2::ZERO, size_mm: DVec2::new(4000.0, 4000.0) },
            wall_height_mm: 120.0,
        }],
        vec![],
    )
}

/// Robot 0's transmitter at the origin facing +x pings at `t0`.
fn ping_at(t0: u64) -> Ping {
    Ping {
        robot: 0,
        set: SonarSet::Forward,
        t0,
        origin: DVec2::ZERO,
        axis_rad: 0.0,
        beam_width_deg: 40.0,
    }
}

/// What robot 1's receiver at (600, 0), facing back along -x (turned by `turn_deg`), hears
/// when it starts listening at `t_listen`.
fn hear(world: &World, pings: &[Ping], turn_deg: f64, t_listen: u64) -> Vec<Echo> {
    let mut out = Vec::new();
    let axis = std::f64::consts::PI + turn_deg.to_radians();
    let p = SonarParams::default();
    add_direct_pulses(world, pings, 1, DVec2::new(600.0, 0.0), axis, 40.0, t_listen, &p, &mut out);
    out
}

#[test]
fn two_robots_facing_each_other_600_mm_apart() {
    let w = open_floor();
    let t = 1_000_000;
    // Listening from the moment the other pings: the pulse arrives after the one-way flight,
    // 600 mm / 0.343 mm/us = 1.749 ms, which a round-trip timer reads as 300 mm. By the image
    // principle it is as loud as a perfect mirror 300 mm away (the same 0.6 m path):
    // 10^(-1.3 * 0.6 / 20) / 0.6 = 0.91411 / 0.6 = 1.52352.
    let e = hear(&w, &[ping_at(t)], 0.0, t);
    assert_eq!(e.len(), 1, "{e:?}");
    assert!((e[0].range_mm - 300.0).abs() < 1e-9, "{e:?}");
    assert!((e[0].amplitude - 1.52352).abs() < 1e-4, "{e:?}");
    // The other pinged 1 ms (8,000 T) earlier: (600 - 343) / 2 = 128.5 mm.
    let e = hear(&w, &[ping_at(t - 8_000)], 0.0, t);
    assert!((e[0].range_mm - 128.5).abs() < 1e-6, "{e:?}");
    // 2 ms earlier the pulse has passed before listening starts: nothing.
    assert!(hear(&w, &[ping_at(t - 16_000)], 0.0, t).is_empty());
    // Its own ping is not a pulse it hears directly.
    let own = Ping { robot: 1, ..ping_at(t) };
    assert!(hear(&w, &[own], 0.0, t).is_empty());
}

#[test]
fn the_receivers_beam_pattern_and_a_wall_between_count() {
    let w = open_floor();
    let t = 500_000;
    // Receiver turned 20 degrees: half its 40 degree -6 dB pulse-echo width, where the
    // pulse-echo pattern is 0.5 (Gaussian or piston alike), so the one-way gain is sqrt(0.5).
    let straight = hear(&w, &[ping_at(t)], 0.0, t)[0].amplitude;
    let turned = hear(&w, &[ping_at(t)], 20.0, t)[0].amplitude;
    // (1e-6: the piston model's -6 dB constant PISTON_X_6DB is given to six figures.)
    assert!((turned / straight - 0.5f64.sqrt()).abs() < 1e-6, "{turned} {straight}");
    // Two arenas side by side: the 120 mm wall between them blocks the pulse.
    let mut two = open_floor();
    two.arenas[0].shape =
        ArenaShape::Rect { centre: DVec2::new(-1000.0, 0.0), size_mm: DVec2::new(1800.0, 1000.0) };
    two.arenas.push(Arena {
        shape: ArenaShape::Rect {
            centre: DVec2::new(1000.0, 0.0),
            size_mm: DVec2::new(1800.0, 1000.0),
        },
        wall_height_mm: 120.0,
    });
    let p = Ping { origin: DVec2::new(-300.0, 0.0), ..ping_at(t) };
    assert!(hear(&two, &[p], 0.0, t).is_empty(), "heard through two walls");
    // Sanity of the constant: 343 m/s at 8 MHz is 0.042875 mm per T-state.
    assert!((SOUND_MM_PER_T - 0.042875).abs() < 1e-12);
}

/// Two Seven Dwarfs standing still (mode 15) in a 4 m room, robot 1 placed so that its right
/// pair and robot 0's left pair face each other along one line, 400 mm apart: robot 0 at the
/// origin heading 0 has its left pair at body (100, 35) looking `a` = DWARF_PAIR_AXIS_DEG to
/// the left; robot 1, heading 180 + 2a degrees, has its right pair (body (100, -35), looking
/// `a` to the right) 400 mm along that line, looking back along it. Both crystals exact
/// (`crystal_ppm = 0.0`); robot `i` pings first at `phases_t[i]`.
fn facing_dwarfs(second_mode: u8, phases_t: [u64; 2]) -> robo80_emu::sim::Sim {
    use robo80_emu::scenario::Scenario;
    use robo80_emu::sim::{Sim, SimOptions};
    let a = robo80_emu::world::sonar::DWARF_PAIR_AXIS_DEG.to_radians();
    let meet = DVec2::new(100.0, 35.0) + 400.0 * DVec2::from_angle(a);
    let heading = std::f64::consts::PI + 2.0 * a;
    let b = meet - DVec2::from_angle(heading).rotate(DVec2::new(100.0, -35.0));
    let (bx, by, heading_deg) = (b.x, b.y, heading.to_degrees());
    let toml = format!(
        "seed = 5\nduration_s = 1.0\n[[arena]]\nshape = \"rect\"\nsize_x_mm = 4000.0\nsize_y_mm = 4000.0\n\
         [[robot]]\nkind = \"dwarf\"\nmode = 15\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = 0.0\narena = 0\nphase_t = {}\ncrystal_ppm = 0.0\n\
         [[robot]]\nkind = \"dwarf\"\nmode = {second_mode}\nx_mm = {bx:?}\ny_mm = {by:?}\nheading_deg = {heading_deg:?}\narena = 0\nphase_t = {}\ncrystal_ppm = 0.0\n",
        phases_t[0], phases_t[1]
    );
    let sc = Scenario::parse(&toml, "facing.toml").unwrap();
    let mut sim = Sim::new(&sc, SimOptions::default()).unwrap();
    sim.run_until(robo80_emu::time::Tstates::from_ms(500), |_| {});
    sim
}

fn dwarf_ranges(sim: &robo80_emu::sim::Sim, r: usize) -> [Option<f64>; 2] {
    match &sim.robots[r].machine {
        robo80_emu::sim::Machine::Dwarf(d) => d.sonar.ranges_mm(),
        _ => panic!("robot {r} is not a Dwarf"),
    }
}

#[test]
fn two_dwarfs_pinging_in_lockstep_hear_each_other() {
    // Both Dwarfs on the ideal clock ping at the same T-states (c * 25 ms). Each pair then
    // hears the other's pulse after the one-way flight, 400 mm / 0.343 mm/us = 1.166 ms, which
    // its round-trip timer reads as 200 mm (range code 2: 150-219 mm), well before the echo of
    // the other robot's body (about 400 mm, code 5).
    let sim = facing_dwarfs(15, [0, 0]);
    for (robot, pair) in [(0usize, 0usize), (1, 1)] {
        let r = dwarf_ranges(&sim, robot)[pair].expect("the facing pair hears something");
        // The latch follows the pulse's arrival by the front end's rise time: a few mm.
        assert!((200.0..215.0).contains(&r), "robot {robot} pair {pair}: {r} mm");
        assert_eq!(robo80_peripherals::dwarf::range_code(Some(r)), 2);
    }
}

#[test]
fn two_dwarfs_out_of_phase_hear_each_others_pulse_where_the_lead_puts_it() {
    // Robot 1 pings 2,000 T (250 us, 85.75 mm of flight at 0.343 mm/us) after robot 0.
    // Robot 0's window is open: robot 1's pulse arrives 250 us + 1.166 ms after robot 0's
    // ping and reads (400 + 85.75) / 2 = 242.9 mm (code 3). Robot 1 is 250 us into its
    // window when robot 0's pulse, 1.166 ms on its way, arrives: (400 - 85.75) / 2 =
    // 157.1 mm (code 2). The latch follows the arrival by the rise: a few mm late.
    let sim = facing_dwarfs(15, [0, 2_000]);
    for (robot, pair, expected_mm) in [(0usize, 0usize, 242.875), (1, 1, 157.125)] {
        let r = dwarf_ranges(&sim, robot)[pair].expect("the facing pair hears something");
        assert!(
            (expected_mm..expected_mm + 15.0).contains(&r),
            "robot {robot} pair {pair}: {r} mm, the direct pulse at {expected_mm} mm"
        );
    }
}

#[test]
fn two_dwarfs_whose_windows_do_not_overlap_hear_no_phantom() {
    // Robot 1 pings half a cycle (100,000 T = 12.5 ms) after robot 0. Robot 1's pulse
    // reaches robot 0 12.5 + 1.166 ms after robot 0's ping, long after its 3.04 ms window
    // closed; robot 0's reaches robot 1 11.3 ms before robot 1's window opens. So neither
    // facing pair hears the 200 mm phantom of lockstep (the test above, same geometry), nor
    // any direct pulse: what is left is the other body's echo, from its front face, at least
    // 400 cos 25 = 362.5 mm away (the face is turned 25 degrees from the line between the
    // pairs) or nothing, when the turned face sends its specular echo past the pair.
    let sim = facing_dwarfs(15, [0, 100_000]);
    for (robot, pair) in [(0usize, 0usize), (1, 1)] {
        let r = dwarf_ranges(&sim, robot)[pair];
        println!("robot {robot} pair {pair}: {r:?} mm");
        assert!(r.is_none_or(|r| r > 362.0), "robot {robot} pair {pair}: {r:?} mm");
    }
}

/// Two learning robots nose to nose, 600 mm between their forward sets, each running
/// `roms/ping_once.asm` (one ping of the forward set after `mode` x about 1 ms): what each
/// set latched (range count, 0.686 mm per count) and when each ping started (T-state).
fn learners_facing(mode_a: u8, mode_b: u8) -> ([u16; 2], [u64; 2]) {
    use robo80_emu::scenario::Scenario;
    use robo80_emu::sim::{Sim, SimOptions};
    let rom = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/roms/ping_once.asm");
    let toml = format!(
        "seed = 9\nduration_s = 1.0\n[[arena]]\nshape = \"rect\"\nsize_x_mm = 4000.0\nsize_y_mm = 4000.0\n\
         [[robot]]\nkind = \"learning\"\nrom = {rom:?}\nmode = {mode_a}\nir_channel = 0\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = 0.0\narena = 0\n\
         [[robot]]\nkind = \"learning\"\nrom = {rom:?}\nmode = {mode_b}\nir_channel = 1\nx_mm = 800.0\ny_mm = 0.0\nheading_deg = 180.0\narena = 0\n"
    );
    let sc = Scenario::parse(&toml, "learners.toml").unwrap();
    let mut sim = Sim::new(&sc, SimOptions::default()).unwrap();
    let mut t0 = [None, None];
    while sim.now < robo80_emu::time::Tstates::from_ms(30) {
        sim.step_quantum();
        for p in &sim.pings {
            t0[p.robot].get_or_insert(p.t0);
        }
    }
    let count = |r: usize| {
        assert_eq!(sim.robots[r].read_u16("pinged").map(|v| v & 0xFF), Some(1), "robot {r}");
        sim.robots[r].read_u16("count").unwrap()
    };
    ([count(0), count(1)], [t0[0].unwrap(), t0[1].unwrap()])
}

#[test]
fn a_learning_robot_hears_a_ping_sent_before_its_own_through_the_cpu() {
    // Robot 1 waits about 1 ms (mode 1) before it pings; robot 0 pings at once. Robot 1's
    // forward set then hears robot 0's pulse, which left (t1 - t0) earlier and has
    // (600 mm - c (t1 - t0)) left to fly: a round-trip timer reads half of that.
    let ([_, c1], [t0, t1]) = learners_facing(0, 1);
    let lead_mm = (t1 - t0) as f64 * SOUND_MM_PER_T;
    let expected_mm = (600.0 - lead_mm) / 2.0;
    let measured_mm = c1 as f64 * 0.686;
    println!("ping lead {} T ({lead_mm:.1} mm): expected {expected_mm:.1} mm, latched {measured_mm:.1} mm", t1 - t0);
    assert!((7_500..8_500).contains(&(t1 - t0)), "the delay loop: {} T", t1 - t0);
    // The threshold crossing follows the pulse's arrival by the echo's rise: a few mm late.
    assert!(
        measured_mm > expected_mm - 2.0 && measured_mm < expected_mm + 15.0,
        "robot 1 latched {measured_mm} mm, the direct pulse is at {expected_mm} mm"
    );
}

#[test]
fn a_learning_robot_hears_a_ping_sent_while_it_listens_through_the_cpu() {
    // Now robot 1 pings at once and robot 0 about 1 ms later, while robot 1's forward set
    // listens. Robot 0's pulse leaves (t0 - t1) after robot 1's timer started and flies
    // 600 mm: robot 1's round-trip timer reads (600 mm + c (t0 - t1)) / 2, about 471 mm,
    // before the echo of robot 0's body (about 600 mm). Before the late pings were heard
    // robot 1 latched that body echo instead.
    let ([_, c1], [t0, t1]) = learners_facing(1, 0);
    assert!((7_500..8_500).contains(&(t0 - t1)), "the delay loop: {} T", t0 - t1);
    // The pulse reaches the receiver at (t0 - t1) + 600 mm / c after robot 1's ping started;
    // the comparator latches on the first 32 T tick after it, or the next one (the pulse's
    // 20 us rise to 305 mV passes the 20 mV floor within 1.4 us of its arrival).
    let arrival_t = (t0 - t1) as f64 + 600.0 / SOUND_MM_PER_T;
    let first_tick = (arrival_t / 32.0).floor() as u16 + 1;
    let expected_mm = (600.0 + (t0 - t1) as f64 * SOUND_MM_PER_T) / 2.0;
    println!("lead {} T: pulse at {expected_mm:.1} mm, tick {first_tick}, latched {c1}", t0 - t1);
    assert!(
        c1 == first_tick || c1 == first_tick + 1,
        "robot 1 latched count {c1} ({:.1} mm), the pulse arrives at {expected_mm:.1} mm (tick {first_tick})",
        c1 as f64 * 0.686
    );
}

/// Painted wall's specular amplitude factor `R e^(-g/2)`: R = sqrt(1 - 0.05), g = (2 k 30 um)^2.
const PAINTED_SPECULAR: f64 = 0.973_738;

/// The piston's one-way pattern `2 J1(ka sin phi) / (ka sin phi)`, `ka` from the -6 dB
/// pulse-echo width (`2 J1(x)/x = 1/sqrt 2` at x = 1.61634), J1 by its series.
fn piston(phi_rad: f64, beam_width_deg: f64) -> f64 {
    let ka = 1.61634 / (beam_width_deg / 2.0).to_radians().sin();
    let x = ka * phi_rad.sin();
    let (mut term, q) = (x / 2.0, -(x * x) / 4.0);
    let mut j1 = term;
    for m in 1..14 {
        term *= q / (m as f64 * (m + 1) as f64);
        j1 += term;
    }
    2.0 * j1 / x
}

#[test]
fn a_dwarfs_right_pair_hears_its_left_pairs_wall_echo() {
    // A Dwarf at the origin facing +x, a painted flat wall 300 mm ahead of its pairs (x = 400).
    // Its left pair (100, 35) looks 25 degrees left, its right pair (100, -35) 25 degrees
    // right, both with 50 degree beams, both pinging at one T-state. The left transmitter's
    // echo reaches the right receiver by the image source: the receiver mirrored in the wall
    // is (700, -35), so the path is sqrt(600^2 + 70^2) = 604.07 mm, read as 302.035 mm. The
    // specular point (400, 0) is 25 + atan(35/300) = 31.654 degrees off both axes:
    // amplitude D(31.654)^2 * 0.97374 * 1000 / 604.07 * 10^(-1.3 * 0.60407 / 20) = 0.48555.
    let w = World::new(
        vec![Arena {
            shape: ArenaShape::Rect {
                centre: DVec2::new(-1600.0, 0.0),
                size_mm: DVec2::new(4000.0, 4000.0),
            },
            wall_height_mm: 120.0,
        }],
        vec![],
    );
    let a = 25f64.to_radians();
    let t0 = 200_000;
    let left = Ping {
        robot: 0,
        set: SonarSet::FrontLeft,
        t0,
        origin: DVec2::new(100.0, 35.0),
        axis_rad: a,
        beam_width_deg: 50.0,
    };
    let right = Listener {
        robot: 0,
        set: SonarSet::FrontRight,
        origin: DVec2::new(100.0, -35.0),
        axis_rad: -a,
        beam_width_deg: 50.0,
        t_listen: t0,
    };
    let p = SonarParams::default();
    let mut out = Vec::new();
    add_heard(&w, None, &[left], &right, &p, &mut out);
    let path_mm = (600.0f64.powi(2) + 70.0f64.powi(2)).sqrt();
    let off = a + (35.0f64 / 300.0).atan();
    let amp = piston(off, 50.0).powi(2) * PAINTED_SPECULAR * 1000.0 / path_mm
        * 10f64.powf(-1.3 * path_mm / 1000.0 / 20.0);
    assert!((amp - 0.48555).abs() < 1e-4, "hand value {amp}");
    let e = out
        .iter()
        .find(|e| (e.range_mm - path_mm / 2.0).abs() < 0.3)
        .unwrap_or_else(|| panic!("no echo at {:.3} mm: {out:?}", path_mm / 2.0));
    assert!((e.amplitude / amp - 1.0).abs() < 0.02, "{e:?} against {amp}");
    // Nothing louder comes before it (the wall's diffuse return is 30 dB down).
    assert!(out.iter().all(|o| o.range_mm >= e.range_mm || o.amplitude < 0.1 * amp), "{out:?}");
    // Its own ping is not heard this way (that is the pair's own profile), and a ping of
    // the left pair that started 1 ms (8,000 T, 343 mm of path) before the right pair's
    // is read 171.5 mm nearer.
    out.clear();
    let own = Ping { set: SonarSet::FrontRight, origin: right.origin, axis_rad: -a, ..left };
    add_heard(&w, None, &[own], &right, &p, &mut out);
    assert!(out.is_empty(), "{out:?}");
    add_heard(&w, None, &[Ping { t0: t0 - 8_000, ..left }], &right, &p, &mut out);
    let early = out.iter().find(|o| (o.range_mm - (path_mm - 343.0) / 2.0).abs() < 0.3);
    assert!(early.is_some(), "{out:?}");
}

/// Two learning robots side by side, 200 mm apart, facing a painted wall 500 mm ahead of
/// their forward sets, each running `roms/ping_once.asm`: (counts, ping starts).
fn learners_side_by_side(mode_a: u8, mode_b: u8) -> ([u16; 2], [u64; 2]) {
    use robo80_emu::scenario::Scenario;
    use robo80_emu::sim::{Sim, SimOptions};
    let rom = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/roms/ping_once.asm");
    let toml = format!(
        "seed = 9\nduration_s = 1.0\n[[arena]]\nshape = \"rect\"\nx_mm = -1400.0\ny_mm = 0.0\nsize_x_mm = 4000.0\nsize_y_mm = 4000.0\n\
         [[robot]]\nkind = \"learning\"\nrom = {rom:?}\nmode = {mode_a}\nir_channel = 0\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = 0.0\narena = 0\n\
         [[robot]]\nkind = \"learning\"\nrom = {rom:?}\nmode = {mode_b}\nir_channel = 1\nx_mm = 0.0\ny_mm = 200.0\nheading_deg = 0.0\narena = 0\n"
    );
    let sc = Scenario::parse(&toml, "side.toml").unwrap();
    let mut sim = Sim::new(&sc, SimOptions::default()).unwrap();
    let mut t0 = [None, None];
    while sim.now < robo80_emu::time::Tstates::from_ms(30) {
        sim.step_quantum();
        for p in &sim.pings {
            t0[p.robot].get_or_insert(p.t0);
        }
    }
    let count = |r: usize| {
        assert_eq!(sim.robots[r].read_u16("pinged").map(|v| v & 0xFF), Some(1), "robot {r}");
        sim.robots[r].read_u16("count").unwrap()
    };
    ([count(0), count(1)], [t0[0].unwrap(), t0[1].unwrap()])
}

#[test]
fn a_learning_robot_hears_its_neighbours_wall_echo_through_the_cpu() {
    // Robot 0 (A) pings at once, robot 1 (B), 200 mm to its left, about 1 ms later. A's
    // transmitter (100, 0), B's receiver (100, 200), the wall at x = 600: B's image in the
    // wall is (1100, 200), so A's wall echo reaches B over |A -> wall| + |wall -> B| =
    // sqrt(1000^2 + 200^2) = 1019.80 mm, off the wall at (600, 100), 11.31 degrees off both
    // axes (D^2 = 0.8034, 132 mV). B's timer started dt later, so it reads
    // (1019.80 - c dt) / 2, about 338.5 mm: before its own wall echo at 500 mm.
    let ([ca, cb], [ta, tb]) = learners_side_by_side(0, 1);
    let dt = tb - ta;
    assert!((7_500..8_500).contains(&dt), "the delay loop: {dt} T");
    let path_mm = (1000.0f64.powi(2) + 200.0f64.powi(2)).sqrt();
    let expected_mm = (path_mm - dt as f64 * SOUND_MM_PER_T) / 2.0;
    // The first 32 T tick after the echo's arrival, or the next (its 20 us rise to 132 mV
    // passes the 20 mV floor within 3.4 us); one tick either way for the ray fan's
    // interpolation of the path (under 0.5 mm).
    let arrival_t = path_mm / SOUND_MM_PER_T - dt as f64;
    let first_tick = (arrival_t / 32.0).floor() as u16 + 1;
    println!("dt {dt} T: A's wall echo at {expected_mm:.1} mm (tick {first_tick}); B latched {cb}, A {ca}");
    assert!(
        (first_tick - 1..=first_tick + 1).contains(&cb),
        "B latched count {cb} ({:.1} mm), A's wall echo is at {expected_mm:.1} mm (tick {first_tick})",
        cb as f64 * 0.686
    );
    // A hears its own wall echo first (B's ping's echo reaches it at (1019.8 + c dt) / 2,
    // 681 mm): 500 mm, count 730 as for a lone wall (peripherals/tests/sonar.rs).
    assert!((729..=731).contains(&ca), "A latched {ca} ({:.1} mm)", ca as f64 * 0.686);
}

/// `bistatic::sealed_apart` lets `crosstalk::add_heard` leave out the bistatic trace of a
/// ping between two robots in separate arenas. It must only say so where the full trace
/// finds nothing: robots at random poses in the paper's two ellipses (200 mm apart) and, as
/// a control, in the same ellipse, where the trace does find echoes (so a `sealed_apart` that
/// said yes there would fail here: checked by dropping its same-arena test).
#[test]
fn sealed_apart_only_where_the_full_bistatic_trace_hears_nothing() {
    use rand_core::{RngCore, SeedableRng};
    use robo80_emu::world::bistatic::{add_bistatic, sealed_apart, Placed};
    use robo80_emu::world::sonar::WorldScene;
    use robo80_emu::world::{Chassis, Obstacle, Pose, Target};
    let mut rng = rand_pcg::Pcg32::seed_from_u64(14);
    let mut unit = move || (rng.next_u32() as f64) / (u32::MAX as f64);
    let p = SonarParams::default();
    let (mut sealed, mut open_heard) = (0, 0);
    for case in 0..400 {
        let mut w = World::paper_arenas();
        let same = case % 4 == 3;
        let centre = |k: usize| if k == 0 || same { -1000.0 } else { 1000.0 };
        for k in 0..2 {
            // Anywhere in the ellipse, some of them with the transducer at the wall.
            let (r, th) = (unit().sqrt() * 0.9, unit() * std::f64::consts::TAU);
            let pose = Pose::new(
                centre(k) + r * 800.0 * th.cos(),
                r * 560.0 * th.sin(),
                unit() * std::f64::consts::TAU,
            );
            w.add_robot(Chassis::LEARNING, pose, if same { 0 } else { k });
        }
        let place = |k: usize, angle_deg: f64| {
            let pose = w.robots[k].pose;
            let (s, c) = pose.heading_rad.sin_cos();
            Placed {
                origin: pose.position() + DVec2::new(100.0 * c, 100.0 * s),
                axis_rad: pose.heading_rad + angle_deg.to_radians(),
                beam_width_deg: 40.0,
            }
        };
        let (a, b) = (place(0, 0.0), place(1, 45.0 * (case % 3) as f64 - 45.0));
        // The ping started from 3 ms before the listener's to 1 ms after (8,000 T a ms).
        let lead_mm = (unit() * 4.0 - 3.0) * 8_000.0 * SOUND_MM_PER_T;
        let tx = WorldScene { world: &w, exclude: Some(0), grid: None };
        let rx = WorldScene { world: &w, exclude: Some(1), grid: None };
        let mut out = Vec::new();
        add_bistatic(&tx, &rx, Some(Target::Robot(1)), &a, &b, lead_mm, &p, &mut out);
        if sealed_apart(&w, 0, a.origin, 1, b.origin) {
            sealed += 1;
            assert!(out.is_empty(), "case {case}: sealed apart, yet heard {out:?}");
        } else if same && !out.is_empty() {
            open_heard += 1;
        }
        // A bridge between the two arenas (an obstacle reaching into both) or both robots in
        // one arena: never sealed.
        w.obstacles.push(Obstacle::Cylinder {
            centre: DVec2::ZERO,
            radius_mm: 150.0,
            height_mm: 120.0,
        });
        assert!(!sealed_apart(&w, 0, a.origin, 1, b.origin), "case {case}: bridged");
    }
    // Hand count: 300 cases in two arenas, all but those with a transducer within 1 mm of
    // its wall (none by construction: at most 0.9 of the way out) are sealed.
    assert_eq!(sealed, 300, "sealed cases");
    assert!(open_heard > 20, "same-arena cases that heard something: {open_heard}");
}

/// Several listeners sharing one `FanMemo` (each ping's rays cast once, as a Dwarf's two
/// pairs share them in one quantum) hear exactly what each hears with a memo of its own: two
/// Dwarfs at random poses among the avoid set-up's poles, each pair listening to the other
/// Dwarf's two pings and its own other pair's, in both orders, pings from 3 ms before to 1 ms
/// after the listener's own.
#[test]
fn listeners_sharing_a_fan_memo_hear_what_each_hears_alone() {
    use rand_core::{RngCore, SeedableRng};
    use robo80_emu::testing::AVOID_POLES;
    use robo80_emu::world::crosstalk::{add_heard_sharing, FanMemo};
    use robo80_emu::world::{Chassis, Obstacle, Pose};
    let mut rng = rand_pcg::Pcg32::seed_from_u64(25);
    let mut unit = move || (rng.next_u32() as f64) / (u32::MAX as f64);
    let p = SonarParams::default();
    let mut heard = 0;
    for case in 0..200 {
        let mut w = World::new(
            vec![Arena {
                shape: ArenaShape::Ellipse {
                    centre: DVec2::ZERO,
                    semi_x_mm: 900.0,
                    semi_y_mm: 650.0,
                },
                wall_height_mm: 120.0,
            }],
            AVOID_POLES
                .iter()
                .map(|&(x, y)| Obstacle::Cylinder {
                    centre: DVec2::new(x, y),
                    radius_mm: 40.0,
                    height_mm: 120.0,
                })
                .collect(),
        );
        for _ in 0..2 {
            let (r, th) = (unit().sqrt() * 0.8, unit() * std::f64::consts::TAU);
            let pose = Pose::new(
                r * 800.0 * th.cos(),
                r * 550.0 * th.sin(),
                unit() * std::f64::consts::TAU,
            );
            w.add_robot(Chassis::DWARF, pose, 0);
        }
        // Each Dwarf's pairs: 100 mm ahead of the axle, 35 mm either side, 25 degrees out.
        let pair = |k: usize, side: f64| {
            let pose = w.robots[k].pose;
            let at = pose.to_world(DVec2::new(100.0, 35.0 * side));
            (at, pose.heading_rad + side * 25f64.to_radians())
        };
        let t0 = 1_000_000u64;
        let lead_t = ((unit() * 4.0 - 3.0) * 8_000.0) as i64;
        let mut pings = Vec::new();
        for k in 0..2 {
            for (set, side) in [(SonarSet::FrontLeft, 1.0), (SonarSet::FrontRight, -1.0)] {
                let (origin, axis_rad) = pair(k, side);
                let t = if k == 1 { (t0 as i64 + lead_t) as u64 } else { t0 };
                pings.push(Ping { robot: k, set, t0: t, origin, axis_rad, beam_width_deg: 50.0 });
            }
        }
        let listeners: Vec<Listener> = pings[..2]
            .iter()
            .map(|q| Listener {
                robot: 0,
                set: q.set,
                origin: q.origin,
                axis_rad: q.axis_rad,
                beam_width_deg: 50.0,
                t_listen: t0,
            })
            .collect();
        let alone: Vec<Vec<Echo>> = listeners
            .iter()
            .map(|l| {
                let mut out = Vec::new();
                add_heard(&w, None, &pings, l, &p, &mut out);
                out
            })
            .collect();
        for order in [[0, 1], [1, 0]] {
            let mut memo = FanMemo::default();
            for i in order {
                let mut out = Vec::new();
                add_heard_sharing(&mut memo, &w, None, &pings, &listeners[i], &p, &mut out);
                assert_eq!(out, alone[i], "case {case}, listener {i}, order {order:?}");
            }
        }
        heard += alone.iter().filter(|e| !e.is_empty()).count();
    }
    // Not a comparison of empty lists: most listeners hear something.
    assert!(heard > 300, "only {heard} of 400 listeners heard anything");
}
