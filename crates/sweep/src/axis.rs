//! The values of a sweep axis and the initial conditions, as pure functions of their spec.

use crate::seed::{uniform_stream, unit_interval};
use rand_core::Rng;
use serde::{Deserialize, Serialize};

/// The values of one sweep axis.
///
/// - `list = [v0, v1, …]`: these values, in this order;
/// - `linspace = [a, b, n]`: `n` evenly spaced values from `a` to `b`, both included, as NumPy's
///   `linspace` computes them: `i·step + a` with `step = (b − a)/(n − 1)`, the last exactly `b`
///   (`n = 1` gives `a`), so `[0.0, 0.4, 21]` gives the doubles of `0.0, 0.02, …, 0.4`;
/// - `logspace = [a, b, n]`: `10^x` for the `n` values `x` of `linspace = [a, b, n]`, so
///   `[-3, -1, 3]` is `0.001, 0.01, 0.1` (the exponents are decades, as in NumPy).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum AxisSpec {
    List(Vec<f64>),
    Linspace(f64, f64, u64),
    Logspace(f64, f64, u64),
}

/// The `i`-th of `n` evenly spaced values from `a` to `b`, both included, bit for bit as
/// `numpy.linspace(a, b, n)[i]`: NumPy multiplies `i` by `step = (b − a)/(n − 1)` and adds `a`
/// (one rounding each, no fused multiply-add), sets the last value to `b`, and where `step`
/// underflows to zero computes `(i/(n − 1))·(b − a) + a` instead.
pub fn linspace(a: f64, b: f64, n: u64, i: u64) -> f64 {
    if n <= 1 {
        return a;
    }
    if i + 1 >= n {
        return b;
    }
    let (div, delta, i) = ((n - 1) as f64, b - a, i as f64);
    let step = delta / div;
    if step == 0.0 { (i / div) * delta + a } else { i * step + a }
}

impl AxisSpec {
    /// How many values the axis has.
    pub fn len(&self) -> u64 {
        match self {
            AxisSpec::List(v) => v.len() as u64,
            AxisSpec::Linspace(_, _, n) | AxisSpec::Logspace(_, _, n) => *n,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The `i`-th value, `i < len()`.
    pub fn value(&self, i: u64) -> f64 {
        match self {
            AxisSpec::List(v) => v[i as usize],
            &AxisSpec::Linspace(a, b, n) => linspace(a, b, n, i),
            &AxisSpec::Logspace(a, b, n) => 10f64.powf(linspace(a, b, n, i)),
        }
    }

    /// All the values.
    pub fn values(&self) -> Vec<f64> {
        (0..self.len()).map(|i| self.value(i)).collect()
    }
}

/// The initial conditions `(x0, v0)` of a sweep.
///
/// - `list = [[x0, v0], …]`: these points, in this order;
/// - `grid = { x0 = [a, b, n], v0 = [c, d, m] }`: the `n × m` points of two `linspace`s, with
///   `v0` varying fastest;
/// - `random = { n, x0 = [a, b], v0 = [c, d] }`: `n` points drawn uniformly from the box, from
///   a ChaCha8 stream of the master seed (see [`crate::seed::random_initial`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum InitialSpec {
    List(Vec<[f64; 2]>),
    Grid { x0: (f64, f64, u64), v0: (f64, f64, u64) },
    Random { n: u64, x0: [f64; 2], v0: [f64; 2] },
}

impl InitialSpec {
    /// How many initial conditions there are (may overflow to `None`).
    pub fn checked_len(&self) -> Option<u64> {
        match self {
            InitialSpec::List(v) => Some(v.len() as u64),
            InitialSpec::Grid { x0, v0 } => x0.2.checked_mul(v0.2),
            InitialSpec::Random { n, .. } => Some(*n),
        }
    }

    pub fn len(&self) -> u64 {
        self.checked_len().unwrap_or(u64::MAX)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The `k`-th initial condition, `k < len()`. Random points depend on `master_seed` and `k`
    /// alone.
    pub fn point(&self, k: u64, master_seed: u64) -> (f64, f64) {
        match self {
            InitialSpec::List(v) => (v[k as usize][0], v[k as usize][1]),
            InitialSpec::Grid { x0, v0 } => {
                let (i, j) = (k / v0.2, k % v0.2);
                (linspace(x0.0, x0.1, x0.2, i), linspace(v0.0, v0.1, v0.2, j))
            }
            InitialSpec::Random { x0, v0, .. } => random_point(master_seed, k, *x0, *v0),
        }
    }
}

/// The `k`-th random initial condition: see [`crate::seed::random_initial`].
fn random_point(master_seed: u64, k: u64, x0: [f64; 2], v0: [f64; 2]) -> (f64, f64) {
    let mut rng = uniform_stream(master_seed);
    rng.set_word_pos(4 * k as u128);
    let ux = unit_interval(rng.next_u64());
    let uv = unit_interval(rng.next_u64());
    (x0[0] + (x0[1] - x0[0]) * ux, v0[0] + (v0[1] - v0[0]) * uv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_includes_both_ends_exactly() {
        let a = AxisSpec::Linspace(0.0, 0.4, 201);
        let v = a.values();
        assert_eq!((v.len(), v[0], v[200]), (201, 0.0, 0.4));
        assert!((v[100] - 0.2).abs() < 1e-16);
        assert_eq!(AxisSpec::Linspace(3.0, 5.0, 1).values(), [3.0]);
    }

    #[test]
    fn logspace_counts_decades() {
        let v = AxisSpec::Logspace(-3.0, -1.0, 3).values();
        for (got, want) in v.iter().zip([1e-3, 1e-2, 1e-1]) {
            assert!((got / want - 1.0).abs() < 1e-14, "{got} vs {want}");
        }
    }

    #[test]
    fn grid_varies_v0_fastest() {
        let g = InitialSpec::Grid { x0: (-12.0, 4.0, 3), v0: (-4.0, 4.0, 2) };
        let pts: Vec<_> = (0..g.len()).map(|k| g.point(k, 0)).collect();
        assert_eq!(pts, [(-12.0, -4.0), (-12.0, 4.0), (-4.0, -4.0), (-4.0, 4.0), (4.0, -4.0), (4.0, 4.0)]);
    }

    #[test]
    fn random_points_lie_in_the_box_and_depend_on_seed_and_index_only() {
        let r = InitialSpec::Random { n: 1000, x0: [-12.0, 4.0], v0: [-4.0, 4.0] };
        let pts: Vec<_> = (0..1000).map(|k| r.point(k, 7)).collect();
        assert!(pts.iter().all(|&(x, v)| (-12.0..4.0).contains(&x) && (-4.0..4.0).contains(&v)));
        // Random access agrees with reading the stream in order.
        let mut rng = uniform_stream(7);
        for &(x, v) in &pts {
            let (ux, uv) = (unit_interval(rng.next_u64()), unit_interval(rng.next_u64()));
            assert_eq!((x, v), (-12.0 + 16.0 * ux, -4.0 + 8.0 * uv));
        }
        assert_ne!(r.point(5, 7), r.point(5, 8));
        let mean_x = pts.iter().map(|p| p.0).sum::<f64>() / 1000.0;
        assert!((mean_x + 4.0).abs() < 0.5, "uniform on [-12, 4] has mean -4, got {mean_x}");
    }
}
