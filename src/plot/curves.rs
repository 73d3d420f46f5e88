//! `figures/curves.png` of a `gearbif continue` directory with `[continuation.curves]`: the
//! curves of folds, period doublings and grazings in the parameter plane, one colour per kind,
//! with the codimension-two points marked (SPEC §11).

use super::canvas::{chart, de};
use super::data::{batches, column};
use super::style::*;
use anyhow::{Context, anyhow};
use arrow_array::{Float64Array, StringArray, UInt32Array};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const WIDTH: u32 = 1200;
const HEIGHT: u32 = 900;

/// The colour of a curve's kind.
fn colour(kind: &str) -> RGBColor {
    match kind {
        "fold" => RGBColor(0, 0, 0),
        "period-doubling" => RGBColor(214, 39, 40),
        _ => RGBColor(44, 160, 44),
    }
}

/// `(curve_id, kind, λ1, λ2)` rows of a table, or `(kind, λ1, λ2)` of the codim-2 points.
fn read(path: &Path, a: &str, b: &str, id: bool) -> anyhow::Result<Vec<(u32, String, f64, f64)>> {
    let mut rows = Vec::new();
    for batch in batches(path, None)? {
        let batch = batch.with_context(|| format!("{}", path.display()))?;
        let kind = column::<StringArray>(&batch, "kind", path)?;
        let (la, lb) = (column::<Float64Array>(&batch, a, path)?, column::<Float64Array>(&batch, b, path)?);
        let ids = if id { Some(column::<UInt32Array>(&batch, "curve_id", path)?) } else { None };
        for i in 0..batch.num_rows() {
            let c = ids.map_or(0, |c| c.value(i));
            rows.push((c, kind.value(i).to_string(), la.value(i), lb.value(i)));
        }
    }
    Ok(rows)
}

/// Whether `dir` holds curves in two parameters.
pub fn has_curves(dir: &Path) -> bool {
    dir.join("curves.parquet").is_file()
}

/// Draws `dir/figures/curves.png`; returns its path.
pub fn draw(dir: &Path) -> anyhow::Result<PathBuf> {
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("manifest.json")).with_context(|| format!("{}", dir.display()))?,
    )?;
    let names = &manifest["curves"]["parameters"];
    let (a, b) = match (names[0].as_str(), names[1].as_str()) {
        (Some(a), Some(b)) => (a.to_string(), b.to_string()),
        _ => return Err(anyhow!("{}: the manifest names no curve parameters", dir.display())),
    };
    let curves = read(&dir.join("curves.parquet"), &a, &b, true)?;
    let points = read(&dir.join("codim2_points.parquet"), &a, &b, false)?;
    register_fonts();
    let out = dir.join("figures");
    std::fs::create_dir_all(&out).with_context(|| format!("{}", out.display()))?;
    let path = out.join("curves.png");
    let mut buf = vec![255u8; WIDTH as usize * HEIGHT as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(de)?;
        let title = format!(
            "{}: curves of special points in ({}, {})",
            manifest["job"]["name"].as_str().unwrap_or(""),
            symbol(&a),
            symbol(&b)
        );
        root.draw(&Text::new(title, (12, 8), text(TITLE_SIZE))).map_err(de)?;
        let (_, body) = root.split_vertically(TITLE_SIZE + 18);
        let (lo_a, hi_a) = extent(curves.iter().map(|r| r.2)).unwrap_or((0.0, 1.0));
        let (lo_b, hi_b) = extent(curves.iter().map(|r| r.3)).unwrap_or((0.0, 1.0));
        let mut c = chart(
            &body,
            "black: fold, red: period doubling, green: grazing; ▲ cusp, ○ degenerate doubling, ● codimension-two on a grazing, ✕ end",
            padded(lo_a, hi_a, 0.05),
            padded(lo_b, hi_b, 0.05),
            &symbol(&a),
            &symbol(&b),
        )?;
        let mut k = 0;
        while k < curves.len() {
            let id = curves[k].0;
            let end = curves[k..].iter().position(|r| r.0 != id).map_or(curves.len(), |e| k + e);
            let style = colour(&curves[k].1).stroke_width(2);
            c.draw_series(LineSeries::new(curves[k..end].iter().map(|r| (r.2, r.3)), style)).map_err(de)?;
            k = end;
        }
        for (_, kind, x, y) in &points {
            let at = (*x, *y);
            match kind.as_str() {
                "end" => c.draw_series([Cross::new(at, 5, RGBColor(90, 90, 90).stroke_width(2))]).map(|_| ()),
                "cusp" => c.draw_series([TriangleMarker::new(at, 7, BLACK.filled())]).map(|_| ()),
                "degenerate-period-doubling" => {
                    c.draw_series([Circle::new(at, 7, RGBColor(200, 30, 30).stroke_width(3))]).map(|_| ())
                }
                _ => c.draw_series([Circle::new(at, 5, RGBColor(31, 119, 180).filled())]).map(|_| ()),
            }
            .map_err(de)?;
        }
        root.present().map_err(de)?;
    }
    write_png(&path, WIDTH, HEIGHT, &buf)?;
    Ok(path)
}
