//! Traces: what crossed the bus, and when.
//!
//! A [`BusTrace`] records machine cycles with the T-state of their strobe, filtered by kind,
//! up to a bounded number of events (so a long run cannot eat the host's memory); the boards
//! keep one when asked. [`probe`] watches one robot step by step without disturbing it;
//! [`tracer`] turns that into the text trace (instructions, bus, interrupts) with the ROM's
//! [`symbols`]; [`vcd`] writes waveforms for GTKWave, Surfer and friends; [`replay`] records
//! every robot's frames at 10 Hz and [`html`] writes them into a self-contained replay page.

pub mod debugger;
pub mod html;
pub mod probe;
pub mod replay;
pub mod symbols;
pub mod tracer;
pub mod vcd;
pub mod wave;

use crate::bus::Cycle;
use crate::time::Tstates;
use std::fmt;

/// One machine cycle on the bus.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BusEvent {
    /// T-state of the strobe (see the table in [`crate::bus`]).
    pub t: Tstates,
    pub cycle: Cycle,
    /// Memory address, or the 16-bit port address of an I/O cycle.
    pub addr: u16,
    pub value: u8,
}

impl fmt::Display for BusEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.cycle {
            Cycle::Fetch => "M1  ",
            Cycle::MemRead => "MRD ",
            Cycle::MemWrite => "MWR ",
            Cycle::IoRead => "IN  ",
            Cycle::IoWrite => "OUT ",
            Cycle::IntAck => "INTA",
        };
        match self.cycle {
            Cycle::IoRead | Cycle::IoWrite => {
                write!(
                    f,
                    "{:>12} {kind} port {:02X}h = {:02X}h",
                    self.t.0,
                    self.addr & 0xFF,
                    self.value
                )
            }
            Cycle::IntAck => write!(f, "{:>12} {kind} vector {:02X}h", self.t.0, self.value),
            _ => write!(f, "{:>12} {kind} {:04X}h = {:02X}h", self.t.0, self.addr, self.value),
        }
    }
}

/// Which cycles a trace keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum TraceFilter {
    /// I/O reads and writes and interrupt acknowledges.
    #[default]
    Io,
    /// Every machine cycle.
    All,
}

/// A bounded record of bus events.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct BusTrace {
    pub filter: TraceFilter,
    pub events: Vec<BusEvent>,
    /// Events dropped because the trace was full.
    pub dropped: u64,
    limit: usize,
}

impl BusTrace {
    pub fn new(filter: TraceFilter, limit: usize) -> Self {
        BusTrace { filter, events: Vec::new(), dropped: 0, limit }
    }

    /// Records `event` if the filter keeps it.
    #[inline]
    pub fn record(&mut self, event: BusEvent) {
        let keep = match self.filter {
            TraceFilter::All => true,
            TraceFilter::Io => {
                matches!(event.cycle, Cycle::IoRead | Cycle::IoWrite | Cycle::IntAck)
            }
        };
        if !keep {
            return;
        }
        if self.events.len() < self.limit {
            self.events.push(event);
        } else {
            self.dropped += 1;
        }
    }

    /// The trace as text, one event per line.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        for e in &self.events {
            s.push_str(&e.to_string());
            s.push('\n');
        }
        if self.dropped > 0 {
            s.push_str(&format!("... {} more events dropped\n", self.dropped));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn io_filter_keeps_io_only_and_the_limit_holds() {
        let mut t = BusTrace::new(TraceFilter::Io, 2);
        let ev = |cycle| BusEvent { t: Tstates(5), cycle, addr: 0x1234, value: 0xAB };
        t.record(ev(Cycle::Fetch));
        t.record(ev(Cycle::IoWrite));
        t.record(ev(Cycle::IoRead));
        t.record(ev(Cycle::IoRead));
        assert_eq!(t.events.len(), 2);
        assert_eq!(t.dropped, 1);
        assert_eq!(t.events[0].to_string(), "           5 OUT  port 34h = ABh");
    }
}
