; avoider.asm: the placeholder firmware of the learning robot, until the learner lands.
;
; Every 100 ms (timer channel 1 under IM 2) it pings the three sonar sets, drives forward when
; nothing is near and turns on the spot away from the nearer side when something is; and it
; keeps the IR link busy with numbered packets in the paper's format, so the host can count
; what arrives and what is lost:
;
;   AAh 55h  ID  18 bytes of records  CHECKSUM (16-bit sum of ID and records, high, low)
;
; 23 bytes = 192 ms at 120 bytes/s. Received packets are checked under interrupt; a gap in
; the IDs counts the packets lost (the paper's method). The host reads the counters by name
; (pkt_tx, pkt_rx, pkt_lost, pkt_bad) from the symbol table.
;
; IR channels: the robot transmits on its own carrier (TX_CH, set by the board) and listens
; on TX_CH xor 1, so robots on channels 0 and 1 hear each other.

            include "include/hw.inc"

; ---- tuning -----------------------------------------------------------------------------
NEAR_FWD    equ 350                 ; counts: 350 * 0.686 = 240 mm ahead is near
NEAR_SIDE   equ 250                 ; counts: 172 mm to the side is near
SPEED_FWD   equ MODE_FWD | 15
SPEED_TURN  equ 10
SYNC1       equ 0AAh
SYNC2       equ 055h
PKT_LEN     equ 23                  ; bytes on the air
PKT_BODY    equ 21                  ; ID + 18 record bytes + 2 checksum bytes
VBASE       equ 00h                 ; vectors at the start of the table page

; ---- RAM variables (the host finds them by name) --------------------------------------
r_fwd       equ RAM_START + 00h     ; last ranges, counts (FFFFh = nothing in range)
r_left      equ RAM_START + 02h
r_right     equ RAM_START + 04h
action      equ RAM_START + 06h     ; 0 forward, 1 turn left, 2 turn right
tick        equ RAM_START + 07h     ; set by the timer interrupt
pkt_tx      equ RAM_START + 08h     ; packets sent (16 bits)
pkt_rx      equ RAM_START + 0Ah     ; packets received with a good checksum
pkt_lost    equ RAM_START + 0Ch     ; packets missed, from gaps in the IDs
pkt_bad     equ RAM_START + 0Eh     ; packets with a bad checksum
tx_id       equ RAM_START + 10h
tx_busy     equ RAM_START + 11h
tx_pos      equ RAM_START + 12h
rx_state    equ RAM_START + 13h     ; 0 hunting AAh, 1 expecting 55h, 2 in the body
rx_pos      equ RAM_START + 14h
last_id     equ RAM_START + 15h
have_last   equ RAM_START + 16h
isr_status  equ RAM_START + 17h
ticks       equ RAM_START + 18h     ; control cycles run (16 bits)
tx_buf      equ RAM_START + 20h     ; PKT_LEN bytes
rx_buf      equ RAM_START + 40h     ; PKT_BODY bytes

            org 0
reset:      di
            ld sp,0
            ld hl,RAM_START         ; clear the variables
            ld de,RAM_START + 1
            ld bc,0FFh
            ld (hl),0
            ldir
            ld a,vectors >> 8
            ld i,a
            im 2
            ld a,VBASE
            out (INTC_VECTOR),a
            ld a,1 << SRC_IR | 1 << SRC_TIMER1
            out (INTC_ENABLE),a
            ; listen on the other robot's carrier: RX_CH = TX_CH xor 1
            in a,(IR_CHANNEL)
            ld b,a
            rrca
            rrca
            rrca
            rrca
            and 07h
            xor 01h
            ld c,a
            ld a,b
            and 0F0h
            or c
            out (IR_CHANNEL),a
            ld a,IR_RX_IE
            out (IR_CTRL),a
            ; 10 Hz: channel 0 /256 x 125 = 4 ms, channel 1 counts 25 of them
            ld a,125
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
            call control
            call send_packet
            jr main

; ---- the control step ---------------------------------------------------------------------
control:    ld hl,(ticks)
            inc hl
            ld (ticks),hl
            ld b,SONAR_FORWARD
            call ping
            ld (r_fwd),hl
            ld b,SONAR_LEFT
            call ping
            ld (r_left),hl
            ld b,SONAR_RIGHT
            call ping
            ld (r_right),hl
            ld hl,(r_fwd)
            ld de,NEAR_FWD
            or a
            sbc hl,de
            jr c,avoid
            ld hl,(r_left)
            ld de,NEAR_SIDE
            or a
            sbc hl,de
            jr c,avoid
            ld hl,(r_right)
            ld de,NEAR_SIDE
            or a
            sbc hl,de
            jr c,avoid
            ld a,SPEED_FWD
            out (MOTOR_LEFT),a
            out (MOTOR_RIGHT),a
            xor a
            jr decided
avoid:      ld hl,(r_left)          ; turn away from the nearer side
            ld de,(r_right)
            or a
            sbc hl,de
            jr c,turn_right
turn_left:  ld a,MODE_REV | SPEED_TURN
            out (MOTOR_LEFT),a
            ld a,MODE_FWD | SPEED_TURN
            out (MOTOR_RIGHT),a
            ld a,1
            jr decided
turn_right: ld a,MODE_FWD | SPEED_TURN
            out (MOTOR_LEFT),a
            ld a,MODE_REV | SPEED_TURN
            out (MOTOR_RIGHT),a
            ld a,2
decided:    ld (action),a
            out (PANEL_LEDS),a
            ret

; ping set B and wait for it; HL = range count, FFFFh when nothing is in range
ping:       ld a,b
            or SONAR_START
            out (SONAR_CTRL),a
ping_wait:  in a,(SONAR_STATUS)
            and SONAR_DONE
            jr z,ping_wait
            in a,(SONAR_STATUS)
            ld c,a
            ld a,SONAR_DONE
            out (SONAR_STATUS),a
            ld hl,0FFFFh
            bit 5,c                 ; SONAR_TIMEOUT
            ret nz
            in a,(SONAR_RANGE_LO)
            ld l,a
            in a,(SONAR_RANGE_HI)
            ld h,a
            ret

; ---- packets out --------------------------------------------------------------------------
send_packet:
            ld a,(tx_busy)
            or a
            ret nz                  ; the last one is still going out
            ld hl,tx_buf
            ld (hl),SYNC1
            inc hl
            ld (hl),SYNC2
            inc hl
            ld a,(tx_id)
            ld (hl),a
            inc a
            ld (tx_id),a
            inc hl
            ex de,hl                ; records: the ranges and the action, then zeros
            ld hl,r_fwd
            ld bc,7
            ldir
            ex de,hl
            ld b,11
            xor a
zero_fill:  ld (hl),a
            inc hl
            djnz zero_fill
            ld de,tx_buf + 2        ; checksum of ID and records
            call checksum19
            ld a,h
            ld (tx_buf + 21),a
            ld a,l
            ld (tx_buf + 22),a
            di
            ld a,(tx_buf)
            out (IR_DATA),a
            ld a,1
            ld (tx_pos),a
            ld (tx_busy),a
            ld a,IR_RX_IE | IR_TX_IE
            out (IR_CTRL),a
            ei
            ret

; HL = 16-bit sum of the 19 bytes at DE
checksum19: ld hl,0
            ld b,19
cs_loop:    ld a,(de)
            add a,l
            ld l,a
            ld a,h
            adc a,0
            ld h,a
            inc de
            djnz cs_loop
            ret

; ---- the IR interrupt: receive a byte, hand the transmitter the next -------------------------
ir_isr:     push af
            push bc
            push de
            push hl
            in a,(IR_STATUS)
            ld (isr_status),a
            and IR_OVERRUN | IR_FRAMING
            jr z,isr_rx
            out (IR_STATUS),a       ; clear the error bits
isr_rx:     ld a,(isr_status)
            and IR_RX_FULL
            call nz,rx_byte
            ld a,(isr_status)
            and IR_TX_EMPTY
            jr z,isr_done
            ld a,(tx_busy)
            or a
            jr z,isr_done
            ld a,(tx_pos)
            cp PKT_LEN
            jr nc,tx_end
            ld e,a
            ld d,0
            ld hl,tx_buf
            add hl,de
            ld a,(hl)
            out (IR_DATA),a
            ld a,(tx_pos)
            inc a
            ld (tx_pos),a
            jr isr_done
tx_end:     ld a,IR_RX_IE           ; all bytes handed over: stop the TX interrupt
            out (IR_CTRL),a
            xor a
            ld (tx_busy),a
            ld hl,(pkt_tx)
            inc hl
            ld (pkt_tx),hl
isr_done:   pop hl
            pop de
            pop bc
            pop af
            ei
            reti

rx_byte:    in a,(IR_DATA)
            ld b,a
            ld a,(rx_state)
            or a
            jr z,rx_hunt
            dec a
            jr z,rx_sync2
            ld a,(rx_pos)           ; in the body: store
            ld e,a
            ld d,0
            ld hl,rx_buf
            add hl,de
            ld (hl),b
            inc a
            ld (rx_pos),a
            cp PKT_BODY
            ret nz
            xor a
            ld (rx_state),a
            jr rx_check
rx_hunt:    ld a,b
            cp SYNC1
            ret nz
            ld a,1
            ld (rx_state),a
            ret
rx_sync2:   ld a,b
            cp SYNC2
            jr z,rx_body
            cp SYNC1
            ret z                   ; AAh AAh: still expecting 55h
            xor a
            ld (rx_state),a
            ret
rx_body:    ld a,2
            ld (rx_state),a
            xor a
            ld (rx_pos),a
            ret
rx_check:   ld de,rx_buf
            call checksum19         ; DE ends at rx_buf + 19, the checksum
            ld a,(de)
            cp h
            jr nz,rx_bad
            inc de
            ld a,(de)
            cp l
            jr nz,rx_bad
            ld hl,(pkt_rx)
            inc hl
            ld (pkt_rx),hl
            ld a,(have_last)
            or a
            jr z,rx_first
            ld a,(last_id)          ; lost = ID - last ID - 1 (mod 256)
            ld c,a
            ld a,(rx_buf)
            sub c
            dec a
            ld e,a
            ld d,0
            ld hl,(pkt_lost)
            add hl,de
            ld (pkt_lost),hl
rx_first:   ld a,(rx_buf)
            ld (last_id),a
            ld a,1
            ld (have_last),a
            ret
rx_bad:     ld hl,(pkt_bad)
            inc hl
            ld (pkt_bad),hl
            ret

timer_isr:  push af
            ld a,TMR_ZC
            out (TMR_STATUS1),a     ; clear the zero count: the request drops
            ld a,1
            ld (tick),a
            pop af
            ei
            reti

            align 256               ; the IM 2 table: I holds its page
vectors:    dw ir_isr               ; VBASE + 0: IR modem
            dw 0                    ; sonar (unused: polled)
            dw 0                    ; timer channel 0 (not enabled)
            dw timer_isr            ; timer channel 1: the 10 Hz tick

            assert $ <= 8000h
