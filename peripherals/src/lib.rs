//! robo80-peripherals: devices of the learning robot and the Seven Dwarf.
