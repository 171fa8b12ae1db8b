//! Any bytes as a Z80's memory, in any interrupt mode, with /INT, NMI edges, wait states and
//! interrupt-acknowledge bytes drawn from the input: 20,000 steps never panic (built with
//! overflow checks and debug assertions, so an arithmetic overflow in the core is a crash),
//! every step takes at least one M1 cycle (4 T) and the clock moves by what the step says.
//!
//! The input: 8 header bytes (interrupt mode, /INT and NMI densities, I, SP, IFF, most wait
//! states), then the program, repeated over all 64 KiB. The bus's own choices (port reads,
//! acknowledge bytes, when /INT and NMI come, wait states) come from a xorshift seeded by the
//! input, so a crash input replays exactly.
#![no_main]

use libfuzzer_sys::fuzz_target;
use robo80_z80::chaos::ChaosBus;
use robo80_z80::Z80;

fuzz_target!(|data: &[u8]| {
    let Some((head, program)) = data.split_first_chunk::<8>() else { return };
    // A seed from every input byte (FNV-1a), never zero (xorshift's fixed point).
    let seed = data
        .iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
        | 1;
    let mut bus = ChaosBus {
        mem: if program.is_empty() {
            vec![0; 0x10000]
        } else {
            program.iter().copied().cycle().take(0x10000).collect()
        },
        x: seed,
        int_density: head[1] % 64,
        nmi_density: head[2] % 4,
        max_wait: head[7] % 3,
    };
    let mut cpu = Z80::new();
    cpu.regs.im = head[0] % 3;
    cpu.regs.i = head[3];
    cpu.regs.sp = u16::from_le_bytes([head[4], head[5]]);
    cpu.regs.iff1 = head[6] & 1 != 0;
    cpu.regs.iff2 = head[6] & 2 != 0;
    for _ in 0..20_000 {
        let before = cpu.t;
        let took = cpu.step(&mut bus);
        assert!(took >= 4, "every step takes at least one M1 cycle");
        assert_eq!(cpu.t, before + took as u64, "the clock moves by what the step says");
    }
});
