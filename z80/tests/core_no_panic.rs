//! The core runs any byte sequence, in any interrupt mode, with interrupts and NMIs arriving
//! at any time, without panicking, and its clock always moves forward. The same property with
//! arithmetic overflow checked is the `core` fuzz target's (`fuzz/fuzz_targets/core.rs`, built
//! with overflow checks and debug assertions, run by CI).

use proptest::prelude::*;
use robo80_z80::chaos::ChaosBus;
use robo80_z80::Z80;

// Both tests use one bus type and step through `step_out_of_line`: each bus type and each
// inlined `step` is a whole copy of the core, and the test binary's build time is the copies'.

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(80), ..ProptestConfig::default() })]

    #[test]
    fn any_program_any_mode_any_interrupts(
        seed in 1u64..u64::MAX,
        im in 0u8..3,
        int_density in 0u8..64,
        nmi_density in 0u8..4,
        i in any::<u8>(),
        sp in any::<u16>(),
        iff in any::<bool>(),
    ) {
        let mut bus =
            ChaosBus { mem: vec![0; 0x10000], x: seed, int_density, nmi_density, max_wait: 2 };
        for k in 0..0x10000 {
            bus.mem[k] = bus.draw();
        }
        let mut cpu = Z80::new();
        cpu.regs.im = im;
        cpu.regs.i = i;
        cpu.regs.sp = sp;
        cpu.regs.iff1 = iff;
        cpu.regs.iff2 = iff;
        for _ in 0..20_000 {
            let before = cpu.t;
            let took = cpu.step_out_of_line(&mut bus);
            prop_assert!(took >= 4, "every step takes at least one M1 cycle");
            prop_assert_eq!(cpu.t, before + took as u64);
        }
    }
}

#[test]
fn a_rom_of_nothing_but_prefixes_returns_from_every_step() {
    // 64 KiB of DD, no interrupts, no wait states: each step takes one prefix (4 T) and
    // returns; the host never hangs.
    let mut bus =
        ChaosBus { mem: vec![0xDD; 0x10000], x: 1, int_density: 0, nmi_density: 0, max_wait: 0 };
    let mut cpu = Z80::new();
    let took: Vec<u32> = (0..100).map(|_| cpu.step_out_of_line(&mut bus)).collect();
    // The first step fetches DD and the next DD (8 T); every later one a single prefix.
    assert_eq!(took[0], 8);
    assert!(took[1..].iter().all(|&t| t == 4));
    assert_eq!(cpu.regs.pc, 101);
    assert_eq!(cpu.regs.r, 101);
}
