//! The core race: robo80, iz80 0.5.1 and z80emu 0.11 (NMOS) on the same five programs in one
//! run, interleaved (robo80, iz80, z80emu, robo80, ...), best of `REPS` per core and program,
//! so the machine's noise hits all three alike. Prints million instructions per host second
//! and robo80's ratio to each. robo80 runs in `Z80::run_until`, z80emu in `execute_with_limit`
//! (each core's own loop), iz80 one `execute_instruction` at a time (it has no other).
//!
//! `cargo bench -p z80-bench --bench race` (`-- --reps N` for more rounds). Every program is
//! checked on every core first (same result, same instruction count), so a fast but wrong
//! core does not win. z80emu is LGPL: a dev-dependency of this bench only.
//!
//! Also prints the cost of the self-check (docs/architecture.md, "The Z80 core").

use std::hint::black_box;
use std::time::{Duration, Instant};

use z80_bench::cpubench::{
    check_both, run_iz80, run_robo80, run_robo80_until, Loaded, Run, PROGRAMS,
};
use z80emu::host::TsCounter;
use z80emu::{Cpu, Memory, Z80NMOS};

struct EmuRam(Box<[u8; 0x10000]>);

impl Memory for EmuRam {
    type Timestamp = i32;
    fn read_debug(&self, address: u16) -> u8 {
        self.0[address as usize]
    }
    fn write_mem(&mut self, address: u16, value: u8, _ts: i32) {
        self.0[address as usize] = value;
    }
}

impl z80emu::Io for EmuRam {
    type Timestamp = i32;
    type WrIoBreak = ();
    type RetiBreak = ();
}

fn z80emu_at_0100h() -> Z80NMOS {
    let mut cpu = Z80NMOS::default();
    cpu.reset();
    cpu.set_pc(0x100);
    cpu
}

/// Runs `p` to its HALT on z80emu one `execute_next` at a time, counting instructions as the
/// others do (z80emu returns after each DD/FD prefix byte: not counted).
fn count_z80emu(p: &Loaded) -> (Run, Box<[u8; 0x10000]>) {
    let mut ram = EmuRam(p.mem.clone());
    let mut cpu = z80emu_at_0100h();
    let mut tsc = TsCounter::<i32>::default();
    let mut instructions = 0;
    while !cpu.is_halt() {
        let _ = cpu.execute_next(&mut ram, &mut tsc, None::<fn(z80emu::CpuDebug)>);
        instructions += !cpu.is_after_prefix() as u64;
    }
    (Run { instructions, tstates: tsc.0 .0 as u64 }, ram.0)
}

/// Runs `p` to its HALT on z80emu with its own fast loop (`execute_with_limit`, which stops at
/// HALT); the instruction count is `count_z80emu`'s.
fn run_z80emu(p: &Loaded) -> (Run, Box<[u8; 0x10000]>) {
    let mut ram = EmuRam(p.mem.clone());
    let mut cpu = z80emu_at_0100h();
    let mut tsc = TsCounter::<i32>::default();
    let _ = cpu.execute_with_limit(&mut ram, &mut tsc, i32::MAX);
    assert!(cpu.is_halt());
    (Run { instructions: 0, tstates: tsc.0 .0 as u64 }, ram.0)
}

/// Times one run of `p` on `run`, `depth` stack frames down (see [`at_depth`]).
fn best(
    p: &Loaded,
    run: impl Fn(&Loaded) -> (Run, Box<[u8; 0x10000]>),
    depth: u32,
    best: &mut Duration,
) {
    let elapsed = at_depth(depth, &mut || {
        let start = Instant::now();
        black_box(run(black_box(p)));
        start.elapsed()
    });
    *best = (*best).min(elapsed);
}

