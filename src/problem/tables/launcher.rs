//! `[launcher]`: the launcher kind (`kind = "pivot" | "vehicle"`) and its table.

use nalgebra::Vector3;
use serde::Deserialize;

use crate::model::launcher::{
    spring_from_frequency, PartBody, PivotAxis, PivotLauncher, SpringAxis, VehicleLauncher,
};
use crate::model::rocket::Rocket;
use crate::problem::check::{check, closed, non_negative, open_positive, positive};
use crate::problem::error::{ProblemError, R};

/// `launcher.kind`.
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum LauncherKind {
    /// Cochran's pivot launcher (the default).
    #[default]
    Pivot,
    /// Christensen & Richardson's multiple launcher on a vehicle.
    Vehicle,
}

/// A pivot launcher axis in `launcher.free_axes`.
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PivotAxisName {
    Pitch,
    Yaw,
}

impl PivotAxisName {
    fn name(&self) -> &'static str {
        match self {
            PivotAxisName::Pitch => "pitch",
            PivotAxisName::Yaw => "yaw",
        }
    }
}

/// A vehicle launcher axis in `launcher.free_axes`.
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum VehicleAxisName {
    Yaw,
    VehiclePitch,
    PodPitch,
}

impl VehicleAxisName {
    fn name(&self) -> &'static str {
        match self {
            VehicleAxisName::Yaw => "yaw",
            VehicleAxisName::VehiclePitch => "vehicle_pitch",
            VehicleAxisName::PodPitch => "pod_pitch",
        }
    }
}

/// What a pivot launcher's frequency refers to (`launcher.frequency_basis`).
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum FrequencyBasis {
    /// The launcher alone (docs/design.md §3).
    #[default]
    Unloaded,
    /// The launcher plus the rocket at ignition, I_L + I_T + m d².
    Loaded,
}

/// `[launcher]` with `kind = "pivot"`.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawPivot {
    pub mass_kg: f64,
    /// Which rotational axes are free; [] is a rigid launcher.
    pub free_axes: Vec<PivotAxisName>,
    /// Pitch and yaw inertia about the pivot (each overridable), kg·m².
    #[serde(default)]
    pub inertia_kgm2: Option<f64>,
    #[serde(default)]
    pub inertia_pitch_kgm2: Option<f64>,
    #[serde(default)]
    pub inertia_yaw_kgm2: Option<f64>,
    /// Roll inertia about the launch axis, kg·m². The pivot launcher's roll is locked (Cochran
    /// 1980 §3.2), so it enters only through the yaw inertia at a pitch angle θ,
    /// I_yaw cos²θ + I_roll sin²θ (a relative change below θ²); optional, 0 when absent.
    #[serde(default)]
    pub inertia_roll_kgm2: Option<f64>,
    /// Natural frequency of both axes (each overridable), Hz.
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
    /// The rocket's centre of mass at ignition aft of the pivot along the launch axis, m (the
    /// one tube on the launch axis; not with `[tubes]`).
    #[serde(default)]
    pub pivot_to_cg_m: Option<f64>,
    #[serde(default = "yes")]
    pub start_in_equilibrium: bool,
    #[serde(default)]
    pub frequency_basis: FrequencyBasis,
}

/// `[launcher]` with `kind = "vehicle"`.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RawVehicle {
    /// Any of "yaw", "vehicle_pitch", "pod_pitch"; [] is a rigid launcher.
    pub free_axes: Vec<VehicleAxisName>,
    pub damping_ratio: f64,
    /// Vehicle (sprung mass) pitch inertia about the pitch centre I_B, and its frequency
    /// √(K_B/I_B)/2π.
    pub vehicle_pitch_inertia_kgm2: f64,
    pub vehicle_pitch_frequency_hz: f64,
    /// System yaw inertia with every tube loaded, and the yaw frequency on it.
    pub system_yaw_inertia_loaded_kgm2: f64,
    pub yaw_frequency_hz: f64,
    /// Loaded natural frequency of the pod on the base: K = I_pod,loaded (2π f)².
    pub pod_frequency_loaded_hz: f64,
    /// Empty pod: mass, centre of mass (pod frame from the trunnion: x along the tubes, y
    /// right, z down in the pod plane), pitch inertia about the trunnion, yaw inertia about
    /// its centre of mass.
    pub pod_mass_empty_kg: f64,
    pub pod_cm_m: [f64; 3],
    pub pod_pitch_inertia_empty_kgm2: f64,
    pub pod_yaw_inertia_empty_kgm2: f64,
    /// Trunnion from the vehicle pitch centre (x downrange, z down), m.
    pub trunnion_m: [f64; 3],
    #[serde(default = "yes")]
    pub start_in_equilibrium: bool,
}

