; robo80 compatibility corpus: undocumented SLI, IN F,(C) and OUT (C),0 (z80asm spellings)
; compat: z80asm
; Generated from every canonical opcode form; checked byte for byte against z80asm.
; Not here: the DDCB register-copy forms (RLC (IX+d),r, SET b,(IX+d),r): pasmo rejects them and
; z80asm 1.8 silently drops the register (RLC (IX+5),B gives DD CB 05 06, not DD CB 05 00);
; rom/tests/encodings.rs checks them against Young's tables instead.

        org 0
        IN F,(C)
        OUT (C),0
        SLI (HL)
        SLI (IX+5)
        SLI (IY-5)
        SLI A
        SLI B
        SLI C
        SLI D
        SLI E
        SLI H
        SLI L
