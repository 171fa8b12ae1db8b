//! Every error in a file is reported, each located with file:line:col, the source line, a
//! caret and an "expected ..." message.

use robo80_rom::{assemble_source, MemLoader};

const THREE_ERRORS: &str = "\
; three mistakes, one per line that matters
        org 0
start:  ld a,300
        jr far
        nop
        lx b,c
far     equ 1000h
";

#[test]
fn three_errors_three_located_diagnostics() {
    let e = assemble_source("three.asm", THREE_ERRORS, &MemLoader::default()).unwrap_err();
    let d = &e.diagnostics;
    let locs: Vec<String> = d.errors().map(|x| d.location(x)).collect();
    // Columns counted by hand in THREE_ERRORS above.
    assert_eq!(locs, ["three.asm:3:14", "three.asm:4:12", "three.asm:6:9"]);
    for x in d.errors() {
        assert!(x.message.contains("expected"), "{}", x.message);
    }
    insta::assert_snapshot!(e.render());
}

#[test]
fn parse_errors_on_several_lines_are_all_reported() {
    let src = " ld a,\n db \"open\n ld a,(1+\n ld b,5\n db 1+*2\n";
    let e = assemble_source("p.asm", src, &MemLoader::default()).unwrap_err();
    let d = &e.diagnostics;
    let lines: Vec<String> =
        d.errors().map(|x| d.location(x).split(':').nth(1).unwrap_or("").to_string()).collect();
    assert_eq!(lines, ["1", "2", "3", "5"], "{}", e.render());
}

#[test]
fn errors_inside_includes_and_macros_name_their_origin() {
    let mut l = MemLoader::default();
    l.0.insert("inc.asm".into(), b" nop\n ld a,undefined_thing\n".to_vec());
    let e = assemble_source(
        "main.asm",
        " include \"inc.asm\"\nm macro x\n ld a,x\n endm\n m 999\n",
        &l,
    )
    .unwrap_err();
    let r = e.render();
    assert!(r.contains("inc.asm:2:7"), "{r}");
    assert!(r.contains("in expansion of macro `m` at main.asm:5"), "{r}");
}

#[test]
fn recursion_is_bounded() {
    let mut l = MemLoader::default();
    l.0.insert("self.asm".into(), b" include \"self.asm\"\n".to_vec());
    let e = assemble_source("self.asm", " include \"self.asm\"\n", &l).unwrap_err();
    assert!(e.render().contains("INCLUDE nested deeper"), "{}", e.render());
    let e =
        assemble_source("m.asm", "r macro\n r\n endm\n r\n", &MemLoader::default()).unwrap_err();
    assert!(e.render().contains("macros nested deeper"), "{}", e.render());
    // Exponential expansion stops at the line budget.
    let bomb = "a macro\n nop\n nop\n endm\nb macro\n a\n a\n a\n a\n endm\nc macro\n b\n b\n b\n b\n endm\nd macro\n c\n c\n c\n c\n endm\ne macro\n d\n d\n d\n d\n endm\nf macro\n e\n e\n e\n e\n endm\ng macro\n f\n f\n f\n f\n endm\nh macro\n g\n g\n g\n g\n endm\ni macro\n h\n h\n h\n h\n endm\n i\n";
    let e = assemble_source("bomb.asm", bomb, &MemLoader::default()).unwrap_err();
    assert!(
        e.render().contains("lines in one pass") || e.render().contains("64 KiB"),
        "{}",
        e.render()
    );
}

#[test]
fn a_condition_without_a_target_says_so() {
    let e =
        assemble_source("c.asm", " jp nz\n call pe\n jr z\n", &MemLoader::default()).unwrap_err();
    let d = &e.diagnostics;
    assert_eq!(d.error_count(), 3, "{}", e.render());
    assert!(d.errors().all(|x| x.message.contains("this is a condition")), "{}", e.render());
}
