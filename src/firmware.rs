//! The firmware, assembled from asm-learner/ at build time by build.rs with robo80-rom.

/// The boot ROM image, loaded at 0000h (asm-learner/boot.asm). Shorter than the 32 KiB ROM:
/// the board decides what the rest reads as.
#[allow(dead_code)]
pub const BOOT_ROM: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/boot.bin"));

/// The boot ROM's symbols, `(name, value)`, sorted by name (byte order), so the host can find
/// firmware variables (e.g. `boot_done`) by name.
#[allow(dead_code)]
pub static BOOT_SYMBOLS: &[(&str, i64)] = include!(concat!(env!("OUT_DIR"), "/boot_symbols.rs"));

/// The value of a boot ROM symbol.
#[allow(dead_code)]
pub fn boot_symbol(name: &str) -> Option<i64> {
    BOOT_SYMBOLS.binary_search_by(|(n, _)| (*n).cmp(name)).ok().map(|i| BOOT_SYMBOLS[i].1)
}
