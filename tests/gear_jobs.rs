//! `[gear]` jobs end to end (SPEC §12): a `[gear]` job gives bit-identical tables to the
//! `[model]` job it maps to, in both directions of the mapping (gear → model by the job's own
//! mapping, model → gear by `GearPair::matching`), for the ideal gear, a broken tooth, noise and
//! a speed sweep; the mapping is in the manifest, the Parquet metadata and `gearbif check`; the
//! physical columns of a linear, never-separating pair agree with its closed-form steady
//! response (under a torque fluctuation and under a static transmission error), and jobs
//! without `[gear]` have no such columns; the signals in m/s², µm and Hz agree with the
//! nondimensional ones scaled by hand at each task's own speed; a quasi-static transmission
//! error makes no dynamic force; `trace --set gear.KEY=…` maps the changed pair.

mod run_support;
use gearbif_model::{GearPair, ModelParams};
use gearbif_sweep::{Job, TaskList};
use run_support::*;
use std::path::Path;

/// The hand pair of the library's tests: m_e = 0.5 kg, k_max = 2e8 N/m (ω_n = 2e4 rad/s), a
/// 20-tooth pinion, 50 N·m on a 25 mm base radius (F0 = 2000 N, b_c = 10 µm), 100 µm of
/// backlash (η = 10), 40 µm of transmission error (B1 = 4), at 9000 rpm (ω = 0.3π ≈ 0.94).
const GEAR: &str = "[gear]
pinion_teeth = 20
wheel_teeth = 50
speed_rpm = 9000.0
mass_kg = 0.5
pinion_base_radius_m = 0.025
k_max_n_per_m = 2e8
k_min_n_per_m = 1e8
contact_ratio = 1.6
damping_ratio = 0.08
backlash_um = 100.0
torque_nm = 50.0
te_amplitude_um = 40.0
";

const RUN: &str = "[run]\ntransient = 40\nrecord = 30\n[analysis]\nlabel_periods = 60\nwindow = 20\n";

fn job_text(name: &str, sections: &str, sweep: &str) -> String {
    format!(
        "name = \"{name}\"\nseed = 11\n{sections}\n{RUN}[sweep]\ninitial = {{ list = [[-9.0, 1.0], [-9.0, -1.0]] }}\n{sweep}"
    )
}