/// The launcher table of either kind.
#[derive(Debug, Clone)]
pub enum RawLauncher {
    Pivot(RawPivot),
    Vehicle(RawVehicle),
}

impl RawLauncher {
    pub fn start_in_equilibrium(&self) -> bool {
        match self {
            RawLauncher::Pivot(p) => p.start_in_equilibrium,
            RawLauncher::Vehicle(v) => v.start_in_equilibrium,
        }
    }
}

fn yes() -> bool {
    true
}

/// `[launcher]` with `kind = "pivot"`; `first_cg_from_pivot_m` places the first round's
/// centre of mass for a frequency given on the loaded basis.
pub(crate) fn pivot(l: &RawPivot, rocket: &Rocket, first_cg_from_pivot_m: f64) -> R<PivotLauncher> {
    let mut free_pitch = false;
    let mut free_yaw = false;
    for (i, a) in l.free_axes.iter().enumerate() {
        let slot = match a {
            PivotAxisName::Pitch => &mut free_pitch,
            PivotAxisName::Yaw => &mut free_yaw,
        };
        if *slot {
            return Err(ProblemError::field(
                &format!("launcher.free_axes[{i}]"),
                format!("axis '{}' is listed twice", a.name()),
            ));
        }
        *slot = true;
    }
    let per_axis = |both: Option<f64>,
                    one: Option<f64>,
                    key_both: &str,
                    key_one: &str|
     -> R<Option<(f64, String)>> {
        match (one, both) {
            (Some(v), _) => Ok(Some((v, key_one.to_string()))),
            (None, Some(v)) => Ok(Some((v, key_both.to_string()))),
            (None, None) => Ok(None),
        }
    };
    let axis = |name: &str,
                free: bool,
                inertia: Option<(f64, String)>,
                freq: Option<(f64, String)>,
                zeta: Option<(f64, String)>|
     -> R<PivotAxis> {
        let (i, ik) = inertia.ok_or_else(|| {
            ProblemError::field(
                &format!("launcher.inertia_{name}_kgm2"),
                "missing (give launcher.inertia_kgm2 or the per-axis key)",
            )
        })?;
        // From a gram·m² (a bare rail) to 1e9 kg·m² (a ship's deck), 1 mHz to 10 kHz: beyond,
        // the launcher is a free body or the state overflows.
        let inertia_kgm2 = check(&ik, i, closed(1e-6, 1e9))?;
        let (frequency_hz, damping_ratio) = if free {
            let (f, fk) = freq.ok_or_else(|| {
                ProblemError::field(
                    &format!("launcher.frequency_{name}_hz"),
                    format!("missing: the {name} axis is free, so it needs a natural frequency (give launcher.frequency_hz or the per-axis key)"),
                )
            })?;
            let f = check(&fk, f, closed(1e-3, 10_000.0))?;
            let z = match zeta {
                Some((z, zk)) => check(&zk, z, closed(0.0, 10.0))?,
                None => 0.0,
            };
            (f, z)
        } else {
            // A locked axis ignores frequency and damping, but they must still be numbers.
            if let Some((f, fk)) = freq {
                check(&fk, f, non_negative())?;
            }
            if let Some((z, zk)) = zeta {
                check(&zk, z, closed(0.0, 10.0))?;
            }
            (0.0, 0.0)
        };
        Ok(PivotAxis {
            free,
            inertia_kgm2,
            frequency_hz,
            damping_ratio,
            reference_inertia_kgm2: inertia_kgm2,
        })
    };
    let pitch = axis(
        "pitch",
        free_pitch,
        per_axis(
            l.inertia_kgm2,
            l.inertia_pitch_kgm2,
            "launcher.inertia_kgm2",
            "launcher.inertia_pitch_kgm2",
        )?,
        per_axis(
            l.frequency_hz,
            l.frequency_pitch_hz,
            "launcher.frequency_hz",
            "launcher.frequency_pitch_hz",
        )?,
        per_axis(
            l.damping_ratio,
            l.damping_ratio_pitch,
            "launcher.damping_ratio",
            "launcher.damping_ratio_pitch",
        )?,
    )?;
    let yaw = axis(
        "yaw",
        free_yaw,
        per_axis(
            l.inertia_kgm2,
            l.inertia_yaw_kgm2,
            "launcher.inertia_kgm2",
            "launcher.inertia_yaw_kgm2",
        )?,
        per_axis(
            l.frequency_hz,
            l.frequency_yaw_hz,
            "launcher.frequency_hz",
            "launcher.frequency_yaw_hz",
        )?,
        per_axis(
            l.damping_ratio,
            l.damping_ratio_yaw,
            "launcher.damping_ratio",
            "launcher.damping_ratio_yaw",
        )?,
    )?;
    // A shared key overridden on both axes is unused, but it must still be a sensible number.
    for (key, shared, pitch_key, yaw_key, range) in [
        (
            "launcher.inertia_kgm2",
            l.inertia_kgm2,
            l.inertia_pitch_kgm2,
            l.inertia_yaw_kgm2,
            positive(),
        ),
        (
            "launcher.frequency_hz",
            l.frequency_hz,
            l.frequency_pitch_hz,
            l.frequency_yaw_hz,
            non_negative(),
        ),
        (
            "launcher.damping_ratio",
            l.damping_ratio,
            l.damping_ratio_pitch,
            l.damping_ratio_yaw,
            closed(0.0, 10.0),
        ),
    ] {
        if let (Some(v), Some(_), Some(_)) = (shared, pitch_key, yaw_key) {
            check(key, v, range)?;
        }
    }
    // The frequency's reference inertia: the launcher alone, or with the rocket at ignition
    // (I_T + m d² about the pivot axis, the rocket's CG being d = pivot_to_cg_m from O).
    let (mut pitch, mut yaw) = (pitch, yaw);
    match l.frequency_basis {
        FrequencyBasis::Unloaded => {}
        FrequencyBasis::Loaded => {
            // The first round's rocket at ignition, its CG d from the pivot O.
            let d = first_cg_from_pivot_m;
            let extra = rocket.inertia_transverse_kgm2.ignition + rocket.mass_kg.ignition * d * d;
            pitch.reference_inertia_kgm2 += extra;
            yaw.reference_inertia_kgm2 += extra;
        }
    }
    Ok(PivotLauncher {
        mass_kg: check("launcher.mass_kg", l.mass_kg, positive())?,
        inertia_roll_kgm2: match l.inertia_roll_kgm2 {
            Some(v) => check("launcher.inertia_roll_kgm2", v, positive())?,
            None => 0.0,
        },
        pitch,
        yaw,
    })
}

