; Test ROM: left motor forward at full speed, right motor reverse at level 7 of 15; then halt.
            include "../include/hw.inc"
            org 0
            di
            ld a,MODE_FWD | 15
            out (MOTOR_LEFT),a
            ld a,MODE_REV | 7
            out (MOTOR_RIGHT),a
idle:       halt
            jr idle
