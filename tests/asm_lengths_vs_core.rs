//! The disassembler's instruction lengths agree with the CPU core's decoder: for every opcode
//! form, one `step` of the core from the instruction advances PC by the disassembled length
//! (branches are arranged not to be taken, or left out where they always are).

use robo80_emu::{FlatRam, Z80};
use robo80_rom::{decode, disasm::no_labels};

const AT: u16 = 0x4000;

/// Every opcode position, followed by operand bytes.
fn all_forms() -> Vec<Vec<u8>> {
    let tail = [0x85, 0x34, 0x12, 0x99];
    let mut v = Vec::new();
    for op in 0..=255u8 {
        for head in [
            vec![op],
            vec![0xCB, op],
            vec![0xED, op],
            vec![0xDD, op],
            vec![0xFD, op],
            vec![0xDD, 0xCB, 0x05, op],
            vec![0xFD, 0xCB, 0xFB, op],
        ] {
            let mut b = head;
            b.extend_from_slice(&tail);
            v.push(b);
        }
    }
    v
}

fn always_branches(text: &str) -> bool {
    let t = text.split(' ').next().unwrap_or("");
    let has_cond = text.contains(',');
    matches!(t, "RET" | "RETI" | "RETN" | "RST" | "HALT") && !(t == "RET" && text.len() > 3)
        || matches!(t, "JP" | "JR" | "CALL") && !has_cond
}

/// PC after one step from `AT` with flags `f` and BC = `bc`.
fn pc_after(bytes: &[u8], f: u8, bc: u16) -> u16 {
    let mut ram = FlatRam::default();
    ram.load(AT, bytes);
    let mut cpu = Z80::new();
    cpu.regs.pc = AT;
    cpu.regs.sp = 0x8000;
    cpu.regs.set_af(f as u16);
    // Block instructions (BC = 1 for LDIR/CPIR, B = 1 for INIR/OTIR) and DJNZ (B = 1) finish
    // after one round.
    cpu.regs.b = (bc >> 8) as u8;
    cpu.regs.c = bc as u8;
    cpu.step(&mut ram);
    cpu.regs.pc
}

#[test]
fn lengths_agree_with_the_core() {
    let (mut checked, mut skipped) = (0, 0);
    let mut bad = Vec::new();
    for bytes in all_forms() {
        let (len, text) = decode(&bytes, AT, &no_labels);
        // A lone redundant prefix is a DB of one byte; the core folds it into the next
        // instruction, so there is no single step to compare.
        if text.starts_with("DB ") && len == 1 {
            skipped += 1;
            continue;
        }
        if always_branches(&text) {
            skipped += 1;
            continue;
        }
        // ED mirrors printed as DB: RETN copies branch, and ED 63 / ED 6B are 4-byte copies of
        // LD (nn),HL / LD HL,(nn) whose operand bytes the DB leaves to the next lines.
        if matches!(bytes[..len], [0xED, 0x55 | 0x5D | 0x65 | 0x6D | 0x75 | 0x7D | 0x63 | 0x6B]) {
            skipped += 1;
            continue;
        }
        let want = AT.wrapping_add(len as u16);
        // A conditional branch falls through under one of the two flag settings.
        let setups = [(0x00, 0x0100), (0xFF, 0x0100), (0x00, 0x0001), (0xFF, 0x0001)];
        let ok = setups.iter().any(|&(f, bc)| pc_after(&bytes, f, bc) == want);
        if !ok {
            bad.push(format!(
                "{text} ({:02X?}): length {len}, core went to {:04X}",
                &bytes[..len],
                pc_after(&bytes, 0, 0x0100)
            ));
        }
        checked += 1;
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    // 7 x 256 positions in all; checked + skipped covers every one.
    assert_eq!(checked + skipped, 7 * 256);
    // Skipped: 14 unprefixed always-branches (JP, JR, CALL, RET, RETI/RETN via ED, 8 RST,
    // HALT, JP (HL)), JP (IX)/(IY), the lone-prefix DBs and the 8 ED mirrors above.
    println!("{checked} forms checked against the core, {skipped} skipped");
    assert!(checked >= 1400, "checked only {checked}");
}
