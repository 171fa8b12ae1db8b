//! A probe watches without disturbing: a simulation run under a probe (stopping and resuming
//! mid-quantum, writing a full trace) ends in exactly the state of a plain run.

use robo80_emu::board::LearnerHardware;
use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::trace::probe::{Flow, Probe, Stopped};
use robo80_emu::trace::symbols::SymbolMap;
use robo80_emu::trace::tracer::{TraceOptions, Tracer};
use robo80_emu::trace::BusEvent;
use robo80_emu::{Tstates, Z80};

/// Stops after every `every` steps.
struct Every {
    every: u64,
    steps: u64,
}

impl Probe for Every {
    fn after(&mut self, _: &Z80, _: &LearnerHardware, _: &[BusEvent]) -> Flow {
        self.steps += 1;
        if self.steps % self.every == 0 {
            Flow::Stop
        } else {
            Flow::Go
        }
    }
}

/// The whole state, as a snapshot holds it.
fn state(sim: &Sim) -> Vec<u8> {
    robo80_emu::snapshot::to_bytes(sim)
}

#[test]
fn a_probed_run_stopping_every_777_steps_ends_where_a_plain_run_does() {
    let scenario = Scenario::paper();
    let until = Tstates::from_ms(400);
    let mut plain = Sim::new(&scenario, SimOptions::default()).unwrap();
    plain.run_until(until, |_| {});
    let mut probed = Sim::new(&scenario, SimOptions::default()).unwrap();
    let mut probe = Every { every: 777, steps: 0 };
    let mut stops = 0;
    while probed.run_probed(1, until, &mut probe) == Stopped::Probe {
        stops += 1;
    }
    assert!(stops > 10, "only {stops} stops");
    assert_eq!(probed.now, plain.now);
    assert_eq!(state(&probed), state(&plain));
}

#[test]
fn a_full_trace_does_not_change_the_run() {
    let scenario = Scenario::paper();
    let until = Tstates::from_ms(250);
    let mut plain = Sim::new(&scenario, SimOptions::default()).unwrap();
    plain.run_until(until, |_| {});
    let mut traced = Sim::new(&scenario, SimOptions::default()).unwrap();
    let symbols = SymbolMap::for_robot(&scenario, &traced, 0).expect("the builtin's symbols");
    let opts = TraceOptions { memory: true, fetches: true, ..TraceOptions::default() };
    let mut tracer = Tracer::new(opts, &symbols, Vec::new());
    // Stop at an odd time inside a quantum, then carry on.
    assert_eq!(traced.run_probed(0, Tstates(123_457), &mut tracer), Stopped::Time);
    assert_eq!(traced.run_probed(0, until, &mut tracer), Stopped::Time);
    let text = String::from_utf8(tracer.finish().unwrap()).unwrap();
    assert!(text.lines().count() > 10_000);
    assert_eq!(state(&traced), state(&plain));
}
