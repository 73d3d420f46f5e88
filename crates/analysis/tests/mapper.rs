//! The attractor mapper on the ideal gear: the paper's two attractors, a small basin grid with
//! and without early stopping, and windows of a noisy run against the ideal gear's attractors.

use gearbif_analysis::{
    Catalogue, EarlyStop, Label, MapperSettings, MatchSettings, Watch, WindowKind, map_trajectory,
};
use gearbif_model::{ModelParams, RunSpec, StiffnessParams};
use gearbif_ode::Options;

fn spec(x0: f64, v0: f64, transient: u64) -> RunSpec {
    RunSpec { x0, v0, transient, record: 0, section_phase: 0.0, escape: 1e6 }
}

fn settings(lyapunov: bool, label_periods: u64) -> MapperSettings {
    MapperSettings { lyapunov, label_periods, ..MapperSettings::default() }
}

fn catalogue_of_the_two_attractors(p: &ModelParams) -> Catalogue {
    let mut c = Catalogue::new(MatchSettings::default());
    for (x0, v0) in [(-9.0, 1.0), (-9.0, -1.0)] {
        let m = map_trajectory(
            p,
            0,
            &spec(x0, v0, 300),
            Options::default(),
            &settings(true, 600),
            Watch { early_stop: None, references: &[] },
            |_, _, _| {},
        );
        c.assign(0, &m.features, gearbif_analysis::catalogue::Origin::default());
    }
    c
}

#[test]
fn the_two_initial_conditions_find_the_two_attractors() {
    let p = ModelParams::default();
    let c = catalogue_of_the_two_attractors(&p);
    assert_eq!(c.attractors.len(), 2);
    assert_eq!((c.attractors[0].label, c.attractors[0].period), (Label::Periodic, Some(3)));
    assert_eq!(c.attractors[1].label, Label::Chaotic);
    assert!(c.attractors[1].lyapunov_max.unwrap() > 0.03);
}

#[test]
fn switching_the_response_off_leaves_the_label_and_features_alone() {
    // The meter only watches: without it a run (as a job's pilots run) takes the same steps to
    // the same label, exponents and features, and reports no response.
    let p = ModelParams::default();
    for (x0, v0) in [(-9.0, 1.0), (-9.0, -1.0)] {
        let run = |response: bool| {
            let s = MapperSettings { response, ..settings(true, 200) };
            let quiet = Watch { early_stop: None, references: &[] };
            map_trajectory(
                &p,
                0,
                &spec(x0, v0, 100),
                gearbif_model::Integrator::exact(),
                &s,
                quiet,
                |_, _, _| {},
            )
        };
        let (on, off) = (run(true), run(false));
        assert!(on.response.is_some() && off.response.is_none());
        assert_eq!(
            (on.label, on.period, on.lyapunov, on.periods),
            (off.label, off.period, off.lyapunov, off.periods)
        );
        assert_eq!(on.features, off.features);
        assert_eq!(on.end_state, off.end_state);
    }
}

#[test]
fn a_basin_grid_shows_both_attractors_with_and_without_early_stopping() {
    let p = ModelParams::default();
    let pilot = catalogue_of_the_two_attractors(&p);
    let grid: Vec<(f64, f64)> = (0..6)
        .flat_map(|i| (0..5).map(move |j| (-12.0 + 16.0 * i as f64 / 5.0, -4.0 + 8.0 * j as f64 / 4.0)))
        .collect();
    let mut full_ids = Vec::new();
    let mut fast_ids = Vec::new();
    for &(x0, v0) in &grid {
        // Without early stopping: label from the whole record (with exponents: a run that is
        // not periodic is chaotic only by its exponent, never by its cells), then look the
        // features up.
        let m = map_trajectory(
            &p,
            0,
            &spec(x0, v0, 300),
            Options::default(),
            &settings(true, 300),
            Watch { early_stop: None, references: &[] },
            |_, _, _| {},
        );
        full_ids.push(pilot.find(0, &m.features));
        // With early stopping against the catalogue, the same settings: it is labelled by its
        // own labeller, so its features are looked up the same way.
        let es = EarlyStop::new(&pilot, 0);
        let f = map_trajectory(
            &p,
            0,
            &spec(x0, v0, 300),
            Options::default(),
            &settings(true, 300),
            Watch { early_stop: Some(es), references: &[] },
            |_, _, _| {},
        );
        fast_ids.push(pilot.find(0, &f.features));
        assert_eq!((f.label, f.period, f.reason), (m.label, m.period, m.reason), "({x0}, {v0})");
        // What early stopping saves is labelled periods of the runs on an orbit, never the
        // transient; a chaotic run takes its whole labelled window, as the full run does.
        if m.label == Label::Periodic {
            assert!(f.stopped.is_some() && f.periods < 300 + 100, "({x0}, {v0}): {} periods", f.periods);
            assert!(f.periods > 300, "the transient runs in full");
        } else {
            assert_eq!((f.stopped, f.periods), (None, m.periods), "({x0}, {v0})");
        }
    }
    assert!(full_ids.contains(&Some(0)) && full_ids.contains(&Some(1)), "both basins: {full_ids:?}");
    assert_eq!(full_ids, fast_ids, "early stopping finds the same attractor for every cell");
}

