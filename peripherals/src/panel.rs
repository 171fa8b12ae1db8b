//! The learning robot's front panel: four mode-select switches (input) and four LEDs (output).
//! Parts: a 74HC244 buffer reads the DIP switches (pulled up, a closed switch reads 1 through
//! the inverting 74HC240 variant), a 74HC374 latch drives the LEDs.

use crate::device::Device;
use crate::regs::RegisterBlock;
use crate::time::Tstates;

/// `SWITCHES` (+0): the mode-select switches.
pub mod switches {
    use crate::regs::{Access, Field, Register};
    pub const MODE: Field = Field::new("MODE", 0, 4, Access::R, "switch 3..0");
    pub const REG: Register =
        Register::new(0, "SWITCHES", "mode-select switches (1 = closed)", &[MODE]);
}

/// `LEDS` (+1): the LED latch.
pub mod leds {
    use crate::regs::{Access, Field, Register};
    pub const LED: Field = Field::new("LED", 0, 4, Access::RW, "LED 3..0");
    pub const REG: Register = Register::new(1, "LEDS", "LED latch (1 = lit)", &[LED]);
}

/// Register table.
pub static REGISTERS: RegisterBlock = RegisterBlock {
    device: "panel",
    title: "Mode switches and LEDs",
    registers: &[switches::REG, leds::REG],
};

/// Switches and LEDs.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Panel {
    switches: u8,
    leds: u8,
}

impl Panel {
    pub const SWITCHES: u8 = switches::REG.offset;
    pub const LEDS: u8 = leds::REG.offset;

    pub fn new(switches: u8) -> Self {
        Panel { switches: switches::MODE.put(0, switches), leds: 0 }
    }

    /// Physical input: the switch positions (low 4 bits).
    pub fn set_switches(&mut self, switches: u8) {
        self.switches = self::switches::MODE.put(0, switches);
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
    fn read(&mut self, offset: u8, _now_t: Tstates) -> u8 {
        match offset {
            Self::SWITCHES => self.switches,
            Self::LEDS => self.leds,
            _ => 0xFF,
        }
    }
    fn write(&mut self, offset: u8, value: u8, _now_t: Tstates) {
        if offset == Self::LEDS {
            self.leds = leds::REG.apply_write(self.leds, value);
        }
    }
    fn advance_to(&mut self, _now_t: Tstates) {}
    fn next_event_t(&self) -> Option<Tstates> {
        None
    }
    fn irq(&self) -> bool {
        false
    }
}

impl Panel {
    /// The saved state (`docs/snapshots.md`).
    pub fn state(&self) -> crate::state::PanelState {
        crate::state::PanelState { switches: self.switches, leds: self.leds }
    }

    /// The panel from a saved state.
    pub fn from_state(s: &crate::state::PanelState) -> Self {
        Panel { switches: s.switches, leds: s.leds }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switches_in_leds_out() {
        let mut p = Panel::new(0xFA);
        assert_eq!(p.read(Panel::SWITCHES, Tstates(0)), 0x0A);
        p.write(Panel::SWITCHES, 0xFF, Tstates(0)); // read-only
        assert_eq!(p.read(Panel::SWITCHES, Tstates(0)), 0x0A);
        p.write(Panel::LEDS, 0xF5, Tstates(0));
        assert_eq!(p.leds(), 0x05);
        assert_eq!(p.read(7, Tstates(0)), 0xFF);
    }
}
