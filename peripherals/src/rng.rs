//! Seeded randomness: one PCG32 stream per noise source, so adding a source never shifts the
//! numbers another source sees. The peripherals' stream ids are listed here; the simulation's
//! own (the IR links' loss processes, from `LINK_STREAM` = 1000h up) are in `emu/src/sim.rs`.

use rand_core::RngCore;
use rand_pcg::Pcg32;

/// Sonar receiver noise, set k uses `SONAR_NOISE + k`.
pub const SONAR_NOISE: u64 = 0x0100;
/// Motor-to-motor mismatch, motor k uses `MOTOR_MISMATCH + k`.
pub const MOTOR_MISMATCH: u64 = 0x0200;
/// IR receiver bit errors.
pub const IR_BIT_ERRORS: u64 = 0x0300;
/// Seven Dwarf sonar noise, pair k uses `DWARF_SONAR_NOISE + k`.
pub const DWARF_SONAR_NOISE: u64 = 0x0400;
/// The learning robot's SRAM contents at power-on.
pub const SRAM_POWER_ON: u64 = 0x0500;
/// A Seven Dwarf's clock: its crystal's error and its power-on phase (`dwarf::DwarfClock`).
pub const DWARF_CLOCK: u64 = 0x0600;

/// The generator for `stream` under `seed`.
pub fn stream(seed: u64, stream: u64) -> Pcg32 {
    Pcg32::new(seed, stream)
}

/// A uniform number in [0, 1) with 53 random bits.
pub fn uniform01(rng: &mut Pcg32) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A standard normal number (Box-Muller; uses two uniforms per call, keeps no state so the
/// sequence is a pure function of the stream position).
pub fn gaussian(rng: &mut Pcg32) -> f64 {
    let u1 = 1.0 - uniform01(rng); // (0, 1], so ln is finite
    let u2 = uniform01(rng);
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_independent_and_repeatable() {
        let a1: Vec<u32> =
            (0..4).map(|_| 0).scan(stream(7, 1), |r, _: u32| Some(r.next_u32())).collect();
        let a2: Vec<u32> =
            (0..4).map(|_| 0).scan(stream(7, 1), |r, _: u32| Some(r.next_u32())).collect();
        let b: Vec<u32> =
            (0..4).map(|_| 0).scan(stream(7, 2), |r, _: u32| Some(r.next_u32())).collect();
        assert_eq!(a1, a2);
        assert_ne!(a1, b);
    }

    #[test]
    fn gaussian_has_unit_variance() {
        // 20,000 samples: the sample variance of N(0,1) has standard error sqrt(2/n) = 0.01.
        let mut r = stream(1, 9);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| gaussian(&mut r)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "var {var}");
    }
}
