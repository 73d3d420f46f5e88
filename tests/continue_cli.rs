//! `gearbif continue` end to end: the tables, manifest and figure of a small job, with the
//! columns SPEC §9 names; and bad input (a noisy model, a start that settles on no periodic
//! orbit, a parameter the model does not have, an empty range) exits 2 naming file and key.

mod run_support;
use run_support::*;
use std::path::Path;

/// A quick continuation job (see `run_support`).
const LINEAR: &str = LINEAR_CONTINUATION;

fn write_job(dir: &Path, text: &str) -> String {
    let path = dir.join("job.toml");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn a_continuation_writes_its_tables_manifest_and_figure() {
    let dir = scratch("continue-linear");
    let job = write_job(&dir, LINEAR);
    let out = dir.join("out");
    let err = ok(&gearbif(&["continue", &job, "--out", out.to_str().unwrap()]));
    assert!(err.contains("gearbif continue: continue-linear: 1 branches"), "{err}");
    let (batches, kv) = read(&out.join("branches.parquet"));
    let names: Vec<String> = batches[0].schema().fields().iter().map(|f| f.name().clone()).collect();
    let spec = [
        "branch_id",
        "point",
        "parent_branch",
        "model.b1",
        "period",
        "x",
        "v",
        "multiplier_re",
        "multiplier_im",
        "stable",
        "x_min",
        "x_max",
        "regime",
        "crossings_drive",
        "crossings_back",
        "newton_iterations",
        "residual",
    ];
    for c in spec {
        assert!(names.iter().any(|n| n == c), "branches.parquet lacks {c}: {names:?}");
    }
    assert!(kv.iter().any(|(k, v)| k == "gearbif.job" && v.contains("\"continuation\"")));
    let regime = batches[0].column_by_name("regime").unwrap();
    let regime = regime.as_any().downcast_ref::<arrow_array::StringArray>().unwrap();
    assert!((0..arrow_array::Array::len(regime)).all(|i| regime.value(i) == "no-impact"));
    let (batches, _) = read(&out.join("special_points.parquet"));
    let names: Vec<String> = batches[0].schema().fields().iter().map(|f| f.name().clone()).collect();
    for c in ["branch_id", "point", "kind", "model.b1", "period", "x", "v", "multiplier_re", "multiplier_im"]
    {
        assert!(names.iter().any(|n| n == c), "special_points.parquet lacks {c}: {names:?}");
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["counts"]["branches"], 1);
    // The method that computed the branches: the exact one, the default where zeta > 0.
    assert_eq!(manifest["method"], "exact");
    assert_eq!(manifest["job"]["integrator"]["method"], "exact");
    assert!(manifest["max_det_error"].as_f64().unwrap() < 1e-10);
    assert!(out.join("figures/branches.png").is_file());
    // `gearbif plot DIR` redraws it.
    std::fs::remove_file(out.join("figures/branches.png")).unwrap();
    let err = ok(&gearbif(&["plot", out.to_str().unwrap()]));
    assert!(err.contains("branches.png") && out.join("figures/branches.png").is_file(), "{err}");
    assert!(!out.join("branches.parquet.partial").exists());
}

fn refused(name: &str, text: &str, key: &str, message: &str) {
    let dir = scratch(name);
    let job = write_job(&dir, text);
    let out = dir.join("out");
    let res = gearbif(&["continue", &job, "--out", out.to_str().unwrap()]);
    let err = stderr(&res);
    assert_eq!(res.status.code(), Some(2), "{name}: {err}");
    assert!(err.contains(&job) && err.contains(key) && err.contains(message), "{name}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.join("branches.parquet").exists());
}

#[test]
fn bad_input_exits_2_naming_file_and_key() {
    refused(
        "continue-noisy",
        &format!("{LINEAR}[model.stiffness]\nsigma_k = 0.1\n")
            .replace("[model]\nb0 = 20.0\nomega = 1.2\n", ""),
        "model.stiffness.sigma_k",
        "noisy stiffness",
    );
    refused(
        "continue-chaos",
        &LINEAR
            .replace("b0 = 20.0\nomega = 1.2", "b0 = 1.0\nomega = 1.5")
            .replace("{ x0 = 30.0, v0 = 0.0 }", "{ x0 = -9.0, v0 = -1.0 }")
            .replace("max_step = 0.1", "max_step = 0.1\nmax_period = 16"),
        "continuation.start",
        "does not settle on a periodic orbit",
    );
    refused(
        "continue-no-param",
        &LINEAR.replace("model.b1", "model.b2"),
        "continuation.parameter",
        "not a numeric parameter",
    );
    refused(
        "continue-mesh-period",
        &LINEAR.replace("model.b1", "model.stiffness.period").replace("[3.8, 4.2]", "[6.0, 6.5]"),
        "continuation.parameter",
        "base period of the strobe map",
    );
    refused(
        "continue-exact-undamped",
        &LINEAR
            .replace("omega = 1.2", "omega = 1.2\nzeta = 0.0")
            .replace("[model]", "[integrator]\nmethod = \"exact\"\n[model]"),
        "integrator.method",
        "zeta > 0",
    );
    refused(
        "continue-empty",
        &LINEAR.replace("[3.8, 4.2]", "[4.2, 3.8]"),
        "continuation.range",
        "empty range",
    );
}
