; hw.inc: the learning robot's memory, ports, bits and interrupt chain, for firmware in
; Z80 assembly. GENERATED from the emulator's tables by emu/src/board/hw_inc.rs: do not edit.
; A test (emu/tests/board_hw_inc.rs) fails when this file differs from the tables; regenerate
; with: ROBO80_BLESS_DOCS=1 cargo test -p robo80-emu --release --test board_hw_inc
; docs/hardware.md has the bit diagrams. Names (P = the device's prefix):
;   P_REG          port of register REG
;   P_FIELD        bits of FIELD (a mask; whole-byte fields have none)
;   P_FIELD_SHIFT  lowest bit of a field of several bits
;   P_FIELD_VALUE  a named value of FIELD, shifted into place
;   SRC_DEV(n)     position in the interrupt chain (0 = highest priority; n = the line)

; ---- memory
RAM_START equ 8000h ; 62256 SRAM
RAM_SIZE  equ 8000h

; ---- intc: IM 2 interrupt controller (daisy chain, 8 sources), ports 00h-03h
INTC_VECTOR      equ 00h   ; vector base; the acknowledged vector is VBASE<<4 | source<<1
INTC_ENABLE      equ 01h   ; per-source enable, bit n = source n (0 = highest priority)
INTC_PENDING     equ 02h   ; request lines as seen now, bit n = source n (before enable)
INTC_IN_SERVICE  equ 03h   ; sources acknowledged and not yet ended by RETI
INTC_VBASE       equ 0F0h  ; VECTOR bits 7..4 (RW): high nibble of every vector
INTC_VBASE_SHIFT equ 4
INTC_SRC         equ 0Eh   ; VECTOR bits 3..1 (R): source of the last acknowledge
INTC_SRC_SHIFT   equ 1

; ---- timer: CTC-like timer, four cascadable channels, ports 10h-1Fh
TMR_CTRL0   equ 10h   ; channel 0 control
TMR_TC0     equ 11h   ; channel 0 time constant, 0 = 256
TMR_COUNT0  equ 12h   ; channel 0 down-counter now (256 reads 0)
TMR_STATUS0 equ 13h   ; channel 0 status
TMR_CTRL1   equ 14h   ; channel 1 control
TMR_TC1     equ 15h   ; channel 1 time constant, 0 = 256
TMR_COUNT1  equ 16h   ; channel 1 down-counter now (256 reads 0)
TMR_STATUS1 equ 17h   ; channel 1 status
TMR_CTRL2   equ 18h   ; channel 2 control
TMR_TC2     equ 19h   ; channel 2 time constant, 0 = 256
TMR_COUNT2  equ 1Ah   ; channel 2 down-counter now (256 reads 0)
TMR_STATUS2 equ 1Bh   ; channel 2 status
TMR_CTRL3   equ 1Ch   ; channel 3 control
TMR_TC3     equ 1Dh   ; channel 3 time constant, 0 = 256
TMR_COUNT3  equ 1Eh   ; channel 3 down-counter now (256 reads 0)
TMR_STATUS3 equ 1Fh   ; channel 3 status
TMR_IE      equ 80h   ; CTRL0..CTRL3 bit 7 (RW): interrupt on zero count
TMR_COUNTER equ 40h   ; CTRL0..CTRL3 bit 6 (RW): 0 = timer (prescaled clock), 1 = count zero counts of channel n-1
TMR_P256    equ 20h   ; CTRL0..CTRL3 bit 5 (RW): timer prescaler: 0 = /16 (2 us), 1 = /256 (32 us)
TMR_RUN     equ 01h   ; CTRL0..CTRL3 bit 0 (RW): 1 = run; writing CTRL with RUN=1 (re)loads TC and restarts
TMR_ZC      equ 01h   ; STATUS0..STATUS3 bit 0 (W1C): zero count reached since last cleared

; ---- sonar: Sonar controller, three sets, ports 20h-23h
SONAR_CTRL           equ 20h   ; set select, start, threshold mode, interrupt enable
SONAR_STATUS         equ 21h   ; ping state
SONAR_RANGE_LO       equ 22h   ; latched range count, low byte (1 count = 4 us = 0.686 mm)
SONAR_RANGE_HI       equ 23h   ; latched range count, high byte (time-out latches 1575)
SONAR_IE             equ 80h   ; CTRL bit 7 (RW): interrupt when DONE
SONAR_HOLD_MIN       equ 08h   ; CTRL bit 3 (RW): 1 = hold the threshold at Vmin (test mode)
SONAR_START          equ 04h   ; CTRL bit 2 (W): 1 = start a ping on SET (ignored while BUSY or SET = 3)
SONAR_SET            equ 03h   ; CTRL bits 1..0 (RW): 0 forward, 1 front-left, 2 front-right, 3 none
SONAR_SET_SHIFT      equ 0
SONAR_SET_FORWARD    equ 00h   ; SET = 0
SONAR_SET_LEFT       equ 01h   ; SET = 1
SONAR_SET_RIGHT      equ 02h   ; SET = 2
SONAR_BUSY           equ 80h   ; STATUS bit 7 (R): ping in progress
SONAR_DONE           equ 40h   ; STATUS bit 6 (W1C): a ping ended (echo latched or time-out)
SONAR_TIMEOUT        equ 20h   ; STATUS bit 5 (R): last ping found nothing within 6.3 ms
SONAR_LAST_SET       equ 03h   ; STATUS bits 1..0 (R): set of the last ping
SONAR_LAST_SET_SHIFT equ 0

; ---- motor: Motor driver, two channels (left, right), ports 30h-32h
MOTOR_LEFT        equ 30h   ; left motor mode and speed
MOTOR_RIGHT       equ 31h   ; right motor mode and speed
MOTOR_FAULTS      equ 32h   ; shoot-through attempts seen by both bridges (saturates at 255)
MOTOR_MODE        equ 0C0h  ; LEFT/RIGHT bits 7..6 (RW): 0 coast, 1 forward, 2 reverse, 3 brake
MOTOR_MODE_SHIFT  equ 6
MOTOR_MODE_COAST  equ 00h   ; MODE = 0
MOTOR_MODE_FWD    equ 40h   ; MODE = 1
MOTOR_MODE_REV    equ 80h   ; MODE = 2
MOTOR_MODE_BRAKE  equ 0C0h  ; MODE = 3
MOTOR_SPEED       equ 0Fh   ; LEFT/RIGHT bits 3..0 (RW): PWM level 0..15, duty = SPEED/15 (forward/reverse only)
MOTOR_SPEED_SHIFT equ 0

; ---- ir: IR modem and UART, 8N1 at 1200 baud, ports 40h-43h
IR_DATA        equ 40h   ; receive / transmit data
IR_STATUS      equ 41h   ; UART and modem status
IR_CTRL        equ 42h   ; interrupt enables
IR_CHANNEL     equ 43h   ; carrier selection
IR_CARRIER     equ 20h   ; STATUS bit 5 (R): carrier on the tuned channel (within 1.5 bit times)
IR_TX_IDLE     equ 10h   ; STATUS bit 4 (R): shift register empty, transmitter silent
IR_TX_EMPTY    equ 08h   ; STATUS bit 3 (R): transmit holding register may be written
IR_FRAMING     equ 04h   ; STATUS bit 2 (W1C): a byte arrived with a 0 stop bit
IR_OVERRUN     equ 02h   ; STATUS bit 1 (W1C): a byte arrived while RX_FULL: the unread byte was overwritten
IR_RX_FULL     equ 01h   ; STATUS bit 0 (R): a received byte waits in DATA
IR_ERR_IE      equ 04h   ; CTRL bit 2 (RW): interrupt on OVERRUN or FRAMING
IR_TX_IE       equ 02h   ; CTRL bit 1 (RW): interrupt while TX_EMPTY
IR_RX_IE       equ 01h   ; CTRL bit 0 (RW): interrupt while RX_FULL
IR_TX_EN       equ 80h   ; CHANNEL bit 7 (RW): transmitter carrier on
IR_TX_CH       equ 70h   ; CHANNEL bits 6..4 (RW): transmit carrier 0..4 (220/265/310/355/400 kHz); 5..7 = off
IR_TX_CH_SHIFT equ 4
IR_RX_CH       equ 07h   ; CHANNEL bits 2..0 (RW): receiver tuning 0..4; 5..7 = tuned to nothing
IR_RX_CH_SHIFT equ 0

; ---- panel: Mode switches and LEDs, ports 50h-51h
PANEL_SWITCHES   equ 50h   ; mode-select switches (1 = closed)
PANEL_LEDS       equ 51h   ; LED latch (1 = lit)
PANEL_MODE       equ 0Fh   ; SWITCHES bits 3..0 (R): switch 3..0
PANEL_MODE_SHIFT equ 0
PANEL_LED        equ 0Fh   ; LEDS bits 3..0 (RW): LED 3..0
PANEL_LED_SHIFT  equ 0

; ---- interrupt chain (vector = VBASE<<4 | source<<1)
SRC_IR     equ 0     ; ir line 0: a byte every 8.33 ms must be read before the next one overruns it
SRC_SONAR  equ 1     ; sonar line 0: ping done, at most every 6.3 ms
SRC_TIMER0 equ 2     ; timer line 0: fast tick (e.g. 4 ms)
SRC_TIMER1 equ 3     ; timer line 1: control-loop tick (e.g. 10 Hz sonar scan)
SRC_TIMER2 equ 4     ; timer line 2: slow tick (e.g. 5 Hz fitness)
SRC_TIMER3 equ 5     ; timer line 3: spare

; ---- older names, kept for existing firmware
SONAR_FORWARD equ 00h   ; = SONAR_SET_FORWARD
SONAR_LEFT    equ 01h   ; = SONAR_SET_LEFT
SONAR_RIGHT   equ 02h   ; = SONAR_SET_RIGHT
MODE_COAST    equ 00h   ; = MOTOR_MODE_COAST
MODE_FWD      equ 40h   ; = MOTOR_MODE_FWD
MODE_REV      equ 80h   ; = MOTOR_MODE_REV
MODE_BRAKE    equ 0C0h  ; = MOTOR_MODE_BRAKE
