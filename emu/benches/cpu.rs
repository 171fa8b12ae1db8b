//! robo80's Z80 core against iz80 0.5.1 on the same programs: instructions per second,
//! emulated MHz and the ratio.
//!
//! `cargo bench -p robo80-emu --bench cpu` runs criterion (per program, `robo80` and `iz80`,
//! throughput in instructions) and then prints a plain table with the ratio.
//! `cargo bench -p robo80-emu --bench cpu -- --ratio` prints only the table.

use std::time::{Duration, Instant};

use criterion::{black_box, Criterion, Throughput};

#[path = "cpu/programs.rs"]
mod programs;
use programs::{check_both, run_iz80, run_robo80, Program, Run, PROGRAMS};

fn criterion_benches(c: &mut Criterion) {
    for p in &PROGRAMS {
        let instructions = check_both(p).unwrap_or_else(|e| panic!("{e}"));
        let mut group = c.benchmark_group(p.name);
        group.throughput(Throughput::Elements(instructions));
        group.bench_function("robo80", |b| b.iter(|| black_box(run_robo80(black_box(p)).0)));
        group.bench_function("iz80", |b| b.iter(|| black_box(run_iz80(black_box(p)).0)));
        group.finish();
    }
}

/// The fastest of `reps` runs, and what the run did.
fn fastest(
    p: &Program,
    reps: u32,
    run: fn(&Program) -> (Run, Box<[u8; 0x10000]>),
) -> (Run, Duration) {
    let mut best = Duration::MAX;
    let mut what = None;
    for _ in 0..reps {
        let start = Instant::now();
        let (r, _) = black_box(run(black_box(p)));
        best = best.min(start.elapsed());
        what = Some(r);
    }
    (what.expect("reps > 0"), best)
}

fn ratio_table() {
    const REPS: u32 = 20;
    println!();
    println!("Z80 cores, fastest of {REPS} runs per program (Minstr/s: million instructions per host second; MHz: T-states per host microsecond, each core by its own clock)");
    println!(
        "{:<8} {:>10} | {:>13} {:>10} | {:>13} {:>10} | {:>6}",
        "program", "instr", "robo80 Mi/s", "robo80 MHz", "iz80 Mi/s", "iz80 MHz", "ratio"
    );
    let (mut our_total, mut their_total, mut instr_total) = (0.0, 0.0, 0u64);
    for p in &PROGRAMS {
        let instructions = check_both(p).unwrap_or_else(|e| panic!("{e}"));
        let (ours, our_time) = fastest(p, REPS, run_robo80);
        let (theirs, their_time) = fastest(p, REPS, run_iz80);
        let rate = |n: u64, d: Duration| n as f64 / d.as_secs_f64() / 1e6;
        let (our_ips, their_ips) = (rate(instructions, our_time), rate(instructions, their_time));
        println!(
            "{:<8} {:>10} | {:>13.1} {:>10.1} | {:>13.1} {:>10.1} | {:>5.2}x",
            p.name,
            instructions,
            our_ips,
            rate(ours.tstates, our_time),
            their_ips,
            rate(theirs.tstates, their_time),
            our_ips / their_ips
        );
        our_total += our_time.as_secs_f64();
        their_total += their_time.as_secs_f64();
        instr_total += instructions;
    }
    let (ours, theirs) =
        (instr_total as f64 / our_total / 1e6, instr_total as f64 / their_total / 1e6);
    println!(
        "{:<8} {:>10} | {:>13.1} {:>10} | {:>13.1} {:>10} | {:>5.2}x",
        "all",
        instr_total,
        ours,
        "",
        theirs,
        "",
        ours / theirs
    );
}

fn main() {
    let ratio_only = std::env::args().any(|a| a == "--ratio");
    if !ratio_only {
        let mut c = Criterion::default().configure_from_args();
        criterion_benches(&mut c);
        c.final_summary();
    }
    ratio_table();
}
