//! Scenario input a careless or hostile user might write (issue 11): ROM files that are not
//! images, nonsense geometry, and the Rust builder that the TOML loader fronts.

use robo80_emu::scenario::{RobotSpec, Scenario, ScenarioBuilder, MAX_COORD_MM};
use robo80_emu::sim::{Machine, Sim, SimOptions};
use robo80_emu::world::{Arena, DVec2, Pose};
use std::path::PathBuf;

fn dir(name: &str) -> PathBuf {
    let d =
        std::env::temp_dir().join(format!("robo80-scenario-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn one_robot_with_rom(rom: &str) -> String {
    format!(
        "seed = 1\nduration_s = 1.0\n[[arena]]\nshape = \"ellipse\"\nsemi_x_mm = 900.0\nsemi_y_mm = 650.0\n\
         [[robot]]\nkind = \"learning\"\nrom = \"{rom}\"\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = 0.0\nir_channel = 0\narena = 0\n"
    )
}

fn sim_error(d: &std::path::Path, rom_file: &str, contents: &[u8]) -> String {
    std::fs::write(d.join(rom_file), contents).unwrap();
    std::fs::write(d.join("s.toml"), one_robot_with_rom(rom_file)).unwrap();
    let sc = Scenario::from_file(&d.join("s.toml")).unwrap();
    match Sim::new(&sc, SimOptions::default()) {
        Ok(_) => panic!("{rom_file} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_scenario_rom_in_assembly_is_assembled_and_non_images_are_refused() {
    let d = dir("rom");
    // DI; LD A,42h; HALT = F3 3E 42 76 (Zilog manual opcode table).
    std::fs::write(d.join("prog.asm"), "    di\n    ld a, 42h\nhere: halt\n").unwrap();
    std::fs::write(d.join("s.toml"), one_robot_with_rom("prog.asm")).unwrap();
    let sc = Scenario::from_file(&d.join("s.toml")).unwrap();
    let sim = Sim::new(&sc, SimOptions::default()).unwrap();
    let Machine::Learning(r) = &sim.robots[0].machine else { panic!("not a learning robot") };
    assert_eq!([r.hw.peek(0), r.hw.peek(1), r.hw.peek(2), r.hw.peek(3)], [0xF3, 0x3E, 0x42, 0x76]);
    assert_eq!(sim.robots[0].symbols.get("here"), Some(&3));

    let e = sim_error(&d, "bad.asm", b"    ld a,\n");
    assert!(e.contains("bad.asm:1:"), "{e}");
    let e = sim_error(&d, "empty.asm", b"; nothing here\n");
    assert!(e.contains("empty program"), "{e}");
    let e = sim_error(&d, "source.bin", b"    di\n    ld a, 42h\nhere: halt\n");
    assert!(e.contains("text") && e.contains(".asm"), "{e}");
    let e = sim_error(&d, "empty.bin", b"");
    assert!(e.contains("empty"), "{e}");
    let e = sim_error(&d, "big.bin", &vec![0x00u8; 40_000]);
    assert!(e.contains("larger than 32768"), "{e}");
    let e = sim_error(&d, "blank.bin", &[0xFFu8; 1024]);
    assert!(e.contains("blank"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

const HEAD: &str = "seed = 1\nduration_s = 1.0\n";
const ARENA: &str = "[[arena]]\nshape = \"ellipse\"\nsemi_x_mm = 900.0\nsemi_y_mm = 650.0\n";
const ROBOT: &str =
    "[[robot]]\nkind = \"dwarf\"\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = 0.0\narena = 0\n";

fn refused(text: &str) -> robo80_emu::scenario::Located {
    match Scenario::parse(text, "x.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.located().expect("a located error").clone(),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn nonsense_scenarios_are_refused_with_located_errors() {
    // No robots.
    let e = refused(&format!("{HEAD}{ARENA}"));
    assert!(e.message.contains("no robot"), "{e}");
    // An obstacle outside every arena.
    let text = format!("{HEAD}{ARENA}[[obstacle]]\nshape = \"cylinder\"\nx_mm = 5000.0\ny_mm = 0.0\nradius_mm = 40.0\n{ROBOT}");
    let e = refused(&text);
    assert!(e.message.contains("outside every arena"), "{e}");
    assert_eq!(e.line, line_of(&text, "[[obstacle]]"), "{e}");
    // A collinear polygon (zero area).
    let text = format!("{HEAD}[[arena]]\nshape = \"polygon\"\nvertices_mm = [[0, 0], [1000, 0], [2000, 0]]\n{ROBOT}");
    let e = refused(&text);
    assert!(e.message.contains("area"), "{e}");
    // A vertex with three coordinates.
    let text = format!("{HEAD}[[arena]]\nshape = \"polygon\"\nvertices_mm = [[-900, -900], [900, -900, 7], [900, 900], [-900, 900]]\n{ROBOT}");
    let e = refused(&text);
    assert!(e.message.contains("found 3 numbers"), "{e}");
    assert_eq!(
        e.column,
        text.lines().nth(e.line - 1).unwrap().find("[900, -900, 7]").unwrap() + 1,
        "{e}"
    );
    // Coordinates of 1e299.
    let text = format!(
        "{HEAD}[[arena]]\nshape = \"ellipse\"\nsemi_x_mm = 1e299\nsemi_y_mm = 650.0\n{ROBOT}"
    );
    let e = refused(&text);
    assert!(e.message.contains(&format!("{MAX_COORD_MM}")), "{e}");
    let text = format!("{HEAD}{ARENA}[[robot]]\nkind = \"dwarf\"\nx_mm = 1e299\ny_mm = 0.0\nheading_deg = 0.0\narena = 0\n");
    let e = refused(&text);
    assert_eq!(e.line, line_of(&text, "x_mm = 1e299"), "{e}");
    // A run of a million years.
    let e = refused(&format!("seed = 1\nduration_s = 3e13\n{ARENA}{ROBOT}"));
    assert_eq!(e.line, 2, "{e}");
}

#[test]
fn a_dwarfs_clock_keys_are_bounded_located_and_for_dwarfs_only() {
    let with = |keys: &str| format!("{HEAD}{ARENA}{ROBOT}{keys}");
    let ok =
        Scenario::parse(&with("phase_t = 199979\ncrystal_ppm = -12.3456\n"), "x.toml").unwrap();
    // 12.3456 ppm is kept to the nearest ppb: 12,346.
    assert_eq!((ok.robots[0].phase_t, ok.robots[0].crystal_ppb), (Some(199_979), Some(-12_346)));
    let none = Scenario::parse(&with(""), "x.toml").unwrap();
    assert_eq!((none.robots[0].phase_t, none.robots[0].crystal_ppb), (None, None));
    for (keys, needle, says) in [
        ("phase_t = 199980\n", "199980", "0 to 199979"),
        ("phase_t = -1\n", "-1", "0 to 199979"),
        ("crystal_ppm = 100.5\n", "100.5", "-100 to 100"),
        ("crystal_ppm = nan\n", "nan", "-100 to 100"),
    ] {
        let text = with(keys);
        let e = refused(&text);
        assert!(e.message.contains(says), "{e}");
        assert_eq!(e.line, line_of(&text, keys.trim_end()), "{e}");
        assert_eq!(e.column, text.lines().nth(e.line - 1).unwrap().find(needle).unwrap() + 1);
    }
    let text = format!("{HEAD}{ARENA}[[robot]]\nkind = \"learning\"\nir_channel = 0\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = 0.0\narena = 0\nphase_t = 5\n");
    let e = refused(&text);
    assert!(e.message.contains("firmware"), "{e}");
    assert_eq!(e.line, line_of(&text, "phase_t"), "{e}");
    // The builder refuses what the loader refuses.
    let spec = RobotSpec {
        crystal_ppb: Some(100_001),
        ..RobotSpec::dwarf(Pose::from_degrees(0.0, 0.0, 0.0), 0)
    };
    let e = ScenarioBuilder::new("b").arena(Arena::paper_ellipse(DVec2::ZERO)).robot(spec).build();
    assert!(e.unwrap_err().message.contains("100 ppm"));
}

#[test]
fn the_builder_takes_every_seed_and_checks_what_the_loader_checks() {
    let dwarf = |x: f64| RobotSpec::dwarf(Pose::from_degrees(x, 0.0, 0.0), 0);
    let sc = ScenarioBuilder::new("b")
        .seed(u64::MAX)
        .arena(Arena::paper_ellipse(DVec2::ZERO))
        .robot(dwarf(0.0))
        .build()
        .unwrap();
    assert_eq!(sc.seed, u64::MAX);
    let e = ScenarioBuilder::new("b")
        .arena(Arena::paper_ellipse(DVec2::ZERO))
        .robot(dwarf(850.0))
        .build();
    assert!(e.unwrap_err().message.contains("does not fit inside arena 0"));
    let e = ScenarioBuilder::new("b").arena(Arena::paper_ellipse(DVec2::ZERO)).build();
    assert!(e.unwrap_err().message.contains("no robot"));
    // The builder's defaults are the file's defaults.
    let text = format!("{HEAD}{ARENA}{ROBOT}");
    let from_file = Scenario::parse(&text, "x.toml").unwrap();
    assert_eq!(from_file.robots[0].rom, dwarf(0.0).rom);
    assert_eq!(from_file.robots[0].mode, dwarf(0.0).mode);
}

#[test]
fn a_nan_heading_is_pointed_at_and_a_huge_line_is_clipped_and_a_bom_is_accepted() {
    let text = format!("{HEAD}{ARENA}[[robot]]\nkind = \"dwarf\"\nx_mm = 0.0\ny_mm = 0.0\nheading_deg = nan\narena = 0\n");
    let e = refused(&text);
    assert_eq!((e.line, e.column), (line_of(&text, "heading_deg = nan"), 15), "{e}");
    assert!(e.to_string().lines().last().unwrap().ends_with("^^^"), "{e}");
    // A 300,000-character line with the error at its end.
    let long =
        format!("{HEAD}# {}\n{ARENA}{ROBOT}mode = [{}99]\n", "x".repeat(10), "1, ".repeat(100_000));
    let e = refused(&long);
    assert!(e.source_line.chars().count() < 200, "{} characters shown", e.source_line.len());
    assert!(e.to_string().len() < 1000);
    // A byte-order mark.
    let d = dir("bom");
    std::fs::write(d.join("b.toml"), format!("\u{FEFF}{HEAD}{ARENA}{ROBOT}")).unwrap();
    assert_eq!(Scenario::from_file(&d.join("b.toml")).unwrap().robots.len(), 1);
    let _ = std::fs::remove_dir_all(&d);
}
