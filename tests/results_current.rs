//! The results committed in `docs/results/` are what the current code produces.
//!
//! Two runs of the paper's protocol (shard 0/9: run 0, normal Factor single, and run 9, half
//! Factor dual, with its infrared sharing) are made again and compared, record for record, with
//! `docs/results/paper-300s/runs.json`. A change to the simulation, the firmware or the fitness
//! that moves any run fails here, and the folder must then be made again with the command in
//! `docs/results/README.md` (a change meant to be bit-identical, such as a speed-up, passes).

use std::process::Command;

fn runs(path: &std::path::Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["runs"].as_array().expect("runs array").clone()
}

#[test]
fn committed_paper_results_are_what_the_code_makes() {
    let committed_path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/results/paper-300s/runs.json");
    let committed = runs(&committed_path);
    let committed_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&committed_path).unwrap()).unwrap();
    let protocol = &committed_json["protocol"];
    assert_eq!(protocol["design"]["kind"], "paper");

    let dir = std::env::temp_dir().join(format!("robo80-results-current-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_robo80"))
        .args(["experiment", "paper", "--quiet", "--shard", "0/9", "--seconds"])
        .arg(protocol["seconds"].to_string())
        .arg("--tests")
        .arg(protocol["tests"].to_string())
        .arg("--seed")
        .arg(protocol["base_seed"].to_string())
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fresh = runs(&dir.join("runs.json"));
    assert_eq!(fresh.len(), 2, "shard 0/9 of 18 runs holds runs 0 and 9: {fresh:?}");
    for run in &fresh {
        let index = run["spec"]["index"].as_u64().unwrap() as usize;
        assert_eq!(
            run, &committed[index],
            "run {index} differs from docs/results/paper-300s/runs.json: the results must be \
             made again (docs/results/README.md)"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
