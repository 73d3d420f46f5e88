//! `gearbif trace --method exact` on every model variant: the same JSON as Dormand–Prince plus
//! `pieces`, the same trajectory (against Dormand–Prince at 1e-12), dense time series, and a
//! bad `--method` refused with exit code 2.

use std::process::{Command, Output};

fn gearbif(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gearbif")).args(args).output().expect("the binary runs")
}

fn summary(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout.clone()).unwrap();
    serde_json::from_str(stdout.trim()).expect("one JSON object")
}

const VARIANTS: [&[&str]; 7] = [
    &[],
    &["--set", "stiffness.sigma_k=0.2"],
    &["--set", "stiffness.sigma_delta_rel=0.3"],
    &[
        "--set",
        "stiffness.sigma_k=0.1",
        "--set",
        "stiffness.sigma_delta=0.5",
        "--set",
        "stiffness.noise=tooth",
    ],
    &["--set", "stiffness.fault.teeth=[0]", "--set", "stiffness.fault.severity=1.0"],
    &["--set", "stiffness.fault.teeth=[0,1]", "--set", "stiffness.fault.kind=missing-tooth"],
    &["--set", "stiffness.k_max=0.005", "--set", "stiffness.k_min=0.003"],
];

#[test]
fn every_variant_traces_with_the_exact_method_as_with_dopri5() {
    for variant in VARIANTS {
        let run = |extra: &[&str]| {
            // Few periods, so that chaos does not amplify the tolerance of Dormand–Prince.
            let mut args = vec!["trace", "--x0", "-9", "--v0", "-1", "--periods", "12", "--seed", "4"];
            args.extend_from_slice(variant);
            args.extend_from_slice(extra);
            summary(&gearbif(&args))
        };
        let exact = run(&["--method", "exact"]);
        let dopri = run(&["--method", "dopri5", "--rtol", "1e-12", "--atol", "1e-12"]);
        for key in ["rhs_evals", "steps", "rejected", "events", "seconds", "time_events", "clamped", "pieces"]
        {
            assert!(exact[key].is_number(), "{variant:?}: {key} missing in {exact}");
        }
        assert!(dopri.get("pieces").is_none(), "Dormand–Prince's JSON is unchanged");
        assert_eq!(exact["status"], "ok");
        assert_eq!(exact["events"], dopri["events"], "{variant:?}");
        assert_eq!(exact["final"]["tau"], dopri["final"]["tau"]);
        for k in ["x", "v"] {
            let (a, b) = (exact["final"][k].as_f64().unwrap(), dopri["final"][k].as_f64().unwrap());
            // Both to round-off or to 1e-12 after 12 periods of a chaotic start: 1e-10 leaves
            // room for chaos's amplification, not for an error of either method.
            assert!((a - b).abs() < 1e-10 * a.abs().max(1.0), "{variant:?}: final {k} {a} vs {b}");
        }
        assert!(
            exact["rhs_evals"].as_u64().unwrap() * 10 < dopri["rhs_evals"].as_u64().unwrap(),
            "{variant:?}: closed-form evaluations are few"
        );
    }
}

/// The `x` column of a trace's Parquet file.
fn xs(path: &std::path::Path) -> Vec<f64> {
    use arrow_array::Float64Array;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let builder = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(path).unwrap()).unwrap();
    let mut out = Vec::new();
    for batch in builder.build().unwrap() {
        let batch = batch.unwrap();
        let col = batch.column_by_name("x").unwrap().as_any().downcast_ref::<Float64Array>().unwrap();
        out.extend(col.values().iter().copied());
    }
    out
}

#[test]
fn dense_series_come_from_the_closed_form() {
    let dir = std::env::temp_dir().join(format!("gearbif-trace-exact-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let series = |m: &str, tol: &str| {
        let out = dir.join(format!("{m}.parquet"));
        let s = summary(&gearbif(&[
            "trace",
            "--x0",
            "-9",
            "--v0",
            "1",
            "--periods",
            "5",
            "--dense",
            "0.05",
            "--method",
            m,
            "--rtol",
            tol,
            "--atol",
            tol,
            "--out",
            out.to_str().unwrap(),
        ]));
        assert_eq!(s["status"], "ok");
        xs(&out)
    };
    let (exact, dopri) = (series("exact", "1e-8"), series("dopri5", "1e-12"));
    assert_eq!(exact.len(), 629, "every 0.05 over 5 periods");
    assert_eq!(exact.len(), dopri.len());
    let worst = exact.iter().zip(&dopri).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-10, "the series differ by {worst:e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_method_is_refused_with_exit_code_2() {
    let out = gearbif(&["trace", "--x0", "-9", "--v0", "1", "--periods", "3", "--method", "rk4"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--method") && err.contains("rk4"), "{err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn the_exact_method_refuses_an_undamped_gear_with_exit_code_2() {
    let out = gearbif(&[
        "trace",
        "--x0",
        "-9",
        "--v0",
        "1",
        "--periods",
        "3",
        "--method",
        "exact",
        "--set",
        "zeta=0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--method") && err.contains("zeta > 0"), "{err}");
    assert!(out.stdout.is_empty());
}
