//! The tolerances of a lot of real rockets and of their launch — what a Monte Carlo run draws
//! for each sample — and what one draw does to a rocket, a launcher and a scenario.
//!
//! Two levels of variation:
//! - per **round** ([`RoundVariation`]): each rocket's own thrust misalignment, thrust-line
//!   offset, dynamic imbalance and lateral centre-of-mass offset (each a magnitude with a
//!   uniformly distributed direction about the body axis), its roll orientation in the launcher
//!   at ignition, and its impulse, burn-time, drag and normal-force scales;
//! - per **sample** ([`LaunchVariation`]): the aim (quadrant elevation and azimuth errors), the
//!   launcher's natural-frequency and damping tolerances, and a steady wind.
//!
//! A single-rocket scenario has one round per sample; a salvo's sample is one ripple.

use nalgebra::Vector3;

use super::aero::AeroModel;
use super::imperfection::Imperfection;
use super::rocket::Rocket;
use super::ModelError;
use crate::numerics::distribution::Distribution;

/// A steady wind drawn per sample, added to the problem's wind (earth frame E).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WindTolerance {
    /// Each earth-frame component drawn on its own (x downrange at azimuth 0, y right, z down).
    PerAxis {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        x_mps: Option<Distribution>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        y_mps: Option<Distribution>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        z_mps: Option<Distribution>,
    },
    /// A horizontal wind of drawn speed from a uniformly distributed direction.
    UniformDirection { speed_mps: Distribution },
}

/// How the statistics of a run are estimated from its flights (docs/design.md §1.6.2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Estimator {
    /// The statistics of the flown pattern.
    #[default]
    Plain,
    /// The flown pattern's statistics corrected by the linear surrogate's error on the same
    /// draws: stat(y) − (stat(ŷ) − stat_ref(ŷ)) (a control variate with β = 1).
    ControlVariate,
}

impl Estimator {
    pub fn is_plain(&self) -> bool {
        *self == Estimator::Plain
    }

    pub fn name(self) -> &'static str {
        match self {
            Estimator::Plain => "plain",
            Estimator::ControlVariate => "control_variate",
        }
    }
}

/// How the draws are made (docs/design.md §1.6.2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// Independent pseudo-random draws (xoshiro streams per sample).
    #[default]
    Random,
    /// Randomised quasi-Monte Carlo: `scrambles` independently Owen-scrambled Sobol'
    /// sequences, sample i being point i / scrambles of scramble i mod scrambles, every
    /// coordinate through its distribution's inverse CDF.
    Sobol { scrambles: usize },
}

impl Sampling {
    pub fn is_random(&self) -> bool {
        *self == Sampling::Random
    }

    pub fn name(self) -> &'static str {
        match self {
            Sampling::Random => "random",
            Sampling::Sobol { .. } => "sobol",
        }
    }
}

/// The fewest samples the control-variate estimator accepts (its bootstrap needs a pattern to
/// resample; below this the surrogate's correction is itself noise).
pub const MIN_SAMPLES_CONTROL_VARIATE: usize = 16;
/// The fewest points each Sobol' scramble must hold: its statistics are the replicates an
/// interval is formed from, and a scramble's CEP (a median) carries an O(1/m) bias.
pub const MIN_POINTS_PER_SCRAMBLE: usize = 16;

