//! The text trace of one robot: instructions, bus cycles and interrupts, filtered, one line
//! each, in time order, as stable text for diffing.
//!
//! ```text
//!            0 0000 reset            F3          DI                     AF=FFFF BC=0000 ...
//!          232 OUT  port 00h = 00h intc.VECTOR
//!       125023 MWR  8018h = 01h ticks
//!      3200041 INT  vector 02h -> 0123h isr_timer
//! ```
//!
//! An instruction line shows the T-state at which the instruction starts, its address (and as
//! `symbol+offset` from the ROM's labels), its bytes, its disassembly (robo80-rom's
//! disassembler, jump targets by label) and the registers *before* it ran. A bus line shows the
//! T-state of the cycle's strobe (see [`crate::bus`]), memory addresses by symbol and ports by
//! device register. An interrupt line shows the acknowledge, the vector byte and where the CPU
//! went. Steps of a CPU in HALT print nothing; the interrupt that ends the HALT does.

use super::probe::{Flow, Probe};
use super::symbols::SymbolMap;
use super::BusEvent;
use crate::board::LearnerHardware;
use crate::bus::Cycle;
use crate::z80::{Registers, Z80};
use std::io::Write;

/// What a trace shows.
#[derive(Clone, Debug)]
pub struct TraceOptions {
    /// Instruction lines.
    pub instructions: bool,
    /// Opcode fetch cycles.
    pub fetches: bool,
    /// Memory read and write cycles.
    pub memory: bool,
    /// I/O read and write cycles.
    pub io: bool,
    /// Interrupt acknowledges.
    pub interrupts: bool,
    /// Instruction lines only for PCs in this range (inclusive).
    pub pc: Option<(u16, u16)>,
    /// Memory cycles only at addresses in this range (inclusive).
    pub addr: Option<(u16, u16)>,
    /// I/O cycles only on these ports (low address byte).
    pub ports: Option<Vec<u8>>,
    /// Lines only at T-states in `from_t..to_t`.
    pub from_t: u64,
    pub to_t: u64,
    /// Stop writing after this many lines (the run goes on).
    pub max_lines: u64,
}

impl Default for TraceOptions {
    /// Instructions, I/O and interrupts, everything, always.
    fn default() -> Self {
        TraceOptions {
            instructions: true,
            fetches: false,
            memory: false,
            io: true,
            interrupts: true,
            pc: None,
            addr: None,
            ports: None,
            from_t: 0,
            to_t: u64::MAX,
            max_lines: u64::MAX,
        }
    }
}

/// A probe writing trace lines to `out`.
pub struct Tracer<'a, W: Write> {
    pub opts: TraceOptions,
    symbols: &'a SymbolMap,
    out: W,
    /// The state before the step under way: T-state, registers, the bytes at PC.
    pre: Option<(u64, Registers, [u8; 4])>,
    pub lines: u64,
    /// Lines not written because of `max_lines`.
    pub suppressed: u64,
    /// The first write error (the trace then stops writing).
    pub error: Option<std::io::Error>,
}

impl<'a, W: Write> Tracer<'a, W> {
    pub fn new(opts: TraceOptions, symbols: &'a SymbolMap, out: W) -> Self {
        Tracer { opts, symbols, out, pre: None, lines: 0, suppressed: 0, error: None }
    }

