//! A boundary crisis bracketed by escape agrees with longer runs from other starts: the ideal
//! gear's chaotic attractor, which the up sweep in B1 (jobs/b1-up-down.toml) leaves between
//! B1 = 5.425 and 5.45 for the Fig. 4 period-3 orbit with no special point between, survives
//! at the bracket's lower value and escapes at its upper one.

use gearbif_continuation::{ContinuationJob, branches::problem};
use gearbif_explain::crisis::{Escape, bracket};
use std::path::Path;

const JOB: &str = r#"
name = "crisis"
[model]
b1 = 5.425
[continuation]
parameter = "model.b1"
range = [5.3, 5.6]
start = { x0 = -9.0, v0 = 1.0 }
"#;

/// Whether a run of `periods` from `y` at `b1` stays chaotic: off every periodic orbit (no
/// strobe point repeating within 1e-7 at a period up to 64) and off the Fig. 4 orbit's basin.
fn chaotic_for(prob: &gearbif_continuation::Problem, b1: f64, mut y: [f64; 2], periods: usize) -> bool {
    let mut last: Vec<[f64; 2]> = Vec::new();
    for _ in 0..periods {
        y = match prob.map_only(y, b1, 1) {
            Ok(y) => y,
            Err(_) => return false,
        };
        if last.iter().any(|q| (q[0] - y[0]).abs() + (q[1] - y[1]).abs() < 1e-7) {
            return false;
        }
        if last.len() == 64 {
            last.remove(0);
        }
        last.push(y);
    }
    true
}

#[test]
fn the_bracket_agrees_with_long_runs_on_both_sides() {
    let job = ContinuationJob::parse(JOB, Path::new("crisis.toml")).unwrap();
    let prob = problem(&job).unwrap();
    let (seen, gone) = (5.425, 5.45);
    // The attractor at `seen` as the up sweep meets it: from the paper's start at B1 = 3.2,
    // where the chaotic attractor is the only one, B1 raised in the sweep's steps of 0.025
    // with 200 periods at each (the Fig. 4 orbit's basin holds the start at `seen` itself).
    let mut y = [-9.0, 1.0];
    for k in 0..=89 {
        let b1 = 3.2 + 0.025 * k as f64;
        for _ in 0..200 {
            y = prob.map_only(y, b1.min(seen), 1).unwrap();
        }
    }
    let mut points = Vec::new();
    for _ in 0..200 {
        y = prob.map_only(y, seen, 1).unwrap();
        points.push(y);
    }
    let escape = Escape { periods: 3000, settle: 100, starts: 6, bisections: 5, back_steps: 4 };
    let (survives, escapes) = bracket(&prob, seen, gone, &points, &escape).unwrap();
    eprintln!("crisis bracket: survives at {survives}, escapes at {escapes}");
    // Within the step, or (where the sweep's label periods were outlasted by a chaotic
    // transient) up to four steps back along the chain.
    let h = gone - seen;
    assert!(seen - 4.0 * h - 1e-12 <= survives && survives < escapes && escapes <= gone);
    assert!(escapes - survives <= h, "{survives} {escapes}");

    // Other starts (points of the attractor the bracket did not start from, settled at
    // `seen`), run ten times longer: all stay chaotic at `survives`; at `escapes` some leave.
    let others: Vec<[f64; 2]> = points.iter().skip(17).step_by(37).copied().take(4).collect();
    let long = 10 * escape.periods;
    assert!(
        others.iter().all(|&y| chaotic_for(&prob, survives, y, long)),
        "all survive {long} periods at {survives}"
    );
    assert!(
        !others.iter().all(|&y| chaotic_for(&prob, escapes, y, long)),
        "some escape within {long} periods at {escapes}"
    );
}
