//! The forward mapping: a validated pair to the nondimensional parameters and the scales that
//! turn them back into SI. Each formula is one small function; the inverse (`inverse.rs`) uses
//! the scales' own, and undoes each division of a free value by one multiplication.

use super::iso::KvMethodB;
use super::{FaultyMember, Fluctuation, IsoInput, Mass, Valid};
use crate::params::ModelParams;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// What a pair's mapping leaves dimensional: the units of the nondimensional model's `x`, `τ`,
/// force and acceleration, and the frequencies and speeds of the pair. Stored with a `[gear]`
/// job's manifest and Parquet metadata, and printed by `gearbif check`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairScales {
    /// `m_e = 1 / (r1²/I1 + r2²/I2)`, or `mass_kg` as given.
    pub equivalent_mass_kg: f64,
    /// The reference stiffness `k_max` (N/m): `k = 1` in the model.
    pub stiffness_scale_n_per_m: f64,
    /// The mean mesh stiffness over a cycle, `d·k_max + (1 − d)·k_min` (for reading only).
    pub mean_stiffness_n_per_m: f64,
    /// `ω_n / 2π`, with `ω_n = √(k_max / m_e)`.
    pub natural_frequency_hz: f64,
    /// `Z1 n / 60`: teeth meshing per second.
    pub mesh_frequency_hz: f64,
    pub pinion_speed_rpm: f64,
    /// `60 ω_n / (2π Z1)`: the pinion speed whose mesh frequency is the natural frequency, so
    /// that `ω = n / n_res`.
    pub resonance_speed_rpm: f64,
    /// `n Z1 / Z2`.
    pub wheel_speed_rpm: f64,
    /// `F0 = T / r1`, the static mesh load: the model's unit of force (`B0 = 1`).
    pub static_load_n: f64,
    /// `b_c = F0 / k_max` in µm, the static deflection at the double-contact stiffness: the
    /// model's unit of length (`X = b_c x`).
    pub length_scale_um: f64,
    /// `1 / Ω` in s, `Ω = 2π · mesh frequency`: `t = τ / Ω`.
    pub time_scale_s: f64,
    /// `b_c Ω²` in m/s²: the model's unit of acceleration (`X'' = b_c Ω² x''`).
    pub acceleration_scale_m_s2: f64,
    /// The teeth of the member that carries the faults: the model's `wheel_teeth`.
    pub faulty_teeth: u32,
    /// ISO 6336-1's resonance speed `n_E1` (Formula (6)), rpm: on the mean mesh stiffness
    /// `c_γα` (`mean_stiffness_n_per_m`), where `resonance_speed_rpm` is on `k_max`.
    #[serde(default)]
    pub resonance_speed_n_e1_rpm: f64,
    /// `resonance_speed_rpm` under the name that says which stiffness it is on.
    #[serde(default)]
    pub resonance_speed_k_max_rpm: f64,
    /// `Z1`, `Z2`: a spectrum's mesh order `q` is order `q Z1` of the pinion and `q Z2` of the
    /// wheel.
    #[serde(default)]
    pub pinion_teeth: u32,
    #[serde(default)]
    pub wheel_teeth: u32,
    /// ISO's resonance ratio `N = n1 / n_E1` at this speed.
    #[serde(default)]
    pub resonance_ratio_n: f64,
    /// `K_A = 1 + F1/F0`: the external load's peak over its mean, from the load fluctuation
    /// (`torque_fluctuation_nm`, or the legacy `te_amplitude_um`'s force); a `static_te_um` is
    /// an internal excitation and is not in it.
    #[serde(default)]
    pub application_factor: f64,
    /// ISO 6336-1's Method B at this speed, where the pair gives its face width.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iso: Option<IsoScales>,
}

/// ISO 6336-1's Method B for the pair at one speed (`docs/model.md`, "ISO 6336-1 beside the
/// model").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IsoScales {
    /// `c′ = k_min / b`, N/(mm·µm).
    pub single_stiffness_n_per_mm_um: f64,
    /// `c_γα = mean stiffness / b`, N/(mm·µm).
    pub mean_stiffness_n_per_mm_um: f64,
    /// `m_red = m_e / b`, kg/mm.
    pub reduced_mass_kg_per_mm: f64,
    /// `F_t / b`, N/mm.
    pub line_load_n_per_mm: f64,
    /// The lower limit `N_S` of the main resonance range.
    pub n_s: f64,
    /// `B_p`, `B_f`, `B_k`.
    pub b_p: f64,
    pub b_f: f64,
    pub b_k: f64,
    /// `K_v` by Method B at this speed, at least 1 (ISO 6336-1, 6.3: a calculated value below
    /// 1 is taken as 1); ISO's cap at 2 for rating outside resonance (6.2.6) is left to the
    /// reader.
    pub kv: f64,
}

