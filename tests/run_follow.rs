//! Quasi-static sweeps (`[sweep] follow`, SPEC §8) through the real binary: each task of a chain
//! starts exactly where the one before it ended, on the same clock; the tables are the same
//! bytes on 1 and 2 threads, from 3 merged shards and after a SIGKILL and `--resume`.

mod run_support;
use run_support::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

const JOB: &str = "follow-small.toml";
/// 6 starts × (4 up + 4 down).
const TASKS: u64 = 48;
const GROUP: u64 = 8;
const TRANSIENT: u64 = 60;
const RECORD: u64 = 60;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn run(out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["run", &job(JOB), "--out", s(out), "--quiet", "--no-plots"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    args.extend(extra.iter().map(|a| a.to_string()));
    let args: Vec<&str> = args.iter().map(|a| a.as_str()).collect();
    ok(&gearbif(&args))
}

/// Every table of a finished run, hysteresis.parquet included, as bytes.
fn all_tables(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut t = tables_bytes(dir);
    t.push(("hysteresis.parquet".into(), std::fs::read(dir.join("hysteresis.parquet")).unwrap()));
    t
}

/// A strobe row `(n, τ, x, v)`, `x` and `v` by their bits.
type StrobeRow = (u64, f64, Cell, Cell);

/// The last recorded strobe point and the first `τ` of every task.
fn strobe_ends(dir: &Path) -> BTreeMap<u64, (StrobeRow, f64)> {
    let strobe = table(&strobe_parts(dir));
    let (id, n, tau, x, v) =
        (strobe.col("task_id"), strobe.col("n"), strobe.col("tau"), strobe.col("x"), strobe.col("v"));
    let mut out: BTreeMap<u64, (StrobeRow, f64)> = BTreeMap::new();
    for r in &strobe.rows {
        let last = (r[n].u64(), r[tau].f64(), r[x].clone(), r[v].clone());
        out.entry(r[id].u64()).and_modify(|e| e.0 = last.clone()).or_insert((last, r[tau].f64()));
    }
    out
}

#[test]
fn each_task_of_a_chain_starts_at_the_final_state_and_time_of_the_one_before() {
    let dir = scratch("follow-chain");
    let out = dir.join("one");
    run(&out, &["--threads", "1"]);
    let tasks = table(&[out.join("tasks.parquet")]);
    assert_eq!(tasks.rows.len() as u64, TASKS);
    let ends = strobe_ends(&out);
    let c = |name: &str| tasks.column(name);
    let (x0, v0, xs, vs) = (c("x0"), c("v0"), c("x_start"), c("v_start"));
    let (dir_col, chain, step, seed, b1) = (c("direction"), c("chain"), c("step"), c("seed"), c("model.b1"));
    for id in 0..TASKS {
        let i = id as usize;
        let (group, within) = (id / GROUP, id % GROUP);
        // Up B1 = 3.5 … 4.5, then down from where the up chain ended.
        let up = within < GROUP / 2;
        assert_eq!(dir_col[i].str(), if up { "up" } else { "down" });
        assert_eq!(chain[i].u64(), group * 2 + !up as u64);
        assert_eq!(step[i].u64(), within % 4);
        let k = if up { within } else { 7 - within };
        assert_eq!(b1[i].f64(), [3.5, 3.5 + 1.0 / 3.0, 3.5 + 2.0 / 3.0, 4.5][k as usize]);
        // One seed per start: its noise realization runs on through its up and down chains.
        assert_eq!(seed[i], seed[(group * GROUP) as usize]);
        if within == 0 {
            assert_eq!(
                (&xs[i], &vs[i]),
                (&x0[i], &v0[i]),
                "a start's first task starts at its initial condition"
            );
            if group > 0 {
                assert_ne!(seed[i], seed[i - 1]);
            }
            continue;
        }
        // The bits of the last state of task id − 1 (its last strobe point is its final state,
        // since it records every labelled period) are the bits task id starts from.
        let ((n_prev, tau_prev, x_prev, v_prev), _) = &ends[&(id - 1)];
        assert_eq!(*n_prev, TRANSIENT + RECORD);
        assert_eq!((&xs[i], &vs[i]), (x_prev, v_prev), "task {id} starts where task {} ended", id - 1);
        // Its clock runs on: its first recorded strobe point is transient + 1 periods later.
        let (_, tau_first) = ends[&id];
        let gap = tau_first - tau_prev;
        let want = (TRANSIENT + 1) as f64 * std::f64::consts::TAU;
        assert!((gap - want).abs() < 1e-6 * tau_first, "task {id}: τ runs on by {gap}, not {want}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Starts a run and kills it with SIGKILL once `chunks` chunks are done; whether it was killed.
fn run_and_kill(out: &Path, chunks: usize) -> bool {
    let mut child = bin()
        .args(["run", &job(JOB), "--out", s(out), "--quiet", "--no-plots"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let done = || {
        std::fs::read_dir(out.join("chunks"))
            .map(|rd| {
                rd.filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("tasks-")).count()
            })
            .unwrap_or(0)
    };
    let deadline = Instant::now() + Duration::from_secs(300);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "the run failed on its own: {status:?}");
            return false;
        }
        if done() >= chunks {
            child.kill().unwrap();
            child.wait().unwrap();
            return true;
        }
        assert!(Instant::now() < deadline, "the run took too long");
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn threads_shards_and_resume_give_the_same_bytes() {
    let dir = scratch("follow-same");
    let one = dir.join("one");
    run(&one, &["--threads", "1"]);
    let reference = all_tables(&one);
    assert_eq!(reference.len(), 3 + 6 + 1, "tasks, attractors, windows, 6 strobe parts, hysteresis");

    let two = dir.join("two");
    run(&two, &["--threads", "2"]);
    assert_eq!(all_tables(&two), reference, "1 and 2 threads differ");

    // Three shards, one after the other into one directory, then merged: 2 starts each.
    let sharded = dir.join("sharded");
    for i in 0..3 {
        run(&sharded, &["--shard", &format!("{i}/3")]);
    }
    ok(&gearbif(&["merge", s(&sharded), "--no-plots"]));
    assert_eq!(all_tables(&sharded), reference, "merged shards differ from one run");

    // Killed after two chunks (two starts), resumed.
    let killed = dir.join("killed");
    let mut was_killed = false;
    for attempt in 0..5 {
        let _ = std::fs::remove_dir_all(&killed);
        if run_and_kill(&killed, 2) {
            was_killed = true;
            break;
        }
        eprintln!("attempt {attempt}: the run ended before it was killed");
    }
    assert!(was_killed, "the run always finished before it could be killed");
    assert!(!killed.join("tasks.parquet").exists(), "killed before the end");
    run(&killed, &["--resume"]);
    assert_eq!(all_tables(&killed), reference, "a killed and resumed run differs");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `(attractor_id, kind, born, dies)` of each row of `attractors.parquet`.
fn attractor_rows(dir: &Path) -> Vec<(u32, String, bool, bool)> {
    use arrow_array::{Array, BooleanArray, StringArray, UInt32Array};
    let (batches, _) = read(&dir.join("attractors.parquet"));
    let mut out = Vec::new();
    for b in batches {
        let col = |n: &str| b.column_by_name(n).unwrap().clone();
        let (id, kind, born, dies) = (col("attractor_id"), col("kind"), col("born"), col("dies"));
        let id = id.as_any().downcast_ref::<UInt32Array>().unwrap();
        let kind = kind.as_any().downcast_ref::<StringArray>().unwrap();
        let born = born.as_any().downcast_ref::<BooleanArray>().unwrap();
        let dies = dies.as_any().downcast_ref::<BooleanArray>().unwrap();
        for i in 0..b.num_rows() {
            out.push((id.value(i), kind.value(i).to_string(), born.value(i), dies.value(i)));
        }
    }
    out
}

/// A scratch job file from `text`.
fn job_file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

const ANALYSIS: &str = "[analysis]\nlyapunov = true\nlabel_periods = 200\nwindow = 100\n";

/// A row of hysteresis.parquet: from, to, then each side's attractor id, label and period.
type HysteresisSides = (f64, f64, u64, String, Cell, u64, String, Cell);

/// The ideal gear at ω = 1.5 with B1 from 3 to 6 and back, from [−9, −1]. Going up, the gear
/// stays on the chaotic attractor until it dies past B1 = 5 and the gear falls onto the
/// period-3 orbit of Fig. 4; going down, it stays on that orbit down to B1 = 4, jumps at its
/// fold (B1 = 3.705) onto a second period-3 orbit (stable on [3.2625, 3.889]) and falls back onto
/// chaos at 3. So the chaotic attractor coexists with the Fig. 4 orbit on [4, 5] (the paper's
/// B1 = 4 included) and with the second orbit at 3.5: the full set of rows is exactly those two,
/// each side with its label and period, the two orbits with two ids.
#[test]
fn where_two_attractors_coexist_up_and_down_differ_and_hysteresis_holds_the_interval() {
    let dir = scratch("follow-hysteresis");
    let text = format!(
        "name = \"hy\"\n[run]\ntransient = 200\nrecord = 0\n[sweep]\n\"model.b1\" = {{ linspace = [3.0, 6.0, 7] }}\ninitial = {{ list = [[-9.0, -1.0]] }}\nfollow = \"model.b1\"\n{ANALYSIS}"
    );
    let file = job_file(&dir, "hy", &text);
    let out = dir.join("out");
    ok(&gearbif(&["run", s(&file), "--out", s(&out), "--quiet", "--no-plots"]));
    let tasks = table(&[out.join("tasks.parquet")]);
    let row_of = |b1: f64, direction: &str| {
        (0..tasks.rows.len())
            .find(|&i| {
                tasks.column("model.b1")[i].f64() == b1 && tasks.column("direction")[i].str() == direction
            })
            .unwrap()
    };
    let at = |b1: f64, direction: &str| {
        let r = &tasks.rows[row_of(b1, direction)];
        (
            r[tasks.col("label")].str().to_string(),
            r[tasks.col("period")].clone(),
            r[tasks.col("attractor_id")].u64(),
        )
    };
    let (up, down) = (at(4.0, "up"), at(4.0, "down"));
    assert_eq!((up.0.as_str(), &up.1), ("chaotic", &Cell::Null), "up at B1 = 4: {up:?}");
    assert_eq!((down.0.as_str(), &down.1), ("periodic", &Cell::U32(3)), "down at B1 = 4: {down:?}");
    let second = at(3.5, "down");
    assert_eq!(second.1, Cell::U32(3));
    assert_ne!(second.2, down.2, "the second period-3 orbit is another attractor");
    let h = table(&[out.join("hysteresis.parquet")]);
    let rows: Vec<HysteresisSides> = h
        .rows
        .iter()
        .map(|r| {
            (
                r[h.col("from")].f64(),
                r[h.col("to")].f64(),
                r[h.col("up_attractor_id")].u64(),
                r[h.col("up_label")].str().to_string(),
                r[h.col("up_period")].clone(),
                r[h.col("down_attractor_id")].u64(),
                r[h.col("down_label")].str().to_string(),
                r[h.col("down_period")].clone(),
            )
        })
        .collect();
    let chaotic = |from, to, down_id| {
        (from, to, up.2, "chaotic".to_string(), Cell::Null, down_id, "periodic".to_string(), Cell::U32(3))
    };
    assert_eq!(rows, [chaotic(3.5, 3.5, second.2), chaotic(4.0, 5.0, down.2)], "{h:?}");
    assert!(h.rows.iter().all(|r| r[h.col("path")].str() == "model.b1"));
    // Each row's ends confirmed by a run 10× the transient from each side's start: the periodic
    // side repeats with its period, the chaotic side repeats with none.
    let start = |b1: f64, direction: &str| {
        let i = row_of(b1, direction);
        (tasks.column("x_start")[i].f64(), tasks.column("v_start")[i].f64())
    };
    for b1 in [3.5, 4.0, 5.0] {
        for (direction, want) in [("up", None), ("down", Some(3))] {
            let (x, v) = start(b1, direction);
            let f = dir.join(format!("long-{b1}-{direction}.parquet"));
            let (b1s, xs, vs) = (format!("b1={b1}"), x.to_string(), v.to_string());
            ok(&gearbif(&[
                "trace",
                "--set",
                &b1s,
                "--x0",
                &xs,
                "--v0",
                &vs,
                "--transient",
                "2000",
                "--periods",
                "200",
                "--out",
                s(&f),
            ]));
            let t = table(&[f]);
            let pts: Vec<[f64; 2]> =
                t.rows.iter().map(|r| [r[t.col("x")].f64(), r[t.col("v")].f64()]).collect();
            let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs().max((a[1] - b[1]).abs());
            let period = (1..=64).find(|&p| (0..pts.len() - p).all(|i| d(pts[i], pts[i + p]) < 1e-6));
            assert_eq!(period, want, "B1 = {b1}, {direction}: the long run's period");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A heavily damped gear (ζ = 0.3) under weak forcing has one attractor, the period-1
/// response: from three starts, up and down, every task is on one attractor id and there is
/// no hysteresis.
#[test]
fn where_one_attractor_exists_up_and_down_agree() {
    let dir = scratch("follow-unique");
    let text = format!(
        "name = \"uniq\"\n[model]\nzeta = 0.3\n[run]\ntransient = 200\nrecord = 0\n[sweep]\n\"model.b1\" = {{ linspace = [0.5, 1.5, 3] }}\ninitial = {{ list = [[-9.0, 1.0], [-9.0, -1.0], [2.0, 0.5]] }}\nfollow = \"model.b1\"\n{ANALYSIS}"
    );
    let file = job_file(&dir, "uniq", &text);
    let out = dir.join("out");
    ok(&gearbif(&["run", s(&file), "--out", s(&out), "--quiet", "--no-plots"]));
    let tasks = table(&[out.join("tasks.parquet")]);
    let ids: Vec<Cell> = tasks.column("attractor_id");
    assert_eq!(ids.len(), 18);
    assert!(ids.iter().all(|i| *i == Cell::U32(0)), "{ids:?}");
    assert!(tasks.column("period").iter().all(|p| *p == Cell::U32(1)));
    assert!(table(&[out.join("hysteresis.parquet")]).rows.is_empty());
    // One attractor, matched along B1: a row per point, none born, none dying.
    let a = attractor_rows(&out);
    assert_eq!(a, vec![(0, "attractor".to_string(), false, false); 3]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Amplitude noise σ_k = 0.01 … 0.05 shakes the ideal gear's period-3 orbit (from [−9, 1]) into
/// a small cloud around its three points: it contracts (λ_max < 0) but does not repeat, so the
/// labeller leaves it unresolved. Issue #19: such a run founds no attractor and takes no id (it
/// used to found one and carry the orbit's id along σ_k); its windows say where it is (regular,
/// on the ideal gear's orbit: regular fraction 1). At σ_k = 0 the orbit is periodic with its id.
#[test]
fn a_noisy_cloud_around_the_period_3_orbit_founds_no_attractor() {
    let dir = scratch("follow-sigma-k");
    let text = "name = \"sk\"\nseed = 1\n[run]\ntransient = 300\nrecord = 0\n[sweep]\n\"model.stiffness.sigma_k\" = { linspace = [0.0, 0.05, 6] }\ninitial = { list = [[-9.0, 1.0]] }\n".to_string() + ANALYSIS;
    let file = job_file(&dir, "sk", &text);
    let out = dir.join("sk");
    ok(&gearbif(&["run", s(&file), "--out", s(&out), "--quiet", "--no-plots"]));
    let tasks = table(&[out.join("tasks.parquet")]);
    let (label, period, id, reason, regular) = (
        tasks.column("label"),
        tasks.column("period"),
        tasks.column("attractor_id"),
        tasks.column("label_reason"),
        tasks.column("regular_fraction"),
    );
    assert_eq!((label[0].str(), &period[0]), ("periodic", &Cell::U32(3)), "σ_k = 0: the period-3 orbit");
    assert_ne!(id[0], Cell::Null);
    for i in 1..6 {
        assert_eq!(label[i].str(), "unresolved", "σ_k = {}: {:?}", i as f64 * 0.01, tasks.rows[i]);
        assert_eq!(id[i], Cell::Null, "an unresolved cloud takes no id");
        assert_ne!(reason[i], Cell::Null);
        assert_eq!(regular[i].f64(), 1.0, "its windows are regular");
    }
    // The catalogue: the one orbit at σ_k = 0, and no attractor founded by the clouds.
    let attractors: Vec<_> = attractor_rows(&out).into_iter().filter(|a| a.1 == "attractor").collect();
    assert_eq!(attractors.len(), 1, "{attractors:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue #19, item 4: the handover took the final state, at transient + max(record,
/// label_periods), so raising `record` changed the start of nearly every task. It is the state at
/// transient + label_periods now: `record` = 30 and 90 (around label_periods = 60) and
/// `early_stop` on and off give the same `x_start`, `v_start` for every task, bit for bit.
#[test]
fn the_handover_does_not_depend_on_record_or_early_stop() {
    let dir = scratch("follow-handover");
    let text = |record: u64, early: bool| {
        format!(
            "name = \"ho\"\n[run]\ntransient = 40\nrecord = {record}\n[sweep]\n\"model.b1\" = {{ linspace = [3.6, 4.2, 4] }}\ninitial = {{ list = [[-9.0, 1.0], [-9.0, -1.0]] }}\nfollow = \"model.b1\"\n[analysis]\nlyapunov = true\nlabel_periods = 60\nwindow = 30\nearly_stop = {early}\n"
        )
    };
    let starts = |name: &str, record: u64, early: bool| {
        let file = job_file(&dir, name, &text(record, early));
        let out = dir.join(name);
        ok(&gearbif(&["run", s(&file), "--out", s(&out), "--quiet", "--no-plots"]));
        let t = table(&[out.join("tasks.parquet")]);
        (t.column("x_start"), t.column("v_start"), t.column("label"))
    };
    let reference = starts("r30", 30, false);
    assert_eq!(reference.0.len(), 16);
    assert_eq!(starts("r90", 90, false), reference, "record changed the chain");
    assert_eq!(starts("r30-stop", 30, true), reference, "early stopping changed the chain");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue #19, item 5: `clamped` grew along a chain (32, 63, 88, …) because a continued noisy
/// stream was regenerated from cycle 0 and the skipped cycles' clamps were counted. A chained
/// task's `clamped` is that of its own span of the realization: counted here from the stiffness
/// stream alone (pieces of zero stiffness, clamped amplitudes, starting in the task's span of the
/// clock: its start after `step · (transient + label_periods)` periods of the start, its
/// `transient + max(record, label_periods)` periods).
#[test]
fn a_chained_tasks_clamps_are_those_of_its_own_span() {
    use gearbif_model::{StiffnessParams, StiffnessStream};
    let dir = scratch("follow-clamps");
    let (transient, record, label) = (30u64, 20u64, 40u64);
    let text = format!(
        "name = \"cl\"\nseed = 3\n[model.stiffness]\nsigma_k = 0.6\n[run]\ntransient = {transient}\nrecord = {record}\n[sweep]\n\"model.b1\" = {{ linspace = [3.8, 4.2, 3] }}\ninitial = {{ list = [[-9.0, 1.0]] }}\nfollow = \"model.b1\"\n[analysis]\nlabel_periods = {label}\nwindow = 20\n"
    );
    let file = job_file(&dir, "cl", &text);
    let out = dir.join("out");
    ok(&gearbif(&["run", s(&file), "--out", s(&out), "--quiet", "--no-plots"]));
    let tasks = table(&[out.join("tasks.parquet")]);
    let (seed, clamped) = (tasks.column("seed"), tasks.column("clamped"));
    let stiffness = StiffnessParams { sigma_k: 0.6, ..StiffnessParams::default() };
    let tau = |n: u64| n as f64 * std::f64::consts::TAU;
    let span = transient + record.max(label);
    let pieces =
        StiffnessStream::pieces_until(&stiffness, seed[0].u64(), tau(6 * (transient + label) + span));
    let mut counts = Vec::new();
    for (k, c) in clamped.iter().enumerate() {
        let t0 = tau(k as u64 * (transient + label));
        let want = pieces.iter().filter(|p| p.k == 0.0 && p.start >= t0 && p.start < t0 + tau(span)).count();
        assert_eq!(c.u64() as usize, want, "task {k}: its own clamps");
        counts.push(want);
    }
    assert_eq!(counts.len(), 6);
    assert!(counts.iter().sum::<usize>() > 6, "the noise clamps: {counts:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue #32: the mapper keeps the first 4096 strobe points of a transient, and a chain's
/// handover and its continuity must not depend on that. With a transient of 4200 periods each
/// task of a noisy chain starts, bit for bit, from the state at `transient + label_periods` of
/// the task before it, integrated here by hand through the library from that task's own start on
/// the realization's clock (its seed, `step · (transient + label_periods)` periods in), with the
/// tangent orthonormalized at every strobe point as the mapper does.
#[test]
fn a_chain_hands_over_exactly_after_a_transient_longer_than_the_kept_head() {
    use gearbif_model::{Integrator, ModelParams, RunSpec, StiffnessParams, simulate_landed_from};
    use std::ops::ControlFlow;
    let dir = scratch("follow-long-transient");
    let (transient, label) = (4200u64, 40u64);
    let b1 = [3.9, 4.0, 4.1];
    let text = format!(
        "name = \"lt\"\nseed = 11\n[model.stiffness]\nsigma_k = 0.05\n[integrator]\nmethod = \"exact\"\n[run]\ntransient = {transient}\nrecord = 4\n[sweep]\n\"model.b1\" = {{ list = [{}, {}, {}] }}\ninitial = {{ list = [[-9.0, 1.0]] }}\nfollow = \"model.b1\"\ndirection = \"up\"\n[analysis]\nlyapunov = true\nlabel_periods = {label}\nwindow = 10\n",
        b1[0], b1[1], b1[2]
    );
    let file = job_file(&dir, "lt", &text);
    let out = dir.join("out");
    ok(&gearbif(&["run", s(&file), "--out", s(&out), "--quiet", "--no-plots"]));
    let tasks = table(&[out.join("tasks.parquet")]);
    let c = |name: &str| tasks.column(name);
    let (xs, vs, seed, step) = (c("x_start"), c("v_start"), c("seed"), c("step"));
    assert_eq!(xs.len(), 3);
    assert_eq!((xs[0].f64(), vs[0].f64()), (-9.0, 1.0));
    for k in 1..3 {
        assert_eq!(step[k].u64(), k as u64);
        let params = ModelParams {
            b1: b1[k - 1],
            stiffness: StiffnessParams { sigma_k: 0.05, ..StiffnessParams::default() },
            ..ModelParams::default()
        };
        let spec = RunSpec {
            x0: xs[k - 1].f64(),
            v0: vs[k - 1].f64(),
            transient,
            record: label,
            section_phase: 0.0,
            escape: 1e6,
        };
        let mut handover = None;
        let offset = (k as u64 - 1) * (transient + label);
        let end = simulate_landed_from::<6, _>(
            &params,
            seed[k].u64(),
            offset,
            &spec,
            Integrator::exact(),
            |n, _, y| {
                gearbif_analysis::tangent::orthonormalize(y);
                if n == transient + label {
                    handover = Some([y[0], y[1]]);
                }
                ControlFlow::Continue(())
            },
        );
        assert_eq!(end.status, gearbif_model::TrajectoryStatus::Ok);
        let [x, v] = handover.expect("the run reaches its handover");
        assert_eq!(
            (xs[k].f64().to_bits(), vs[k].f64().to_bits()),
            (x.to_bits(), v.to_bits()),
            "task {k} starts where task {} was after {} periods",
            k - 1,
            transient + label
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
