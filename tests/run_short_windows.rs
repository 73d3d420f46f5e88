//! One attractor, one id, at a short `label_periods` (issue #32), through the real binary. With
//! 40 labelled periods a chaotic run of the ideal gear fills some 35 of its attractor's ~100
//! cells, and two such runs overlap by less than the half the catalogue asks: before, a follow
//! job over B1 ∈ [4, 5] wrote hysteresis rows of the chaotic attractor against itself, and a
//! 12 × 12 grid catalogued spurious chaotic attractors beside the real one. Non-periodic
//! attractors of one point within a cell of each other (at the median) are now one before ids
//! are handed out, and a shorter `label_periods` with exponents is refused.

mod run_support;
use run_support::*;
use std::path::{Path, PathBuf};

fn run(dir: &Path, name: &str, text: &str) -> PathBuf {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join(name);
    ok(&gearbif(&["run", s(&file), "--out", s(&out), "--quiet", "--no-plots"]));
    out
}

const ANALYSIS: &str = "[analysis]\nlyapunov = true\nlabel_periods = 40\nwindow = 20\n";

#[test]
fn a_chaotic_follow_job_at_40_labelled_periods_has_one_attractor_and_no_hysteresis() {
    let dir = scratch("short-follow");
    let text = format!(
        "name = \"short-follow\"\nseed = 1\n[run]\ntransient = 100\nrecord = 0\n[sweep]\n\"model.b1\" = {{ linspace = [4.0, 5.0, 11] }}\ninitial = {{ list = [[-9.0, -1.0]] }}\nfollow = \"model.b1\"\n{ANALYSIS}"
    );
    let out = run(&dir, "follow", &text);
    let tasks = table(&[out.join("tasks.parquet")]);
    let labels = tasks.column("label");
    assert_eq!(labels.len(), 22);
    assert!(labels.iter().all(|l| l.str() == "chaotic"), "up and down on the chaotic attractor: {labels:?}");
    let ids = tasks.column("attractor_id");
    assert!(ids.iter().all(|i| *i == ids[0]), "one chaotic attractor along B1: {ids:?}");
    let hysteresis = out.join("hysteresis.parquet");
    assert!(hysteresis.is_file());
    assert_eq!(table(&[hysteresis]).rows.len(), 0, "the attractor is never paired with itself");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_grid_at_40_labelled_periods_catalogues_one_chaotic_attractor() {
    let dir = scratch("short-grid");
    let text = format!(
        "name = \"short-grid\"\nseed = 1\n[run]\ntransient = 100\nrecord = 0\n[sweep]\ninitial = {{ grid = {{ x0 = [-12.0, 4.0, 12], v0 = [-4.0, 4.0, 12] }} }}\n{ANALYSIS}"
    );
    let out = run(&dir, "grid", &text);
    let m = manifest(&out);
    let basins = m["basins"].as_array().unwrap();
    let chaotic: Vec<&serde_json::Value> = basins.iter().filter(|b| b["label"] == "chaotic").collect();
    assert_eq!(chaotic.len(), 1, "{basins:?}");
    let tasks = table(&[out.join("tasks.parquet")]);
    let runs = tasks.column("label").iter().filter(|l| l.str() == "chaotic").count() as u64;
    assert!(runs >= 50, "{runs} chaotic runs");
    assert_eq!(chaotic[0]["members"], runs, "every chaotic run is on it");
    // Shorter is refused, naming the key.
    let short = dir.join("shorter.toml");
    std::fs::write(&short, text.replace("label_periods = 40", "label_periods = 30")).unwrap();
    let out = gearbif(&["check", s(&short)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("label_periods") && stderr(&out).contains("at least 40"),
        "{}",
        stderr(&out)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