#[test]
fn windows_of_a_noisy_run_are_labelled_against_the_ideal_gear() {
    let ideal = ModelParams::default();
    let refs = catalogue_of_the_two_attractors(&ideal);
    let references: Vec<&_> = refs.attractors.iter().collect();
    let noisy = ModelParams {
        stiffness: StiffnessParams { sigma_k: 0.15, ..Default::default() },
        ..Default::default()
    };
    // Which windows of one chaotic path jump is a property of that path, which any change of an
    // integrator's last bits moves: the claims are over a fixed set of 48 realizations (about
    // one in five jumps between the attractors at this noise, so that none of 48 does has a
    // chance of about 1e-4 under such a change), not about one path.
    let runs: Vec<_> = (0..48)
        .map(|realization| {
            map_trajectory(
                &noisy,
                realization,
                &spec(-9.0, -1.0, 100),
                gearbif_model::Integrator::exact(),
                &settings(true, 1000),
                Watch { early_stop: None, references: &references },
                |_, _, _| {},
            )
        })
        .collect();
    let (mut jumping, mut chaotic, mut chaotic_matched, mut regular_matched) = (0, 0, 0, 0);
    for m in &runs {
        assert_eq!(m.windows.len(), 10);
        let kinds: Vec<WindowKind> = m.windows.iter().map(|w| w.kind).collect();
        for w in &m.windows {
            assert_eq!(w.kind == WindowKind::Regular, w.ftle < 0.0, "{w:?}");
            // A window is matched to the reference of its kind or to none (its noisy points may
            // lie off the ideal attractor's cells), never to the other kind's.
            let own = if w.kind == WindowKind::Regular { 0 } else { 1 };
            assert!(w.attractor_id.is_none_or(|id| id == own), "{w:?}");
            if w.kind == WindowKind::Regular {
                regular_matched += usize::from(w.attractor_id == Some(0));
            } else {
                chaotic += 1;
                chaotic_matched += usize::from(w.attractor_id == Some(1));
            }
        }
        // The run's jump summary is that of its windows' kinds.
        let regular = kinds.iter().filter(|&&k| k == WindowKind::Regular).count();
        let changes = kinds.windows(2).filter(|p| p[0] != p[1]).count() as u32;
        let j = m.jumps.unwrap();
        assert_eq!((j.regular_fraction, j.jumps), (Some(regular as f64 / 10.0), changes));
        jumping += usize::from(regular > 0 && regular < 10);
    }
    assert!(jumping > 0, "none of 48 realizations at sigma_k = 0.15 jumps between the attractors");
    // Most chaotic windows lie on the ideal gear's chaotic attractor (447 of 470 when this was
    // written), and regular windows are seen on its orbit.
    assert!(chaotic_matched as f64 >= 0.9 * chaotic as f64, "{chaotic_matched} of {chaotic}");
    assert!(regular_matched > 0);
    // The ideal gear from the regular side: every window regular, on the orbit.
    let r = map_trajectory(
        &ideal,
        0,
        &spec(-9.0, 1.0, 100),
        Options::default(),
        &settings(true, 500),
        Watch { early_stop: None, references: &references },
        |_, _, _| {},
    );
    assert!(
        r.windows.iter().all(|w| w.kind == WindowKind::Regular && w.attractor_id == Some(0)),
        "{:?}",
        r.windows
    );
    assert_eq!(r.jumps.unwrap().regular_fraction, Some(1.0));
}