/// A pair mapped to the model: the parameters it determines (on the paper's defaults for the
/// rest) and its scales.
#[derive(Debug, Clone, PartialEq)]
pub struct GearMapping {
    /// The mapped parameters over [`ModelParams::default`] for every key the pair leaves open
    /// (the phases, noise and faults).
    pub params: ModelParams,
    pub scales: PairScales,
}

impl GearMapping {
    pub(super) fn of(p: &Valid) -> GearMapping {
        let m_e = equivalent_mass(p.mass, p.r1);
        let omega_n = natural_frequency(p.k_max, m_e);
        let mesh_hz = mesh_frequency_hz(p.speed_rpm, p.z_pinion);
        let b_c_um = length_scale_um(p.torque, p.r1, p.k_max);
        let duty = duty_of(p.contact_ratio);
        let z = faulty_teeth(p.faults_on, p.z_pinion, p.z_wheel);
        let resonance_rpm = resonance_speed_rpm(omega_n, p.z_pinion);
        let omega = ratio(p.speed_rpm, resonance_rpm);
        let external = b1_of(p.fluctuation, p.torque, b_c_um);
        let mut params = ModelParams {
            omega,
            zeta: p.zeta,
            b0: 1.0,
            b1: with_static_te(external, omega, p.static_te_um, b_c_um),
            eta: ratio(p.backlash_um, b_c_um),
            ..ModelParams::default()
        };
        let s = &mut params.stiffness;
        s.period = TAU;
        s.duty = duty;
        s.k_max = 1.0;
        s.k_min = ratio(p.k_min, p.k_max);
        s.wheel_teeth = z;
        let big_omega = TAU * mesh_hz;
        let mean_stiffness = duty * p.k_max + (1.0 - duty) * p.k_min;
        let n_e1 = resonance_speed_rpm(natural_frequency(mean_stiffness, m_e), p.z_pinion);
        let application_factor = 1.0 + external;
        let scales = PairScales {
            equivalent_mass_kg: m_e,
            stiffness_scale_n_per_m: p.k_max,
            mean_stiffness_n_per_m: mean_stiffness,
            natural_frequency_hz: omega_n / TAU,
            mesh_frequency_hz: mesh_hz,
            pinion_speed_rpm: p.speed_rpm,
            resonance_speed_rpm: resonance_rpm,
            wheel_speed_rpm: p.speed_rpm * p.z_pinion as f64 / p.z_wheel as f64,
            static_load_n: p.torque / p.r1,
            length_scale_um: b_c_um,
            time_scale_s: 1.0 / big_omega,
            acceleration_scale_m_s2: b_c_um * 1e-6 * big_omega * big_omega,
            faulty_teeth: z,
            resonance_speed_n_e1_rpm: n_e1,
            resonance_speed_k_max_rpm: resonance_rpm,
            pinion_teeth: p.z_pinion,
            wheel_teeth: p.z_wheel,
            resonance_ratio_n: p.speed_rpm / n_e1,
            application_factor,
            iso: iso_scales(p, m_e, mean_stiffness, application_factor),
        };
        GearMapping { params, scales }
    }

    /// `base` with every key the pair determines ([`super::GearPair::MODEL_KEYS`]) replaced by
    /// the mapped value; its phases, noise and faults are kept.
    pub fn apply(&self, base: &ModelParams) -> ModelParams {
        let (m, s) = (&self.params, &self.params.stiffness);
        let mut out = base.clone();
        out.omega = m.omega;
        out.zeta = m.zeta;
        out.b0 = m.b0;
        out.b1 = m.b1;
        out.eta = m.eta;
        out.stiffness.k_max = s.k_max;
        out.stiffness.k_min = s.k_min;
        out.stiffness.duty = s.duty;
        out.stiffness.period = s.period;
        out.stiffness.wheel_teeth = s.wheel_teeth;
        out
    }
}

/// `m_e = 1 / (r1²/I1 + r2²/I2)`: the inertias seen along the line of action.
pub(super) fn equivalent_mass(mass: Mass, r1: f64) -> f64 {
    match mass {
        Mass::Equivalent(m) => m,
        Mass::Inertias(i1, i2, r2) => 1.0 / (r1 * r1 / i1 + r2 * r2 / i2),
    }
}

/// `ω_n = √(k_max / m_e)`, rad/s.
pub(super) fn natural_frequency(k_max: f64, m_e: f64) -> f64 {
    (k_max / m_e).sqrt()
}

/// `Z1 n / 60`, Hz.
pub(super) fn mesh_frequency_hz(speed_rpm: f64, z_pinion: u32) -> f64 {
    speed_rpm * z_pinion as f64 / 60.0
}

