//! What an observer evaluates along a solution besides the state: the acceleration `x''` and
//! the elastic mesh force `k(τ) g(x, η)`, from the vector field itself (the one formula the
//! integrator uses, [`EquationOfMotion`]) with the meshing stiffness of the same realization.
//!
//! A [`Step`](crate::Step) hands an observer `(x, v)` anywhere on its interval but not the
//! stiffness in force; a [`FieldProbe`] regenerates it from the task's seed (the stream is a
//! function of the seed alone, so it is the integrator's, piece for piece) and evaluates the
//! field. Times must not decrease from one call to the next: the stream is generated in order.

use crate::gear::EquationOfMotion;
use crate::params::ModelParams;
use crate::stiffness::{Segment, StiffnessStream};

/// The vector field and the stiffness of one realization, evaluated at increasing times.
#[derive(Debug, Clone)]
pub struct FieldProbe {
    eom: EquationOfMotion,
    stream: StiffnessStream,
    piece: Segment,
}

impl FieldProbe {
    /// A probe of realization `seed`, for times from `t0` on. The parameters must be valid.
    pub fn new(params: &ModelParams, seed: u64, t0: f64) -> Self {
        let mut stream = StiffnessStream::starting_near(&params.stiffness, seed, t0);
        let mut piece = stream.next_segment();
        stream.advance(&mut piece, t0);
        FieldProbe { eom: EquationOfMotion::new(params), stream, piece }
    }

    /// The stiffness `k(τ)` at `t` (right-continuous, as the integrator has it).
    pub fn k(&mut self, t: f64) -> f64 {
        debug_assert!(t >= self.piece.start, "a probe's times must not decrease");
        self.stream.advance(&mut self.piece, t);
        self.piece.k
    }

    /// `x''` at `(t, x, v)`.
    pub fn acceleration(&mut self, t: f64, x: f64, v: f64) -> f64 {
        let k = self.k(t);
        self.eom.acceleration(t, x, v, k)
    }

    /// The elastic mesh force `k(t) g(x, η)` (nondimensional: in units of the reference
    /// stiffness times the length scale of `x`).
    pub fn elastic_force(&mut self, t: f64, x: f64) -> f64 {
        let k = self.k(t);
        self.eom.elastic_force(x, k)
    }

    /// The equation of motion the probe evaluates.
    pub fn equation(&self) -> &EquationOfMotion {
        &self.eom
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Gear, StiffnessParams};
    use gearbif_ode::System;

    /// The probe's `x''` is the integrator's vector field, bit for bit, on every piece of a
    /// noisy faulty stiffness (the gear is stepped through its switches as the integrator
    /// does), at grid times and right at each switch, where both take the new piece.
    #[test]
    fn the_probe_evaluates_the_integrators_vector_field() {
        let params = ModelParams {
            stiffness: StiffnessParams {
                sigma_delta_rel: Some(0.2),
                sigma_k: 0.1,
                fault: crate::FaultParams { teeth: vec![3], ..Default::default() },
                ..Default::default()
            },
            ..Default::default()
        };
        let seed = 7;
        let end = 400.0;
        let mut times: Vec<f64> = (0..4000).map(|i| i as f64 * 0.0137).collect();
        let pieces = StiffnessStream::pieces_until(&params.stiffness, seed, end);
        times.extend(pieces.iter().map(|p| p.start).filter(|&t| t > 0.0 && t < end));
        times.sort_by(f64::total_cmp);
        let mut gear = Gear::<2>::new(&params, seed, 0.0, 1.0);
        let mut probe = FieldProbe::new(&params, seed, 0.0);
        let mut t_switch = gear.next_time_event(0.0).unwrap();
        for (i, &t) in times.iter().enumerate() {
            while t_switch <= t {
                let _ = gear.apply_time_event(t_switch, &mut [0.0; 2]);
                t_switch = gear.next_time_event(t_switch).unwrap();
            }
            // Drive contact (x > 0), so the gear's mode is the probe's piece of g.
            let (x, v) = (0.3 + (i % 7) as f64 * 0.1, -0.5 + (i % 5) as f64 * 0.2);
            let mut dy = [0.0; 2];
            gear.rhs(t, &[x, v], &mut dy);
            assert_eq!(probe.acceleration(t, x, v).to_bits(), dy[1].to_bits(), "τ = {t}");
            assert_eq!(probe.k(t), gear.k());
            assert_eq!(probe.elastic_force(t, x), gear.k() * x);
            assert_eq!(Some(gear.k()), crate::stiffness::value_at(&pieces, t));
        }
    }
}
