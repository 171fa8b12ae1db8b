//! The Seven Dwarf modes doing what `asm-learner/dwarfs/paper.dwarf` says, ten minutes of
//! robot time each, in the paper's ellipse (0.9 x 0.65 m semi-axes, painted wall).

use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::testing::{
    avoid_coverage, ellipse_wall_gap_mm, laps_round_origin, run_counting_contact, AVOID_POLES,
};
use robo80_emu::time::Tstates;
use robo80_rom::eeprom;

const ELLIPSE: &str = "[[arena]]\nshape = \"ellipse\"\nx_mm = 0.0\ny_mm = 0.0\nsemi_x_mm = 900.0\nsemi_y_mm = 650.0\n";

fn dwarf(mode: u8, x: f64, y: f64, heading: f64) -> String {
    format!("[[robot]]\nkind = \"dwarf\"\nrom = \"builtin:paper\"\nmode = {mode}\nx_mm = {x:?}\ny_mm = {y:?}\nheading_deg = {heading:?}\narena = 0\n")
}

fn run(toml: &str, seconds: u64) -> Sim {
    run_touching(toml, seconds).0
}

/// [`run`], and the share of its quanta that ended with robot 0 in contact (within 1 mm of
/// something it touched): sliding along a wall is one contact begun but all this time.
fn run_touching(toml: &str, seconds: u64) -> (Sim, f64) {
    let sc = Scenario::parse(toml, "dwarf_modes.toml").unwrap();
    let mut sim = Sim::new(&sc, SimOptions::default()).unwrap();
    let share = run_counting_contact(&mut sim, Tstates::from_ms(seconds * 1000), 0);
    (sim, share)
}

/// `f` of every seed in `seeds`, each on a thread of its own (the runs are independent, and
/// one after another the slowest test here was the suite's long pole), in seed order.
fn per_seed<T: Send>(
    seeds: std::ops::RangeInclusive<u64>,
    f: impl Fn(u64) -> T + Sync,
) -> Vec<(u64, T)> {
    std::thread::scope(|scope| {
        let runs: Vec<_> = seeds
            .map(|seed| {
                (
                    seed,
                    scope.spawn({
                        let f = &f;
                        move || f(seed)
                    }),
                )
            })
            .collect();
        runs.into_iter().map(|(seed, h)| (seed, h.join().expect("a seed's run panicked"))).collect()
    })
}

/// The body centre's track of robot `r` (from the 100 ms pose log).
fn track(sim: &Sim, r: usize) -> Vec<(f64, f64)> {
    sim.poses.iter().filter(|p| p.robot == r).map(|p| (p.x_mm, p.y_mm)).collect()
}

#[test]
fn every_mode_is_defined_and_named() {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../asm-learner/dwarfs/paper.dwarf"
    ))
    .unwrap();
    let t = eeprom::build_table("paper.dwarf", &src).unwrap();
    let modes: Vec<u8> = t.modes.iter().map(|m| m.0).collect();
    assert_eq!(modes, (0..16).collect::<Vec<u8>>(), "{:?}", t.modes);
    // Mode 15 stops both motors for every sensor state; every other mode moves in some state.
    assert!(t.image[0xF0..].iter().all(|&b| b == 0));
    for m in 0..15 {
        let block = &t.image[m * 16..m * 16 + 16];
        assert!(block.iter().any(|&b| b != 0), "mode {m} never moves");
    }
}

/// Where the wall modes keep the robot's centre (mm from the wall), and for how much of the
/// time at least: paper.dwarf's "about 150-220 mm" is the left pair's range, the pair stands
/// 100 mm ahead of the axle and 35 mm in from the centre line, and the zig-zag swings the
/// nose; fixed before the runs below were judged on it.
const WALL_BAND_MM: std::ops::RangeInclusive<f64> = 150.0..=300.0;
const WALL_BAND_SHARE: f64 = 0.8;

