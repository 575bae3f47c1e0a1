//! A multiple-rocket launcher on a transport vehicle (Christensen & Richardson 1977, Fig. 1,
//! Fig. 9 and App. A, Case I): three angular degrees of freedom,
//! - system yaw λ about the vertical through the vehicle pitch centre (K_y, C_y; "the vehicle
//!   and launcher are rigidly attached in yaw by a wide elevation trunnion", §VI),
//! - vehicle-base pitch η about the pitch centre P, the assumed instantaneous centre of rotation
//!   (K_B, C_B, I_B),
//! - pod pitch φ about the elevation trunnion, with the elevation spring on φ − η (K, C).
//!
//! As a chain of joints (see `model::launcher`) the pod joint coordinate is the relative angle
//! φ − η, so the spring acts on the coordinate itself, and its rest rotation is the quadrant
//! elevation. Rockets still in their tubes are rigid parts of the pod; the one being fired is
//! the chain's rocket body on a rail fixed in the pod frame.
//!
//! Frames: ground G = azimuth rotation of the earth frame (x downrange, z down); base B after
//! λ and η; pod frame after the pod joint, x along the tubes, y right, z "down" in the pod's
//! plane of symmetry (tubes above the trunnion have z < 0).

use nalgebra::{Matrix3, Vector3};

use super::launcher::{Joint, Launcher, LauncherChain, LinkBody};

/// A torsional spring and damper on one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringAxis {
    pub free: bool,
    pub stiffness_nm_per_rad: f64,
    pub damping_nms_per_rad: f64,
}

impl SpringAxis {
    fn locked() -> SpringAxis {
        SpringAxis {
            free: false,
            stiffness_nm_per_rad: 0.0,
            damping_nms_per_rad: 0.0,
        }
    }
}

/// A rigid body given by mass, centre of mass and principal inertia (frame axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartBody {
    pub mass_kg: f64,
    pub cm_m: Vector3<f64>,
    /// Inertia about the centre of mass, diagonal in the frame axes (x, y, z), kg·m².
    pub inertia_kgm2: Vector3<f64>,
}

impl PartBody {
    /// Inertia tensor about a point `o` of the same frame (parallel-axis theorem).
    pub fn inertia_about(&self, o: &Vector3<f64>) -> Matrix3<f64> {
        let r = self.cm_m - o;
        Matrix3::from_diagonal(&self.inertia_kgm2)
            + self.mass_kg * (Matrix3::identity() * r.norm_squared() - r * r.transpose())
    }
}

/// Combine parts of one frame into one body (mass, centre of mass, inertia about it).
pub fn combine(parts: &[PartBody]) -> LinkBodyData {
    let mass: f64 = parts.iter().map(|p| p.mass_kg).sum();
    let cm = if mass > 0.0 {
        parts
            .iter()
            .fold(Vector3::zeros(), |a, p| a + p.cm_m * p.mass_kg)
            / mass
    } else {
        Vector3::zeros()
    };
    let inertia = parts
        .iter()
        .fold(Matrix3::zeros(), |a, p| a + p.inertia_about(&cm));
    LinkBodyData { mass, cm, inertia }
}

/// Mass, centre of mass and inertia about it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkBodyData {
    pub mass: f64,
    pub cm: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

/// Rotation about y by `a` (positive raises +x: nose up in the z-down frames).
fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

#[derive(Clone, Debug, PartialEq)]
pub struct VehicleLauncher {
    /// Quadrant elevation of the tubes with the springs at rest, rad.
    pub elevation_rad: f64,
    pub yaw: SpringAxis,
    pub base_pitch: SpringAxis,
    pub pod_pitch: SpringAxis,
    /// Vehicle base (sprung mass) pitch inertia about the pitch centre, I_B, kg·m².
    pub base_pitch_inertia_kgm2: f64,
    /// Yaw inertia of the vehicle base about the vertical through the pitch centre, kg·m²
    /// (the system yaw inertia less the pod's and the rockets').
    pub base_yaw_inertia_kgm2: f64,
    /// Elevation trunnion in the base frame, from the pitch centre, m.
    pub trunnion_m: Vector3<f64>,
    /// The empty pod (tipping parts without rockets), pod frame from the trunnion.
    pub pod: PartBody,
    /// Rockets still in their tubes, pod frame from the trunnion.
    pub carried: Vec<PartBody>,
    /// Start of the active tube's rail (the fired rocket's nose at ignition), pod frame, m.
    pub rail_origin_m: Vector3<f64>,
}

impl VehicleLauncher {
    /// The pod with the rockets it carries, as one body in the pod frame.
    pub fn pod_body(&self) -> LinkBodyData {
        let mut parts = Vec::with_capacity(self.carried.len() + 1);
        parts.push(self.pod);
        parts.extend_from_slice(&self.carried);
        combine(&parts)
    }

    /// Pitch inertia of the tipping parts (pod and carried rockets) about the trunnion, kg·m²
    /// (Table 2: "pitch inertia of the tipping parts with respect to the trunnion").
    pub fn pod_pitch_inertia_kgm2(&self) -> f64 {
        let b = self.pod_body();
        PartBody {
            mass_kg: b.mass,
            cm_m: b.cm,
            inertia_kgm2: Vector3::zeros(),
        }
        .inertia_about(&Vector3::zeros())[(1, 1)]
            + b.inertia[(1, 1)]
    }