fn parse(text: &str) -> Job {
    Job::parse(text, Path::new("t.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// Runs a job's text; returns its output directory.
fn run(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join(name);
    ok(&gearbif(&["run", s(&file), "--out", s(&out), "--quiet", "--threads", "2"]));
    out
}

/// The columns two equivalent jobs share, bit for bit: every column but the sweep axes' (named
/// by their paths, `gear.*` or `model.*`) and the physical block of the `[gear]` job.
fn shared(t: &Table) -> Vec<(String, Vec<Cell>)> {
    let physical = gearbif_store::PHYSICAL_COLUMNS;
    t.columns
        .iter()
        .map(|(n, _)| n.clone())
        .filter(|n| !n.starts_with("gear.") && !n.starts_with("model.") && !physical.contains(&n.as_str()))
        .map(|n| (n.clone(), t.column(&n)))
        .collect()
}

/// Asserts that two output directories hold the same tasks (shared columns), strobe rows and
/// windows, bit for bit.
fn assert_same_tables(a: &Path, b: &Path, what: &str) {
    let (ta, tb) = (table(&[a.join("tasks.parquet")]), table(&[b.join("tasks.parquet")]));
    assert_eq!(ta.rows.len(), tb.rows.len(), "{what}");
    assert!(ta.rows.len() >= 2, "{what}");
    for ((name, ca), (nb, cb)) in shared(&ta).iter().zip(shared(&tb)) {
        assert_eq!(name, &nb, "{what}");
        assert_eq!(ca, &cb, "{what}: column {name}");
    }
    let (sa, sb) = (table(&strobe_parts(a)), table(&strobe_parts(b)));
    assert!(!sa.rows.is_empty(), "{what}: strobe rows");
    assert_eq!(sa, sb, "{what}: strobe rows (task_id, n, tau, x, v)");
    let w = |d: &Path| d.join("windows.parquet").is_file().then(|| table(&[d.join("windows.parquet")]));
    assert_eq!(w(a), w(b), "{what}: windows");
}

/// The open `[model]` keys of each case (a broken tooth, noise), and the sweep lines.
fn cases() -> Vec<(&'static str, &'static str)> {
    vec![
        ("ideal", ""),
        ("fault", "[model.stiffness.fault]\nteeth = [0]\n"),
        ("noise", "[model.stiffness]\nsigma_delta_rel = 0.2\n"),
    ]
}

/// A `[model]` section holding every value of `m`, as TOML writes it (shortest round-trip
/// decimals, so each double keeps its bits).
fn model_section(m: &ModelParams) -> String {
    let mut t = toml::Table::new();
    t.insert("model".into(), toml::Value::try_from(m).unwrap());
    toml::to_string(&t).unwrap()
}

/// gear → model: a `[gear]` job, and the `[model]` job of its mapped numbers (the speed sweep's
/// as a `model.omega` list of each point's mapped ω), run to the same tables.
#[test]
fn a_gear_job_gives_the_tables_of_the_model_job_it_maps_to() {
    let dir = scratch("gear-to-model");
    let mut jobs: Vec<(String, String, String)> = cases()
        .into_iter()
        .map(|(name, open)| (name.to_string(), format!("{open}{GEAR}"), String::new()))
        .collect();
    jobs.push((
        "speed".into(),
        GEAR.into(),
        "\"gear.speed_rpm\" = { linspace = [6000.0, 12000.0, 4] }\n".into(),
    ));
    for (name, sections, sweep) in jobs {
        let gear_text = job_text(&format!("g-{name}"), &sections, &sweep);
        let job = parse(&gear_text);
        assert!(job.gear.is_some());
        let tasks = TaskList::new(&job);
        let model_sweep = if sweep.is_empty() {
            String::new()
        } else {
            let omegas: Vec<toml::Value> =
                (0..tasks.points()).map(|p| toml::Value::Float(tasks.model(p).unwrap().omega)).collect();
            assert!(omegas.windows(2).all(|w| w[0].as_float() < w[1].as_float()), "{omegas:?}");
            format!("\"model.omega\" = {{ list = {} }}\n", toml::Value::Array(omegas))
        };
        let model_text = job_text(&format!("m-{name}"), &model_section(&job.model), &model_sweep);
        let model_job = parse(&model_text);
        assert!(model_job.gear.is_none());
        for p in 0..tasks.points() {
            assert_eq!(
                TaskList::new(&model_job).model(p).unwrap(),
                tasks.model(p).unwrap(),
                "{name} point {p}"
            );
        }
        let g = run(&dir, &format!("g-{name}"), &gear_text);
        let m = run(&dir, &format!("m-{name}"), &model_text);
        assert_same_tables(&g, &m, &name);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A pair with the hand pair's scales whose mapping is `model` bit for bit: `GearPair::matching`
/// is exact wherever the forward division has a preimage, which for some masses it has not
/// (docs/model.md); the first mass of a fixed list that gives one is taken.
fn exact_pair(model: &ModelParams) -> GearPair {
    let scales: GearPair = toml::from_str::<toml::Table>(GEAR).unwrap()["gear"].clone().try_into().unwrap();
    for i in 0..64 {
        let pair = GearPair { mass_kg: Some(0.5 + 0.013 * i as f64), ..scales.clone() };
        let pair = pair.matching(model).unwrap();
        if pair.map().unwrap().apply(model) == *model {
            return pair;
        }
    }
    panic!("no mass of the list maps back to {model:?} exactly");
}

/// model → gear: a `[model]` job (the paper's parameters, a broken tooth, noise, an ω sweep) and
/// the `[gear]` job of the pair `GearPair::matching` finds for it, run to the same tables.
#[test]
fn a_model_job_gives_the_tables_of_the_gear_job_matched_to_it() {
    let dir = scratch("model-to-gear");
    for (name, open, sweep) in cases().into_iter().map(|(n, o)| (n, o, "")).chain([(
        "omega",
        "",
        "\"model.omega\" = { list = [1.0, 1.25, 1.5] }\n",
    )]) {
        let model_text = job_text(&format!("m-{name}"), open, sweep);
        let model_job = parse(&model_text);
        let model_tasks = TaskList::new(&model_job);
        let (pair, gear_sweep) = if sweep.is_empty() {
            (exact_pair(&model_job.model), String::new())
        } else {
            // One pair for the sweep: the speeds of its points, each matched exactly.
            let models: Vec<ModelParams> =
                (0..model_tasks.points()).map(|p| model_tasks.model(p).unwrap()).collect();
            let pair = exact_pair(&models[0]);
            let speeds: Vec<toml::Value> = models
                .iter()
                .map(|m| {
                    let p = pair.matching(m).unwrap();
                    assert_eq!(p.map().unwrap().apply(m), *m, "{name}: ω = {} maps back", m.omega);
                    toml::Value::Float(p.speed_rpm.unwrap())
                })
                .collect();
            (pair, format!("\"gear.speed_rpm\" = {{ list = {} }}\n", toml::Value::Array(speeds)))
        };
        let mut t = toml::Table::new();
        t.insert("gear".into(), toml::Value::try_from(&pair).unwrap());
        let gear_text =
            job_text(&format!("g-{name}"), &format!("{open}{}", toml::to_string(&t).unwrap()), &gear_sweep);
        let gear_job = parse(&gear_text);
        for p in 0..model_tasks.points() {
            assert_eq!(
                TaskList::new(&gear_job).model(p).unwrap(),
                model_tasks.model(p).unwrap(),
                "{name} point {p}"
            );
        }
        let m = run(&dir, &format!("m-{name}"), &model_text);
        let g = run(&dir, &format!("g-{name}"), &gear_text);
        assert_same_tables(&g, &m, name);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The pair's input, mapped parameters and scales are in the manifest, in every Parquet file's
/// `gearbif.job`, and in `gearbif check`'s output; a `gear.speed_rpm` axis is a column by its
/// path.
#[test]
fn the_mapping_is_recorded_and_checked() {
    let dir = scratch("gear-recorded");
    let text = job_text("g-rec", GEAR, "\"gear.speed_rpm\" = { list = [6000.0, 9000.0] }\n");
    let out = run(&dir, "g-rec", &text);
    let man = manifest(&out);
    let gear = &man["job"]["gear"];
    assert_eq!(gear["input"]["backlash_um"], 100.0);
    assert_eq!(gear["scales"]["static_load_n"].as_f64().map(|f| (f - 2000.0).abs() < 1e-9), Some(true));
    assert_eq!(gear["mapped"]["duty"], 0.6);
    assert!((gear["mapped"]["omega"].as_f64().unwrap() - 0.2 * std::f64::consts::PI).abs() < 1e-15, "{gear}");
    for file in [out.join("tasks.parquet"), strobe_parts(&out)[0].clone()] {
        let (_, kv) = read(&file);
        let job = &kv.iter().find(|(k, _)| k == "gearbif.job").unwrap().1;
        let json: serde_json::Value = serde_json::from_str(job).unwrap();
        assert_eq!(&json["gear"], gear, "{}", file.display());
    }
    let t = table(&[out.join("tasks.parquet")]);
    let speeds: Vec<f64> = t.column("gear.speed_rpm").iter().map(Cell::f64).collect();
    assert_eq!(speeds, [6000.0, 6000.0, 9000.0, 9000.0]);

    let file = dir.join("g-rec.toml");
    let r = gearbif(&["check", s(&file)]);
    ok(&r);
    let stdout = String::from_utf8_lossy(&r.stdout).into_owned();
    for needle in [
        "gear: a 20/50-tooth pair at 6000 rpm (at gear.speed_rpm = 6000; each sweep point maps its own)",
        "mesh frequency 2000 Hz",
        "static load F0 = 2000",
        "gear maps to: omega = 0.6283185307179",
        "zeta = 0.08, eta = 10",
        "stiffness.k_min = 0.5, stiffness.duty = 0.6, stiffness.period = 2π, stiffness.wheel_teeth = 50",
    ] {
        assert!(stdout.contains(needle), "{needle:?} missing: {stdout}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A linear pair that never separates: k ≡ k_max (k_min = k_max), a fluctuation small enough
/// that `x = 1 + A cos(τ − φ)` stays above 0, with `A = B1 / √((1 − ω²)² + (2ζω)²)`. Then by hand
/// `dte_mean = b_c`, `dte_rms = b_c √(1 + A²/2)`, `dte_pp = 2 A b_c`, the mesh force `k g = x` in
/// units of `F0`: mean `F0`, max `F0 (1 + A)`, dynamic factor `1 + A`. The hand pair's scales:
/// b_c = 10 µm, F0 = 2000 N; at 3000 rpm ω = π/10, B1 = 0.3 (a 15 N·m torque fluctuation).
/// A job without `[gear]` has none of these columns.
#[test]
fn the_physical_columns_of_a_linear_pair_are_its_closed_form() {
    let dir = scratch("gear-linear");
    let pair = GEAR
        .replace("speed_rpm = 9000.0", "speed_rpm = 3000.0")
        .replace("k_min_n_per_m = 1e8", "k_min_n_per_m = 2e8")
        .replace("te_amplitude_um = 40.0", "torque_fluctuation_nm = 15.0");
    let text = format!(
        "name = \"linear\"\n{pair}[integrator]\nrtol = 1e-11\natol = 1e-11\n[run]\ntransient = 200\nrecord = 10\n[analysis]\nlabel_periods = 50\nwindow = 25\n[sweep]\ninitial = {{ list = [[1.0, 0.0]] }}\n"
    );
    let out = run(&dir, "linear", &text);
    let t = table(&[out.join("tasks.parquet")]);
    let (omega, zeta, b1) = (std::f64::consts::PI / 10.0, 0.08, 0.3);
    let a = b1 / ((1.0 - omega * omega).powi(2) + (2.0 * zeta * omega).powi(2)).sqrt();
    assert!(a < 1.0, "the teeth never separate");
    let (b_c, f0) = (10.0, 2000.0);
    let want = [
        ("dte_mean_um", b_c),
        ("dte_rms_um", b_c * (1.0 + a * a / 2.0).sqrt()),
        ("dte_pp_um", 2.0 * a * b_c),
        ("mesh_force_mean_n", f0),
        ("mesh_force_max_n", f0 * (1.0 + a)),
        ("dynamic_factor", 1.0 + a),
    ];
    assert_eq!(t.column("regime")[0].str(), "no-impact");
    assert_eq!(t.column("label")[0].str(), "periodic");
    for (col, v) in want {
        let got = t.column(col)[0].f64();
        assert!((got - v).abs() <= 1e-7 * v, "{col}: {got} against the closed form {v}");
    }

    let plain = run(&dir, "plain", &job_text("plain", "", ""));
    let t = table(&[plain.join("tasks.parquet")]);
    for col in ["dte_mean_um", "mesh_force_max_n", "dynamic_factor"] {
        assert!(!t.columns.iter().any(|(n, _)| n == col), "a job without [gear] has no {col}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `gearbif trace --model FILE` reads a `[gear]` file as the model a job with it integrates:
/// the pair mapped over the `[model]` keys it leaves open (a broken tooth here), the strobe
/// points bit for bit those of the mapped `[model]` written out; a mapped key in `[model]` is
/// refused, as in jobs.
#[test]
fn trace_reads_a_gear_file_as_the_model_it_maps_to() {
    let dir = scratch("gear-trace");
    let sections = format!("{GEAR}[model.stiffness.fault]\nteeth = [0]\n");
    let job = parse(&job_text("trace", &sections, ""));
    let gear_file = dir.join("gear.toml");
    std::fs::write(&gear_file, &sections).unwrap();
    let mut model = toml::Table::new();
    model.insert("model".into(), toml::Value::try_from(&job.model).unwrap());
    let model_file = dir.join("model.toml");
    std::fs::write(&model_file, toml::to_string(&model).unwrap()).unwrap();
    let strobe = |file: &Path| {
        let out = gearbif(&["trace", "--model", s(file), "--x0", "-9", "--v0", "1", "--periods", "40"]);
        ok(&out);
        let line = String::from_utf8_lossy(&out.stdout).into_owned();
        let v: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
        v["strobe_tail"].clone()
    };
    let (from_gear, from_model) = (strobe(&gear_file), strobe(&model_file));
    assert!(from_gear.as_array().is_some_and(|a| !a.is_empty()), "{from_gear}");
    assert_eq!(from_gear, from_model);
    // Not the paper's default model: the pair's ω, η, B1 are in it.
    let default = gearbif(&["trace", "--x0", "-9", "--v0", "1", "--periods", "40"]);
    let line = String::from_utf8_lossy(&default.stdout).into_owned();
    let v: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    assert_ne!(v["strobe_tail"], from_gear);

    let bad = dir.join("bad.toml");
    std::fs::write(&bad, format!("{GEAR}[model]\nomega = 1.2\n")).unwrap();
    let out = gearbif(&["trace", "--model", s(&bad), "--x0", "-9", "--v0", "1", "--periods", "4"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("model.omega"), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Physical units at each task's own speed, by hand: the hand pair (Z1 = 20, Z2 = 50,
/// b_c = 10 µm) at 3000 and 6000 rpm has a mesh frequency of 1000 and 2000 Hz, Ω = 2π·that,
/// a unit of acceleration b_c Ω² = 1e-5 Ω² m/s²: `vib_rms_m_s2 = vib_rms · 1e-5 Ω²`,
/// `vib_peak_m_s2 = vib_crest_factor · vib_rms_m_s2`, each spectral line's `frequency_hz =
/// order · Z1 n/60`, `pinion_order = 20 order`, `wheel_order = 50 order`, `amplitude_si` the
/// amplitude times 10 µm (`x`, unit `um`) or 1e-5 Ω² (`acceleration`, unit `m/s^2`); the DTE's
/// AC RMS and mean make up its RMS.
#[test]
fn signals_are_in_physical_units_at_each_tasks_own_speed() {
    let dir = scratch("gear-units");
    let pair = GEAR.replace("te_amplitude_um = 40.0", "torque_fluctuation_nm = 20.0");
    let text = job_text("units", &pair, "\"gear.speed_rpm\" = { list = [3000.0, 6000.0] }\n");
    let out = run(&dir, "units", &text);
    let t = table(&[out.join("tasks.parquet")]);
    let rel = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * b.abs();
    let mut scale_of = std::collections::BTreeMap::new();
    for (i, row) in t.rows.iter().enumerate() {
        let get = |name: &str| row[t.col(name)].clone();
        let n = get("gear.speed_rpm").f64();
        let mesh_hz = 20.0 * n / 60.0;
        let big_omega = std::f64::consts::TAU * mesh_hz;
        let accel = 10e-6 * big_omega * big_omega;
        scale_of.insert(get("task_id").u64(), (mesh_hz, accel));
        assert!(rel(get("mesh_frequency_hz").f64(), mesh_hz, 1e-15), "task {i}");
        let (vib, vib_si) = (get("vib_rms").f64(), get("vib_rms_m_s2").f64());
        assert!(rel(vib_si, vib * accel, 1e-13), "task {i} at {n} rpm: {vib_si} against {vib} × {accel}");
        let peak = get("vib_peak_m_s2").f64();
        assert!(rel(peak, get("vib_crest_factor").f64() * vib_si, 1e-13), "task {i}");
        let (mean, rms, ac) = (get("dte_mean_um").f64(), get("dte_rms_um").f64(), get("dte_ac_rms_um").f64());
        assert!(rel(ac * ac + mean * mean, rms * rms, 1e-9), "task {i}: {ac}² + {mean}² against {rms}²");
        assert!(ac > 0.0 && ac < rms);
        assert_eq!(get("mesh_force_peak_factor"), get("dynamic_factor"));
        // K_A = 1 + 20/50.
        assert_eq!(get("application_factor").f64(), 1.4);
        assert!(rel(get("mesh_force_peak_over_ka").f64(), get("dynamic_factor").f64() / 1.4, 1e-15));
        assert_eq!(get("kv_iso_b"), Cell::Null, "no face width, no K_v");
    }
    // The unit of acceleration grows with the speed squared: 4× from 3000 to 6000 rpm.
    let first = |n: f64| t.rows.iter().find(|r| r[t.col("gear.speed_rpm")].f64() == n).unwrap().clone();
    let (slow, fast) = (first(3000.0), first(6000.0));
    let ratio = |name: &str| fast[t.col(name)].f64() / slow[t.col(name)].f64();
    assert!(rel(ratio("vib_rms_m_s2") / ratio("vib_rms"), 4.0, 1e-12));

    let sp = table(&[out.join("spectra.parquet")]);
    let names: Vec<&str> = sp.columns.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "task_id",
            "signal",
            "order",
            "amplitude",
            "frequency_hz",
            "pinion_order",
            "wheel_order",
            "amplitude_si",
            "unit"
        ]
    );
    assert!(sp.rows.len() > 100);
    for row in &sp.rows {
        let get = |name: &str| row[sp.col(name)].clone();
        let (mesh_hz, accel) = scale_of[&get("task_id").u64()];
        let (order, amp) = (get("order").f64(), get("amplitude").f64());
        assert!(rel(get("frequency_hz").f64(), order * mesh_hz, 1e-15) || order == 0.0);
        assert_eq!(get("pinion_order").f64(), order * 20.0);
        assert_eq!(get("wheel_order").f64(), order * 50.0);
        let (unit, scale) = match get("signal").str() {
            "x" => ("um", 10.0),
            _ => ("m/s^2", accel),
        };
        assert_eq!(get("unit").str(), unit);
        assert!(rel(get("amplitude_si").f64(), amp * scale, 1e-13) || amp == 0.0, "{row:?}");
    }
    // The DC line of x is the mean deflection: b_c × the signed mean.
    let x_dc =
        sp.rows.iter().find(|r| r[sp.col("signal")].str() == "x" && r[sp.col("order")].f64() == 0.0).unwrap();
    assert!(rel(x_dc[sp.col("amplitude_si")].f64(), 10.0 * x_dc[sp.col("amplitude")].f64(), 1e-15));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The hand pair with k_min = k_max (a constant stiffness) and a static transmission error.
fn linear_pair(speed_rpm: f64, fluctuation: &str) -> String {
    GEAR.replace("speed_rpm = 9000.0", &format!("speed_rpm = {speed_rpm:?}"))
        .replace("k_min_n_per_m = 1e8", "k_min_n_per_m = 2e8")
        .replace("te_amplitude_um = 40.0", fluctuation)
}

fn linear_job(name: &str, pair: &str) -> String {
    format!(
        "name = \"{name}\"\n{pair}[integrator]\nmethod = \"exact\"\n[run]\ntransient = 200\nrecord = 10\n[analysis]\nlabel_periods = 50\nwindow = 25\nspectra = false\n[sweep]\ninitial = {{ list = [[1.0, 0.0]] }}\n"
    )
}

/// A static transmission error `e_a cos(Ωt)` is a displacement: in the deflection `Y = X − e`
/// its forcing is `m_e Ω² e_a`, `B1 = ω² e_a / b_c`. A constant-stiffness pair that never
/// separates is then `y = 1 + A cos(τ − φ)`, `A = ω² (e_a/b_c) / √((1 − ω²)² + (2ζω)²)`: by
/// hand `dte_mean = b_c`, `dte_rms = b_c √(1 + A²/2)`, `dte_ac_rms = b_c A/√2`, `dte_pp =
/// 2 A b_c`, `mesh_force_max = F0 (1 + A)`, to 1e-9 with the exact method. At 3000 rpm the hand
/// pair has ω = π/10; 40 µm of TE gives A = 0.42.
#[test]
fn a_never_separating_pair_under_a_static_te_is_its_closed_form() {
    let dir = scratch("gear-static-te");
    let out = run(&dir, "te", &linear_job("te", &linear_pair(3000.0, "static_te_um = 40.0")));
    let t = table(&[out.join("tasks.parquet")]);
    let (omega, zeta) = (std::f64::consts::PI / 10.0, 0.08);
    let b1 = omega * omega * 4.0;
    let a = b1 / ((1.0 - omega * omega).powi(2) + (2.0 * zeta * omega).powi(2)).sqrt();
    assert!(a < 1.0 && a > 0.3, "the teeth never separate: A = {a}");
    let (b_c, f0) = (10.0, 2000.0);
    assert_eq!(t.column("regime")[0].str(), "no-impact");
    for (col, v) in [
        ("dte_mean_um", b_c),
        ("dte_rms_um", b_c * (1.0 + a * a / 2.0).sqrt()),
        ("dte_ac_rms_um", b_c * a / 2f64.sqrt()),
        ("dte_pp_um", 2.0 * a * b_c),
        ("mesh_force_mean_n", f0),
        ("mesh_force_max_n", f0 * (1.0 + a)),
        ("mesh_force_peak_factor", 1.0 + a),
        ("application_factor", 1.0),
    ] {
        let got = t.column(col)[0].f64();
        assert!((got - v).abs() <= 1e-9 * v, "{col}: {got} against the closed form {v}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// At 1 % of the resonance speed a static TE is quasi-static and makes no dynamic force: the
/// constant-stiffness pair's peak factor stays within 1.02 under 40 µm of TE (four static
/// deflections), where the legacy `te_amplitude_um`, a force at every speed, gives 1 + 4; and
/// the shipped pair (`jobs/gear-pair-speed.toml`) at 1 % of its n_res has the same largest mesh
/// force, to 1 %, with and without 10 µm of TE.
#[test]
fn a_quasi_static_transmission_error_makes_no_dynamic_force() {
    let dir = scratch("gear-quasi-static");
    // The hand pair's n_res = 60 ω_n / (2π Z1) = 60·2e4 / (40π) = 9549.3 rpm.
    let slow = 0.01 * 60.0 * 2e4 / (std::f64::consts::TAU * 20.0);
    let peak = |name: &str, pair: &str| {
        let out = run(&dir, name, &linear_job(name, pair));
        let t = table(&[out.join("tasks.parquet")]);
        t.column("mesh_force_peak_factor")[0].f64()
    };
    let te = peak("te", &linear_pair(slow, "static_te_um = 40.0"));
    assert!((1.0..=1.02).contains(&te), "peak factor {te} under a quasi-static TE");
    let legacy = peak("legacy", &linear_pair(slow, "te_amplitude_um = 40.0"));
    assert!((legacy - 5.0).abs() < 0.01, "the legacy force TE: {legacy}");

    let shipped =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("jobs/gear-pair-speed.toml"))
            .unwrap();
    let gear = &shipped[shipped.find("[gear]").unwrap()..shipped.find("[integrator]").unwrap()];
    let n_res = 5682.0;
    let job = |name: &str, extra: &str| {
        format!(
            "name = \"{name}\"\n{gear}speed_rpm = {:?}\n{extra}\n[integrator]\nmethod = \"exact\"\n[run]\ntransient = 100\nrecord = 10\n[analysis]\nlabel_periods = 60\nwindow = 30\nspectra = false\n[sweep]\ninitial = {{ list = [[1.0, 0.0]] }}\n",
            0.01 * n_res
        )
    };
    let force = |name: &str, extra: &str| {
        let out = run(&dir, name, &job(name, extra));
        table(&[out.join("tasks.parquet")]).column("mesh_force_max_n")[0].f64()
    };
    let (plain, with_te) = (force("shipped", ""), force("shipped-te", "static_te_um = 10.0"));
    assert!((with_te / plain - 1.0).abs() <= 0.01, "{with_te} N with the TE, {plain} N without");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `trace --model JOB --set gear.speed_rpm=…`: the pair at that speed, the strobe points those
/// of the same file with the speed written in; a gear key without a `[gear]` file is exit 2.
#[test]
fn trace_sets_a_gear_key_before_the_pair_is_mapped() {
    let dir = scratch("gear-trace-set");
    let no_speed = GEAR.replace("speed_rpm = 9000.0\n", "");
    let file = dir.join("sweep.toml");
    std::fs::write(&file, format!("{no_speed}[sweep]\n\"gear.speed_rpm\" = {{ list = [6000.0, 7000.0] }}\n"))
        .unwrap();
    let fixed = dir.join("fixed.toml");
    std::fs::write(&fixed, GEAR.replace("speed_rpm = 9000.0", "speed_rpm = 7000.0")).unwrap();
    let tail = |args: &[&str]| {
        let mut all = vec!["trace"];
        all.extend(args);
        all.extend(["--x0", "-9", "--v0", "1", "--periods", "30"]);
        let out = gearbif(&all);
        ok(&out);
        let v: serde_json::Value = serde_json::from_str(String::from_utf8_lossy(&out.stdout).trim()).unwrap();
        v["strobe_tail"].clone()
    };
    let set = tail(&["--model", s(&file), "--set", "gear.speed_rpm=7000"]);
    assert_eq!(set, tail(&["--model", s(&fixed)]));
    assert_ne!(set, tail(&["--model", s(&file), "--set", "gear.speed_rpm=6000"]));
    let out = gearbif(&["trace", "--set", "gear.speed_rpm=7000", "--x0", "0", "--v0", "0", "--periods", "2"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("gear.speed_rpm"), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}
