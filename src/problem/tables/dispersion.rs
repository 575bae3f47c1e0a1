//! `[dispersion]`: the tolerances a Monte Carlo run draws (docs/design.md §1.6). Every
//! distribution is of a deviation: a magnitude (thrust misalignment, offsets, imbalance) has a
//! uniformly distributed direction; a scale is 1 + draw; a problem key is nominal + draw. The
//! support of each distribution is checked against what the quantity allows, so no draw can
//! leave it: a normal (unbounded) cannot scale an impulse or a mass — use `truncated_normal`.

use serde::Deserialize;

use crate::model::dispersion::{DispersionSpec, Estimator, KeyTolerance, Sampling, WindTolerance};
use crate::numerics::distribution::Distribution;
use crate::problem::check::num;
use crate::problem::error::{ProblemError, R};

/// The distributions a `[dispersion]` entry may name.
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DistributionKind {
    Normal,
    Uniform,
    TruncatedNormal,
    Rayleigh,
    HalfNormal,
}

/// `{ distribution = "...", sigma = …, low = …, high = … }`.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawDistribution {
    pub distribution: DistributionKind,
    #[serde(default)]
    pub sigma: Option<f64>,
    #[serde(default)]
    pub low: Option<f64>,
    #[serde(default)]
    pub high: Option<f64>,
}

#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RollAtIgnition {
    /// The rocket's imperfections point as the problem file says.
    Fixed,
    /// The rocket's roll orientation in the launcher is uniform in [0, 2π).
    Uniform,
}

#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum WindDirection {
    /// `x_mps`, `y_mps`, `z_mps` drawn on their own.
    PerAxis,
    /// A horizontal wind of speed `speed_mps` from a uniform direction.
    Uniform,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawWind {
    #[serde(default = "per_axis")]
    pub direction: WindDirection,
    #[serde(default)]
    pub x_mps: Option<RawDistribution>,
    #[serde(default)]
    pub y_mps: Option<RawDistribution>,
    #[serde(default)]
    pub z_mps: Option<RawDistribution>,
    #[serde(default)]
    pub speed_mps: Option<RawDistribution>,
}

