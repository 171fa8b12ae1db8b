//! ROM behaviour as reviewed snapshots (robo80_emu::testing): what the shipped learner and a
//! Seven Dwarf do in their arenas. A change in firmware, devices or world that changes what a
//! robot does shows up here as a diff to review (`INSTA_UPDATE=always`, then read the .snap).

use robo80_emu::scenario::Scenario;
use robo80_emu::testing::{record, Recording};
use robo80_emu::Tstates;

#[test]
fn the_learner_drives_and_learns_in_the_papers_arena() {
    let rec = Recording {
        ports: Some(vec![0x30, 0x31]),
        max_port_lines: 30,
        ram: vec![("prob".into(), 18), ("evals".into(), 2), ("pkt_tx".into(), 2)],
        pose_every_ms: 500,
        ..Recording::new(0, Tstates::from_ms(2_000))
    };
    insta::assert_snapshot!(record(&Scenario::paper(), &rec).unwrap());
}

#[test]
fn a_dwarf_avoids_in_its_ellipse() {
    // The ideal clock (phase 0, exact crystal) keeps the latches where a reader can check them
    // by hand, at 200,000 k + 24,320 T; a drawn clock is tested in emu/tests/board_dwarf.rs.
    let text = "seed = 7\nduration_s = 2.0\n\n\
        [[arena]]\nshape = \"ellipse\"\nx_mm = 0.0\ny_mm = 0.0\nsemi_x_mm = 900.0\nsemi_y_mm = 650.0\nwall_height_mm = 120.0\n\n\
        [[robot]]\nkind = \"dwarf\"\nrom = \"builtin:paper\"\nmode = 0\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = 30.0\narena = 0\nphase_t = 0\ncrystal_ppm = 0.0\n";
    let scenario = Scenario::parse(text, "dwarf.toml").unwrap();
    let rec = Recording {
        max_port_lines: 12,
        pose_every_ms: 250,
        ..Recording::new(0, Tstates::from_ms(2_000))
    };
    insta::assert_snapshot!(record(&scenario, &rec).unwrap());
}
