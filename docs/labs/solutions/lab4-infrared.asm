; lab 4 (solution): send a counter over infrared, receive it under interrupt
;
; One ROM, two roles, chosen by mode switch 0 (PANEL_SWITCHES bit 0):
;   1 = sender: every 100 ms (timer channel 1 under IM 2) send the counter n as two bytes,
;       n and n xor FFh (the second checks the first), then n + 1 next time;
;   0 = receiver: the UART interrupts on every byte (IM 2, source 0); the handler pairs the
;       bytes, keeps a pair whose second byte is the first's complement, and shows the value
;       on the LEDs (low four bits). A pair that fails the check is counted (rx_bad) and its
;       second byte taken as the first of the next pair, so the receiver finds its step
;       again after a lost byte. Gaps in the values are counted as lost (rx_lost).
; Carriers: transmit on our own channel (TX_CH, set by the board), listen on TX_CH xor 1.
            include "../../../asm-learner/include/hw.inc"
VBASE       equ 00h
tick        equ RAM_START + 00h     ; set by the timer interrupt
role        equ RAM_START + 01h     ; 1 sender, 0 receiver
tx_n        equ RAM_START + 02h     ; the next value to send
tx_count    equ RAM_START + 04h     ; pairs sent (16 bits)
have_first  equ RAM_START + 06h     ; 1: `first` holds the first byte of a pair
first       equ RAM_START + 07h
rx_next     equ RAM_START + 08h     ; the value expected next
rx_last     equ RAM_START + 09h     ; the last value received
rx_count    equ RAM_START + 0Ah     ; values received (16 bits)
rx_lost     equ RAM_START + 0Ch     ; values missed, from the gaps (16 bits)
rx_bad      equ RAM_START + 0Eh     ; bytes that failed the check (16 bits)
rx_err      equ RAM_START + 10h     ; bytes with a framing or overrun error (16 bits)
rx_log      equ RAM_START + 100h    ; the first 256 values received, in order
            org 0
            di
            ld sp,0
            ld hl,RAM_START             ; clear the variables and the log
            ld de,RAM_START + 1
            ld bc,1FFh
            ld (hl),0
            ldir
            ld a,vectors >> 8
            ld i,a
            im 2
            ld a,VBASE
            out (INTC_VECTOR),a
            in a,(PANEL_SWITCHES)
            and 01h
            ld (role),a
            ; CHANNEL: keep TX_CH (bits 6..4), TX_EN for the sender only, RX_CH = TX_CH xor 1
            in a,(IR_CHANNEL)
            and 70h
            ld b,a
            rrca
            rrca
            rrca
            rrca
            xor 01h
            or b
            ld b,a
            ld a,(role)
            or a
            jr z,rx_only
            set 7,b                     ; TX_EN
rx_only:    ld a,b
            out (IR_CHANNEL),a
            ld a,(role)
            or a
            ld a,1 << SRC_TIMER1        ; the sender: the tick
            jr nz,enable
            ld a,1 << SRC_IR            ; the receiver: the UART
enable:     out (INTC_ENABLE),a
            ld a,IR_RX_IE
            out (IR_CTRL),a             ; (the sender's receiver hears nothing: no carrier)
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
            call send
            jr main

; Send tx_n and its complement: 2 bytes = 16.7 ms on the air, well inside the 100 ms tick.
send:       ld a,(tx_n)
            ld c,a
            call put
            ld a,c
            cpl
            call put
            ld a,c
            out (PANEL_LEDS),a
            inc a
            ld (tx_n),a
            ld hl,(tx_count)
            inc hl
            ld (tx_count),hl
            ret
; Wait until the transmit holding register is free, then hand it A.
put:        ld b,a
put_wait:   in a,(IR_STATUS)
            and IR_TX_EMPTY
            jr z,put_wait
            ld a,b
            out (IR_DATA),a
            ret

; The UART interrupt: a byte arrived (RX_FULL); reading DATA clears the request.
ir_isr:     push af
            push bc
            push hl
            in a,(IR_STATUS)
            ld b,a
            and IR_OVERRUN | IR_FRAMING
            jr z,isr_data
            out (IR_STATUS),a           ; write 1 to clear the error bits
            ld hl,(rx_err)
            inc hl
            ld (rx_err),hl
isr_data:   bit 0,b                     ; IR_RX_FULL
            jr z,isr_done
            in a,(IR_DATA)
            ld c,a
            ld a,(have_first)
            or a
            jr nz,second
            ld a,c                      ; the first byte of a pair
            ld (first),a
            ld a,1
            ld (have_first),a
            jr isr_done
second:     ld a,(first)
            xor c
            inc a                       ; first xor second = FFh?
            jr z,good
            ld a,c                      ; no: count it, and start again from this byte
            ld (first),a
            ld hl,(rx_bad)
            inc hl
            ld (rx_bad),hl
            jr isr_done
good:       ld (have_first),a           ; A = 0: the next byte starts a pair
            ld a,(first)
            ld (rx_last),a
            out (PANEL_LEDS),a          ; the LEDs show the low four bits
            ld c,a
            ld a,(rx_next)              ; lost = value - expected (mod 256)
            ld b,a
            ld a,c
            sub b
            ld l,a
            ld h,0
            push de
            ld de,(rx_lost)
            add hl,de
            ld (rx_lost),hl
            pop de
            ld a,c
            inc a
            ld (rx_next),a
            ld hl,(rx_count)            ; log the first 256 values
            ld a,h
            or a
            jr nz,counted
            push de
            ld de,rx_log
            add hl,de
            ld (hl),c
            pop de
counted:    ld hl,(rx_count)
            inc hl
            ld (rx_count),hl
isr_done:   pop hl
            pop bc
            pop af
            ei
            reti

tick_isr:   push af
            ld a,TMR_ZC
            out (TMR_STATUS1),a
            ld a,1
            ld (tick),a
            pop af
            ei
            reti

            align 256
vectors:    dw ir_isr                   ; source 0: the IR UART
            ds 2 * (SRC_TIMER1 - 1), 0
            dw tick_isr                 ; source 3: timer channel 1