fn per_axis() -> WindDirection {
    WindDirection::PerAxis
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawKey {
    /// Dotted numeric problem key.
    pub key: String,
    pub distribution: DistributionKind,
    #[serde(default)]
    pub sigma: Option<f64>,
    #[serde(default)]
    pub low: Option<f64>,
    #[serde(default)]
    pub high: Option<f64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawDispersion {
    #[serde(default = "one")]
    pub seed: u64,
    #[serde(default = "thousand")]
    pub samples: u64,
    #[serde(default = "one_percent")]
    pub max_failure_fraction: f64,
    #[serde(default = "fixed")]
    pub roll_at_ignition: RollAtIgnition,
    #[serde(default)]
    pub thrust_misalignment_rad: Option<RawDistribution>,
    #[serde(default)]
    pub thrust_offset_m: Option<RawDistribution>,
    #[serde(default)]
    pub dynamic_imbalance_rad: Option<RawDistribution>,
    #[serde(default)]
    pub cg_offset_m: Option<RawDistribution>,
    #[serde(default)]
    pub impulse_scale: Option<RawDistribution>,
    #[serde(default)]
    pub burn_time_scale: Option<RawDistribution>,
    #[serde(default)]
    pub drag_scale: Option<RawDistribution>,
    #[serde(default)]
    pub normal_force_scale: Option<RawDistribution>,
    #[serde(default)]
    pub launcher_frequency_scale: Option<RawDistribution>,
    #[serde(default)]
    pub launcher_damping_scale: Option<RawDistribution>,
    #[serde(default)]
    pub elevation_error_rad: Option<RawDistribution>,
    #[serde(default)]
    pub azimuth_error_rad: Option<RawDistribution>,
    #[serde(default)]
    pub wind: Option<RawWind>,
    #[serde(default, rename = "key")]
    pub keys: Vec<RawKey>,
    #[serde(default)]
    pub estimator: Estimator,
    #[serde(default)]
    pub sampling: RawSampling,
    #[serde(default)]
    pub scrambles: Option<u64>,
}

/// `dispersion.sampling`.
#[derive(Deserialize, Debug, Clone, Copy, Default, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RawSampling {
    #[default]
    Random,
    Sobol,
}

/// Independent scrambles of a Sobol' run unless `dispersion.scrambles` says otherwise: the
/// replicates of its intervals (t with 7 degrees of freedom: 2.36 against the normal 1.96).
pub const DEFAULT_SCRAMBLES: u64 = 8;
/// The range of `dispersion.scrambles`.
pub const SCRAMBLES_RANGE: (u64, u64) = (4, 256);

fn one() -> u64 {
    1
}
fn thousand() -> u64 {
    1000
}
fn one_percent() -> f64 {
    0.01
}
fn fixed() -> RollAtIgnition {
    RollAtIgnition::Fixed
}

/// The largest wind tolerance, m/s (a hurricane's gusts).
const WIND_MAX_MPS: f64 = 100.0;

/// Most samples a run may ask for.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// A distribution from its table, every parameter checked and named.
pub(crate) fn distribution(
    field: &str,
    kind: DistributionKind,
    sigma: Option<f64>,
    low: Option<f64>,
    high: Option<f64>,
) -> R<Distribution> {
    let need = |name: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            ProblemError::field(
                &format!("{field}.{name}"),
                format!("missing: a {} distribution needs {name}", kind_name(kind)),
            )
        })
    };
    let unused = |name: &str, v: Option<f64>| match v {
        Some(x) => Err(ProblemError::field(
            &format!("{field}.{name}"),
            format!(
                "value {}: a {} distribution has no {name}",
                num(x),
                kind_name(kind)
            ),
        )),
        None => Ok(()),
    };
    let d = match kind {
        DistributionKind::Normal | DistributionKind::Rayleigh | DistributionKind::HalfNormal => {
            unused("low", low)?;
            unused("high", high)?;
            let sigma = need("sigma", sigma)?;
            match kind {
                DistributionKind::Normal => Distribution::Normal { sigma },
                DistributionKind::Rayleigh => Distribution::Rayleigh { sigma },
                _ => Distribution::HalfNormal { sigma },
            }
        }
        DistributionKind::Uniform => {
            unused("sigma", sigma)?;
            Distribution::Uniform {
                low: need("low", low)?,
                high: need("high", high)?,
            }
        }
        DistributionKind::TruncatedNormal => Distribution::TruncatedNormal {
            sigma: need("sigma", sigma)?,
            low: need("low", low)?,
            high: need("high", high)?,
        },
    };
    d.validate().map_err(|e| {
        let sub = if e.0.starts_with("sigma") {
            "sigma"
        } else if e.0.contains("low") || e.0.starts_with("bounds") {
            "low"
        } else {
            ""
        };
        let f = if sub.is_empty() {
            field.to_string()
        } else {
            format!("{field}.{sub}")
        };
        ProblemError::field(&f, e.0)
    })?;
    Ok(d)
}

fn kind_name(k: DistributionKind) -> &'static str {
    match k {
        DistributionKind::Normal => "normal",
        DistributionKind::Uniform => "uniform",
        DistributionKind::TruncatedNormal => "truncated_normal",
        DistributionKind::Rayleigh => "rayleigh",
        DistributionKind::HalfNormal => "half_normal",
    }
}

fn raw(field: &str, r: &RawDistribution) -> R<Distribution> {
    distribution(field, r.distribution, r.sigma, r.low, r.high)
}

/// The size of a distribution's draws: σ, or the larger end of a bounded support.
fn spread(d: &Distribution) -> f64 {
    match *d {
        Distribution::Normal { sigma }
        | Distribution::Rayleigh { sigma }
        | Distribution::HalfNormal { sigma } => sigma,
        Distribution::Uniform { low, high } | Distribution::TruncatedNormal { low, high, .. } => {
            low.abs().max(high.abs())
        }
    }
}

/// A tolerance no hardware has is an input error (its samples would fly to non-finite
/// states): σ, or the larger end of a bounded support, at most `max`.
fn sized(field: &str, d: Distribution, max: f64) -> R<Distribution> {
    let size = spread(&d);
    if size > max {
        let what = match d {
            Distribution::Uniform { .. } | Distribution::TruncatedNormal { .. } => "low and high",
            _ => "sigma",
        };
        return Err(ProblemError::field(
            &format!("{field}.{}", if what == "sigma" { "sigma" } else { "high" }),
            format!(
                "{what} {} is beyond any tolerance of this quantity (allowed: at most {})",
                num(size),
                num(max)
            ),
        ));
    }
    Ok(d)
}

