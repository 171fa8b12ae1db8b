//! Encodings checked against the Zilog Z80 CPU User Manual (UM0080) opcode tables and, for the
//! undocumented forms, Sean Young's "The Undocumented Z80 Documented" (v0.91).

use robo80_rom::{assemble_source, MemLoader};

const CASES: &[(&str, &[u8])] = &[
    ("nop", &[0x00]),
    ("ld bc,1234h", &[0x01, 0x34, 0x12]),
    ("ld (bc),a", &[0x02]),
    ("inc bc", &[0x03]),
    ("ex af,af'", &[0x08]),
    ("add hl,bc", &[0x09]),
    ("djnz $", &[0x10, 0xFE]),
    ("jr $", &[0x18, 0xFE]),
    ("jr nc,$+4", &[0x30, 0x02]),
    ("ld hl,(1234h)", &[0x2A, 0x34, 0x12]),
    ("ld (1234h),a", &[0x32, 0x34, 0x12]),
    ("ld a,(hl)", &[0x7E]),
    ("halt", &[0x76]),
    ("add a,b", &[0x80]),
    ("sub (hl)", &[0x96]),
    ("sub a,c", &[0x91]),
    ("cp 5", &[0xFE, 0x05]),
    ("xor a", &[0xAF]),
    ("ret nz", &[0xC0]),
    ("ret m", &[0xF8]),
    ("pop af", &[0xF1]),
    ("jp 1234h", &[0xC3, 0x34, 0x12]),
    ("jp pe,1234h", &[0xEA, 0x34, 0x12]),
    ("out (0FEh),a", &[0xD3, 0xFE]),
    ("in a,(0FEh)", &[0xDB, 0xFE]),
    ("ex (sp),hl", &[0xE3]),
    ("ex de,hl", &[0xEB]),
    ("rst 38h", &[0xFF]),
    ("rst 8", &[0xCF]),
    ("call z,1234h", &[0xCC, 0x34, 0x12]),
    ("push ix", &[0xDD, 0xE5]),
    ("ld ix,1234h", &[0xDD, 0x21, 0x34, 0x12]),
    ("ld (ix+5),a", &[0xDD, 0x77, 0x05]),
    ("ld h,(ix+5)", &[0xDD, 0x66, 0x05]),
    ("ld (iy-1),7", &[0xFD, 0x36, 0xFF, 0x07]),
    ("ld a,(ix)", &[0xDD, 0x7E, 0x00]),
    ("bit 7,(ix+3)", &[0xDD, 0xCB, 0x03, 0x7E]),
    ("set 0,(iy+0)", &[0xFD, 0xCB, 0x00, 0xC6]),
    ("rlc (ix+5),b", &[0xDD, 0xCB, 0x05, 0x00]),
    ("res 0,(ix+1),a", &[0xDD, 0xCB, 0x01, 0x87]),
    ("set 7,(iy-2),l", &[0xFD, 0xCB, 0xFE, 0xFD]),
    ("sll a", &[0xCB, 0x37]),
    ("sli b", &[0xCB, 0x30]),
    ("srl (hl)", &[0xCB, 0x3E]),
    ("bit 3,e", &[0xCB, 0x5B]),
    ("ld ixh,5", &[0xDD, 0x26, 0x05]),
    ("ld a,iyl", &[0xFD, 0x7D]),
    ("ld ixl,ixh", &[0xDD, 0x6C]),
    ("ld b,ixl", &[0xDD, 0x45]),
    ("add a,ixh", &[0xDD, 0x84]),
    ("and iyl", &[0xFD, 0xA5]),
    ("inc ixh", &[0xDD, 0x24]),
    ("dec ixl", &[0xDD, 0x2D]),
    ("out (c),0", &[0xED, 0x71]),
    ("in f,(c)", &[0xED, 0x70]),
    ("in (c)", &[0xED, 0x70]),
    ("in b,(c)", &[0xED, 0x40]),
    ("out (c),a", &[0xED, 0x79]),
    ("neg", &[0xED, 0x44]),
    ("retn", &[0xED, 0x45]),
    ("reti", &[0xED, 0x4D]),
    ("im 0", &[0xED, 0x46]),
    ("im 1", &[0xED, 0x56]),
    ("im 2", &[0xED, 0x5E]),
    ("ld a,i", &[0xED, 0x57]),
    ("ld a,r", &[0xED, 0x5F]),
    ("ld i,a", &[0xED, 0x47]),
    ("ld r,a", &[0xED, 0x4F]),
    ("sbc hl,de", &[0xED, 0x52]),
    ("adc hl,sp", &[0xED, 0x7A]),
    ("ld (1234h),bc", &[0xED, 0x43, 0x34, 0x12]),
    ("ld sp,(1234h)", &[0xED, 0x7B, 0x34, 0x12]),
    ("ld (1234h),ix", &[0xDD, 0x22, 0x34, 0x12]),
    ("ldir", &[0xED, 0xB0]),
    ("cpdr", &[0xED, 0xB9]),
    ("otdr", &[0xED, 0xBB]),
    ("rld", &[0xED, 0x6F]),
    ("rrd", &[0xED, 0x67]),
    ("jp (hl)", &[0xE9]),
    ("jp (iy)", &[0xFD, 0xE9]),
    ("ld sp,ix", &[0xDD, 0xF9]),
    ("ex (sp),iy", &[0xFD, 0xE3]),
    ("add ix,ix", &[0xDD, 0x29]),
    ("add iy,sp", &[0xFD, 0x39]),
    ("add ix,de", &[0xDD, 0x19]),
    ("inc (ix+2)", &[0xDD, 0x34, 0x02]),
    ("inc iy", &[0xFD, 0x23]),
    ("LD A,(IX+127)", &[0xDD, 0x7E, 0x7F]),
    ("Ld A,(Iy-128)", &[0xFD, 0x7E, 0x80]),
    ("daa", &[0x27]),
    ("scf", &[0x37]),
    ("exx", &[0xD9]),
    ("di", &[0xF3]),
    ("ei", &[0xFB]),
];

#[test]
fn instructions_encode_as_the_manuals_say() {
    let mut failures = Vec::new();
    for (src, want) in CASES {
        let text = format!("  org 100h\n  {src}\n");
        match assemble_source("t.asm", &text, &MemLoader::default()) {
            Ok(a) if a.rom.image == *want => {}
            Ok(a) => failures.push(format!("{src}: got {:02X?}, want {want:02X?}", a.rom.image)),
            Err(e) => failures.push(format!("{src}: {}", e.render())),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn invalid_combinations_are_rejected() {
    for src in [
        "ld h,ixl",
        "ld ixh,iyl",
        "ld ixh,(ix+1)",
        "ld (hl),(hl)",
        "ld (ix+1),(iy+2)",
        "add ix,hl",
        "add ix,iy",
        "jr po,$",
        "bit 8,a",
        "bit 0,(ix+1),a",
        "rst 7",
        "im 3",
        "out (c),1",
        "in (hl),(c)",
        "ld a,(5)+1",
        "ld hl,(2)*3",
        "in a,(5)+1",
        "ex hl,de",
        "push sp",
        "pop ixh",
        "rlc ixh",
        "ld i,b",
    ] {
        let text = format!("  {src}\n");
        assert!(
            assemble_source("t.asm", &text, &MemLoader::default()).is_err(),
            "{src} was accepted"
        );
    }
}
