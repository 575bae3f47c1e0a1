//! The problem-file schema as plain serde structs. Units are in the key names; every table
//! rejects unknown keys. Defaults are the documented ones of the README.

use serde::Deserialize;

use super::validate::ProblemError;

pub fn deserialize(value: &toml::Table, source: &str) -> Result<RawProblem, ProblemError> {
    let v = toml::Value::Table(value.clone());
    serde_path_to_error::deserialize(v).map_err(|e| path_error(e, source))
}

/// A schema error naming the dotted field.
pub fn path_error(e: serde_path_to_error::Error<toml::de::Error>, source: &str) -> ProblemError {
    {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = inner.message().to_string();
        let mut field = if path == "." { String::new() } else { path };
        // For a missing field serde reports the enclosing table; name the field itself.
        if let Some(name) = msg
            .strip_prefix("missing field `")
            .and_then(|rest| rest.split_once('`'))
            .map(|(name, _)| name)
        {
            field = if field.is_empty() {
                name.to_string()
            } else {
                format!("{field}.{name}")
            };
        }
        ProblemError {
            field,
            message: format!("{source}: {msg}"),
        }
    }
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawProblem {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    pub rocket: RawRocket,
    #[serde(default)]
    pub imperfections: RawImperfections,
    pub launcher: RawLauncher,
    #[serde(default)]
    pub environment: RawEnvironment,
    pub launch: RawLaunch,
    pub end: RawEnd,
    #[serde(default)]
    pub integrator: RawIntegrator,
    #[serde(default)]
    pub analysis: RawAnalysis,
    #[serde(default)]
    pub design: Option<RawDesign>,
}

/// `[design]`: what `launchopt solve` may change and what it minimises.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawDesign {
    /// A measure name (see `[analysis]`; for a salvo problem one of `SalvoMeasure`); the
    /// objective is its ratio to the rigid launcher. Default "angular" ("exit_attitude" for a
    /// salvo).
    #[serde(default)]
    pub objective: Option<String>,
    /// "none", "shortcut" (default) or "sampled" RMS over the imperfection direction; not
    /// used by salvo problems, whose ripples draw their own imperfections.
    #[serde(default)]
    pub robust: Option<String>,
    #[serde(default = "one_u64")]
    pub seed: u64,
    /// Size of the space-filling global sample.
    #[serde(default = "twenty_four")]
    pub samples: u64,
    /// Objective evaluations allowed per local refinement.
    #[serde(default = "forty")]
    pub local_evaluations: u64,
    /// At most this many basins are refined.
    #[serde(default = "six")]
    pub max_basins: u64,
    #[serde(rename = "variable")]
    pub variables: Vec<RawVariable>,
    #[serde(default)]
    pub constraints: RawConstraints,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawVariable {
    /// Dotted numeric problem key, e.g. "launcher.frequency_hz".
    pub key: String,
    pub min: f64,
    pub max: f64,
    /// Optional grid: the variable takes values min + k·step.
    #[serde(default)]
    pub step: Option<f64>,
}

#[derive(Deserialize, Debug, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct RawConstraints {
    #[serde(default)]
    pub max_launcher_deflection_rad: Option<f64>,
    #[serde(default)]
    pub max_launcher_rate_radps: Option<f64>,
    #[serde(default)]
    pub min_eog_speed_mps: Option<f64>,
    #[serde(default)]
    pub max_tipoff_angle_rad: Option<f64>,
    /// Largest torsional stiffness K = I_ref (2πf)² of any free launcher axis, N·m/rad.
    #[serde(default)]
    pub max_stiffness_nm_per_rad: Option<f64>,
}

