; robo80 compatibility corpus: expressions, number formats and the `(expr)` operand rule
; compat: pasmo z80asm

VALUE:  equ 1234h
        org 0
        ; number formats
        db 10, 0Ah, 0ah, 0x0A, $0A, 1010b, %1010, 12o, 12q
        dw 0FFFFh, $ffff, 0xffff, 65535, 1111111111111111b
        ; characters
        db 'a', "b", 'a'+1, "A"-'A'
        ; precedence and operators
        db 1+2*3, (1+2)*3, 10/3, 10-2-3, 2*3+4*5
        db 1<<4, 80h>>3, 0F0h|0Fh, ~-2
        db -1, -(2), +3, -(-4)
        dw VALUE+1, VALUE-1, VALUE*2, VALUE/2, VALUE>>8, VALUE-VALUE/256*256
        dw $, $+10, ($+4)*2
        ; `(expr)` is memory where a memory form exists, an expression elsewhere
        ld a,(5)
        ld a,1+(5)
        ld a,0+(2)*3
        ld hl,(VALUE)
        ld hl,VALUE
        ld (VALUE),hl
        ld (ix+(2)*3),7
        ld a,(ix+2-1)
        ld (iy-(1+1)),a
        jp (hl)
        out (0FEh),a
        in a,(0FEh)
        db (1)+2
        ; limits that are in range
        ld a,255
        ld a,-128
        ld hl,-32768
        ld a,(ix+127)
        ld a,(ix-128)
