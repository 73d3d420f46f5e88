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

/// The ideal gear's period-1 orbit over ω ∈ [1.9, 2.2] (one drive-flank grazing, at
/// ω = 2.092) with its grazing continued in (ω, B1).
const CURVES: &str = r#"name = "continue-curves"
[model]
omega = 2.0
[continuation]
parameter = "model.omega"
range = [1.9, 2.2]
start = { x0 = 1.0, v0 = 0.0 }
switch = false
[continuation.curves]
parameter = "model.b1"
range = [3.8, 4.2]
kinds = ["grazing"]
"#;

#[test]
fn a_continuation_with_curves_writes_curves_and_codim2_points() {
    let dir = scratch("continue-curves");
    let job = write_job(&dir, CURVES);
    let out = dir.join("out");
    let check = gearbif(&["check", &job]);
    assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
    let said = String::from_utf8_lossy(&check.stdout).to_string();
    assert!(said.contains("curves: every grazing found continued in (model.omega, model.b1)"), "{said}");
    let err = ok(&gearbif(&["continue", &job, "--out", out.to_str().unwrap()]));
    assert!(err.contains("1 curves in two parameters, 2 codimension-two points"), "{err}");
    assert!(out.join("figures/curves.png").is_file() && out.join("figures/branches.png").is_file(), "{err}");
    // `gearbif plot DIR` redraws both.
    std::fs::remove_file(out.join("figures/curves.png")).unwrap();
    let err = ok(&gearbif(&["plot", out.to_str().unwrap()]));
    assert!(err.contains("curves.png") && out.join("figures/curves.png").is_file(), "{err}");
    let names = |file: &str| {
        let (batches, kv) = read(&out.join(file));
        assert!(kv.iter().any(|(k, v)| k == "gearbif.job" && v.contains("\"curves\"")), "{file}");
        (batches[0].schema().fields().iter().map(|f| f.name().clone()).collect::<Vec<_>>(), batches)
    };
    let (columns, batches) = names("curves.parquet");
    let spec = [
        "curve_id",
        "point",
        "kind",
        "period",
        "model.omega",
        "model.b1",
        "x",
        "v",
        "multiplier_re",
        "multiplier_im",
        "from_branch",
        "from_point",
    ];
    assert_eq!(&columns[..spec.len()], spec, "{columns:?}");
    let kind = batches[0].column_by_name("kind").unwrap();
    let kind = kind.as_any().downcast_ref::<arrow_array::StringArray>().unwrap();
    assert!((0..arrow_array::Array::len(kind)).all(|i| kind.value(i) == "grazing"));
    // The flip coefficient is a doubling curve's: null on every point of a grazing curve.
    let flip = batches[0].column_by_name("flip_coefficient").expect("curves.parquet has flip_coefficient");
    assert_eq!(arrow_array::Array::null_count(flip), arrow_array::Array::len(flip));
    let (columns, batches) = names("codim2_points.parquet");
    for c in ["kind", "model.omega", "model.b1", "curve_ids", "multiplier_re", "multiplier_im"] {
        assert!(columns.iter().any(|n| n == c), "codim2_points.parquet lacks {c}: {columns:?}");
    }
    // The grazing curve leaves B1's range at both ends: two `end` points on the bounds.
    let b1 = batches[0].column_by_name("model.b1").unwrap();
    let b1 = b1.as_any().downcast_ref::<arrow_array::Float64Array>().unwrap();
    let mut ends: Vec<f64> = b1.values().to_vec();
    ends.sort_by(f64::total_cmp);
    assert!((ends[0] - 3.8).abs() < 1e-12 && (ends[1] - 4.2).abs() < 1e-12, "{ends:?}");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["curves"]["counts"]["curves"], 1);
    assert!(manifest["curves"]["max_det_error"].as_f64().unwrap() < 1e-10);
    assert!(!out.join("curves.parquet.partial").exists());
}

#[test]
fn bad_curves_exit_2_naming_the_key() {
    refused(
        "curves-kind",
        &CURVES.replace("kinds = [\"grazing\"]", "kinds = [\"grazing\", \"flip\"]"),
        "continuation.curves.kinds",
        "unknown kind \"flip\"",
    );
    refused(
        "curves-same",
        &CURVES.replace("parameter = \"model.b1\"", "parameter = \"model.omega\""),
        "continuation.curves.parameter",
        "already the continuation's parameter",
    );
    refused(
        "curves-range",
        &CURVES.replace("[3.8, 4.2]", "[4.5, 6.0]"),
        "continuation.curves.range",
        "is outside [4.5, 6]",
    );
    refused(
        "curves-mesh-period",
        &CURVES.replace("parameter = \"model.b1\"", "parameter = \"model.stiffness.period\""),
        "continuation.curves.parameter",
        "base period of the strobe map",
    );
}

/// `gearbif check` names the method the run integrates by: the exact one wherever the reader
/// chooses it (ζ > 0 over the range, the default), Dormand–Prince with its tolerances when the
/// job asks for it; and that is the method `continue` records in its manifest.
#[test]
fn check_names_the_method_the_continuation_uses() {
    let dir = scratch("continue-check-method");
    let said = |text: &str| {
        let job = write_job(&dir, text);
        let check = gearbif(&["check", &job]);
        assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
        let out = String::from_utf8_lossy(&check.stdout).to_string();
        out.lines()
            .find(|l| l.starts_with("method:"))
            .unwrap_or_else(|| panic!("no method line: {out}"))
            .to_string()
    };
    let exact = said(LINEAR);
    assert!(exact.contains("the exact method") && !exact.contains("Dormand"), "{exact}");
    let out = dir.join("out");
    ok(&gearbif(&["continue", &write_job(&dir, LINEAR), "--out", out.to_str().unwrap(), "--no-plots"]));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["method"], "exact", "{manifest}");
    let dopri5 =
        said(&LINEAR.replace("[model]\n", "[integrator]\nmethod = \"dopri5\"\nrtol = 1e-9\n[model]\n"));
    assert!(dopri5.contains("Dormand–Prince 5(4)") && dopri5.contains("rtol 1e-9"), "{dopri5}");
    assert!(!dopri5.contains("exact"), "{dopri5}");
}
