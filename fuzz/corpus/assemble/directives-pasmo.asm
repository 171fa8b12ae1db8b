; robo80 compatibility corpus: macros with parameters, forward EQU, ORG gaps (pasmo)
; compat: pasmo

store   macro addr, value
        ld a,value
        ld (addr),a
        endm

fill3   macro byte
        db byte, byte, byte
        endm

LATE    equ later+1
        org 0
        store 8000h, 5
        store 8001h, 'x'
        fill3 0EEh
        fill3 1+2
        ret
later:  ld hl,LATE
        org 20h         ; a gap, filled with zeros
        db 77h
