; Near cross-talk test ROM (emu/tests/world_near_crosstalk.rs): wait (mode switches) x 122 T,
; ping the forward set once, keep what it latched, then stop. (ping_once.asm waits in steps
; of about 1 ms; this one puts two robots' pings a few hundred T apart in one quantum.)
;
; count: the latched range count (1 count = 4 us = 0.686 mm); status: SONAR_STATUS after.
            include "../../../asm-learner/include/hw.inc"
count       equ RAM_START
status      equ RAM_START + 2
pinged      equ RAM_START + 3       ; 1 once the ping has ended
            org 0
            di
            ld sp,0
            xor a
            ld (pinged),a
            in a,(PANEL_SWITCHES)
            and 0Fh                 ; switches 3..0
            jr z,ping
            ld b,a
delay:      ld de,4                 ; 10 + 3 x 26 + 21 + 13 = 122 T a step (the last 8 T less)
inner:      dec de                  ; 6 T
            ld a,d                  ; 4 T
            or e                    ; 4 T
            jr nz,inner             ; 12 T (7 T the last time)
            djnz delay
ping:       ld a,SONAR_FORWARD | SONAR_START
            out (SONAR_CTRL),a
wait:       in a,(SONAR_STATUS)
            and SONAR_DONE
            jr z,wait
            in a,(SONAR_STATUS)
            ld (status),a
            in a,(SONAR_RANGE_LO)
            ld (count),a
            in a,(SONAR_RANGE_HI)
            ld (count + 1),a
            ld a,1
            ld (pinged),a
stop:       halt
            jr stop
