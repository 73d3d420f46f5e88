//! Tolerances and step-control settings.

/// The largest `chatter_events` the guard can watch.
pub const MAX_CHATTER_EVENTS: usize = 64;

/// How the integrator chooses its steps. The defaults are those of Hairer's `dopri5`.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance: a step is accepted when its error is within `atol + rtol·|y|`.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// The first step; `None` estimates it as Hairer's `hinit` does.
    pub h0: Option<f64>,
    /// The largest step.
    pub h_max: f64,
    /// Take every step with this size (clipped only at events): for convergence studies.
    pub fixed_step: Option<f64>,
    /// Safety factor of the step-size controller.
    pub safety: f64,
    /// The smallest factor by which one step may shrink the next.
    pub fac_min: f64,
    /// The largest factor by which one step may grow the next.
    pub fac_max: f64,
    /// The PI (Gustafsson) controller's `β`; 0 gives the classic controller.
    pub beta: f64,
    /// Stop with [`crate::Status::MaxSteps`] after this many accepted steps.
    pub max_steps: u64,
    /// The interior points at which each step's event functions are checked, so that a double
    /// crossing inside a step is found: the step is cut into this many pieces.
    pub event_samples: usize,
    /// Chattering guard: `chatter_events` state events within `chatter_span` of time stop the
    /// integration with [`crate::Status::Chattering`].
    pub chatter_events: usize,
    /// See `chatter_events`.
    pub chatter_span: f64,
    /// Take a real step to each located state event (its time corrected by one Newton step)
    /// instead of reading the state there off the fourth-order dense output, whose error
    /// otherwise floors the accuracy near 1e-11. Off by default, which keeps the dense
    /// output's state; `gearbif_model::Integrator` turns it on.
    pub real_step_events: bool,
    /// Measure the step error (and the first step's estimate) on the leading `n` components
    /// only; the others ride along on the steps the leading ones choose. `None` controls all.
    /// A variational equation appended to a state then cannot steer the state's steps.
    pub error_components: Option<usize>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rtol: 1e-8,
            atol: 1e-8,
            h0: None,
            h_max: f64::INFINITY,
            fixed_step: None,
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 10.0,
            beta: 0.04,
            max_steps: u64::MAX,
            event_samples: 4,
            chatter_events: 64,
            chatter_span: 1e-6,
            real_step_events: false,
            error_components: None,
        }
    }
}

impl Options {
    /// Options with these tolerances and the default controller.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Options { rtol, atol, ..Options::default() }
    }

    /// Checks that every setting is usable; the message names the setting.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("{name} must be positive and finite, got {v}"))
            }
        };
        positive("rtol", self.rtol)?;
        positive("atol", self.atol)?;
        if let Some(h0) = self.h0 {
            positive("h0", h0)?;
        }
        if let Some(h) = self.fixed_step {
            positive("fixed_step", h)?;
        }
        if !(self.h_max > 0.0) {
            return Err(format!("h_max must be positive, got {}", self.h_max));
        }
        if !(self.safety > 0.0 && self.safety <= 1.0) {
            return Err(format!("safety must be in (0, 1], got {}", self.safety));
        }
        if !(self.fac_min > 0.0 && self.fac_min < 1.0) {
            return Err(format!("fac_min must be in (0, 1), got {}", self.fac_min));
        }
        if !(self.fac_max > 1.0 && self.fac_max.is_finite()) {
            return Err(format!("fac_max must be above 1, got {}", self.fac_max));
        }
        if !(0.0..0.2).contains(&self.beta) {
            return Err(format!("beta must be in [0, 0.2), got {}", self.beta));
        }
        if self.event_samples == 0 {
            return Err("event_samples must be at least 1".into());
        }
        if !(2..=MAX_CHATTER_EVENTS).contains(&self.chatter_events) {
            return Err(format!(
                "chatter_events must be in 2..={MAX_CHATTER_EVENTS}, got {}",
                self.chatter_events
            ));
        }
        if !(self.chatter_span >= 0.0 && self.chatter_span.is_finite()) {
            return Err(format!("chatter_span must be non-negative, got {}", self.chatter_span));
        }
        if self.error_components == Some(0) {
            return Err("error_components must be at least 1".into());
        }
        Ok(())
    }

    /// The number of leading components of an `n`-dimensional state that the step error
    /// covers.
    pub fn controlled(&self, n: usize) -> usize {
        self.error_components.map_or(n, |c| c.min(n))
    }
}