    /// Natural frequency of the pod on a fixed base, √(K/I_pod)/2π, Hz — the report's "natural
    /// frequency of the tipping parts with respect to the base" (Table 2), which rises as the
    /// rockets leave.
    pub fn pod_pitch_frequency_hz(&self) -> f64 {
        (self.pod_pitch.stiffness_nm_per_rad / self.pod_pitch_inertia_kgm2()).sqrt()
            / (2.0 * std::f64::consts::PI)
    }

    /// Yaw inertia of pod and carried rockets about the vertical through the pitch centre at
    /// zero deflection, kg·m².
    pub fn tipping_yaw_inertia_kgm2(&self) -> f64 {
        let b = self.pod_body();
        // Pod frame → base frame at rest: rotation by the elevation about y at the trunnion.
        let r = rot_y(self.elevation_rad);
        let cm_base = self.trunnion_m + r * b.cm;
        let i_base = r * b.inertia * r.transpose();
        let horiz = cm_base.x * cm_base.x + cm_base.y * cm_base.y;
        i_base[(2, 2)] + b.mass * horiz
    }

    /// System yaw inertia about the vertical through the pitch centre, kg·m².
    pub fn system_yaw_inertia_kgm2(&self) -> f64 {
        self.base_yaw_inertia_kgm2 + self.tipping_yaw_inertia_kgm2()
    }

    /// System yaw frequency √(K_y/I_y)/2π, Hz.
    pub fn yaw_frequency_hz(&self) -> f64 {
        (self.yaw.stiffness_nm_per_rad / self.system_yaw_inertia_kgm2()).sqrt()
            / (2.0 * std::f64::consts::PI)
    }

    /// Vehicle pitch frequency about the pivot √(K_B/I_B)/2π, Hz (Table 3).
    pub fn base_pitch_frequency_hz(&self) -> f64 {
        (self.base_pitch.stiffness_nm_per_rad / self.base_pitch_inertia_kgm2).sqrt()
            / (2.0 * std::f64::consts::PI)
    }

    /// The launcher after the rocket carried at `index` has left (Christensen & Richardson
    /// 1977 §III: "the launcher's mass and inertia characteristics had to change continuously").
    pub fn without_carried(&self, index: usize) -> VehicleLauncher {
        let mut l = self.clone();
        if index < l.carried.len() {
            l.carried.remove(index);
        }
        l
    }
}

impl Launcher for VehicleLauncher {
    /// λ about the ground z (vertical) at the pitch centre, η about the yawed y there, then the
    /// pod joint about y at the trunnion with the elevation as its rest rotation.
    fn chain(&self) -> LauncherChain {
        let spring = |mut j: Joint, a: &SpringAxis| {
            j.stiffness = a.stiffness_nm_per_rad;
            j.damping = a.damping_nms_per_rad;
            j.free = a.free;
            j
        };
        let yaw = spring(
            Joint::revolute("system_yaw", Vector3::z(), Vector3::zeros()),
            &self.yaw,
        );
        let base = spring(
            Joint::revolute("vehicle_pitch", Vector3::y(), Vector3::zeros()),
            &self.base_pitch,
        );
        let mut pod = spring(
            Joint::revolute("pod_pitch", Vector3::y(), self.trunnion_m),
            &self.pod_pitch,
        );
        pod.offset = self.elevation_rad;
        let pod_body = self.pod_body();
        // The base's centre of mass is put at the pitch centre: its weight is carried by the
        // suspension's static set and only its inertia enters the motion (App. A eq. A-2 has
        // no base weight term).
        let base_body = LinkBody {
            frame: 2,
            mass: 0.0,
            cm: Vector3::zeros(),
            inertia: Matrix3::from_diagonal(&Vector3::new(
                self.base_yaw_inertia_kgm2,
                self.base_pitch_inertia_kgm2,
                self.base_yaw_inertia_kgm2,
            )),
        };
        LauncherChain {
            joints: vec![yaw, base, pod],
            bodies: vec![
                base_body,
                LinkBody {
                    frame: 3,
                    mass: pod_body.mass,
                    cm: pod_body.cm,
                    inertia: pod_body.inertia,
                },
            ],
            rail_origin: self.rail_origin_m,
        }
    }

    fn locked(&self) -> Self {
        let mut l = self.clone();
        l.yaw = SpringAxis::locked();
        l.base_pitch = SpringAxis::locked();
        l.pod_pitch = SpringAxis::locked();
        l
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_axis_and_combination() {
        let a = PartBody {
            mass_kg: 2.0,
            cm_m: Vector3::new(1.0, 0.0, 0.0),
            inertia_kgm2: Vector3::new(0.1, 0.2, 0.3),
        };
        let b = PartBody {
            cm_m: Vector3::new(-1.0, 0.0, 0.0),
            ..a
        };
        let c = combine(&[a, b]);
        assert_eq!(c.mass, 4.0);
        assert!(c.cm.norm() < 1e-15);
        // I_yy = 2·0.2 + 4·1² = 4.4; I_xx = 2·0.1.
        assert!((c.inertia[(1, 1)] - 4.4).abs() < 1e-12);
        assert!((c.inertia[(0, 0)] - 0.2).abs() < 1e-12);
        assert!((a.inertia_about(&Vector3::zeros())[(2, 2)] - 2.3).abs() < 1e-12);
    }
}
