//! The special points of a continuation job at several step settings, side by side: how many,
//! and those not found at every setting (kind, period, parameter to 1e-8).
//!
//! `cargo run --release -p gearbif-continuation --example step_settings -- JOB.toml [STEP,MAX_STEP ...]`
//! (by default the six settings of `tests/step_invariance.rs`).

use gearbif_continuation::{ContinuationJob, continue_job};
use std::path::Path;

const DEFAULT: [(f64, f64); 6] =
    [(0.01, 0.05), (0.005, 0.02), (0.05, 0.05), (0.05, 0.2), (0.1, 0.1), (0.1, 0.5)];

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: step_settings JOB.toml [STEP,MAX_STEP ...]");
        std::process::exit(2);
    };
    let settings: Vec<(f64, f64)> = if args.len() > 1 {
        args[1..]
            .iter()
            .map(|a| {
                let (s, m) = a.split_once(',').expect("STEP,MAX_STEP");
                (s.parse().expect("a number"), m.parse().expect("a number"))
            })
            .collect()
    } else {
        DEFAULT.to_vec()
    };
    let base = ContinuationJob::load(Path::new(path)).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let mut all = Vec::new();
    for &(step, max_step) in &settings {
        let mut job = base.clone();
        job.continuation.step = step;
        job.continuation.max_step = max_step;
        job.continuation.min_step = job.continuation.min_step.min(step);
        // As tests/step_invariance.rs: the smallest steps need more points than some jobs allow.
        job.continuation.max_points = job.continuation.max_points.max(10_000);
        let t = std::time::Instant::now();
        let c = continue_job(&job).expect("the job continues");
        let keys: Vec<(usize, String, f64)> =
            c.special_keys().into_iter().map(|(p, k, l)| (p, k.to_string(), l)).collect();
        let ends: Vec<String> = c
            .branches
            .iter()
            .map(|b| {
                let lo = b.points.iter().map(|p| p.lambda).fold(f64::INFINITY, f64::min);
                let hi = b.points.iter().map(|p| p.lambda).fold(f64::NEG_INFINITY, f64::max);
                format!("p{} [{lo:.8}, {hi:.8}]", b.period)
            })
            .collect();
        println!(
            "(step, max_step) = ({step}, {max_step}): {} special points, {} branches ({:.2} s): {}",
            keys.len(),
            c.branches.len(),
            t.elapsed().as_secs_f64(),
            ends.join(", ")
        );
        if std::env::var_os("VERBOSE").is_some() {
            for sp in &c.special {
                let p = &c.branches[sp.branch as usize].points[sp.point];
                println!(
                    "  branch {} point {} period {} {} at {:.10}: {}",
                    sp.branch, sp.point, p.period, sp.kind, p.lambda, sp.detail
                );
            }
        }
        if let Some(b) = std::env::var("TAIL").ok().and_then(|v| v.parse::<usize>().ok()) {
            let br = &c.branches[b];
            for (i, p) in br.points.iter().enumerate().skip(br.points.len().saturating_sub(10)) {
                let d = if br.parent.is_some() { p.split(br.period / 2) } else { [0.0, 0.0] };
                println!(
                    "  {i}: {:.10} split {:.3e} fold {:.3e} flip {:.3e} mu {:?} t {:?}",
                    p.lambda,
                    d[0].hypot(d[1]),
                    p.fold_test(),
                    p.flip_test(),
                    p.multipliers,
                    p.tangent
                );
            }
        }
        all.push(keys);
    }
    let same = |a: &(usize, String, f64), b: &(usize, String, f64)| {
        a.0 == b.0 && a.1 == b.1 && (a.2 - b.2).abs() <= 1e-8
    };
    // The largest difference in the parameter between a point and its partner at the first
    // setting (the nearest of its kind and period within 1e-8).
    let mut largest = 0.0f64;
    for keys in &all[1..] {
        for k in keys {
            if let Some(d) =
                all[0].iter().filter(|x| same(x, k)).map(|x| (x.2 - k.2).abs()).min_by(|a, b| a.total_cmp(b))
            {
                largest = largest.max(d);
            }
        }
    }
    println!("largest difference from the first setting's points: {largest:.1e}");
    for (i, keys) in all.iter().enumerate() {
        for k in keys {
            let seen = all.iter().filter(|o| o.iter().any(|x| same(x, k))).count();
            if seen != all.len() {
                println!(
                    "  {:?}: period {} {} at {:.10} (at {seen} of {} settings)",
                    settings[i],
                    k.0,
                    k.1,
                    k.2,
                    all.len()
                );
            }
        }
    }
}
