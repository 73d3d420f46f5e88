//! `gearbif trace` as a user runs it: the JSON summary, the Parquet rows, and bad input.

mod run_support;
use run_support::{gearbif, scratch};
use std::path::Path;
use std::process::Output;

fn summary(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout.clone()).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "exactly one JSON line on stdout, got {stdout:?}");
    serde_json::from_str(lines[0]).expect("valid JSON")
}

#[test]
fn summary_has_the_documented_fields() {
    let s = summary(&gearbif(&["trace", "--x0", "-9", "--v0", "1", "--periods", "20"]));
    for key in ["rhs_evals", "steps", "rejected", "events", "seconds"] {
        assert!(s[key].is_number(), "{key} missing in {s}");
    }
    let tau = s["final"]["tau"].as_f64().unwrap();
    assert!((tau - 20.0 * std::f64::consts::TAU).abs() < 1e-9, "the run ends at the last strobe time: {tau}");
    assert!(s["final"]["x"].is_number() && s["final"]["v"].is_number());
    let tail = s["strobe_tail"].as_array().unwrap();
    assert_eq!(tail.len(), 8);
    assert!(tail.iter().all(|p| p.as_array().unwrap().len() == 2));
    assert_eq!(s["status"], "ok");
    // The last strobe point is the final state (the last strobe is at the end time).
    let last = tail[7].as_array().unwrap();
    assert_eq!(last[0].as_f64(), s["final"]["x"].as_f64());
    assert_eq!(last[1].as_f64(), s["final"]["v"].as_f64());
}

#[test]
fn from_minus_nine_plus_one_the_strobe_tail_repeats_with_period_three() {
    let s = summary(&gearbif(&["trace", "--x0", "-9", "--v0", "1", "--periods", "8", "--transient", "400"]));
    let tail: Vec<Vec<f64>> = s["strobe_tail"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect())
        .collect();
    for i in 0..5 {
        assert!((tail[i][0] - tail[i + 3][0]).abs() < 1e-6 && (tail[i][1] - tail[i + 3][1]).abs() < 1e-6);
    }
    assert!((tail[0][0] - tail[1][0]).abs() > 0.1, "not a fixed point");
}

