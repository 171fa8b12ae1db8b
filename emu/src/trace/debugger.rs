//! The debugger's engine: one learning robot of a running simulation, driven by text commands
//! (`robo80 debug` reads them from a prompt or a script).
//!
//! Everything the debugger shows is a peek: it reads through shared references, and a device's
//! registers are read from a *clone* of the device at the robot's T-state, so a read that would
//! clear a flag clears it in the clone only. Running is [`Sim::run_probed`], which ends in the
//! same state as a plain run whatever the stops (tested in `emu/tests/probe.rs` and by the
//! debugger's script test). Breakpoints stop before the instruction at a PC, watchpoints and
//! interrupt breaks stop after the instruction (or acknowledge) that did the access.

use super::probe::{Flow, Probe, Stopped};
use super::symbols::SymbolMap;
use super::tracer::{bytes_at, instruction_line, port_name};
use super::BusEvent;
use crate::board::LearnerHardware;
use crate::bus::Cycle;
use crate::scenario::{RobotKind, Scenario};
use crate::sim::{Machine, Sim, SimOptions};
use crate::time::Tstates;
use crate::z80::Z80;
use robo80_peripherals::portmap::{DeviceId, LEARNER_PORTS};
use std::fmt::Write as _;

/// Read, write or either.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    Read,
    Write,
    Any,
}

/// What stops a run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Break {
    /// Before the instruction at this address.
    Pc(u16),
    /// After an instruction that touched memory in `lo..=hi` (the value equal, if given).
    Mem { lo: u16, hi: u16, access: Access, value: Option<u8> },
    /// After an instruction that touched this port (low byte).
    Port { port: u8, access: Access, value: Option<u8> },
    /// After any interrupt acknowledge.
    Interrupt,
    /// At this T-state.
    Time(u64),
}

/// A debugging session on robot `robot` of `sim`.
pub struct Debugger {
    pub sim: Sim,
    pub robot: usize,
    pub symbols: SymbolMap,
    pub breaks: Vec<(usize, Break)>,
    next_id: usize,
    /// A run never goes past this T-state (the scenario's duration).
    pub limit_t: u64,
}

struct Runner<'a> {
    breaks: &'a [(usize, Break)],
    first: bool,
    steps_left: Option<u64>,
    hit: Option<String>,
    pre_halted: bool,
}

fn access_matches(a: Access, cycle: Cycle) -> bool {
    matches!(
        (a, cycle),
        (Access::Any, _)
            | (Access::Read, Cycle::MemRead | Cycle::IoRead)
            | (Access::Write, Cycle::MemWrite | Cycle::IoWrite)
    )
}

impl Probe for Runner<'_> {
    fn before(&mut self, cpu: &Z80, _hw: &LearnerHardware) -> Flow {
        self.pre_halted = cpu.regs.halted;
        let first = std::mem::replace(&mut self.first, false);
        if first || cpu.regs.halted {
            return Flow::Go;
        }
        for (id, b) in self.breaks {
            if *b == Break::Pc(cpu.regs.pc) {
                self.hit = Some(format!("breakpoint {id}"));
                return Flow::Stop;
            }
        }
        Flow::Go
    }

    fn after(&mut self, _cpu: &Z80, _hw: &LearnerHardware, cycles: &[BusEvent]) -> Flow {
        for e in cycles {
            for (id, b) in self.breaks {
                let hit = match *b {
                    Break::Mem { lo, hi, access, value } => {
                        matches!(e.cycle, Cycle::MemRead | Cycle::MemWrite)
                            && (lo..=hi).contains(&e.addr)
                            && access_matches(access, e.cycle)
                            && value.is_none_or(|v| v == e.value)
                    }
                    Break::Port { port, access, value } => {
                        matches!(e.cycle, Cycle::IoRead | Cycle::IoWrite)
                            && e.addr as u8 == port
                            && access_matches(access, e.cycle)
                            && value.is_none_or(|v| v == e.value)
                    }
                    Break::Interrupt => e.cycle == Cycle::IntAck,
                    _ => false,
                };
                if hit {
                    self.hit = Some(format!(
                        "{} {id}: {e}",
                        if *b == Break::Interrupt { "interrupt break" } else { "watchpoint" }
                    ));
                    return Flow::Stop;
                }
            }
        }
        // A step counts if it ran an instruction or took an interrupt (not a NOP cycle of HALT).
        let counts = !self.pre_halted || cycles.iter().any(|e| e.cycle == Cycle::IntAck);
        if let Some(n) = &mut self.steps_left {
            if counts {
                *n = n.saturating_sub(1);
            }
            if *n == 0 {
                self.hit = Some("step".into());
                return Flow::Stop;
            }
        }
        Flow::Go
    }
}

