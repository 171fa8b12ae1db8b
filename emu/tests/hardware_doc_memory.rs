//! docs/hardware.md's memory map must match the board's own table (`board::memory`). On a
//! difference this fails; `ROBO80_BLESS_DOCS=1` rewrites the generated block.

use robo80_emu::board::memory::memory_map_markdown;
use std::path::PathBuf;

#[test]
fn the_memory_map_in_hardware_md_matches_the_board() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/hardware.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let (begin, end) = ("<!-- BEGIN generated:memory -->", "<!-- END generated:memory -->");
    let b = doc.find(begin).expect("BEGIN generated:memory marker") + begin.len();
    let e = doc[b..].find(end).expect("END generated:memory marker") + b;
    let want = format!("\n{}", memory_map_markdown());
    if doc[b..e] == want {
        return;
    }
    if std::env::var_os("ROBO80_BLESS_DOCS").is_some_and(|v| v == "1") {
        let mut new = doc.clone();
        new.replace_range(b..e, &want);
        std::fs::write(&path, new).unwrap();
        return;
    }
    panic!(
        "{}: the memory map differs from emu::board::memory::MEMORY_MAP; regenerate with \
         `ROBO80_BLESS_DOCS=1 cargo test -p robo80-emu --test hardware_doc_memory`",
        path.display()
    );
}
