//! `gearbif trace`: one trajectory, its JSON summary, and its rows as Parquet.

use crate::cli::TraceArgs;
use crate::failure::Failure;
use crate::model_input::load_model;
use gearbif_model::stiffness::value_at;
use gearbif_model::{
    Grid, Integrator, Method, ModelParams, RunSpec, Sample, Step, StiffnessStream, TrajectoryObserver,
    simulate,
};
use gearbif_ode::Options;
use gearbif_store::{ParquetSink, SeriesRows, StrobeRows};
use serde_json::json;
use std::collections::VecDeque;
use std::f64::consts::TAU;
use std::ops::ControlFlow;
use std::time::Instant;

/// Strobe points kept for the summary.
const TAIL: usize = 8;

/// The trajectory's bound on `|x|` and `|v|` before it counts as escaped.
pub const ESCAPE: f64 = 1e6;

struct Collect {
    tail: VecDeque<[f64; 2]>,
    strobe: Option<StrobeRows>,
    series: Option<(Grid, SeriesRows)>,
}

impl TrajectoryObserver<2> for Collect {
    fn strobe(&mut self, s: Sample<2>) -> ControlFlow<()> {
        if self.tail.len() == TAIL {
            self.tail.pop_front();
        }
        self.tail.push_back(s.y);
        if let Some(rows) = &mut self.strobe {
            rows.push(0, s.index as u32, s.tau, s.y[0], s.y[1]);
        }
        ControlFlow::Continue(())
    }

    fn step(&mut self, step: &Step<'_, 2>) -> ControlFlow<()> {
        if let Some((grid, rows)) = &mut self.series {
            grid.sample(step, |s| {
                rows.push(s.tau, s.y[0], s.y[1], f64::NAN);
                ControlFlow::Continue(())
            })?;
        }
        ControlFlow::Continue(())
    }
}

/// The most rows `--dense` may ask for (about 3 GiB of time series).
const MAX_SERIES_ROWS: u64 = 100_000_000;

fn validate(args: &TraceArgs) -> Result<(), Failure> {
    let bad = |flag: &str, what: &str, v: f64| Failure::input(format!("{flag}: {what}, got {v}"));
    for (flag, v) in [("--x0", args.x0), ("--v0", args.v0)] {
        if !v.is_finite() {
            return Err(bad(flag, "must be a finite number", v));
        }
    }
    if let Some(dt) = args.dense
        && !(dt > 0.0 && dt.is_finite())
    {
        return Err(bad("--dense", "must be a positive step in τ", dt));
    }
    // The series is held in memory before it is written: a step too fine for the span asks for
    // more rows than any machine holds, and would run on until memory ran out.
    if let Some(dt) = args.dense {
        let rows = args.periods as f64 * TAU / dt;
        if rows > MAX_SERIES_ROWS as f64 {
            return Err(Failure::input(format!(
                "--dense: a step of {dt} over {} periods gives {rows:.3e} rows, more than the {MAX_SERIES_ROWS} a time series may hold; take a larger step or fewer periods",
                args.periods
            )));
        }
    }
    if !(0.0..TAU).contains(&args.section_phase) {
        return Err(bad("--section-phase", "must be in [0, 2π)", args.section_phase));
    }
    if args.transient.saturating_add(args.periods) > u32::MAX as u64 {
        return Err(Failure::input("--periods: transient + periods must fit in 32 bits"));
    }
    if let Some(out) = &args.out
        && out.is_dir()
    {
        return Err(Failure::input(format!("--out {}: is a directory; give a file name", out.display())));
    }
    Ok(())
}

