//! `asm-learner/include/hw.inc`, the firmware's names for the learning robot's memory, ports,
//! bits and interrupt chain, generated from the code's own tables (the memory map of
//! [`super::memory`], the port map, register tables and interrupt chain of
//! [`robo80_peripherals::portmap`]), so firmware and emulator cannot drift apart. The test
//! `emu/tests/board_hw_inc.rs` fails when the committed file differs from [`generate`]; run it
//! with `ROBO80_BLESS_DOCS=1` to rewrite the file.
//!
//! Names, for a device with prefix `P` (`TMR` for the timer):
//! - `P_REG`: the port of register `REG` (base + offset);
//! - `P_FIELD`: the bits of field `FIELD` (a mask; whole-byte fields have none);
//! - `P_FIELD_SHIFT`: the lowest bit of a field of two to seven bits;
//! - `P_FIELD_VALUE`: a named value of a field, shifted into place (`MOTOR_MODE_FWD` = 40h);
//! - `SRC_DEV`, `SRC_DEVn`: chain positions (`n` = the line of a device with several);
//! - [`LEGACY`]: the older names the firmware used before the file was generated.
//!
//! A field that several registers of one device share (the timer's four `CTRLn`) is named
//! once.

use super::memory::{RAM_SIZE, RAM_START};
use robo80_peripherals::portmap::{irq_symbol, LEARNER_IRQS, LEARNER_PORTS};
use robo80_peripherals::regs::Field;
use std::fmt::Write as _;

/// Where the file lives, relative to the workspace root.
pub const PATH: &str = "asm-learner/include/hw.inc";

/// Names kept from the hand-written `hw.inc` (firmware and course labs use them): (name, the
/// generated name whose value it has).
pub const LEGACY: [(&str, &str); 7] = [
    ("SONAR_FORWARD", "SONAR_SET_FORWARD"),
    ("SONAR_LEFT", "SONAR_SET_LEFT"),
    ("SONAR_RIGHT", "SONAR_SET_RIGHT"),
    ("MODE_COAST", "MOTOR_MODE_COAST"),
    ("MODE_FWD", "MOTOR_MODE_FWD"),
    ("MODE_REV", "MOTOR_MODE_REV"),
    ("MODE_BRAKE", "MOTOR_MODE_BRAKE"),
];

/// One `equ` line.
struct Equ {
    name: String,
    value: u32,
    hex: bool,
    comment: String,
}

/// A number as the assembler reads it: `0F0h` (a leading digit) or decimal.
fn number(value: u32, hex: bool) -> String {
    if !hex {
        return value.to_string();
    }
    let h = format!("{value:02X}h");
    if h.starts_with(|c: char| c.is_ascii_alphabetic()) {
        format!("0{h}")
    } else {
        h
    }
}

fn bits(f: &Field) -> String {
    if f.width == 1 {
        format!("bit {}", f.lsb)
    } else {
        format!("bits {}..{}", f.lsb + f.width - 1, f.lsb)
    }
}

fn access(f: &Field) -> &'static str {
    use robo80_peripherals::regs::Access;
    match f.access {
        Access::R => "R",
        Access::W => "W",
        Access::RW => "RW",
        Access::W1C => "W1C",
    }
}

/// Lines of a section, aligned.
fn section(out: &mut String, title: &str, equs: &[Equ]) {
    let _ = writeln!(out, "\n; ---- {title}");
    let width = equs.iter().map(|e| e.name.len()).max().unwrap_or(0);
    for e in equs {
        let value = number(e.value, e.hex);
        let line = format!("{:<width$} equ {value}", e.name);
        if e.comment.is_empty() {
            let _ = writeln!(out, "{line}");
        } else {
            let _ = writeln!(out, "{line:<width2$} ; {}", e.comment, width2 = width + 10);
        }
    }
}

