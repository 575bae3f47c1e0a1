//! `[environment]`: atmosphere, wind, gravity and the ground below the pivot.

use nalgebra::Vector3;
use serde::Deserialize;

use crate::model::atmosphere::Atmosphere;
use crate::model::environment::{earth_rotation_ned, Environment, Ground};
use crate::model::gravity::{Gravity, G0};
use crate::problem::check::{check, closed, open_positive};
use crate::problem::error::{ProblemError, R};

/// `environment.atmosphere`.
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum AtmosphereKind {
    /// Constant density and temperature (Cochran 1980 App. C).
    #[default]
    Constant,
    /// US Standard Atmosphere 1976.
    Us1976,
}

/// `environment.gravity`.
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum GravityKind {
    #[default]
    Flat,
    InverseSquare,
    /// Flat earth, the magnitude falling with height as g (R/(R + h))².
    FlatInverseSquare,
    None,
}

/// `environment.ground`.
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum GroundKind {
    #[default]
    Plane,
    Sphere,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawEnvironment {
    #[serde(default)]
    pub atmosphere: AtmosphereKind,
    /// Constant atmosphere only (default sea level).
    #[serde(default)]
    pub density_kgm3: Option<f64>,
    #[serde(default)]
    pub temperature_k: Option<f64>,
    /// US 1976 only.
    #[serde(default)]
    pub site_altitude_m: Option<f64>,
    #[serde(default)]
    pub wind_mps: [f64; 3],
    #[serde(default)]
    pub gravity: GravityKind,
    #[serde(default = "g0")]
    pub g_mps2: f64,
    #[serde(default)]
    pub pivot_height_m: f64,
    /// "plane" (flat earth) or "sphere" (with inverse-square gravity).
    #[serde(default)]
    pub ground: GroundKind,
    /// The earth turns under the flight (Coriolis, and centrifugal with inverse-square
    /// gravity); E is then north-east-down at `latitude_deg`.
    #[serde(default)]
    pub earth_rotation: bool,
    #[serde(default)]
    pub latitude_deg: Option<f64>,
}

impl Default for RawEnvironment {
    fn default() -> Self {
        RawEnvironment {
            atmosphere: AtmosphereKind::Constant,
            density_kgm3: None,
            temperature_k: None,
            site_altitude_m: None,
            wind_mps: [0.0; 3],
            gravity: GravityKind::Flat,
            g_mps2: g0(),
            pivot_height_m: 0.0,
            ground: GroundKind::Plane,
            earth_rotation: false,
            latitude_deg: None,
        }
    }
}

fn sea_level_density() -> f64 {
    1.225
}
fn sea_level_temperature() -> f64 {
    288.15
}
fn g0() -> f64 {
    G0
}

pub(crate) fn build(e: RawEnvironment) -> R<Environment> {
    // A key of the other model is ignored (a warning says so when the file itself gives it:
    // `problem::warnings`); it must still be a sensible number.
    let atmosphere = match e.atmosphere {
        AtmosphereKind::Constant => {
            if let Some(h) = e.site_altitude_m {
                check("environment.site_altitude_m", h, closed(-500.0, 80_000.0))?;
            }
            Atmosphere::Constant {
                density_kgm3: check(
                    "environment.density_kgm3",
                    e.density_kgm3.unwrap_or_else(sea_level_density),
                    open_positive(100.0),
                )?,
                // Air between 50 K and 2000 K (the coldest mesopause is ~120 K).
                temperature_k: check(
                    "environment.temperature_k",
                    e.temperature_k.unwrap_or_else(sea_level_temperature),
                    closed(50.0, 2000.0),
                )?,
            }
        }
        AtmosphereKind::Us1976 => {
            if let Some(d) = e.density_kgm3 {
                check("environment.density_kgm3", d, open_positive(100.0))?;
            }
            if let Some(t) = e.temperature_k {
                check("environment.temperature_k", t, closed(50.0, 2000.0))?;
            }
            Atmosphere::Standard1976 {
                site_altitude_m: check(
                    "environment.site_altitude_m",
                    e.site_altitude_m.unwrap_or(0.0),
                    closed(-500.0, 80_000.0),
                )?,
            }
        }
    };
    for (i, w) in e.wind_mps.iter().enumerate() {
        check(
            &format!("environment.wind_mps[{i}]"),
            *w,
            closed(-500.0, 500.0),
        )?;
    }
    let g = check("environment.g_mps2", e.g_mps2, closed(0.0, 100.0))?;
    let gravity = match e.gravity {
        GravityKind::Flat => Gravity::Flat { g },
        GravityKind::InverseSquare => Gravity::InverseSquare { g_surface: g },
        GravityKind::FlatInverseSquare => Gravity::Vertical { g_surface: g },
        GravityKind::None => Gravity::None,
    };
    // A spherical ground needs the central gravity whose centre it shares.
    let ground = match (e.ground, e.gravity) {
        (GroundKind::Plane, _) => Ground::Plane,
        (GroundKind::Sphere, GravityKind::InverseSquare) => Ground::Sphere,
        (GroundKind::Sphere, other) => {
            return Err(ProblemError::field(
                "environment.ground",
                format!(
                    "\"sphere\" needs environment.gravity = \"inverse_square\" (the gravity of a spherical earth), not \"{}\"",
                    match other {
                        GravityKind::Flat => "flat",
                        GravityKind::None => "none",
                        GravityKind::InverseSquare => "inverse_square",
                        GravityKind::FlatInverseSquare => "flat_inverse_square",
                    }
                ),
            ))
        }
    };
    let earth_rotation_radps = match (e.earth_rotation, e.latitude_deg) {
        (true, Some(lat)) => Some(earth_rotation_ned(
            check("environment.latitude_deg", lat, closed(-90.0, 90.0))?.to_radians(),
        )),
        (true, None) => {
            return Err(ProblemError::field(
                "environment.latitude_deg",
                "missing: a rotating earth needs the launch latitude (degrees, north positive)",
            ))
        }
        (false, Some(lat)) => {
            // Ignored without rotation (a warning says so when the file gives it).
            check("environment.latitude_deg", lat, closed(-90.0, 90.0))?;
            None
        }
        (false, None) => None,
    };
    let env = Environment {
        atmosphere,
        wind_mps: Vector3::from(e.wind_mps),
        gravity,
        // The ground plane is below (or at) the pivot: a pivot below ground starts the rocket
        // underground.
        pivot_height_m: check(
            "environment.pivot_height_m",
            e.pivot_height_m,
            closed(0.0, 10_000.0),
        )?,
        ground,
        earth_rotation_radps,
    };
    Ok(env)
}
