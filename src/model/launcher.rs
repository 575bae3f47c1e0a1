//! Launchers as chains of joints carrying rigid bodies, ending in the launch rail.
//!
//! Every launcher topology is described by the same interface — [`Launcher::chain`] returns the
//! joints from the ground to the rail, the bodies they carry and where the rail starts — so the
//! constrained-phase dynamics (`sim::chain`) and the optimizer need no knowledge of the topology.
//! The first implementation is Cochran's idealised pivot launcher (1980, Fig. 6 and App. C):
//! a rigid body pivoted at its centre of mass O, launch axis through O, roll locked, yaw ψ_L
//! about z_L and pitch θ_L about y_L restrained by torsional springs and dashpots at O.

use nalgebra::{Matrix3, Vector3};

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

/// What a launcher contributes to the system chain.
#[derive(Clone, Debug, PartialEq)]
pub struct LauncherChain {
    pub joints: Vec<Joint>,
    pub bodies: Vec<LinkBody>,
    /// The rail is fixed in the frame after the last launcher joint; it starts at this point
    /// and runs along +x of that frame (the launch axis x_L).
    pub rail_origin: Vector3<f64>,
}

/// The launcher interface.
pub trait Launcher {
    fn chain(&self) -> LauncherChain;
    /// The same launcher with every degree of freedom locked (the rigid-launcher baseline).
    fn locked(&self) -> Self
    where
        Self: Sized;
}

/// Torsional stiffness and damping from the unloaded natural frequency:
/// K = I (2π f)², C = 2 ζ √(K I) (DESIGN.md §3; Christensen & Richardson 1977 §II).
pub fn spring_from_frequency(inertia: f64, frequency_hz: f64, zeta: f64) -> (f64, f64) {
    let k = inertia * (2.0 * std::f64::consts::PI * frequency_hz).powi(2);
    (k, 2.0 * zeta * (k * inertia).sqrt())
}

/// One launcher axis (pitch or yaw) of the pivot launcher.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PivotAxis {
    pub free: bool,
    /// Inertia about the pivot, kg·m².
    pub inertia_kgm2: f64,
    /// Natural frequency, Hz, of the axis with inertia `reference_inertia_kgm2`.
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    /// The inertia the frequency refers to: the launcher alone (`inertia_kgm2`, the unloaded
    /// frequency of DESIGN.md §3) or launcher plus rocket at ignition (the loaded frequency).
    pub reference_inertia_kgm2: f64,
}

/// Cochran's idealised launcher (1980, Fig. 6): centre of mass at the pivot O.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PivotLauncher {
    pub mass_kg: f64,
    pub inertia_roll_kgm2: f64,
    pub pitch: PivotAxis,
    pub yaw: PivotAxis,
}

impl Launcher for PivotLauncher {
    /// Yaw about z of the unloaded launcher frame L0, then pitch about the yawed y axis
    /// (the 3-2 part of the 3-2-1 sequence of DESIGN.md §3); both at O.
    fn chain(&self) -> LauncherChain {
        let mut yaw = Joint::revolute("launcher_yaw", Vector3::z(), Vector3::zeros());
        let (k, c) = spring_from_frequency(
            self.yaw.reference_inertia_kgm2,
            self.yaw.frequency_hz,
            self.yaw.damping_ratio,
        );
        yaw.stiffness = k;
        yaw.damping = c;
        yaw.free = self.yaw.free;
        let mut pitch = Joint::revolute("launcher_pitch", Vector3::y(), Vector3::zeros());
        let (k, c) = spring_from_frequency(
            self.pitch.reference_inertia_kgm2,
            self.pitch.frequency_hz,
            self.pitch.damping_ratio,
        );
        pitch.stiffness = k;
        pitch.damping = c;
        pitch.free = self.pitch.free;
        LauncherChain {
            joints: vec![yaw, pitch],
            bodies: vec![LinkBody {
                frame: 2,
                mass: self.mass_kg,
                cm: Vector3::zeros(),
                inertia: Matrix3::from_diagonal(&Vector3::new(
                    self.inertia_roll_kgm2,
                    self.pitch.inertia_kgm2,
                    self.yaw.inertia_kgm2,
                )),
            }],
            rail_origin: Vector3::zeros(),
        }
    }

    /// Locked axes keep no spring data: no flight reads a locked axis's spring, and clearing
    /// it makes the rigid variants of designs that differ only in launcher frequency, damping
    /// or reference inertia compare equal, so their rigid baseline and rail are computed once.
    fn locked(&self) -> Self {
        let mut l = *self;
        for axis in [&mut l.pitch, &mut l.yaw] {
            axis.free = false;
            axis.frequency_hz = 0.0;
            axis.damping_ratio = 0.0;
            axis.reference_inertia_kgm2 = 0.0;
        }
        l
    }
}

/// The launcher models launchopt knows (one enum so problems stay plain data).
#[derive(Clone, Debug, PartialEq)]
pub enum LauncherModel {
    Pivot(PivotLauncher),
    /// A multiple launcher on a transport vehicle (Christensen & Richardson 1977), with the
    /// rail of its active tube.
    Vehicle(crate::model::vehicle_launcher::VehicleLauncher),
}

impl LauncherModel {
    pub fn chain(&self) -> LauncherChain {
        match self {
            LauncherModel::Pivot(p) => p.chain(),
            LauncherModel::Vehicle(v) => v.chain(),
        }
    }

    pub fn locked(&self) -> LauncherModel {
        match self {
            LauncherModel::Pivot(p) => LauncherModel::Pivot(p.locked()),
            LauncherModel::Vehicle(v) => LauncherModel::Vehicle(v.locked()),
        }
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
