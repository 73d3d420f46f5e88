//! The physical columns of a `[gear]` job's tasks (SPEC §12): the dynamic transmission error in
//! µm from the task's response (its `x_mean`, `x_rms`, `x_min`, `x_max`), and the elastic mesh
//! force in N from the mapper's mesh-force meter over the labelled periods
//! ([`gearbif_analysis::MapperSettings::mesh_force`]), both by the pair's scales at the task's
//! sweep point ([`gearbif_model::PairScales::physical`]); the point's own numbers (`K_A`, ISO's
//! `K_v` and `N`, the mesh frequency); and the vibration in m/s² from the task's spectrum window
//! (its `vib_rms` and peak `vib_crest_factor · vib_rms`, times `b_c Ω²` at the task's speed).
//! Jobs without `[gear]` get neither the columns nor the meter.

use crate::tasks::TaskList;
use gearbif_analysis::Mapped;
use gearbif_job::gear::set_gear;
use gearbif_model::gear_pair::{DisplacementStats, ForceStats};
use gearbif_model::{PairScales, ParamError, TrajectoryStatus};
use gearbif_store::PhysicalCells;

/// The pair's scales at sweep point `point` (its `gear.*` axes set), `None` without `[gear]`.
pub(crate) fn scales_at(tasks: &TaskList, point: u64) -> Result<Option<PairScales>, ParamError> {
    let job = tasks.job();
    let Some(gear) = &job.gear else { return Ok(None) };
    if !job.sweep.axes.iter().any(|a| a.is_gear()) {
        return Ok(Some(gear.scales));
    }
    let mut pair = gear.input.clone();
    for (a, v) in job.sweep.axes.iter().zip(tasks.point_values(point)).filter(|(a, _)| a.is_gear()) {
        pair = set_gear(&pair, &a.path, v)?;
    }
    Ok(Some(pair.map()?.scales))
}

/// A task's physical cells: null for a failed run but the point's, each group null where it
/// was not measured.
pub(crate) fn cells(scales: &PairScales, m: &Mapped) -> PhysicalCells {
    let point = Some([
        Some(scales.application_factor),
        scales.iso.map(|i| i.kv),
        Some(scales.resonance_ratio_n),
        Some(scales.mesh_frequency_hz),
    ]);
    if m.status != TrajectoryStatus::Ok {
        return PhysicalCells { point, ..PhysicalCells::default() };
    }
    let x =
        m.response.map(|r| DisplacementStats { mean: r.x_mean, rms: r.x_rms, min: r.x_min, max: r.x_max });
    // Each half converts on its own: a stretch with a response but no force (or the reverse)
    // keeps what it has.
    let none = ForceStats { mean: f64::NAN, max: f64::NAN };
    let blank = DisplacementStats { mean: f64::NAN, rms: f64::NAN, min: f64::NAN, max: f64::NAN };
    let p = scales.physical(x.as_ref().unwrap_or(&blank), m.mesh_force.as_ref().unwrap_or(&none));
    let vibration = match &m.signals {
        Some(Ok(s)) => {
            let i = &s.indicators;
            let rms = scales.acceleration_m_s2(i.vib_rms);
            Some([Some(rms), i.vib_crest_factor.map(|c| c * rms)])
        }
        _ => None,
    };
    PhysicalCells {
        dte: x.map(|_| [p.dte_mean_um, p.dte_rms_um, p.dte_pp_um, p.dte_ac_rms_um]),
        force: m.mesh_force.map(|_| {
            [p.mesh_force_mean_n, p.mesh_force_max_n, p.mesh_force_peak_factor, p.mesh_force_peak_over_ka]
        }),
        point,
        vibration,
    }
}
