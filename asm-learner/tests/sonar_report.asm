; Test ROM: ping each sonar set in turn (forward, front-left, front-right), polling, and send
; each 16-bit range count over the IR UART, low byte first; then halt.
            include "../include/hw.inc"
            org 0
            di
            ld sp,0
            ld b,SONAR_FORWARD
next_set:   ld a,b
            or SONAR_START
            out (SONAR_CTRL),a
wait_done:  in a,(SONAR_STATUS)
            and SONAR_DONE
            jr z,wait_done
            ld a,SONAR_DONE
            out (SONAR_STATUS),a        ; clear DONE
            in a,(SONAR_RANGE_LO)
            call send
            in a,(SONAR_RANGE_HI)
            call send
            inc b
            ld a,b
            cp SONAR_RIGHT+1
            jr nz,next_set
done:       halt
            jr done

; send A over the UART once the transmit holding register is empty
send:       ld c,a
send_wait:  in a,(IR_STATUS)
            and IR_TX_EMPTY
            jr z,send_wait
            ld a,c
            out (IR_DATA),a
            ret
