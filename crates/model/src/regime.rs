//! The impact regime of a response (SPEC §10), the first thing a gear-rattle study reads off:
//! do the teeth separate, and do they reach the back flank?

use serde::{Deserialize, Serialize};

/// How the teeth meet over a stretch of trajectory, from the smallest `x` it reaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// `x > 0` throughout: the drive flanks stay in contact.
    NoImpact,
    /// `x ≤ 0` occurs but never `x < −η`: the teeth separate and strike the drive flank again,
    /// never the back flank.
    SingleSided,
    /// `x < −η` occurs: the teeth cross the gap and strike the back flank too.
    DoubleSided,
}

impl Regime {
    /// Every regime, in order of severity.
    pub const ALL: [Regime; 3] = [Regime::NoImpact, Regime::SingleSided, Regime::DoubleSided];

    /// The regime of a response whose smallest displacement (over the continuous trajectory,
    /// not only its strobe points) is `x_min`, with backlash `η`. This one definition serves the
    /// tasks of a sweep and the continued orbits alike.
    pub fn of(x_min: f64, eta: f64) -> Regime {
        if x_min > 0.0 {
            Regime::NoImpact
        } else if x_min < -eta {
            Regime::DoubleSided
        } else {
            Regime::SingleSided
        }
    }

    /// The name the `regime` column uses.
    pub fn as_str(self) -> &'static str {
        match self {
            Regime::NoImpact => "no-impact",
            Regime::SingleSided => "single-sided",
            Regime::DoubleSided => "double-sided",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_edges_belong_to_the_gap() {
        let eta = 10.0;
        assert_eq!(Regime::of(1e-9, eta), Regime::NoImpact);
        assert_eq!(Regime::of(0.0, eta), Regime::SingleSided, "touching x = 0 separates the teeth");
        assert_eq!(Regime::of(-eta, eta), Regime::SingleSided, "touching x = −η is no impact yet");
        assert_eq!(Regime::of(-eta - 1e-9, eta), Regime::DoubleSided);
        assert_eq!(Regime::ALL.map(Regime::as_str), ["no-impact", "single-sided", "double-sided"]);
    }
}