/// The `[dispersion]` section: what is drawn, how, and how many samples.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DispersionSpec {
    /// Seed of every random stream of the run; sample i's draws are a pure function of
    /// (seed, i).
    pub seed: u64,
    /// Default number of samples.
    pub samples: usize,
    /// The run fails (non-zero exit) when more than this fraction of samples cannot fly.
    pub max_failure_fraction: f64,
    /// Per round: angular thrust misalignment magnitude, rad (direction uniform).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust_misalignment_rad: Option<Distribution>,
    /// Per round: thrust-line offset from the axis at the thrust point, m (direction uniform).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust_offset_m: Option<Distribution>,
    /// Per round: dynamic-imbalance angle of the principal axis, rad (direction uniform).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamic_imbalance_rad: Option<Distribution>,
    /// Per round: lateral offset of the centre of mass, m (direction uniform).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cg_offset_m: Option<Distribution>,
    /// Per round: the rocket's roll orientation in the launcher at ignition uniform in
    /// [0, 2π) — turns every body-fixed imperfection, including the problem's own.
    pub roll_at_ignition_uniform: bool,
    /// Per round: relative deviations (the scale is 1 + draw).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub impulse_scale: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub burn_time_scale: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag_scale: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal_force_scale: Option<Distribution>,
    /// Per sample: aim errors, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elevation_error_rad: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub azimuth_error_rad: Option<Distribution>,
    /// Per sample: relative deviation of every launcher natural frequency (scale 1 + draw).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub launcher_frequency_scale: Option<Distribution>,
    /// Per sample: relative deviation of every launcher damping ratio (scale 1 + draw).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub launcher_damping_scale: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<WindTolerance>,
    /// Per sample: any numeric problem key, drawn about its nominal value.
    pub keys: Vec<KeyTolerance>,
    /// How the statistics are estimated (`dispersion.estimator`).
    #[serde(default, skip_serializing_if = "Estimator::is_plain")]
    pub estimator: Estimator,
    /// How the draws are made (`dispersion.sampling`, `dispersion.scrambles`).
    #[serde(default, skip_serializing_if = "Sampling::is_random")]
    pub sampling: Sampling,
}

impl DispersionSpec {
    /// A spec that draws nothing (seed 1, one sample, plain random).
    pub fn empty() -> DispersionSpec {
        DispersionSpec {
            seed: 1,
            samples: 1,
            max_failure_fraction: 0.0,
            thrust_misalignment_rad: None,
            thrust_offset_m: None,
            dynamic_imbalance_rad: None,
            cg_offset_m: None,
            roll_at_ignition_uniform: false,
            impulse_scale: None,
            burn_time_scale: None,
            drag_scale: None,
            normal_force_scale: None,
            elevation_error_rad: None,
            azimuth_error_rad: None,
            launcher_frequency_scale: None,
            launcher_damping_scale: None,
            wind: None,
            keys: Vec::new(),
            estimator: Estimator::Plain,
            sampling: Sampling::Random,
        }
    }

    /// Check that `n` samples suffice for the estimator and the sampling; `field` names where
    /// the count came from (`--n`, `design.montecarlo.n`).
    pub fn check_samples(&self, n: usize, field: &str) -> Result<(), String> {
        if self.estimator == Estimator::ControlVariate && n < MIN_SAMPLES_CONTROL_VARIATE {
            return Err(format!(
                "{field} {n}: dispersion.estimator = \"control_variate\" needs at least {MIN_SAMPLES_CONTROL_VARIATE} samples"
            ));
        }
        if let Sampling::Sobol { scrambles } = self.sampling {
            let min = scrambles * MIN_POINTS_PER_SCRAMBLE;
            if n < min {
                return Err(format!(
                    "{field} {n}: dispersion.sampling = \"sobol\" with dispersion.scrambles = {scrambles} needs at least {min} samples ({MIN_POINTS_PER_SCRAMBLE} per scramble: the scrambles are the replicates of its intervals)"
                ));
            }
        }
        Ok(())
    }

    /// A warning when `n` samples do not give each Sobol' scramble a power of two of points
    /// (the sequence's balance properties hold for 2^k points).
    pub fn sampling_warning(&self, n: usize) -> Option<String> {
        match self.sampling {
            Sampling::Sobol { scrambles } if !n.is_multiple_of(scrambles) || !(n / scrambles).is_power_of_two() => Some(format!(
                "{n} samples over dispersion.scrambles = {scrambles} do not give every scramble a power of two of Sobol' points (balanced at 2^k: e.g. {} samples)",
                scrambles * (n / scrambles).max(1).next_power_of_two()
            )),
            _ => None,
        }
    }
}

/// A numeric problem key drawn about its nominal value: value = nominal + draw.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KeyTolerance {
    /// Dotted key, e.g. `rocket.mass_ignition_kg`.
    pub key: String,
    pub nominal: f64,
    pub distribution: Distribution,
}

