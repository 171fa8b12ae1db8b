//! The world's state survives a serde round trip bit for bit, and a restored world goes on
//! exactly like the original. (Snapshot files do not use this serde: they go through the
//! documented schema, `robo80_emu::snapshot::schema`, docs/snapshots.md.)

use robo80_emu::scenario::Scenario;
use robo80_emu::world::{GilbertElliott, WheelSpeeds, World};

#[test]
fn world_round_trips_through_json_and_continues_identically() {
    let mut w = Scenario::paper().world();
    for k in 0..5000 {
        let turn = f64::from(k % 700) * 0.7;
        w.step(
            &[WheelSpeeds::new(900.0, 900.0 - turn), WheelSpeeds::new(650.0 + turn, 700.0)],
            0.001,
        );
    }
    let text = serde_json::to_string(&w).unwrap();
    let mut back: World = serde_json::from_str(&text).unwrap();
    assert_eq!(back, w);
    for _ in 0..3000 {
        let s = [WheelSpeeds::new(1000.0, 400.0), WheelSpeeds::new(-300.0, 800.0)];
        w.step(&s, 0.001);
        back.step(&s, 0.001);
    }
    for (a, b) in w.robots.iter().zip(&back.robots) {
        assert_eq!(a.pose.x_mm.to_bits(), b.pose.x_mm.to_bits());
        assert_eq!(a.pose.heading_rad.to_bits(), b.pose.heading_rad.to_bits());
        assert_eq!(a.collisions, b.collisions);
    }
}

#[test]
fn loss_state_round_trips() {
    let ge =
        GilbertElliott { bad: true, ..GilbertElliott::calibrated(0.1, 230, 120.0, 0.5).unwrap() };
    let back: GilbertElliott = serde_json::from_str(&serde_json::to_string(&ge).unwrap()).unwrap();
    assert_eq!(back, ge);
    assert_eq!(back.p_good_to_bad.to_bits(), ge.p_good_to_bad.to_bits());
}
