//! A trajectory's response features (from the mapper) as the cells of `tasks.parquet`.

use gearbif_analysis::Response;
use gearbif_store::ResponseCells;

pub(crate) fn response_cells(r: &Response) -> ResponseCells<'static> {
    ResponseCells {
        regime: r.regime.as_str(),
        contact_fraction: r.contact_fraction,
        gap_fraction: r.gap_fraction,
        back_fraction: r.back_fraction,
        impacts_drive: r.impacts_drive,
        impacts_back: r.impacts_back,
        x_rms: r.x_rms,
        x_mean: r.x_mean,
        x_min: r.x_min,
        x_max: r.x_max,
    }
}
