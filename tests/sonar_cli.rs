//! `robo80 sonar` against hand-computed cases: what the sets latch in front of a flat wall.

use std::process::Command;

fn robo80(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_robo80")).args(args).output().unwrap()
}

fn stdout(args: &[&str]) -> String {
    let out = robo80(args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The row of `set` in the reading table: (latched, pings, mean range).
fn row(text: &str, set: &str) -> (u32, u32, Option<f64>) {
    let line = text.lines().find(|l| l.starts_with(&format!("| {set} |"))).unwrap();
    let cells: Vec<&str> = line.split('|').map(str::trim).collect();
    let (got, of) = cells[2].split_once('/').unwrap();
    (got.parse().unwrap(), of.parse().unwrap(), cells[3].parse().ok())
}

#[test]
fn a_wall_met_head_on_at_300_mm_reads_300_mm_on_every_ping() {
    // The echo (0.9737 x 1000 / 600 x 0.914 = 1.48, i.e. 297 mV) arrives at 600 mm / 0.343
    // mm/us = 1749.3 us and crosses the 20 mV floor within a few microseconds of its rise:
    // tick 438 (1752 us) = 300.5 mm.
    let t = stdout(&["sonar", "--distance-mm", "300", "--incidence-deg", "0", "--pings", "10"]);
    let (got, of, mean) = row(&t, "forward");
    assert_eq!((got, of), (10, 10), "{t}");
    assert!((mean.unwrap() - 300.0).abs() < 5.0, "{t}");
}

#[test]
fn a_smooth_wall_outside_the_main_lobe_times_out() {
    // 60 degrees off the forward axis: beyond the lobe's first null (54.2 degrees), and a
    // smooth wall's diffuse return is far under the 20 mV floor.
    let t =
        stdout(&["sonar", "--distance-mm", "300", "--incidence-deg", "60", "--material", "smooth"]);
    assert_eq!(row(&t, "forward").0, 0, "{t}");
    // The front-right set faces the wall 15 degrees off its normal: it hears it.
    assert_eq!(row(&t, "front-right").0, 20, "{t}");
}

#[test]
fn nearer_than_the_minimum_range_reads_30_mm() {
    let t = stdout(&["sonar", "--distance-mm", "10"]);
    let (got, _, mean) = row(&t, "forward");
    assert_eq!(got, 20, "{t}");
    assert!((mean.unwrap() - 30.0).abs() < 1.5, "{t}");
}

#[test]
fn a_sweep_writes_its_table_and_plot() {
    let dir = std::env::temp_dir().join(format!("robo80-sonar-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, svg) = (dir.join("sweep.csv"), dir.join("sweep.svg"));
    let t = stdout(&[
        "sonar",
        "--sweep",
        "--distances",
        "200,500",
        "--step-deg",
        "30",
        "--pings",
        "4",
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(t.contains("wrote"), "{t}");
    let c = std::fs::read_to_string(&csv).unwrap();
    // Header and 2 distances x 4 angles (0, 30, 60, 90).
    assert_eq!(c.lines().count(), 1 + 2 * 4, "{c}");
    assert!(c.starts_with("distance_mm,incidence_deg,forward_detection_rate"), "{c}");
    // Head on at 200 mm the forward set always latches.
    assert!(c.lines().nth(1).unwrap().starts_with("200,0,1.0000,"), "{c}");
    let s = std::fs::read_to_string(&svg).unwrap();
    // Two panels for each of three sets, a line per distance in each.
    assert_eq!(s.matches("<polyline").count(), 3 * 2 * 2, "{s:.400}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    for args in [
        &["sonar", "--material", "marble"][..],
        &["sonar", "--pings", "0"],
        &["sonar", "--sweep", "--distances", "100,abc"],
        &["sonar", "--scenario", "builtin:paper", "--robot", "9"],
        &["sonar", "--scenario", "builtin:paper", "--pose", "1,2"],
    ] {
        let out = robo80(args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).starts_with("robo80 sonar: "), "{args:?}");
    }
}

#[test]
fn a_scenario_pose_is_read_where_the_robot_stands() {
    // The paper's robot 0 at its arena's centre facing +x: the forward set 800 mm from the
    // ellipse's vertex (a strong, focused echo).
    let t = stdout(&["sonar", "--scenario", "builtin:paper", "--pose=-1000,0,0", "--pings", "5"]);
    let (got, _, mean) = row(&t, "forward");
    assert_eq!(got, 5, "{t}");
    assert!((mean.unwrap() - 800.0).abs() < 5.0, "{t}");
}

#[test]
fn a_dwarf_in_a_scenario_is_read_with_its_own_two_pairs() {
    // A Dwarf at (-240, 0) facing +x, an 80 mm pole at the origin. Its left pair sits at body
    // (100, 35): world (-140, 35), 144.3 mm from the pole's centre, so the nearest point of the
    // pole is 104.3 mm away (the right pair's mirror image too). A threshold crossing comes on
    // the echo's rise, after its arrival, never before: 104.3 mm to 15 mm more.
    let dir = std::env::temp_dir().join(format!("robo80-sonar-dwarf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("pole.toml");
    std::fs::write(
        &path,
        "seed = 1\nduration_s = 1.0\n\
         [[arena]]\nshape = \"ellipse\"\nx_mm = 0.0\ny_mm = 0.0\nsemi_x_mm = 900.0\nsemi_y_mm = 650.0\n\
         [[obstacle]]\nshape = \"cylinder\"\nx_mm = 0.0\ny_mm = 0.0\nradius_mm = 40.0\n\
         [[robot]]\nkind = \"dwarf\"\nmode = 0\nx_mm = -240.0\ny_mm = 0.0\nheading_deg = 0.0\narena = 0\n",
    )
    .unwrap();
    let p = path.to_str().unwrap();
    // `--pose -240,0,0`: a leading minus is the value, not an option.
    let t = stdout(&["sonar", "--scenario", p, "--pose", "-240,0,0", "--pings", "5"]);
    let expected_mm = (140.0f64.hypot(35.0)) - 40.0;
    for set in ["left", "right"] {
        let (got, of, mean) = row(&t, set);
        assert_eq!((got, of), (5, 5), "{t}");
        let late_mm = mean.unwrap() - expected_mm;
        assert!((0.0..15.0).contains(&late_mm), "{set}: {late_mm} mm late\n{t}");
    }
    assert!(!t.contains("| forward |"), "a Dwarf has no forward set\n{t}");
    // A learning robot cannot be read as a Dwarf.
    let out = robo80(&["sonar", "--scenario", "builtin:paper", "--dwarf"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is a learning robot"));
    std::fs::remove_dir_all(&dir).unwrap();
}