fn read_parquet(path: &Path) -> (Vec<arrow_array::RecordBatch>, Vec<(String, String)>) {
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let file = std::fs::File::open(path).unwrap();
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
    let kv = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| kv.iter().map(|e| (e.key.clone(), e.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default();
    let codec = builder.metadata().row_group(0).column(0).compression();
    assert!(matches!(codec, parquet::basic::Compression::ZSTD(_)), "zstd, got {codec:?}");
    (builder.build().unwrap().map(|b| b.unwrap()).collect(), kv)
}

#[test]
fn strobe_rows_go_to_parquet_with_the_model_in_the_metadata() {
    let dir = scratch("strobe");
    let out = dir.join("sub/strobe.parquet");
    let s = summary(&gearbif(&[
        "trace",
        "--x0",
        "-9",
        "--v0",
        "-1",
        "--periods",
        "30",
        "--transient",
        "5",
        "--set",
        "stiffness.sigma_k=0.1",
        "--seed",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]));
    let (batches, kv) = read_parquet(&out);
    let names: Vec<String> = batches[0].schema().fields().iter().map(|f| f.name().clone()).collect();
    assert_eq!(names, ["task_id", "n", "tau", "x", "v"]);
    let rows: usize = batches.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, 30);
    let n = batches[0].column(1).as_any().downcast_ref::<arrow_array::UInt32Array>().unwrap();
    assert_eq!(n.value(0), 6);
    assert_eq!(n.value(29), 35);
    let x = batches[0].column(3).as_any().downcast_ref::<arrow_array::Float64Array>().unwrap();
    let tail_x = s["strobe_tail"][7][0].as_f64().unwrap();
    assert_eq!(x.value(29), tail_x);
    let model: serde_json::Value =
        serde_json::from_str(&kv.iter().find(|(k, _)| k == "gearbif.model").unwrap().1).unwrap();
    assert_eq!(model["stiffness"]["sigma_k"], 0.1);
    assert_eq!(model["omega"], 1.5);
    assert!(!dir.join("sub/strobe.parquet.partial").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn dense_series_has_evenly_spaced_rows_and_the_stiffness() {
    let dir = scratch("dense");
    let out = dir.join("series.parquet");
    summary(&gearbif(&[
        "trace",
        "--x0",
        "-9",
        "--v0",
        "1",
        "--periods",
        "2",
        "--dense",
        "0.01",
        "--out",
        out.to_str().unwrap(),
    ]));
    let (batches, _) = read_parquet(&out);
    let names: Vec<String> = batches[0].schema().fields().iter().map(|f| f.name().clone()).collect();
    assert_eq!(names, ["tau", "x", "v", "k"]);
    let column = |i: usize| -> Vec<f64> {
        batches
            .iter()
            .flat_map(|b| {
                b.column(i).as_any().downcast_ref::<arrow_array::Float64Array>().unwrap().values().to_vec()
            })
            .collect()
    };
    let (tau, k) = (column(0), column(3));
    assert_eq!(tau.len(), (2.0 * std::f64::consts::TAU / 0.01).floor() as usize + 1);
    assert_eq!(tau[0], 0.0);
    assert!((tau[1] - 0.01).abs() < 1e-15);
    // k follows the ideal rectangular wave: k_max for the first 0.6·2π of each period.
    let high = 0.6 * std::f64::consts::TAU;
    for (&t, &k) in tau.iter().zip(&k) {
        let phase = t % std::f64::consts::TAU;
        if (phase - high).abs() > 1e-9 && phase > 1e-9 {
            assert_eq!(k, if phase < high { 1.0 } else { 0.5 }, "τ = {t}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_model_file_and_a_job_file_both_work() {
    let dir = scratch("model");
    let bare = dir.join("bare.toml");
    std::fs::write(&bare, "omega = 1.5\n[stiffness]\nduty = 0.7\n").unwrap();
    let job = dir.join("job.toml");
    std::fs::write(&job, "name = \"x\"\n[model]\nomega = 1.5\n[model.stiffness]\nduty = 0.7\n").unwrap();
    let a = summary(&gearbif(&[
        "trace",
        "--model",
        bare.to_str().unwrap(),
        "--x0",
        "-9",
        "--v0",
        "1",
        "--periods",
        "5",
    ]));
    let b = summary(&gearbif(&[
        "trace",
        "--model",
        job.to_str().unwrap(),
        "--x0",
        "-9",
        "--v0",
        "1",
        "--periods",
        "5",
    ]));
    let c = summary(&gearbif(&[
        "trace",
        "--set",
        "stiffness.duty=0.7",
        "--x0",
        "-9",
        "--v0",
        "1",
        "--periods",
        "5",
    ]));
    let d = summary(&gearbif(&["trace", "--x0", "-9", "--v0", "1", "--periods", "5"]));
    assert_eq!(a["final"], b["final"]);
    assert_eq!(a["final"], c["final"]);
    assert_ne!(a["final"], d["final"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn assert_bad_input(args: &[&str], mentions: &str) {
    let out = gearbif(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "args {args:?}: stderr {stderr}");
    assert!(!stderr.contains("panicked"), "args {args:?} panicked: {stderr}");
    assert!(stderr.contains(mentions), "args {args:?}: stderr should mention {mentions:?}: {stderr}");
    assert!(out.stdout.is_empty(), "no summary on failure");
}

#[test]
fn bad_arguments_exit_2_with_a_message() {
    let dir = scratch("bad");
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "omega = [1.5\n").unwrap();
    let latin1 = dir.join("latin1.toml");
    std::fs::write(&latin1, b"name = \"caf\xe9\"\n").unwrap();
    let unknown = dir.join("unknown.toml");
    std::fs::write(&unknown, "[model]\nomegaa = 1.5\n").unwrap();
    let base = ["trace", "--x0", "-9", "--v0", "1", "--periods", "3"];
    fn with<'a>(base: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        base.iter().chain(extra).copied().collect()
    }
    assert_bad_input(&["trace", "--v0", "1", "--periods", "3"], "--x0");
    assert_bad_input(&["trace", "--x0", "abc", "--v0", "1", "--periods", "3"], "--x0");
    assert_bad_input(&["trace", "--x0", "-9", "--v0", "1", "--periods", "-3"], "--periods");
    assert_bad_input(&with(&base, &["--rtol", "-1e-8"]), "rtol");
    assert_bad_input(&with(&base, &["--atol", "0"]), "atol");
    assert_bad_input(&with(&base, &["--dense", "0"]), "--dense");
    assert_bad_input(&with(&base, &["--set", "stiffness.duty=1.5"]), "model.stiffness.duty");
    assert_bad_input(&with(&base, &["--set", "stiffness.nonexistent=1"]), "nonexistent");
    assert_bad_input(&with(&base, &["--set", "omega=\"fast\""]), "omega");
    assert_bad_input(&with(&base, &["--set", "omega"]), "PATH=VALUE");
    assert_bad_input(&with(&base, &["--set", "stiffness.fault.teeth=[0, 50]"]), "fault.teeth");
    assert_bad_input(&with(&base, &["--set", "stiffness.noise=\"sometimes\""]), "noise");
    assert_bad_input(&with(&base, &["--model", "/nonexistent/model.toml"]), "/nonexistent/model.toml");
    assert_bad_input(&with(&base, &["--model", broken.to_str().unwrap()]), "broken.toml");
    assert_bad_input(&with(&base, &["--model", latin1.to_str().unwrap()]), "UTF-8");
    assert_bad_input(&with(&base, &["--model", unknown.to_str().unwrap()]), "omegaa");
    assert_bad_input(&with(&base, &["--section-phase", "7"]), "--section-phase");
    assert_bad_input(&with(&base, &["--out", dir.to_str().unwrap()]), "directory");
    assert_bad_input(&["trace", "--x0", "nan", "--v0", "1", "--periods", "3"], "--x0");
    assert_bad_input(&["frobnicate"], "frobnicate");
    std::fs::remove_dir_all(&dir).unwrap();
}
