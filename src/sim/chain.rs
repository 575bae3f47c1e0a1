//! Dynamics of the launcher/rocket system while they are in contact (detent, guidance,
//! tip-off): a serial chain of joints from the ground through the launcher to the rocket.
//!
//! The equations are Kane's equations for the free joint coordinates u,
//!   Σ_b [ V_bj·(m_b a_b − F_b) + W_bj·(I_b α_b + ω_b × I_b ω_b − M_b) ] = Q_j (springs, dampers),
//! with partial velocities V_bj = ∂v_b/∂u̇_j and partial angular velocities W_bj = ∂ω_b/∂u̇_j.
//! For Cochran's pivot launcher with a rocket sliding on it this reproduces App. B eq. B-5,
//! d/dt[(I_L + I_T + m x_c²) ψ̇_L] = −K ψ_L − C ψ̇_L + ℓ F_T α (Coriolis 2 m x_c ẋ_c ψ̇_L included),
//! generalised to two launcher axes, the gyroscopic coupling of the spinning rocket and the
//! helical-rail coupling of axial and roll motion (App. C), and, with two relative rotations about
//! the aft support P, the tip-off equations B-6…B-16 in both planes. Internal forces between
//! launcher and rocket never appear, so Newton's third law holds by construction.
//!
//! Variable mass: inertia forces use the instantaneous mass properties and the thrust carries the
//! momentum flux (Duncan eqs. 5 and 15: m V̇ = F + T); the İ ω terms of Duncan eq. 14 are left out
//! in every phase because mass leaving through the nozzle takes its own angular momentum with it
//! (the remainder is jet damping, a free-flight option). The rocket's centre-of-mass shift inside
//! the body is treated quasi-statically (its rate does not enter the kinetics).

// Dense small-matrix code reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::SimError;
use crate::model::environment::Environment;
use crate::model::launcher::{Joint, JointKind, LauncherChain, LinkBody};
use crate::model::rocket::Rocket;
use crate::model::wrench::Wrench;
use crate::numerics::frames::axis_rotation;
use crate::numerics::ode::{OdeSystem, RhsError};

/// Maximum joints in a chain (launcher ≤ 3, rail screw, two tip-off rotations).
pub const MAX_JOINTS: usize = 6;
/// Chain state: coordinates then rates.
pub const N_STATE: usize = 2 * MAX_JOINTS;
pub type ChainState = SVector<f64, N_STATE>;

/// The system chain: launcher joints, then the rail screw and the two tip-off joints.
#[derive(Clone, Debug)]
pub struct Chain {
    pub joints: Vec<Joint>,
    pub launcher_bodies: Vec<LinkBody>,
    /// Orientation of the unloaded launch frame L0 in E (elevation and azimuth).
    pub ground: Matrix3<f64>,
    /// Index of the rail screw joint; tip-off joints follow it.
    pub screw: usize,
    /// Position of the nose in the rocket's chain frame (the frame after the last joint), m.
    pub nose_in_rocket_frame: f64,
}

/// Kinematic state of one chain frame.
#[derive(Clone, Copy, Debug)]
struct Frame {
    rot: Matrix3<f64>,
    origin: Vector3<f64>,
    omega: Vector3<f64>,
    vel: Vector3<f64>,
    /// Angular and origin accelerations with all joint accelerations set to zero.
    alpha_bias: Vector3<f64>,
    acc_bias: Vector3<f64>,
}

/// World axis, a point on it and the joint kind, for partial velocities.
#[derive(Clone, Copy, Debug)]
struct JointAxis {
    axis: Vector3<f64>,
    point: Vector3<f64>,
    kind: JointKind,
}

/// Full kinematics of the chain at one state.
pub struct Kinematics {
    frames: [Frame; MAX_JOINTS + 1],
    axes: [JointAxis; MAX_JOINTS],
    n: usize,
}

/// Earth-frame state of the rocket on the launcher (for the hand-off to free flight and output).
#[derive(Clone, Copy, Debug)]
pub struct RocketPose {
    pub cm: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// Body → earth rotation.
    pub rot: Matrix3<f64>,
    /// Angular velocity, earth components.
    pub omega: Vector3<f64>,
}

