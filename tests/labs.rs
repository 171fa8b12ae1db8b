//! The tutorial's lab ROM does what docs/tutorial.md says, at the T-states it predicts.

use std::process::Command;

#[test]
fn the_blink_lab_writes_the_leds_every_1984000_tstates() {
    let rom = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/labs/blink.asm");
    let out = Command::new(env!("CARGO_BIN_EXE_robo80"))
        .args(["trace", rom, "--ms", "1000"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let leds: Vec<(u64, String)> = text
        .lines()
        .filter(|l| l.contains("OUT  port 51h"))
        .map(|l| {
            (
                l.split_whitespace().next().unwrap().parse().unwrap(),
                l.rsplit(' ').next().unwrap().to_string(),
            )
        })
        .collect();
    // 1 s / 248 ms: four ticks, counting 1, 2, 3, 4.
    let values: Vec<&str> = leds.iter().map(|(_, v)| v.as_str()).collect();
    assert_eq!(values, ["01h", "02h", "03h", "04h"]);
    // 31 x 250 x 256 T between zero counts; the CPU wakes from HALT on a 4 T M1 boundary, so
    // each interval is that within 4 T.
    for w in leds.windows(2) {
        let gap = w[1].0 - w[0].0;
        assert!(gap.abs_diff(1_984_000) < 4, "gap {gap}");
    }
}
