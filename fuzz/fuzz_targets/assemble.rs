//! Any bytes as assembler source: Ok or located errors, never a panic, hang or unbounded
//! allocation. INCLUDE "self" recurses into the input itself to exercise the depth limit.
#![no_main]

use libfuzzer_sys::fuzz_target;
use robo80_rom::{assemble_with, Limits, MemLoader};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let mut files = MemLoader::default();
    files.0.insert("self".into(), data.to_vec());
    // A smaller line budget than the default keeps each run short; the limit's behaviour is
    // the same.
    let limits = Limits { lines_per_pass: 20_000, ..Limits::default() };
    if let Err(e) = assemble_with("fuzz.asm", Some(&text), &files, limits) {
        for d in e.diagnostics.errors() {
            assert!(d.file < e.diagnostics.files.len());
        }
        let _ = e.render();
    }
});