/// `parent · R(axis, angle)`, skipping the product for a zero angle (locked joints).
#[inline]
fn rotate(parent: &Matrix3<f64>, axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    if angle == 0.0 {
        *parent
    } else {
        parent * axis_rotation(axis, angle).matrix()
    }
}

impl Kinematics {
    /// Orientation (frame → earth) of chain frame `i` (0 = ground, k = after joint k−1).
    pub fn frame_rot(&self, i: usize) -> Matrix3<f64> {
        self.frames[i].rot
    }

    /// Partial angular velocity and partial velocity of world point `x` in frame `f`, joint j.
    #[inline]
    fn partials(&self, j: usize, x: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let a = &self.axes[j];
        match a.kind {
            JointKind::Revolute => (a.axis, a.axis.cross(&(x - a.point))),
            JointKind::Screw { lead_rad_per_m } => (
                a.axis * lead_rad_per_m,
                a.axis + lead_rad_per_m * a.axis.cross(&(x - a.point)),
            ),
        }
    }
}

impl Chain {
    /// A launcher's joints and bodies followed by the rail: a screw joint along the launcher's
    /// +x starting at `rail_start` (the rocket's nose at zero travel), with lead k and roll φ₀
    /// (Cochran 1980 App. C, φ = φ₀ + k s), then the two tip-off rotations (yaw, pitch) about
    /// the aft support P, `tipoff_pivot_from_nose` aft of the nose (App. B, B-6…B-16).
    pub fn with_rail(
        launcher: LauncherChain,
        ground: Matrix3<f64>,
        rail_start: Vector3<f64>,
        lead_rad_per_m: f64,
        roll_offset_rad: f64,
        tipoff_pivot_from_nose: f64,
    ) -> Chain {
        let screw = launcher.joints.len();
        let mut joints = launcher.joints;
        joints.push(Joint {
            name: "rail",
            kind: JointKind::Screw { lead_rad_per_m },
            axis: Vector3::x(),
            point: rail_start,
            offset: roll_offset_rad,
            stiffness: 0.0,
            damping: 0.0,
            free: false,
        });
        let p = tipoff_pivot_from_nose;
        let mut tz = Joint::revolute("tipoff_yaw", Vector3::z(), Vector3::new(-p, 0.0, 0.0));
        tz.free = false;
        let mut ty = Joint::revolute("tipoff_pitch", Vector3::y(), Vector3::zeros());
        ty.free = false;
        joints.push(tz);
        joints.push(ty);
        Chain {
            joints,
            launcher_bodies: launcher.bodies,
            ground,
            screw,
            nose_in_rocket_frame: p,
        }
    }

    /// A launcher alone (no rail, no rocket): the chain between the rockets of a salvo.
    pub fn launcher_only(launcher: LauncherChain, ground: Matrix3<f64>) -> Chain {
        let screw = launcher.joints.len();
        Chain {
            joints: launcher.joints,
            launcher_bodies: launcher.bodies,
            ground,
            screw,
            nose_in_rocket_frame: 0.0,
        }
    }

    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    /// Forward kinematics with velocities and bias accelerations (Featherstone-style recursion
    /// written with 3-vectors: an axis fixed in the parent turns with it, ȧ = ω_p × a).
    #[inline]
    pub fn kinematics(&self, y: &ChainState) -> Kinematics {
        let n = self.joints.len();
        let zero = Vector3::zeros();
        let mut frames = [Frame {
            rot: self.ground,
            origin: zero,
            omega: zero,
            vel: zero,
            alpha_bias: zero,
            acc_bias: zero,
        }; MAX_JOINTS + 1];
        let mut axes = [JointAxis {
            axis: zero,
            point: zero,
            kind: JointKind::Revolute,
        }; MAX_JOINTS];
        for (j, joint) in self.joints.iter().enumerate() {
            let p = frames[j];
            let (q, qd) = (y[j], y[MAX_JOINTS + j]);
            let r_pc = p.rot * joint.point;
            let c = p.origin + r_pc;
            let a = p.rot * joint.axis;
            // Velocity and bias acceleration of the parent's material point at c.
            let v_c = p.vel + p.omega.cross(&r_pc);
            let acc_c =
                p.acc_bias + p.alpha_bias.cross(&r_pc) + p.omega.cross(&p.omega.cross(&r_pc));
            let a_dot = p.omega.cross(&a);
            let child = match joint.kind {
                JointKind::Revolute => Frame {
                    rot: rotate(&p.rot, &joint.axis, joint.offset + q),
                    origin: c,
                    omega: p.omega + a * qd,
                    vel: v_c,
                    alpha_bias: p.alpha_bias + a_dot * qd,
                    acc_bias: acc_c,
                },
                JointKind::Screw { lead_rad_per_m: k } => {
                    let a_ddot = p.alpha_bias.cross(&a) + p.omega.cross(&a_dot);
                    Frame {
                        rot: rotate(&p.rot, &joint.axis, joint.offset + k * q),
                        origin: c + a * q,
                        omega: p.omega + a * (k * qd),
                        vel: v_c + a_dot * q + a * qd,
                        alpha_bias: p.alpha_bias + a_dot * (k * qd),
                        acc_bias: acc_c + a_ddot * q + a_dot * (2.0 * qd),
                    }
                }
            };
            axes[j] = JointAxis {
                axis: a,
                point: c,
                kind: joint.kind,
            };
            frames[j + 1] = child;
        }
        Kinematics { frames, axes, n }
    }

