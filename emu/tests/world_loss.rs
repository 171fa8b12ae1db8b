//! The Gilbert-Elliott loss process.

use rand_core::SeedableRng;
use rand_pcg::Pcg64;
use robo80_emu::world::GilbertElliott;

/// 23 bytes (2 sync + 1 id + 18 record bytes + 2 checksum) of 10 UART bits.
const PACKET_BITS: u32 = 230;

#[test]
fn default_loses_about_ten_percent_of_packets() {
    // Stationary bad share: 120 / (120 + 3256) = 0.035545. Exact forward recursion gives
    // 0.1000 (computed independently in Python with the same chain: 0.09999).
    let ge = GilbertElliott::default();
    assert!((ge.stationary_bad() - 0.035545).abs() < 1e-5);
    let p = ge.packet_loss_probability(PACKET_BITS, 0.0);
    assert!((p - 0.100).abs() < 0.001, "{p}");
}

#[test]
fn packet_loss_without_bursts_is_the_binomial_case() {
    // No bad state: 1 - (1 - 1e-3)^230 = 1 - exp(230 ln 0.999) = 1 - exp(-0.230115) = 0.20556.
    let ge = GilbertElliott { p_good_to_bad: 0.0, ..GilbertElliott::default() };
    assert!((ge.packet_loss_probability(PACKET_BITS, 1e-3) - 0.20556).abs() < 1e-5);
}

#[test]
fn monte_carlo_packets_agree_with_the_exact_figure() {
    // 40 000 back-to-back packets: bursts correlate neighbours, so allow +/- 0.015.
    let mut rng = Pcg64::seed_from_u64(1998);
    let mut ge = GilbertElliott::default();
    ge.randomise(&mut rng);
    let n = 40_000;
    let lost = (0..n)
        .filter(|_| (0..PACKET_BITS).fold(false, |bad, _| ge.step(&mut rng, 0.0) | bad))
        .count();
    let frac = lost as f64 / n as f64;
    assert!((frac - 0.100).abs() < 0.015, "{frac}");
}

#[test]
fn skip_matches_the_two_state_closed_form() {
    // One period from Good: Bad with p_gb = 1/3256 = 3.071e-4. Many periods: the stationary
    // share 0.0355. Check by counting over 200 000 chains.
    let mut rng = Pcg64::seed_from_u64(7);
    let count = |n: u64, rng: &mut Pcg64| {
        (0..200_000)
            .filter(|_| {
                let mut ge = GilbertElliott::default();
                ge.skip(n, rng);
                ge.bad
            })
            .count() as f64
            / 200_000.0
    };
    let one = count(1, &mut rng);
    assert!((one - 3.071e-4).abs() < 1.5e-4, "{one}"); // ~61 of 200 000, sd ~8
    let many = count(1_000_000, &mut rng);
    assert!((many - 0.035545).abs() < 0.002, "{many}");
}

#[test]
fn same_seed_same_errors_different_seed_different_errors() {
    let run = |seed: u64| {
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut ge = GilbertElliott::default();
        (0..100_000).map(|_| ge.step(&mut rng, 1e-3)).collect::<Vec<bool>>()
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
}

#[test]
fn bad_state_combines_independent_causes() {
    // Bad: 1 - (1 - 1e-3)(1 - 0.5) = 0.5005; Good: the geometry's 1e-3 alone.
    let mut ge = GilbertElliott::default();
    assert_eq!(ge.error_probability(1e-3), 1e-3);
    ge.bad = true;
    assert!((ge.error_probability(1e-3) - 0.5005).abs() < 1e-12);
}

#[test]
fn calibration_finds_the_default_for_ten_percent() {
    // The default's mean good run (3256 bits) was found the same way, by the Python script
    // quoted in `default_loses_about_ten_percent_of_packets` (3255.6 bits).
    let ge = GilbertElliott::calibrated(0.10, PACKET_BITS, 120.0, 0.5).unwrap();
    assert!((1.0 / ge.p_good_to_bad - 3255.6).abs() < 0.5, "{}", 1.0 / ge.p_good_to_bad);
    assert!((ge.packet_loss_probability(PACKET_BITS, 0.0) - 0.10).abs() < 1e-9);
    // No loss wanted: never Bad.
    assert_eq!(
        GilbertElliott::calibrated(0.0, PACKET_BITS, 120.0, 0.5).unwrap().p_good_to_bad,
        0.0
    );
    assert!(GilbertElliott::calibrated(1.0, PACKET_BITS, 120.0, 0.5).is_none());
}
