//! `gearbif check`: validate a job of either kind. A sweep: count its tasks and estimate its
//! cost. A continuation: everything `gearbif continue` checks before it walks a branch (the
//! start orbit included), and what it will continue, from where, over which range, how.

use crate::cli::CheckArgs;
use crate::failure::Failure;
use crate::run::failure;
use gearbif_continuation::{ContinuationJob, Start};
use gearbif_job::{GearRecord, JobKind};
use gearbif_sweep::{Job, TaskList, default_out_dir, estimate};

pub fn run(args: &CheckArgs) -> Result<(), Failure> {
    let text = gearbif_job::read_text(&args.job).map_err(|e| failure(e.into()))?;
    match JobKind::of(&text) {
        JobKind::Sweep => sweep(args, Job::parse(&text, &args.job).map_err(|e| failure(e.into()))?),
        JobKind::Continuation => continuation(
            args,
            ContinuationJob::parse(&text, &args.job).map_err(|e| crate::continuation::failure(e.into()))?,
        ),
    }
}

fn continuation(args: &CheckArgs, job: ContinuationJob) -> Result<(), Failure> {
    let preview = gearbif_continuation::check(&job).map_err(crate::continuation::failure)?;
    let c = &job.continuation;
    let param = &c.parameter;
    let p = &preview.start;
    println!(
        "{}: continuation job '{}' is valid (fingerprint {})",
        args.job.display(),
        job.name,
        job.fingerprint()
    );
    if let Some(g) = &job.gear {
        print_gear(g, None);
    }
    println!(
        "continues: the periodic orbits of the strobe map across {param} over [{}, {}], both ways from {param} = {}",
        c.range[0], c.range[1], p.lambda
    );
    let from = match &c.start {
        Start::Settle { x0, v0 } => {
            format!("settled from (x0, v0) = ({x0}, {v0}) over run.transient = {} periods", job.run.transient)
        }
        Start::Orbit { orbit, period } => {
            format!("the given orbit point ({}, {}) of period {period}", orbit[0][0], orbit[0][1])
        }
    };
    let mu: Vec<String> = p
        .multipliers
        .iter()
        .map(|&(re, im)| if im == 0.0 { format!("{re:.6}") } else { format!("{re:.6}{im:+.6}i") })
        .collect();
    println!(
        "start: {from}: a period-{} orbit through (x, v) = ({:.10}, {:.10}), multipliers {}, {} (Newton: {} iterations, residual {:.1e}; |det M - exp(-(2ζ/ω)·2πp)| = {:.1e})",
        p.period,
        p.y[0],
        p.y[1],
        mu.join(", "),
        if p.stable() { "stable" } else { "unstable" },
        p.newton_iterations,
        p.residual,
        preview.det_error
    );
    println!(
        "gear: repeats every {} forcing period{}; orbit periods are multiples of it",
        preview.base_period,
        if preview.base_period == 1 { "" } else { "s" }
    );
    // The reader has resolved the method (the exact one by default wherever ζ > 0 over the
    // range), and every map, monodromy matrix and survey of the run uses it.
    let integration = match job.integrator.method {
        gearbif_model::Method::Exact => {
            "the exact method (integrator.method = \"exact\": closed-form pieces between stiffness switches and backlash edges)".to_string()
        }
        gearbif_model::Method::Dopri5 => format!(
            "Dormand–Prince 5(4) (integrator.method = \"dopri5\") at rtol {:e}, atol {:e}",
            job.integrator.rtol, job.integrator.atol
        ),
    };
    println!(
        "method: pseudo-arclength continuation, Newton corrector with the monodromy matrix; maps integrated by {integration}, escape |x|, |v| > {:e}",
        job.integrator.escape
    );
    println!(
        "steps: first step {} in [min_step {:e}, max_step {}], at most {} points per direction of a branch",
        c.step, c.min_step, c.max_step, c.max_points
    );
    let switching = if c.switch {
        format!(
            "at period doublings, the doubled branch too (periods up to max_period {}, at most {} branches)",
            c.max_period, c.max_branches
        )
    } else {
        "off (switch = false): only the first branch".to_string()
    };
    println!("switching: {switching}");
    if let Some(k) = &c.curves {
        println!(
            "curves: every {} found continued in ({param}, {}) over {} ∈ [{}, {}], both ways, with the codimension-two points on them",
            k.kinds.join(", "),
            k.parameter,
            k.parameter,
            k.range[0],
            k.range[1]
        );
    }
    println!("output: {}/", crate::continuation::default_out_dir(&job).display());
    Ok(())
}

