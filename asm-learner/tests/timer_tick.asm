; Test ROM: a 10 Hz control-loop tick from the timer, counted under interrupt (IM 2).
; Channel 0: timer, /256, TC 125 -> 32 us * 125 = 4 ms. Channel 1: counter, TC 25 on
; channel 0's zero counts -> 100 ms, interrupting. The count of ticks is kept at `ticks`.
            include "../include/hw.inc"
VBASE       equ 20h
ticks       equ RAM_START               ; 16-bit tick counter
            org 0
            di
            ld sp,0
            ld hl,0
            ld (ticks),hl
            ld a,vectors >> 8
            ld i,a
            im 2
            ld a,VBASE
            out (INTC_VECTOR),a
            ld a,1 << SRC_TIMER1
            out (INTC_ENABLE),a
            ld a,125
            out (TMR_TC0),a
            ld a,25
            out (TMR_TC1),a
            ld a,TMR_IE | TMR_COUNTER | TMR_RUN
            out (TMR_CTRL1),a
            ld a,TMR_P256 | TMR_RUN
            out (TMR_CTRL0),a
            ei
idle:       halt
            jr idle

tick_isr:   push af
            push hl
            ld a,TMR_ZC
            out (TMR_STATUS1),a         ; clear the zero count: the request drops
            ld hl,(ticks)
            inc hl
            ld (ticks),hl
            pop hl
            pop af
            ei
            reti

            org 0100h
vectors:    ds VBASE + 2 * SRC_TIMER1, 0
            dw tick_isr
