//! Any bytes disassemble to source that assembles back to exactly those bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use robo80_rom::{assemble_source, disasm::no_labels, to_source, MemLoader};

fuzz_target!(|data: &[u8]| {
    let bytes = &data[..data.len().min(0x4000)];
    let org = 0x8000;
    let src = to_source(bytes, org, &no_labels);
    let a = assemble_source("dis.asm", &src, &MemLoader::default())
        .unwrap_or_else(|e| panic!("{src}\n{}", e.render()));
    assert_eq!(a.rom.image, bytes, "{src}");
});
