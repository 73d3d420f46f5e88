//! The stretch a spectrum is taken over, and the lines a row of `spectra.parquet` stores.
//!
//! The window is the latest `L` forcing periods of those recorded, `L` a whole number of wheel
//! revolutions `m = Z·P/2π` (so that the sidebands of a broken tooth, spaced `1/Z` of the mesh
//! order, fall on FFT bins), and, for a periodic orbit of period `p`, a whole number of `p` too:
//! `L` is the largest multiple of `lcm(p, m)` that was recorded, and every line of the orbit
//! lies on a bin. When `lcm(p, m)` periods were not recorded, or the run is not periodic, `L` is
//! the largest multiple of `m`.
//!
//! With `L` periods, bin `k` is at order `k / (L Z / m)` of the mesh frequency. The lines kept
//! are the bins at multiples of `1/Z` (every mesh harmonic and every sideband a faulty tooth
//! makes: the spectrum of the signal's time-synchronous average over the window's revolutions)
//! and, for a periodic window, the bins at multiples of the orbit's fundamental (its
//! subharmonics), which hold all of a periodic signal's energy.

use super::SignalError;

/// The stretch analysed: the latest `periods` forcing periods recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// Forcing periods `2π` in the window.
    pub periods: u64,
    /// One wheel revolution in forcing periods, `m`.
    pub revolution: u64,
    /// The orbit's period when the window holds a whole number of them.
    pub orbit_period: Option<u64>,
    /// FFT bins per order of the mesh frequency, `L Z / m`.
    pub bins_per_order: u64,
}

impl Window {
    /// The window over `recorded` periods of a gear whose wheel has `wheel_teeth` teeth and
    /// turns once in `revolution` forcing periods, for a run of period `period` (if periodic).
    pub fn choose(
        recorded: u64,
        revolution: u64,
        wheel_teeth: u32,
        period: Option<u64>,
    ) -> Result<Window, SignalError> {
        let whole = |unit: u64| recorded / unit * unit;
        let (periods, orbit_period) = match period.map(|p| (p, lcm(p, revolution))) {
            Some((p, l)) if l <= recorded => (whole(l), Some(p)),
            _ => (whole(revolution), None),
        };
        if periods == 0 {
            return Err(SignalError::TooShort { recorded, needed: revolution });
        }
        Ok(Window {
            periods,
            revolution,
            orbit_period,
            bins_per_order: periods / revolution * wheel_teeth as u64,
        })
    }

    /// Whole wheel revolutions in the window: the bins per `1/Z` of the mesh order.
    pub fn revolutions(&self) -> u64 {
        self.periods / self.revolution
    }

    /// Whether bin `k` is a stored line: a multiple of `1/Z` of the mesh order, or of the
    /// orbit's fundamental.
    pub fn is_line(&self, k: u64) -> bool {
        k.is_multiple_of(self.revolutions())
            || self.orbit_period.is_some_and(|p| k.is_multiple_of(self.periods / p))
    }

    /// Whether bin `k` is a mesh harmonic (order `n ≥ 1`) or one of its first-order sidebands
    /// (`n ± 1/Z`): what `fm4`'s difference signal leaves out.
    pub fn is_mesh_or_sideband(&self, k: u64) -> bool {
        let (b, q) = (self.bins_per_order, self.revolutions());
        // The nearest harmonic; a sideband sits q bins (1/Z of the order) to either side.
        let n = (k + b / 2) / b;
        let off = k.abs_diff(n * b);
        n >= 1 && (off == 0 || off == q)
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

fn lcm(a: u64, b: u64) -> u64 {
    a / gcd(a, b) * b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_period_three_orbit_on_a_fifty_tooth_wheel_takes_150_periods() {
        let w = Window::choose(1000, 50, 50, Some(3)).unwrap();
        assert_eq!((w.periods, w.orbit_period, w.bins_per_order, w.revolutions()), (900, Some(3), 900, 18));
        // Order 1/3 (bin 300) and 1/50 (bin 18) are lines; 1/150 (bin 6) is neither.
        assert!(w.is_line(300) && w.is_line(18) && !w.is_line(6));
        // Without room for lcm(p, m), or without a period: whole revolutions alone.
        let w = Window::choose(100, 50, 50, Some(3)).unwrap();
        assert_eq!((w.periods, w.orbit_period), (100, None));
        assert_eq!(Window::choose(49, 50, 50, None), Err(SignalError::TooShort { recorded: 49, needed: 50 }));
    }

    #[test]
    fn mesh_harmonics_and_their_first_sidebands() {
        let w = Window::choose(100, 50, 50, None).unwrap(); // 2 revolutions: 100 bins per order
        let picked: Vec<u64> = (0..=310).filter(|&k| w.is_mesh_or_sideband(k)).collect();
        assert_eq!(picked, [98, 100, 102, 198, 200, 202, 298, 300, 302]);
    }
}
