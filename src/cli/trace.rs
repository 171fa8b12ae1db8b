//! `robo80 trace ROM`: run one learning robot's ROM on the board and show what crossed the
//! bus, each access with the T-state of its strobe; optionally a VCD waveform of the port
//! accesses and the IR transmitter for GTKWave and friends.
//!
//! The robot stands still in front of fixed walls (`--walls FWD,LEFT,RIGHT` in mm, or open
//! space), so a firmware engineer sees exactly what the ROM does with known sensor inputs.
//!
//! `robo80 trace --scenario FILE --robot N` (or no ROM and no scenario: the paper's set-up)
//! traces one robot of a whole simulation instead: instructions, bus cycles and interrupts
//! (`robo80_emu::trace::tracer`), filtered by PC or symbol range, memory range, port and time
//! window, to stdout or `--out FILE`.

use robo80_emu::board::{FixedEchoes, LearnerConfig, LearningRobot};
use robo80_emu::scenario::{RobotKind, Scenario};
use robo80_emu::sim::QUANTUM_T;
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::trace::symbols::SymbolMap;
use robo80_emu::trace::tracer::{TraceOptions, Tracer};
use robo80_emu::trace::vcd::{write_vcd, write_vcd_scopes, Signal};
use robo80_emu::trace::wave::WaveRecorder;
use robo80_emu::trace::{BusTrace, TraceFilter};
use robo80_emu::{Cycle, Tstates};
use robo80_peripherals::sonar::EchoProfile;
use std::path::PathBuf;
use std::process::ExitCode;

use super::report::say;

#[derive(Debug, clap::Args)]
pub struct TraceArgs {
    /// The ROM: a binary image, or Z80 source (`.asm`) assembled first. Without it, a robot
    /// of `--scenario` (default: the paper's set-up) is traced.
    #[arg(conflicts_with = "scenario")]
    pub rom: Option<PathBuf>,
    /// Trace a robot of this scenario (TOML) as it runs in its world.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Which robot of the scenario (0 = the first).
    #[arg(long, default_value_t = 0)]
    pub robot: usize,
    /// Scenario traces: what to show, from `instructions`, `io`, `mem`, `fetch`, `int`, `all`,
    /// `none` (e.g. only a --vcd).
    #[arg(long, value_delimiter = ',', default_value = "instructions,io,int")]
    pub show: Vec<String>,
    /// Scenario traces: instruction lines only for PCs in this range (`LO-HI`, `LO..HI`, or a
    /// label: the routine it names), addresses in hex (`1234h`, `0x1234`), decimal or symbols.
    #[arg(long)]
    pub pc: Option<String>,
    /// Scenario traces: memory cycles only in this address range (as `--pc`).
    #[arg(long)]
    pub addr: Option<String>,
    /// Scenario traces: I/O cycles only on these ports (e.g. `20h,21h`).
    #[arg(long, value_delimiter = ',')]
    pub port: Option<Vec<String>>,
    /// Scenario traces: lines from this time on (T-states, or with a unit: `5ms`, `2s`, `40us`).
    #[arg(long)]
    pub from: Option<String>,
    /// Scenario traces: lines before this time, and the run ends there (default: `--ms`).
    #[arg(long)]
    pub to: Option<String>,
    /// Seed for every random stream (scenario traces; default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Scenario traces: write the trace to this file instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Robot time to run, whole milliseconds (1 to 600000).
    #[arg(long, default_value_t = 100, allow_negative_numbers = true, value_parser = super::args::trace_ms)]
    pub ms: u64,
    /// Every machine cycle (opcode fetches, memory), not only I/O and interrupt acknowledges.
    #[arg(long)]
    pub all: bool,
    /// The most events to keep.
    #[arg(long, default_value_t = 100_000)]
    pub limit: usize,
    /// Mode-select switches, 0 to 15.
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u8).range(0..16))]
    pub switches: u8,
    /// Walls in front of the forward, front-left and front-right sonar sets, mm (e.g.
    /// `300,500,150`); none: open space.
    #[arg(long, value_delimiter = ',')]
    pub walls: Option<Vec<f64>>,
    /// Also write a VCD waveform: for a ROM, the port accesses and the IR transmit line; for a
    /// scenario robot, its electronics (PWM, H-bridges, sonar, UART, /INT, motor currents,
    /// wheel speeds, threshold) and every robot's pose (see `robo80_emu::trace::wave`).
    #[arg(long, value_name = "FILE")]
    pub vcd: Option<PathBuf>,
    /// Overwrite an existing VCD or --out file.
    #[arg(long)]
    pub force: bool,
}

