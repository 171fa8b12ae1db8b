//! The replay page's data against the simulation it records: poses, sonar, motors, tables and
//! fitness at every frame equal what independent runs of the same scenario show at that time
//! (a plain run, a probed run watching every instruction, the experiment module's run).

use robo80_emu::board::LearnerHardware;
use robo80_emu::experiment::fitness::read_tables;
use robo80_emu::experiment::{run as experiment_run, Protocol};
use robo80_emu::scenario::{RobotSpec, Scenario, ScenarioBuilder};
use robo80_emu::sim::{Machine, Sim, SimOptions};
use robo80_emu::trace::html::{replay_html, replay_json};
use robo80_emu::trace::probe::{Flow, Probe};
use robo80_emu::trace::replay::{
    quantize, Latch, Motor, Replay, ReplayError, ReplayRecorder, FRAME_PERIOD_T, MAX_FRAMES,
};
use robo80_emu::trace::BusEvent;
use robo80_emu::world::{Arena, DVec2, Pose};
use robo80_emu::{Cycle, Tstates, Z80};
use robo80_peripherals::motor::driver::decode;
use robo80_peripherals::motor::DriveMode;
use robo80_peripherals::sonar::PingRecord;

/// Records `scenario` for `seconds` the way `robo80 run --html` does (observe after every
/// quantum).
fn record(scenario: &Scenario, seconds: u64) -> Replay {
    let mut sim = Sim::new(scenario, SimOptions::default()).unwrap();
    let until = Tstates(seconds * 8_000_000);
    let mut rec = ReplayRecorder::new(&sim, "test", until).unwrap();
    while sim.now < until {
        sim.step_quantum();
        rec.observe(&sim);
    }
    rec.finish()
}

#[test]
fn frames_fall_every_tenth_of_a_second_and_poses_and_tables_equal_a_plain_run() {
    let scenario = Scenario::paper();
    let replay = record(&scenario, 4);
    assert_eq!(replay.frames.len(), 41, "t = 0, 0.1, ..., 4.0 s");
    let mut plain = Sim::new(&scenario, SimOptions::default()).unwrap();
    for (k, frame) in replay.frames.iter().enumerate() {
        assert_eq!(frame.t, k as u64 * FRAME_PERIOD_T);
        plain.run_until(Tstates(frame.t), |_| {});
        assert_eq!(plain.now.0, frame.t);
        for (i, rf) in frame.robots.iter().enumerate() {
            let pose = plain.world.robots[i].pose;
            assert_eq!(rf.x_mm, quantize(pose.x_mm, 10.0), "frame {k} robot {i}");
            assert_eq!(rf.y_mm, quantize(pose.y_mm, 10.0), "frame {k} robot {i}");
            assert_eq!(rf.heading_deg, quantize(pose.heading_wrapped().to_degrees(), 10.0));
            // The table as RAM holds it, read by symbol here without the fitness module.
            let r = &plain.robots[i];
            let ram = r.read_i16_array("prob", 45).unwrap();
            assert_eq!(rf.prob, ram, "frame {k} robot {i}");
            let t = read_tables(r).unwrap();
            assert_eq!(rf.fitness_pct, Some(quantize(t.fitness(), 1000.0)));
        }
    }
    for (i, info) in replay.robots.iter().enumerate() {
        assert_eq!(info.prob_total, Some(i64::from(plain.robots[i].symbol("PROB_TOTAL").unwrap())));
        assert_eq!(info.arena, scenario.robots[i].arena);
    }
    // The robots moved (a replay of statues would pass the checks above too easily).
    let (first, last) = (&replay.frames[0].robots[0], &replay.frames[40].robots[0]);
    assert!((first.x_mm - last.x_mm).hypot(first.y_mm - last.y_mm) > 50.0);
}

/// Every ping robot 0 starts and every motor register write, seen instruction by
/// instruction, each with the T-state its instruction began at.
#[derive(Default)]
struct Log {
    step_t: u64,
    pings: Vec<(u64, PingRecord)>,
    motor_writes: Vec<(u64, u8, u8)>,
}

