//! Round-trip properties over every opcode form:
//! * for each canonical encoding, assemble(disassemble(bytes)) == bytes and
//!   disassemble(assemble(text)) == text;
//! * for any byte string, assembling the disassembly gives back the same bytes.

use proptest::prelude::*;
use robo80_rom::{assemble_source, decode, disasm::no_labels, to_source, MemLoader};

fn asm(src: &str) -> Vec<u8> {
    match assemble_source("t.asm", src, &MemLoader::default()) {
        Ok(a) => a.rom.image,
        Err(e) => panic!("{src}\n{}", e.render()),
    }
}

/// Every opcode position: unprefixed, CB, ED, DD/FD + any, DDCB/FDCB + any, each followed by
/// operand bytes.
fn all_forms() -> Vec<Vec<u8>> {
    let mut v = Vec::new();
    let tail = [0x85, 0x34, 0x12, 0x99];
    for op in 0..=255u8 {
        v.push(vec![op]);
        v.push(vec![0xCB, op]);
        v.push(vec![0xED, op]);
        v.push(vec![0xDD, op]);
        v.push(vec![0xFD, op]);
        v.push(vec![0xDD, 0xCB, 0x05, op]);
        v.push(vec![0xFD, 0xCB, 0xFB, op]);
    }
    for s in &mut v {
        s.extend_from_slice(&tail);
    }
    v
}

#[test]
fn every_canonical_form_round_trips_both_ways() {
    let mut canonical = 0;
    let mut as_db = 0;
    for bytes in all_forms() {
        let (len, text) = decode(&bytes, 0x4000, &no_labels);
        let want = &bytes[..len];
        let got = asm(&format!("  org 4000h\n  {text}\n"));
        assert_eq!(got, want, "`{text}` assembled to {got:02X?}, disassembled from {want:02X?}");
        if text.starts_with("DB ") {
            as_db += 1;
            continue;
        }
        canonical += 1;
        let (len2, again) = decode(&got, 0x4000, &no_labels);
        assert_eq!((len2, again.as_str()), (got.len(), text.as_str()));
    }
    // Counted by hand from the opcode maps (Young, "The Undocumented Z80 Documented"):
    // unprefixed 256 less `ED 85` (undefined) = 255; CB 256; ED: 64 in x=1 less 22 mirrors
    // (2 LD HL forms, 7 NEG, 6 RETN, 5 IM, ED 77/7F) plus 16 block ops = 58;
    // DD and FD: 86 each where the prefix matters (4 ADD, 11 HL-pair/H/L, 3 (HL), 38 LD,
    // 24 ALU, E1 E3 E5 E9 F9, CB) = 172; DDCB/FDCB: 256 less 56 BIT forms with z != 6 = 400.
    assert_eq!(canonical, 255 + 256 + 58 + 172 + 400);
    println!("{canonical} canonical forms, {as_db} printed as DB");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha, ..ProptestConfig::default() })]

    #[test]
    fn any_bytes_reassemble_to_themselves(bytes in proptest::collection::vec(any::<u8>(), 0..80), org in 0u16..0xFF00) {
        let src = to_source(&bytes, org, &no_labels);
        let out = assemble_source("t.asm", &src, &MemLoader::default());
        let a = out.map_err(|e| TestCaseError::fail(format!("{src}\n{}", e.render())))?;
        prop_assert_eq!(&a.rom.image, &bytes, "{}", src);
        if !bytes.is_empty() {
            prop_assert_eq!(a.rom.origin, org);
        }
    }
}

#[test]
fn labelled_disassembly_reassembles_even_when_symbols_point_outside_or_inside_code() {
    // LD HL,8000h ; JP 0003h ; CALL 0002h (inside the LD) ; a symbol named like a register.
    let bytes = [0x21, 0x00, 0x80, 0xC3, 0x03, 0x00, 0xCD, 0x02, 0x00, 0xC3, 0x09, 0x00];
    let names = |a: u16| match a {
        0x8000 => Some("RAM_START".to_string()),
        0x0003 => Some("here".to_string()),
        0x0002 => Some("mid".to_string()),
        0x0009 => Some("C".to_string()),
        _ => None,
    };
    let src = to_source(&bytes, 0, &names);
    assert!(src.contains("RAM_START EQU 0x8000"), "{src}");
    assert!(src.contains("mid EQU 0x0002"), "{src}");
    assert!(src.contains("here:\n"), "{src}");
    assert!(src.contains("JP 0x0009"), "{src}");
    assert_eq!(asm(&src), bytes);
}