/// The draws of one round.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RoundVariation {
    pub misalignment_rad: f64,
    pub misalignment_dir_rad: f64,
    pub thrust_offset_m: f64,
    pub thrust_offset_dir_rad: f64,
    pub imbalance_rad: f64,
    pub imbalance_dir_rad: f64,
    pub cg_offset_m: f64,
    pub cg_offset_dir_rad: f64,
    pub roll_rad: f64,
    pub impulse_scale: f64,
    pub burn_time_scale: f64,
    pub drag_scale: f64,
    pub normal_force_scale: f64,
}

impl Default for RoundVariation {
    fn default() -> Self {
        RoundVariation {
            misalignment_rad: 0.0,
            misalignment_dir_rad: 0.0,
            thrust_offset_m: 0.0,
            thrust_offset_dir_rad: 0.0,
            imbalance_rad: 0.0,
            imbalance_dir_rad: 0.0,
            cg_offset_m: 0.0,
            cg_offset_dir_rad: 0.0,
            roll_rad: 0.0,
            impulse_scale: 1.0,
            burn_time_scale: 1.0,
            drag_scale: 1.0,
            normal_force_scale: 1.0,
        }
    }
}

/// The draws of one sample that act on the launch as a whole.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LaunchVariation {
    pub elevation_error_rad: f64,
    pub azimuth_error_rad: f64,
    pub frequency_scale: f64,
    pub damping_scale: f64,
    pub wind_mps: [f64; 3],
}

impl Default for LaunchVariation {
    fn default() -> Self {
        LaunchVariation {
            elevation_error_rad: 0.0,
            azimuth_error_rad: 0.0,
            frequency_scale: 1.0,
            damping_scale: 1.0,
            wind_mps: [0.0; 3],
        }
    }
}

impl Imperfection {
    /// The imperfection of the same rocket rolled by `roll` about its axis: every body-fixed
    /// lateral vector turns by `roll` in the body y–z plane. The misalignment's lateral thrust
    /// direction is (α_z, −α_y) (Cochran 1980 eq. A-6) and the principal axis's is (μ₃, −μ₂)
    /// (Fig. C.4, to first order); the offsets are (y, z).
    pub fn rolled(&self, roll: f64) -> Imperfection {
        if roll == 0.0 {
            return *self;
        }
        let (s, c) = roll.sin_cos();
        let turn = |y: f64, z: f64| (c * y - s * z, s * y + c * z);
        let (tz, ty_neg) = turn(self.alpha_z, -self.alpha_y);
        let (m3, m2_neg) = turn(self.mu3, -self.mu2);
        let (oy, oz) = turn(self.offset_y, self.offset_z);
        let (gy, gz) = turn(self.cg_offset_y, self.cg_offset_z);
        Imperfection {
            alpha_y: -ty_neg,
            alpha_z: tz,
            offset_y: oy,
            offset_z: oz,
            mu2: -m2_neg,
            mu3: m3,
            cg_offset_y: gy,
            cg_offset_z: gz,
        }
    }
}

impl RoundVariation {
    /// The drawn imperfection on its own: each magnitude m along its direction φ, as the
    /// components (m cos φ, m sin φ) of Cochran's pairs (α_y, α_z), (μ₂, μ₃), the thrust-line
    /// offset (y, z) and the centre-of-mass offset (y, z).
    pub fn imperfection(&self) -> Imperfection {
        let pair = |m: f64, dir: f64| {
            let (s, c) = dir.sin_cos();
            (m * c, m * s)
        };
        let (ay, az) = pair(self.misalignment_rad, self.misalignment_dir_rad);
        let (oy, oz) = pair(self.thrust_offset_m, self.thrust_offset_dir_rad);
        let (m2, m3) = pair(self.imbalance_rad, self.imbalance_dir_rad);
        let (gy, gz) = pair(self.cg_offset_m, self.cg_offset_dir_rad);
        Imperfection {
            alpha_y: ay,
            alpha_z: az,
            offset_y: oy,
            offset_z: oz,
            mu2: m2,
            mu3: m3,
            cg_offset_y: gy,
            cg_offset_z: gz,
        }
    }

    /// True when the round is the nominal rocket.
    pub fn is_identity(&self) -> bool {
        *self == RoundVariation::default()
    }
}

