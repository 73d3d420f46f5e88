//! `gearbif plot DIR` and the figures `gearbif run` draws at its end, through the real binary:
//! the PNG files a job calls for, each a valid PNG of the job's size with something drawn on it,
//! and exit code 2 for a directory that is not a finished run.

mod run_support;
use run_support::*;
use std::path::Path;

/// An amplitude-noise sweep from the paper's two initial conditions, every figure but the
/// basin map, at 640 × 480.
const SWEEP_JOB: &str = r#"
name = "plot-sweep"
seed = 20040511
[run]
transient = 30
record = 40
[sweep]
"model.stiffness.sigma_k" = { list = [0.0, 0.2] }
initial = { list = [[-9.0, 1.0], [-9.0, -1.0]] }
realizations = 2
[analysis]
lyapunov = true
label_periods = 40
window = 10
[plot]
figures = ["bifurcation", "poincare", "timeseries", "stiffness", "regular-fraction", "response"]
width = 640
height = 480
timeseries = 3
"#;

/// A small grid of initial conditions without strobe rows: no `[plot]`, so a basin map and the
/// stiffness are inferred, at the default 1200 × 800.
const BASIN_JOB: &str = r#"
name = "plot-basin"
seed = 1
[run]
transient = 20
record = 0
[sweep]
initial = { grid = { x0 = [-12.0, 4.0, 4], v0 = [-4.0, 4.0, 3] } }
[analysis]
lyapunov = true
label_periods = 60
window = 20
early_stop = true
"#;

/// A decoded PNG: width, height and RGB(A) pixels.
struct Image {
    width: u32,
    height: u32,
    pixels: Vec<[u8; 3]>,
}

/// Checks the PNG signature and the IHDR chunk by hand, then decodes the pixels.
fn read_png(path: &Path) -> Image {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}: not a PNG signature", path.display());
    assert_eq!(&bytes[12..16], b"IHDR", "{}: the first chunk is not IHDR", path.display());
    let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    let decoder = png::Decoder::new(std::io::Cursor::new(&bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (width, height));
    let step = info.color_type.samples();
    assert!(step >= 3, "{}: not an RGB image", path.display());
    let pixels = buf[..info.buffer_size()].chunks(step).map(|p| [p[0], p[1], p[2]]).collect();
    Image { width, height, pixels }
}

/// Asserts a figure is `w × h`, not blank, and has coloured marks (points or curves), not only
/// black text and grey grid lines on white.
fn assert_figure(path: &Path, w: u32, h: u32) {
    let img = read_png(path);
    assert_eq!((img.width, img.height), (w, h), "{}", path.display());
    let background = img.pixels[0];
    assert_eq!(background, [255, 255, 255], "{}: the background is white", path.display());
    let drawn = img.pixels.iter().filter(|&&p| p != background).count();
    assert!(drawn > 1000, "{}: only {drawn} pixels differ from the background", path.display());
    let coloured = img
        .pixels
        .iter()
        .filter(|p| {
            let (lo, hi) = (*p.iter().min().unwrap(), *p.iter().max().unwrap());
            hi - lo > 60
        })
        .count();
    assert!(coloured > 100, "{}: only {coloured} coloured pixels", path.display());
}

