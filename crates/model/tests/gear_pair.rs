//! The `[gear]` mapping both ways: a pair's mapped `[model]` keeps its bits through TOML, so a
//! `[gear]` job and the `[model]` job it prints are the same job; a `[model]` taken to a pair
//! and back is the same model (bit for bit where a preimage exists, within 1 ulp otherwise, and
//! exactly for the paper's parameters but ω); the paper's defaults are a plausible high-speed
//! pair.

use gearbif_model::gear_pair::FaultyMember;
use gearbif_model::{GearPair, Integrator, ModelParams, RunSpec, Sample, simulate};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use std::ops::ControlFlow;

/// The scales of a plausible pair: module 3 mm, 20° pressure angle, a 25-tooth pinion and a
/// 50-tooth wheel, 20 mm face width, solid steel discs at the pitch radii
/// (I = ½ ρ π r⁴ b, ρ = 7850 kg/m³), k_max = 5e8 N/m (a mean stiffness of 4e8 N/m, 20 N/(mm·µm)
/// per mm of face, with k_min = k_max/2 and ε = 1.6), 100 N·m on the pinion.
fn plausible_scales() -> GearPair {
    let disc = |r: f64| 0.5 * 7850.0 * std::f64::consts::PI * r.powi(4) * 0.02;
    let base = |z: f64| 0.003 * z / 2.0 * 20f64.to_radians().cos();
    GearPair {
        pinion_teeth: Some(25),
        pinion_inertia_kg_m2: Some(disc(0.0375)),
        wheel_inertia_kg_m2: Some(disc(0.075)),
        pinion_base_radius_m: Some(base(25.0)),
        wheel_base_radius_m: Some(base(50.0)),
        k_max_n_per_m: Some(5e8),
        torque_nm: Some(100.0),
        te_amplitude_um: Some(0.0),
        ..Default::default()
    }
}

trait EquivalentMass {
    fn map_mass(&self) -> f64;
}

impl EquivalentMass for GearPair {
    /// `1 / (r1²/I1 + r2²/I2)` of a pair given by its inertias.
    fn map_mass(&self) -> f64 {
        let (r1, r2) = (self.pinion_base_radius_m.unwrap(), self.wheel_base_radius_m.unwrap());
        1.0 / (r1 * r1 / self.pinion_inertia_kg_m2.unwrap() + r2 * r2 / self.wheel_inertia_kg_m2.unwrap())
    }
}

fn bits(p: &ModelParams) -> Vec<u64> {
    let s = &p.stiffness;
    [p.omega, p.zeta, p.b0, p.b1, p.eta, p.theta, s.period, s.duty, s.k_max, s.k_min, s.phase]
        .iter()
        .map(|v| v.to_bits())
        .chain([s.wheel_teeth as u64])
        .collect()
}

fn ulps(a: f64, b: f64) -> u64 {
    a.to_bits().abs_diff(b.to_bits())
}

