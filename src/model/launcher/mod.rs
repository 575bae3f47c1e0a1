//! Launchers as chains of joints carrying rigid bodies, ending in the frame that holds the
//! rails.
//!
//! Every launcher topology is described by the same interface — [`Launcher::chain`] returns the
//! joints from the ground to the rail frame and the bodies they carry (the rockets still in
//! their tubes among them), [`Launcher::ground`] the orientation of the chain's ground frame —
//! so the contact-phase dynamics (`sim::chain`), the firing driver and the optimiser need no
//! knowledge of the topology. Two implementations: Cochran's idealised pivot launcher
//! ([`pivot`]) and Christensen & Richardson's multiple launcher on a vehicle ([`vehicle`]).

pub mod body;
pub mod pivot;
pub mod vehicle;

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use super::launch::Launch;
pub use body::{combine, LinkBodyData, PartBody};
pub use pivot::{PivotAxis, PivotLauncher};
pub use vehicle::{SpringAxis, VehicleLauncher};

/// How a joint moves its child frame relative to its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// Rotation by the coordinate (rad) about the axis through the joint point.
    Revolute,
    /// Translation by the coordinate (m) along the axis plus rotation `offset + lead·q` about it
    /// (a helical rail: Cochran 1980 App. C, φ = φ₀ + 2π s / L_twist).
    Screw { lead_rad_per_m: f64 },
}

/// One joint of a chain. The child frame's origin is the joint point (displaced along the axis
/// for a screw), its axes are the parent's rotated about `axis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint {
    pub name: &'static str,
    pub kind: JointKind,
    /// Unit axis in parent-frame components.
    pub axis: Vector3<f64>,
    /// Joint point in the parent frame, m.
    pub point: Vector3<f64>,
    /// Rotation of the child at coordinate 0, rad (screw roll φ₀).
    pub offset: f64,
    /// Torsional (or linear) spring K on the coordinate, N·m/rad; rest at 0.
    pub stiffness: f64,
    /// Viscous damper C on the coordinate rate, N·m·s/rad.
    pub damping: f64,
    /// Locked joints keep their coordinate and contribute no degree of freedom.
    pub free: bool,
}

impl Joint {
    pub fn revolute(name: &'static str, axis: Vector3<f64>, point: Vector3<f64>) -> Joint {
        Joint {
            name,
            kind: JointKind::Revolute,
            axis,
            point,
            offset: 0.0,
            stiffness: 0.0,
            damping: 0.0,
            free: true,
        }
    }
}

/// A rigid body fixed in chain frame `frame` (0 = ground, k = after joint k−1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkBody {
    pub frame: usize,
    pub mass: f64,
    /// Centre of mass in the frame, m.
    pub cm: Vector3<f64>,
    /// Inertia about the centre of mass, frame axes, kg·m².
    pub inertia: Matrix3<f64>,
}

/// What a launcher contributes to the system chain. The rails are fixed in the frame after the
/// last joint and run along its +x (the launch axis x_L).
#[derive(Clone, Debug, PartialEq)]
pub struct LauncherChain {
    pub joints: Vec<Joint>,
    pub bodies: Vec<LinkBody>,
}

/// A named quantity of a launcher for the reports, e.g. the pod frequency of a vehicle
/// launcher; written `<name>_<when>_<unit>` (`pod_frequency_after_hz`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Property {
    pub name: &'static str,
    pub unit: &'static str,
    pub value: f64,
}

/// The launcher interface.
pub trait Launcher {
    /// Joints from the ground to the rail frame and the bodies they carry; `carried` are the
    /// rockets still in their tubes, as rigid parts of the rail frame.
    fn chain(&self, carried: &[PartBody]) -> LauncherChain;
    /// Orientation of the chain's ground frame in the earth frame, for the launch aim.
    fn ground(&self, launch: &Launch) -> Matrix3<f64>;
    /// The same launcher with every degree of freedom locked (the rigid-launcher baseline).
    fn locked(&self) -> Self
    where
        Self: Sized;
    /// Quantities of the launcher carrying `carried` that a report shows.
    fn properties(&self, carried: &[PartBody]) -> Vec<Property>;
    /// The same launcher with every natural frequency scaled by `frequency` and every damping
    /// ratio by `damping` (manufacturing tolerances): K → K·frequency², and since
    /// C = 2ζ√(K I), C → C·frequency·damping.
    fn with_tolerances(&self, frequency: f64, damping: f64) -> Self
    where
        Self: Sized;
    /// The same launcher aimed `elevation_error` (rad) higher, when its geometry carries the
    /// elevation (the aim itself is the scenario's [`Launch`]).
    fn aimed(&self, elevation_error: f64) -> Self
    where
        Self: Sized;
}

