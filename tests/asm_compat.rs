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
