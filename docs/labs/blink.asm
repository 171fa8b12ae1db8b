; lab 1: count on the LEDs, four times a second, with the timer under IM 2
            include "../../asm-learner/include/hw.inc"
VBASE       equ 00h
count       equ RAM_START
            org 0
            di
            ld sp,0
            xor a
            ld (count),a
            ld a,vectors >> 8
            ld i,a
            im 2
            ld a,VBASE
            out (INTC_VECTOR),a
            ld a,1 << SRC_TIMER1
            out (INTC_ENABLE),a
            ld a,250                    ; channel 0: 32 us x 250 = 8 ms
            out (TMR_TC0),a
            ld a,31                     ; channel 1: 31 x 8 ms = 248 ms
            out (TMR_TC1),a
            ld a,TMR_IE | TMR_COUNTER | TMR_RUN
            out (TMR_CTRL1),a
            ld a,TMR_P256 | TMR_RUN
            out (TMR_CTRL0),a
            ei
idle:       halt
            jr idle

tick:       push af
            ld a,TMR_ZC
            out (TMR_STATUS1),a
            ld a,(count)
            inc a
            ld (count),a
            out (PANEL_LEDS),a
            pop af
            ei
            reti

            align 256
vectors:    ds 2 * SRC_TIMER1, 0
            dw tick
