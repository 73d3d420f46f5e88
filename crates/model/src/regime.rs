//! The contact regime of a response (SPEC §10), from the lowest `x` it reaches.
//!
//! One definition for every table that reports a regime (the continued orbits of
//! `gearbif continue` and the response features of `gearbif run`), so the two always agree.

use serde::{Deserialize, Serialize};

/// Which flanks of the teeth a response touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// `x > 0` throughout: the teeth never separate.
    NoImpact,
    /// The teeth separate (`x ≤ 0` occurs) but the back flank is never reached (`x ≥ −η`).
    SingleSided,
    /// The back flank is reached: `x < −η` occurs.
    DoubleSided,
}

impl Regime {
    /// The regime of a response whose smallest `x` over the continuous trajectory is `x_min`,
    /// with backlash `η`. The edges belong to the gap, as in [`crate::Contact::of`].
    pub fn of(x_min: f64, eta: f64) -> Regime {
        if x_min > 0.0 {
            Regime::NoImpact
        } else if x_min >= -eta {
            Regime::SingleSided
        } else {
            Regime::DoubleSided
        }
    }

    /// The spelling of the `regime` columns.
    pub fn as_str(self) -> &'static str {
        match self {
            Regime::NoImpact => "no-impact",
            Regime::SingleSided => "single-sided",
            Regime::DoubleSided => "double-sided",
        }
    }
}

/// [`Regime::of`] as a function: the regime of a response with smallest `x` equal to `x_min`.
pub fn regime(x_min: f64, eta: f64) -> Regime {
    Regime::of(x_min, eta)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_edges_belong_to_the_gap() {
        assert_eq!(regime(1e-12, 10.0), Regime::NoImpact);
        assert_eq!(regime(0.0, 10.0), Regime::SingleSided);
        assert_eq!(regime(-10.0, 10.0), Regime::SingleSided);
        assert_eq!(regime(-10.0 - 1e-12, 10.0), Regime::DoubleSided);
        assert_eq!(Regime::DoubleSided.as_str(), "double-sided");
    }
}