#[test]
fn plot_draws_the_figures_the_job_calls_for() {
    let dir = scratch("sweep");
    let job = dir.join("sweep.toml");
    std::fs::write(&job, SWEEP_JOB).unwrap();
    let out = dir.join("out");
    let err = ok(&gearbif(&["run", s(&job), "--out", s(&out), "--quiet", "--no-plots"]));
    assert!(!out.join("figures").exists(), "--no-plots draws nothing: {err}");

    let err = ok(&gearbif(&["plot", s(&out)]));
    assert!(err.contains("6 figures"), "{err}");
    let names = ["bifurcation", "poincare", "timeseries", "stiffness", "regular-fraction", "response"];
    let mut files: Vec<String> = std::fs::read_dir(out.join("figures"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut expected: Vec<String> = names.iter().map(|n| format!("{n}.png")).collect();
    expected.sort();
    assert_eq!(files, expected, "only the figures asked for, and no .partial left");
    for n in names {
        assert_figure(&out.join("figures").join(format!("{n}.png")), 640, 480);
    }

    // The bifurcation diagram colours its points by window label: from [−9, 1] the regular
    // orbit (periodic blue), from [−9, −1] the chaotic attractor (red). Both are in the tables,
    // so both colours are drawn, in more than a legend swatch's worth of pixels.
    let img = read_png(&out.join("figures/bifurcation.png"));
    for (name, rgb) in [("periodic", [31, 119, 180]), ("chaotic", [214, 39, 40])] {
        let n = img.pixels.iter().filter(|&&p| p == rgb).count();
        assert!(n > 300, "{n} pixels of the {name} colour");
    }

    // The figures are a function of the tables: the same job run again elsewhere draws the
    // same bytes, and the job with other noise (another seed) draws another diagram.
    let before = std::fs::read(out.join("figures/bifurcation.png")).unwrap();
    let again = dir.join("again");
    ok(&gearbif(&["run", s(&job), "--out", s(&again), "--quiet"]));
    assert!(
        before == std::fs::read(again.join("figures/bifurcation.png")).unwrap(),
        "a rerun draws the same bytes"
    );
    let reseeded = dir.join("reseeded.toml");
    std::fs::write(&reseeded, SWEEP_JOB.replace("seed = 20040511", "seed = 5")).unwrap();
    let other_out = dir.join("reseeded");
    ok(&gearbif(&["run", s(&reseeded), "--out", s(&other_out), "--quiet"]));
    assert!(
        before != std::fs::read(other_out.join("figures/bifurcation.png")).unwrap(),
        "other data, another figure"
    );

    // Drawing again gives the same bytes, and removes what a killed plot left half-written.
    let before = std::fs::read(out.join("figures/bifurcation.png")).unwrap();
    let cut_off = out.join("figures/bifurcation.png.4194000-3.partial");
    std::fs::write(&cut_off, b"cut off").unwrap();
    ok(&gearbif(&["plot", s(&out), "--quiet"]));
    assert_eq!(before, std::fs::read(out.join("figures/bifurcation.png")).unwrap());
    assert!(!cut_off.exists(), "a half-written figure is left");

    // Another [plot] for the same run, from a job file that differs in nothing else.
    let wider = dir.join("wider.toml");
    std::fs::write(&wider, SWEEP_JOB.replace("width = 640", "width = 720")).unwrap();
    ok(&gearbif(&["plot", s(&out), "--job", s(&wider), "--quiet"]));
    assert_figure(&out.join("figures/stiffness.png"), 720, 480);
    // The bifurcation diagram coloured by impact regime instead of label.
    let by_regime = dir.join("regime.toml");
    std::fs::write(&by_regime, format!("{SWEEP_JOB}colour_by = \"regime\"\n")).unwrap();
    ok(&gearbif(&["plot", s(&out), "--job", s(&by_regime), "--quiet"]));
    assert_figure(&out.join("figures/bifurcation.png"), 640, 480);
    assert_ne!(before, std::fs::read(out.join("figures/bifurcation.png")).unwrap(), "other colours");
    let other = dir.join("other.toml");
    std::fs::write(&other, SWEEP_JOB.replace("seed = 20040511", "seed = 7")).unwrap();
    let o = gearbif(&["plot", s(&out), "--job", s(&other)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("in more than its [plot] section"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_draws_the_inferred_figures_at_its_end() {
    let dir = scratch("basin");
    let job = dir.join("basin.toml");
    std::fs::write(&job, BASIN_JOB).unwrap();
    let out = dir.join("out");
    let err = ok(&gearbif(&["run", s(&job), "--out", s(&out)]));
    assert!(err.contains("gearbif plot: 2 figures"), "{err}");
    assert_figure(&out.join("figures/basin.png"), 1200, 800);
    assert_figure(&out.join("figures/stiffness.png"), 1200, 800);
    assert!(!out.join("figures/bifurcation.png").exists());

    // A failure to draw after a run is reported (exit 1), and the tables stay.
    let blocked = dir.join("blocked");
    ok(&gearbif(&["run", s(&job), "--out", s(&blocked), "--quiet", "--no-plots"]));
    std::fs::write(blocked.join("figures"), "not a directory").unwrap();
    let o = gearbif(&["run", s(&job), "--out", s(&blocked), "--resume", "--quiet"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("the tables are intact"), "{}", stderr(&o));
    assert!(blocked.join("tasks.parquet").is_file() && blocked.join("attractors.parquet").is_file());
    let o = gearbif(&["plot", s(&blocked)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));

    // `gearbif check` lists the figures, and validates [plot] like the rest of the job.
    let o = gearbif(&["check", s(&job)]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("figures: basin, stiffness"), "{o:?}");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, format!("{BASIN_JOB}[plot]\nfigures = [\"bifurcation\"]\n")).unwrap();
    let o = gearbif(&["check", s(&bad)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("plot.figures") && stderr(&o).contains("needs a model axis"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_refuses_what_is_not_a_finished_run() {
    let dir = scratch("refuse");
    // Nothing there, and an empty directory.
    let missing = dir.join("missing");
    let o = gearbif(&["plot", s(&missing)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a directory"), "{}", stderr(&o));
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = gearbif(&["plot", s(&empty)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a gearbif run directory (no manifest.json)"), "{}", stderr(&o));
    assert!(!empty.join("figures").exists());

    // A run whose manifest says it is still running.
    let job = dir.join("basin.toml");
    std::fs::write(&job, BASIN_JOB).unwrap();
    let out = dir.join("out");
    ok(&gearbif(&["run", s(&job), "--out", s(&out), "--quiet", "--no-plots"]));
    let manifest = out.join("manifest.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    std::fs::write(&manifest, text.replace("\"state\": \"complete\"", "\"state\": \"running\"")).unwrap();
    let o = gearbif(&["plot", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the run is not finished") && stderr(&o).contains("--resume"),
        "{}",
        stderr(&o)
    );
    assert!(!out.join("figures").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The ideal gear over (ω, B1) from the paper's two starts: the teeth leave contact at low speed
/// and stay in it at high speed; at (1.5, 4) the two starts end on the period-3 orbit and on
/// the chaotic attractor.
const ATLAS_JOB: &str = r#"
name = "plot-atlas"
seed = 1
[run]
transient = 200
record = 0
[sweep]
"model.omega" = { list = [0.8, 1.5, 2.6] }
"model.b1" = { list = [1.0, 4.0] }
initial = { list = [[-9.0, 1.0], [-9.0, -1.0]] }
[analysis]
lyapunov = true
label_periods = 300
[plot]
width = 640
height = 480
"#;

#[test]
fn the_atlas_colours_each_cell_of_the_plane_by_what_its_tasks_do() {
    let dir = scratch("atlas");
    let job = dir.join("atlas.toml");
    std::fs::write(&job, format!("{ATLAS_JOB}colour_by = \"regime\"\n")).unwrap();
    let out = dir.join("out");
    // Two swept axes call for the atlas without being asked.
    ok(&gearbif(&["run", s(&job), "--out", s(&out), "--quiet"]));
    let path = out.join("figures/atlas.png");
    assert_figure(&path, 640, 480);

    // Every cell's most common regime is drawn in more than a legend swatch's worth of pixels,
    // and a regime no cell has is not drawn at all.
    let tasks = table(&[out.join("tasks.parquet")]);
    let regimes: Vec<String> = tasks.column("regime").iter().map(|c| c.str().to_string()).collect();
    assert_eq!(regimes.len(), 12);
    let mut majority = std::collections::BTreeSet::new();
    for cell in regimes.chunks(2) {
        // Two starts per cell: where they differ, the calmer regime is first in the legend.
        let order = ["no-impact", "single-sided", "double-sided"];
        let best = order.iter().find(|r| cell.iter().any(|c| c == *r)).unwrap();
        majority.insert(*best);
    }
    assert!(majority.contains("no-impact") && majority.contains("double-sided"), "{majority:?}");
    let img = read_png(&path);
    for (name, rgb) in
        [("no-impact", [44, 160, 44]), ("single-sided", [31, 119, 180]), ("double-sided", [255, 127, 14])]
    {
        let n = img.pixels.iter().filter(|&&p| p == rgb).count();
        if majority.contains(name) {
            assert!(n > 2000, "{name}: {n} pixels");
        } else {
            assert_eq!(n, 0, "{name} is in no cell but drawn in {n} pixels");
        }
    }

    // Other colourings of the same run draw other figures.
    let before = std::fs::read(&path).unwrap();
    for by in ["attractors", "lyapunov_max", "x_rms", "period", "label"] {
        let other = dir.join(format!("{by}.toml"));
        std::fs::write(&other, format!("{ATLAS_JOB}colour_by = \"{by}\"\n")).unwrap();
        ok(&gearbif(&["plot", s(&out), "--job", s(&other), "--quiet"]));
        assert_figure(&path, 640, 480);
        assert_ne!(before, std::fs::read(&path).unwrap(), "{by}");
    }

    // A colouring of cells is not one of strobe points, and the atlas needs two swept axes.
    let bad = dir.join("bad.toml");
    let with_strobe = ATLAS_JOB.replace("record = 0", "record = 10");
    std::fs::write(
        &bad,
        format!("{with_strobe}figures = [\"atlas\", \"bifurcation\"]\ncolour_by = \"x_rms\"\n"),
    )
    .unwrap();
    let o = gearbif(&["check", s(&bad)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("plot.colour_by") && stderr(&o).contains("only the atlas"), "{}", stderr(&o));
    std::fs::write(&bad, SWEEP_JOB.replace("\"response\"]", "\"atlas\"]")).unwrap();
    let o = gearbif(&["check", s(&bad)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("plot.figures") && stderr(&o).contains("two model axes"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The linear gear (teeth never separating) over two forcing amplitudes, with spectra: its
/// acceleration has lines at whole mesh orders only.
const WATERFALL_JOB: &str = r#"
name = "plot-waterfall"
[model]
b0 = 20.0
[integrator]
method = "exact"
[run]
transient = 200
record = 0
[sweep]
"model.b1" = { list = [2.0, 4.0] }
initial = { list = [[12.0, 0.0]] }
[analysis]
label_periods = 100
spectra = true
[plot]
figures = ["waterfall"]
width = 640
height = 480
"#;

/// The waterfall's colour of a line `db` dB below the largest: viridis over [−80, 0] dB
/// (docs/analysis.md), the stops interpolated linearly and rounded.
fn waterfall_colour(db: f64) -> [u8; 3] {
    let stops = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let f: f64 = (1.0 + db / 80.0).clamp(0.0, 1.0);
    let i = stops.windows(2).position(|w| f <= w[1].0).unwrap_or(3);
    let ((a, ca), (b, cb)) = (stops[i], stops[i + 1]);
    let t = (f - a) / (b - a);
    [0, 1, 2].map(|k: usize| (ca[k] + t * (cb[k] - ca[k])).round() as u8)
}

#[test]
fn the_waterfall_colours_each_line_by_its_level_and_needs_spectra() {
    let dir = scratch("waterfall");
    let job = dir.join("waterfall.toml");
    std::fs::write(&job, WATERFALL_JOB).unwrap();
    let out = dir.join("out");
    ok(&gearbif(&["run", s(&job), "--out", s(&out), "--quiet"]));
    let path = out.join("figures/waterfall.png");
    assert_figure(&path, 640, 480);
    // The mesh harmonics of the acceleration, from the table; every other line is far below
    // the 80 dB floor and left white.
    let t = table(&[out.join("spectra.parquet")]);
    let lines: Vec<(u64, f64, f64)> = t
        .rows
        .iter()
        .filter(|r| r[1].str() == "acceleration" && r[2].f64() > 0.0)
        .map(|r| (r[0].u64(), r[2].f64(), r[3].f64()))
        .collect();
    let top = lines.iter().fold(0.0f64, |m, l| m.max(l.2));
    let img = read_png(&path);
    for &(task, order, amplitude) in &lines {
        let db = 20.0 * (amplitude / top).log10();
        let whole = (order - order.round()).abs() < 1e-9;
        if whole {
            assert!(db > -80.0, "task {task}: order {order} at {db} dB");
            let rgb = waterfall_colour(db);
            let n = img.pixels.iter().filter(|&&p| p == rgb).count();
            assert!(n > 100, "task {task}: order {order} ({db:.1} dB): {n} pixels of {rgb:?}");
        } else {
            assert!(db < -120.0, "task {task}: order {order} at {db} dB");
        }
    }
    // Without spectra, or with two swept axes, no waterfall.
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, WATERFALL_JOB.replace("spectra = true", "spectra = false")).unwrap();
    let o = gearbif(&["check", s(&bad)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("plot.figures") && stderr(&o).contains("spectra = true"), "{}", stderr(&o));
    std::fs::write(
        &bad,
        WATERFALL_JOB.replace("[sweep]\n", "[sweep]\n\"model.omega\" = { list = [1.4, 1.5] }\n"),
    )
    .unwrap();
    let o = gearbif(&["check", s(&bad)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("plot.figures") && stderr(&o).contains("exactly one model axis"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The colour `--over` draws continued branches in (src/plot/overlay.rs).
const BRANCH: [u8; 3] = [120, 0, 160];

/// Pixels of colour `rgb`, by column.
fn columns_with(img: &Image, rgb: [u8; 3]) -> std::collections::BTreeSet<u32> {
    (0..img.pixels.len()).filter(|&i| img.pixels[i] == rgb).map(|i| i as u32 % img.width).collect()
}

/// Pixels of [`BRANCH`]'s purple, or it blended with the background (a one-pixel line is drawn
/// anti-aliased), by column: red and blue well above green, which no other colour of the
/// figures (the sweep's blue and orange, the grey grid) has.
fn columns_with_branch(img: &Image) -> std::collections::BTreeSet<u32> {
    let purple = |p: [u8; 3]| p[0] as i32 > p[1] as i32 + 40 && p[2] as i32 > p[1] as i32 + 40;
    (0..img.pixels.len()).filter(|&i| purple(img.pixels[i])).map(|i| i as u32 % img.width).collect()
}

#[test]
fn over_draws_a_continuations_branches_on_the_sweeps_figures_in_its_parameter() {
    let dir = scratch("plot-over");
    let (sj, cj) = (dir.join("sweep.toml"), dir.join("cont.toml"));
    std::fs::write(&sj, LINEAR_SWEEP).unwrap();
    std::fs::write(&cj, LINEAR_CONTINUATION).unwrap();
    let (sweep, cont) = (dir.join("sweep"), dir.join("cont"));
    ok(&gearbif(&["run", s(&sj), "--out", s(&sweep), "--quiet"]));
    ok(&gearbif(&["continue", s(&cj), "--out", s(&cont), "--quiet", "--no-plots"]));
    for fig in ["bifurcation", "response"] {
        let img = read_png(&sweep.join(format!("figures/{fig}.png")));
        assert!(columns_with_branch(&img).is_empty(), "{fig}: the branch colour is drawn without --over");
    }
    ok(&gearbif(&["plot", s(&sweep), "--over", s(&cont), "--quiet"]));
    for fig in ["bifurcation", "response"] {
        let path = sweep.join(format!("figures/{fig}.png"));
        assert_figure(&path, 640, 480);
        // The branch spans the sweep's whole range (it is continued over [3.8, 4.2]): its
        // colour is in a third of the figure's columns at least, a line across the panel, not
        // a legend swatch (whose few columns are in the legend strip).
        let img = read_png(&path);
        let cols = columns_with_branch(&img);
        assert!(cols.len() > 640 / 3, "{fig}: the branch colour in {} columns", cols.len());
        assert!(!columns_with(&img, BRANCH).is_empty(), "{fig}: the legend's swatch, in the exact colour");
    }

    // Refused: a continuation in another parameter, a sweep's directory as the continuation,
    // --over on a continuation's own directory.
    let refused = |args: &[&str], says: &str| {
        let o = gearbif(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    };
    let omega = dir.join("omega.toml");
    std::fs::write(
        &omega,
        LINEAR_CONTINUATION
            .replace("parameter = \"model.b1\"", "parameter = \"model.omega\"")
            .replace("range = [3.8, 4.2]", "range = [1.15, 1.25]"),
    )
    .unwrap();
    let omega_out = dir.join("omega");
    ok(&gearbif(&["continue", s(&omega), "--out", s(&omega_out), "--quiet", "--no-plots"]));
    refused(&["plot", s(&sweep), "--over", s(&omega_out)], "does not meet the figures");
    refused(&["plot", s(&sweep), "--over", s(&sweep)], "not a continuation's output directory");
    refused(&["plot", s(&cont), "--over", s(&cont)], "give a sweep's");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn over_draws_a_continuations_curves_and_codim2_points_on_the_atlas() {
    let dir = scratch("plot-over-atlas");
    let (aj, cj) = (dir.join("atlas.toml"), dir.join("cont.toml"));
    std::fs::write(&aj, ATLAS_JOB).unwrap();
    std::fs::write(&cj, LINEAR_CONTINUATION).unwrap();
    let (atlas, cont) = (dir.join("atlas"), dir.join("cont"));
    ok(&gearbif(&["run", s(&aj), "--out", s(&atlas), "--quiet"]));
    ok(&gearbif(&["continue", s(&cj), "--out", s(&cont), "--quiet", "--no-plots"]));
    let grazing = [0, 90, 0];
    let fold = [0, 0, 0];
    let before = read_png(&atlas.join("figures/atlas.png"));
    assert!(columns_with(&before, grazing).is_empty());
    // A grazing curve across the plane, a fold curve across its lower half, and a point where
    // they meet (the tables as SPEC §11 names their columns).
    write_curves(
        &cont,
        ["model.omega", "model.b1"],
        &[
            (0, "grazing", vec![(0.8, 1.0), (1.7, 2.5), (2.6, 4.0)]),
            (1, "fold", vec![(0.8, 2.5), (1.7, 2.5)]),
        ],
        &[("fold-grazing", (1.7, 2.5))],
    );
    ok(&gearbif(&["plot", s(&atlas), "--over", s(&cont), "--quiet"]));
    let img = read_png(&atlas.join("figures/atlas.png"));
    let cols = columns_with(&img, grazing);
    assert!(cols.len() > 640 / 3, "the grazing curve in {} columns", cols.len());
    // The fold curve is black like the text: its columns lie left of the plane's middle.
    assert!(columns_with(&img, fold).len() > columns_with(&before, fold).len());
    assert_ne!(before.pixels, img.pixels);
    let _ = std::fs::remove_dir_all(&dir);
}