    /// The rocket's earth-frame pose and velocities.
    pub fn rocket_pose(&self, kin: &Kinematics, rocket: &Rocket, cg_from_nose: f64) -> RocketPose {
        let f = &kin.frames[kin.n];
        let cm_local = self.rocket_cm(rocket, cg_from_nose);
        let r = f.rot * cm_local;
        RocketPose {
            cm: f.origin + r,
            velocity: f.vel + f.omega.cross(&r),
            rot: f.rot,
            omega: f.omega,
        }
    }

    /// The rocket's centre of mass in its chain frame: on the axis `cg_from_nose` aft of the
    /// nose, displaced laterally by the mass offset r₁ (Christensen & Richardson 1977 Fig. 12).
    #[inline]
    pub fn rocket_cm(&self, rocket: &Rocket, cg_from_nose: f64) -> Vector3<f64> {
        let (oy, oz) = rocket.imperfection.cg_lateral();
        Vector3::new(self.nose_in_rocket_frame - cg_from_nose, oy, oz)
    }

    /// Kinetic plus potential (springs, uniform gravity) energy, J — for invariant checks.
    pub fn energy(&self, y: &ChainState, rocket: &Rocket, t: f64, g: &Vector3<f64>) -> f64 {
        let kin = self.kinematics(y);
        let ms = rocket.mass_state(t);
        let mut e = 0.0;
        let mut add_body = |frame: usize, mass: f64, cm: Vector3<f64>, inertia: &Matrix3<f64>| {
            let f = &kin.frames[frame];
            let r = f.rot * cm;
            let v = f.vel + f.omega.cross(&r);
            let i_w = f.rot * inertia * f.rot.transpose();
            e += 0.5 * mass * v.norm_squared() + 0.5 * f.omega.dot(&(i_w * f.omega));
            e -= mass * g.dot(&(f.origin + r));
        };
        for b in &self.launcher_bodies {
            add_body(b.frame, b.mass, b.cm, &b.inertia);
        }
        let cm = self.rocket_cm(rocket, ms.cg_from_nose);
        add_body(kin.n, ms.mass, cm, &ms.inertia);
        for (j, joint) in self.joints.iter().enumerate() {
            e += 0.5 * joint.stiffness * y[j] * y[j];
        }
        e
    }
}

/// A force on a launcher body: direction and point fixed in chain frame `frame`, magnitude a
/// function of the time since `t_start` (the exhaust impingement of a departed rocket,
/// Christensen & Richardson 1977 Figs. 9 and 11). It enters Kane's equations as V_j(x)·F.
#[derive(Clone, Copy)]
pub struct BodyLoad<'a> {
    pub frame: usize,
    /// Point of application, frame coordinates, m.
    pub point: Vector3<f64>,
    /// Unit direction, frame coordinates.
    pub direction: Vector3<f64>,
    pub t_start: f64,
    /// Force magnitude, N, as a function of the time since `t_start`.
    pub magnitude: &'a (dyn Fn(f64) -> f64 + Sync),
}

