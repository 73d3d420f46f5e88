//! `gearbif check` on good jobs: the task count, the periods, a calibrated cost; and the
//! default output directory of `gearbif run`.

mod run_support;
use run_support::*;

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn check_prints_the_task_count_the_periods_and_a_cost_estimate() {
    let r = gearbif(&["check", &job("resume.toml")]);
    ok(&r);
    let text = stdout(&r);
    assert!(text.contains("tasks: 96 = 4 (model.stiffness.duty) × 6 (initial) × 4 (realizations)"), "{text}");
    assert!(text.contains("chunks: 32 of up to 3 tasks"), "{text}");
    assert!(
        text.contains("250 per task at most (transient 200 + the longer of record 50 and label_periods 50)"),
        "{text}"
    );
    assert!(text.contains("strobe rows: 4800"), "{text}");
    let estimate = text.lines().find(|l| l.starts_with("estimate: ")).expect("an estimate line");
    let core_seconds: f64 =
        estimate["estimate: ".len()..].split_whitespace().next().unwrap().parse().unwrap();
    assert!(core_seconds > 0.0 && core_seconds.is_finite(), "{estimate}");
    assert!(text.contains("calibration: tasks [0, 48, 95]"), "{text}");
}

#[test]
fn the_ci_job_is_valid() {
    let ci = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("jobs/ci-small.toml");
    let r = gearbif(&["check", ci.to_str().unwrap()]);
    ok(&r);
    assert!(stdout(&r).contains("tasks: "), "{}", stdout(&r));
}

#[test]
fn run_writes_to_results_job_name_by_default() {
    let dir = scratch("default-out");
    let r = bin().args(["run", &job("small-noisy.toml"), "--quiet"]).current_dir(&dir).output().unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(r.stderr.is_empty(), "--quiet prints nothing: {}", stderr(&r));
    let out = dir.join("results/small-noisy");
    assert!(out.join("tasks.parquet").is_file() && out.join("manifest.json").is_file());
    assert_eq!(manifest(&out)["job"]["name"], "small-noisy");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_job_without_strobe_rows_writes_only_the_task_table() {
    let dir = scratch("record-zero");
    let jobfile = dir.join("labels-only.toml");
    std::fs::write(
        &jobfile,
        "name = \"labels-only\"\n[run]\ntransient = 10\nrecord = 0\n[sweep]\ninitial = { list = [[-9.0, 1.0], [-9.0, -1.0]] }\n",
    )
    .unwrap();
    let out = dir.join("out");
    ok(&gearbif(&["run", jobfile.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]));
    let t = table(&[out.join("tasks.parquet")]);
    assert_eq!(t.rows.len(), 2);
    assert!(strobe_parts(&out).is_empty());
    assert_eq!(manifest(&out)["counts"]["strobe_rows"], 0);
    let _ = std::fs::remove_dir_all(&dir);
}