#[test]
fn the_papers_defaults_are_a_plausible_high_speed_pair_and_come_back() {
    let paper = ModelParams::default();
    let pair = plausible_scales().matching(&paper).unwrap();
    let m = pair.map().unwrap();
    let back = m.apply(&paper);
    // Bit for bit where the forward formula reaches the value, else the nearest double it
    // reaches; here the speed's grid (22 857 rpm sits high in its binade) is coarser than ω's.
    for (a, b) in bits(&back).into_iter().zip(bits(&paper)) {
        assert!(a.abs_diff(b) <= 1, "model → gear → model: {back:?}");
    }
    assert_eq!((back.zeta, back.b0, back.b1, back.eta), (paper.zeta, paper.b0, paper.b1, paper.eta));
    assert_eq!(back.stiffness, paper.stiffness, "k_min, the duty (in decimal) and Z exactly");
    assert_eq!(pair.contact_ratio, Some(1.6));
    assert_eq!(pair.wheel_teeth, Some(50));
    let (rpm, backlash, te) =
        (pair.speed_rpm.unwrap(), pair.backlash_um.unwrap(), pair.te_amplitude_um.unwrap());
    let s = &m.scales;
    eprintln!("[gear]\n{}", toml::to_string(&pair).unwrap());
    eprintln!("{}", toml::to_string(s).unwrap());
    eprintln!(
        "paper's defaults: {rpm:.1} rpm, backlash {backlash:.2} µm, TE {te:.2} µm, k_min {:.4e} N/m; \
         m_e {:.4} kg, f_n {:.1} Hz, mesh {:.1} Hz, F0 {:.1} N, b_c {:.4} µm, accel. unit {:.4e} m/s²",
        pair.k_min_n_per_m.unwrap(),
        s.equivalent_mass_kg,
        s.natural_frequency_hz,
        s.mesh_frequency_hz,
        s.static_load_n,
        s.length_scale_um,
        s.acceleration_scale_m_s2
    );
    // A high-speed pair: running at 1.5 times its mesh resonance (some 6 kHz) takes some
    // 23 000 rpm on the pinion; the backlash of a module-3 pair; the transmission error of a
    // gear of low accuracy grade.
    assert!((15_000.0..30_000.0).contains(&rpm), "{rpm} rpm");
    assert!((30.0..150.0).contains(&backlash), "{backlash} µm");
    assert!((5.0..40.0).contains(&te), "{te} µm");
    assert!((4_000.0..9_000.0).contains(&s.natural_frequency_hz));
}

/// The mapped `[model]` written to TOML and read back has the same bits, and so the same
/// trajectory: for the ideal gear, a fault, noise and every point of a speed sweep.
#[test]
fn a_mapped_model_keeps_its_bits_through_toml() {
    let pair = plausible_scales().matching(&ModelParams::default()).unwrap();
    let mut faulty = ModelParams::default();
    faulty.stiffness.fault.teeth = vec![0];
    let mut noisy = ModelParams::default();
    noisy.stiffness.sigma_delta_rel = Some(0.2);
    let mut cases: Vec<(String, ModelParams)> = vec![
        ("ideal".into(), pair.map().unwrap().apply(&ModelParams::default())),
        ("fault".into(), pair.map().unwrap().apply(&faulty)),
        ("noise".into(), pair.map().unwrap().apply(&noisy)),
    ];
    let n0 = pair.speed_rpm.unwrap();
    for i in 0..7 {
        let rpm = n0 * (0.7 + 0.1 * i as f64);
        let point = pair.with_override("gear.speed_rpm", toml::Value::Float(rpm)).unwrap();
        cases.push((format!("speed {rpm}"), point.map().unwrap().apply(&ModelParams::default())));
    }
    for (name, model) in cases {
        model.validate().unwrap();
        let text = toml::to_string(&model).unwrap();
        let back: ModelParams = toml::from_str(&text).unwrap();
        assert_eq!(bits(&back), bits(&model), "{name}: {text}");
        assert_eq!(back, model, "{name}");
        let spec = RunSpec { x0: -9.0, v0: 1.0, transient: 5, record: 20, section_phase: 0.0, escape: 1e6 };
        let run = |p: &ModelParams| {
            let mut out = Vec::new();
            simulate::<2, _>(p, 3, &spec, Integrator::dopri5(1e-9, 1e-9), &mut |s: Sample<2>| {
                out.push(s.y.map(f64::to_bits));
                ControlFlow::Continue(())
            });
            out
        };
        assert_eq!(run(&back), run(&model), "{name}");
    }
}

