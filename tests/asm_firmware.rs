//! The boot ROM assembled by build.rs is embedded with its symbol table.

#[path = "../src/firmware.rs"]
mod firmware;

#[test]
fn boot_rom_is_the_assembled_stub_with_its_symbols() {
    // Independently assembled here from the same source: the embedded copy must match.
    let src = concat!(env!("CARGO_MANIFEST_DIR"), "/asm-learner/boot.asm");
    let asm = robo80_rom::assemble_file(std::path::Path::new(src)).unwrap();
    assert_eq!(firmware::BOOT_ROM, asm.rom.image.as_slice());
    // di; ld sp,0000h (Zilog: F3, 31 nn nn)
    assert_eq!(&firmware::BOOT_ROM[..4], &[0xF3, 0x31, 0x00, 0x00]);
    assert_eq!(firmware::boot_symbol("reset"), Some(0));
    assert_eq!(firmware::boot_symbol("boot_done"), Some(0x8000));
    assert_eq!(firmware::boot_symbol("RAM_START"), Some(0x8000));
    assert_eq!(firmware::boot_symbol("nonexistent"), None);
    assert!(firmware::BOOT_SYMBOLS.windows(2).all(|w| w[0].0 < w[1].0));
}
