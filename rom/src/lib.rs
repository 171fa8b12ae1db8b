//! robo80-rom: Z80 assembler, disassembler, ROM images.
