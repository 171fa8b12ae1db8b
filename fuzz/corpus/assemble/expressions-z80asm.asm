; robo80 compatibility corpus: operators z80asm has and pasmo lacks
; compat: z80asm

        org 0
        db 5^3, 0FFh^55h, ~0F0h&0FFh, (1)+(2)
        db 0F0h&3Ch, ~0FEh&0FFh, (1234h>>8)&0FFh
later:  db later & 0FFh
