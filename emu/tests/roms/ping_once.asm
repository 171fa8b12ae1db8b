; Cross-talk test ROM (emu/tests/world_crosstalk.rs): wait (mode switches) x about 1 ms,
; ping the forward set once, keep what it latched, then stop.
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
delay:      ld de,307               ; 307 x 26 T + 10 = 7992 T, about 1 ms
inner:      dec de                  ; 6 T
            ld a,d                  ; 4 T
            or e                    ; 4 T
            jr nz,inner             ; 12 T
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
