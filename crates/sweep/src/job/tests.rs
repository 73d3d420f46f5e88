//! Unit tests of job parsing and validation.

use super::*;
use crate::plot_section::Figure;

fn parse(text: &str) -> Result<Job, JobError> {
    Job::parse(text, Path::new("t.toml"))
}

const BASE: &str = "name = \"f\"\nseed = 3\n[run]\ntransient = 10\nrecord = 5\n[sweep]\n\"model.omega\" = { list = [1.0, 1.5] }\n\"model.zeta\" = { linspace = [0.05, 0.1, 3] }\ninitial = { list = [[-9.0, 1.0]] }\n";

#[test]
fn defaults_are_filled_in() {
    let j = parse(BASE).unwrap();
    assert_eq!((j.integrator.rtol, j.integrator.atol, j.integrator.escape), (1e-8, 1e-8, 1e6));
    assert_eq!((j.run.section_phase, j.run.chunk, j.sweep.realizations), (0.0, 64, 1));
    assert_eq!(j.analysis, AnalysisSection::default());
    assert_eq!(j.model, ModelParams::default());
    assert_eq!(default_chunk(1000), 64);
    assert_eq!(default_chunk(100_000), 5);
    assert_eq!(default_chunk(10_000_000), 1);
    // Large jobs: at most DEFAULT_CHUNKS chunks, unless records are long.
    assert_eq!(default_chunk_for(0, 40_000), 625);
    assert_eq!(default_chunk_for(0, 1_000_000), 15_625);
    assert_eq!(default_chunk_for(0, 4096), 64);
    assert_eq!(default_chunk_for(0, 100), 64);
    assert_eq!(default_chunk_for(1000, 1_000_000), 524);
    assert_eq!(default_chunk_for(100_000, 1_000_000), 5);
    let big = Job::parse(
        "name = \"b\"\n[run]\nrecord = 0\n[sweep]\ninitial = { grid = { x0 = [-1.0, 1.0, 1000], v0 = [-1.0, 1.0, 1000] } }\n",
        Path::new("b.toml"),
    )
    .unwrap();
    assert_eq!(crate::tasks::TaskList::new(&big).chunks(), DEFAULT_CHUNKS);
}

#[test]
fn the_fingerprint_ignores_comments_layout_and_spelled_out_defaults() {
    let a = parse(BASE).unwrap();
    let same = "# a comment\nseed = 3\nname = \"f\"\n[integrator]\natol = 1e-8\n[run]\nrecord = 5\ntransient = 10\nchunk = 64\n[model.stiffness]\nduty = 0.6\n[sweep]\ninitial = { list = [[-9.0, 1.0]] }\nrealizations = 1\n\"model.omega\" = { list = [1.0, 1.5] }\nmodel.zeta = { linspace = [0.05, 0.1, 3] }\n";
    assert_eq!(a.fingerprint(), parse(same).unwrap().fingerprint());
    for changed in [
        BASE.replace("seed = 3", "seed = 4"),
        BASE.replace("record = 5", "record = 6"),
        // The axis order is the task order.
        "name = \"f\"\nseed = 3\n[run]\ntransient = 10\nrecord = 5\n[sweep]\n\"model.zeta\" = { linspace = [0.05, 0.1, 3] }\n\"model.omega\" = { list = [1.0, 1.5] }\ninitial = { list = [[-9.0, 1.0]] }\n".to_string(),
    ] {
        assert_ne!(a.fingerprint(), parse(&changed).unwrap().fingerprint(), "{changed}");
    }
}

#[test]
fn the_model_fault_shorthand_is_normalised() {
    let j = parse(&format!("{BASE}[model.fault]\nteeth = [0, 1]\n")).unwrap();
    assert_eq!(j.model.stiffness.fault.teeth, [0, 1]);
    assert!(j.model.fault.is_none());
    assert!(j.to_json().contains("\"teeth\":[0,1]"));
}

