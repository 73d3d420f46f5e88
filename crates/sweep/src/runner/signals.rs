//! The runner's side of spectra (SPEC §12): a chunk's lines of `spectra.parquet`, the indicator
//! cells of its task rows, and `spectra.parquet` assembled from the chunks.
//!
//! Like the windows, a chunk's lines go to `chunks/spectra-NNNNNN.parquet` before its task rows
//! (whose final name marks the chunk done) and its row count into the chunk's metadata, so a
//! chunk redone after a kill overwrites its lines instead of adding to them, and the assembly
//! (at the end of a run, or by `merge`) takes each chunk's lines once, in task order.

use crate::error::SweepError;
use crate::layout::Layout;
use crate::tasks::TaskList;
use gearbif_analysis::signals::{Signal, SignalError, Signals};
use gearbif_model::PairScales;
use gearbif_store::{IndicatorCells, ParquetSink, ParquetSource, PhysicalLine, SpectraRows};
use std::path::Path;

/// Rows per batch when `spectra.parquet` is assembled.
const ASSEMBLY_BATCH: usize = 1 << 16;

/// A task's indicator cells: `None` (null cells) where it has no spectrum.
pub(super) fn indicator_cells(signals: Option<&Result<Signals, SignalError>>) -> Option<IndicatorCells> {
    let i = signals?.as_ref().ok()?.indicators;
    Some(IndicatorCells {
        vib_rms: Some(i.vib_rms),
        vib_crest_factor: i.vib_crest_factor,
        vib_kurtosis: i.vib_kurtosis,
        fm0: i.fm0,
        fm4: i.fm4,
    })
}

/// The lines of a chunk's tasks, in task order (`x`, then `acceleration`, each by order), when
/// the job records spectra; a `[gear]` job's with each line in the pair's units at the task's
/// sweep point (its `scales`).
pub(super) fn chunk_rows<'a>(
    tasks: &TaskList,
    outputs: impl Iterator<Item = (u64, Option<&'a Result<Signals, SignalError>>, Option<&'a PairScales>)>,
) -> Option<SpectraRows> {
    if !tasks.job().spectra() {
        return None;
    }
    let physical = tasks.job().gear.is_some();
    let mut rows = if physical { SpectraRows::with_physical() } else { SpectraRows::default() };
    for (id, signals, scales) in outputs {
        let Some(Ok(s)) = signals else { continue };
        for signal in [Signal::X, Signal::Acceleration] {
            let lines = s.lines(signal).iter().filter(|l| l.amplitude.is_finite());
            match scales.filter(|_| physical) {
                None => rows.push_lines(id, signal.as_str(), lines.map(|l| (l.order, l.amplitude))),
                Some(sc) => {
                    let (unit, amplitude) = match signal {
                        Signal::X => ("um", sc.length_scale_um),
                        Signal::Acceleration => ("m/s^2", sc.acceleration_scale_m_s2),
                    };
                    let (z1, z2) = (sc.pinion_teeth as f64, sc.wheel_teeth as f64);
                    let physical = lines.map(|l| {
                        let p = PhysicalLine {
                            frequency_hz: sc.frequency_hz(l.order),
                            pinion_order: l.order * z1,
                            wheel_order: l.order * z2,
                            amplitude_si: l.amplitude * amplitude,
                        };
                        (l.order, l.amplitude, p)
                    });
                    rows.push_physical_lines(id, signal.as_str(), unit, physical);
                }
            }
        }
    }
    Some(rows)
}

/// Writes a chunk's lines to `path` (nothing when there are none).
pub(super) fn write_chunk(
    path: &Path,
    rows: Option<SpectraRows>,
    meta: &[(String, String)],
) -> Result<(), SweepError> {
    let Some(mut rows) = rows.filter(|r| !r.is_empty()) else { return Ok(()) };
    let mut sink = ParquetSink::create(path, rows.own_schema(), meta)?;
    sink.write(&rows.take_batch())?;
    sink.finish()?;
    Ok(())
}

/// Writes `spectra.parquet` from the chunks' lines, in chunk order, when the job records
/// spectra (each chunk's file was checked against its task rows when they were opened).
pub(super) fn assemble(
    layout: &Layout,
    tasks: &TaskList,
    meta: &[(String, String)],
) -> Result<(), SweepError> {
    if !tasks.job().spectra() {
        return Ok(());
    }
    let schema = SpectraRows::schema_with(tasks.job().gear.is_some());
    let mut sink = ParquetSink::create(&layout.spectra(), schema, meta)?;
    for c in 0..tasks.chunks() {
        let path = layout.chunk_spectra(c);
        if !path.is_file() {
            continue;
        }
        for batch in ParquetSource::open(&path)?.batches(ASSEMBLY_BATCH)? {
            sink.write(&batch?)?;
        }
    }
    sink.finish()?;
    Ok(())
}
