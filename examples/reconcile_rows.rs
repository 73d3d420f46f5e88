//! Counts what a `reconcile.parquet` says, by event: how many rows, how many a special point
//! (or curve, or attractor grazing) explains, how many of those name a point outside the two
//! sampled values the event lies between (a curve of an older table, which gives no crossing,
//! is not counted as outside), and how many are `likely-boundary-crisis` or
//! `unexplained`; with `--rows`, every event row. Reads the columns by name, so a table written
//! before the `reason` column existed is read too (docs/atlas.md, "Reconcile").
//!
//! ```sh
//! cargo run --example reconcile_rows -- results/omega-up-down/reconcile.parquet [--rows]
//! ```

use arrow_array::{Array, Float64Array, RecordBatch, StringArray, UInt32Array};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::collections::BTreeMap;

#[derive(Default)]
struct Counts {
    rows: usize,
    by_point: usize,
    outside: usize,
    crisis: usize,
    unexplained: usize,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args.iter().find(|a| !a.starts_with("--")).ok_or("give a reconcile.parquet")?;
    let show = args.iter().any(|a| a == "--rows");
    let reader = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(path)?)?.build()?;
    let mut counts: BTreeMap<String, Counts> = BTreeMap::new();
    for batch in reader {
        let b: RecordBatch = batch?;
        let s = |n: &str| b.column_by_name(n).and_then(|c| c.as_any().downcast_ref::<StringArray>().cloned());
        let f =
            |n: &str| b.column_by_name(n).and_then(|c| c.as_any().downcast_ref::<Float64Array>().cloned());
        let u = |n: &str| b.column_by_name(n).and_then(|c| c.as_any().downcast_ref::<UInt32Array>().cloned());
        let (event, by) = (s("event").ok_or("no event column")?, s("explained_by").ok_or("no explained_by")?);
        let (from, to) = (f("from_value").ok_or("no from_value")?, f("to_value").ok_or("no to_value")?);
        let (at, direction, reason) = (f("special_point_value"), s("direction"), s("reason"));
        let (from_label, to_label, from_period, to_period) =
            (s("from_label"), s("to_label"), u("from_period"), u("to_period"));
        let x0 = f("x0");
        let get_s = |a: &Option<StringArray>, i: usize| {
            a.as_ref().filter(|a| a.is_valid(i)).map(|a| a.value(i).to_string()).unwrap_or_default()
        };
        let get_f =
            |a: &Option<Float64Array>, i: usize| a.as_ref().filter(|a| a.is_valid(i)).map(|a| a.value(i));
        let get_u =
            |a: &Option<UInt32Array>, i: usize| a.as_ref().filter(|a| a.is_valid(i)).map(|a| a.value(i));
        for i in 0..b.num_rows() {
            let e = event.value(i);
            if e == "branch-stretch" {
                continue;
            }
            let c = counts.entry(e.to_string()).or_default();
            c.rows += 1;
            let (lo, hi) = (from.value(i).min(to.value(i)), from.value(i).max(to.value(i)));
            let point = get_f(&at, i);
            match by.value(i) {
                "likely-boundary-crisis" => c.crisis += 1,
                "unexplained" => c.unexplained += 1,
                // A point, a curve (an older table gives no crossing for it), an attractor's
                // grazing.
                _ => {
                    c.by_point += 1;
                    if point.is_some_and(|p| !(lo <= p && p <= hi)) {
                        c.outside += 1;
                    }
                }
            }
            if show {
                let side = |l: &Option<StringArray>, p: &Option<UInt32Array>| match (
                    get_s(l, i).as_str(),
                    get_u(p, i),
                ) {
                    ("periodic", Some(p)) => format!("period {p}"),
                    (l, _) => l.to_string(),
                };
                let outside = point.is_some_and(|p| !(lo <= p && p <= hi));
                println!(
                    "{e} {} x0 {:?} ({}, {}): {} → {}: {}{}{}{}",
                    get_s(&direction, i),
                    get_f(&x0, i),
                    from.value(i),
                    to.value(i),
                    side(&from_label, &from_period),
                    side(&to_label, &to_period),
                    by.value(i),
                    point.map_or(String::new(), |p| format!(" at {p}")),
                    if outside { " (OUTSIDE the step)" } else { "" },
                    Some(get_s(&reason, i))
                        .filter(|w| !w.is_empty())
                        .map_or(String::new(), |w| format!(" [{w}]")),
                );
            }
        }
    }
    let mut total = Counts::default();
    println!(
        "event: rows, explained by a point (of which outside their step), likely-boundary-crisis, unexplained"
    );
    for (e, c) in &counts {
        println!("{e}: {}, {} ({}), {}, {}", c.rows, c.by_point, c.outside, c.crisis, c.unexplained);
        total.rows += c.rows;
        total.by_point += c.by_point;
        total.outside += c.outside;
        total.crisis += c.crisis;
        total.unexplained += c.unexplained;
    }
    println!(
        "all events: {}, {} ({}), {}, {}",
        total.rows, total.by_point, total.outside, total.crisis, total.unexplained
    );
    Ok(())
}
