//! The I/O port map and interrupt chain of the learning robot: the board (`emu::board`)
//! decodes its ports from these tables and `docs/hardware.md` prints them.
//!
//! Decode: a 74HC138 on A6..A4 (enabled by A7 = 0) selects a 16-port block; the device sees
//! A3..A0 as its register offset. Ports 0x80..0xFF select nothing and read 0xFF.

use crate::regs::RegisterBlock;
use std::fmt::Write as _;

/// The devices on the learning robot's ports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum DeviceId {
    Intc,
    Timer,
    Sonar,
    Motor,
    Ir,
    Panel,
}

impl DeviceId {
    /// Every device, in port order.
    pub const ALL: [DeviceId; 6] = [
        DeviceId::Intc,
        DeviceId::Timer,
        DeviceId::Sonar,
        DeviceId::Motor,
        DeviceId::Ir,
        DeviceId::Panel,
    ];

    /// The name the docs, the debugger and `docs/hardware.md`'s markers use.
    pub const fn name(self) -> &'static str {
        match self {
            DeviceId::Intc => "intc",
            DeviceId::Timer => "timer",
            DeviceId::Sonar => "sonar",
            DeviceId::Motor => "motor",
            DeviceId::Ir => "ir",
            DeviceId::Panel => "panel",
        }
    }

    /// The device called `name`.
    pub fn from_name(name: &str) -> Option<DeviceId> {
        Self::ALL.into_iter().find(|d| d.name() == name)
    }

    /// Its number of interrupt request lines: the entries of [`LEARNER_IRQS`] that name it.
    #[inline(always)]
    pub const fn irq_lines(self) -> u8 {
        IRQ_LINES[self as usize]
    }

    /// Whether a port access to it can change /INT: it has request lines, or it is the chain.
    #[inline(always)]
    pub const fn drives_int(self) -> bool {
        IRQ_LINES[self as usize] > 0 || self as u8 == DeviceId::Intc as u8
    }
}

/// [`DeviceId::irq_lines`] of each device, counted in [`LEARNER_IRQS`] at compile time.
const IRQ_LINES: [u8; DeviceId::ALL.len()] = {
    let mut lines = [0; DeviceId::ALL.len()];
    let mut i = 0;
    while i < LEARNER_IRQS.len() {
        lines[LEARNER_IRQS[i].device as usize] += 1;
        i += 1;
    }
    lines
};

/// One device's block of ports.
#[derive(Clone, Copy, Debug)]
pub struct PortBlock {
    pub base: u8,
    pub device: DeviceId,
    pub registers: &'static RegisterBlock,
    /// Prefix of the device's names in `asm-learner/include/hw.inc` (`TMR_CTRL0`).
    pub asm_prefix: &'static str,
}

/// The learning robot's port blocks.
pub static LEARNER_PORTS: [PortBlock; 6] = [
    PortBlock {
        base: 0x00,
        device: DeviceId::Intc,
        registers: &crate::intc::REGISTERS,
        asm_prefix: "INTC",
    },
    PortBlock {
        base: 0x10,
        device: DeviceId::Timer,
        registers: &crate::timer::REGISTERS,
        asm_prefix: "TMR",
    },
    PortBlock {
        base: 0x20,
        device: DeviceId::Sonar,
        registers: &crate::sonar::REGISTERS,
        asm_prefix: "SONAR",
    },
    PortBlock {
        base: 0x30,
        device: DeviceId::Motor,
        registers: &crate::motor::driver::REGISTERS,
        asm_prefix: "MOTOR",
    },
    PortBlock {
        base: 0x40,
        device: DeviceId::Ir,
        registers: &crate::ir::REGISTERS,
        asm_prefix: "IR",
    },
    PortBlock {
        base: 0x50,
        device: DeviceId::Panel,
        registers: &crate::panel::REGISTERS,
        asm_prefix: "PANEL",
    },
];

