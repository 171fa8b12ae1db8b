; robo80 compatibility corpus: operators pasmo has and z80asm lacks
; compat: pasmo

        org 0
        ; comparisons give -1 (true) or 0 (false), as in pasmo
        db 2<3, 3<2, 3=3, 3 = 4, 2<=2, 3>=4, 5>4, 5!=5
        db 1 && 1, 1 && 0, 2 || 0, 0 || 0
        db 7 mod 4, 7%4, 1 shl 3, 80h shr 4, high 1234h, low 1234h
        db !0, !5, #1F
        db 5 and 3, 5 or 3, 5 xor 3, not 0 and 0FFh
        ; `(expr)` where no memory form exists is an expression
        ld (ix+5),(3)+2
        jr (4)
        ; labels without a colon, EQU without a colon
nocolon ld b,nocolon
CONST   equ 7
        ld c,CONST
        ld bc,(CONST+2)
        db low(nocolon), high(nocolon+100h)