/// Torsional stiffness and damping from the natural frequency of an axis with inertia I:
/// K = I (2π f)², C = 2 ζ √(K I) (docs/design.md §3; Christensen & Richardson 1977 §II).
pub fn spring_from_frequency(inertia: f64, frequency_hz: f64, zeta: f64) -> (f64, f64) {
    let k = inertia * (2.0 * std::f64::consts::PI * frequency_hz).powi(2);
    (k, 2.0 * zeta * (k * inertia).sqrt())
}

/// The launcher models launchopt knows (one enum so a scenario stays plain, comparable data).
#[derive(Clone, Debug, PartialEq)]
pub enum LauncherModel {
    Pivot(PivotLauncher),
    /// A multiple launcher on a transport vehicle (Christensen & Richardson 1977).
    Vehicle(VehicleLauncher),
}

impl LauncherModel {
    pub fn chain(&self, carried: &[PartBody]) -> LauncherChain {
        match self {
            LauncherModel::Pivot(p) => p.chain(carried),
            LauncherModel::Vehicle(v) => v.chain(carried),
        }
    }

    pub fn ground(&self, launch: &Launch) -> Matrix3<f64> {
        match self {
            LauncherModel::Pivot(p) => p.ground(launch),
            LauncherModel::Vehicle(v) => v.ground(launch),
        }
    }

    pub fn locked(&self) -> LauncherModel {
        match self {
            LauncherModel::Pivot(p) => LauncherModel::Pivot(p.locked()),
            LauncherModel::Vehicle(v) => LauncherModel::Vehicle(v.locked()),
        }
    }

    /// No joint is free: the launcher is its own rigid reference.
    pub fn is_rigid(&self) -> bool {
        match self {
            LauncherModel::Pivot(p) => !p.pitch.free && !p.yaw.free,
            LauncherModel::Vehicle(v) => !v.yaw.free && !v.base_pitch.free && !v.pod_pitch.free,
        }
    }

    pub fn properties(&self, carried: &[PartBody]) -> Vec<Property> {
        match self {
            LauncherModel::Pivot(p) => p.properties(carried),
            LauncherModel::Vehicle(v) => v.properties(carried),
        }
    }

    pub fn with_tolerances(&self, frequency: f64, damping: f64) -> LauncherModel {
        match self {
            LauncherModel::Pivot(p) => LauncherModel::Pivot(p.with_tolerances(frequency, damping)),
            LauncherModel::Vehicle(v) => {
                LauncherModel::Vehicle(v.with_tolerances(frequency, damping))
            }
        }
    }

    pub fn aimed(&self, elevation_error: f64) -> LauncherModel {
        match self {
            LauncherModel::Pivot(p) => LauncherModel::Pivot(p.aimed(elevation_error)),
            LauncherModel::Vehicle(v) => LauncherModel::Vehicle(v.aimed(elevation_error)),
        }
    }

    /// Number of launcher joints (the first coordinates of every chain state).
    pub fn joint_count(&self) -> usize {
        self.chain(&[]).joints.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiffness_from_frequency() {
        let (k, c) = spring_from_frequency(54.236, 5.0, 0.1);
        assert!((k - 54.236 * (10.0 * std::f64::consts::PI).powi(2)).abs() < 1e-9);
        // Unloaded launcher: ω_n = √(K/I) returns the frequency.
        assert!(((k / 54.236).sqrt() / (2.0 * std::f64::consts::PI) - 5.0).abs() < 1e-12);
        assert!((c / (2.0 * (k * 54.236).sqrt()) - 0.1).abs() < 1e-12);
    }
}
