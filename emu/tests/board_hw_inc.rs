//! `asm-learner/include/hw.inc` (the firmware's port names) agrees with the board's tables.

use robo80_peripherals::portmap::{LEARNER_IRQS, LEARNER_PORTS};
use std::collections::BTreeMap;

fn equates() -> BTreeMap<String, i64> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../asm-learner/include/hw.inc");
    let src = format!("{}\n org 0\n nop\n", std::fs::read_to_string(path).unwrap());
    let asm = robo80_rom::assemble_str("hw.inc", &src).unwrap_or_else(|e| panic!("{e}"));
    asm.rom.symbols.iter().map(|s| (s.name.to_uppercase(), s.value)).collect()
}

fn port_of(device: &str, register: &str) -> i64 {
    let block = LEARNER_PORTS.iter().find(|b| b.device == device).unwrap();
    let reg = block.registers.registers.iter().find(|r| r.name == register).unwrap();
    (block.base + reg.offset) as i64
}

#[test]
fn port_names_match_the_port_map() {
    let eq = equates();
    let cases = [
        ("INTC_VECTOR", "intc", "VECTOR"),
        ("INTC_ENABLE", "intc", "ENABLE"),
        ("INTC_PENDING", "intc", "PENDING"),
        ("INTC_IN_SERVICE", "intc", "IN_SERVICE"),
        ("TMR_CTRL0", "timer", "CTRL0"),
        ("TMR_TC0", "timer", "TC0"),
        ("TMR_COUNT0", "timer", "COUNT0"),
        ("TMR_STATUS0", "timer", "STATUS0"),
        ("TMR_CTRL1", "timer", "CTRL1"),
        ("TMR_TC1", "timer", "TC1"),
        ("TMR_STATUS1", "timer", "STATUS1"),
        ("TMR_CTRL2", "timer", "CTRL2"),
        ("TMR_TC2", "timer", "TC2"),
        ("TMR_STATUS2", "timer", "STATUS2"),
        ("SONAR_CTRL", "sonar", "CTRL"),
        ("SONAR_STATUS", "sonar", "STATUS"),
        ("SONAR_RANGE_LO", "sonar", "RANGE_LO"),
        ("SONAR_RANGE_HI", "sonar", "RANGE_HI"),
        ("MOTOR_LEFT", "motor", "LEFT"),
        ("MOTOR_RIGHT", "motor", "RIGHT"),
        ("MOTOR_FAULTS", "motor", "FAULTS"),
        ("IR_DATA", "ir", "DATA"),
        ("IR_STATUS", "ir", "STATUS"),
        ("IR_CTRL", "ir", "CTRL"),
        ("IR_CHANNEL", "ir", "CHANNEL"),
        ("PANEL_SWITCHES", "panel", "SWITCHES"),
        ("PANEL_LEDS", "panel", "LEDS"),
    ];
    for (name, device, register) in cases {
        assert_eq!(eq.get(name), Some(&port_of(device, register)), "{name}");
    }
}

#[test]
fn bit_names_match_the_register_fields() {
    let eq = equates();
    let field_mask = |device: &str, register: &str, field: &str| -> i64 {
        let block = LEARNER_PORTS.iter().find(|b| b.device == device).unwrap();
        let reg = block.registers.registers.iter().find(|r| r.name == register).unwrap();
        let f = reg.fields.iter().find(|f| f.name == field).unwrap_or_else(|| panic!("{field}"));
        (((1u16 << f.width) - 1) << f.lsb) as i64
    };
    let cases = [
        ("SONAR_IE", "sonar", "CTRL", "IE"),
        ("SONAR_HOLD_MIN", "sonar", "CTRL", "HOLD_MIN"),
        ("SONAR_START", "sonar", "CTRL", "START"),
        ("SONAR_BUSY", "sonar", "STATUS", "BUSY"),
        ("SONAR_DONE", "sonar", "STATUS", "DONE"),
        ("SONAR_TIMEOUT", "sonar", "STATUS", "TIMEOUT"),
        ("IR_RX_FULL", "ir", "STATUS", "RX_FULL"),
        ("IR_OVERRUN", "ir", "STATUS", "OVERRUN"),
        ("IR_FRAMING", "ir", "STATUS", "FRAMING"),
        ("IR_TX_EMPTY", "ir", "STATUS", "TX_EMPTY"),
        ("IR_TX_IDLE", "ir", "STATUS", "TX_IDLE"),
        ("IR_CARRIER", "ir", "STATUS", "CARRIER"),
        ("IR_RX_IE", "ir", "CTRL", "RX_IE"),
        ("IR_TX_IE", "ir", "CTRL", "TX_IE"),
        ("IR_ERR_IE", "ir", "CTRL", "ERR_IE"),
        ("TMR_IE", "timer", "CTRL0", "IE"),
        ("TMR_COUNTER", "timer", "CTRL0", "COUNTER"),
        ("TMR_P256", "timer", "CTRL0", "P256"),
        ("TMR_RUN", "timer", "CTRL0", "RUN"),
        ("TMR_ZC", "timer", "STATUS0", "ZC"),
    ];
    for (name, device, register, field) in cases {
        assert_eq!(eq.get(name), Some(&field_mask(device, register, field)), "{name}");
    }
    for (k, src) in LEARNER_IRQS.iter().enumerate() {
        let name = match (src.device, k) {
            ("ir", _) => "SRC_IR".to_string(),
            ("sonar", _) => "SRC_SONAR".to_string(),
            (_, k) => format!("SRC_TIMER{}", k - 2),
        };
        assert_eq!(eq.get(&name), Some(&(src.source as i64)), "{name}");
    }
}
