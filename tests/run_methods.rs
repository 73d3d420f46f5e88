//! Jobs with `[integrator] method = "exact"`: a basin map and a noise sweep give every task the
//! label (and period) that Dormand–Prince gives it, and the default method leaves the
//! normalised job as it was.

mod run_support;
use run_support::*;
use std::path::Path;

/// Runs `name` with the given `[integrator]` lines appended; returns the output directory.
fn run_with(dir: &Path, name: &str, integrator: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(job(name)).unwrap();
    let tag: String = if integrator.is_empty() {
        "default".into()
    } else {
        integrator.chars().filter(|c| c.is_ascii_alphanumeric()).collect()
    };
    let file = dir.join(format!("{tag}-{name}"));
    std::fs::write(&file, format!("{text}\n[integrator]\n{integrator}\n")).unwrap();
    let out = dir.join(format!("{tag}-{}", name.trim_end_matches(".toml")));
    ok(&gearbif(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--no-plots"]));
    out
}

fn labels(dir: &Path) -> Vec<(String, Option<u32>)> {
    let t = table(&[dir.join("tasks.parquet")]);
    let (label, period) = (t.col("label"), t.col("period"));
    t.rows
        .iter()
        .map(|r| {
            let p = match &r[period] {
                Cell::Null => None,
                c => Some(c.u64() as u32),
            };
            (r[label].str().to_string(), p)
        })
        .collect()
}

#[test]
fn a_basin_map_and_a_noise_sweep_get_the_same_labels_with_both_methods() {
    let dir = scratch("methods");
    for name in ["basin-small.toml", "noise-methods.toml"] {
        let exact = run_with(&dir, name, "method = \"exact\"");
        let dopri = run_with(&dir, name, "method = \"dopri5\"");
        let (a, b) = (labels(&exact), labels(&dopri));
        assert!(a.len() >= 6);
        assert_eq!(a, b, "{name}: labels by method");
        let kinds: Vec<&str> = a.iter().map(|l| l.0.as_str()).collect();
        assert!(kinds.contains(&"periodic") && kinds.contains(&"chaotic"), "{name}: {kinds:?}");
        // The response features of the periodic tasks, measured on each method's own steps
        // (the exact pieces by quadrature, Dormand–Prince's by its quartic), agree.
        let (te, td) = (table(&[exact.join("tasks.parquet")]), table(&[dopri.join("tasks.parquet")]));
        for col in ["x_min", "x_max", "contact_fraction", "x_rms"] {
            for ((row, e), d) in a.iter().zip(te.column(col)).zip(td.column(col)) {
                if let (("periodic", _), Cell::F64(e), Cell::F64(d)) = ((row.0.as_str(), row.1), e, d) {
                    let (e, d) = (f64::from_bits(e), f64::from_bits(d));
                    assert!((e - d).abs() < 1e-6 * e.abs().max(1.0), "{name}: {col} {e} vs {d}");
                }
            }
        }
        let m = manifest(&exact);
        assert_eq!(m["job"]["integrator"]["method"], "exact", "the method is part of the job");
    }
}

#[test]
fn the_default_method_leaves_the_normalised_job_unchanged() {
    let dir = scratch("methods-default");
    let implicit = run_with(&dir, "noise-methods.toml", "");
    let explicit = run_with(&dir, "noise-methods.toml", "method = \"dopri5\"");
    let (a, b) = (manifest(&implicit), manifest(&explicit));
    assert!(a["job"]["integrator"].get("method").is_none(), "{}", a["job"]["integrator"]);
    assert_eq!(a["job"], b["job"]);
}