#[test]
fn follow_names_an_axis_and_a_direction() {
    let j = parse(&format!("{BASE}follow = \"model.zeta\"\n")).unwrap();
    assert_eq!(j.sweep.follow, Some(Follow { path: "model.zeta".into(), direction: Direction::Both }));
    assert!(j.to_json().contains("\"follow\":{\"path\":\"model.zeta\",\"direction\":\"both\"}"));
    assert!(!parse(BASE).unwrap().to_json().contains("follow"), "absent without follow");
    let at = |text: String| {
        let e = parse(&text).unwrap_err();
        (e.key.clone().unwrap_or_default(), e.position.map(|p| p.0), e.to_string())
    };
    let (key, line, msg) = at(format!("{BASE}follow = \"model.eta\"\n"));
    assert_eq!((key.as_str(), line), ("sweep.follow", Some(10)));
    assert!(msg.contains("not an axis") && msg.contains("model.omega, model.zeta"), "{msg}");
    let (key, line, msg) = at(format!("{BASE}follow = \"model.zeta\"\ndirection = \"upward\"\n"));
    assert_eq!((key.as_str(), line), ("sweep.direction", Some(11)));
    assert!(msg.contains("\"up\", \"down\" or \"both\""), "{msg}");
    let random = BASE.replace(
        "initial = { list = [[-9.0, 1.0]] }",
        "initial = { random = { n = 4, x0 = [-1.0, 1.0], v0 = [-1.0, 1.0] } }\nfollow = \"model.omega\"",
    );
    let (key, line, msg) = at(random);
    assert_eq!((key.as_str(), line), ("sweep.follow", Some(10)));
    assert!(msg.contains("random"), "{msg}");
    let (key, _, _) = at(format!("{BASE}direction = \"up\"\n"));
    assert_eq!(key, "sweep.direction");
    let (key, _, _) = at(format!("{BASE}[analysis]\nmatch_distance = 0.0\n"));
    assert_eq!(key, "analysis.match_distance");
}

#[test]
fn errors_name_file_line_and_key() {
    let e = parse(&BASE.replace("record = 5", "record = -5")).unwrap_err();
    assert_eq!((e.key.as_deref(), e.position.map(|p| p.0)), (Some("run.record"), Some(5)));
    assert!(e.to_string().starts_with("t.toml:5:"), "{e}");
    let e = parse(&BASE.replace("[0.05, 0.1, 3]", "[0.05, 0.1, 3.5]")).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("sweep.\"model.zeta\""));
    assert_eq!(e.position.map(|p| p.0), Some(8));
}

#[test]
fn the_spectrum_keys_are_checked_and_named() {
    // Off by default, and absent from the job's JSON unless written.
    let j = parse(BASE).unwrap();
    assert!(!j.spectra() && j.spectrum().is_none());
    assert!(!j.to_json().contains("spectr"), "{}", j.to_json());
    let on = parse(&format!("{BASE}[analysis]\nspectra = true\nspectrum_samples = 128\n")).unwrap();
    let s = on.spectrum().unwrap();
    assert_eq!((s.spectrum_samples, s.spectrum_max_order, s.difference_floor), (128, 5.0, 1e-6));
    assert!(on.to_json().contains("\"spectra\":true") && on.to_json().contains("\"spectrum_samples\":128"));
    assert_ne!(on.fingerprint(), j.fingerprint());
    let at = |extra: &str| {
        let e = parse(&format!("{BASE}[analysis]\n{extra}\n")).unwrap_err();
        (e.key.clone().unwrap_or_default(), e.position.map(|p| p.0), e.to_string())
    };
    for (extra, key, says) in [
        ("spectrum_samples = 5", "analysis.spectrum_samples", "even"),
        ("spectrum_samples = 2", "analysis.spectrum_samples", "at least 4"),
        ("spectrum_max_order = 40.0", "analysis.spectrum_max_order", "Nyquist order 32"),
        ("spectrum_max_order = 0.0", "analysis.spectrum_max_order", "positive"),
        ("difference_floor = 1.5", "analysis.difference_floor", "(0, 1)"),
        ("spectra = 1", "analysis.spectra", "bool"),
        ("spectra = true\nlabel_periods = 40\nwindow = 10", "analysis.spectra", "one wheel revolution"),
    ] {
        let (k, line, msg) = at(extra);
        assert_eq!(k, key, "{extra}: {msg}");
        assert!(line.is_some(), "{extra}: {msg}");
        assert!(msg.contains(says), "{extra}: {msg}");
    }
    // A wheel whose revolution is not a whole number of forcing periods.
    let e =
        parse(&format!("{BASE}[model.stiffness]\nperiod = 2.0\n[analysis]\nspectra = true\n")).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("analysis.spectra"), "{e}");
    assert!(e.to_string().contains("not a whole number"), "{e}");
}

