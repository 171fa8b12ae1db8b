//! Assembles the robot firmware in asm-learner/ with robo80-rom, so `cargo build` needs no
//! outside tool. Writes into OUT_DIR:
//! * `boot.bin`: the image of asm-learner/boot.asm, from address 0000h;
//! * `boot_symbols.rs`: its symbols as a Rust array of `(name, value)`, sorted by name.
//!
//! An assembly error fails the build with the assembler's diagnostics.

use std::fmt::Write;
use std::path::PathBuf;

fn main() {
    let root = PathBuf::from(
        std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"),
    );
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=asm-learner");
    let src = root.join("asm-learner").join("boot.asm");
    let asm = match robo80_rom::assemble_file(&src) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{}", e.render());
            for line in e.render().lines() {
                println!("cargo:warning={line}");
            }
            std::process::exit(1);
        }
    };
    if asm.rom.origin != 0 && !asm.rom.image.is_empty() {
        eprintln!(
            "{}: the boot image must start at 0000h, found {:04X}h",
            src.display(),
            asm.rom.origin
        );
        std::process::exit(1);
    }
    let mut syms = String::from("&[\n");
    for s in &asm.rom.symbols {
        let _ = writeln!(syms, "    ({:?}, {}),", s.name, s.value);
    }
    syms.push_str("]\n");
    let write = |name: &str, bytes: &[u8]| {
        if let Err(e) = std::fs::write(out.join(name), bytes) {
            eprintln!("cannot write {name} in OUT_DIR: {e}");
            std::process::exit(1);
        }
    };
    write("boot.bin", &asm.rom.image);
    write("boot_symbols.rs", syms.as_bytes());
}