/// A magnitude with a uniform direction: its draws must be ≥ 0.
fn magnitude(field: &str, r: &Option<RawDistribution>, max: f64) -> R<Option<Distribution>> {
    let Some(r) = r else { return Ok(None) };
    let d = sized(field, raw(field, r)?, max)?;
    let (lo, _) = d.support();
    if lo < 0.0 {
        return Err(ProblemError::field(
            field,
            format!(
                "a {} distribution can draw a negative magnitude (allowed: draws ≥ 0; the direction is drawn uniformly on its own — use rayleigh or half_normal, or uniform/truncated_normal with low ≥ 0)",
                kind_name(r.distribution)
            ),
        ));
    }
    Ok(Some(d))
}

/// A relative deviation of a scale 1 + draw that must stay above `min_scale` (exclusive when
/// `strict`).
fn scale(field: &str, r: &Option<RawDistribution>, strict: bool) -> R<Option<Distribution>> {
    let Some(r) = r else { return Ok(None) };
    // A relative deviation: at most ×10 either way.
    let d = sized(field, raw(field, r)?, 10.0)?;
    let (lo, _) = d.support();
    let bad = if strict { lo <= -1.0 } else { lo < -1.0 };
    if bad {
        let allowed = if strict { "> 0" } else { "≥ 0" };
        let hint = match d {
            Distribution::Normal { sigma } => format!(
                "; a normal draw is unbounded — use distribution = \"truncated_normal\" with low > -1, e.g. low = {}, high = {}",
                num(-4.0 * sigma),
                num(4.0 * sigma)
            ),
            _ => String::new(),
        };
        return Err(ProblemError::field(
            field,
            format!(
                "the scale is 1 + draw and a {} distribution with support from {} can make it {} (allowed: scale {allowed}){hint}",
                kind_name(r.distribution),
                num(lo),
                if strict { "≤ 0" } else { "negative" },
            ),
        ));
    }
    Ok(Some(d))
}

/// An unbounded quantity (an aim error, a wind component).
fn free(field: &str, r: &Option<RawDistribution>, max: f64) -> R<Option<Distribution>> {
    r.as_ref()
        .map(|r| raw(field, r).and_then(|d| sized(field, d, max)))
        .transpose()
}