fn sweep(args: &CheckArgs, job: Job) -> Result<(), Failure> {
    let tasks = TaskList::new(&job);
    let e = estimate(&job).map_err(failure)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());

    println!("{}: job '{}' is valid (fingerprint {})", args.job.display(), job.name, job.fingerprint());
    if let Some(g) = &job.gear {
        let gear_axes: Vec<String> = job
            .sweep
            .axes
            .iter()
            .filter(|a| a.is_gear())
            .map(|a| format!("{} = {}", a.path, a.spec.value(0)))
            .collect();
        print_gear(g, (!gear_axes.is_empty()).then(|| gear_axes.join(", ")));
    }
    let mut factors: Vec<String> =
        job.sweep.axes.iter().map(|a| format!("{} ({})", a.spec.len(), a.path)).collect();
    factors.push(format!("{} (initial)", e.initial));
    factors.push(format!("{} (realizations)", e.realizations));
    if let Some(c) = tasks.chains().filter(|c| c.directions() == 2) {
        factors.push(format!("{} (directions)", c.directions()));
    }
    println!("tasks: {} = {}", e.tasks, factors.join(" × "));
    if let Some(c) = tasks.chains() {
        println!(
            "chains: {} of {} tasks along {} ({}), each task from the previous one's final state; {} start{} of {} tasks run one after the other",
            c.groups * c.directions(),
            c.len,
            job.sweep.axes[c.axis].path,
            c.direction.as_str(),
            c.groups,
            if c.groups == 1 { "" } else { "s" },
            c.group_len()
        );
    }
    println!("chunks: {} of up to {} tasks", e.chunks, tasks.chunk_size());
    println!(
        "periods to integrate: {} per task at most (transient {} + the longer of record {} and label_periods {}), {:.4e} trajectory-periods in all",
        e.periods_per_task,
        job.run.transient,
        job.run.record,
        job.analysis.label_periods,
        e.trajectory_periods
    );
    println!("strobe rows: {:.0}", e.strobe_rows);
    let c = &e.calibration;
    println!(
        "calibration: tasks {:?}, {:.0} periods in {:.3} s: {:.3e} s per trajectory-period",
        c.tasks, c.periods, c.seconds, c.seconds_per_period
    );
    println!(
        "estimate: {:.1} core-seconds ({:.1} s on {cores} cores)",
        e.core_seconds,
        e.core_seconds / cores as f64
    );
    println!("output: {}/", default_out_dir(&job).display());
    let figures: Vec<&str> = job.plot.figures.iter().map(|f| f.name()).collect();
    println!("figures: {}", if figures.is_empty() { "none".to_string() } else { figures.join(", ") });
    if e.realizations > 1
        && !job.model.stiffness.is_noisy()
        && job.sweep.axes.iter().all(|a| !a.path.contains("sigma"))
    {
        println!(
            "note: the model has no noise, so its {} realizations repeat the same trajectory",
            e.realizations
        );
    }
    let a = &job.analysis;
    println!(
        "analysis: {} labelled periods after the transient, windows of {}, Lyapunov spectrum {}, early stopping {}",
        a.label_periods,
        a.window,
        if a.lyapunov { "on" } else { "off" },
        if a.early_stop { "on" } else { "off" }
    );
    if let Some(s) = job.spectrum() {
        println!(
            "spectra: on, {} samples per period, lines to order {}, tasks gain vib_rms, vib_crest_factor, vib_kurtosis, fm0, fm4; spectra.parquet",
            s.spectrum_samples, s.spectrum_max_order
        );
    }
    Ok(())
}

/// The `[gear]` pair's mapping: its frequencies and scales, and the nondimensional model it
/// maps to, every number in full (shortest round-trip) precision, so that a `[model]` job with
/// them is the same job bit for bit. `at` names the first values of the `gear.*` axes the
/// base point takes (each sweep point is mapped again).
fn print_gear(g: &GearRecord, at: Option<String>) {
    let (s, m) = (&g.scales, &g.mapped);
    let teeth = |t: Option<u32>| t.map_or("?".to_string(), |t| t.to_string());
    let at = at.map_or(String::new(), |a| format!(" (at {a}; each sweep point maps its own)"));
    println!(
        "gear: a {}/{}-tooth pair at {} rpm{at}: mesh frequency {} Hz, wheel {} rpm",
        teeth(g.input.pinion_teeth),
        teeth(g.input.wheel_teeth),
        s.pinion_speed_rpm,
        s.mesh_frequency_hz,
        s.wheel_speed_rpm
    );
    println!(
        "gear scales: ω_n = {} rad/s (f_n = {} Hz), resonance speed n_res = {} rpm, equivalent mass {} kg, static load F0 = {} N, length scale b_c = {} µm, k_max = {} N/m (mean {} N/m), time scale {} s, acceleration scale {} m/s²",
        s.natural_frequency_hz * std::f64::consts::TAU,
        s.natural_frequency_hz,
        s.resonance_speed_rpm,
        s.equivalent_mass_kg,
        s.static_load_n,
        s.length_scale_um,
        s.stiffness_scale_n_per_m,
        s.mean_stiffness_n_per_m,
        s.time_scale_s,
        s.acceleration_scale_m_s2
    );
    println!(
        "gear maps to: omega = {}, zeta = {}, eta = {}, b0 = {}, b1 = {}, stiffness.k_max = 1, stiffness.k_min = {}, stiffness.duty = {}, stiffness.period = 2π, stiffness.wheel_teeth = {}",
        m.omega, m.zeta, m.eta, m.b0, m.b1, m.k_min, m.duty, m.wheel_teeth
    );
    let kv = s.iso.map_or("K_v (Method B) needs gear.face_width_mm".to_string(), |i| {
        format!(
            "K_v (Method B) = {} (c' = {} and c_γα = {} N/(mm·µm), m_red = {} kg/mm, F_t/b = {} N/mm, N_S = {}, B_p = {}, B_f = {}, B_k = {})",
            i.kv,
            i.single_stiffness_n_per_mm_um,
            i.mean_stiffness_n_per_mm_um,
            i.reduced_mass_kg_per_mm,
            i.line_load_n_per_mm,
            i.n_s,
            i.b_p,
            i.b_f,
            i.b_k
        )
    });
    println!(
        "gear ISO 6336-1: n_E1 = {} rpm on the mean mesh stiffness (n_res = {} rpm is on k_max), N = n1/n_E1 = {}, K_A = {} (1 + F1/F0), {kv}",
        s.resonance_speed_n_e1_rpm, s.resonance_speed_k_max_rpm, s.resonance_ratio_n, s.application_factor
    );
    for w in g.input.warnings() {
        println!("warning: {w}");
    }
}
