//! `curves.parquet` and `codim2_points.parquet` (SPEC §11), each written under a temporary
//! name and renamed, and the curves' section of `manifest.json`.

use super::{Curves, end_word};
use crate::error::ContinuationError;
use crate::output::rotated;
use gearbif_store::{Codim2Row, Codim2Rows, CurveRow, CurveRows, ParquetSink, PlaneOrbit};
use std::path::Path;

/// Writes both tables into `out` with `meta` in their metadata; returns the manifest's
/// `curves` section.
pub fn write(
    c: &Curves,
    out: &Path,
    meta: &[(String, String)],
) -> Result<serde_json::Value, ContinuationError> {
    let paths = [c.plane.problem.parameter.path(), c.plane.second.path()];
    let columns = [paths[0].as_str(), paths[1].as_str()];
    let mut rows = CurveRows::new(columns);
    for curve in &c.curves {
        for (i, p) in curve.points.iter().enumerate() {
            let (x, v) = rotated(&p.survey.points);
            rows.push(&CurveRow {
                curve_id: curve.id,
                point: i as u32,
                kind: curve.condition.as_str(),
                orbit: PlaneOrbit {
                    parameters: p.lambdas(),
                    period: p.period as u32,
                    x: &x,
                    v: &v,
                    multipliers: p.multipliers,
                },
                from_branch: curve.from.0,
                from_point: curve.from.1,
                condition: p.condition,
                det_m: p.det(),
                residual: p.residual,
                crossings_drive: p.survey.crossings[0],
                crossings_back: p.survey.crossings[1],
                flip_coefficient: curve.flip.get(i).copied().flatten(),
            });
        }
    }
    let mut sink = ParquetSink::create(&out.join("curves.parquet"), CurveRows::schema(columns), meta)?;
    sink.write(&rows.take_batch())?;
    sink.finish()?;

    let mut rows = Codim2Rows::new(columns);
    let mut listed = Vec::new();
    for k in &c.codim2 {
        let p = &k.point;
        let (x, v) = rotated(&p.survey.points);
        rows.push(&Codim2Row {
            kind: k.kind.as_str(),
            orbit: PlaneOrbit {
                parameters: p.lambdas(),
                period: p.period as u32,
                x: &x,
                v: &v,
                multipliers: p.multipliers,
            },
            curve_ids: &k.curves,
            curve_point: (k.curves[0], k.at as u32),
            detail: &k.detail,
        });
        listed.push(serde_json::json!({
            "kind": k.kind.as_str(),
            columns[0]: p.u[2],
            columns[1]: p.u[3],
            "period": p.period,
            "curve_ids": k.curves,
            "multipliers": p.multipliers,
            "detail": k.detail,
        }));
    }
    let mut sink =
        ParquetSink::create(&out.join("codim2_points.parquet"), Codim2Rows::schema(columns), meta)?;
    sink.write(&rows.take_batch())?;
    sink.finish()?;

    let curves: Vec<_> = c
        .curves
        .iter()
        .map(|curve| {
            let extent = |k: usize| {
                let lo = curve.points.iter().map(|p| p.u[k]).fold(f64::INFINITY, f64::min);
                let hi = curve.points.iter().map(|p| p.u[k]).fold(f64::NEG_INFINITY, f64::max);
                [lo, hi]
            };
            serde_json::json!({
                "curve_id": curve.id,
                "kind": curve.condition.as_str(),
                "period": curve.period,
                "points": curve.points.len(),
                "start_point": curve.start,
                "from_branch": curve.from.0,
                "from_point": curve.from.1,
                columns[0]: extent(2),
                columns[1]: extent(3),
                "ends": [end_word(&curve.ends[0]), end_word(&curve.ends[1])],
            })
        })
        .collect();
    let same: Vec<_> = c
        .same_curve
        .iter()
        .map(|&(b, p, curve)| serde_json::json!({ "branch_id": b, "point": p, "curve_id": curve }))
        .collect();
    Ok(serde_json::json!({
        "parameters": paths,
        "ranges": c.plane.ranges,
        "counts": {
            "curves": c.curves.len(),
            "points": c.curves.iter().map(|k| k.points.len()).sum::<usize>(),
            "codim2_points": c.codim2.len(),
        },
        "max_det_error": c.max_det_error(),
        "curves": curves,
        "on_a_curve_already": same,
        "codim2_points": listed,
    }))
}