/// Random models in the image of the mapping (B0 = 1, k_max = 1, P = 2π) go to a pair and back;
/// each value returns bit for bit when the forward formula can reach it, within 1 ulp always
/// (the duty within the contact ratio's grid).
/// The torque form of the fluctuation and faults on the pinion ride along.
#[test]
fn model_to_gear_to_model_is_exact_or_within_one_ulp() {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let mut uniform = |lo: f64, hi: f64| lo + (hi - lo) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let (mut exact, mut total) = (0, 0);
    let mut by_name = std::collections::BTreeMap::<&str, (u32, u32)>::new();
    for i in 0..2000 {
        let mut m = ModelParams {
            omega: uniform(0.2, 4.0),
            zeta: uniform(0.0, 0.3),
            b1: uniform(0.0, 8.0),
            eta: uniform(0.1, 50.0),
            ..ModelParams::default()
        };
        m.stiffness.k_min = uniform(0.05, 1.0);
        // Duties as a job file gives them (a few decimals), and some at full precision.
        let d = uniform(0.05, 0.95);
        m.stiffness.duty = if i % 4 == 0 { d } else { (d * 1000.0).round() / 1000.0 };
        m.stiffness.wheel_teeth = 20 + (i % 60) as u32;
        let mut scales = plausible_scales();
        if i % 2 == 0 {
            scales.te_amplitude_um = None;
            scales.torque_fluctuation_nm = Some(0.0);
        }
        if i % 3 == 0 {
            scales.faults_on = FaultyMember::Pinion;
            scales.wheel_teeth = Some(97);
        }
        // The faulty member's teeth come from the model, so the base radii (which must be in
        // the ratio of the teeth) give way to the same equivalent mass.
        let m_e = scales.map_mass();
        (scales.pinion_inertia_kg_m2, scales.wheel_inertia_kg_m2, scales.wheel_base_radius_m) =
            (None, None, None);
        scales.mass_kg = Some(m_e);
        let pair = scales.matching(&m).unwrap();
        let back = pair.map().unwrap().apply(&m);
        let s = (&m.stiffness, &back.stiffness);
        assert_eq!(
            (back.b0, s.1.k_max, s.1.period, s.1.wheel_teeth),
            (1.0, 1.0, m.stiffness.period, s.0.wheel_teeth)
        );
        assert_eq!(back.zeta.to_bits(), m.zeta.to_bits());
        for (name, a, b) in [
            ("omega", m.omega, back.omega),
            ("b1", m.b1, back.b1),
            ("eta", m.eta, back.eta),
            ("k_min", s.0.k_min, s.1.k_min),
            ("duty", s.0.duty, s.1.duty),
        ] {
            if name == "duty" {
                // The contact ratio ε = 1 + d holds d to the grid of [1, 2), 2.2e-16: a duty with
                // up to 15 significant digits (a job file's) comes back exactly, one to full
                // precision within that grid.
                assert!((a - b).abs() <= f64::EPSILON, "duty: {a} came back as {b}");
                if i % 4 != 0 {
                    assert_eq!(
                        a.to_bits(),
                        b.to_bits(),
                        "a three-decimal duty comes back exactly: {a} vs {b}"
                    );
                }
            } else {
                assert!(ulps(a, b) <= 1, "{name}: {a} came back as {b}");
            }
            let hit = (a.to_bits() == b.to_bits()) as u32;
            total += 1;
            exact += hit;
            let e = by_name
                .entry(if name == "duty" && i % 4 == 0 { "duty (17 digits)" } else { name })
                .or_default();
            e.0 += hit;
            e.1 += 1;
        }
    }
    eprintln!("{exact} of {total} values came back bit for bit: {by_name:?}");
    // Measured: ω 91 %, k_min 95 %, b1 and η 84 %, three-decimal duties all, 17-digit duties 28 %.
    for (name, (hit, of)) in by_name {
        let least = match name {
            "duty" => 1.0,
            "duty (17 digits)" => 0.2,
            _ => 0.8,
        };
        assert!(hit as f64 >= least * of as f64, "{name}: {hit} of {of} bit for bit");
    }
}

#[test]
fn a_model_outside_the_image_is_refused_by_its_key() {
    let scales = plausible_scales();
    let m = ModelParams { b0: 2.0, ..ModelParams::default() };
    assert_eq!(scales.matching(&m).unwrap_err().path, "model.b0");
    let mut m = ModelParams::default();
    m.stiffness.k_max = 1.2;
    assert_eq!(scales.matching(&m).unwrap_err().path, "model.stiffness.k_max");
    let mut m = ModelParams::default();
    m.stiffness.period = 0.8 * std::f64::consts::PI;
    assert_eq!(scales.matching(&m).unwrap_err().path, "model.stiffness.period");
    let no_torque = GearPair { torque_nm: None, ..plausible_scales() };
    assert_eq!(no_torque.matching(&ModelParams::default()).unwrap_err().path, "gear.torque_nm");
}
