//! Compatibility, measured: every file in tests/asm-corpus/ is assembled by robo80 and by each
//! reference assembler named on its `; compat:` line (Debian's `pasmo` and `z80asm`), and the
//! images must be byte-identical. A reference missing from PATH is skipped with a notice,
//! unless ROBO80_REQUIRE_DATA=1 (as in .ci/run), where it is a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("asm-corpus")
}

fn on_path(tool: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(tool).is_file()))
}

fn refs_of(text: &str) -> Vec<String> {
    text.lines()
        .find_map(|l| l.trim().strip_prefix("; compat:"))
        .map(|r| r.split_whitespace().map(str::to_string).collect())
        .unwrap_or_default()
}

/// Run a reference assembler on `file` (in the corpus directory); its image.
fn reference(tool: &str, file: &str, out: &Path) -> Result<Vec<u8>, String> {
    let _ = std::fs::remove_file(out);
    let mut cmd = Command::new(tool);
    match tool {
        "pasmo" => cmd.arg(file).arg(out),
        "z80asm" => cmd.arg("-o").arg(out).arg(file),
        _ => return Err(format!("unknown reference `{tool}`")),
    };
    let o = cmd.current_dir(corpus()).output().map_err(|e| format!("{tool}: {e}"))?;
    let stderr = String::from_utf8_lossy(&o.stderr);
    if !o.status.success() || stderr.contains("error") || stderr.contains("ERROR") {
        return Err(format!(
            "{tool} rejected {file}:\n{stderr}{}",
            String::from_utf8_lossy(&o.stdout)
        ));
    }
    std::fs::read(out).map_err(|e| format!("{tool} wrote no image for {file}: {e}"))
}