/// The right-hand side of the constrained phases: which joints are free is the phase.
pub struct ChainDynamics<'a> {
    pub chain: &'a Chain,
    pub free: [bool; MAX_JOINTS],
    pub rocket: &'a Rocket,
    pub env: &'a Environment,
    /// Thrust acts (off only to find the static equilibrium before ignition).
    pub thrust_on: bool,
    /// The rocket is in the chain as the body after the last joint; false for a launcher
    /// moving alone between the rockets of a salvo (the chain then ends at the launcher).
    pub with_rocket: bool,
    /// Applied forces on launcher bodies.
    pub loads: &'a [BodyLoad<'a>],
}

/// Kane's equations assembled for the free joints: M u̇ = rhs.
struct Assembled {
    m: [[f64; MAX_JOINTS]; MAX_JOINTS],
    rhs: [f64; MAX_JOINTS],
    idx: [usize; MAX_JOINTS],
    nf: usize,
}

impl ChainDynamics<'_> {
    /// Generalised accelerations of the free joints (Kane's equations, see module docs).
    pub fn accelerations(&self, t: f64, y: &ChainState) -> Result<[f64; MAX_JOINTS], SimError> {
        let a = self.assemble(t, y);
        let mut qdd = [0.0; MAX_JOINTS];
        if a.nf == 0 {
            return Ok(qdd);
        }
        let sol = solve_spd(&a.m, &a.rhs, a.nf).ok_or(SimError::MassMatrix)?;
        for k in 0..a.nf {
            qdd[a.idx[k]] = sol[k];
        }
        Ok(qdd)
    }

    /// The mass matrix of the free joints (Kane's generalised inertia), free-joint order.
    pub fn mass_matrix(&self, t: f64, y: &ChainState) -> (usize, [[f64; MAX_JOINTS]; MAX_JOINTS]) {
        let a = self.assemble(t, y);
        (a.nf, a.m)
    }

    /// Generalised applied forces minus spring forces of the free joints at rest (velocities
    /// must be zero): the residual of the static equilibrium, by joint index.
    pub fn static_residual(&self, t: f64, y: &ChainState) -> Result<[f64; MAX_JOINTS], SimError> {
        let a = self.assemble(t, y);
        let mut r = [0.0; MAX_JOINTS];
        for k in 0..a.nf {
            if !a.rhs[k].is_finite() {
                let name = self.chain.joints[a.idx[k]].name;
                let (key, also) = joint_keys(name);
                return Err(SimError::Equilibrium(format!(
                    "{key}: launcher static equilibrium under the rockets' weight not found: the weight on joint {name} is not a finite number (look at it, {also} and the rocket's mass and inertia)"
                )));
            }
            r[a.idx[k]] = a.rhs[k];
        }
        Ok(r)
    }

    /// Static equilibrium of the free joints at rest, K q = Q(q) (gravity and any applied
    /// loads at t = 0), by fixed-point iteration from `y` — gravity stiffness is small against
    /// the springs. Joints without a spring must not be free.
    pub fn static_equilibrium(&self, mut y: ChainState) -> Result<ChainState, SimError> {
        if !self.free.iter().any(|f| *f) {
            return Ok(y);
        }
        for _ in 0..200 {
            let r = self.static_residual(0.0, &y)?;
            let mut change: f64 = 0.0;
            for j in 0..self.chain.joints.len() {
                if self.free[j] {
                    let dq = r[j] / self.chain.joints[j].stiffness;
                    if !dq.is_finite() {
                        let name = self.chain.joints[j].name;
                        let (key, also) = joint_keys(name);
                        return Err(SimError::Equilibrium(format!(
                            "{key}: launcher static equilibrium under the rockets' weight not found: joint {name} has no usable spring (stiffness {:e} from it and {also})",
                            self.chain.joints[j].stiffness,
                        )));
                    }
                    y[j] += dq;
                    change = change.max(dq.abs());
                }
            }
            if change < 1e-15 {
                return Ok(y);
            }
        }
        let keys: Vec<&str> = (0..self.chain.joints.len())
            .filter(|&j| self.free[j])
            .map(|j| joint_keys(self.chain.joints[j].name).0)
            .collect();
        Err(SimError::Equilibrium(format!(
            "{}: launcher static equilibrium under the rockets' weight not found: no convergence in 200 iterations: the launcher is too soft to carry the rockets' weight (raise its frequencies or inertias: {})",
            keys.first().copied().unwrap_or("launcher"),
            keys.join(", ")
        )))
    }

    fn assemble(&self, t: f64, y: &ChainState) -> Assembled {
        let chain = self.chain;
        let n = chain.joints.len();
        let mut idx = [0usize; MAX_JOINTS];
        let mut nf = 0;
        for j in 0..n {
            if self.free[j] {
                idx[nf] = j;
                nf += 1;
            }
        }
        let mut m = [[0.0f64; MAX_JOINTS]; MAX_JOINTS];
        let mut rhs = [0.0f64; MAX_JOINTS];
        if nf == 0 {
            return Assembled { m, rhs, idx, nf };
        }
        let kin = chain.kinematics(y);

        let ms = self.rocket.mass_state(t);
        // Bodies: launcher links, then the rocket (last frame).
        let nb = chain.launcher_bodies.len();
        let n_bodies = if self.with_rocket { nb + 1 } else { nb };
        for b in 0..n_bodies {
            let (frame, mass, cm_local, inertia_local, ext_force_body, ext_moment_body) = if b < nb
            {
                let lb = &chain.launcher_bodies[b];
                (lb.frame, lb.mass, lb.cm, lb.inertia, None, None)
            } else {
                let th = if self.thrust_on {
                    // On the launcher the rocket is at the pivot's altitude.
                    let ambient = self
                        .rocket
                        .needs_ambient()
                        .then(|| self.env.air_and_ambient_at(&Vector3::zeros()).1);
                    self.rocket.thrust_wrench_at(&ms, ambient)
                } else {
                    Wrench::default()
                };
                (
                    n,
                    ms.mass,
                    chain.rocket_cm(self.rocket, ms.cg_from_nose),
                    ms.inertia,
                    Some(th.force),
                    Some(th.moment),
                )
            };
            // Joints upstream of this body.
            let upstream = frame.min(n);
            let f = &kin.frames[frame];
            let r = f.rot * cm_local;
            let x = f.origin + r;
            let acc_bias = f.acc_bias + f.alpha_bias.cross(&r) + f.omega.cross(&f.omega.cross(&r));
            let i_w = f.rot * inertia_local * f.rot.transpose();
            let h = i_w * f.omega;
            let mut force = mass * self.env.gravity_at(&x);
            let mut moment = Vector3::zeros();
            if let Some(fb) = ext_force_body {
                force += f.rot * fb;
            }
            if let Some(mb) = ext_moment_body {
                moment += f.rot * mb;
            }
            // Applied minus bias inertia forces.
            let eff_force = force - mass * acc_bias;
            let eff_moment = moment - i_w * f.alpha_bias - f.omega.cross(&h);
            let mut w = [Vector3::zeros(); MAX_JOINTS];
            let mut v = [Vector3::zeros(); MAX_JOINTS];
            for a in 0..nf {
                let j = idx[a];
                if j < upstream {
                    let (wj, vj) = kin.partials(j, &x);
                    w[a] = wj;
                    v[a] = vj;
                }
            }
            for a in 0..nf {
                if idx[a] >= upstream {
                    continue;
                }
                rhs[a] += v[a].dot(&eff_force) + w[a].dot(&eff_moment);
                let iw = i_w * w[a];
                for c in a..nf {
                    if idx[c] >= upstream {
                        continue;
                    }
                    let mac = mass * v[a].dot(&v[c]) + w[c].dot(&iw);
                    m[a][c] += mac;
                }
            }
        }
        for load in self.loads {
            let f = (load.magnitude)(t - load.t_start);
            if f == 0.0 {
                continue;
            }
            let fr = &kin.frames[load.frame];
            let x = fr.origin + fr.rot * load.point;
            let force = fr.rot * load.direction * f;
            for a in 0..nf {
                if idx[a] < load.frame.min(n) {
                    rhs[a] += kin.partials(idx[a], &x).1.dot(&force);
                }
            }
        }
        for a in 0..nf {
            let j = idx[a];
            let joint = &chain.joints[j];
            rhs[a] -= joint.stiffness * y[j] + joint.damping * y[MAX_JOINTS + j];
            for c in 0..a {
                m[a][c] = m[c][a];
            }
        }
        Assembled { m, rhs, idx, nf }
    }
}

