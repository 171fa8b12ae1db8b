//! docs/hardware.md must match the code's register, port and interrupt tables. On a
//! difference this fails; `ROBO80_BLESS_DOCS=1 cargo test -p robo80-peripherals --test
//! hardware_doc` rewrites the generated blocks (and only them).

use std::path::PathBuf;

#[test]
fn generated_blocks_in_hardware_md_match_the_code() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/hardware.md");
    let doc = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let want = robo80_peripherals::docs::regenerate(&doc).unwrap_or_else(|e| panic!("{e}"));
    if want == doc {
        return;
    }
    if std::env::var_os("ROBO80_BLESS_DOCS").is_some_and(|v| v == "1") {
        std::fs::write(&path, want).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        return;
    }
    let line = doc
        .lines()
        .zip(want.lines())
        .position(|(a, b)| a != b)
        .map_or(doc.lines().count().min(want.lines().count()) + 1, |i| i + 1);
    panic!(
        "{}:{line}: generated register tables differ from the code; regenerate with \
         `ROBO80_BLESS_DOCS=1 cargo test -p robo80-peripherals --test hardware_doc`",
        path.display()
    );
}
