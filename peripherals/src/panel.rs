//! The learning robot's front panel: four mode-select switches (input) and four LEDs (output).
//! Parts: a 74HC244 buffer reads the DIP switches (pulled up, a closed switch reads 1 through
//! the inverting 74HC240 variant), a 74HC374 latch drives the LEDs.

use crate::device::Device;
use crate::regs::{Access, Field, Register, RegisterBlock};

/// Register table.
pub static REGISTERS: RegisterBlock = RegisterBlock {
    device: "panel",
    title: "Mode switches and LEDs",
    registers: &[
        Register {
            offset: 0,
            name: "SWITCHES",
            doc: "mode-select switches (1 = closed)",
            fields: &[Field::new("MODE", 0, 4, Access::R, "switch 3..0")],
        },
        Register {
            offset: 1,
            name: "LEDS",
            doc: "LED latch (1 = lit)",
            fields: &[Field::new("LED", 0, 4, Access::RW, "LED 3..0")],
        },
    ],
};

/// Switches and LEDs.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Panel {
    switches: u8,
    leds: u8,
}

impl Panel {
    pub const SWITCHES: u8 = 0;
    pub const LEDS: u8 = 1;

    pub fn new(switches: u8) -> Self {
        Panel { switches: switches & 0x0F, leds: 0 }
    }

    /// Physical input: the switch positions (low 4 bits).
    pub fn set_switches(&mut self, switches: u8) {
        self.switches = switches & 0x0F;
    }

    /// Physical output: the lit LEDs (low 4 bits).
    pub fn leds(&self) -> u8 {
        self.leds
    }
}

impl Device for Panel {
    fn registers(&self) -> &'static RegisterBlock {
        &REGISTERS
    }
    fn read(&mut self, offset: u8, _now_t: u64) -> u8 {
        match offset {
            Self::SWITCHES => self.switches,
            Self::LEDS => self.leds,
            _ => 0xFF,
        }
    }
    fn write(&mut self, offset: u8, value: u8, _now_t: u64) {
        if offset == Self::LEDS {
            self.leds = REGISTERS.registers[1].apply_write(self.leds, value);
        }
    }
    fn advance_to(&mut self, _now_t: u64) {}
    fn next_event_t(&self) -> Option<u64> {
        None
    }
    fn irq(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switches_in_leds_out() {
        let mut p = Panel::new(0xFA);
        assert_eq!(p.read(Panel::SWITCHES, 0), 0x0A);
        p.write(Panel::SWITCHES, 0xFF, 0); // read-only
        assert_eq!(p.read(Panel::SWITCHES, 0), 0x0A);
        p.write(Panel::LEDS, 0xF5, 0);
        assert_eq!(p.leds(), 0x05);
        assert_eq!(p.read(7, 0), 0xFF);
    }
}
