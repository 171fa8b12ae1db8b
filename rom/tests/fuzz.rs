//! Bounded, seeded fuzzing inside `cargo test`: random bytes and near-valid source must give
//! Ok or located errors, never a panic or a hang. (The open-ended fuzzer is fuzz/ in the
//! repository root.)

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use robo80_rom::{assemble_with, Limits, MemLoader};

const TOKENS: &[&str] = &[
    " ",
    " ",
    " ",
    ",",
    ",",
    "\n",
    "\n",
    "\n",
    "(",
    ")",
    "+",
    "-",
    "*",
    "/",
    "%",
    "<<",
    ">>",
    "~",
    "'",
    "\"",
    ";",
    ":",
    "$",
    "=",
    "ld",
    "jr",
    "djnz",
    "jp",
    "call",
    "ret",
    "push",
    "pop",
    "add",
    "adc",
    "sbc",
    "bit",
    "set",
    "res",
    "rlc",
    "sll",
    "in",
    "out",
    "ex",
    "im",
    "rst",
    "a",
    "b",
    "c",
    "hl",
    "ix",
    "iy",
    "ixh",
    "(hl)",
    "(ix+",
    "(c)",
    "af'",
    "nz",
    "0",
    "1",
    "7",
    "255",
    "256",
    "0FFh",
    "$FF",
    "0x",
    "%10",
    "99999999999999",
    "label",
    ".local",
    "org",
    "db",
    "dw",
    "ds",
    "equ",
    "defl",
    "if",
    "else",
    "endif",
    "macro",
    "endm",
    "include",
    "incbin",
    "align",
    "assert",
    "end",
    "\"x.asm\"",
    "65535",
    "\u{e9}",
    "\t",
];

fn loader() -> MemLoader {
    let mut l = MemLoader::default();
    l.0.insert("x.asm".into(), b" include \"x.asm\"\n db 1\n".to_vec());
    l
}

fn check(src: &str) -> Result<(), TestCaseError> {
    let r = assemble_with("fuzz.asm", Some(src), &loader(), Limits::default());
    if let Err(e) = r {
        // Every error is located in a file the assembler read.
        for d in e.diagnostics.errors() {
            prop_assert!(d.file < e.diagnostics.files.len());
            prop_assert!(d.span.start <= e.diagnostics.files[d.file].text.len());
        }
        let _ = e.render();
    }
    Ok(())
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 300,
        rng_seed: RngSeed::Fixed(0x80_1998),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        check(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn near_valid_source_never_panics(toks in proptest::collection::vec(0..TOKENS.len(), 0..120)) {
        let src: String = toks.iter().map(|&i| TOKENS[i]).collect();
        check(&src)?;
    }
}
