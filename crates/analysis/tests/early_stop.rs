//! Issue #14, defect 6: early stopping waits for the transient's end, and its certainty is
//! re-checked while the run goes on (for its recorded points), so an early-stopped label agrees
//! with the full run's even after a long chaotic transient. Issue #32: the pilots' chaotic
//! saddle is never stopped on, and a stopped run's label is its own labeller's.
//!
//! At ω = 1.56 the ideal gear's chaotic attractor has just been destroyed (it exists at 1.52):
//! from `[−9, −1]` the trajectory wanders over its remains, a chaotic saddle, for some 330
//! periods before it settles on a periodic orbit. A pilot run with a short transient catalogues
//! the saddle as a chaotic attractor, which is what an early-stopping job then watches for.

use gearbif_analysis::catalogue::Origin;
use gearbif_analysis::{
    Catalogue, EarlyStop, Label, Mapped, MapperSettings, StopReason, Watch, map_trajectory,
};
use gearbif_model::{ModelParams, RunSpec};
use gearbif_ode::Options;

fn model() -> ModelParams {
    ModelParams { omega: 1.66, ..ModelParams::default() }
}

fn map(transient: u64, record: u64, label_periods: u64, early: Option<&Catalogue>) -> Mapped {
    // A start whose chaotic transient lasts past the pilot's 250 periods and ends before 400
    // (the transient's length depends on the last bits of the path: from [−9, 1] itself it
    // ended earlier once the clock kept its phase, issue #31).
    let spec = RunSpec { x0: -9.0, v0: 1.000000006, transient, record, section_phase: 0.0, escape: 1e6 };
    let settings = MapperSettings { lyapunov: true, label_periods, ..MapperSettings::default() };
    let watch = Watch { early_stop: early.map(|c| EarlyStop::new(c, 0)), references: &[] };
    map_trajectory(&model(), 0, &spec, Options::default(), &settings, watch, |_, _, _| {})
}

/// The settled orbit (id 0) and the saddle, as a pilot with no transient sees it (id 1).
fn pilot() -> Catalogue {
    let mut c = Catalogue::new(Default::default());
    let settled = map(600, 0, 300, None);
    assert_eq!(settled.label, Label::Periodic, "{:?} {:?}", settled.reason, settled.lyapunov);
    c.assign(0, &settled.features, Origin::default());
    let saddle = map(0, 0, 250, None);
    assert_eq!(saddle.label, Label::Chaotic, "the transient looks chaotic over its first 250 periods");
    c.assign(0, &saddle.features, Origin::default());
    assert_eq!(c.attractors.len(), 2);
    c
}

#[test]
fn an_early_stopped_label_agrees_with_the_full_run_after_a_long_chaotic_transient() {
    let catalogue = pilot();
    let orbit = (Label::Periodic, catalogue.attractors[0].period);

    // record = 0: the decision waits for the transient's end, past the chaotic wandering.
    let full = map(400, 0, 300, None);
    assert_eq!((full.label, full.period), orbit);
    let fast = map(400, 0, 300, Some(&catalogue));
    assert_eq!(fast.stopped, Some((0, StopReason::OnOrbit)), "not the saddle's cells");
    assert_eq!((fast.label, fast.period), orbit);
    assert!(fast.periods < 400 + 300, "it did stop early: {} periods", fast.periods);

    // A short transient and record > 0: the run may not stop before its 400 recorded points are
    // written, which is its end, so it does not stop, and it is labelled by its own labelled
    // periods, as the full run is: they hold the wandering and the settling, so neither is
    // `periodic` (issue #32; before, the stopped run borrowed the orbit's label).
    let full = map(50, 400, 300, None);
    let fast = map(50, 400, 300, Some(&catalogue));
    assert_eq!(fast.stopped, None);
    assert_eq!((fast.label, fast.period, fast.reason), (full.label, full.period, full.reason));
    assert_ne!(full.label, Label::Periodic);
}