fn load_rom(path: &std::path::Path) -> Result<Vec<u8>, String> {
    // The same rules as a scenario's `rom`: source assembled, images checked for plausibility.
    robo80_emu::romfile::load(path, robo80_emu::firmware::BuiltinKind::Rom)
        .map(|(image, _)| image)
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn trace(args: &TraceArgs) -> Result<(), String> {
    let Some(rom) = &args.rom else { return trace_scenario(args) };
    if let Some(vcd) = &args.vcd {
        if vcd.is_dir() {
            return Err(format!(
                "--vcd {}: is a folder; name a file in it, e.g. {}",
                vcd.display(),
                vcd.join("trace.vcd").display()
            ));
        }
        if vcd.exists() && !args.force {
            return Err(format!("{} exists; pass --force to overwrite it", vcd.display()));
        }
    }
    let image = load_rom(rom)?;
    let cfg = LearnerConfig { switches: args.switches, ..LearnerConfig::default() };
    let mut robot =
        LearningRobot::new(&image, cfg).map_err(|e| format!("{}: {e}", rom.display()))?;
    let filter = if args.all { TraceFilter::All } else { TraceFilter::Io };
    robot.hw.trace = Some(BusTrace::new(filter, args.limit));
    let mut env = FixedEchoes::default();
    if let Some(w) = &args.walls {
        if w.len() != 3 {
            return Err(format!(
                "--walls takes three distances FWD,LEFT,RIGHT in mm, not {}",
                w.len()
            ));
        }
        for (k, mm) in w.iter().enumerate().take(3) {
            if !(mm.is_finite() && *mm > 0.0) {
                return Err(format!("--walls: {mm} is not a distance in mm"));
            }
            env.0[k] = EchoProfile::wall(*mm);
        }
    }
    robot.run_until(Tstates::from_ms(args.ms), &mut env);
    let trace = robot.hw.trace.take().unwrap_or_else(|| BusTrace::new(filter, 0));
    say(&trace.to_text());
    let ir_bits = robot.hw.ir.take_tx_bits();
    say(&format!(
        "{} events, {} T-states, PC = {:04X}h{}, {} IR bits sent, {} writes to ROM\n",
        trace.events.len(),
        robot.cpu.t.0,
        robot.cpu.regs.pc,
        if robot.cpu.regs.halted { " (in HALT)" } else { "" },
        ir_bits.len(),
        robot.hw.rom_writes
    ));
    if let Some(path) = &args.vcd {
        let mut port = Signal::new("port", 8);
        let mut data = Signal::new("data", 8);
        let mut rd = Signal::new("iorq_rd", 1);
        let mut wr = Signal::new("iorq_wr", 1);
        let mut inta = Signal::new("int_ack", 1);
        // The strobes are defined (inactive) from #0, not only from their first access.
        for s in [&mut rd, &mut wr, &mut inta] {
            s.set(0, 0);
        }
        for e in &trace.events {
            let strobe = match e.cycle {
                Cycle::IoRead => &mut rd,
                Cycle::IoWrite => &mut wr,
                Cycle::IntAck => &mut inta,
                _ => continue,
            };
            port.set(e.t.0, (e.addr & 0xFF) as u64);
            data.set(e.t.0, e.value as u64);
            strobe.set(e.t.0, 1);
            strobe.set(e.t.0 + 1, 0);
        }
        let mut ir = Signal::new("ir_tx", 1);
        ir.set(0, 1);
        for b in &ir_bits {
            ir.set(b.t.0, b.bit as u64);
        }
        let text = write_vcd("learning_robot", &[port, data, rd, wr, inta, ir]);
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        say(&format!("waveform in {}\n", path.display()));
    }
    Ok(())
}

/// A time as the user writes it: T-states, or a number with `s`, `ms`, `us` or `ns`.
pub fn parse_time(text: &str) -> Result<Tstates, String> {
    let t = text.trim();
    let (num, scale_t) = [("ms", 8_000.0), ("us", 8.0), ("ns", 0.008), ("s", 8_000_000.0)]
        .iter()
        .find_map(|&(unit, f)| t.strip_suffix(unit).map(|n| (n, f)))
        .unwrap_or((t, 1.0));
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a time (T-states, or e.g. 5ms, 2s, 40us)"))?;
    let t_states = v * scale_t;
    if !(t_states.is_finite() && (0.0..=1e16).contains(&t_states)) {
        return Err(format!("`{text}` is out of range"));
    }
    Ok(Tstates(t_states.round() as u64))
}

/// The scenario (the paper's when none is given) with the seed override.
pub fn load_scenario(path: Option<&PathBuf>, seed: Option<u64>) -> Result<Scenario, String> {
    let mut scenario = match path {
        None => Scenario::paper(),
        Some(p) => Scenario::from_file(p).map_err(|e| e.to_string())?,
    };
    if let Some(s) = seed {
        scenario.seed = s;
    }
    Ok(scenario)
}

/// Checks `robot` names a learning robot of `sim`.
pub fn check_robot(sim: &Sim, robot: usize, scenario: &Scenario) -> Result<(), String> {
    match sim.robots.get(robot) {
        None => Err(format!(
            "{}: there is no robot {robot} (the scenario has {}, numbered from 0)",
            scenario.name,
            sim.robots.len()
        )),
        Some(r) if r.kind != RobotKind::Learning => Err(format!(
            "{}: robot {robot} is a Seven Dwarf: it has no CPU to trace",
            scenario.name
        )),
        Some(_) => Ok(()),
    }
}

fn trace_options(args: &TraceArgs, symbols: &SymbolMap) -> Result<TraceOptions, String> {
    let mut o = TraceOptions {
        instructions: false,
        fetches: false,
        memory: false,
        io: false,
        interrupts: false,
        ..TraceOptions::default()
    };
    for item in &args.show {
        match item.trim() {
            "instructions" | "instr" | "i" => o.instructions = true,
            "io" => o.io = true,
            "mem" | "memory" => o.memory = true,
            "fetch" => o.fetches = true,
            "int" | "interrupts" => o.interrupts = true,
            "none" => {}
            "all" => {
                o.instructions = true;
                o.io = true;
                o.memory = true;
                o.fetches = true;
                o.interrupts = true;
            }
            other => {
                return Err(format!(
                "--show: unknown `{other}`; pick from instructions, io, mem, fetch, int, all, none"
            ))
            }
        }
    }
    o.pc = args
        .pc
        .as_deref()
        .map(|r| symbols.parse_range(r))
        .transpose()
        .map_err(|e| format!("--pc: {e}"))?;
    o.addr = args
        .addr
        .as_deref()
        .map(|r| symbols.parse_range(r))
        .transpose()
        .map_err(|e| format!("--addr: {e}"))?;
    if let Some(ports) = &args.port {
        let mut list = Vec::new();
        for p in ports {
            let v = robo80_emu::trace::symbols::parse_number(p)
                .filter(|v| (0..=0xFF).contains(v))
                .ok_or_else(|| format!("--port: `{p}` is not a port number 0..FFh"))?;
            list.push(v as u8);
        }
        o.ports = Some(list);
    }
    if let Some(f) = &args.from {
        o.from_t = parse_time(f).map_err(|e| format!("--from: {e}"))?.0;
    }
    o.to_t = match &args.to {
        Some(t) => parse_time(t).map_err(|e| format!("--to: {e}"))?.0,
        None => Tstates::from_ms(args.ms).0,
    };
    if o.to_t <= o.from_t {
        return Err("the time window is empty (--to must be after --from)".into());
    }
    o.max_lines = args.limit as u64;
    Ok(o)
}

fn trace_scenario(args: &TraceArgs) -> Result<(), String> {
    if args.walls.is_some() || args.all || args.switches != 0 {
        return Err("--walls, --all and --switches are for a ROM on the bench; a scenario sets the world and the mode".into());
    }
    if let Some(out) = &args.out {
        if out.exists() && !args.force {
            return Err(format!("{} exists; pass --force to overwrite it", out.display()));
        }
    }
    let scenario = load_scenario(args.scenario.as_ref(), args.seed)?;
    let mut sim = Sim::new(&scenario, SimOptions::default())
        .map_err(|e| format!("{}: {e}", scenario.name))?;
    check_robot(&sim, args.robot, &scenario)?;
    let symbols = SymbolMap::for_robot(&scenario, &sim, args.robot)?;
    let opts = trace_options(args, &symbols)?;
    let until = Tstates(opts.to_t);
    let sink: Box<dyn std::io::Write> = match &args.out {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(|e| format!("{}: {e}", p.display()))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    if let Some(vcd) = &args.vcd {
        if vcd.exists() && !args.force {
            return Err(format!("{} exists; pass --force to overwrite it", vcd.display()));
        }
    }
    let (from_t, to_t) = (opts.from_t, opts.to_t);
    let mut tracer = Tracer::new(opts, &symbols, sink);
    let mut waves = WaveRecorder::new(args.robot, sim.robots.len(), from_t, to_t, 800);
    if let Some(path) = &args.vcd {
        // Quantum by quantum, so the recorder sees every robot's pose.
        loop {
            let target = Tstates((sim.now.0 + QUANTUM_T).min(until.0));
            sim.run_probed(args.robot, target, &mut (&mut tracer, &mut waves));
            waves.sample_world(&sim);
            if target >= until {
                break;
            }
        }
        let text = write_vcd_scopes(Some("robo80"), &waves.scopes(&sim));
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    } else {
        sim.run_probed(args.robot, until, &mut tracer);
    }
    let (lines, suppressed) = (tracer.lines, tracer.suppressed);
    let mut sink = match tracer.finish() {
        Ok(s) => s,
        // A closed pipe (`| head`) is not an error.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
        Err(e) => return Err(format!("writing the trace: {e}")),
    };
    let note = format!(
        "{lines} lines{}, robot {} to T-state {}\n",
        if suppressed > 0 { format!(" ({suppressed} more over --limit)") } else { String::new() },
        args.robot,
        sim.robot_time(args.robot).map_or(0, |t| t.0),
    );
    match &args.out {
        Some(p) => {
            drop(sink);
            say(&format!("{note}trace in {}\n", p.display()));
            if let Some(v) = &args.vcd {
                say(&format!("waveform in {}\n", v.display()));
            }
        }
        None => {
            let mut note = note;
            if let Some(v) = &args.vcd {
                note.push_str(&format!("waveform in {}\n", v.display()));
            }
            let _ = sink.write_all(note.as_bytes()).and_then(|()| sink.flush());
        }
    }
    Ok(())
}

pub fn run(args: TraceArgs) -> ExitCode {
    match trace(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("robo80 trace: {e}");
            ExitCode::FAILURE
        }
    }
}