#[test]
fn wall_modes_follow_the_wall_around_the_whole_ellipse() {
    // Measured (release, seed 3, 600 s). The zig-zag tables (2026-12-25: curve in until the
    // pair hears the wall at 150-219 mm, then turn away on the spot), designed on seeds 4-7:
    //   painted wall: mode 2 150.9 laps clockwise, mode 3 147.3 anticlockwise, mean radius
    //   0.63, never in contact, the centre 150-300 mm from the wall 99.6 and 99.9 % of the
    //   time; rough wall: 163.6 and 159.0 laps, 99.5 and 99.8 %, the same otherwise.
    // The first tables (straight on when nothing is heard, curve away only below 150 mm), on
    // the painted wall: 136.2 and 137.1 laps, mean radius 0.90, in contact 99.9 % of the
    // time: alongside the wall the pairs (25 degrees out) meet it about 65 degrees off its
    // normal and hear nothing, so the table reads "nothing in range" and drives on, blind.
    // Curving in when nothing was heard (F5 F7 / F7 F5), still waiting until below 150 mm to
    // turn away: 114.0 and 114.3 laps, still 99.9 %. On the rough wall those tables went
    // round at mean radius 0.76 without contact (its diffuse echo reaches the pairs at a
    // slant). So now: laps, clear of the wall (in contact at most 3 % of the time, as the labs
    // ask) and at the following distance, on both walls.
    for material in ["painted", "rough"] {
        let arena = ELLIPSE.replace(
            "semi_y_mm = 650.0\n",
            &format!("semi_y_mm = 650.0\nmaterial = \"{material}\"\n"),
        );
        for (mode, sign) in [(2u8, -1.0), (3u8, 1.0)] {
            let toml =
                format!("seed = 3\nduration_s = 600.0\n{arena}{}", dwarf(mode, 0.0, 0.0, 90.0));
            let (sim, touching) = run_touching(&toml, 600);
            let t = track(&sim, 0);
            let laps = laps_round_origin(&t);
            // Near the wall: the centre's mean elliptical radius (1 on the wall).
            let rho: f64 = t
                .iter()
                .map(|(x, y)| ((x / 900.0).powi(2) + (y / 650.0).powi(2)).sqrt())
                .sum::<f64>()
                / t.len() as f64;
            let in_band = t
                .iter()
                .filter(|(x, y)| WALL_BAND_MM.contains(&ellipse_wall_gap_mm(*x, *y, 900.0, 650.0)))
                .count() as f64
                / t.len() as f64;
            println!(
                "mode {mode}, {material} wall, 600 s: {laps:.1} laps, mean radius {rho:.2} of the wall's, in contact {:.1} % of the time, centre 150-300 mm from the wall {:.1} % of it",
                100.0 * touching,
                100.0 * in_band
            );
            // Wall on the left (mode 2) goes round clockwise, on the right anticlockwise;
            // at least one whole lap in ten minutes, keeping to the outer part of the arena.
            assert!(sign * laps >= 1.0, "mode {mode}, {material}: {laps} laps");
            assert!(rho > 0.6, "mode {mode}, {material}: {rho}");
            assert!(touching <= 0.03, "mode {mode} scrapes the {material} wall: {touching}");
            assert!(
                in_band >= WALL_BAND_SHARE,
                "mode {mode}, {material}: centre 150-300 mm from the wall only {in_band} of the time"
            );
        }
    }
}

/// Follow mode behind a leader in `leader_mode`, ten minutes on each of seeds 11-18: prints
/// each seed's share of the 100 ms pose samples with the centres within 600 mm, and returns
/// (the share pooled over all seeds, the same pooled for two wanderers by chance).
///
/// Following range: the pairs see 500 mm from the nose, which stands 100 mm ahead of the
/// centre, and the leader's body reaches about 65 mm from its centre: centres within 600 mm
/// leave the leader inside that range. "Most of the time" (issue 8): more than half of the
/// samples. Chance: how often two robots that do not follow are that close in this arena, the
/// leader's first five minutes against its own last five (a wanderer paired with an
/// independent one, at the same speed in the same arena).
fn follow_runs(leader_mode: u8) -> (f64, f64) {
    let mut pooled = (0usize, 0usize);
    let mut chance = (0usize, 0usize);
    let near = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1) < 600.0;
    let runs = per_seed(AVOID_SEEDS, |seed| {
        // The follower (mode 1) starts 350 mm behind the leader.
        let toml = format!(
            "seed = {seed}\nduration_s = 600.0\n{ELLIPSE}{}{}",
            dwarf(leader_mode, 100.0, 0.0, 0.0),
            dwarf(1, -250.0, 0.0, 0.0)
        );
        let sim = run(&toml, 600);
        let (leader, follower) = (track(&sim, 0), track(&sim, 1));
        let n = leader.len().min(follower.len());
        let within = (0..n).filter(|&i| near(leader[i], follower[i])).count();
        let half = n / 2;
        let by_chance = (0..half).filter(|&i| near(leader[i], leader[i + half])).count();
        let s = sim.summary();
        let metres = (s.robots[0].distance_mm / 1000.0, s.robots[1].distance_mm / 1000.0);
        ((within, n), (by_chance, half), metres)
    });
    for (seed, ((within, n), (by_chance, half), (led_m, fol_m))) in runs {
        let share = within as f64 / n as f64;
        pooled = (pooled.0 + within, pooled.1 + n);
        chance = (chance.0 + by_chance, chance.1 + half);
        println!(
            "follow a mode-{leader_mode} leader, seed {seed}, 600 s: within 600 mm {:.1} % of the time; leader {led_m:.0} m, follower {fol_m:.0} m: bar {}",
            100.0 * share,
            if share > FOLLOW_BAR { "met" } else { "not met" }
        );
        // The leader really moves (a follower next to a parked Dwarf proves nothing)...
        assert!(led_m > 100.0, "seed {seed}: leader drove {led_m} m");
        // ...and the follower keeps up with it, moving itself.
        assert!(fol_m > 30.0, "seed {seed}: follower drove {fol_m} m");
    }
    let share = pooled.0 as f64 / pooled.1 as f64;
    let chance = chance.0 as f64 / chance.1 as f64;
    println!(
        "follow a mode-{leader_mode} leader, seeds 11-18 pooled: within 600 mm {:.1} % of the time (two wanderers by chance: {:.1} %): bar {}",
        100.0 * share,
        100.0 * chance,
        if share > FOLLOW_BAR { "met" } else { "not met" }
    );
    (share, chance)
}

