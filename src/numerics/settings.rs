//! Integrator settings: the method and its error-control tolerances (validated by
//! [`super::integrate`] on every call), and the pair a problem carries.

/// Integration method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Adaptive Dormand–Prince 5(4) controlled by [`Tolerances`].
    DormandPrince,
    /// Adaptive Dormand–Prince 8(5,3) (Hairer's DOP853) controlled by [`Tolerances`].
    Dop853,
    /// Fixed-step classic RK4. The last step is shortened to land exactly on `t_end`
    /// (a remainder below 1e-9 steps is absorbed into the previous step).
    Rk4 { step: f64 },
}

/// Error-control settings (used by [`Method::DormandPrince`] and [`Method::Dop853`]; always
/// validated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance, must be ≥ 10·ε (≈ 2.2e-15) and finite.
    pub rtol: f64,
    /// Absolute tolerance, must be > 0 and finite.
    pub atol: f64,
    /// Initial step; 0 => automatic (Hairer's starting-step algorithm). Clamped to `[h_min, h_max]`.
    pub h_initial: f64,
    /// Maximum step (may be `f64::INFINITY`).
    pub h_max: f64,
    /// Minimum step; a controller-proposed step below it gives [`NumericsError::StepCollapse`](super::NumericsError::StepCollapse).
    /// (The final step clipped to land on `t_end` may be shorter.)
    pub h_min: f64,
    /// Maximum number of attempted steps (accepted + rejected).
    pub max_steps: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-9,
            atol: 1e-12,
            h_initial: 0.0,
            h_max: f64::INFINITY,
            h_min: 1e-14,
            max_steps: 1_000_000,
        }
    }
}

impl Tolerances {
    /// Default settings with the given relative and absolute tolerances.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Tolerances {
            rtol,
            atol,
            ..Tolerances::default()
        }
    }
}

/// The integrator a problem selects: method and tolerances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorSettings {
    pub method: Method,
    pub tolerances: Tolerances,
    /// The tolerances of the short contact phases (detent, guidance, tip-off): the state they
    /// leave at end of guidance is carried to impact with the whole range as its lever, so a
    /// problem may fly them tighter than the free flight for a few more steps.
    pub contact: Tolerances,
}

impl IntegratorSettings {
    /// One method and one set of tolerances for every phase.
    pub fn uniform(method: Method, tolerances: Tolerances) -> IntegratorSettings {
        IntegratorSettings {
            method,
            tolerances,
            contact: tolerances,
        }
    }

    /// The settings of the contact phases: the same method at [`IntegratorSettings::contact`].
    pub fn for_contact(&self) -> IntegratorSettings {
        IntegratorSettings {
            tolerances: self.contact,
            ..*self
        }
    }
}