/// The whole file, or a description of a name the tables give two values.
pub fn generate() -> Result<String, String> {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "; hw.inc: the learning robot's memory, ports, bits and interrupt chain, for firmware in
; Z80 assembly. GENERATED from the emulator's tables by emu/src/board/hw_inc.rs: do not edit.
; A test (emu/tests/board_hw_inc.rs) fails when this file differs from the tables; regenerate
; with: ROBO80_BLESS_DOCS=1 cargo test -p robo80-emu --release --test board_hw_inc
; docs/hardware.md has the bit diagrams. Names (P = the device's prefix):
;   P_REG          port of register REG
;   P_FIELD        bits of FIELD (a mask; whole-byte fields have none)
;   P_FIELD_SHIFT  lowest bit of a field of several bits
;   P_FIELD_VALUE  a named value of FIELD, shifted into place
;   SRC_DEV(n)     position in the interrupt chain (0 = highest priority; n = the line)"
    );
    let mut all: Vec<(String, u32)> = Vec::new();
    let emit = |out: &mut String, all: &mut Vec<(String, u32)>, title: &str, equs: Vec<Equ>| {
        all.extend(equs.iter().map(|e| (e.name.clone(), e.value)));
        section(out, title, &equs);
    };

    emit(
        &mut out,
        &mut all,
        "memory",
        vec![
            Equ {
                name: "RAM_START".into(),
                value: RAM_START.into(),
                hex: true,
                comment: "62256 SRAM".into(),
            },
            Equ { name: "RAM_SIZE".into(), value: RAM_SIZE as u32, hex: true, comment: "".into() },
        ],
    );

    for block in &LEARNER_PORTS {
        let p = block.asm_prefix;
        let regs = block.registers.registers;
        let last = regs.iter().map(|r| r.offset).max().unwrap_or(0);
        let mut equs = Vec::new();
        for r in regs {
            equs.push(Equ {
                name: format!("{p}_{}", r.name),
                value: (block.base + r.offset).into(),
                hex: true,
                comment: r.doc.into(),
            });
        }
        let mut seen: Vec<&str> = Vec::new();
        for r in regs {
            for f in r.fields.iter().filter(|f| f.width < 8) {
                if seen.contains(&f.name) {
                    continue;
                }
                seen.push(f.name);
                let shared = regs.iter().filter(|o| o.fields.iter().any(|g| g.name == f.name));
                let reg_names: Vec<&str> = shared.map(|o| o.name).collect();
                let where_ = match reg_names.len() {
                    0 | 1 => r.name.to_string(),
                    2 => reg_names.join("/"),
                    n => format!("{}..{}", reg_names[0], reg_names[n - 1]),
                };
                equs.push(Equ {
                    name: format!("{p}_{}", f.name),
                    value: f.mask().into(),
                    hex: true,
                    comment: format!("{where_} {} ({}): {}", bits(f), access(f), f.doc),
                });
                if f.width > 1 {
                    equs.push(Equ {
                        name: format!("{p}_{}_SHIFT", f.name),
                        value: f.lsb.into(),
                        hex: false,
                        comment: "".into(),
                    });
                }
                for v in f.values {
                    equs.push(Equ {
                        name: format!("{p}_{}_{}", f.name, v.name),
                        value: f.put(0, v.value).into(),
                        hex: true,
                        comment: format!("{} = {}", f.name, v.value),
                    });
                }
            }
        }
        let title = format!(
            "{}: {}, ports {}-{}",
            block.device.name(),
            block.registers.title,
            number(block.base.into(), true),
            number((block.base + last).into(), true)
        );
        emit(&mut out, &mut all, &title, equs);
    }

    let chain = LEARNER_IRQS
        .iter()
        .map(|q| Equ {
            name: irq_symbol(q),
            value: q.source.into(),
            hex: false,
            comment: format!("{} line {}: {}", q.device.name(), q.line, q.why),
        })
        .collect();
    emit(&mut out, &mut all, "interrupt chain (vector = VBASE<<4 | source<<1)", chain);

    let mut legacy = Vec::new();
    for (old, new) in LEGACY {
        let value = all
            .iter()
            .find(|(n, _)| n == new)
            .map(|&(_, v)| v)
            .ok_or_else(|| format!("hw.inc: legacy name {old}: no {new} in the tables"))?;
        legacy.push(Equ { name: old.into(), value, hex: true, comment: format!("= {new}") });
    }
    emit(&mut out, &mut all, "older names, kept for existing firmware", legacy);

    for (i, (n, v)) in all.iter().enumerate() {
        if let Some((_, w)) = all[..i].iter().find(|(m, _)| m == n) {
            return Err(format!("hw.inc: {n} would be both {w} and {v}"));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_the_assembler_wants() {
        assert_eq!(number(0x80, true), "80h");
        assert_eq!(number(0xC0, true), "0C0h");
        assert_eq!(number(0x0E, true), "0Eh");
        assert_eq!(number(0x8000, true), "8000h");
        assert_eq!(number(5, false), "5");
    }
}
