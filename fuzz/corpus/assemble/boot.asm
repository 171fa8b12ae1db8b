; robo80 boot stub: the first code the learning robot runs after reset.
;
; Memory map (docs/: 32 KiB ROM, 32 KiB RAM):
;   0000h-7FFFh  ROM (this image)
;   8000h-FFFFh  RAM
; The stub disables interrupts, points SP at the top of RAM, clears all of RAM, marks that it
; got there, and halts. The learner replaces everything after `reset` (its own issue).

ROM_START   equ 0000h
ROM_SIZE    equ 8000h
RAM_START   equ 8000h
RAM_SIZE    equ 8000h
STACK_TOP   equ 0000h              ; the first PUSH writes FFFFh and FFFEh
BOOT_OK     equ 0A5h               ; value left in boot_done once RAM is clear

; RAM variables the host can find by name.
boot_done   equ RAM_START          ; BOOT_OK after the stub ran

            org ROM_START
reset:      di
            ld sp,STACK_TOP
            ld hl,RAM_START        ; clear RAM: (HL) = 0, then copy it forward
            ld de,RAM_START+1
            ld bc,RAM_SIZE-1
            ld (hl),0
            ldir
            ld a,BOOT_OK
            ld (boot_done),a
idle:       halt                   ; interrupts are off: stay here
            jr idle

            assert $ <= ROM_START+ROM_SIZE, "the boot stub must fit in the ROM"