impl OdeSystem<N_STATE> for ChainDynamics<'_> {
    fn rhs(&self, t: f64, y: &ChainState) -> Result<ChainState, RhsError> {
        let qdd = self.accelerations(t, y)?;
        let mut d = ChainState::zeros();
        for j in 0..self.chain.joints.len() {
            if self.free[j] {
                d[j] = y[MAX_JOINTS + j];
                d[MAX_JOINTS + j] = qdd[j];
            }
        }
        Ok(d)
    }
}

/// Solve the symmetric positive-definite system M x = b of size n ≤ MAX_JOINTS: nalgebra's
/// Cholesky factorisation M = L Lᵀ on a stack matrix of exactly n × n (only the lower triangle
/// is read) and its forward substitution L y = b; `None` when M is not positive definite.
///
/// The back substitution Lᵀ x = y is written out, subtracting the terms one by one from the top
/// of the column down: nalgebra's transposed solve forms each row's dot product first, a
/// different rounding that perturbs the state by ~1e-16 per evaluation — enough to flip an
/// adaptive step decision downstream (the nominal Cochran flight took 230 instead of 231 steps)
/// and move results at the integrator's tolerance. Written this way, every trajectory stays
/// bitwise what it was with the earlier hand-written factorisation.
fn solve_spd(
    m: &[[f64; MAX_JOINTS]; MAX_JOINTS],
    b: &[f64; MAX_JOINTS],
    n: usize,
) -> Option<[f64; MAX_JOINTS]> {
    macro_rules! fixed {
        ($n:literal) => {{
            let l = SMatrix::<f64, $n, $n>::from_fn(|i, j| m[i][j])
                .cholesky()?
                .unpack();
            let mut x = SVector::<f64, $n>::from_fn(|i, _| b[i]);
            if !l.solve_lower_triangular_mut(&mut x) {
                return None;
            }
            for i in (0..$n).rev() {
                let mut s = x[i];
                for k in i + 1..$n {
                    s -= l[(k, i)] * x[k];
                }
                x[i] = s / l[(i, i)];
            }
            let mut out = [0.0; MAX_JOINTS];
            out[..$n].copy_from_slice(x.as_slice());
            Some(out)
        }};
    }
    match n {
        1 => fixed!(1),
        2 => fixed!(2),
        3 => fixed!(3),
        4 => fixed!(4),
        5 => fixed!(5),
        6 => fixed!(6),
        _ => None,
    }
}