/// Calls `f` `depth` frames of 64 bytes or more deeper into the stack. Each round runs the
/// cores at another stack depth, so the host addresses of a core's state (on the stack) and
/// of the emulated memory (on the heap) meet at other offsets modulo 4 KiB: where a store to
/// emulated memory and a later load of core state share their low 12 address bits, the host
/// CPU stalls the load (4K aliasing). On this machine's Zen CPU that halved the sieve's speed
/// on some layouts (bimodal from one process to the next); best of several depths takes every
/// core at a layout that does not alias, the same way for all three.
#[inline(never)]
fn at_depth(depth: u32, f: &mut dyn FnMut() -> Duration) -> Duration {
    if depth == 0 {
        return f();
    }
    let pad = black_box([depth as u8; 64]);
    let d = at_depth(depth - 1, f);
    black_box(&pad);
    d
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let reps = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(5u32);
    println!(
        "core race, best of {reps} interleaved runs (Mi/s: million instructions per host second)"
    );
    println!(
        "{:<8} {:>10} | {:>8} {:>8} {:>8} | {:>10} {:>10}",
        "program", "instr", "robo80", "iz80", "z80emu", "vs iz80", "vs z80emu"
    );
    let (mut total_n, mut totals) = (0u64, [Duration::ZERO; 3]);
    let mut logs = [0f64; 2];
    for prog in &PROGRAMS {
        let p = prog.load().unwrap_or_else(|e| panic!("{e}"));
        let n = check_both(&p).unwrap_or_else(|e| panic!("{e}"));
        let (emu, emu_mem) = count_z80emu(&p);
        p.check(&emu_mem).unwrap_or_else(|e| panic!("z80emu: {e}"));
        assert_eq!(emu.instructions, n, "{}: z80emu counts other instructions", prog.name);
        let (fast, fast_mem) = run_z80emu(&p);
        assert!(fast_mem == emu_mem && fast.tstates == emu.tstates, "{}: z80emu loops", prog.name);
        // robo80 and z80emu each in their own run loop; the counts come from the checked runs.
        let (ours, our_mem) = run_robo80(&p);
        let until = ours.tstates;
        let (fast, fast_mem) = run_robo80_until(&p, until);
        assert!(fast_mem == our_mem && fast.tstates == until, "{}: run_until", prog.name);
        let mut t = [Duration::MAX; 3];
        for rep in 0..reps.max(1) {
            let depth = rep % 64;
            best(&p, |p| run_robo80_until(p, until), depth, &mut t[0]);
            best(&p, run_iz80, depth, &mut t[1]);
            best(&p, run_z80emu, depth, &mut t[2]);
        }
        let mips = t.map(|d| n as f64 / d.as_secs_f64() / 1e6);
        println!(
            "{:<8} {:>10} | {:>8.1} {:>8.1} {:>8.1} | {:>9.2}x {:>9.2}x",
            prog.name,
            n,
            mips[0],
            mips[1],
            mips[2],
            mips[0] / mips[1],
            mips[0] / mips[2]
        );
        total_n += n;
        for k in 0..3 {
            totals[k] += t[k];
        }
        logs[0] += (mips[0] / mips[1]).ln();
        logs[1] += (mips[0] / mips[2]).ln();
    }
    let mips = totals.map(|d| total_n as f64 / d.as_secs_f64() / 1e6);
    println!(
        "{:<8} {:>10} | {:>8.1} {:>8.1} {:>8.1} | {:>9.2}x {:>9.2}x",
        "all",
        total_n,
        mips[0],
        mips[1],
        mips[2],
        mips[0] / mips[1],
        mips[0] / mips[2]
    );
    let k = PROGRAMS.len() as f64;
    println!(
        "{:<8} {:>10} | {:>26} | {:>9.2}x {:>9.2}x",
        "geomean",
        "",
        "",
        (logs[0] / k).exp(),
        (logs[1] / k).exp()
    );

    // The self-check's cost, as `robo80 run` paid it before every run.
    let mut t = Duration::MAX;
    for _ in 0..1000 {
        let start = Instant::now();
        let report = black_box(z80_bench::selfcheck::run()).expect("self-check runs");
        t = t.min(start.elapsed());
        assert!(report.passed());
    }
    println!("self-check: {:.1} us per run (best of 1000)", t.as_secs_f64() * 1e6);
}