impl Rocket {
    /// This rocket with one round's draws: its own imperfection plus the drawn one, all turned
    /// by the drawn roll orientation; the thrust curve scaled in impulse and burn time
    /// ([`crate::model::thrust::ThrustCurve::scaled`]); drag and normal force scaled.
    pub fn varied(&self, v: &RoundVariation) -> Result<Rocket, ModelError> {
        if v.is_identity() {
            return Ok(self.clone());
        }
        let mut r = self.clone();
        r.imperfection = self.imperfection.plus(&v.imperfection()).rolled(v.roll_rad);
        if v.impulse_scale != 1.0 || v.burn_time_scale != 1.0 {
            match &self.staging {
                // Every stage's motor varies as one (the lot's propellant).
                Some(s) => {
                    let scaled = s.scaled(v.impulse_scale, v.burn_time_scale)?;
                    r.thrust = scaled.combined_curve()?;
                    r.staging = Some(Box::new(scaled));
                }
                None => r.thrust = self.thrust.scaled(v.impulse_scale, v.burn_time_scale)?,
            }
            // Tabulated mass properties follow the stretched burn.
            if let (Some(h), true) = (&self.mass_history, v.burn_time_scale != 1.0) {
                r.mass_history = Some(Box::new(h.stretched(v.burn_time_scale)?));
            }
        }
        if v.drag_scale != 1.0 || v.normal_force_scale != 1.0 {
            r.aero = self
                .aero
                .with_tolerances(v.drag_scale, v.normal_force_scale);
            if let Some(s) = r.staging.as_mut() {
                for st in s.stages.iter_mut() {
                    if let Some(a) = st.aero.as_mut() {
                        *a = a.with_tolerances(v.drag_scale, v.normal_force_scale);
                    }
                }
            }
        }
        Ok(r)
    }
}

impl LaunchVariation {
    /// The wind as a vector.
    pub fn wind(&self) -> Vector3<f64> {
        Vector3::from(self.wind_mps)
    }

    pub fn is_identity(&self) -> bool {
        *self == LaunchVariation::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rolling_by_a_full_turn_or_zero_changes_nothing_and_keeps_magnitudes() {
        let im = Imperfection {
            alpha_y: 0.01,
            alpha_z: -0.003,
            offset_y: 0.001,
            offset_z: 0.0,
            mu2: 0.002,
            mu3: 0.001,
            cg_offset_y: 0.0,
            cg_offset_z: 0.0005,
        };
        assert_eq!(im.rolled(0.0), im);
        let full = im.rolled(2.0 * std::f64::consts::PI);
        assert_relative_eq!(full.alpha_y, im.alpha_y, epsilon = 1e-15);
        assert_relative_eq!(full.mu3, im.mu3, epsilon = 1e-15);
        let q = im.rolled(0.7);
        assert_relative_eq!(
            q.alpha_y.hypot(q.alpha_z),
            im.alpha_y.hypot(im.alpha_z),
            epsilon = 1e-15
        );
        assert_relative_eq!(q.cg_offset_y.hypot(q.cg_offset_z), 0.0005, epsilon = 1e-15);
        // A quarter turn takes the lateral thrust direction (α_z, −α_y) = (0, −α) to (α, 0):
        // α_y = α becomes α_z = α.
        let a = Imperfection {
            alpha_y: 0.01,
            ..Imperfection::default()
        }
        .rolled(std::f64::consts::FRAC_PI_2);
        assert_relative_eq!(a.alpha_z, 0.01, epsilon = 1e-15);
        assert_relative_eq!(a.alpha_y, 0.0, epsilon = 1e-15);
    }

    #[test]
    fn drawn_pairs_have_the_drawn_magnitude() {
        let v = RoundVariation {
            misalignment_rad: 0.002,
            misalignment_dir_rad: 1.0,
            cg_offset_m: 0.0003,
            cg_offset_dir_rad: -2.0,
            ..RoundVariation::default()
        };
        let im = v.imperfection();
        assert_relative_eq!(im.alpha_y.hypot(im.alpha_z), 0.002, epsilon = 1e-16);
        assert_relative_eq!(
            im.cg_offset_y.hypot(im.cg_offset_z),
            0.0003,
            epsilon = 1e-16
        );
        assert!(RoundVariation::default().is_identity());
    }
}