/// `[launcher]` with `kind = "vehicle"`, aimed at `elevation` (rad), carrying the rockets
/// `carried` (every tube loaded): the springs come from the report's frequency definitions.
pub(crate) fn vehicle(l: &RawVehicle, elevation: f64, carried: &[PartBody]) -> R<VehicleLauncher> {
    let (mut free_yaw, mut free_base, mut free_pod) = (false, false, false);
    for (i, a) in l.free_axes.iter().enumerate() {
        let slot = match a {
            VehicleAxisName::Yaw => &mut free_yaw,
            VehicleAxisName::VehiclePitch => &mut free_base,
            VehicleAxisName::PodPitch => &mut free_pod,
        };
        if *slot {
            return Err(ProblemError::field(
                &format!("launcher.free_axes[{i}]"),
                format!("'{}' is listed twice", a.name()),
            ));
        }
        *slot = true;
    }
    let zeta = check("launcher.damping_ratio", l.damping_ratio, closed(0.0, 10.0))?;
    let i_b = check(
        "launcher.vehicle_pitch_inertia_kgm2",
        l.vehicle_pitch_inertia_kgm2,
        closed(1e-6, 1e9),
    )?;
    let f_b = check(
        "launcher.vehicle_pitch_frequency_hz",
        l.vehicle_pitch_frequency_hz,
        closed(1e-3, 1000.0),
    )?;
    let i_y = check(
        "launcher.system_yaw_inertia_loaded_kgm2",
        l.system_yaw_inertia_loaded_kgm2,
        closed(1e-6, 1e9),
    )?;
    let f_y = check(
        "launcher.yaw_frequency_hz",
        l.yaw_frequency_hz,
        closed(1e-3, 1000.0),
    )?;
    let f_l = check(
        "launcher.pod_frequency_loaded_hz",
        l.pod_frequency_loaded_hz,
        closed(1e-3, 1000.0),
    )?;
    let pod_mass = check(
        "launcher.pod_mass_empty_kg",
        l.pod_mass_empty_kg,
        open_positive(1e8),
    )?;
    for (i, c) in l.pod_cm_m.iter().enumerate() {
        check(
            &format!("launcher.pod_cm_m[{i}]"),
            *c,
            closed(-100.0, 100.0),
        )?;
    }
    let pod_cm = Vector3::from(l.pod_cm_m);
    let i_pod_trunnion = check(
        "launcher.pod_pitch_inertia_empty_kgm2",
        l.pod_pitch_inertia_empty_kgm2,
        closed(1e-6, 1e9),
    )?;
    let i_pod_pitch_cm = i_pod_trunnion - pod_mass * (pod_cm.x * pod_cm.x + pod_cm.z * pod_cm.z);
    if i_pod_pitch_cm <= 0.0 {
        return Err(ProblemError::field(
            "launcher.pod_pitch_inertia_empty_kgm2",
            format!(
                "value {i_pod_trunnion} is below m r² = {:.6e} of the pod's centre of mass about the trunnion (must exceed it)",
                pod_mass * (pod_cm.x * pod_cm.x + pod_cm.z * pod_cm.z)
            ),
        ));
    }
    let i_pod_yaw = check(
        "launcher.pod_yaw_inertia_empty_kgm2",
        l.pod_yaw_inertia_empty_kgm2,
        closed(1e-6, 1e9),
    )?;
    for (i, c) in l.trunnion_m.iter().enumerate() {
        check(
            &format!("launcher.trunnion_m[{i}]"),
            *c,
            closed(-100.0, 100.0),
        )?;
    }
    // Springs from the report's frequency definitions (Tables 2–3, C-2…C-4): each frequency
    // refers to its own inertia — I_B, the loaded pod about the trunnion, the loaded system in
    // yaw; C = 2ζ√(K I).
    let mut launcher = VehicleLauncher {
        elevation_rad: elevation,
        yaw: SpringAxis {
            free: free_yaw,
            stiffness_nm_per_rad: 0.0,
            damping_nms_per_rad: 0.0,
        },
        base_pitch: SpringAxis {
            free: free_base,
            stiffness_nm_per_rad: 0.0,
            damping_nms_per_rad: 0.0,
        },
        pod_pitch: SpringAxis {
            free: free_pod,
            stiffness_nm_per_rad: 0.0,
            damping_nms_per_rad: 0.0,
        },
        base_pitch_inertia_kgm2: i_b,
        base_yaw_inertia_kgm2: 0.0,
        trunnion_m: Vector3::from(l.trunnion_m),
        pod: PartBody {
            mass_kg: pod_mass,
            cm_m: pod_cm,
            inertia_kgm2: Vector3::new(i_pod_yaw, i_pod_pitch_cm, i_pod_yaw),
        },
    };
    let tipping_yaw = launcher.tipping_yaw_inertia_kgm2(carried);
    if i_y <= tipping_yaw {
        return Err(ProblemError::field(
            "launcher.system_yaw_inertia_loaded_kgm2",
            format!(
                "value {i_y} does not exceed the loaded pod's own yaw inertia about the pitch centre, {tipping_yaw:.6e} kg·m² (allowed: greater)"
            ),
        ));
    }
    launcher.base_yaw_inertia_kgm2 = i_y - tipping_yaw;
    // A locked axis keeps zero stiffness: its frequency key then has no effect on the model,
    // which `solve` detects and rejects as a design variable.
    let set = |axis: &mut SpringAxis, inertia: f64, f: f64| {
        if !axis.free {
            return;
        }
        let (k, c) = spring_from_frequency(inertia, f, zeta);
        axis.stiffness_nm_per_rad = k;
        axis.damping_nms_per_rad = c;
    };
    let i_pod_loaded = launcher.pod_pitch_inertia_kgm2(carried);
    set(&mut launcher.base_pitch, i_b, f_b);
    set(&mut launcher.pod_pitch, i_pod_loaded, f_l);
    set(&mut launcher.yaw, i_y, f_y);
    Ok(launcher)
}