/// The decoder's size: a 74HC138 on A6..A4 gives eight 16-port blocks below 80h.
pub const BLOCKS: usize = 8;

/// What each of the eight blocks of ports 00h-7Fh selects, computed from [`LEARNER_PORTS`] at
/// compile time (the board decodes through this array).
pub static BLOCK_DEVICES: [Option<DeviceId>; BLOCKS] = {
    let mut blocks = [None; BLOCKS];
    let mut i = 0;
    while i < LEARNER_PORTS.len() {
        blocks[(LEARNER_PORTS[i].base >> 4) as usize] = Some(LEARNER_PORTS[i].device);
        i += 1;
    }
    blocks
};

/// The 74HC138 decode: A7 = 0 enables it, A6..A4 pick the block, A3..A0 the register.
#[inline(always)]
pub fn decode(port: u8) -> Option<(DeviceId, u8)> {
    if port & 0x80 != 0 {
        return None;
    }
    BLOCK_DEVICES[(port >> 4) as usize].map(|d| (d, port & 0x0F))
}

/// Which block and offset a port address selects (the table's view of [`decode`]).
pub fn decode_port(port: u8) -> Option<(&'static PortBlock, u8)> {
    if port & 0x80 != 0 {
        return None;
    }
    LEARNER_PORTS.iter().find(|b| b.base == port & 0xF0).map(|b| (b, port & 0x0F))
}

/// The block of `device`.
pub fn port_block(device: DeviceId) -> &'static PortBlock {
    // Every DeviceId has a block (tested); the fallback is never taken.
    LEARNER_PORTS.iter().find(|b| b.device == device).unwrap_or(&LEARNER_PORTS[0])
}

/// One position in the daisy chain (0 = highest priority): request line `line` of `device`
/// (see [`crate::Device::irq_line`]; the timer has one line per channel).
#[derive(Clone, Copy, Debug)]
pub struct IrqSource {
    pub source: u8,
    pub device: DeviceId,
    pub line: u8,
    pub why: &'static str,
}

/// The learning robot's interrupt chain (a `const`, so the board's loop over it unrolls).
pub const LEARNER_IRQS: [IrqSource; 6] = [
    IrqSource {
        source: 0,
        device: DeviceId::Ir,
        line: 0,
        why: "a byte every 8.33 ms must be read before the next one overruns it",
    },
    IrqSource {
        source: 1,
        device: DeviceId::Sonar,
        line: 0,
        why: "ping done, at most every 6.3 ms",
    },
    IrqSource { source: 2, device: DeviceId::Timer, line: 0, why: "fast tick (e.g. 4 ms)" },
    IrqSource {
        source: 3,
        device: DeviceId::Timer,
        line: 1,
        why: "control-loop tick (e.g. 10 Hz sonar scan)",
    },
    IrqSource { source: 4, device: DeviceId::Timer, line: 2, why: "slow tick (e.g. 5 Hz fitness)" },
    IrqSource { source: 5, device: DeviceId::Timer, line: 3, why: "spare" },
];

/// The devices with request lines, each once, in chain order (the board keeps them in step).
pub const IRQ_DEVICES: [DeviceId; 3] = [DeviceId::Ir, DeviceId::Sonar, DeviceId::Timer];

/// The name of chain position `q` in `hw.inc`: `SRC_IR`, `SRC_TIMER2` (the line number only
/// for a device with several).
pub fn irq_symbol(q: &IrqSource) -> String {
    let dev = q.device.name().to_uppercase();
    if q.device.irq_lines() > 1 {
        format!("SRC_{dev}{}", q.line)
    } else {
        format!("SRC_{dev}")
    }
}

/// What a line is, for the docs: `ir` line 0 is `IrModem::irq()`, `timer` line n
/// `Timer::channel_irq(n)`.
fn line_doc(q: &IrqSource) -> String {
    match q.device {
        DeviceId::Timer => format!("Timer::channel_irq({})", q.line),
        DeviceId::Ir => "IrModem::irq()".into(),
        DeviceId::Sonar => "Sonar::irq()".into(),
        d => format!("{}.irq_line({})", d.name(), q.line),
    }
}

