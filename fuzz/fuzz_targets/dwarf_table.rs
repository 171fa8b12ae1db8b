//! Any bytes as a Seven Dwarf's table source (`*.dwarf`): a 256-byte table or errors located
//! at a line and column of the input, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use robo80_rom::eeprom::build_table;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let lines = text.lines().count().max(1);
    match build_table("fuzz.dwarf", &text) {
        Ok(t) => assert!(t.modes.iter().all(|(m, _)| *m <= 15)),
        Err(e) => {
            assert!(!e.errors.is_empty());
            for err in &e.errors {
                assert!(err.line >= 1 && err.line <= lines && err.col >= 1, "{err:?}");
            }
            let _ = e.to_string();
        }
    }
});