#[test]
fn follow_mode_keeps_within_following_range_of_a_moving_dwarf() {
    // Leader: mode 0 (avoid), wandering the ellipse.
    //
    // With the avoid table of 2026-12-25 as the leader (it no longer slides round the wall):
    // seeds 11-18 34.2/41.7/78.1/44.3/78.2/73.0/76.0/62.7 %, pooled 61.0 % against 34.6 % by
    // chance; followers 329-393 m, leaders 388-424 m: the bar is met pooled, by 6 points
    // over the margin, where the leader that scraped round the wall gave 79.0 % (below): a
    // convoy along the wall was the easy case. What follows is about that first leader.
    //
    // Seeds (decided 2026-12-22 before these runs were made): each seed draws both Dwarfs'
    // clocks (phase and crystal), which decide how often the follower hears the leader's
    // pulse; so follow is judged on the same eight seeds as avoid (11-18), each printed with
    // its verdict, and on all their samples pooled.
    //   The first follow table (stop and face at 150-289 mm, back straight off below 150, spin
    // when alone) held station on the wall, the nearest object most of the time in this arena:
    // seeds 11-18 within 600 mm 53.3/53.4/47.6/50.5/47.0/49.7/47.9/45.0 %, pooled 49.3 %,
    // against 47.4 % by chance (release, 004a5b9). The table now in paper.dwarf was chosen on
    // seeds 1-8 (three tables, figures in paper.dwarf), then run once on these: seeds 11-18
    // 26.2/95.4/76.7/79.4/96.5/80.2/89.5/66.2 %, pooled 76.3 % against 38.0 % by chance;
    // followers 355-410 m, leaders 409-439 m (release). Seed 11 misses the bar: the follower
    // drove 394 m but mostly along the wall, away from the leader. How they follow (robo80
    // run on seeds 11, 12, 15 with this set-up, poses.csv): a convoy round the wall, both
    // centres beyond 0.85 of the wall's elliptical radius 71-96 % of the time, the leader
    // touching the wall 840-1,428 times in ten minutes (sliding and bouncing along it), the
    // follower 5-46 contacts in all.
    //   With each body's own velocity and kinetic tyre friction (docs/hardware.md, "Equal
    // grip"): 28.1/91.1/88.3/78.2/96.7/81.2/91.3/77.2 %, pooled 79.0 % against 31.7 % by
    // chance; followers 358-409 m, leaders 409-437 m. The first table under equal grip: pooled
    // 41.7 % against 46.2 %.
    let (share, chance) = follow_runs(0);
    // "Most of the time", over all eight seeds' samples.
    assert!(share > FOLLOW_BAR, "follow within range {share} of the time, not most of it");
    // Following is more than being in the same small arena: well above what two robots that
    // ignore each other reach (the leader against itself five minutes later).
    assert!(share > chance + FOLLOW_MARGIN, "follow {share} is not clearly above chance {chance}");
}

/// "Most of the time" (issue 8): more than half of the pose samples.
const FOLLOW_BAR: f64 = 0.5;
/// How far above chance following must be: a fifth of all samples. Set after the runs above
/// (the table clears it by 18 points, the first one fell short of it by 18): chance itself
/// moves between 35 and 48 % pooled over eight seeds with the follower's table, so a follower
/// a few points above it may be a wanderer sharing the arena.
const FOLLOW_MARGIN: f64 = 0.2;

