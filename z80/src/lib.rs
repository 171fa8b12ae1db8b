//! robo80-z80: an NMOS Z80, exact to the T-state.
//!
//! # The contract
//!
//! The core owns the registers and a T-state counter; everything else is reached through a
//! [`Bus`]. The smallest run loop:
//!
//! ```
//! use robo80_z80::{FlatRam, Tstates, Z80};
//!
//! let mut ram = FlatRam::default();
//! // LD A,5 ; ADD A,A ; HALT
//! ram.load(0x0000, &[0x3E, 0x05, 0x87, 0x76]);
//! let mut cpu = Z80::new();
//! while !cpu.regs.halted {
//!     cpu.step(&mut ram);
//! }
//! assert_eq!(cpu.regs.a, 10);
//! // LD A,n (7) + ADD A,A (4) + HALT (4)
//! assert_eq!(cpu.t, Tstates(15));
//! ```
//!
//! [`Z80::step`] runs one instruction (all its prefixes included, see below), or accepts one
//! interrupt, or runs one 4-T-state NOP cycle of HALT, and returns the T-states it took.
//! [`Z80::t`] is the T-state at which the next machine cycle starts.
//!
//! # Machine cycles reported to the bus
//!
//! | machine cycle            | T-states | bus call            | strobe at  |
//! |--------------------------|----------|---------------------|------------|
//! | opcode fetch (M1)        | 4        | `fetch(pc)`         | start + 1  |
//! | memory read              | 3        | `read(addr)`        | start + 1  |
//! | memory write             | 3        | `write(addr, v)`    | start + 1  |
//! | I/O read                 | 4        | `input(port)`       | start + 2  |
//! | I/O write                | 4        | `output(port, v)`   | start + 2  |
//! | INT acknowledge IM 0     | 6        | `int_ack()`         | start + 2  |
//! | INT acknowledge IM 1/2   | 7        | `int_ack()`         | start + 2  |
//! | NMI: dummy opcode fetch  | 5        | `fetch(pc)`         | start + 1  |
//! | internal                 | 1 to 7   | none                |            |
//!
//! Wait states from [`Bus::wait_states`] lengthen the cycle after its strobe.
//!
//! # Interrupts
//!
//! Before each instruction the core samples `/NMI` ([`Bus::nmi_edge`]) and `/INT`
//! ([`Bus::int_line`]) as the Z80 does at the last T-state of the previous instruction.
//!
//! - NMI: 11 T (5 + 3 + 3), jumps to 0066h, IFF1 cleared, IFF2 kept. An NMI edge during an
//!   NMI response is lost: the handler's first instruction always runs (Sainz de Baranda 2022,
//!   Visual Z80 Remix; cited in redcode/Z80 `sources/Z80.c`).
//! - IM 0: the device supplies the instruction (see [`bus`]): each opcode byte in a 6 T
//!   acknowledge cycle, the other bytes in 3 T reads at the unchanged PC, and PC does not
//!   advance (RST n: 13 T; `CALL nn`: 6 + 3 + 3 + 1 + 3 + 3 = 19 T, pushing the interrupted
//!   PC). IM 1: RST 38h in 13 T. IM 2: vector at `I << 8 | bus` in 19 T.
//! - No maskable interrupt is accepted right after EI, after a prefix byte, or after a RETN /
//!   RETI that set IFF1 from 0 to 1 (Sainz de Baranda, "New discovery on Z80 interrupts",
//!   World of Spectrum, 2022; Weissflog 2021, floooh/chips `z80.h`, where RETN/RETI sample
//!   the interrupt before copying IFF2 to IFF1). A chain of RETN does not keep delaying it,
//!   since only the first sees IFF1 != IFF2.
//! - A maskable interrupt accepted right after `LD A,I` / `LD A,R` clears P/V in F (the NMOS
//!   bug: the acknowledge resets IFF2 before P/V is written; Zilog, Z80 Family Data Book,
//!   1989, pp. 412-413). An NMI leaves IFF2 alone, so P/V stays as written (Young, "The
//!   Undocumented Z80 Documented", recommends LD A,I in an NMI handler to read IFF2).
//!
//! # Prefixes
//!
//! A DD or FD prefix followed by another DD or FD does nothing but take its 4 T-states: `step`
//! returns after it (so a ROM full of prefixes cannot hang the host) and the next `step`
//! carries on without sampling interrupts, as the CPU does.
//!
//! Sources: Zilog Z80 CPU User Manual UM0080 (timing per machine cycle); Sean Young, "The
//! Undocumented Z80 Documented" (flags, R, IM 0); the MEMPTR research of Boo-boo and Vladimir
//! Kladov (WZ); Patrik Rak (Q, SCF/CCF). Checked against SingleStepTests, z80test and FUSE (`z80/tests`, the CP/M
//! programs in `tests/`), and for interrupts against z80emu (`z80/tests/z80emu_interrupts.rs`).

//!
//! # Features
//!
//! `serde`: `Serialize`/`Deserialize` for [`Z80`], [`Registers`], [`Tstates`] and [`Cycle`]
//! (for snapshots). Without it the crate has no dependencies.

#![forbid(unsafe_code)]

pub mod bus;
pub mod chaos;
mod cpu;
pub mod time;

pub use bus::{Bus, Cycle, FlatRam};
pub use cpu::flags;
pub use cpu::{Registers, StepKind, Z80};
pub use time::{Tstates, CPU_CLOCK_HZ};
