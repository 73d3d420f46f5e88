//! Seeds: every random number of a job derives from its master seed by the fixed functions
//! here, never from threads, shards or the order in which tasks run.
//!
//! - Task `i` gets [`task_seed`]`(master, i)`: the `(i + 1)`-th output of a SplitMix64
//!   generator started at `master` (Steele, Lea & Flood 2014), computed directly.
//!   The task seed keys the model's stiffness streams (ChaCha8, streams 0 and 1).
//! - Random initial conditions come from ChaCha8 keyed by `master` (`seed_from_u64`), on
//!   stream [`INITIAL_STREAM`]; point `k` takes the stream's 64-bit words `2k` and `2k + 1`
//!   (for `x0` and `v0`), each mapped to `[0, 1)` by its top 53 bits.

use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

/// SplitMix64's increment, the golden ratio in 64-bit fixed point.
pub const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The ChaCha8 stream of the master seed that random initial conditions are drawn from.
pub const INITIAL_STREAM: u64 = 2;

/// SplitMix64's output function (the finaliser of MurmurHash3, variant 13).
pub fn splitmix64_mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of task `task_id`: `mix(master + (task_id + 1)·γ)`, the `(task_id + 1)`-th output
/// of SplitMix64 seeded with `master`.
pub fn task_seed(master: u64, task_id: u64) -> u64 {
    splitmix64_mix(master.wrapping_add(task_id.wrapping_add(1).wrapping_mul(GOLDEN_GAMMA)))
}

/// The stream that random initial conditions are drawn from.
pub fn uniform_stream(master: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(master);
    rng.set_stream(INITIAL_STREAM);
    rng
}

/// A 64-bit word to `[0, 1)`: its top 53 bits times `2^-53`.
pub fn unit_interval(word: u64) -> f64 {
    (word >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The `k`-th random initial condition of a job with this master seed, uniform in
/// `[x0[0], x0[1]) × [v0[0], v0[1])`.
pub fn random_initial(master: u64, k: u64, x0: [f64; 2], v0: [f64; 2]) -> (f64, f64) {
    crate::InitialSpec::Random { n: k + 1, x0, v0 }.point(k, master)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn task_seeds_are_the_splitmix64_sequence() {
        // Reference outputs of SplitMix64 seeded with 1234567 (as in Vigna's splitmix64.c).
        let want = [6457827717110365317u64, 3203168211198807973, 9817491932198370423, 4593380528125082431];
        let got: Vec<u64> = (0..4).map(|i| task_seed(1234567, i)).collect();
        assert_eq!(got, want);
    }

    #[test]
    fn unit_interval_spans_zero_to_below_one() {
        assert_eq!(unit_interval(0), 0.0);
        assert!(unit_interval(u64::MAX) < 1.0);
        assert_eq!(unit_interval(1 << 63), 0.5);
    }
}
