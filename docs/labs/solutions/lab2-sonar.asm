; lab 2 (solution): ping the forward sonar ten times a second and show the range
;
; range_mm (RAM) holds the last range in mm, 0FFFFh when nothing answered (time-out);
; the four LEDs show range_mm / 64 (one LED step = 64 mm), all four lit (15) at 960 mm
; and beyond or when nothing answered.
            include "../../../asm-learner/include/hw.inc"
VBASE       equ 00h
range_mm    equ RAM_START           ; 16 bits, little-endian
count       equ RAM_START + 2       ; 16 bits: the latched count of the last ping
tick        equ RAM_START + 4       ; set by the timer interrupt
            org 0
            di
            ld sp,0
            ld hl,0
            ld (range_mm),hl
            ld (count),hl
            xor a
            ld (tick),a
            ld a,vectors >> 8
            ld i,a
            im 2
            ld a,VBASE
            out (INTC_VECTOR),a
            ld a,1 << SRC_TIMER1
            out (INTC_ENABLE),a
            ld a,125                    ; channel 0: 32 us x 125 = 4 ms
            out (TMR_TC0),a
            ld a,25                     ; channel 1: 25 x 4 ms = 100 ms
            out (TMR_TC1),a
            ld a,TMR_IE | TMR_COUNTER | TMR_RUN
            out (TMR_CTRL1),a
            ld a,TMR_P256 | TMR_RUN
            out (TMR_CTRL0),a
            ei
main:       halt
            ld a,(tick)
            or a
            jr z,main
            xor a
            ld (tick),a
            call measure
            jr main

; One ping of the forward set: range_mm and the LEDs.
measure:    ld a,SONAR_FORWARD | SONAR_START
            out (SONAR_CTRL),a
wait:       in a,(SONAR_STATUS)         ; the echo comes back within 6.3 ms
            and SONAR_DONE
            jr z,wait
            in a,(SONAR_STATUS)
            ld b,a                      ; keep TIMEOUT
            ld a,SONAR_DONE             ; write 1 to clear DONE
            out (SONAR_STATUS),a
            in a,(SONAR_RANGE_LO)
            ld l,a
            in a,(SONAR_RANGE_HI)
            ld h,a
            ld (count),hl
            ld a,b
            and SONAR_TIMEOUT
            jr nz,nothing
            ; mm = count x 0.686 ~ (11 x count - count / 32) / 16 = count x 0.68555
            ld d,h
            ld e,l                      ; DE = count
            add hl,hl                   ; 2c
            add hl,hl                   ; 4c
            add hl,de                   ; 5c
            add hl,hl                   ; 10c
            add hl,de                   ; 11c (at most 11 x 1575 = 17325: no overflow)
            ld b,5
div32:      srl d                       ; DE = count / 32
            rr e
            djnz div32
            or a
            sbc hl,de
            ld b,4
div16:      srl h                       ; / 16
            rr l
            djnz div16
            ld (range_mm),hl
            ; LEDs = mm / 64, at most 15
            ld a,h
            cp 4
            jr nc,all_lit               ; 1024 mm and more
            ld a,l
            rlca                        ; A = H << 2 | L >> 6
            rlca
            and 03h
            ld c,a
            ld a,h
            add a,a
            add a,a
            or c
            jr show
nothing:    ld hl,0FFFFh
            ld (range_mm),hl
all_lit:    ld a,15
show:       out (PANEL_LEDS),a
            ret

tick_isr:   push af
            ld a,TMR_ZC
            out (TMR_STATUS1),a         ; clear the zero count: the request drops
            ld a,1
            ld (tick),a
            pop af
            ei
            reti

            align 256
vectors:    ds 2 * SRC_TIMER1, 0
            dw tick_isr