/// The avoid bar (issue 8 item 5), fixed before the runs it judges: ten minutes among three
/// 80 mm poles and a second mode-0 Dwarf, on each of seeds 11-18 (11-13 measured before, 14-18
/// added unseen), robot 0 must
/// - keep moving: at least 300 m (the figure);
/// - make few contacts: at most 10 per 100 m driven. Why this many: the arena is 1.8 m long,
///   so 100 m is at least 55 crossings, each ending at the wall, a pole or the other Dwarf;
///   10 contacts are fewer than one in five of those meetings (the rest avoided). Contacts are
///   counted as the world counts them, once per contact that the robot's own wheels carried
///   it into (docs/hardware.md, "Robots pushing robots");
/// - visit most of the arena: at least half of the reachable 100 mm cells ([`avoid_coverage`]);
/// - (added 2026-12-22, after the runs below, making the bar stricter, never looser) not slide
///   along things: in contact at most 3 % of the time, as labs 3 and 6 ask. Counting contacts
///   begun misses a robot that meets the wall at a grazing angle and scrapes along it: such a
///   wall is silent to the pairs (a mirror at 40 kHz), so the table keeps driving full ahead.
const AVOID_SEEDS: std::ops::RangeInclusive<u64> = 11..=18;

/// The avoid test's set-up on `seed`: two mode-0 Dwarfs among [`AVOID_POLES`], 600 s.
fn avoid_setup(seed: u64) -> String {
    let mut obstacles = String::new();
    for (x, y) in AVOID_POLES {
        obstacles += &format!(
            "[[obstacle]]\nshape = \"cylinder\"\nx_mm = {x:?}\ny_mm = {y:?}\nradius_mm = 40.0\n"
        );
    }
    format!(
        "seed = {seed}\nduration_s = 600.0\n{ELLIPSE}{obstacles}{}{}",
        dwarf(0, 0.0, 0.0, 0.0),
        dwarf(0, -500.0, -300.0, 90.0)
    )
}

/// `emu/scenarios/dwarfs-avoid-poles.toml` (for `robo80 run` and the `dwarf_contacts`
/// example) is this test's set-up on its first seed.
#[test]
fn the_avoid_scenario_file_is_the_tests_setup() {
    let mut file =
        Scenario::parse(include_str!("../scenarios/dwarfs-avoid-poles.toml"), "dwarf_modes.toml")
            .unwrap();
    let mut setup =
        Scenario::parse(&avoid_setup(*AVOID_SEEDS.start()), "dwarf_modes.toml").unwrap();
    // The same robots, on other lines of their files (the file has comments).
    for r in file.robots.iter_mut().chain(setup.robots.iter_mut()) {
        r.line = 0;
    }
    assert_eq!(file, setup);
}
const AVOID_MIN_M: f64 = 300.0;
const AVOID_MAX_CONTACTS_PER_100_M: f64 = 10.0;
const AVOID_MIN_COVERAGE: f64 = 0.5;
const AVOID_MAX_TIME_IN_CONTACT: f64 = 0.03;