/// `[dispersion]` without its generic keys' nominal values and support checks, which need the
/// whole document ([`crate::problem::ProblemDoc::validate`] adds them).
pub(crate) fn build(d: &RawDispersion) -> R<(DispersionSpec, Vec<RawKey>)> {
    const F: &str = "dispersion";
    if d.samples == 0 || d.samples > MAX_SAMPLES {
        return Err(ProblemError::field(
            "dispersion.samples",
            format!(
                "value {} is outside the allowed range [1, {MAX_SAMPLES}]",
                d.samples
            ),
        ));
    }
    let mff = d.max_failure_fraction;
    if !(mff.is_finite() && (0.0..=1.0).contains(&mff)) {
        return Err(ProblemError::field(
            "dispersion.max_failure_fraction",
            format!("value {} is outside the allowed range [0, 1]", num(mff)),
        ));
    }
    let wind = match &d.wind {
        None => None,
        Some(w) => Some(match w.direction {
            WindDirection::PerAxis => {
                if let Some(s) = &w.speed_mps {
                    return Err(ProblemError::field(
                        "dispersion.wind.speed_mps",
                        format!(
                            "a {} speed is for direction = \"uniform\" (per-axis winds draw x_mps, y_mps, z_mps)",
                            kind_name(s.distribution)
                        ),
                    ));
                }
                WindTolerance::PerAxis {
                    x_mps: free("dispersion.wind.x_mps", &w.x_mps, WIND_MAX_MPS)?,
                    y_mps: free("dispersion.wind.y_mps", &w.y_mps, WIND_MAX_MPS)?,
                    z_mps: free("dispersion.wind.z_mps", &w.z_mps, WIND_MAX_MPS)?,
                }
            }
            WindDirection::Uniform => {
                for (name, v) in [
                    ("x_mps", &w.x_mps),
                    ("y_mps", &w.y_mps),
                    ("z_mps", &w.z_mps),
                ] {
                    if v.is_some() {
                        return Err(ProblemError::field(
                            &format!("dispersion.wind.{name}"),
                            "per-axis components are for direction = \"per_axis\" (a uniform direction draws speed_mps)",
                        ));
                    }
                }
                let speed = magnitude("dispersion.wind.speed_mps", &w.speed_mps, WIND_MAX_MPS)?
                    .ok_or_else(|| {
                        ProblemError::field(
                            "dispersion.wind.speed_mps",
                            "missing: a wind from a uniform direction needs its speed distribution",
                        )
                    })?;
                WindTolerance::UniformDirection { speed_mps: speed }
            }
        }),
    };
    let sampling = match (d.sampling, d.scrambles) {
        (RawSampling::Random, Some(k)) => {
            return Err(ProblemError::field(
                "dispersion.scrambles",
                format!("value {k}: scrambles are for dispersion.sampling = \"sobol\" (random draws have none)"),
            ))
        }
        (RawSampling::Random, None) => Sampling::Random,
        (RawSampling::Sobol, k) => {
            let k = k.unwrap_or(DEFAULT_SCRAMBLES);
            let (lo, hi) = SCRAMBLES_RANGE;
            if !(lo..=hi).contains(&k) {
                return Err(ProblemError::field(
                    "dispersion.scrambles",
                    format!("value {k} is outside the allowed range [{lo}, {hi}]"),
                ));
            }
            Sampling::Sobol {
                scrambles: k as usize,
            }
        }
    };
    let spec = DispersionSpec {
        estimator: d.estimator,
        sampling,
        seed: d.seed,
        samples: d.samples as usize,
        max_failure_fraction: mff,
        thrust_misalignment_rad: magnitude(
            &format!("{F}.thrust_misalignment_rad"),
            &d.thrust_misalignment_rad,
            0.2,
        )?,
        thrust_offset_m: magnitude(&format!("{F}.thrust_offset_m"), &d.thrust_offset_m, 1.0)?,
        dynamic_imbalance_rad: magnitude(
            &format!("{F}.dynamic_imbalance_rad"),
            &d.dynamic_imbalance_rad,
            0.2,
        )?,
        cg_offset_m: magnitude(&format!("{F}.cg_offset_m"), &d.cg_offset_m, 1.0)?,
        roll_at_ignition_uniform: d.roll_at_ignition == RollAtIgnition::Uniform,
        impulse_scale: scale(&format!("{F}.impulse_scale"), &d.impulse_scale, true)?,
        burn_time_scale: scale(&format!("{F}.burn_time_scale"), &d.burn_time_scale, true)?,
        drag_scale: scale(&format!("{F}.drag_scale"), &d.drag_scale, false)?,
        normal_force_scale: scale(
            &format!("{F}.normal_force_scale"),
            &d.normal_force_scale,
            false,
        )?,
        elevation_error_rad: free(
            &format!("{F}.elevation_error_rad"),
            &d.elevation_error_rad,
            0.5,
        )?,
        azimuth_error_rad: free(&format!("{F}.azimuth_error_rad"), &d.azimuth_error_rad, 0.5)?,
        launcher_frequency_scale: scale(
            &format!("{F}.launcher_frequency_scale"),
            &d.launcher_frequency_scale,
            true,
        )?,
        launcher_damping_scale: scale(
            &format!("{F}.launcher_damping_scale"),
            &d.launcher_damping_scale,
            false,
        )?,
        wind,
        keys: Vec::new(),
    };
    Ok((spec, d.keys.clone()))
}

/// One generic key's distribution (its support is checked against the key by the caller).
pub(crate) fn key_distribution(i: usize, k: &RawKey) -> R<Distribution> {
    distribution(
        &format!("dispersion.key[{i}]"),
        k.distribution,
        k.sigma,
        k.low,
        k.high,
    )
}

/// A generic key tolerance, once its nominal is known.
pub(crate) fn key_tolerance(key: &str, nominal: f64, distribution: Distribution) -> KeyTolerance {
    KeyTolerance {
        key: key.to_string(),
        nominal,
        distribution,
    }
}
