//! A snapshot is untrusted input: a hand-edited one must be refused with a message that names
//! the field (a JSON path), or, if every value it holds is one the simulation can take, run.
//! Never a panic, an abort or a hang.
//!
//! The property test takes a real snapshot (two learning robots and a Dwarf, 0.3 s into a
//! run, so sonar pings, infrared bytes and motor currents are in flight) and mutates every
//! leaf and every list in it, one at a time, to hostile values; each mutant is loaded and, if
//! accepted, run for 20 ms of robot time.

use robo80_emu::sim::QUANTUM_T;
use robo80_emu::snapshot;
use robo80_emu::testing::hostile_snapshot::{base_snapshot, mutants, places};
use robo80_emu::Tstates;
use serde_json::{json, Value};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

#[test]
fn no_hand_edited_snapshot_crashes_or_hangs_the_simulation() {
    let base = base_snapshot(300);
    let all = places(&base);
    assert!(all.len() > 500, "the snapshot should have hundreds of fields, found {}", all.len());

    // A watchdog: a case that runs 20 s is a hang.
    let started = Arc::new(AtomicU64::new(u64::MAX));
    let clock = Instant::now();
    {
        let started = started.clone();
        std::thread::spawn(move || loop {
            std::thread::sleep(Duration::from_millis(500));
            let s = started.load(Ordering::Relaxed);
            if s != u64::MAX && clock.elapsed().as_millis() as u64 > s + 20_000 {
                eprintln!("a mutated snapshot hung the simulation (see the last case printed)");
                std::process::abort();
            }
        });
    }
    std::panic::set_hook(Box::new(|_| {}));
    let (mut refused, mut ran, mut panics) = (0, 0, Vec::new());
    for (k, path) in all.iter().enumerate() {
        let original = base.pointer(path).expect("a place in the snapshot");
        // Lists get every mutant; a leaf gets two of its value's, rotating, so every kind of
        // mutant meets every kind of field across the file while the test stays short.
        let ms = mutants(original);
        // ROBO80_SNAPSHOT_ALL=1: every mutant everywhere (minutes; for a change to the checks).
        let all_mutants = std::env::var("ROBO80_SNAPSHOT_ALL").is_ok_and(|v| v == "1");
        let picked: Vec<Value> = if all_mutants || original.is_array() || ms.len() <= 2 {
            ms
        } else {
            (0..2).map(|j| ms[(2 * k + j) % ms.len()].clone()).collect()
        };
        for m in picked {
            let mut doc = base.clone();
            *doc.pointer_mut(path).expect("a place in the snapshot") = m.clone();
            let bytes = serde_json::to_vec(&doc).unwrap();
            if let Some(log) = std::env::var_os("ROBO80_SNAPSHOT_CASE_LOG") {
                // Where an abort (which no test can catch) happened: the last case written.
                std::fs::write(log, format!("{path} = {m}")).unwrap();
            }
            started.store(clock.elapsed().as_millis() as u64, Ordering::Relaxed);
            let outcome = std::panic::catch_unwind(|| match snapshot::from_bytes(&bytes) {
                Err(e) => {
                    let msg = e.to_string();
                    assert!(!msg.is_empty());
                    false
                }
                Ok(mut sim) => {
                    let until = sim.now + Tstates(50 * QUANTUM_T);
                    sim.run_until(until, |_| {});
                    let _ = sim.summary();
                    let _ = snapshot::to_bytes(&sim);
                    true
                }
            });
            started.store(u64::MAX, Ordering::Relaxed);
            match outcome {
                Ok(true) => ran += 1,
                Ok(false) => refused += 1,
                Err(_) => panics.push(format!("{path} = {m}")),
            }
        }
    }
    let _ = std::panic::take_hook();
    eprintln!(
        "{} mutants: {refused} refused, {ran} ran, {} panicked",
        refused + ran + panics.len(),
        panics.len()
    );
    assert!(panics.is_empty(), "{} mutants panicked:\n{}", panics.len(), panics.join("\n"));
}

fn refusal(edit: impl Fn(&mut Value)) -> String {
    let mut doc = base_snapshot(300);
    edit(&mut doc);
    match snapshot::from_bytes(&serde_json::to_vec(&doc).unwrap()) {
        Ok(_) => panic!("the edited snapshot was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_refusal_names_the_field() {
    let e = refusal(|d| d["sim"]["links"][0]["rx"] = json!(7));
    assert!(e.contains("sim.links[0].rx"), "{e}");
    let e = refusal(|d| d["sim"]["world"]["bodies"][1]["arena"] = json!(2));
    assert!(e.contains("sim.world.bodies[1].arena"), "{e}");
    // The RAM one byte (two hex digits) short.
    let e = refusal(|d| {
        let ram = d["sim"]["robots"][0]["board"]["learning"]["ram"].as_str().unwrap();
        d["sim"]["robots"][0]["board"]["learning"]["ram"] = json!(ram[2..].to_string());
    });
    assert!(e.contains("sim.robots[0].board.learning.ram") && e.contains("32768 bytes"), "{e}");
    let e = refusal(|d| d["sim"]["robots"][0]["board"]["learning"]["rom"] = json!("zz"));
    assert!(e.contains("sim.robots[0].board.learning.rom"), "{e}");
    let e = refusal(|d| d["sim"]["sonar_model"]["rays"] = json!(100_000));
    assert!(e.contains("sim.sonar_model.rays"), "{e}");
    // A value out of its type's range, or of the wrong type, is named by its path too.
    let e = refusal(|d| d["sim"]["sonar_model"]["rays"] = json!(u64::MAX));
    assert!(e.contains("sim.sonar_model.rays"), "{e}");
    let e = refusal(|d| d["sim"]["robots"][2]["board"]["dwarf"]["mode"] = json!("four"));
    assert!(e.contains("sim.robots[2].board.dwarf.mode"), "{e}");
    let e = refusal(|d| {
        d["sim"]["world"]["bodies"].as_array_mut().unwrap().pop();
    });
    assert!(e.contains("sim.world.bodies"), "{e}");
    let e = refusal(|d| {
        d["sim"]["robots"][0]["board"]["learning"]["timer"]["now_t"] = json!(1u64 << 40)
    });
    assert!(e.contains("sim.robots[0].board.learning.timer.now_t"), "{e}");
    let e = refusal(|d| d["sim"]["robots"][0]["board"]["learning"]["cpu"]["surplus"] = json!(1));
    assert!(e.contains("sim.robots[0].board.learning.cpu") && e.contains("surplus"), "{e}");
}

#[test]
fn impossible_geometry_in_a_snapshot_is_refused_as_the_scenario_loader_would() {
    let e =
        refusal(|d| d["sim"]["world"]["arenas"][0]["shape"]["ellipse"]["semi_x_mm"] = json!(0.0));
    assert!(e.contains("sim.world.arenas[0]"), "{e}");
    let e = refusal(|d| d["sim"]["world"]["bodies"][0]["chassis"]["wheel_base_mm"] = json!(0.0));
    assert!(e.contains("sim.world.bodies[0].chassis.wheel_base_mm"), "{e}");
    let e = refusal(|d| d["sim"]["world"]["bodies"][0]["x_mm"] = json!(5000.0));
    assert!(e.contains("sim.world.bodies[0].x_mm") && e.contains("wall"), "{e}");
}