#[test]
fn avoid_mode_among_three_poles_and_a_second_dwarf() {
    // Measured (release), robot 0, seeds 11-18, the table of 2026-12-25 (ahead bearing gently
    // right when nothing is near, slow and straight at 150-289 mm, turn right on the spot
    // below 150; designed on seeds 1-8, then judged here once): m, contacts (wall/pole/other
    // Dwarf), % of cells, % of the time in contact:
    //   309 (2/3/11) 84 0.6, 327 (0/5/24) 83 0.7, 338 (0/0/23) 83 0.7, 356 (0/0/19) 79 0.6,
    //   334 (2/0/11) 77 0.4, 343 (1/1/13) 80 0.3, 340 (0/0/5) 69 0.1, 318 (0/0/5) 80 0.1;
    //   per 100 m 5.2/8.9/6.8/5.3/3.9/4.4/1.5/1.6: the bar is met on every seed. Most
    //   contacts left are with the other Dwarf (a moving body the same reflex steers
    //   round). The distance is the nearest to its bar (309 m against 300): slowing to F4
    //   whenever something is at 150-289 mm costs speed in a 1.8 m arena where something
    //   often is.
    // The first table (straight on at full speed when nothing is near, veer away at 150-289
    // mm, the same turn below 150), kept here for the record: with equal grip 452/118/93,
    // 566/11/63, 510/99/93, 501/120/95, 570/21/75, 555/18/81, 433/162/94, 535/11/87 (m,
    // contacts, % of cells), per 100 m 26.1/1.9/19.4/23.9/3.7/3.2/37.4/2.1, in contact
    // 30.5/97.3/62.2/55.5/95.0/91.5/21.2/88.8 % of the time: met on no seed. The seeds with
    // few contacts begun slid along the wall nearly all the time: the turn on the spot ends
    // heading into the wall at the angle where it goes silent, and full ahead meets it again
    // at a grazing angle (paper.dwarf, mode 0). Before that, on the way to today's world
    // (each line one change of the model, the first table):
    //   near robots hearing each other within a quantum (1e68de5) on the clocks: seed 11
    //     448/87/93 (19.4 per 100 m; 4 wall, 53 pole, 30 other Dwarf);
    //   each Dwarf on its own clock (phase uniform over a cycle, crystal within +/-30 ppm):
    //     394/139/95, 566/11/63, 504/74/93, 527/56/92, 566/24/80, 567/2/55, 472/98/93,
    //     476/79/92;
    //   in lockstep (every Dwarf pinging at c x 25 ms from T = 0, before the clock model):
    //     221/10/61, 221/2/49, 561/93/74, 220/3/48, 217/1/42, 558/156/41, 210/1/20, 555/67/56:
    //     the two Dwarfs heard each other's pulses as phantoms at half their separation and
    //     circled each other.
    // Tables tried on the way to today's (seeds 1-8 unless said; `dwarf_avoid` example): on
    // the first table's lines, R3 R7 below 80 mm, R5 R5 below 150 mm, a slower spin F3 R3,
    // turning away from the side, turning only below 80 mm with veers from 80 mm, a hard
    // veer F7 R1, harder and earlier veers F7 F1, a faster spin F7 R7, a slower cruise F6 F6,
    // lab 6's drift right when nothing is within 430 mm (almost no wall contacts, 91-140
    // pole contacts a seed); then (2026-12-25, 300 s) a right drift only when nothing is
    // heard, with veers (F7 F6: 33-60 contacts per 100 m, nearly all poles and the other
    // Dwarf; F7 F5 the same), slowing instead of veering (F4 F4 at 150-289: bar met on 6 of
    // 8 seeds; at 150-219 only 5; F3 F3 1, too slow and looping; F5 F5 5), turning away from
    // the nearer side below 150 (0: it dithers), spins F6 R6 or F4 R4 (4 and 1), and the
    // drift also at 290 mm and beyond (today's: 7 of 8, then 7 of 8 in 600 s; the tighter
    // F7 F5 there 2 of 8, more pole contacts). The one seed of 1-8 it misses in 600 s
    // (seed 8: 19 wall contacts, in contact 4.4 %) is a corner between the pole at
    // (350, 250) and the wall, where the wall curves in faster than the drift.
    let runs = per_seed(AVOID_SEEDS, |seed| {
        let (sim, touching) = run_touching(&avoid_setup(seed), 600);
        let s = sim.summary();
        let r = &s.robots[0];
        let m = r.distance_mm / 1000.0;
        let per_100_m = r.collisions as f64 / (m / 100.0).max(1e-9);
        let cov = avoid_coverage(&track(&sim, 0));
        let hits = |what: &str| {
            sim.events
                .iter()
                .filter(|e| e.robot == 0 && e.what.starts_with(&format!("collision {what}")))
                .count()
        };
        let bar = m >= AVOID_MIN_M
            && per_100_m <= AVOID_MAX_CONTACTS_PER_100_M
            && cov >= AVOID_MIN_COVERAGE
            && touching <= AVOID_MAX_TIME_IN_CONTACT;
        let report = format!(
            "  seed {seed} robot 0 contacts: {} wall, {} pole, {} the other Dwarf\n\
             avoid among poles, seed {seed}: {m:.0} m, {} contacts ({per_100_m:.1} per 100 m; in contact {:.1} % of the time), {:.0} % of cells: bar {}; the other Dwarf {:.0} m, {} contacts",
            hits("wall"),
            hits("obstacle"),
            hits("robot"),
            r.collisions,
            100.0 * touching,
            100.0 * cov,
            if bar { "met" } else { "not met" },
            s.robots[1].distance_mm / 1000.0,
            s.robots[1].collisions
        );
        (report, bar)
    });
    let mut missed = Vec::new();
    for (seed, (report, bar)) in runs {
        println!("{report}");
        if !bar {
            missed.push(seed);
        }
    }
    assert!(missed.is_empty(), "the avoid bar is missed on seeds {missed:?}");
}