impl Probe for Log {
    fn before(&mut self, cpu: &Z80, _: &LearnerHardware) -> Flow {
        self.step_t = cpu.t.0;
        Flow::Go
    }
    fn after(&mut self, _: &Z80, hw: &LearnerHardware, cycles: &[BusEvent]) -> Flow {
        if let Some(p) = hw.sonar.active_ping() {
            if self.pings.last().is_none_or(|(_, l)| l.start_t != p.start_t) {
                self.pings.push((self.step_t, p.clone()));
            }
        }
        for e in cycles {
            // The motor driver's LEFT and RIGHT registers (docs/hardware.md).
            if e.cycle == Cycle::IoWrite && (e.addr & 0xFF == 0x30 || e.addr & 0xFF == 0x31) {
                self.motor_writes.push((self.step_t, (e.addr & 0xFF) as u8 - 0x30, e.value));
            }
        }
        Flow::Go
    }
}

#[test]
fn sonar_readings_and_motor_states_equal_what_the_cpu_did() {
    let scenario = Scenario::paper();
    let replay = record(&scenario, 5);
    let mut probed = Sim::new(&scenario, SimOptions::default()).unwrap();
    let mut log = Log::default();
    probed.run_probed(0, Tstates(5 * 8_000_000), &mut log);
    let sets = ["forward", "front-left", "front-right"];
    let names: Vec<&str> = replay.robots[0].sets.iter().map(|s| s.name).collect();
    assert_eq!(names, sets);
    let (mut echoes, mut timeouts) = (0, 0);
    for frame in &replay.frames {
        let rf = &frame.robots[0];
        for (k, set) in robo80_peripherals::sonar::SonarSet::ALL.iter().enumerate() {
            // The latest ping of this set that ended by the frame's time.
            let want = log
                .pings
                .iter()
                .filter(|(_, p)| p.set == *set && p.done_t.0 <= frame.t)
                .max_by_key(|(_, p)| p.start_t)
                .map_or(Latch::None, |(_, p)| {
                    if p.timed_out {
                        Latch::TimeOut
                    } else {
                        // 4 us ticks at 343 m/s, there and back: 0.686 mm a count.
                        Latch::Echo(quantize(p.count as f64 * 0.686, 10.0))
                    }
                });
            match want {
                Latch::Echo(_) => echoes += 1,
                Latch::TimeOut => timeouts += 1,
                Latch::None => {}
            }
            assert_eq!(rf.sonar[k], want, "t {} set {set:?}", frame.t);
        }
        for side in 0..2u8 {
            let want = log
                .motor_writes
                .iter()
                .rfind(|&&(t, s, _)| s == side && t < frame.t)
                .map_or(Motor { mode: 0, level: 0 }, |&(_, _, v)| {
                    let (mode, level) = decode(v);
                    let mode = match mode {
                        DriveMode::Coast => 0,
                        DriveMode::Forward => 1,
                        DriveMode::Reverse => 2,
                        DriveMode::Brake => 3,
                    };
                    Motor { mode, level }
                });
            assert_eq!(rf.motors[side as usize], want, "t {} side {side}", frame.t);
        }
    }
    // Both kinds of reading happen in five seconds of the paper's arena.
    assert!(echoes > 20 && timeouts > 5, "{echoes} echoes, {timeouts} time-outs");
    assert!(log.motor_writes.len() > 10);
}

#[test]
fn fitness_averaged_as_the_experiment_does_equals_the_experiment_module() {
    // The experiment evaluates at 0.2, 0.4, ... s and averages each second; the replay's
    // frames at 10 Hz include those instants.
    let protocol = Protocol { seconds: 3, tests: 1, ..Protocol::paper() };
    let spec = protocol.runs()[1];
    let record_exp = experiment_run::run(&protocol, &spec, || {}).unwrap();
    let replay = record(&spec.scenario(&protocol), 3);
    for (i, robot) in record_exp.robots.iter().enumerate() {
        assert_eq!(robot.fitness_pct.len(), 3);
        for (s, want) in robot.fitness_pct.iter().enumerate() {
            let mean: f64 = (1..=5)
                .map(|e| replay.frames[10 * s + 2 * e].robots[i].fitness_pct.unwrap())
                .sum::<f64>()
                / 5.0;
            // Each frame keeps 0.001 %: the mean is within half of that.
            assert!((mean - want).abs() <= 0.0005 + 1e-9, "robot {i} second {s}: {mean} vs {want}");
        }
    }
}