#[test]
fn two_chaotic_runs_from_different_starts_occupy_the_same_cells() {
    // The overlap that docs/analysis.md quotes: well above the matching threshold of 0.5.
    let p = ModelParams::default();
    let cells = |x0: f64, v0: f64| {
        let m = map_trajectory(
            &p,
            0,
            &spec(x0, v0, 300),
            Options::default(),
            &settings(true, 1000),
            Watch { early_stop: None, references: &[] },
            |_, _, _| {},
        );
        assert_eq!(m.label, Label::Chaotic);
        m.features.cells
    };
    let (a, b) = (cells(-9.0, -1.0), cells(0.0, 0.0));
    let o = gearbif_analysis::features::overlap(&a, &b);
    assert!(o > 0.9, "overlap {o}");
}

/// Issue #32: the mapper keeps the first 4096 strobe points of a transient for
/// `settled_smoothly` (the continuity a chain's links rest on), and read a longer transient as
/// if its labelled periods followed on from them: 104 periods were skipped, so every kept point
/// was compared with the period-3 orbit's point of the wrong phase, and a run that settles onto
/// the orbit smoothly was said not to. The answer is now the whole path's, computed here by hand
/// from every strobe point of the same exact run.
#[test]
fn a_transient_longer_than_the_kept_head_settles_as_the_whole_path_does() {
    use gearbif_analysis::ends::settled_smoothly;
    use gearbif_model::{Integrator, simulate_landed};
    use std::ops::ControlFlow;
    let p = ModelParams::default();
    let quiet = || Watch { early_stop: None, references: &[] };
    let s = settings(true, 60);
    // A start near the period-3 orbit of Fig. 4, found by a first run.
    let first = map_trajectory(&p, 0, &spec(-9.0, 1.0, 300), Integrator::exact(), &s, quiet(), |_, _, _| {});
    assert_eq!((first.label, first.period), (Label::Periodic, Some(3)));
    let q = first.features.orbit[0];
    let (x0, v0, transient) = (q[0] + 0.05, q[1], 4200);
    let m = map_trajectory(&p, 0, &spec(x0, v0, transient), Integrator::exact(), &s, quiet(), |_, _, _| {});
    assert_eq!((m.label, m.period), (Label::Periodic, Some(3)));
    // Every strobe point of the run from its start, by hand.
    let mut path = vec![[x0, v0]];
    let whole = RunSpec { record: 60, ..spec(x0, v0, transient) };
    simulate_landed::<2, _>(&p, 0, &whole, Integrator::exact(), |_, _, y| {
        path.push([y[0], y[1]]);
        ControlFlow::Continue(())
    });
    assert_eq!(path.len() as u64, transient + 61);
    // The mapper's slack (4) and the exact method's period tolerance.
    let tol = s.thresholds.for_tolerance(1e-12, 1e-12).period_tol;
    let want = settled_smoothly(&path, 3, m.lyapunov.unwrap()[0], 4.0, tol);
    assert!(want, "a start 0.05 off the orbit settles smoothly");
    assert_eq!(m.settled_smoothly, Some(want));
}

/// Issue #32: the end of a run that is not periodic is kept for `Catalogue::join_by_end`, which
/// reads its last `stop_periodic` points, and the longer tail only for an unresolved run with a
/// negative exponent (convergence). An unresolved run without exponents kept 256 points (4 KB in
/// every chunk, for every such run), of which 10 were read; it keeps those 10 now, its last
/// labelled points.
#[test]
fn a_run_keeps_only_the_end_that_joining_reads() {
    use gearbif_model::Integrator;
    let p = ModelParams::default();
    let quiet = Watch { early_stop: None, references: &[] };
    let mut recorded = Vec::new();
    let run = RunSpec { record: 200, ..spec(-9.0, -1.0, 100) };
    let m = map_trajectory(&p, 0, &run, Integrator::exact(), &settings(false, 200), quiet, |_, _, q| {
        recorded.push(q)
    });
    assert_eq!(m.label, Label::Unresolved, "chaotic, but without exponents");
    let keep = MatchSettings::default().stop_periodic as usize;
    assert_eq!(m.features.tail, recorded[recorded.len() - keep..]);
    // With exponents the same run is chaotic, and keeps as much.
    let quiet = Watch { early_stop: None, references: &[] };
    let m = map_trajectory(&p, 0, &run, Integrator::exact(), &settings(true, 200), quiet, |_, _, _| {});
    assert_eq!((m.label, m.features.tail.len()), (Label::Chaotic, keep));
}
