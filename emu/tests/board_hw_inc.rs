//! `asm-learner/include/hw.inc` (the firmware's names) is generated from the board's tables
//! (`robo80_emu::board::hw_inc`): the committed file must be what the tables give, every name
//! must assemble to its table value, and the names the hand-written file had keep their
//! values. On a difference this fails; `ROBO80_BLESS_DOCS=1 cargo test -p robo80-emu
//! --release --test board_hw_inc` rewrites the file.

use robo80_emu::board::hw_inc;
use robo80_peripherals::portmap::{port_block, DeviceId, LEARNER_IRQS};
use std::collections::BTreeMap;
use std::path::PathBuf;

fn path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(hw_inc::PATH)
}

/// The symbols of `text` as our assembler reads them.
fn equates(text: &str) -> BTreeMap<String, i64> {
    let src = format!("{text}\n org 0\n nop\n");
    let asm = robo80_rom::assemble_str("hw.inc", &src).unwrap_or_else(|e| panic!("{e}"));
    asm.rom.symbols.iter().map(|s| (s.name.to_uppercase(), s.value)).collect()
}

#[test]
fn the_committed_hw_inc_is_the_generated_one() {
    let want = hw_inc::generate().unwrap_or_else(|e| panic!("{e}"));
    let path = path();
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    if have == want {
        return;
    }
    if std::env::var_os("ROBO80_BLESS_DOCS").is_some_and(|v| v == "1") {
        std::fs::write(&path, want).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        return;
    }
    let line = have
        .lines()
        .zip(want.lines())
        .position(|(a, b)| a != b)
        .map_or(have.lines().count().min(want.lines().count()) + 1, |i| i + 1);
    panic!(
        "{}:{line}: differs from what the register tables generate; regenerate it with \
         `ROBO80_BLESS_DOCS=1 cargo test -p robo80-emu --release --test board_hw_inc`",
        path.display()
    );
}

/// The values below are copied from the hand-written hw.inc this file replaced (and from
/// docs/hardware.md's port map): firmware and the course labs use these names.
#[test]
fn the_hand_written_names_keep_their_values() {
    let eq = equates(&hw_inc::generate().unwrap());
    let old: [(&str, i64); 69] = [
        ("RAM_START", 0x8000),
        ("RAM_SIZE", 0x8000),
        ("INTC_VECTOR", 0x00),
        ("INTC_ENABLE", 0x01),
        ("INTC_PENDING", 0x02),
        ("INTC_IN_SERVICE", 0x03),
        ("SRC_IR", 0),
        ("SRC_SONAR", 1),
        ("SRC_TIMER0", 2),
        ("SRC_TIMER1", 3),
        ("SRC_TIMER2", 4),
        ("SRC_TIMER3", 5),
        ("TMR_CTRL0", 0x10),
        ("TMR_TC0", 0x11),
        ("TMR_COUNT0", 0x12),
        ("TMR_STATUS0", 0x13),
        ("TMR_CTRL1", 0x14),
        ("TMR_TC1", 0x15),
        ("TMR_STATUS1", 0x17),
        ("TMR_CTRL2", 0x18),
        ("TMR_TC2", 0x19),
        ("TMR_STATUS2", 0x1B),
        ("TMR_IE", 0x80),
        ("TMR_COUNTER", 0x40),
        ("TMR_P256", 0x20),
        ("TMR_RUN", 0x01),
        ("TMR_ZC", 0x01),
        ("SONAR_CTRL", 0x20),
        ("SONAR_STATUS", 0x21),
        ("SONAR_RANGE_LO", 0x22),
        ("SONAR_RANGE_HI", 0x23),
        ("SONAR_IE", 0x80),
        ("SONAR_HOLD_MIN", 0x08),
        ("SONAR_START", 0x04),
        ("SONAR_FORWARD", 0),
        ("SONAR_LEFT", 1),
        ("SONAR_RIGHT", 2),
        ("SONAR_BUSY", 0x80),
        ("SONAR_DONE", 0x40),
        ("SONAR_TIMEOUT", 0x20),
        ("MOTOR_LEFT", 0x30),
        ("MOTOR_RIGHT", 0x31),
        ("MOTOR_FAULTS", 0x32),
        ("MODE_COAST", 0x00),
        ("MODE_FWD", 0x40),
        ("MODE_REV", 0x80),
        ("MODE_BRAKE", 0xC0),
        ("IR_DATA", 0x40),
        ("IR_STATUS", 0x41),
        ("IR_CTRL", 0x42),
        ("IR_CHANNEL", 0x43),
        ("IR_RX_FULL", 0x01),
        ("IR_OVERRUN", 0x02),
        ("IR_FRAMING", 0x04),
        ("IR_TX_EMPTY", 0x08),
        ("IR_TX_IDLE", 0x10),
        ("IR_CARRIER", 0x20),
        ("IR_RX_IE", 0x01),
        ("IR_TX_IE", 0x02),
        ("IR_ERR_IE", 0x04),
        ("PANEL_SWITCHES", 0x50),
        ("PANEL_LEDS", 0x51),
        // new names, by hand from the bit diagrams in docs/hardware.md
        ("MOTOR_MODE", 0xC0),
        ("MOTOR_MODE_SHIFT", 6),
        ("MOTOR_SPEED", 0x0F),
        ("IR_TX_CH", 0x70),
        ("IR_TX_CH_SHIFT", 4),
        ("TMR_CTRL3", 0x1C),
        ("INTC_VBASE", 0xF0),
    ];
    for (name, value) in old {
        assert_eq!(eq.get(name), Some(&value), "{name}");
    }
}

/// Every port and field name assembles to the value of its table entry (the generator and
/// the assembler agree on what the text says).
#[test]
fn every_name_assembles_to_its_table_value() {
    let eq = equates(&hw_inc::generate().unwrap());
    let mut checked = 0;
    for id in DeviceId::ALL {
        let block = port_block(id);
        for r in block.registers.registers {
            let name = format!("{}_{}", block.asm_prefix, r.name);
            assert_eq!(eq.get(&name), Some(&i64::from(block.base + r.offset)), "{name}");
            checked += 1;
            for f in r.fields.iter().filter(|f| f.width < 8) {
                let name = format!("{}_{}", block.asm_prefix, f.name);
                assert_eq!(eq.get(&name), Some(&i64::from(f.mask())), "{name}");
                for v in f.values {
                    let name = format!("{}_{}_{}", block.asm_prefix, f.name, v.name);
                    let placed = i64::from(v.value) << f.lsb;
                    assert_eq!(eq.get(&name), Some(&placed), "{name}");
                }
            }
        }
    }
    assert_eq!(checked, 4 + 16 + 4 + 3 + 4 + 2, "every register of the six devices");
    for q in &LEARNER_IRQS {
        let name = robo80_peripherals::portmap::irq_symbol(q);
        assert_eq!(eq.get(&name), Some(&i64::from(q.source)), "{name}");
    }
}
