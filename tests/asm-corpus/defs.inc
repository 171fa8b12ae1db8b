; included by directives.asm
INCLUDED_VALUE: equ 42
included_label: db INCLUDED_VALUE
