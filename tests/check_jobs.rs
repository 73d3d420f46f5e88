//! `gearbif check` reads every kind of job: each shipped job in `jobs/` (sweeps and
//! continuations) is valid, a continuation's check says what it will continue, from where, over
//! which range and how, and refuses a bad continuation job with exactly the message and exit
//! code `gearbif continue` gives. `run` and `continue` name the other kind of job instead of
//! calling its section an unknown key.

mod run_support;
use run_support::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn shipped_jobs() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("jobs");
    let mut jobs: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    jobs.sort();
    jobs
}

#[test]
fn every_shipped_job_of_either_kind_passes_check() {
    let jobs = shipped_jobs();
    assert!(jobs.len() >= 20, "{jobs:?}");
    let mut continuations = 0;
    // A few at a time: the machines are small.
    for batch in jobs.chunks(3) {
        let children: Vec<_> = batch
            .iter()
            .map(|j| {
                let child = Command::new(env!("CARGO_BIN_EXE_gearbif"))
                    .arg("check")
                    .arg(j)
                    .stdout(Stdio::piped())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap();
                (j, child)
            })
            .collect();
        for (j, child) in children {
            let out = child.wait_with_output().unwrap();
            let text = String::from_utf8_lossy(&out.stdout).into_owned();
            assert!(out.status.success(), "{}: exit {:?}: {}", j.display(), out.status.code(), stderr(&out));
            let kind = std::fs::read_to_string(j).unwrap().contains("[continuation]");
            if kind {
                continuations += 1;
                for line in ["continuation job", "continues: ", "start: ", "method: ", "steps: ", "output: "]
                {
                    assert!(text.contains(line), "{}: {line:?} missing: {text}", j.display());
                }
            } else {
                assert!(text.contains("tasks: ") && text.contains("estimate: "), "{}: {text}", j.display());
            }
        }
    }
    assert_eq!(
        continuations, 9,
        "the shipped continuation jobs (three, the four reconcile pairs with the up/down sweeps, the two curves jobs)"
    );
}

#[test]
fn check_of_a_continuation_says_what_from_where_over_which_range_and_how() {
    let j = Path::new(env!("CARGO_MANIFEST_DIR")).join("jobs/continue-period3-omega.toml");
    let r = gearbif(&["check", s(&j)]);
    ok(&r);
    let text = String::from_utf8_lossy(&r.stdout).into_owned();
    for needle in [
        "continuation job 'continue-period3-omega' is valid (fingerprint ",
        "across model.omega over [1, 2.5], both ways from model.omega = 1.5",
        "settled from (x0, v0) = (-9, 1) over run.transient = 500 periods: a period-3 orbit",
        "stable",
        // ζ > 0 over the range: the reader chose the exact method, and check names it.
        "maps integrated by the exact method (integrator.method = \"exact\"",
        "first step 0.01 in [min_step 1e-7, max_step 0.05]",
        "switching: at period doublings",
        "output: results/continue-period3-omega/",
    ] {
        assert!(text.contains(needle), "{needle:?} missing: {text}");
    }
    // The start it reports is the orbit of the paper's Fig. 4: period 3, the determinant of its
    // monodromy matrix exp(-(2ζ/ω)·2π·3) to the integration's accuracy.
    let det = text.split("exp(-(2ζ/ω)·2πp)| = ").nth(1).unwrap().split(')').next().unwrap();
    assert!(det.parse::<f64>().unwrap() < 1e-8, "{det}");
}

/// A quick continuation job (see `run_support`).
const LINEAR: &str = LINEAR_CONTINUATION;

#[test]
fn a_bad_continuation_job_gets_the_message_continue_gives() {
    let dir = scratch("check-bad-continuation");
    let cases = [
        ("range", LINEAR.replace("[3.8, 4.2]", "[4.2, 3.8]"), "continuation.range: empty range"),
        ("param", LINEAR.replace("model.b1", "model.b2"), "continuation.parameter"),
        (
            "noisy",
            format!("{LINEAR}[model.stiffness]\nsigma_k = 0.1\n"),
            "model.stiffness.sigma_k: is 0.1: a noisy stiffness",
        ),
        // Found only by settling the start, which check does as continue does.
        (
            "chaos",
            LINEAR
                .replace("b0 = 20.0\nomega = 1.2", "b0 = 1.0\nomega = 1.5")
                .replace("{ x0 = 30.0, v0 = 0.0 }", "{ x0 = -9.0, v0 = -1.0 }")
                .replace("max_step = 0.1", "max_step = 0.1\nmax_period = 16"),
            "does not settle on a periodic orbit",
        ),
        // The base period: a stiffness that does not repeat with the forcing.
        ("base", format!("{LINEAR}[model.stiffness]\nperiod = 1.0\n"), "model.stiffness.period"),
        // A given orbit whose period is not a multiple of the gear's own.
        (
            "multiple",
            LINEAR.replace("{ x0 = 30.0, v0 = 0.0 }", "{ orbit = [[30.0, 0.0]], period = 3 }")
                + "[model.fault]\nteeth = [0]\n",
            "is not a multiple of the gear's own period",
        ),
    ];
    for (name, text, message) in cases {
        let job = dir.join(format!("{name}.toml"));
        std::fs::write(&job, text).unwrap();
        let checked = gearbif(&["check", s(&job)]);
        let continued = gearbif(&["continue", s(&job), "--out", s(&dir.join(name)), "--quiet", "--no-plots"]);
        let err = stderr(&checked);
        assert_eq!(checked.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(s(&job)) && err.contains(message), "{name}: {err}");
        assert_eq!(continued.status.code(), Some(2), "{name}: {}", stderr(&continued));
        assert_eq!(err, stderr(&continued), "{name}: check and continue say the same");
        assert!(checked.stdout.is_empty(), "{name}: nothing is printed as valid");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn each_command_names_the_other_kind_of_job() {
    let sweep = job("small-noisy.toml");
    let dir = scratch("check-kinds");
    let cont = dir.join("c.toml");
    std::fs::write(&cont, LINEAR).unwrap();
    let r = gearbif(&["run", s(&cont), "--out", s(&dir.join("out")), "--quiet"]);
    assert_eq!(r.status.code(), Some(2));
    let err = stderr(&r);
    assert!(err.contains(&format!("{}:5:2: continuation: this is a continuation job", s(&cont))), "{err}");
    assert!(err.contains(&format!("`gearbif continue {}`", s(&cont))), "{err}");
    let r = gearbif(&["continue", &sweep, "--out", s(&dir.join("out")), "--quiet"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("sweep: this is a sweep job ([sweep]); run it with `gearbif run"),
        "{}",
        stderr(&r)
    );
    assert!(!dir.join("out").exists(), "nothing is written for a job of the wrong kind");
    let _ = std::fs::remove_dir_all(&dir);
}