/// The problem key that sets a launcher joint's spring, and the key it is set with (for
/// messages: the simulation names the input at fault).
fn joint_keys(joint: &str) -> (&'static str, &'static str) {
    match joint {
        "launcher_yaw" => ("launcher.frequency_hz", "launcher.inertia_kgm2"),
        "launcher_pitch" => ("launcher.frequency_hz", "launcher.inertia_kgm2"),
        "vehicle_pitch" => (
            "launcher.vehicle_pitch_frequency_hz",
            "launcher.vehicle_pitch_inertia_kgm2",
        ),
        "system_yaw" => (
            "launcher.yaw_frequency_hz",
            "launcher.system_yaw_inertia_loaded_kgm2",
        ),
        "pod_pitch" => ("launcher.pod_frequency_loaded_hz", "the pod's inertia"),
        _ => ("launcher", "its inertias"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_spd() {
        let mut m = [[0.0; MAX_JOINTS]; MAX_JOINTS];
        assert!(solve_spd(&m, &[1.0; MAX_JOINTS], 2).is_none(), "singular");
        m[0][0] = 4.0;
        m[0][1] = 2.0;
        m[1][0] = 2.0;
        m[1][1] = 3.0;
        let b = [2.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        let x = solve_spd(&m, &b, 2).unwrap();
        // 4x + 2y = 2, 2x + 3y = 1 → x = 0.5, y = 0.
        assert!((x[0] - 0.5).abs() < 1e-15 && x[1].abs() < 1e-15);
    }
}