/// `n_res = 60 ω_n / (2π Z1)`, rpm: then `ω = Ω / ω_n = n / n_res`, one division, so that the
/// speed nearest any ω maps to it or to a neighbouring double.
pub(super) fn resonance_speed_rpm(omega_n: f64, z_pinion: u32) -> f64 {
    omega_n * 60.0 / (TAU * z_pinion as f64)
}

/// `b_c = (T / r1) / k_max`, in µm.
pub(super) fn length_scale_um(torque: f64, r1: f64, k_max: f64) -> f64 {
    torque / r1 / k_max * 1e6
}

/// `B1 = F1 / F0`: `T_a / T` for a torque fluctuation (the base radius cancels), `e_a / b_c`
/// for a transmission error (its force `k_max e_a` over `F0 = k_max b_c`).
fn b1_of(f: Fluctuation, torque: f64, b_c_um: f64) -> f64 {
    match f {
        Fluctuation::Torque(t) => ratio(t, torque),
        Fluctuation::TransmissionError(e) => ratio(e, b_c_um),
    }
}

/// `B1` with a static transmission error `e_a` (µm) added as the inertial forcing of the
/// deflection frame: in `Y = X − e` the mesh force is `k g(Y)` and `m_e e''` moves to the right
/// side, `m_e Ω² e_a cos(Ωt + Θ)`, which is `ω² e_a / b_c` in units of `F0`. (The damping acts
/// on the mesh deflection's rate `Y'`, so `e` adds no damping force.) No TE, no change.
pub(super) fn with_static_te(external: f64, omega: f64, te_um: f64, b_c_um: f64) -> f64 {
    if te_um == 0.0 { external } else { external + omega * omega * ratio(te_um, b_c_um) }
}

/// ISO 6336-1's Method B with the model's stiffness and mass, where the face width is given.
fn iso_scales(p: &Valid, m_e: f64, mean_stiffness: f64, application_factor: f64) -> Option<IsoScales> {
    let IsoInput { face_width_mm, pitch_deviation_um, profile_deviation_um, tip_relief_um } = p.iso;
    let b = face_width_mm?;
    // N/m over mm is 1e-6 N/(mm·µm).
    let kv = KvMethodB {
        z_pinion: p.z_pinion,
        contact_ratio: p.contact_ratio,
        single_stiffness: p.k_min * 1e-6 / b,
        mean_stiffness: mean_stiffness * 1e-6 / b,
        reduced_mass: m_e / b,
        line_load: p.torque / p.r1 / b,
        application_factor,
        pitch_deviation_um,
        profile_deviation_um,
        tip_relief_um,
    };
    let (b_p, b_f, b_k) = kv.b_factors();
    Some(IsoScales {
        single_stiffness_n_per_mm_um: kv.single_stiffness,
        mean_stiffness_n_per_mm_um: kv.mean_stiffness,
        reduced_mass_kg_per_mm: kv.reduced_mass,
        line_load_n_per_mm: kv.line_load,
        n_s: kv.n_s(),
        b_p,
        b_f,
        b_k,
        kv: kv.kv(p.speed_rpm).max(1.0),
    })
}

fn ratio(a: f64, b: f64) -> f64 {
    a / b
}

pub(super) fn faulty_teeth(on: FaultyMember, z_pinion: u32, z_wheel: u32) -> u32 {
    match on {
        FaultyMember::Wheel => z_wheel,
        FaultyMember::Pinion => z_pinion,
    }
}

/// `d = ε − 1`, taken on the shortest decimal that reads back as `ε` (what the job file says),
/// so that `contact_ratio = 1.6` gives the paper's `d = 0.6` bit for bit. (The binary
/// difference `ε − 1` is exact, but it is `0.6000000000000001` for the double nearest 1.6: the
/// doubles in [1, 2) are twice as far apart as those in [0.5, 1).)
pub(super) fn duty_of(contact_ratio: f64) -> f64 {
    shift_units(contact_ratio, '0')
}

/// `ε = 1 + d`, on the shortest decimal of `d`: the inverse of [`duty_of`].
pub(super) fn contact_ratio_of(duty: f64) -> f64 {
    shift_units(duty, '1')
}

/// The number whose shortest decimal is that of `v ∈ [0, 2)` with its units digit replaced by
/// `digit`: `v ± 1` in decimal, rounded once.
fn shift_units(v: f64, digit: char) -> f64 {
    let s = format!("{v}");
    debug_assert!(s.starts_with('0') || s.starts_with('1'), "{s}");
    let shifted: String = std::iter::once(digit).chain(s.chars().skip(1)).collect();
    shifted.parse().expect("a decimal with its units digit changed is a decimal")
}