#[test]
fn corpus_matches_reference_assemblers_byte_for_byte() {
    let require = std::env::var("ROBO80_REQUIRE_DATA").is_ok_and(|v| v == "1");
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus())
        .expect("tests/asm-corpus exists")
        .map(|e| e.expect("readable corpus directory").path())
        .filter(|p| p.extension().is_some_and(|x| x == "asm"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "corpus files: {files:?}");
    let scratch = std::env::temp_dir().join(format!("robo80-asm-compat-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let (mut compared, mut skipped, mut failures) = (0, Vec::new(), Vec::new());
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(path).unwrap();
        let refs = refs_of(&text);
        assert!(!refs.is_empty(), "{name} has no `; compat:` line");
        let ours = match robo80_rom::assemble_file(path) {
            Ok(a) => a.rom.image,
            Err(e) => {
                failures.push(format!("robo80 rejected {name}:\n{}", e.render()));
                continue;
            }
        };
        for tool in &refs {
            if !on_path(tool) {
                skipped.push(format!("{tool} for {name}"));
                continue;
            }
            match reference(tool, &name, &scratch.join(format!("{name}.{tool}.bin"))) {
                Ok(theirs) if theirs == ours => compared += 1,
                Ok(theirs) => {
                    let at = theirs
                        .iter()
                        .zip(&ours)
                        .position(|(a, b)| a != b)
                        .unwrap_or(theirs.len().min(ours.len()));
                    failures.push(format!(
                        "{name}: robo80 and {tool} differ at offset {at:#06X} (lengths {} and {})",
                        ours.len(),
                        theirs.len()
                    ));
                }
                Err(e) => failures.push(e),
            }
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    println!(
        "asm compat: {compared} image comparisons identical over {} corpus files",
        files.len()
    );
    if !skipped.is_empty() {
        println!("asm compat: SKIPPED (reference not on PATH): {}", skipped.join(", "));
        assert!(
            !require,
            "ROBO80_REQUIRE_DATA=1 but references are missing: {}",
            skipped.join(", ")
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A small deterministic generator (xorshift64*), so the programs are the same every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
}

/// Which instruction forms a reference accepts, and how it spells them.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Dialect {
    /// Documented forms only: both references.
    Common,
    /// Plus IXH/IXL/IYH/IYL and SLL.
    Pasmo,
    /// Plus SLI (for SLL), IN F,(C) and OUT (C),0.
    Z80asm,
}

/// Canonical instructions with random operands, as robo80's disassembler spells them;
/// relative jumps rewritten as `$+n` so they stay valid wherever they land.
fn random_program(rng: &mut Rng, lines: usize, dialect: Dialect) -> String {
    // From 100h, so that no backward jump reaches below address 0 (pasmo rejects those).
    let mut src = String::from("        org 100h\n");
    let mut n = 0;
    while n < lines {
        let bytes: Vec<u8> = (0..4).map(|_| rng.next() as u8).collect();
        let (len, text) = robo80_rom::decode(&bytes, 0, &robo80_rom::disasm::no_labels);
        let halves = ["IXH", "IXL", "IYH", "IYL"].iter().any(|u| text.contains(u));
        let sll = text.starts_with("SLL");
        let in_out = text == "IN F,(C)" || text == "OUT (C),0";
        let ddcb_copy = bytes[0] & 0xDF == 0xDD && bytes[1] == 0xCB && bytes[3] & 7 != 6;
        let accepted = match dialect {
            Dialect::Common => !(halves || sll || in_out || ddcb_copy),
            Dialect::Pasmo => !(in_out || ddcb_copy),
            Dialect::Z80asm => !(halves || ddcb_copy),
        };
        if text.starts_with("DB ") || !accepted {
            continue;
        }
        let text = if text.starts_with("JR") || text.starts_with("DJNZ") {
            let e = bytes[len - 1] as i8 as i32 + 2;
            let cut = text.rfind([' ', ',']).map_or(0, |k| k + 1);
            format!("{}$+({e})", &text[..cut])
        } else if sll && dialect == Dialect::Z80asm {
            text.replacen("SLL", "SLI", 1)
        } else {
            text
        };
        src.push_str(&format!("        {text}\n"));
        n += 1;
    }
    src
}

#[test]
fn random_programs_match_reference_assemblers_byte_for_byte() {
    let require = std::env::var("ROBO80_REQUIRE_DATA").is_ok_and(|v| v == "1");
    let tools: Vec<&str> = ["pasmo", "z80asm"].into_iter().filter(|t| on_path(t)).collect();
    if tools.len() < 2 {
        println!("asm compat: SKIPPED random programs (pasmo and z80asm not both on PATH)");
        assert!(!require, "ROBO80_REQUIRE_DATA=1 but pasmo/z80asm are missing");
        return;
    }
    let scratch = std::env::temp_dir().join(format!("robo80-asm-random-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let mut rng = Rng(0x5EED_1998);
    let mut failures = Vec::new();
    let programs = 50;
    let runs = [
        (Dialect::Common, vec!["pasmo", "z80asm"]),
        (Dialect::Pasmo, vec!["pasmo"]),
        (Dialect::Z80asm, vec!["z80asm"]),
    ];
    for (dialect, tools) in &runs {
        for p in 0..programs {
            let src = random_program(&mut rng, 200, *dialect);
            let name = format!("random-{dialect:?}-{p}");
            let file = scratch.join(format!("{name}.asm"));
            std::fs::write(&file, &src).unwrap();
            let ours =
                robo80_rom::assemble_file(&file).map(|a| a.rom.image).map_err(|e| e.render());
            for tool in tools {
                let out = scratch.join(format!("{name}.{tool}.bin"));
                let mut cmd = Command::new(tool);
                if *tool == "pasmo" {
                    cmd.arg(&file).arg(&out);
                } else {
                    cmd.arg("-o").arg(&out).arg(&file);
                }
                let o = cmd.output().expect("run reference");
                let stderr = String::from_utf8_lossy(&o.stderr);
                let clean =
                    o.status.success() && !stderr.contains("error") && !stderr.contains("ERROR");
                let theirs = clean.then(|| std::fs::read(&out).ok()).flatten();
                match (&ours, theirs) {
                    (Ok(a), Some(b)) if *a == b => {}
                    (Ok(a), Some(b)) => {
                        let at = a.iter().zip(&b).position(|(x, y)| x != y).unwrap_or(0);
                        failures.push(format!("{name}: robo80 and {tool} differ at {at:#06X}"));
                    }
                    (Err(e), _) => failures.push(format!("{name}: robo80 rejected it:\n{e}")),
                    (Ok(_), None) => {
                        failures.push(format!("{name}: {tool} rejected it:\n{stderr}"))
                    }
                }
            }
        }
    }
    if failures.is_empty() {
        let _ = std::fs::remove_dir_all(&scratch);
    }
    println!(
        "asm compat: {} random programs of 200 instructions: {programs} documented-only vs pasmo and z80asm, {programs} with pasmo's undocumented forms vs pasmo, {programs} with z80asm's vs z80asm",
        3 * programs
    );
    assert!(failures.is_empty(), "(kept in {})\n{}", scratch.display(), failures.join("\n"));
}
