//! Size limits for every file robo80 reads, one per kind, and the one bounded read that
//! enforces them. A file may be a pipe or a device (`/dev/zero` never ends), so the limit is
//! applied while reading (`Read::take`), never after.

use std::io::Read;
use std::path::Path;

/// A kind of input and the most bytes it may have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limit {
    /// What the file is, for the message ("a ROM image").
    pub what: &'static str,
    pub max_bytes: u64,
}

/// A learning robot's ROM or a Dwarf's EEPROM table: the board's 32 KiB ROM space.
pub const ROM_IMAGE: Limit = Limit { what: "a ROM image", max_bytes: 0x8000 };
/// A Seven Dwarf's table source (`*.dwarf`): the paper's sixteen modes take 10 KB.
pub const DWARF_TABLE_SOURCE: Limit = Limit { what: "a Dwarf table source", max_bytes: 1 << 20 };
/// A disassembler input: the Z80's whole 64 KiB address space.
pub const Z80_IMAGE: Limit = Limit { what: "a Z80 memory image", max_bytes: 0x1_0000 };
/// A CP/M program: loaded at 0100h below the BDOS, so under 64 KiB.
pub const CPM_PROGRAM: Limit = Limit { what: "a CP/M program", max_bytes: 0x1_0000 };
/// A scenario file (TOML text): the paper's is 2 KB.
pub const SCENARIO: Limit = Limit { what: "a scenario file", max_bytes: 1 << 20 };
/// A symbol file (`NAME EQU value` lines): a full 64 KiB program's are well under 1 MiB.
pub const SYMBOLS: Limit = Limit { what: "a symbol file", max_bytes: 16 << 20 };
/// A snapshot: two robots after 300 s take about 4 MB; logs grow with the run.
pub const SNAPSHOT: Limit = Limit { what: "a snapshot", max_bytes: 512 << 20 };

/// Reads at most `limit.max_bytes` of `path`; a longer file is an error of kind
/// `InvalidData` that says the limit, and is not read beyond it.
pub fn read(path: &Path, limit: Limit) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    if file.metadata()?.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "is a folder, not a file",
        ));
    }
    let mut bytes = Vec::new();
    file.take(limit.max_bytes + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit.max_bytes {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {} bytes, the limit for {}", limit.max_bytes, limit.what),
        ));
    }
    Ok(bytes)
}

/// [`read`] as UTF-8 text (a UTF-8 byte-order mark at the start is dropped).
pub fn read_text(path: &Path, limit: Limit) -> std::io::Result<String> {
    let bytes = read(path, limit)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {} is invalid)", e.utf8_error().valid_up_to()),
        )
    })?;
    Ok(match text.strip_prefix('\u{FEFF}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}
