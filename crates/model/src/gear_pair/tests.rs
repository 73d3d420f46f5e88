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
