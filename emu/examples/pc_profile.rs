//! Where a learning robot's robot time goes, by PC: a probe over robot 0 of the default
//! scenario counts each instruction's T-states at its address, and HALT apart.
//! `cargo run --release -p robo80-emu --example pc_profile -- SECONDS` (default 60); read
//! the addresses against `robo80 asm asm-learner/learner.asm -o /tmp/l.bin --listing /tmp/l.lst`. It showed the
//! learner 85 % halted and 13.7 % in `ping_wait` (013Ah-013Eh), the rest under 0.2 %: the
//! reason for `board::spin`.
use robo80_emu::board::LearnerHardware;
use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::trace::probe::{Flow, Probe};
use robo80_emu::trace::BusEvent;
use robo80_emu::z80::Z80;
use robo80_emu::Tstates;

struct Pc {
    t0: u64,
    pc: u16,
    halted: bool,
    by_pc: Vec<u64>,
    steps: Vec<u64>,
    halt_t: u64,
    halt_steps: u64,
}
impl Probe for Pc {
    fn before(&mut self, cpu: &Z80, _hw: &LearnerHardware) -> Flow {
        self.t0 = cpu.t.0;
        self.pc = cpu.regs.pc;
        self.halted = cpu.regs.halted;
        Flow::Go
    }
    fn after(&mut self, cpu: &Z80, _hw: &LearnerHardware, _c: &[BusEvent]) -> Flow {
        let dt = cpu.t.0 - self.t0;
        if self.halted {
            self.halt_t += dt;
            self.halt_steps += 1;
        } else {
            self.by_pc[self.pc as usize] += dt;
            self.steps[self.pc as usize] += 1;
        }
        Flow::Go
    }
}

fn main() {
    let secs: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let mut sim = Sim::new(&Scenario::paper(), SimOptions::default()).unwrap();
    let mut p = Pc {
        t0: 0,
        pc: 0,
        halted: false,
        by_pc: vec![0; 65536],
        steps: vec![0; 65536],
        halt_t: 0,
        halt_steps: 0,
    };
    let until = Tstates((secs * 8e6) as u64);
    sim.run_probed(0, until, &mut p);
    let total: u64 = p.by_pc.iter().sum::<u64>() + p.halt_t;
    println!(
        "total {total} T, halted {} T ({:.1} %) in {} steps",
        p.halt_t,
        100.0 * p.halt_t as f64 / total as f64,
        p.halt_steps
    );
    let mut v: Vec<(usize, u64)> =
        p.by_pc.iter().copied().enumerate().filter(|x| x.1 > 0).collect();
    v.sort_by_key(|x| std::cmp::Reverse(x.1));
    for (pc, t) in v.iter().take(40) {
        println!(
            "{pc:04X} {t:>12} {:5.2} % steps {}",
            100.0 * *t as f64 / total as f64,
            p.steps[*pc]
        );
    }
}