    /// The writer back (flushed).
    pub fn finish(mut self) -> std::io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()?;
        Ok(self.out)
    }

    fn in_window(&self, t: u64) -> bool {
        (self.opts.from_t..self.opts.to_t).contains(&t)
    }

    fn emit(&mut self, line: &str) {
        if self.error.is_some() {
            return;
        }
        if self.lines >= self.opts.max_lines {
            self.suppressed += 1;
            return;
        }
        self.lines += 1;
        if let Err(e) = writeln!(self.out, "{}", line.trim_end()) {
            self.error = Some(e);
        }
    }

    fn bus_line(&mut self, e: &BusEvent) {
        let o = &self.opts;
        let keep = match e.cycle {
            Cycle::Fetch => o.fetches,
            Cycle::MemRead | Cycle::MemWrite => o.memory,
            Cycle::IoRead | Cycle::IoWrite => {
                o.io && o.ports.as_ref().is_none_or(|p| p.contains(&(e.addr as u8)))
            }
            Cycle::IntAck => false,
        };
        let in_range = match e.cycle {
            Cycle::Fetch | Cycle::MemRead | Cycle::MemWrite => {
                o.addr.is_none_or(|(lo, hi)| (lo..=hi).contains(&e.addr))
            }
            _ => true,
        };
        if !(keep && in_range && self.in_window(e.t.0)) {
            return;
        }
        let name = match e.cycle {
            Cycle::IoRead | Cycle::IoWrite => port_name(e.addr as u8),
            _ => self.symbols.locate(e.addr),
        };
        let line = format!("{e} {}", name.unwrap_or_default());
        self.emit(&line);
    }
}

/// `device.REGISTER` for a port, from the port map.
pub fn port_name(port: u8) -> Option<String> {
    let (block, offset) = robo80_peripherals::portmap::decode_port(port)?;
    let reg = block.registers.register(offset)?;
    Some(format!("{}.{}", block.device.name(), reg.name))
}

/// The instruction line for `regs` (before it ran) at `t` with the bytes at PC.
pub fn instruction_line(symbols: &SymbolMap, t: u64, regs: &Registers, bytes: &[u8]) -> String {
    let labels = symbols.labeller();
    let (len, text) = robo80_rom::decode(bytes, regs.pc, &labels);
    let hex: Vec<String> = bytes[..len.max(1)].iter().map(|b| format!("{b:02X}")).collect();
    format!(
        "{t:>12} {:04X} {:<16} {:<11} {:<22} {}",
        regs.pc,
        symbols.locate(regs.pc).unwrap_or_default(),
        hex.join(" "),
        text,
        registers_short(regs)
    )
}

/// The main registers on one line.
pub fn registers_short(r: &Registers) -> String {
    format!(
        "AF={:04X} BC={:04X} DE={:04X} HL={:04X} IX={:04X} IY={:04X} SP={:04X}",
        r.af(),
        r.bc(),
        r.de(),
        r.hl(),
        r.ix,
        r.iy,
        r.sp
    )
}

/// The four bytes at `pc` as the CPU would fetch them (no side effects).
pub fn bytes_at(hw: &LearnerHardware, pc: u16) -> [u8; 4] {
    std::array::from_fn(|k| hw.peek(pc.wrapping_add(k as u16)))
}

impl<W: Write> Probe for Tracer<'_, W> {
    fn before(&mut self, cpu: &Z80, hw: &LearnerHardware) -> Flow {
        self.pre = Some((cpu.t.0, cpu.regs, bytes_at(hw, cpu.regs.pc)));
        Flow::Go
    }

    fn after(&mut self, cpu: &Z80, _hw: &LearnerHardware, cycles: &[BusEvent]) -> Flow {
        let Some((t, regs, bytes)) = self.pre.take() else { return Flow::Go };
        let ack = cycles.iter().find(|e| e.cycle == Cycle::IntAck).copied();
        let o = &self.opts;
        if ack.is_none()
            && !regs.halted
            && o.instructions
            && self.in_window(t)
            && o.pc.is_none_or(|(lo, hi)| (lo..=hi).contains(&regs.pc))
        {
            let line = instruction_line(self.symbols, t, &regs, &bytes);
            self.emit(&line);
        }
        for e in cycles {
            if e.cycle == Cycle::IntAck {
                if self.opts.interrupts && self.in_window(e.t.0) {
                    let line = format!(
                        "{:>12} INT  vector {:02X}h -> {:04X}h {}",
                        e.t.0,
                        e.value,
                        cpu.regs.pc,
                        self.symbols.locate(cpu.regs.pc).unwrap_or_default()
                    );
                    self.emit(&line);
                }
            } else {
                self.bus_line(e);
            }
        }
        Flow::Go
    }
}
