; lab 2 (starter): ping the forward sonar ten times a second and show the range
;
; The timer tick is done (lab 1). Complete `measure` (docs/labs/lab2-sonar.md).
;
; range_mm (RAM) holds the last range in mm, 0FFFFh when nothing answered (time-out);
; the four LEDs show range_mm / 64 (one LED step = 64 mm), all four lit (15) at 960 mm
; and beyond or when nothing answered.
            include "../../asm-learner/include/hw.inc"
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
            ; TODO 1: wait until SONAR_STATUS has SONAR_DONE (the echo comes within 6.3 ms)
            ; TODO 2: keep the status (its SONAR_TIMEOUT bit), then write SONAR_DONE back to
            ;         SONAR_STATUS to clear it
            ; TODO 3: read the count: SONAR_RANGE_LO into L, SONAR_RANGE_HI into H; store it
            ;         in (count)
            ; TODO 4: on a time-out store 0FFFFh in (range_mm) and light all four LEDs
            ; TODO 5: else range_mm = count x 0.686: use (11 x count - count / 32) / 16
            ; TODO 6: LEDs = range_mm / 64, at most 15 (port PANEL_LEDS)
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
