; robo80 compatibility corpus: directives both references accept
; compat: pasmo z80asm

; symbols before use, after use, and through EQU chains
COUNT:  equ 4
DOUBLE: equ COUNT*2

        org 100h
start:  ld a,COUNT
        ld hl,later+1
        ld de,later
        jp later
        ld b,DOUBLE
        db 1, 2, 3
        defb 'x', "y", 0
        defm "hello"
        db "mixed", 13, 10, 0
        dw 1234h, start, $
        defw -1, 65535, later-start
        ds 3
        defs 2, 0AAh
        ds 4, 255
        include "defs.inc"
        incbin "blob.bin"
later:  ld a,(later)
        ld (later+1),a
        djnz start+6
here:   jr here
        jr $
        jr $+2
        ld hl,$
        if COUNT > 2
        db 0EEh
        else
        db 0DDh
        endif
        if COUNT - 4
        db 0CCh
        endif
        db later - (later >> 8) * 256, later >> 8
end_of_code:
        end
        db 99h          ; after END: not assembled
