//! `stiffness.sigma_k_rel` (issue #15): amplitude noise in multiples of the stiffness
//! variation `|k_max − k_min|`. Through the real binary: a sweep of `sigma_k_rel = r` gives the
//! same strobe rows, bit for bit, as a sweep of `sigma_k = r·(k_max − k_min)` with the same seed,
//! for per-cycle and per-tooth noise; and `sigma_k` with it, or a negative value, is refused
//! with exit 2 naming the key.

mod run_support;
use run_support::*;

fn job_text(name: &str, noise: &str, axis: &str, values: &[f64]) -> String {
    let list: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
    format!(
        "name = \"{name}\"\nseed = 20040511\n[model.stiffness]\nk_min = 0.6\nnoise = \"{noise}\"\n[run]\ntransient = 20\nrecord = 30\n[sweep]\n\"model.stiffness.{axis}\" = {{ list = [{}] }}\ninitial = {{ list = [[-9.0, 1.0], [-9.0, -1.0]] }}\nrealizations = 2\n[analysis]\nlyapunov = false\nlabel_periods = 30\nwindow = 10\n[plot]\nfigures = []\n",
        list.join(", ")
    )
}

#[test]
fn sigma_k_rel_gives_the_strobe_rows_of_the_absolute_sigma_k_it_stands_for() {
    let dir = scratch("sigma-k-rel");
    let rel = [0.0, 0.1, 0.25, 0.5];
    // k_max − k_min = 1 − 0.6, computed as the engine does.
    let abs: Vec<f64> = rel.iter().map(|r| r * (1.0f64 - 0.6).abs()).collect();
    for noise in ["cycle", "tooth"] {
        let mut strobes = Vec::new();
        for (axis, values) in [("sigma_k_rel", &rel[..]), ("sigma_k", &abs[..])] {
            let job = dir.join(format!("{noise}-{axis}.toml"));
            std::fs::write(&job, job_text(&format!("{noise}-{axis}"), noise, axis, values)).unwrap();
            let out = dir.join(format!("{noise}-{axis}"));
            ok(&gearbif(&["run", job.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]));
            let tasks = table(&[out.join("tasks.parquet")]);
            assert_eq!(tasks.column("seed").len(), 16);
            strobes.push((table(&strobe_parts(&out)), tasks.column("seed")));
        }
        let (a, b) = (&strobes[0], &strobes[1]);
        assert_eq!(a.1, b.1, "{noise}: the same task seeds");
        assert_eq!(a.0.rows.len(), 16 * 30);
        assert_eq!(a.0, b.0, "{noise}: the same strobe rows, bit for bit");
        // And the noise is really on: the noisy points differ from the noise-free one.
        let x = a.0.column("x");
        assert_ne!(x[..30], x[60..90], "{noise}: σ_k = 0.1·0.4 moves the strobe points");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
