//! A binary ROM's symbol file (`x.sym` beside `x.bin`, as `robo80 asm --symbols` writes it) as
//! the tracer and the debugger read it: bounded like every file a user hands us, an error
//! naming the file when it cannot be read or parsed, and the label marks (`NAME:`) kept, so a
//! constant equal to an address in the ROM does not name it.

use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::trace::symbols::SymbolMap;
use std::path::{Path, PathBuf};

/// A folder of its own under the system's temporary folder.
fn folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("robo80-symfile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small plausible ROM image (DI; LD SP,0; HALT; then code-like bytes) at `dir/p.bin` and a
/// one-robot scenario running it.
fn rom_and_scenario(dir: &Path) -> Scenario {
    let mut image = vec![0xF3, 0x31, 0x00, 0x00, 0x76];
    image.extend((0..251u32).map(|k| (k * 37 % 251) as u8));
    let rom = dir.join("p.bin");
    std::fs::write(&rom, &image).unwrap();
    let toml = format!(
        "seed = 1\nduration_s = 1.0\n[[arena]]\nshape = \"ellipse\"\nx_mm = 0.0\ny_mm = 0.0\n\
         semi_x_mm = 900.0\nsemi_y_mm = 650.0\n[[robot]]\nkind = \"learning\"\nrom = {:?}\n\
         x_mm = 0.0\ny_mm = 0.0\nheading_deg = 0.0\nir_channel = 0\narena = 0\n",
        rom.display().to_string()
    );
    Scenario::parse(&toml, "p.toml").expect("the scenario loads")
}

fn symbols(dir: &Path, sym: &str) -> Result<SymbolMap, String> {
    std::fs::write(dir.join("p.sym"), sym).unwrap();
    let sc = rom_and_scenario(dir);
    let sim = Sim::new(&sc, SimOptions::default()).map_err(|e| e.to_string())?;
    SymbolMap::for_robot(&sc, &sim, 0)
}

#[test]
fn label_marks_in_a_symbol_file_keep_a_constant_from_naming_the_code() {
    let dir = folder("marks");
    // As `robo80 asm --symbols` writes it: labels marked `NAME:`.
    let m = symbols(&dir, "SPEED EQU 0x000A\nmain: EQU 0x0040\ncounter EQU 0x8010\n").unwrap();
    assert_eq!(m.label_at(0x0040), Some("main"));
    // SPEED = 10 is a constant: no label at 000Ah, and 0040h+ is named from main.
    assert_eq!(m.label_at(0x000A), None);
    assert_eq!(m.locate(0x0042).as_deref(), Some("main+2h"));
    // An EQU into RAM is a variable: it names its address.
    assert_eq!(m.label_at(0x8010), Some("counter"));
    assert_eq!(m.value("SPEED"), Some(10));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_symbol_file_without_marks_says_nothing_of_kinds_so_every_symbol_labels() {
    let dir = folder("unmarked");
    let m = symbols(&dir, "SPEED EQU 0x000A\nmain EQU 0x0040\n").unwrap();
    assert_eq!(m.label_at(0x000A), Some("SPEED"));
    assert_eq!(m.label_at(0x0040), Some("main"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_oversized_or_broken_symbol_file_is_an_error_naming_it() {
    let dir = folder("bounds");
    let sc = rom_and_scenario(&dir);
    let sim = Sim::new(&sc, SimOptions::default()).unwrap();
    let sym = dir.join("p.sym");
    // One byte over the limit for a symbol file (16 MiB), written after the simulation was
    // built: the tracer's read is bounded on its own.
    let line = b"main: EQU 0x0040\n";
    let mut big = line.repeat((16 << 20) / line.len() + 1);
    big.truncate((16 << 20) + 1);
    std::fs::write(&sym, &big).unwrap();
    let e = SymbolMap::for_robot(&sc, &sim, 0).expect_err("16 MiB + 1 byte is refused");
    assert!(e.starts_with(&sym.display().to_string()), "{e}");
    assert!(e.contains("larger than 16777216 bytes"), "{e}");
    std::fs::write(&sym, "main: EQU 0x0040\nthis is not a symbol\n").unwrap();
    let e = SymbolMap::for_robot(&sc, &sim, 0).expect_err("a broken line is refused");
    assert!(e.starts_with(&sym.display().to_string()), "{e}");
    assert!(e.contains("line 2"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
