//! ISO 6336-1:2019's internal dynamic factor by Method B (clause 6.5), for a pair described by
//! the model's own stiffness and mass, so that it can be read beside the model's mesh force.
//!
//! The model's two-level stiffness gives ISO's quantities directly: the single stiffness `c′`
//! (one pair in contact) is `k_min`, the mean mesh stiffness `c_γα` is the cycle's mean
//! `d k_max + (1 − d) k_min`, and the relative mass per unit face width times the face width is
//! the equivalent mass `m_e`. Per unit face width, as ISO writes them, `c′ f / (K_A F_t / b)` is
//! `k_min f / (K_A F_t)`: the face width cancels from `B_p`, `B_f` and `B_k` and enters only the
//! lower limit `N_S` of the main resonance range, through the specific loading `K_A F_t / b`.
//!
//! - resonance speed (Formula (6)): `n_E1 = 30000/(π z1) √(c_γα / m_red)`, which in whole-face
//!   SI units is `60 / (2π z1) √(c_γα b / (m_red b))`, the model's `n_res` with `k_max`
//!   replaced by the mean stiffness;
//! - resonance ratio `N = n1 / n_E1` (Formula (9)); `N_S = 0.5 + 0.35 √(K_A F_t / (100 b))`
//!   below 100 N/mm of specific loading, else 0.85 (Formulae (11), (12));
//! - `B_p = c′ f_pb,eff / (K_A F_t/b)`, `B_f = c′ f_fα,eff / (K_A F_t/b)`,
//!   `B_k = |1 − c′ C_a / (K_A F_t/b)|` (Formulae (15)–(17), with `K_γ = 1`: one mesh);
//! - subcritical `N ≤ N_S`: `K_v = N (C_v1 B_p + C_v2 B_f + C_v3 B_k) + 1` (13), (14); main
//!   resonance `N_S < N ≤ 1.15`: `K_v = C_v1 B_p + C_v2 B_f + C_v4 B_k + 1` (20); supercritical
//!   `N ≥ 1.5`: `K_v = C_v5 B_p + C_v6 B_f + C_v7` (21); in between, linear in `N` (22);
//! - `C_v1 … C_v7` from Table 8 for the total contact ratio `ε_γ` (for a spur pair `ε_α`).
//!
//! [`KvMethodB::kv`] returns the formulae's value; ISO's floor (`K_v < 1` is taken as 1, 6.3) is
//! applied where a pair's scales record it (`IsoScales::kv`), its cap (`K_v > 2` outside
//! resonance is set to 2 for rating, 6.2.6) is left to the reader (`docs/model.md`).

/// The inputs of Method B for one pair, in the units ISO uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KvMethodB {
    /// `z1`, the pinion's teeth.
    pub z_pinion: u32,
    /// The total contact ratio `ε_γ` (`ε_α` for a spur pair).
    pub contact_ratio: f64,
    /// `c′`, N/(mm·µm).
    pub single_stiffness: f64,
    /// `c_γα`, N/(mm·µm).
    pub mean_stiffness: f64,
    /// `m_red`, kg/mm.
    pub reduced_mass: f64,
    /// `F_t / b`, N/mm: the nominal tangential load per unit face width.
    pub line_load: f64,
    /// `K_A`.
    pub application_factor: f64,
    /// `f_pb,eff`, µm.
    pub pitch_deviation_um: f64,
    /// `f_fα,eff`, µm.
    pub profile_deviation_um: f64,
    /// `C_a` (or `C_ay` after running-in), µm.
    pub tip_relief_um: f64,
}

/// The factors `C_v1 … C_v7` of ISO 6336-1:2019, Table 8.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CvFactors {
    pub cv: [f64; 7],
}

impl CvFactors {
    /// Table 8 for the total contact ratio `eps` (> 1).
    pub fn of(eps: f64) -> CvFactors {
        let (cv2, cv3, cv4, cv6) = if eps <= 2.0 {
            (0.34, 0.23, 0.90, 0.47)
        } else {
            (
                0.57 / (eps - 0.3),
                0.096 / (eps - 1.56),
                (0.57 - 0.05 * eps) / (eps - 1.44),
                0.12 / (eps - 1.74),
            )
        };
        let cv7 = if eps <= 1.5 {
            0.75
        } else if eps <= 2.5 {
            0.125 * (std::f64::consts::PI * (eps - 2.0)).sin() + 0.875
        } else {
            1.0
        };
        CvFactors { cv: [0.32, cv2, cv3, cv4, 0.47, cv6, cv7] }
    }
}

impl KvMethodB {
    /// `n_E1 = 30000/(π z1) √(c_γα / m_red)`, rpm (Formula (6)).
    pub fn resonance_speed_rpm(&self) -> f64 {
        30000.0 / (std::f64::consts::PI * self.z_pinion as f64)
            * (self.mean_stiffness / self.reduced_mass).sqrt()
    }

    /// `K_A F_t / b`, N/mm (with `K_γ = 1`).
    fn specific_load(&self) -> f64 {
        self.application_factor * self.line_load
    }

    /// The lower limit `N_S` of the main resonance range (Formulae (11), (12)).
    pub fn n_s(&self) -> f64 {
        let w = self.specific_load();
        if w < 100.0 { 0.5 + 0.35 * (w / 100.0).sqrt() } else { 0.85 }
    }

    /// `(B_p, B_f, B_k)` (Formulae (15)–(17)).
    pub fn b_factors(&self) -> (f64, f64, f64) {
        let w = self.specific_load();
        let c = self.single_stiffness;
        (
            c * self.pitch_deviation_um / w,
            c * self.profile_deviation_um / w,
            (1.0 - c * self.tip_relief_um / w).abs(),
        )
    }

    /// `K_v` at the resonance ratio `n` (Formulae (13), (20), (21), (22)).
    pub fn kv_at_ratio(&self, n: f64) -> f64 {
        let c = CvFactors::of(self.contact_ratio).cv;
        let (bp, bf, bk) = self.b_factors();
        let resonance = c[0] * bp + c[1] * bf + c[3] * bk + 1.0;
        let supercritical = c[4] * bp + c[5] * bf + c[6];
        if n <= self.n_s() {
            n * (c[0] * bp + c[1] * bf + c[2] * bk) + 1.0
        } else if n <= 1.15 {
            resonance
        } else if n < 1.5 {
            supercritical + (resonance - supercritical) / 0.35 * (1.5 - n)
        } else {
            supercritical
        }
    }

    /// `K_v` at the pinion speed `n1` (rpm): [`KvMethodB::kv_at_ratio`] of `n1 / n_E1`.
    pub fn kv(&self, n1_rpm: f64) -> f64 {
        self.kv_at_ratio(n1_rpm / self.resonance_speed_rpm())
    }
}
