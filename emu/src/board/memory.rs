//! The learning robot's memory map, as a table.
//!
//! A 1997 Z80 board of this size: one 27C256 EPROM (32 KiB, 120 ns) and one 62256 static RAM
//! (32 KiB, 100 ns), selected by A15 alone (one inverter, no decoder). At 8 MHz an opcode fetch
//! leaves about 1.5 T (190 ns) from address to data and a memory read 2 T (250 ns), so both
//! parts run without wait states.

/// What a range of addresses selects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// EPROM: reads the image; a write is ignored by the chip and counted by the board.
    Rom,
    /// Static RAM.
    Ram,
}

/// One line of the memory map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryRange {
    pub start: u16,
    pub end: u16,
    pub region: Region,
    pub part: &'static str,
    pub note: &'static str,
}

/// ROM size in bytes.
pub const ROM_SIZE: usize = 0x8000;
/// RAM size in bytes.
pub const RAM_SIZE: usize = 0x8000;
/// First RAM address.
pub const RAM_START: u16 = 0x8000;

/// The memory map (A15 = 0: EPROM, A15 = 1: RAM).
pub const MEMORY_MAP: [MemoryRange; 2] = [
    MemoryRange {
        start: 0x0000,
        end: 0x7FFF,
        region: Region::Rom,
        part: "27C256 EPROM, 32 KiB, 120 ns",
        note: "reset and interrupt vectors at 0000h-0066h; writes are ignored (and counted)",
    },
    MemoryRange {
        start: 0x8000,
        end: 0xFFFF,
        region: Region::Ram,
        part: "62256 SRAM, 32 KiB, 100 ns",
        note: "stack at the top by convention (SP = 0000h wraps to FFFFh on the first push)",
    },
];

/// The region an address selects.
#[inline(always)]
pub fn region(addr: u16) -> Region {
    if addr & 0x8000 == 0 {
        Region::Rom
    } else {
        Region::Ram
    }
}

/// The memory map as a Markdown table, for `docs/hardware.md`.
pub fn memory_map_markdown() -> String {
    let mut s = String::from("| Addresses | Region | Part | Notes |\n|---|---|---|---|\n");
    for m in &MEMORY_MAP {
        s.push_str(&format!(
            "| `{:04X}h`-`{:04X}h` | {:?} | {} | {} |\n",
            m.start, m.end, m.region, m.part, m.note
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_covers_64k_once_and_matches_the_decoder() {
        let mut covered = 0usize;
        for m in &MEMORY_MAP {
            covered += m.end as usize - m.start as usize + 1;
            assert_eq!(region(m.start), m.region);
            assert_eq!(region(m.end), m.region);
        }
        assert_eq!(covered, 0x10000);
        assert_eq!(ROM_SIZE + RAM_SIZE, 0x10000);
        assert_eq!(region(RAM_START), Region::Ram);
        assert_eq!(region(RAM_START - 1), Region::Rom);
    }
}
