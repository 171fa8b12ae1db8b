; lab 5 (starter): a learning automaton, and experience shared over infrared
;
; Everything runs but nothing is learnt: write `learn` (part A) and apply the records
; received in `rx_record` (part B); docs/labs/lab5-learner.md.
;
;
; A small version of the paper's learner (asm-learner/learner.asm is the whole one):
; three cases, four actions, one automaton (a row of four probabilities) per case.
;   cases:   0 nothing near, 1 obstacle near on the right, 2 obstacle near on the left
;   actions: 0 ahead, 1 spin left, 2 spin right, 3 back (each wheel at speed 10)
; Every 200 ms: evaluate the action that ran (Alpha), update its case's automaton, choose
; the next action by a roulette wheel over the case's probabilities and drive it.
; Probabilities are bytes summing to PROB_TOTAL = 240 in every row; an update moves up
; to STEP from each of the other three actions to the chosen one (Alpha = +1) or from the
; chosen one to each of the others (Alpha = -1), so the total stays exact.
; Alpha (the paper's rules, reduced to a sign):
;   case 0: ahead +1, back -1, a spin 0 (the paper: Alpha = (LeftSpeed + RightSpeed) * 3);
;   cases 1, 2: +1 when the forward range grew by more than FD_DEAD counts (getting away),
;     -1 when it shrank by more, else 0 (the paper: Alpha = FrontDir).
; Mode switches: bit 2 = share (send every evaluated record, apply every good record
; received); bit 3 = observer (do not move or learn by itself: only apply what it hears).
; Record on the air, 5 bytes: A5h, ID, case << 4 | action, Alpha, check
; (ID xor CA xor Alpha xor 5Ah); IDs count up, a gap is a lost record.
            include "../../asm-learner/include/hw.inc"
VBASE       equ 00h
NCASES      equ 3
NACTS       equ 4
PROB_TOTAL  equ 240
STEP        equ 4
NEAR_CNT    equ 350 * 1000 / 686    ; 350 mm: "relatively near" (510 counts)
FD_DEAD     equ 15                  ; 15 counts = 10 mm: no change
FWD         equ MODE_FWD | 10
REV         equ MODE_REV | 10
SYNC        equ 0A5h
; RAM (the host reads these by name)
prob        equ RAM_START + 00h     ; NCASES x NACTS bytes, case-major
tick        equ RAM_START + 10h
phase       equ RAM_START + 11h     ; ticks since the last decision
running     equ RAM_START + 12h     ; an action is being driven
cur_case    equ RAM_START + 13h
cur_act     equ RAM_START + 14h
alpha       equ RAM_START + 15h
share       equ RAM_START + 16h     ; switch bit 2
observer    equ RAM_START + 17h     ; switch bit 3
front0      equ RAM_START + 18h     ; forward range when the action was chosen
r_fwd       equ RAM_START + 1Ah
r_left      equ RAM_START + 1Ch
r_right     equ RAM_START + 1Eh
rng         equ RAM_START + 20h     ; 16-bit LFSR
evals       equ RAM_START + 22h     ; own evaluations (16 bits)
rec_tx      equ RAM_START + 24h     ; records sent
rec_rx      equ RAM_START + 26h     ; records received with a good check
rec_lost    equ RAM_START + 28h     ; records missed, from the gaps in the IDs
rec_bad     equ RAM_START + 2Ah     ; records that failed the check
rec_applied equ RAM_START + 2Ch     ; received records that changed the table (Alpha <> 0)
tx_id       equ RAM_START + 2Eh
rx_pos      equ RAM_START + 2Fh     ; 0 hunting SYNC, 1..4 bytes of the body so far
rx_buf      equ RAM_START + 30h     ; ID, CA, Alpha, check
last_id     equ RAM_START + 34h
have_id     equ RAM_START + 35h
            assert (prob & 0FFh) + NCASES * NACTS <= 100h   ; a row's address fits in L

            org 0
            di
            ld sp,0
            ld hl,RAM_START             ; seed: XOR-fold the power-on RAM (256 bytes)
            ld bc,0
            ld d,128
fold:       ld a,(hl)
            xor b
            ld b,a
            inc hl
            ld a,(hl)
            xor c
            ld c,a
            inc hl
            dec d
            jr nz,fold
            push bc
            ld hl,RAM_START             ; clear the variables
            ld de,RAM_START + 1
            ld bc,0FFh
            ld (hl),0
            ldir
            pop bc
            ld a,b
            or c
            jr nz,seed_ok
            inc c                       ; an LFSR cannot leave 0
seed_ok:    ld (rng),bc
            ld hl,prob                  ; every action equally likely
            ld b,NCASES * NACTS
init_p:     ld (hl),PROB_TOTAL / NACTS
            inc hl
            djnz init_p
            in a,(PANEL_SWITCHES)
            ld b,a
            and 04h
            ld (share),a
            ld a,b
            and 08h
            ld (observer),a
            ld a,vectors >> 8
            ld i,a
            im 2
            ld a,VBASE
            out (INTC_VECTOR),a
            ; CHANNEL: keep TX_CH, RX_CH = TX_CH xor 1, TX_EN when sharing and not observing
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
            ld a,(observer)
            or a
            jr nz,no_tx
            ld a,(share)
            or a
            jr z,no_tx
            set 7,b
no_tx:      ld a,b
            out (IR_CHANNEL),a
            ld a,(share)
            or a
            ld a,1 << SRC_TIMER1
            jr z,no_rx
            ld a,IR_RX_IE
            out (IR_CTRL),a
            ld a,1 << SRC_TIMER1 | 1 << SRC_IR
no_rx:      out (INTC_ENABLE),a
            ld a,125                    ; 10 Hz, as in lab 2
            out (TMR_TC0),a
            ld a,25
            out (TMR_TC1),a
            ld a,TMR_IE | TMR_COUNTER | TMR_RUN
            out (TMR_CTRL1),a
            ld a,TMR_P256 | TMR_RUN
            out (TMR_CTRL0),a
            ei

main:       di                          ; check the flag and sleep without a gap
            ld a,(tick)
            or a
            jr nz,main_go
            ei
            halt
            jr main
main_go:    xor a
            ld (tick),a
            ei
            ld a,(observer)
            or a
            jr nz,main                  ; an observer only listens
            call scan
            ld a,(phase)
            inc a
            cp 2
            jr c,main_wait
            call decide
            xor a
main_wait:  ld (phase),a
            jr main

; Evaluate the action that ran, learn, share; then choose and drive the next one.
decide:     ld a,(running)
            or a
            jr z,dec_choose
            call evaluate
            ld (alpha),a
            ld hl,cur_case
            ld b,(hl)
            inc hl
            ld c,(hl)                   ; B = case, C = action
            di                          ; the IR interrupt changes the table too
            call learn
            ei
            ld hl,(evals)
            inc hl
            ld (evals),hl
            ld a,(share)
            or a
            call nz,send_rec
dec_choose: call classify
            ld (cur_case),a
            ld b,a
            di
            call choose
            ei
            ld (cur_act),a
            call drive
            ld a,(cur_act)              ; LEDs: action in bits 3..2, case in bits 1..0
            add a,a
            add a,a
            ld hl,cur_case
            or (hl)
            out (PANEL_LEDS),a
            ld hl,(r_fwd)
            ld (front0),hl
            ld a,1
            ld (running),a
            ret

; A = Alpha (-1, 0, +1) of cur_act in cur_case, from this scan.
evaluate:   ld a,(cur_case)
            or a
            jr nz,ev_near
            ld a,(cur_act)
            or a
            ld a,1                      ; ahead: +1
            ret z
            ld a,(cur_act)
            cp 3
            ld a,0                      ; a spin: 0
            ret nz
            dec a                       ; back: -1
            ret
ev_near:    ld hl,(r_fwd)               ; HL = change of the forward range (signed)
            ld de,(front0)
            or a
            sbc hl,de
            bit 7,h
            jr nz,ev_neg
            ld de,FD_DEAD + 1
            or a
            sbc hl,de
            ld a,0
            ret c                       ; grew by FD_DEAD or less: 0
            inc a
            ret
ev_neg:     ld de,FD_DEAD
            add hl,de
            ld a,0
            ret c                       ; shrank by FD_DEAD or less: 0
            dec a
            ret

; The update. B = case, C = action, A = Alpha. Call with interrupts off.
learn:      ; TODO (part A): Alpha = 0: nothing. Else find the case's row (prob + 4 x case)
            ; and the chosen action's byte p_n in it; for each other action j:
            ;   Alpha = +1: p_j gives min(STEP, p_j) to p_n;
            ;   Alpha = -1: p_n gives min(STEP, p_n) to p_j.
            ; Every row must still sum to PROB_TOTAL afterwards. You may use A-E, HL, IY.
            ret

; The roulette wheel. B = case -> A = action; an action of probability 0 is never chosen.
choose:     push bc
            call rand8                  ; A = x, 0 .. PROB_TOTAL - 1
            pop bc
            ld e,a
            ld a,b
            add a,a
            add a,a
            add a,prob & 0FFh
            ld l,a
            ld h,prob >> 8
            ld c,0
ch_walk:    ld a,e
            sub (hl)
            jr c,ch_done                ; x < p_i: this one
            ld e,a
            inc hl
            inc c
            ld a,c
            cp NACTS - 1
            jr c,ch_walk
ch_done:    ld a,c
            ret

; A = a random number 0 .. PROB_TOTAL - 1: 8 bits shifted out of the 16-bit Galois LFSR
; x^16 + x^14 + x^13 + x^11 + 1 (mask B400h), redrawn when too big. Uses B, C, HL.
rand8:      ld hl,(rng)
            ld b,8
rn_bit:     srl h
            rr l
            rl c                        ; the bit shifted out, into C
            bit 0,c
            jr z,rn_no
            ld a,h
            xor 0B4h
            ld h,a
rn_no:      djnz rn_bit
            ld (rng),hl
            ld a,c
            cp PROB_TOTAL
            jr nc,rand8
            ret

; A = the case of the last scan.
classify:   ld hl,(r_fwd)
            ld de,(r_left)
            call min16
            ld de,(r_right)
            call min16                  ; HL = the nearest range
            ld de,NEAR_CNT
            or a
            sbc hl,de
            ld a,0
            ret nc                      ; nothing near
            ld hl,(r_right)
            ld de,(r_left)
            or a
            sbc hl,de
            ld a,1                      ; the right one nearer (or a tie): near right
            ret c
            ret z
            inc a                       ; near left
            ret
; HL = min(HL, DE), unsigned.
min16:      push hl
            or a
            sbc hl,de
            pop hl
            ret c
            ex de,hl
            ret

; Drive action A.
drive:      ld e,a
            ld d,0
            ld hl,act_l
            add hl,de
            ld a,(hl)
            out (MOTOR_LEFT),a
            ld hl,act_r
            add hl,de
            ld a,(hl)
            out (MOTOR_RIGHT),a
            ret
act_l:      db FWD, REV, FWD, REV       ; ahead, spin left, spin right, back
act_r:      db FWD, FWD, REV, REV

scan:       ld b,SONAR_FORWARD
            call ping
            ld (r_fwd),hl
            ld b,SONAR_LEFT
            call ping
            ld (r_left),hl
            ld b,SONAR_RIGHT
            call ping
            ld (r_right),hl
            ret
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

; ---- sharing: send the record just evaluated (5 bytes, 42 ms on the air) ----
send_rec:   ld a,SYNC
            call put
            ld a,(tx_id)
            ld d,a
            inc a
            ld (tx_id),a
            ld a,d
            call put
            ld a,(cur_case)
            add a,a
            add a,a
            add a,a
            add a,a
            ld hl,cur_act
            or (hl)
            ld e,a                      ; E = case << 4 | action
            call put
            ld a,(alpha)
            call put
            ld a,(alpha)                ; the check
            xor d
            xor e
            xor 5Ah
            call put
            ld hl,(rec_tx)
            inc hl
            ld (rec_tx),hl
            ret
; Wait until the transmit holding register is free, then hand it A. Uses B.
put:        ld b,a
put_wait:   in a,(IR_STATUS)
            and IR_TX_EMPTY
            jr z,put_wait
            ld a,b
            out (IR_DATA),a
            ret

; ---- sharing: the UART interrupt, a byte at a time ----
ir_isr:     push af
            push bc
            push de
            push hl
            push iy
            in a,(IR_STATUS)
            ld b,a
            and IR_OVERRUN | IR_FRAMING
            jr z,isr_data
            out (IR_STATUS),a
isr_data:   bit 0,b                     ; IR_RX_FULL
            jr z,isr_done
            in a,(IR_DATA)
            ld c,a
            ld a,(rx_pos)
            or a
            jr nz,isr_body
            ld a,c                      ; hunting: only SYNC starts a record
            cp SYNC
            jr nz,isr_done
            ld a,1
            ld (rx_pos),a
            jr isr_done
isr_body:   ld e,a
            dec e
            ld d,0
            ld hl,rx_buf
            add hl,de
            ld (hl),c
            inc a
            ld (rx_pos),a
            cp 5
            jr c,isr_done
            xor a
            ld (rx_pos),a
            call rx_record
isr_done:   pop iy
            pop hl
            pop de
            pop bc
            pop af
            ei
            reti

; A whole record in rx_buf: check it, count it, apply it.
rx_record:  ld hl,rx_buf
            ld a,(hl)
            inc hl
            xor (hl)
            inc hl
            xor (hl)
            inc hl
            xor (hl)
            xor 5Ah
            jr nz,rr_bad
            ld a,(rx_buf + 1)           ; every field in range
            rrca
            rrca
            rrca
            rrca
            and 0Fh
            cp NCASES
            jr nc,rr_bad
            ld b,a
            ld a,(rx_buf + 1)
            and 0Fh
            cp NACTS
            jr nc,rr_bad
            ld c,a
            ld a,(rx_buf + 2)
            inc a
            cp 3
            jr nc,rr_bad
            ld a,(have_id)              ; lost = ID - last ID - 1 (mod 256)
            or a
            jr z,rr_first
            ld a,(last_id)
            ld e,a
            ld a,(rx_buf)
            sub e
            dec a
            ld e,a
            ld d,0
            ld hl,(rec_lost)
            add hl,de
            ld (rec_lost),hl
rr_first:   ld a,(rx_buf)
            ld (last_id),a
            ld a,1
            ld (have_id),a
            ld hl,(rec_rx)
            inc hl
            ld (rec_rx),hl
            ; TODO (part B): apply it: Alpha (rx_buf + 2) = 0 changes nothing; else the same
            ;       update as our own (B = case, C = action are set), and count it in
            ;       rec_applied. (We are in the interrupt handler: interrupts are off.)
            ret
rr_bad:     ld hl,(rec_bad)
            inc hl
            ld (rec_bad),hl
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
vectors:    dw ir_isr                   ; source 0: the IR UART
            ds 2 * (SRC_TIMER1 - 1), 0
            dw tick_isr                 ; source 3: timer channel 1
