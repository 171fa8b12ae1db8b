//! Runs one benchmark program on robo80's core many times, for a profiler:
//! `cargo build -p z80-bench --release --example profile_core`, then
//! `valgrind --tool=callgrind target/release/examples/profile_core sieve 5` (or `perf record`).

use z80_bench::cpubench::{run_robo80, run_robo80_until, PROGRAMS};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("sieve");
    let reps: u32 = args.get(2).and_then(|v| v.parse().ok()).unwrap_or(10);
    let Some(p) = PROGRAMS.iter().find(|p| p.name == name) else {
        eprintln!("no program `{name}`; one of: arith block sieve crc16 fib");
        std::process::exit(2);
    };
    let loaded = p.load().unwrap_or_else(|e| panic!("{e}"));
    // The count and the end from one checked run, then `run_until` as the race runs it.
    let (run, _) = run_robo80(&loaded);
    let mut instructions = 0;
    for _ in 0..reps {
        run_robo80_until(&loaded, run.tstates);
        instructions += run.instructions;
    }
    println!("{name}: {instructions} instructions");
}
