use super::*;
use crate::ModelParams;
use std::f64::consts::{PI, TAU};

/// A pair worked by hand: m_e = 0.5 kg, k_max = 2e8 N/m (ω_n = 2e4 rad/s), 3000 rpm on a
/// 20-tooth pinion (1000 Hz, Ω = 2000π), 50 N·m on a 25 mm base radius (F0 = 2000 N, so
/// b_c = 10 µm), 100 µm backlash (η = 10), 40 µm transmission error (B1 = 4).
fn hand_pair() -> GearPair {
    GearPair {
        pinion_teeth: Some(20),
        wheel_teeth: Some(50),
        speed_rpm: Some(3000.0),
        mass_kg: Some(0.5),
        pinion_base_radius_m: Some(0.025),
        k_max_n_per_m: Some(2e8),
        k_min_n_per_m: Some(1e8),
        contact_ratio: Some(1.6),
        damping_ratio: Some(0.08),
        backlash_um: Some(100.0),
        torque_nm: Some(50.0),
        te_amplitude_um: Some(40.0),
        ..Default::default()
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * b.abs()
}

#[test]
fn the_hand_pair_maps_to_the_hand_numbers() {
    let m = hand_pair().map().unwrap();
    let p = &m.params;
    assert!(close(p.omega, PI / 10.0), "ω = Ω/ω_n = 2000π / 2e4 = {}", p.omega);
    assert_eq!((p.zeta, p.b0), (0.08, 1.0));
    assert!(close(p.b1, 4.0) && close(p.eta, 10.0), "B1 = {}, η = {}", p.b1, p.eta);
    let s = &p.stiffness;
    assert_eq!((s.k_max, s.k_min, s.duty, s.period, s.wheel_teeth), (1.0, 0.5, 0.6, TAU, 50));
    let sc = &m.scales;
    assert!(close(sc.natural_frequency_hz, 2e4 / TAU));
    assert_eq!(sc.mesh_frequency_hz, 1000.0);
    assert_eq!(sc.wheel_speed_rpm, 1200.0);
    assert!(close(sc.static_load_n, 2000.0) && close(sc.length_scale_um, 10.0));
    assert!(close(sc.time_scale_s, 1.0 / (2000.0 * PI)));
    assert!(close(sc.acceleration_scale_m_s2, 1e-5 * (2000.0 * PI).powi(2)));
    assert!(close(sc.mean_stiffness_n_per_m, 0.6 * 2e8 + 0.4 * 1e8));
    p.validate().unwrap();
}

#[test]
fn two_inertias_give_the_equivalent_mass_along_the_line_of_action() {
    // 1/m_e = r1²/I1 + r2²/I2 = 0.02²/4e-4 + 0.05²/1e-2 = 1 + 0.25.
    let pair = GearPair {
        mass_kg: None,
        pinion_inertia_kg_m2: Some(4e-4),
        wheel_inertia_kg_m2: Some(1e-2),
        pinion_base_radius_m: Some(0.02),
        wheel_base_radius_m: Some(0.05),
        ..hand_pair()
    };
    assert!(close(pair.map().unwrap().scales.equivalent_mass_kg, 0.8));
}

#[test]
fn a_torque_fluctuation_is_a_fraction_of_the_static_torque() {
    let pair = GearPair { te_amplitude_um: None, torque_fluctuation_nm: Some(12.5), ..hand_pair() };
    assert_eq!(pair.map().unwrap().params.b1, 0.25);
}

#[test]
fn faults_on_the_pinion_repeat_with_the_pinion() {
    let pair = GearPair { faults_on: FaultyMember::Pinion, ..hand_pair() };
    let m = pair.map().unwrap();
    assert_eq!((m.params.stiffness.wheel_teeth, m.scales.faulty_teeth), (20, 20));
}

#[test]
fn the_contact_ratio_gives_the_duty_in_decimal() {
    use super::mapping::{contact_ratio_of, duty_of};
    assert_eq!(duty_of(1.6).to_bits(), 0.6f64.to_bits(), "not 1.6 - 1 = 0.6000000000000001");
    assert_ne!((1.6f64 - 1.0).to_bits(), 0.6f64.to_bits());
    assert_eq!(contact_ratio_of(0.6), 1.6);
    for (eps, d) in [(1.5, 0.5), (1.25, 0.25), (1.999, 0.999), (1.0000001, 1e-7)] {
        assert_eq!(duty_of(eps), d);
        assert_eq!(contact_ratio_of(d), eps);
    }
}

#[test]
fn missing_and_non_physical_values_name_their_key() {
    let cases: Vec<(GearPair, &str)> = vec![
        (GearPair { mass_kg: Some(-1.0), ..hand_pair() }, "gear.mass_kg"),
        (GearPair { mass_kg: Some(0.0), ..hand_pair() }, "gear.mass_kg"),
        (GearPair { mass_kg: None, ..hand_pair() }, "gear.mass_kg"),
        (GearPair { pinion_inertia_kg_m2: Some(1e-3), ..hand_pair() }, "gear.mass_kg"),
        (
            GearPair { mass_kg: None, pinion_inertia_kg_m2: Some(1e-3), ..hand_pair() },
            "gear.wheel_inertia_kg_m2",
        ),
        (
            GearPair {
                mass_kg: None,
                pinion_inertia_kg_m2: Some(1e-3),
                wheel_inertia_kg_m2: Some(1e-2),
                ..hand_pair()
            },
            "gear.wheel_base_radius_m",
        ),
        (GearPair { backlash_um: Some(0.0), ..hand_pair() }, "gear.backlash_um"),
        (GearPair { backlash_um: Some(-5.0), ..hand_pair() }, "gear.backlash_um"),
        (GearPair { backlash_um: None, ..hand_pair() }, "gear.backlash_um"),
        (GearPair { contact_ratio: Some(0.9), ..hand_pair() }, "gear.contact_ratio"),
        (GearPair { contact_ratio: Some(1.0), ..hand_pair() }, "gear.contact_ratio"),
        (GearPair { contact_ratio: Some(2.0), ..hand_pair() }, "gear.contact_ratio"),
        (GearPair { contact_ratio: Some(f64::NAN), ..hand_pair() }, "gear.contact_ratio"),
        (GearPair { contact_ratio: None, ..hand_pair() }, "gear.contact_ratio"),
        (GearPair { k_min_n_per_m: Some(3e8), ..hand_pair() }, "gear.k_min_n_per_m"),
        (GearPair { k_max_n_per_m: None, ..hand_pair() }, "gear.k_max_n_per_m"),
        (GearPair { speed_rpm: Some(0.0), ..hand_pair() }, "gear.speed_rpm"),
        (GearPair { speed_rpm: Some(f64::INFINITY), ..hand_pair() }, "gear.speed_rpm"),
        (GearPair { torque_nm: None, ..hand_pair() }, "gear.torque_nm"),
        (GearPair { pinion_base_radius_m: None, ..hand_pair() }, "gear.pinion_base_radius_m"),
        (GearPair { damping_ratio: Some(-0.1), ..hand_pair() }, "gear.damping_ratio"),
        (GearPair { damping_ratio: None, ..hand_pair() }, "gear.damping_ratio"),
        (GearPair { te_amplitude_um: None, ..hand_pair() }, "gear.torque_fluctuation_nm"),
        (GearPair { torque_fluctuation_nm: Some(1.0), ..hand_pair() }, "gear.te_amplitude_um"),
        (GearPair { te_amplitude_um: Some(-1.0), ..hand_pair() }, "gear.te_amplitude_um"),
        (GearPair { pinion_teeth: Some(0), ..hand_pair() }, "gear.pinion_teeth"),
        (GearPair { wheel_teeth: None, ..hand_pair() }, "gear.wheel_teeth"),
    ];
    for (pair, key) in cases {
        let e = pair.map().unwrap_err();
        assert_eq!(e.path, key, "{e}");
        assert!(e.to_string().starts_with(&format!("{key}: ")), "{e}");
    }
}

#[test]
fn a_gear_key_can_be_overridden_by_its_path_as_a_sweep_axis_does() {
    let pair = hand_pair().with_override("gear.speed_rpm", toml::Value::Float(6000.0)).unwrap();
    assert_eq!(pair.speed_rpm, Some(6000.0));
    let m = pair.map().unwrap();
    assert!(close(m.params.omega, PI / 5.0), "twice the speed, twice ω: {}", m.params.omega);
    let e = hand_pair().with_override("gear.speed", toml::Value::Float(1.0)).unwrap_err();
    assert_eq!(e.path, "gear.speed");
    let e = hand_pair().with_override("speed_rpm", toml::Value::String("fast".into())).unwrap_err();
    assert_eq!(e.path, "gear.speed_rpm");
}

#[test]
fn unknown_gear_keys_are_refused() {
    let e = toml::from_str::<GearPair>("mass_kg = 1.0\nbacklash = 3.0\n").unwrap_err();
    assert!(e.message().contains("backlash"), "{e}");
}

#[test]
fn apply_keeps_the_keys_the_pair_leaves_open() {
    let mut base = ModelParams { theta: 0.3, ..ModelParams::default() };
    base.stiffness.sigma_delta_rel = Some(0.2);
    base.stiffness.fault.teeth = vec![0, 1];
    let m = hand_pair().map().unwrap();
    let p = m.apply(&base);
    assert_eq!(
        (p.theta, p.stiffness.sigma_delta_rel, &p.stiffness.fault.teeth[..]),
        (0.3, Some(0.2), &[0, 1][..])
    );
    assert_eq!((p.omega, p.eta, p.stiffness.k_min), (m.params.omega, m.params.eta, m.params.stiffness.k_min));
}

/// By hand: b_c = 10 µm and F0 = 2000 N.
#[test]
fn a_response_in_micrometres_and_newtons() {
    let scales = hand_pair().map().unwrap().scales;
    let x = DisplacementStats { mean: 1.25, rms: 1.5, min: -2.0, max: 3.5 };
    let f = ForceStats { mean: 1.0, max: 2.75 };
    let r = scales.physical(&x, &f);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(close(r.dte_mean_um, 12.5) && close(r.dte_rms_um, 15.0) && close(r.dte_pp_um, 55.0), "{r:?}");
    assert!(close(r.mesh_force_mean_n, 2000.0) && close(r.mesh_force_max_n, 5500.0), "{r:?}");
    assert_eq!(r.dynamic_factor, 2.75);
}

#[test]
fn the_dte_about_its_mean_and_the_peak_over_the_application_factor() {
    // A torque fluctuation of 12.5 N·m on 50 N·m: K_A = 1.25.
    let pair = GearPair { te_amplitude_um: None, torque_fluctuation_nm: Some(12.5), ..hand_pair() };
    let scales = pair.map().unwrap().scales;
    assert_eq!(scales.application_factor, 1.25);
    let x = DisplacementStats { mean: 1.25, rms: 1.5, min: -2.0, max: 3.5 };
    let r = scales.physical(&x, &ForceStats { mean: 1.0, max: 2.75 });
    // 10 µm × √(1.5² − 1.25²) = 10 √0.6875.
    assert!((r.dte_ac_rms_um - 10.0 * 0.6875f64.sqrt()).abs() < 1e-12, "{r:?}");
    assert_eq!((r.mesh_force_peak_factor, r.dynamic_factor), (2.75, 2.75));
    assert_eq!(r.mesh_force_peak_over_ka, 2.2);
    // By hand at 3000 rpm on 20 teeth: 1000 Hz, b_c Ω² = 1e-5 (2000π)² m/s².
    assert!(close(scales.acceleration_m_s2(2.0), 2.0 * 1e-5 * (2000.0 * PI).powi(2)));
    assert_eq!((scales.frequency_hz(2.5), scales.displacement_um(0.5)), (2500.0, 5.0));
    assert_eq!((scales.pinion_teeth, scales.wheel_teeth), (20, 50));
}

/// `B1 = ω² e_a / b_c` for a static TE: at 3000 rpm ω = π/10, b_c = 10 µm, so 40 µm of TE is
/// `B1 = 4 π²/100`; beside a torque fluctuation the two add; the legacy `te_amplitude_um` is
/// `e_a / b_c` at every speed.
#[test]
fn a_static_transmission_error_is_an_inertial_forcing() {
    let te = GearPair { te_amplitude_um: None, static_te_um: Some(40.0), ..hand_pair() };
    let m = te.map().unwrap();
    assert!(close(m.params.b1, 4.0 * PI * PI / 100.0), "{}", m.params.b1);
    assert_eq!(m.scales.application_factor, 1.0, "an internal excitation is not in K_A");
    let both = GearPair { torque_fluctuation_nm: Some(12.5), ..te.clone() };
    assert!(close(both.map().unwrap().params.b1, 0.25 + 4.0 * PI * PI / 100.0));
    // Ten times slower, a hundred times less forcing: the quasi-static TE makes no force.
    let slow = GearPair { speed_rpm: Some(300.0), ..te.clone() };
    assert!(close(slow.map().unwrap().params.b1, 4.0 * PI * PI / 1e4));
    assert!(close(hand_pair().map().unwrap().params.b1, 4.0));
    // The inverse gives the TE back (B1 = ω² e/b_c, so e = B1 b_c / ω²).
    let back = te.matching(&m.params).unwrap();
    assert!((back.static_te_um.unwrap() / 40.0 - 1.0).abs() < 1e-15, "{back:?}");
    assert_eq!((back.torque_fluctuation_nm, back.te_amplitude_um), (None, None));
    let back = both.matching(&both.map().unwrap().params).unwrap();
    assert_eq!(back.static_te_um, Some(40.0));
    assert!((back.torque_fluctuation_nm.unwrap() - 12.5).abs() < 1e-13, "{back:?}");
}

#[test]
fn kinematics_damping_and_a_reversing_load_are_checked() {
    // Base radii against the tooth ratio 50/20 = 2.5.
    let radii = |r2: f64| GearPair {
        mass_kg: None,
        pinion_inertia_kg_m2: Some(4e-4),
        wheel_inertia_kg_m2: Some(1e-2),
        pinion_base_radius_m: Some(0.02),
        wheel_base_radius_m: Some(r2),
        ..hand_pair()
    };
    radii(0.05).map().unwrap();
    radii(0.05002).map().unwrap();
    let e = radii(0.04).map().unwrap_err();
    assert_eq!(e.path, "gear.wheel_base_radius_m", "{e}");
    assert!(e.message.contains("tooth ratio 50/20 = 2.5"), "{e}");
    let e = GearPair { damping_ratio: Some(1.5), ..hand_pair() }.map().unwrap_err();
    assert_eq!(e.path, "gear.damping_ratio", "{e}");
    GearPair { damping_ratio: Some(1.0), ..hand_pair() }.map().unwrap();
    // A fluctuation above the static torque reverses the load: a warning, the pair is valid.
    let reversing = GearPair { te_amplitude_um: None, torque_fluctuation_nm: Some(60.0), ..hand_pair() };
    reversing.map().unwrap();
    let w = reversing.warnings();
    assert!(w.len() == 1 && w[0].starts_with("gear.torque_fluctuation_nm: 60 N·m exceeds"), "{w:?}");
    let gentle = GearPair { torque_fluctuation_nm: Some(50.0), ..reversing.clone() };
    assert!(gentle.warnings().is_empty());
    assert!(hand_pair().warnings()[0].starts_with("gear.te_amplitude_um"), "the legacy force TE is named");
    let static_te = GearPair { te_amplitude_um: None, static_te_um: Some(5.0), ..hand_pair() };
    assert!(static_te.warnings().is_empty());
    // Without a speed (a gear.speed_rpm axis gives it) the warnings are the same.
    assert_eq!(GearPair { speed_rpm: None, ..reversing }.warnings(), w);
}

/// ISO 6336-1:2019 Method B (6.5), worked by hand from Formulae (6), (11)–(17), (20)–(22) and
/// Table 8 (no worked example of the standard was at hand: the numbers below are computed here
/// from the printed formulae). z1 = 20, c′ = 14 and c_γα = 20 N/(mm·µm) (Method C's spur
/// values), m_red = 0.05 kg/mm, F_t/b = 200 N/mm, K_A = 1.25 (so K_A F_t/b = 250 N/mm and
/// N_S = 0.85), f_pb,eff = 12.5 µm, f_fα,eff = 10 µm, no tip relief, ε_γ = 1.6:
///
/// - n_E1 = 30000/(20π) √(20/0.05) = 9549.2966 rpm;
/// - B_p = 14·12.5/250 = 0.7, B_f = 14·10/250 = 0.56, B_k = |1 − 0| = 1;
/// - N = 0.5: K = 0.32·0.7 + 0.34·0.56 + 0.23·1 = 0.6444, K_v = 1 + 0.5·0.6444 = 1.3222;
/// - N = 1: K_v = 0.224 + 0.1904 + 0.90 + 1 = 2.3144;
/// - N = 2: C_v7 = 0.125 sin(−0.4π) + 0.875 = 0.756118, K_v = 0.47·0.7 + 0.47·0.56 + 0.756118
///   = 1.348318;
/// - N = 1.3: K_v = 1.348318 + (2.3144 − 1.348318)/0.35 · 0.2 = 1.900365.
///
/// At 40 N/mm and K_A = 1, N_S = 0.5 + 0.35 √0.4 = 0.721359; at ε_γ = 2.2, C_v2 = 0.57/1.9 = 0.3,
/// C_v3 = 0.096/0.64 = 0.15, C_v4 = 0.46/0.76 = 0.605263, C_v6 = 0.12/0.46 = 0.260870,
/// C_v7 = 0.125 sin(0.2π) + 0.875 = 0.948473.
#[test]
fn iso_method_b_against_the_formulae_worked_by_hand() {
    let kv = KvMethodB {
        z_pinion: 20,
        contact_ratio: 1.6,
        single_stiffness: 14.0,
        mean_stiffness: 20.0,
        reduced_mass: 0.05,
        line_load: 200.0,
        application_factor: 1.25,
        pitch_deviation_um: 12.5,
        profile_deviation_um: 10.0,
        tip_relief_um: 0.0,
    };
    let near = |a: f64, b: f64, tol: f64| assert!((a - b).abs() <= tol, "{a} against {b}");
    near(kv.resonance_speed_rpm(), 9549.2966, 1e-4);
    near(kv.n_s(), 0.85, 0.0);
    let (bp, bf, bk) = kv.b_factors();
    near(bp, 0.7, 1e-15);
    near(bf, 0.56, 1e-15);
    near(bk, 1.0, 0.0);
    near(kv.kv_at_ratio(0.5), 1.3222, 1e-12);
    near(kv.kv_at_ratio(0.85), 1.0 + 0.85 * 0.6444, 1e-12);
    near(kv.kv_at_ratio(1.0), 2.3144, 1e-12);
    near(kv.kv_at_ratio(1.15), 2.3144, 1e-12);
    near(kv.kv_at_ratio(2.0), 1.348318, 1e-6);
    near(kv.kv_at_ratio(1.5), 1.348318, 1e-6);
    near(kv.kv_at_ratio(1.3), 1.900365, 1e-6);
    near(kv.kv(0.5 * 9549.2966), 1.3222, 1e-8);
    let light = KvMethodB { line_load: 40.0, application_factor: 1.0, ..kv };
    near(light.n_s(), 0.721359, 1e-6);
    let c = CvFactors::of(2.2).cv;
    for (got, want) in c.iter().zip([0.32, 0.3, 0.15, 0.605263, 0.47, 0.260870, 0.948473]) {
        near(*got, want, 1e-6);
    }
    let c = CvFactors::of(3.0).cv;
    near(c[6], 1.0, 0.0);
    // Tip relief that takes up the load's deflection leaves no stiffness-step term.
    let relieved = KvMethodB { tip_relief_um: 250.0 / 14.0, ..kv };
    near(relieved.b_factors().2, 0.0, 1e-15);
}

/// The pair's ISO numbers: n_E1 on the mean stiffness (hand pair: c_γα b = 1.6e8 N/m, m_e =
/// 0.5 kg, so ω = √3.2e8 rad/s and n_E1 = 60 √3.2e8 / (2π 20) = 8541.5 rpm), ISO's own Formula
/// (6) in its units the same; K_v needs the face width.
#[test]
fn the_pairs_iso_numbers_are_on_its_own_stiffness_and_mass() {
    let s = hand_pair().map().unwrap().scales;
    let n_e1 = 60.0 * 3.2e8f64.sqrt() / (TAU * 20.0);
    assert!((s.resonance_speed_n_e1_rpm / n_e1 - 1.0).abs() < 1e-15, "{}", s.resonance_speed_n_e1_rpm);
    assert_eq!(s.resonance_speed_k_max_rpm, s.resonance_speed_rpm);
    assert!((s.resonance_ratio_n - 3000.0 / n_e1).abs() < 1e-15);
    assert!(s.iso.is_none());
    let pair = GearPair {
        face_width_mm: Some(20.0),
        pitch_deviation_um: Some(8.0),
        profile_deviation_um: Some(6.0),
        ..hand_pair()
    };
    let i = pair.map().unwrap().scales.iso.unwrap();
    // c′ = 1e8 N/m over 20 mm = 5 N/(mm·µm); c_γα = 8; m_red = 0.025 kg/mm; F_t/b = 100 N/mm;
    // K_A = 1 + B1 = 5 (the legacy TE is an external force), so K_A F_t/b = 500 N/mm.
    let near = |a: f64, b: f64| assert!((a - b).abs() <= 1e-14 * b, "{a} against {b}");
    near(i.single_stiffness_n_per_mm_um, 5.0);
    near(i.mean_stiffness_n_per_mm_um, 8.0);
    near(i.reduced_mass_kg_per_mm, 0.025);
    assert_eq!(i.n_s, 0.85);
    assert!((i.line_load_n_per_mm - 100.0).abs() < 1e-12);
    assert!((i.b_p - 5.0 * 8.0 / 500.0).abs() < 1e-15 && (i.b_f - 5.0 * 6.0 / 500.0).abs() < 1e-15);
    let iso_n_e1 = 30000.0 / (PI * 20.0) * (8.0f64 / 0.025).sqrt();
    assert!((iso_n_e1 / n_e1 - 1.0).abs() < 1e-14, "Formula (6) in ISO's units: {iso_n_e1}");
    // Subcritical: K_v = N (0.32 B_p + 0.34 B_f + 0.23) + 1.
    let n = 3000.0 / n_e1;
    let want = n * (0.32 * 0.08 + 0.34 * 0.06 + 0.23) + 1.0;
    assert!((i.kv - want).abs() < 1e-14, "{} against {want}", i.kv);
}
