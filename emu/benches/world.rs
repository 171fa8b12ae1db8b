//! World physics costs: one echo profile, one bistatic trace (and two pairs hearing two pings
//! alone or sharing their rays), one kinematics step, one IR link, one loss step.
//! Run: `cargo bench -p robo80-emu --bench world`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use rand_core::SeedableRng;
use rand_pcg::Pcg64;
use robo80_emu::scenario::Scenario;
use robo80_emu::world::crosstalk::{add_heard, add_heard_sharing, FanMemo, Listener, Ping};
use robo80_emu::world::{GilbertElliott, IrParams, SonarParams, Transducer, WheelSpeeds};
use robo80_peripherals::sonar::SonarSet;

fn world(c: &mut Criterion) {
    let mut w = Scenario::paper().world();
    // Off-centre and turned, so rays meet the wall at many angles.
    w.robots[0].pose.x_mm += 300.0;
    w.robots[0].pose.heading_rad = 0.7;
    let sets = Transducer::learning_robot();
    let params = SonarParams::default();
    let mut out = Vec::new();
    c.bench_function("echo_profile (37 rays, paper arena)", |b| {
        b.iter(|| {
            w.echo_profile(0, black_box(&sets[1]), &params, &mut out);
            black_box(out.len())
        })
    });
    // Cross-talk off the world: the front-left set, starting to listen 6.5 ms after the
    // forward set's ping, hears that ping's echoes (a learner's next set and its previous
    // set's far echoes, the bistatic trace each ping costs the default run).
    let pose = w.robots[0].pose;
    let (fwd, left) = (&sets[0], &sets[1]);
    let ping = Ping {
        robot: 0,
        set: SonarSet::Forward,
        t0: 0,
        origin: pose.to_world(fwd.position_mm),
        axis_rad: pose.heading_rad + fwd.angle_rad,
        beam_width_deg: fwd.beam_width_deg,
    };
    let listener = Listener {
        robot: 0,
        set: SonarSet::FrontLeft,
        origin: pose.to_world(left.position_mm),
        axis_rad: pose.heading_rad + left.angle_rad,
        beam_width_deg: left.beam_width_deg,
        t_listen: 52_000,
    };
    c.bench_function("add_heard: next set hears the previous set's ping (paper arena)", |b| {
        b.iter(|| {
            out.clear();
            add_heard(&w, None, [&ping], black_box(&listener), &params, &mut out);
            black_box(out.len())
        })
    });
    // A Dwarf's two pairs hearing the other Dwarf's two pings in one quantum (the avoid
    // set-up): each pair tracing them alone, against both sharing one memo (each ping's rays
    // cast once); side by side, so the ratio is the saving.
    let avoid = Scenario::parse(
        include_str!("../scenarios/dwarfs-avoid-poles.toml"),
        "dwarfs-avoid-poles.toml",
    )
    .expect("the avoid scenario");
    let mut dw = avoid.world();
    dw.robots[1].pose = robo80_emu::world::Pose::new(300.0, 100.0, 3.0);
    let pairs = Transducer::dwarf();
    let at = |r: usize, t: &Transducer| {
        let pose = dw.robots[r].pose;
        (pose.to_world(t.position_mm), pose.heading_rad + t.angle_rad)
    };
    let sets = [SonarSet::FrontLeft, SonarSet::FrontRight];
    let pings: Vec<Ping> = pairs
        .iter()
        .zip(sets)
        .map(|(t, set)| {
            let (origin, axis_rad) = at(1, t);
            Ping { robot: 1, set, t0: 1_000, origin, axis_rad, beam_width_deg: t.beam_width_deg }
        })
        .collect();
    let listeners: Vec<Listener> = pairs
        .iter()
        .zip(sets)
        .map(|(t, set)| {
            let (origin, axis_rad) = at(0, t);
            Listener {
                robot: 0,
                set,
                origin,
                axis_rad,
                beam_width_deg: t.beam_width_deg,
                t_listen: 0,
            }
        })
        .collect();
    c.bench_function("add_heard: two pairs hear two pings, each alone (avoid set-up)", |b| {
        b.iter(|| {
            for l in &listeners {
                out.clear();
                add_heard(&dw, None, &pings, black_box(l), &params, &mut out);
            }
            black_box(out.len())
        })
    });
    c.bench_function("add_heard: two pairs hear two pings, sharing one memo (avoid set-up)", |b| {
        b.iter(|| {
            let mut memo = FanMemo::default();
            for l in &listeners {
                out.clear();
                add_heard_sharing(&mut memo, &dw, None, &pings, black_box(l), &params, &mut out);
            }
            black_box(out.len())
        })
    });
    let ir = IrParams::default();
    c.bench_function("ir_link (paper set-up)", |b| b.iter(|| black_box(w.ir_link(0, 1, &ir))));
    // Free: spinning in place at the arena centre (never touches anything).
    let mut free = Scenario::paper().world();
    c.bench_function("step_robot 1 ms, free (spinning at 1 m/s wheel speed)", |b| {
        b.iter(|| free.step_robot(0, black_box(WheelSpeeds::new(-1000.0, 1000.0)), 0.001))
    });
    // Blocked: pushing against the wall (a contact search every step).
    let mut pushing = Scenario::paper().world();
    for _ in 0..2000 {
        pushing.step_robot(0, WheelSpeeds::new(1000.0, 1000.0), 0.001);
    }
    assert!(pushing.robots[0].in_contact);
    c.bench_function("step_robot 1 ms, blocked (pushing on a wall)", |b| {
        b.iter(|| pushing.step_robot(0, black_box(WheelSpeeds::new(1000.0, 1000.0)), 0.001))
    });
    let mut ge = GilbertElliott::default();
    let mut rng = Pcg64::seed_from_u64(1);
    c.bench_function("gilbert_elliott step", |b| b.iter(|| ge.step(&mut rng, 1e-9)));
}

criterion_group!(benches, world);
criterion_main!(benches);
