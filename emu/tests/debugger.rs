//! The debugger engine: hand-checked stops, and peeks and stops that leave the run exactly as
//! a plain run.

use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::trace::debugger::Debugger;
use robo80_emu::Tstates;

#[test]
fn peeks_breaks_and_steps_do_not_change_the_run() {
    let scenario = Scenario::paper();
    let mut dbg = Debugger::new(&scenario, 0).unwrap();
    for cmd in [
        "step 3",
        "regs",
        "dev",
        "break main",
        "c",
        "dis",
        "mem 8000h 256",
        "dev",
        "break int",
        "watch mem w tick",
        "c",
        "c",
        "c",
        "dev ir",
        "regs",
        "delete 1",
        "t 12345",
        "world",
    ] {
        dbg.command(cmd).unwrap_or_else(|e| panic!("{cmd}: {e}"));
    }
    // To a quantum boundary (the world then stands at the same time as the robot's part).
    let end = Tstates::from_ms(600);
    dbg.breaks.clear();
    let out = dbg.command("until 600ms").unwrap();
    assert!(out.starts_with("stopped (time) at T="), "{out}");
    let mut plain = Sim::new(&scenario, SimOptions::default()).unwrap();
    plain.run_until(end, |_| {});
    assert_eq!(dbg.sim.now, plain.now);
    assert!(
        robo80_emu::snapshot::to_bytes(&dbg.sim) == robo80_emu::snapshot::to_bytes(&plain),
        "the debugged run ends in another state than the plain run"
    );
}

#[test]
fn stops_land_where_the_rom_and_the_timer_say() {
    let scenario = Scenario::paper();
    let mut dbg = Debugger::new(&scenario, 0).unwrap();
    // DI (4 T) + LD SP,nn (10) + LD HL,nn (10): the fourth instruction starts at T 24.
    let out = dbg.command("step 3").unwrap();
    assert!(out.starts_with("stopped (step) at T=24\n"), "{out}");
    assert!(out.contains(" 0007 "), "{out}");
    // A breakpoint on `main` stops before its first instruction.
    dbg.command("break main").unwrap();
    let out = dbg.command("c").unwrap();
    let main = dbg.symbols.value("main").unwrap();
    assert!(out.contains(&format!(" {main:04X} main ")), "{out}");
    // The first interrupt: IM 2 through the vector table to the timer's handler.
    dbg.command("delete 1").unwrap();
    dbg.command("break int").unwrap();
    let out = dbg.command("c").unwrap();
    assert!(out.contains("interrupt break 2") && out.contains("INTA"), "{out}");
    let isr = dbg.symbols.value("timer_isr").unwrap();
    let regs = dbg.command("regs").unwrap();
    assert!(regs.contains(&format!("PC={isr:04X} timer_isr")), "{regs}");
    assert!(regs.contains("IFF1=0"), "{regs}");
    // A watchpoint on a RAM variable stops after the write, with the value written.
    dbg.command("delete 2").unwrap();
    dbg.command("watch mem w tick 1").unwrap();
    let out = dbg.command("c").unwrap();
    let tick = dbg.symbols.value("tick").unwrap();
    assert!(out.contains(&format!("MWR  {tick:04X}h = 01h")), "{out}");
    assert_eq!(dbg.command("mem tick 1").unwrap().split_whitespace().nth(2), Some("01"));
    // Bad input is an error, not a panic.
    assert!(dbg.command("break nonesuch").unwrap_err().contains("nonesuch"));
    assert!(dbg.command("frobnicate").is_err());
    assert!(dbg.command("watch port q 30h").is_err());
}
