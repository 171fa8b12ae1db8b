//! The boot ROM assembled at build time (emu/build.rs) is embedded with its symbol table.

mod firmware {
    //! The boot stub as the builtin firmware table holds it.
    use robo80_emu::firmware::{builtin, Builtin};
    fn boot() -> &'static Builtin {
        builtin("boot").expect("the boot stub is a builtin")
    }
    pub fn boot_rom() -> &'static [u8] {
        boot().image
    }
    pub fn boot_symbols() -> &'static [(&'static str, i64)] {
        boot().symbols
    }
    pub fn boot_symbol(name: &str) -> Option<i64> {
        boot().symbol(name)
    }
}

#[test]
fn boot_rom_is_the_assembled_stub_with_its_symbols() {
    // Independently assembled here from the same source: the embedded copy must match.
    let src = concat!(env!("CARGO_MANIFEST_DIR"), "/asm-learner/boot.asm");
    let asm = robo80_rom::assemble_file(std::path::Path::new(src)).unwrap();
    assert_eq!(firmware::boot_rom(), asm.rom.image.as_slice());
    // di; ld sp,0000h (Zilog: F3, 31 nn nn)
    assert_eq!(&firmware::boot_rom()[..4], &[0xF3, 0x31, 0x00, 0x00]);
    assert_eq!(firmware::boot_symbol("reset"), Some(0));
    assert_eq!(firmware::boot_symbol("boot_done"), Some(0x8000));
    assert_eq!(firmware::boot_symbol("RAM_START"), Some(0x8000));
    assert_eq!(firmware::boot_symbol("nonexistent"), None);
    assert!(firmware::boot_symbols().windows(2).all(|w| w[0].0 < w[1].0));
}

#[test]
fn boot_stub_clears_ram_marks_boot_done_and_halts_on_the_core() {
    use robo80_emu::{FlatRam, Z80};
    let mut ram = FlatRam::default();
    // RAM starts full of junk, so clearing it is observable.
    for (i, b) in ram.mem.iter_mut().enumerate().skip(0x8000) {
        *b = (i as u8) | 1;
    }
    ram.load(0, firmware::boot_rom());
    let mut cpu = Z80::new();
    let mut steps = 0u32;
    while !cpu.regs.halted && steps < 100_000 {
        cpu.step(&mut ram);
        steps += 1;
    }
    assert!(cpu.regs.halted, "the stub did not reach HALT");
    let done = firmware::boot_symbol("boot_done").unwrap() as usize;
    assert_eq!(ram.mem[done], 0xA5);
    assert!(ram.mem[0x8001..].iter().all(|&b| b == 0), "RAM not cleared");
    assert_eq!(cpu.regs.sp, 0x0000);
    assert!(!cpu.regs.iff1);
    assert_eq!(cpu.regs.pc, firmware::boot_symbol("idle").unwrap() as u16 + 1);
}

#[test]
fn boot_rom_disassembles_with_its_symbols_and_reassembles_identically() {
    let names = |a: u16| {
        firmware::boot_symbols().iter().find(|(_, v)| *v == a as i64).map(|(n, _)| n.to_string())
    };
    let src = robo80_rom::to_source(firmware::boot_rom(), 0, &names);
    assert!(src.contains("ROM_START:") && src.contains("LD HL,RAM_SIZE"), "{src}");
    let again =
        robo80_rom::assemble_source("boot.dis.asm", &src, &robo80_rom::MemLoader::default())
            .unwrap_or_else(|e| panic!("{src}\n{}", e.render()));
    assert_eq!(again.rom.image, firmware::boot_rom());
}
