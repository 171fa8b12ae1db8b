; lab 3 (starter): a reactive obstacle avoider on three sonar sets
;
; The scan is done: ten times a second the three ranges land in r_fwd, r_left, r_right
; (counts of 0.686 mm, 1575 = nothing in range). `decide` only drives ahead: make it avoid
; (docs/labs/lab3-avoider.md). The LEDs should show the behaviour: 1 ahead, 2 veer left,
; 4 veer right, 8 spin.
            include "../../asm-learner/include/hw.inc"
VBASE       equ 00h
NEAR_FWD    equ 300 * 1000 / 686    ; counts: 300 mm ahead is near (437)
NEAR_SIDE   equ 250 * 1000 / 686    ; 250 mm on a diagonal (364)
FAR_SIDE    equ 450 * 1000 / 686    ; 450 mm on a diagonal: veer (655)
FWD         equ MODE_FWD | 10       ; 10/15 duty: about 0.65 m/s (12: 0.8, 15: 1.0)
SLOW        equ MODE_FWD | 6
SPIN        equ 8
r_fwd       equ RAM_START + 00h     ; counts (1575 = time-out, nothing in range)
r_left      equ RAM_START + 02h
r_right     equ RAM_START + 04h
tick        equ RAM_START + 06h
spin_dir    equ RAM_START + 07h     ; 0 not spinning, 1 spinning left, 2 spinning right
            org 0
            di
            ld sp,0
            xor a
            ld (tick),a
            ld (spin_dir),a
            ld a,vectors >> 8
            ld i,a
            im 2
            ld a,VBASE
            out (INTC_VECTOR),a
            ld a,1 << SRC_TIMER1
            out (INTC_ENABLE),a
            ld a,125                    ; 10 Hz, as in lab 2
            out (TMR_TC0),a
            ld a,25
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
            ld b,SONAR_FORWARD
            call ping
            ld (r_fwd),hl
            ld b,SONAR_LEFT
            call ping
            ld (r_left),hl
            ld b,SONAR_RIGHT
            call ping
            ld (r_right),hl
            call decide
            jr main

; Ping set B and wait for it: HL = the latched count (1575 on a time-out).
ping:       ld a,b
            or SONAR_START
            out (SONAR_CTRL),a
ping_wait:  in a,(SONAR_STATUS)
            and SONAR_DONE
            jr z,ping_wait
            ld a,SONAR_DONE
            out (SONAR_STATUS),a
            in a,(SONAR_RANGE_LO)
            ld l,a
            in a,(SONAR_RANGE_HI)
            ld h,a
            ret

; Carry set when (HL) < DE, unsigned.
below:      ld a,(hl)
            inc hl
            ld h,(hl)
            ld l,a
            or a
            sbc hl,de
            ret

decide:     ; TODO: near (forward < NEAR_FWD or a side < NEAR_SIDE): spin away from the
            ;       nearer side, and keep the direction (spin_dir) until nothing is near;
            ;       far on one side (< FAR_SIDE): veer away; else ahead.
            ld a,FWD
            out (MOTOR_LEFT),a
            out (MOTOR_RIGHT),a
            ld a,1
            out (PANEL_LEDS),a
            ret

tick_isr:   push af
            ld a,TMR_ZC
            out (TMR_STATUS1),a
            ld a,1
            ld (tick),a
            pop af
            ei
            reti

            align 256
vectors:    ds 2 * SRC_TIMER1, 0
            dw tick_isr