#[test]
fn the_waterfall_needs_spectra_and_one_swept_axis() {
    let one = "name = \"w\"\n[sweep]\n\"model.omega\" = { list = [1.0, 1.5] }\ninitial = { list = [[-9.0, 1.0]] }\n";
    let with = |analysis: &str, text: &str| {
        parse(&format!("{text}[analysis]\n{analysis}\n[plot]\nfigures = [\"waterfall\"]\n"))
    };
    assert_eq!(with("spectra = true", one).unwrap().plot.figures, [Figure::Waterfall]);
    let e = with("spectra = false", one).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("plot.figures"), "{e}");
    assert!(e.to_string().contains("spectra = true"), "{e}");
    let e = with("spectra = true", BASE).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("plot.figures"), "{e}");
    assert!(e.to_string().contains("exactly one model axis"), "{e}");
    // Inferred for a one-axis sweep with spectra; the indicators with realizations.
    let j = parse(&format!("{one}realizations = 2\n[analysis]\nspectra = true\n")).unwrap();
    assert!(j.plot.figures.contains(&Figure::Waterfall) && j.plot.figures.contains(&Figure::Indicators));
    assert!(!parse(one).unwrap().plot.figures.contains(&Figure::Waterfall));
}

/// Issue #32: a follow job's chunks hold whole groups, and rounding the large-job default down
/// to them gave 65 to 72 chunks; rounded up, every follow job over 64 × DEFAULT_CHUNKS tasks
/// has at most DEFAULT_CHUNKS, each of whole groups, and the small ones keep their chunks.
#[test]
fn a_large_follow_job_has_at_most_the_default_chunks() {
    let follow = |steps: u64, n: u64, direction: &str| {
        let text = format!(
            "name = \"f\"\n[run]\nrecord = 0\n[sweep]\n\"model.omega\" = {{ linspace = [1.0, 2.0, {steps}] }}\ninitial = {{ grid = {{ x0 = [-1.0, 1.0, {n}], v0 = [-1.0, 1.0, {n}] }} }}\nfollow = \"model.omega\"\ndirection = \"{direction}\"\n"
        );
        crate::tasks::TaskList::new(&parse(&text).unwrap())
    };
    let mut large = 0;
    for (steps, n, direction) in
        [(7, 20, "both"), (9, 23, "both"), (13, 19, "up"), (5, 31, "both"), (40, 11, "down")]
    {
        let t = follow(steps, n, direction);
        let group = t.chains().unwrap().group_len();
        assert_eq!(t.chunk_size() % group, 0, "{steps} × {n}²: whole groups");
        let chunks = t.chunks();
        let ranges: Vec<u64> = (0..chunks).flat_map(|c| t.chunk_range(c)).collect();
        assert_eq!(ranges, (0..t.len()).collect::<Vec<_>>());
        if t.len() > 64 * DEFAULT_CHUNKS {
            large += 1;
            assert!(chunks <= DEFAULT_CHUNKS, "{} tasks in groups of {group}: {chunks} chunks", t.len());
        }
    }
    assert_eq!(large, 5, "every case is a large job");
    // 5600 tasks in groups of 14: 88 rounded down to 84 gave 67 chunks.
    let t = follow(7, 20, "both");
    assert_eq!((t.len(), t.chunk_size(), t.chunks()), (5600, 98, 58));
    // A small follow job's chunk is the plain default rounded down to whole groups, as before.
    assert_eq!(follow(7, 3, "both").chunk_size(), 56);
}