/// Parse `r`, `w`, `rw`.
fn parse_access(s: &str) -> Result<Access, String> {
    match s {
        "r" | "read" => Ok(Access::Read),
        "w" | "write" => Ok(Access::Write),
        "rw" | "any" => Ok(Access::Any),
        _ => Err(format!("`{s}`: say r, w or rw")),
    }
}

const HELP: &str = "\
commands (addresses: 1234h, 0x1234, decimal, symbol, symbol+N; times: T-states or 5ms, 2s, 40us)
  s, step [N]                 run N instructions (default 1)
  t, tstates N                run N T-states
  c, continue                 run to a breakpoint (or the scenario's end)
  until TIME                  run to a time
  b, break ADDR               stop before the instruction at ADDR
  watch mem r|w|rw RANGE [V]  stop after an access to RANGE (LO-HI, LO..HI or a symbol), value V
  watch port r|w|rw PORT [V]  stop after an access to PORT, value V
  break int                   stop after an interrupt acknowledge
  break time TIME             stop at TIME
  breaks                      list breakpoints;  delete N: remove one
  r, regs                     registers (WZ, Q, IFF, IM, R included)
  m, mem ADDR [LEN]           memory (hex and ASCII)
  d, dis [ADDR] [N]           disassembly around PC (or from ADDR)
  dev [DEVICE]                every device's registers by name, as an IN would read them now
  sym NAME                    a symbol's value;  where ADDR: an address by symbol
  world                       every robot's pose and wheel speeds
  help, q, quit";

impl Debugger {
    /// A session on robot `robot` of `scenario`.
    pub fn new(scenario: &Scenario, robot: usize) -> Result<Debugger, String> {
        let sim = Sim::new(scenario, SimOptions::default())
            .map_err(|e| format!("{}: {e}", scenario.name))?;
        match sim.robots.get(robot) {
            None => {
                return Err(format!(
                    "{}: there is no robot {robot} (the scenario has {}, numbered from 0)",
                    scenario.name,
                    sim.robots.len()
                ))
            }
            Some(r) if r.kind != RobotKind::Learning => {
                return Err(format!(
                    "{}: robot {robot} is a Seven Dwarf: no CPU to debug",
                    scenario.name
                ))
            }
            _ => {}
        }
        let symbols = SymbolMap::for_robot(scenario, &sim, robot)?;
        let limit_t = (scenario.duration_s * crate::time::CPU_CLOCK_HZ as f64).round() as u64;
        Ok(Debugger { sim, robot, symbols, breaks: Vec::new(), next_id: 1, limit_t })
    }

    fn machine(&self) -> (&Z80, &LearnerHardware) {
        match &self.sim.robots[self.robot].machine {
            Machine::Learning(m) => (&m.cpu, &m.hw),
            Machine::Dwarf(_) => unreachable!("checked in new"),
        }
    }

    /// The robot's T-state.
    pub fn now(&self) -> u64 {
        self.machine().0.t.0
    }

    fn run(&mut self, until: u64, steps: Option<u64>) -> String {
        let mut until = until.min(self.limit_t);
        let mut time_break = None;
        for (id, b) in &self.breaks {
            if let Break::Time(t) = *b {
                if t > self.now() && t < until {
                    until = t;
                    time_break = Some(*id);
                }
            }
        }
        let mut runner = Runner {
            breaks: &self.breaks,
            first: true,
            steps_left: steps,
            hit: None,
            pre_halted: false,
        };
        let stopped = self.sim.run_probed(self.robot, Tstates(until), &mut runner);
        let why = match (stopped, runner.hit, time_break) {
            (Stopped::Probe, Some(h), _) => h,
            (Stopped::Time, _, Some(id)) if self.now() >= until => format!("time break {id}"),
            (Stopped::Time, _, _) if until == self.limit_t && self.now() >= until => {
                "the scenario's end".into()
            }
            _ => "time".into(),
        };
        format!("stopped ({why}) at T={}\n{}", self.now(), self.here())
    }

    /// The instruction line at PC.
    fn here(&self) -> String {
        let (cpu, hw) = self.machine();
        let mut s = instruction_line(&self.symbols, cpu.t.0, &cpu.regs, &bytes_at(hw, cpu.regs.pc));
        if cpu.regs.halted {
            s.push_str(" (in HALT)");
        }
        s
    }

    fn time(&self, text: &str) -> Result<u64, String> {
        parse_time(text)
    }

    /// Runs one command line; its output, or an error message.
    pub fn command(&mut self, line: &str) -> Result<String, String> {
        let words: Vec<&str> = line.split_whitespace().collect();
        let Some((&cmd, args)) = words.split_first() else { return Ok(String::new()) };
        let num = |k: usize, default: u64| -> Result<u64, String> {
            match args.get(k) {
                None => Ok(default),
                Some(w) => crate::trace::symbols::parse_number(w)
                    .and_then(|v| u64::try_from(v).ok())
                    .ok_or_else(|| format!("`{w}` is not a count")),
            }
        };
        match cmd {
            "help" | "h" | "?" => Ok(HELP.to_string()),
            "s" | "step" => {
                let n = num(0, 1)?.max(1);
                Ok(self.run(u64::MAX, Some(n)))
            }
            "t" | "tstates" => {
                let w = args.first().ok_or("tstates N")?;
                let n = self.time(w)?;
                Ok(self.run(self.now().saturating_add(n), None))
            }
            "c" | "continue" => Ok(self.run(u64::MAX, None)),
            "until" => {
                let t = self.time(args.first().ok_or("until TIME")?)?;
                Ok(self.run(t, None))
            }
            "b" | "break" => {
                let b = match args {
                    ["int"] => Break::Interrupt,
                    ["time", t] => Break::Time(self.time(t)?),
                    [a] => Break::Pc(self.symbols.parse_addr(a)?),
                    _ => return Err("break ADDR | break int | break time TIME".into()),
                };
                Ok(self.add(b))
            }
            "watch" => {
                let (kind, acc, what, val) = match args {
                    [k, a, w] => (*k, *a, *w, None),
                    [k, a, w, v] => (*k, *a, *w, Some(*v)),
                    _ => return Err("watch mem|port r|w|rw WHAT [VALUE]".into()),
                };
                let access = parse_access(acc)?;
                let value = val
                    .map(|v| {
                        crate::trace::symbols::parse_number(v)
                            .and_then(|v| u8::try_from(v).ok())
                            .ok_or_else(|| format!("`{v}` is not a byte"))
                    })
                    .transpose()?;
                let b = match kind {
                    "mem" => {
                        let (lo, hi) = self.symbols.parse_range(what)?;
                        Break::Mem { lo, hi, access, value }
                    }
                    "port" => {
                        let p = crate::trace::symbols::parse_number(what)
                            .and_then(|v| u8::try_from(v).ok())
                            .ok_or_else(|| format!("`{what}` is not a port 0..FFh"))?;
                        Break::Port { port: p, access, value }
                    }
                    _ => return Err("watch mem ... or watch port ...".into()),
                };
                Ok(self.add(b))
            }
            "breaks" => {
                let mut s = String::new();
                for (id, b) in &self.breaks {
                    let _ = writeln!(s, "{id}: {}", self.describe(b));
                }
                Ok(if s.is_empty() { "no breakpoints".into() } else { s.trim_end().into() })
            }
            "delete" => {
                let id = num(0, 0)? as usize;
                let before = self.breaks.len();
                self.breaks.retain(|(i, _)| *i != id);
                if self.breaks.len() == before {
                    return Err(format!("no breakpoint {id}"));
                }
                Ok(format!("deleted {id}"))
            }
            "r" | "regs" => Ok(self.registers()),
            "m" | "mem" => {
                let a = self.symbols.parse_addr(args.first().ok_or("mem ADDR [LEN]")?)?;
                let len = num(1, 64)?.min(4096) as u16;
                Ok(self.memory(a, len))
            }
            "d" | "dis" => {
                let pc = self.machine().0.regs.pc;
                let a = match args.first() {
                    Some(w) => Some(self.symbols.parse_addr(w)?),
                    None => None,
                };
                let n = num(1, 12)?.min(200) as usize;
                Ok(self.disassembly(a, pc, n))
            }
            "dev" => self.devices(args.first().copied()),
            "sym" => {
                let n = args.first().ok_or("sym NAME")?;
                let v = self.symbols.value(n).ok_or_else(|| format!("no symbol `{n}`"))?;
                Ok(format!("{n} = {v:04X}h ({v})"))
            }
            "where" => {
                let a = self.symbols.parse_addr(args.first().ok_or("where ADDR")?)?;
                Ok(format!("{a:04X}h = {}", self.symbols.locate(a).unwrap_or_else(|| "?".into())))
            }
            "world" => Ok(self.world()),
            _ => Err(format!("unknown command `{cmd}` (help lists them)")),
        }
    }

    fn add(&mut self, b: Break) -> String {
        let id = self.next_id;
        self.next_id += 1;
        let s = format!("{id}: {}", self.describe(&b));
        self.breaks.push((id, b));
        s
    }

    fn describe(&self, b: &Break) -> String {
        let acc = |a: &Access| match a {
            Access::Read => "read",
            Access::Write => "write",
            Access::Any => "read/write",
        };
        let val = |v: &Option<u8>| v.map_or(String::new(), |v| format!(" == {v:02X}h"));
        match b {
            Break::Pc(a) => format!("pc {a:04X}h {}", self.symbols.locate(*a).unwrap_or_default()),
            Break::Mem { lo, hi, access, value } => {
                format!("mem {} {lo:04X}h-{hi:04X}h{}", acc(access), val(value))
            }
            Break::Port { port, access, value } => format!(
                "port {} {port:02X}h {}{}",
                acc(access),
                port_name(*port).unwrap_or_default(),
                val(value)
            ),
            Break::Interrupt => "interrupt".into(),
            Break::Time(t) => format!("time T={t}"),
        }
    }

    fn registers(&self) -> String {
        let (cpu, _) = self.machine();
        let r = &cpu.regs;
        let flags: String = "SZYHXPNC"
            .chars()
            .enumerate()
            .map(|(k, c)| if r.f & (0x80 >> k) != 0 { c } else { '-' })
            .collect();
        format!(
            "T={}  PC={:04X} {}\n\
             AF={:04X} BC={:04X} DE={:04X} HL={:04X}  F={flags}\n\
             AF'={:04X} BC'={:04X} DE'={:04X} HL'={:04X}\n\
             IX={:04X} IY={:04X} SP={:04X} WZ={:04X} Q={:02X}\n\
             I={:02X} R={:02X} IFF1={} IFF2={} IM={} halted={}",
            cpu.t.0,
            r.pc,
            self.symbols.locate(r.pc).unwrap_or_default(),
            r.af(),
            r.bc(),
            r.de(),
            r.hl(),
            r.af_,
            r.bc_,
            r.de_,
            r.hl_,
            r.ix,
            r.iy,
            r.sp,
            r.wz,
            r.q,
            r.i,
            r.r,
            r.iff1 as u8,
            r.iff2 as u8,
            r.im,
            r.halted
        )
    }

    fn memory(&self, addr: u16, len: u16) -> String {
        let (_, hw) = self.machine();
        let mut s = String::new();
        let mut a = addr;
        let end = addr as u32 + len as u32;
        while (a as u32) < end {
            let n = (end - a as u32).min(16) as u16;
            let bytes: Vec<u8> = (0..n).map(|k| hw.peek(a.wrapping_add(k))).collect();
            let hex: Vec<String> = bytes.iter().map(|b| format!("{b:02X}")).collect();
            let ascii: String = bytes
                .iter()
                .map(|&b| if (0x20..0x7F).contains(&b) { b as char } else { '.' })
                .collect();
            let _ = writeln!(
                s,
                "{a:04X} {:<16} {:<47}  {ascii}",
                self.symbols.locate(a).unwrap_or_default(),
                hex.join(" ")
            );
            match a.checked_add(16) {
                Some(next) => a = next,
                None => break,
            }
        }
        s.trim_end().to_string()
    }

    /// `n` instructions from `addr`, or around `pc`: from the nearest label at or below it
    /// (up to 64 bytes back; the Z80's lengths vary, so decoding starts where code starts).
    fn disassembly(&self, addr: Option<u16>, pc: u16, n: usize) -> String {
        let (_, hw) = self.machine();
        let start = addr.unwrap_or_else(|| {
            let floor = pc.saturating_sub(64);
            (floor..=pc).find(|&a| self.symbols.label_at(a).is_some()).unwrap_or(pc)
        });
        let labels = self.symbols.labeller();
        let mut lines = Vec::new();
        let mut a = start;
        let mut after_pc = 0;
        while after_pc < n && lines.len() < 400 {
            let bytes = bytes_at(hw, a);
            let (len, text) = robo80_rom::decode(&bytes, a, &labels);
            let hex: Vec<String> = bytes[..len.max(1)].iter().map(|b| format!("{b:02X}")).collect();
            let mark = if a == pc { "=>" } else { "  " };
            if let Some(l) = self.symbols.label_at(a) {
                lines.push(format!("{l}:"));
            }
            lines.push(format!("{mark} {a:04X}  {:<11}  {text}", hex.join(" ")));
            if a >= pc || addr.is_some() {
                after_pc += 1;
            }
            a = a.wrapping_add(len.max(1) as u16);
        }
        // Around PC: at most six instructions (with their labels) before it.
        if addr.is_none() {
            let at_pc = lines.iter().position(|l| l.starts_with("=>")).unwrap_or(0);
            let mut keep = at_pc;
            let mut before = 0;
            while keep > 0 && before < 6 {
                keep -= 1;
                if !lines[keep].ends_with(':') {
                    before += 1;
                }
            }
            if keep > 0 && lines[keep - 1].ends_with(':') {
                keep -= 1;
            }
            lines.drain(..keep);
        }
        lines.join("\n")
    }

    fn devices(&self, only: Option<&str>) -> Result<String, String> {
        let (cpu, hw) = self.machine();
        if let Some(d) = only {
            if DeviceId::from_name(d).is_none() {
                let names: Vec<&str> = LEARNER_PORTS.iter().map(|b| b.device.name()).collect();
                return Err(format!("no device `{d}`; devices: {}", names.join(", ")));
            }
        }
        let mut s = String::new();
        for block in LEARNER_PORTS.iter().filter(|b| only.is_none_or(|d| d == b.device.name())) {
            // Reads go to a copy: a read that clears a flag clears it there only.
            let offsets: Vec<u8> = block.registers.registers.iter().map(|r| r.offset).collect();
            let values = hw.peek_registers(block.device, &offsets, cpu.t);
            for (reg, &v) in block.registers.registers.iter().zip(&values) {
                let fields: Vec<String> =
                    reg.fields.iter().map(|f| format!("{}={}", f.name, f.get(v))).collect();
                let _ = writeln!(
                    s,
                    "{:02X}h {:<18} {v:02X}h  {}",
                    block.base + reg.offset,
                    format!("{}.{}", block.device.name(), reg.name),
                    fields.join(" ")
                );
            }
        }
        Ok(s.trim_end().to_string())
    }

    fn world(&self) -> String {
        let mut s = String::new();
        for (i, body) in self.sim.world.robots.iter().enumerate() {
            let _ = writeln!(
                s,
                "{} x={:.1} mm y={:.1} mm heading={:.1} deg",
                self.sim.robots[i].name,
                body.pose.x_mm,
                body.pose.y_mm,
                body.pose.heading_wrapped().to_degrees()
            );
        }
        let _ = write!(
            s,
            "world time T={} (the debugged robot is at T={})",
            self.sim.now.0,
            self.now()
        );
        s
    }
}

/// A time: T-states, or a number with `s`, `ms`, `us` or `ns`.
pub fn parse_time(text: &str) -> Result<u64, String> {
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
    Ok(t_states.round() as u64)
}