#[test]
fn a_dwarf_replays_its_pairs_and_nibble_drivers() {
    let dwarf = RobotSpec::dwarf(Pose::from_degrees(0.0, 0.0, 30.0), 0);
    let scenario = ScenarioBuilder::new("one dwarf")
        .seed(7)
        .duration_s(3.0)
        .arena(Arena::paper_ellipse(DVec2::ZERO))
        .robot(dwarf)
        .build()
        .unwrap();
    let replay = record(&scenario, 3);
    assert_eq!(replay.robots[0].kind, "dwarf");
    assert_eq!(replay.robots[0].prob_total, None);
    assert_eq!(replay.robots[0].pwm_steps, 7);
    let mut plain = Sim::new(&scenario, SimOptions::default()).unwrap();
    let mut moving = 0;
    for frame in &replay.frames {
        plain.run_until(Tstates(frame.t), |_| {});
        let Machine::Dwarf(d) = &plain.robots[0].machine else { panic!("not a dwarf") };
        let rf = &frame.robots[0];
        let want: Vec<Latch> = d
            .sonar
            .ranges_mm()
            .iter()
            .map(|r| r.map_or(Latch::TimeOut, |mm| Latch::Echo(quantize(mm, 10.0))))
            .collect();
        assert_eq!(rf.sonar, want);
        let (mode, level) = d.left.channel().mode();
        assert_eq!(rf.motors[0].level, level);
        moving += usize::from(mode == DriveMode::Forward && level > 0);
        assert!(rf.prob.is_empty() && rf.fitness_pct.is_none());
    }
    assert!(moving > 10, "the Dwarf drove forward in {moving} frames");
}

#[test]
fn the_page_carries_the_data_as_json_and_cannot_be_broken_out_of() {
    let mut scenario = Scenario::paper();
    scenario.name = "</script><script>alert(1)</script>".into();
    let mut sim = Sim::new(&scenario, SimOptions::default()).unwrap();
    let until = Tstates(8_000_000);
    let mut rec = ReplayRecorder::new(&sim, &scenario.name, until).unwrap();
    while sim.now < until {
        sim.step_quantum();
        rec.observe(&sim);
    }
    let replay = rec.finish();
    let page = replay_html(&replay);
    // The name is data, not markup: exactly the template's three script elements end.
    assert_eq!(page.matches("</script>").count(), 3);
    let json: serde_json::Value = serde_json::from_str(replay_json(&page).unwrap()).unwrap();
    assert_eq!(json["title"], scenario.name.as_str());
    assert_eq!(json["format"], "robo80-replay-1");
    let frames = json["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 11);
    // A frame row: [t, [[x, y, heading, sonar, motors, prob, fitness], ...]].
    let row = &frames[10][1][1];
    let rf = &replay.frames[10].robots[1];
    assert_eq!(row[0].as_f64(), Some(rf.x_mm));
    assert_eq!(row[5].as_array().unwrap().len(), 45);
    assert_eq!(row[6].as_f64(), rf.fitness_pct);
    assert_eq!(frames[10][0].as_u64(), Some(8_000_000));
    // Pure function of the run: the same run gives the same page.
    let mut again = Sim::new(&scenario, SimOptions::default()).unwrap();
    let mut rec = ReplayRecorder::new(&again, &scenario.name, until).unwrap();
    while again.now < until {
        again.step_quantum();
        rec.observe(&again);
    }
    assert_eq!(replay_html(&rec.finish()), page);
}

#[test]
fn a_replay_longer_than_an_hour_is_refused_before_the_run() {
    let sim = Sim::new(&Scenario::paper(), SimOptions::default()).unwrap();
    let hour = Tstates(3600 * 8_000_000);
    assert!(ReplayRecorder::new(&sim, "ok", hour).is_ok());
    let err = ReplayRecorder::new(&sim, "long", hour + Tstates(FRAME_PERIOD_T)).err().unwrap();
    assert_eq!(err, ReplayError::TooLong { frames: MAX_FRAMES as u64 + 1 });
    assert!(err.to_string().contains("3600 s"), "{err}");
}