/// Markdown of the port map.
pub fn ports_markdown() -> String {
    let mut s = String::from("| Ports | Device | Registers |\n|---|---|---|\n");
    for b in &LEARNER_PORTS {
        let last = b.registers.registers.iter().map(|r| r.offset).max().unwrap_or(0);
        let names: Vec<String> = b
            .registers
            .registers
            .iter()
            .map(|r| format!("{:#04x} {}", b.base + r.offset, r.name))
            .collect();
        let _ = writeln!(
            s,
            "| `{:#04x}`-`{:#04x}` | {} | {} |",
            b.base,
            b.base + last,
            b.device.name(),
            names.join(", ")
        );
    }
    s
}

/// Markdown of the interrupt chain.
pub fn irqs_markdown() -> String {
    let mut s = String::from("| Chain position | Vector (VBASE = v) | Device | Line | Why here |\n|---|---|---|---|---|\n");
    for q in &LEARNER_IRQS {
        let _ = writeln!(
            s,
            "| {} | `v<<4 + {:#04x}` | {} | `{}` | {} |",
            q.source,
            q.source << 1,
            q.device.name(),
            line_doc(q),
            q.why
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_by_hand() {
        let (b, off) = decode_port(0x23).unwrap();
        assert_eq!((b.device, off), (DeviceId::Sonar, 3));
        assert!(decode_port(0x60).is_none());
        assert!(decode_port(0xA0).is_none());
        // every block's registers fit in 16 ports, and its markers name the device
        for b in &LEARNER_PORTS {
            assert!(b.registers.registers.iter().all(|r| r.offset < 16), "{:?}", b.device);
            assert_eq!(b.registers.device, b.device.name());
        }
    }

    #[test]
    fn the_compiled_decoder_agrees_with_the_table_for_every_port() {
        for port in 0..=0xFFu8 {
            let fast = decode(port);
            let table = decode_port(port).map(|(b, o)| (b.device, o));
            assert_eq!(fast, table, "port {port:#04x}");
        }
        // each device once, and its block found by id
        for d in DeviceId::ALL {
            assert_eq!(LEARNER_PORTS.iter().filter(|b| b.device == d).count(), 1, "{d:?}");
            assert_eq!(port_block(d).device, d);
            assert_eq!(DeviceId::from_name(d.name()), Some(d));
        }
    }

    #[test]
    fn the_chain_lists_each_devices_lines_in_order() {
        // positions 0..n in order, each device's lines 0..k consecutively
        for (i, q) in LEARNER_IRQS.iter().enumerate() {
            assert_eq!(q.source as usize, i);
            let before = LEARNER_IRQS[..i].iter().filter(|p| p.device == q.device).count();
            assert_eq!(q.line as usize, before, "{:?}", q.device);
        }
        // by hand: the timer has four lines (one per channel), IR and sonar one, the rest none
        let lines: Vec<u8> = DeviceId::ALL.iter().map(|d| d.irq_lines()).collect();
        assert_eq!(lines, [0, 4, 1, 0, 1, 0]);
        assert_eq!(DeviceId::ALL.map(|d| d.drives_int()), [true, true, true, false, true, false]);
        let mut with_lines: Vec<DeviceId> = Vec::new();
        for q in &LEARNER_IRQS {
            if !with_lines.contains(&q.device) {
                with_lines.push(q.device);
            }
        }
        assert_eq!(with_lines, IRQ_DEVICES);
        let names: Vec<String> = LEARNER_IRQS.iter().map(irq_symbol).collect();
        assert_eq!(
            names,
            ["SRC_IR", "SRC_SONAR", "SRC_TIMER0", "SRC_TIMER1", "SRC_TIMER2", "SRC_TIMER3"]
        );
    }
}
