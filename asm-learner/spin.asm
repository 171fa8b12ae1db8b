; spin.asm: a CPU that never rests. With interrupts off it loops forever, so the board can
; never skip idle time: the benchmark's "busy robot".
            org 0
            di
spin:       jr spin                 ; 12 T-states a turn, 666,667 turns a second