fn one_u64() -> u64 {
    1
}
fn twenty_four() -> u64 {
    24
}
fn forty() -> u64 {
    40
}
fn six() -> u64 {
    6
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawAnalysis {
    /// "psi_w", "gamma", "angular", "lateral", "y" or "z".
    #[serde(default = "psi_w")]
    pub measure: String,
    /// "none" (the file's imperfection direction), "shortcut" (two-flight RMS over a uniform
    /// direction) or "sampled" (RMS over `directions` equally spaced directions).
    #[serde(default = "none")]
    pub robust: String,
    #[serde(default = "sixteen")]
    pub directions: u64,
}

impl Default for RawAnalysis {
    fn default() -> Self {
        RawAnalysis {
            measure: psi_w(),
            robust: none(),
            directions: sixteen(),
        }
    }
}

fn psi_w() -> String {
    "psi_w".into()
}
fn none() -> String {
    "none".into()
}
fn sixteen() -> u64 {
    16
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawRocket {
    pub mass_ignition_kg: f64,
    pub mass_burnout_kg: f64,
    pub inertia_axial_ignition_kgm2: f64,
    pub inertia_axial_burnout_kgm2: f64,
    pub inertia_transverse_ignition_kgm2: f64,
    pub inertia_transverse_burnout_kgm2: f64,
    pub cg_ignition_from_nose_m: f64,
    pub cg_burnout_from_nose_m: f64,
    pub thrust_point_from_nose_m: f64,
    #[serde(default)]
    pub nozzle_exit_from_nose_m: Option<f64>,
    pub length_m: f64,
    #[serde(default)]
    pub jet_damping: bool,
    pub thrust: RawThrust,
    pub aero: RawAero,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawThrust {
    #[serde(default)]
    pub time_s: Option<Vec<f64>>,
    #[serde(default)]
    pub force_n: Option<Vec<f64>>,
    /// RASP `.eng` file, relative to the problem file.
    #[serde(default)]
    pub eng_file: Option<String>,
    /// Multiplies the thrust values.
    #[serde(default = "one")]
    pub scale: f64,
    /// Multiplies the time base.
    #[serde(default = "one")]
    pub time_scale: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawAero {
    pub reference_area_m2: f64,
    pub reference_length_m: f64,
    /// Mach breakpoints of the normal-force, damping and centre-of-pressure tables.
    pub mach: Vec<f64>,
    pub normal_force_slope_per_rad: Vec<f64>,
    pub pitch_damping_cmq: Vec<f64>,
    pub cp_from_nose_m: Vec<f64>,
    /// Mach breakpoints of the axial-force table.
    pub axial_mach: Vec<f64>,
    pub axial_force_coeff: Vec<f64>,
    #[serde(default)]
    pub roll_damping_clp: f64,
}

#[derive(Deserialize, Debug, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct RawImperfections {
    #[serde(default)]
    pub thrust_misalignment_y_rad: f64,
    #[serde(default)]
    pub thrust_misalignment_z_rad: f64,
    #[serde(default)]
    pub thrust_offset_y_m: f64,
    #[serde(default)]
    pub thrust_offset_z_m: f64,
    #[serde(default)]
    pub imbalance_mu2_rad: f64,
    #[serde(default)]
    pub imbalance_mu3_rad: f64,
    /// Lateral offset of the centre of mass from the geometric axis (Christensen & Richardson
    /// 1977 r₁), body y and z, m.
    #[serde(default)]
    pub mass_offset_y_m: f64,
    #[serde(default)]
    pub mass_offset_z_m: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawLauncher {
    #[serde(default = "pivot")]
    pub kind: String,
    pub mass_kg: f64,
    /// Which rotational axes are free: any of "pitch", "yaw"; [] is a rigid launcher.
    pub free_axes: Vec<String>,
    /// Pitch and yaw inertia about the pivot (each overridable), kg·m².
    #[serde(default)]
    pub inertia_kgm2: Option<f64>,
    #[serde(default)]
    pub inertia_pitch_kgm2: Option<f64>,
    #[serde(default)]
    pub inertia_yaw_kgm2: Option<f64>,
    pub inertia_roll_kgm2: f64,
    /// Unloaded natural frequency of both axes (each overridable), Hz.
    #[serde(default)]
    pub frequency_hz: Option<f64>,
    #[serde(default)]
    pub frequency_pitch_hz: Option<f64>,
    #[serde(default)]
    pub frequency_yaw_hz: Option<f64>,
    #[serde(default)]
    pub damping_ratio: Option<f64>,
    #[serde(default)]
    pub damping_ratio_pitch: Option<f64>,
    #[serde(default)]
    pub damping_ratio_yaw: Option<f64>,
    pub pivot_to_cg_m: f64,
    pub detent_force_n: f64,
    pub guidance_length_m: f64,
    #[serde(default)]
    pub spin_at_eog_hz: Option<f64>,
    #[serde(default)]
    pub twist_m_per_rev: Option<f64>,
    #[serde(default)]
    pub roll_at_eog_rad: f64,
    #[serde(default)]
    pub tipoff_length_m: f64,
    #[serde(default)]
    pub tipoff_pivot_from_nose_m: Option<f64>,
    #[serde(default = "yes")]
    pub start_in_equilibrium: bool,
    /// "unloaded" (the frequency of the launcher alone) or "loaded" (launcher plus the rocket
    /// at its ignition position).
    #[serde(default = "unloaded")]
    pub frequency_basis: String,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawEnvironment {
    #[serde(default = "constant")]
    pub atmosphere: String,
    #[serde(default = "sea_level_density")]
    pub density_kgm3: f64,
    #[serde(default = "sea_level_temperature")]
    pub temperature_k: f64,
    #[serde(default)]
    pub site_altitude_m: f64,
    #[serde(default)]
    pub wind_mps: [f64; 3],
    #[serde(default = "flat")]
    pub gravity: String,
    #[serde(default = "g0")]
    pub g_mps2: f64,
    #[serde(default)]
    pub pivot_height_m: f64,
}

impl Default for RawEnvironment {
    fn default() -> Self {
        RawEnvironment {
            atmosphere: constant(),
            density_kgm3: sea_level_density(),
            temperature_k: sea_level_temperature(),
            site_altitude_m: 0.0,
            wind_mps: [0.0; 3],
            gravity: flat(),
            g_mps2: g0(),
            pivot_height_m: 0.0,
        }
    }
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawLaunch {
    pub elevation_deg: f64,
    #[serde(default)]
    pub azimuth_deg: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawEnd {
    /// "time", "range" or "impact".
    pub condition: String,
    #[serde(default)]
    pub time_s: Option<f64>,
    #[serde(default)]
    pub range_m: Option<f64>,
    #[serde(default = "max_time")]
    pub max_time_s: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawIntegrator {
    #[serde(default = "dopri5")]
    pub method: String,
    #[serde(default = "rtol")]
    pub rtol: f64,
    #[serde(default = "atol")]
    pub atol: f64,
    #[serde(default)]
    pub rk4_step_s: Option<f64>,
    #[serde(default)]
    pub h_max_s: Option<f64>,
    #[serde(default = "max_steps")]
    pub max_steps: u64,
}

impl Default for RawIntegrator {
    fn default() -> Self {
        RawIntegrator {
            method: dopri5(),
            rtol: rtol(),
            atol: atol(),
            rk4_step_s: None,
            h_max_s: None,
            max_steps: max_steps(),
        }
    }
}

fn unloaded() -> String {
    "unloaded".into()
}
fn one() -> f64 {
    1.0
}
fn yes() -> bool {
    true
}
fn pivot() -> String {
    "pivot".into()
}
fn constant() -> String {
    "constant".into()
}
fn flat() -> String {
    "flat".into()
}
fn dopri5() -> String {
    "dopri5".into()
}
fn sea_level_density() -> f64 {
    1.225
}
fn sea_level_temperature() -> f64 {
    288.15
}
fn g0() -> f64 {
    crate::model::environment::G0
}
fn max_time() -> f64 {
    600.0
}
fn rtol() -> f64 {
    1e-8
}
fn atol() -> f64 {
    1e-9
}
fn max_steps() -> u64 {
    1_000_000
}
