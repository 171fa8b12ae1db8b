; hw.inc: the learning robot's ports and bits, for firmware in Z80 assembly.
; Checked against the board's own tables by emu/tests/board_hw_inc.rs: docs/hardware.md has
; the bit diagrams.

; ---- memory ---------------------------------------------------------------------------
RAM_START   equ 8000h
RAM_SIZE    equ 8000h

; ---- interrupt controller (IM 2 daisy chain), ports 00h-03h ---------------------------
INTC_VECTOR     equ 00h     ; VBASE in bits 7..4; vector = VBASE<<4 | source<<1
INTC_ENABLE     equ 01h     ; bit n enables source n
INTC_PENDING    equ 02h
INTC_IN_SERVICE equ 03h
SRC_IR          equ 0       ; chain position 0 = highest priority
SRC_SONAR       equ 1
SRC_TIMER0      equ 2
SRC_TIMER1      equ 3
SRC_TIMER2      equ 4
SRC_TIMER3      equ 5

; ---- timer (CTC-like, four channels), ports 10h-1Fh: channel n at 10h + 4n ------------
TMR_CTRL0   equ 10h
TMR_TC0     equ 11h
TMR_COUNT0  equ 12h
TMR_STATUS0 equ 13h
TMR_CTRL1   equ 14h
TMR_TC1     equ 15h
TMR_STATUS1 equ 17h
TMR_CTRL2   equ 18h
TMR_TC2     equ 19h
TMR_STATUS2 equ 1Bh
TMR_IE      equ 80h         ; CTRL: interrupt on zero count
TMR_COUNTER equ 40h         ; CTRL: count zero counts of channel n-1
TMR_P256    equ 20h         ; CTRL: prescaler /256 (else /16)
TMR_RUN     equ 01h         ; CTRL: run (reloads TC)
TMR_ZC      equ 01h         ; STATUS: zero count (write 1 to clear)

; ---- sonar controller, ports 20h-23h ---------------------------------------------------
SONAR_CTRL      equ 20h
SONAR_STATUS    equ 21h
SONAR_RANGE_LO  equ 22h     ; range counter, 0.686 mm per count
SONAR_RANGE_HI  equ 23h
SONAR_IE        equ 80h     ; CTRL: interrupt when DONE
SONAR_HOLD_MIN  equ 08h     ; CTRL: hold the threshold at its minimum (test)
SONAR_START     equ 04h     ; CTRL: start a ping on SET (bits 1..0)
SONAR_FORWARD   equ 0
SONAR_LEFT      equ 1
SONAR_RIGHT     equ 2
SONAR_BUSY      equ 80h     ; STATUS
SONAR_DONE      equ 40h     ; STATUS (write 1 to clear)
SONAR_TIMEOUT   equ 20h     ; STATUS

; ---- motor driver, ports 30h-32h -------------------------------------------------------
MOTOR_LEFT   equ 30h        ; MODE in bits 7..6, SPEED 0..15 in bits 3..0
MOTOR_RIGHT  equ 31h
MOTOR_FAULTS equ 32h
MODE_COAST   equ 00h
MODE_FWD     equ 40h
MODE_REV     equ 80h
MODE_BRAKE   equ 0C0h

; ---- IR modem and UART, ports 40h-43h --------------------------------------------------
IR_DATA     equ 40h
IR_STATUS   equ 41h
IR_CTRL     equ 42h
IR_CHANNEL  equ 43h         ; TX_EN bit 7, TX_CH bits 6..4, RX_CH bits 2..0
IR_RX_FULL  equ 01h         ; STATUS
IR_OVERRUN  equ 02h         ; STATUS (write 1 to clear)
IR_FRAMING  equ 04h         ; STATUS (write 1 to clear)
IR_TX_EMPTY equ 08h         ; STATUS
IR_TX_IDLE  equ 10h         ; STATUS
IR_CARRIER  equ 20h         ; STATUS
IR_RX_IE    equ 01h         ; CTRL
IR_TX_IE    equ 02h         ; CTRL
IR_ERR_IE   equ 04h         ; CTRL

; ---- panel: mode switches and LEDs, ports 50h-51h --------------------------------------
PANEL_SWITCHES equ 50h      ; bits 3..0
PANEL_LEDS     equ 51h
