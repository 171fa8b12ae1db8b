//! A robot's program from a file named in a scenario: Z80 source (`.asm`) is assembled, as
//! `robo80 trace` does, and a Seven Dwarf's table source (`.dwarf`, the format of
//! `asm-learner/dwarfs/paper.dwarf`) is built, both with located diagnostics; anything else
//! must look like a ROM image (or, for a Seven Dwarf, a 256-byte EEPROM table) or is refused
//! with the reason.

use crate::firmware::BuiltinKind;
use crate::limits;
use std::collections::BTreeMap;
use std::path::Path;

/// The image and the symbols (name -> address) of the program in `path`.
pub fn load(path: &Path, kind: BuiltinKind) -> Result<(Vec<u8>, BTreeMap<String, u16>), String> {
    let is_asm = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("asm"));
    let is_table = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("dwarf"));
    if is_table {
        if kind == BuiltinKind::Rom {
            return Err(
                "a learning robot runs Z80 code; a *.dwarf file is a Seven Dwarf's table source"
                    .into(),
            );
        }
        let text =
            limits::read_text(path, limits::DWARF_TABLE_SOURCE).map_err(|e| e.to_string())?;
        let table = robo80_rom::eeprom::build_table(&path.display().to_string(), &text)
            .map_err(|e| e.to_string())?;
        return Ok((table.image.to_vec(), BTreeMap::new()));
    }
    if is_asm {
        if kind == BuiltinKind::Eeprom {
            return Err("a Seven Dwarf runs a 256-byte EEPROM table, not Z80 source".into());
        }
        let asm = robo80_rom::assemble_file(path).map_err(|e| e.render())?;
        if asm.rom.origin != 0 {
            return Err(format!(
                "the program starts at {:04X}h; a ROM must start at 0000h",
                asm.rom.origin
            ));
        }
        if asm.rom.image.is_empty() {
            return Err("the source assembles to no bytes: an empty program".into());
        }
        if asm.rom.image.len() as u64 > limits::ROM_IMAGE.max_bytes {
            return Err(format!(
                "the program is {} bytes; the ROM holds {}",
                asm.rom.image.len(),
                limits::ROM_IMAGE.max_bytes
            ));
        }
        let symbols = asm
            .rom
            .symbols
            .iter()
            .filter_map(|s| u16::try_from(s.value).ok().map(|v| (s.name.clone(), v)))
            .collect();
        return Ok((asm.rom.image, symbols));
    }
    let bytes = limits::read(path, limits::ROM_IMAGE).map_err(|e| e.to_string())?;
    if let Some(why) = implausible(&bytes, kind) {
        return Err(why);
    }
    Ok((bytes, BTreeMap::new()))
}

/// Why `bytes` cannot be a program image of `kind`, if it cannot.
pub fn implausible(bytes: &[u8], kind: BuiltinKind) -> Option<String> {
    if bytes.is_empty() {
        return Some("the file is empty".into());
    }
    if kind == BuiltinKind::Eeprom && bytes.len() != 256 {
        return Some(format!("{} bytes; a Dwarf's EEPROM table is exactly 256", bytes.len()));
    }
    if bytes.iter().all(|&b| b == bytes[0]) {
        return Some(format!("every byte is {:02X}h: a blank image, not a program", bytes[0]));
    }
    // Text: every byte printable ASCII or white space. Machine code is never all of that
    // (no 00h, no byte above 7Eh, no C3h jump, no C9h return).
    let text = bytes.iter().all(|&b| matches!(b, b'\t' | b'\n' | b'\r' | 0x20..=0x7E));
    if kind == BuiltinKind::Rom && text && bytes.len() >= 16 {
        return Some(
            "this is text, not a ROM image: Z80 source must be named *.asm to be assembled".into(),
        );
    }
    None
}