pub fn run(args: &TraceArgs) -> Result<(), Failure> {
    validate(args)?;
    let params = load_model(args.model.as_deref(), &args.sets)?;
    let method = Method::parse(&args.method).map_err(|e| Failure::input(format!("--method: {e}")))?;
    method.supports_zeta(params.zeta).map_err(|e| Failure::input(format!("--method: {e}")))?;
    method.supports_model(&params).map_err(|e| Failure::input(format!("--method {method}: {e}")))?;
    let opts = Options::with_tolerances(args.rtol, args.atol);
    opts.validate().map_err(|e| Failure::input(format!("--rtol/--atol: {e}")))?;
    let integrator = Integrator::new(method, args.rtol, args.atol);
    let spec = RunSpec {
        x0: args.x0,
        v0: args.v0,
        transient: args.transient,
        record: args.periods,
        section_phase: args.section_phase,
        escape: ESCAPE,
    };
    let series = args.dense.map(|dt| {
        let start = spec.strobe_time(spec.transient);
        let last = ((spec.end_time() - start) / dt + 1e-9).floor() as u64;
        (Grid::new(start, dt, 0, last), SeriesRows::default())
    });
    let mut collect = Collect {
        tail: VecDeque::with_capacity(TAIL),
        strobe: (args.out.is_some() && series.is_none()).then(StrobeRows::default),
        series,
    };

    let started = Instant::now();
    let end = simulate::<2, _>(&params, args.seed, &spec, &integrator, &mut collect);
    let seconds = started.elapsed().as_secs_f64();

    if let Some(out) = &args.out {
        write_rows(out, &params, args, &mut collect)?;
    }

    let mut summary = json!({
        "rhs_evals": end.stats.rhs_evals,
        "steps": end.stats.steps,
        "rejected": end.stats.rejected,
        "events": end.stats.events,
        "seconds": seconds,
        "final": { "tau": end.tau, "x": end.y[0], "v": end.y[1] },
        "strobe_tail": collect.tail.iter().map(|y| [y[0], y[1]]).collect::<Vec<_>>(),
        "status": end.status.as_str(),
        "time_events": end.stats.time_events,
        "clamped": end.clamped,
    });
    if method == Method::Exact {
        // The exact method's steps are its closed-form pieces.
        summary["pieces"] = json!(end.stats.steps);
        summary["method"] = json!(method.as_str());
    }
    println!("{summary}");
    Ok(())
}

fn write_rows(
    out: &std::path::Path,
    params: &ModelParams,
    args: &TraceArgs,
    c: &mut Collect,
) -> Result<(), Failure> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| {
            Failure::input(format!("--out {}: cannot create its directory: {e}", out.display()))
        })?;
    }
    let metadata = vec![
        ("gearbif.model".to_string(), serde_json::to_string(params)?),
        ("gearbif.version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        (
            "gearbif.trace".to_string(),
            json!({
                "x0": args.x0, "v0": args.v0, "periods": args.periods, "transient": args.transient,
                "rtol": args.rtol, "atol": args.atol, "dense": args.dense, "seed": args.seed,
                "method": args.method,
                "section_phase": args.section_phase,
            })
            .to_string(),
        ),
    ];
    let (schema, batch) = match (&mut c.series, &mut c.strobe) {
        (Some((_, rows)), _) => {
            fill_stiffness(rows, params, args.seed);
            (SeriesRows::schema(), rows.take_batch())
        }
        (None, Some(rows)) => (StrobeRows::schema(), rows.take_batch()),
        (None, None) => unreachable!("rows are collected whenever --out is given"),
    };
    let mut sink = ParquetSink::create(out, schema, &metadata)?;
    sink.write(&batch)?;
    sink.finish()?;
    Ok(())
}

/// Fills the `k` column from the realization's own stiffness pieces (the same seed gives the
/// same pieces), so the series shows the stiffness the trajectory felt.
fn fill_stiffness(rows: &mut SeriesRows, params: &ModelParams, seed: u64) {
    let Some(tau_end) = rows.last_tau() else { return };
    let pieces = StiffnessStream::pieces_until(&params.stiffness, seed, tau_end + 1.0);
    rows.map_k(|tau| value_at(&pieces, tau).unwrap_or(params.stiffness.k_min));
}
