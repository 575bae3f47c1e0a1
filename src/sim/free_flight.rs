//! Six-degree-of-freedom free flight of the variable-mass rocket after end of guidance.
//!
//! The rotational state is carried in a non-rolling frame N (x_N on the symmetry axis, N turning
//! with the body's transverse angular velocity only), as in Cochran 1980 App. D (eqs. D-3 to
//! D-5, "transverse angular velocity components of a non-rolling coordinate frame"): the body is
//! N rolled by φ about x. For a spinning rocket this removes the spin-rate oscillation of the
//! body-axis rates and of the attitude, so the integrator steps at the rate of the physics
//! (aerodynamic and precession frequencies) instead of the spin rate.
//!
//! State (14): r, v in E; unit quaternion of N (N → E, w x y z); roll φ of the body in N;
//! Ω = angular velocity in N components (p, q_N, r_N).
//!   m v̇ = R_b (F_thrust + F_aero) + m g                (Cochran 1980 eq. A-6; Duncan eqs. 5, 9, 15)
//!         [− 2 m Ω_E × v − m Ω_E × (Ω_E × (r − c)) on a rotating earth, `Environment::frame_acceleration`]
//!   J_N Ω̇ = M_N − ω_N × (J_N Ω) − J̇_N Ω, ω_N = (0, q_N, r_N), J_N = R_x(φ) J_b R_x(φ)ᵀ
//!                                                     (Duncan eq. 14 / Cochran eq. A-8 written in N;
//!                                                     the İ ω terms are left out, see `sim::chain`)
//!   q̇_N = ½ q_N ⊗ (0, ω_N),  φ̇ = p                    (quaternion form of Duncan eqs. 2–4)
//! Aerodynamics: Duncan eqs. 30–32 with Mach-tabulated coefficients (Cochran 1980 Table 3).

use nalgebra::{Matrix3, Quaternion, SVector, UnitQuaternion, Vector3};

use crate::model::environment::Environment;
use crate::model::flight_model::FlightModel;
use crate::model::rocket::{MassState, Rocket};
use crate::model::wrench::Wrench;
use crate::numerics::ode::{OdeSystem, RhsError};
use crate::numerics::sincos::sin_cos;

pub const N_FLIGHT: usize = 14;
pub type FlightState = SVector<f64, N_FLIGHT>;

pub struct FreeFlight<'a> {
    pub rocket: &'a Rocket,
    pub env: &'a Environment,
    /// Under an open parachute: its drag area C_D S, m² (the rocket a point mass).
    pub parachute_drag_area_m2: Option<f64>,
    /// 6-DOF, or the planar 3-DOF equations ([`FreeFlight::planar`]).
    pub model: FlightModel,
    /// After the thrust table's last breakpoint the mass properties no longer change: the
    /// time and the state, computed once (`Rocket::mass_state` gives the same values there).
    coast: (f64, MassState),
    /// The inverse of the coasting inertia tensor (for an unbalanced rocket).
    coast_inverse: Option<Matrix3<f64>>,
}

impl<'a> FreeFlight<'a> {
    pub fn new(rocket: &'a Rocket, env: &'a Environment) -> FreeFlight<'a> {
        let t_end = rocket.properties_end_s();
        let coast = rocket.mass_state(t_end + 1.0);
        FreeFlight {
            rocket,
            env,
            parachute_drag_area_m2: None,
            model: FlightModel::SixDof,
            coast: (t_end, coast),
            coast_inverse: coast.inertia.try_inverse(),
        }
    }
}

impl FreeFlight<'_> {
    /// The same flight with the free-flight equations `model`.
    pub fn with_model(self, model: FlightModel) -> Self {
        FreeFlight { model, ..self }
    }

    /// The same flight, under an open parachute of drag area `drag_area_m2` when given.
    pub fn under_parachute(self, drag_area_m2: Option<f64>) -> Self {
        FreeFlight {
            parachute_drag_area_m2: drag_area_m2,
            ..self
        }
    }
}

/// The loads of one right-hand-side evaluation ([`FreeFlight::loads`]).
struct Loads {
    ms: MassState,
    thrust: Wrench,
    aero: Wrench,
    jet: Vector3<f64>,
}

/// What the gimballed right-hand side gives besides the derivative: the specific force and
/// angular acceleration in body axes (what an accelerometer and a rate gyro see) and the
/// centre of mass, m aft of the nose.
#[derive(Clone, Copy, Debug)]
pub struct Sensed {
    pub specific_force: Vector3<f64>,
    pub angular_accel: Vector3<f64>,
    pub cg_from_nose_m: f64,
}

/// Unpacked free-flight state.
#[derive(Clone, Copy, Debug)]
pub struct FlightView {
    pub r: Vector3<f64>,
    pub v: Vector3<f64>,
    /// Body → E rotation.
    pub rot: Matrix3<f64>,
    /// Body angular velocity, body components (p, q, r).
    pub omega_body: Vector3<f64>,
}

/// R_x(φ), the body rolled in N, with sin and cos from [`sin_cos`] (the library's `sin_cos`
/// was ~10 % of a flight: reports/performance.md).
#[inline]
fn roll(phi: f64) -> Matrix3<f64> {
    let (s, c) = sin_cos(phi);
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// State at end of guidance: N coincides with the body axes (φ = 0).
pub fn pack(
    r: &Vector3<f64>,
    v: &Vector3<f64>,
    rot: &Matrix3<f64>,
    omega_body: &Vector3<f64>,
) -> FlightState {
    let q = UnitQuaternion::from_matrix(rot);
    let mut y = FlightState::zeros();
    y.fixed_rows_mut::<3>(0).copy_from(r);
    y.fixed_rows_mut::<3>(3).copy_from(v);
    y[6] = q.w;
    y[7] = q.i;
    y[8] = q.j;
    y[9] = q.k;
    y[10] = 0.0;
    y.fixed_rows_mut::<3>(11).copy_from(omega_body);
    y
}

/// The rotation N → E of the state's quaternion. The integrator does not keep |q| = 1
/// exactly; the rotation of q/|q| is the projection, here from q itself: R = M(q)/|q|², M the
/// quaternion's rotation-matrix polynomial (no square root, one division).
#[inline]
fn n_rotation(y: &FlightState) -> Matrix3<f64> {
    let (w, x, yy, z) = (y[6], y[7], y[8], y[9]);
    let s = 1.0 / (w * w + x * x + yy * yy + z * z);
    let (ww, xx, y2, zz) = (w * w, x * x, yy * yy, z * z);
    let (xy, xz, yz) = (x * yy, x * z, yy * z);
    let (wx, wy, wz) = (w * x, w * yy, w * z);
    Matrix3::new(
        (ww + xx - y2 - zz) * s,
        2.0 * (xy - wz) * s,
        2.0 * (xz + wy) * s,
        2.0 * (xy + wz) * s,
        (ww - xx + y2 - zz) * s,
        2.0 * (yz - wx) * s,
        2.0 * (xz - wy) * s,
        2.0 * (yz + wx) * s,
        (ww - xx - y2 + zz) * s,
    )
}

#[inline]
pub fn view(y: &FlightState) -> FlightView {
    let rx = roll(y[10]);
    let omega_n = Vector3::new(y[11], y[12], y[13]);
    FlightView {
        r: Vector3::new(y[0], y[1], y[2]),
        v: Vector3::new(y[3], y[4], y[5]),
        rot: n_rotation(y) * rx,
        omega_body: rx.transpose() * omega_n,
    }
}

impl FreeFlight<'_> {
    /// Under the parachute: m v̇ = m g − ½ ρ |v − w| (C_D S) (v − w) (Radulescu 2016 §3, the
    /// descent on the 105.8 m² canopy), the attitude held (not modelled).
    fn under_canopy(&self, t: f64, y: &FlightState, drag_area_m2: f64) -> FlightState {
        let r = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let mass = if t > self.coast.0 {
            self.coast.1.mass
        } else {
            self.rocket.mass_state(t).mass
        };
        let v_air = v - self.env.wind_mps;
        let air = self.env.air_at(&r);
        let mut accel = self.env.gravity_at(&r)
            - v_air * (0.5 * air.density_kgm3 * v_air.norm() * drag_area_m2 / mass);
        if let Some(a) = self.env.frame_acceleration(&r, &v) {
            accel += a;
        }
        let mut d = FlightState::zeros();
        d.fixed_rows_mut::<3>(0).copy_from(&v);
        d.fixed_rows_mut::<3>(3).copy_from(&accel);
        d
    }

    /// The loads on the rocket at time t, position `r`, velocity `v`, attitude `rb` (body → E)
    /// and body rates `omega_b`, shared by the 6-DOF and planar equations: the mass state, the
    /// thrust (fixed, or gimballed by `gimbal` = (δ_p, δ_y, station)), the air forces and the
    /// jet damping.
    #[inline(always)]
    fn loads(
        &self,
        t: f64,
        r: &Vector3<f64>,
        v: &Vector3<f64>,
        rb: &Matrix3<f64>,
        omega_b: &Vector3<f64>,
        gimbal: Option<(f64, f64, f64)>,
    ) -> Loads {
        let ms = if t > self.coast.0 {
            self.coast.1
        } else {
            self.rocket.mass_state(t)
        };
        let v_air_body = rb.transpose() * (v - self.env.wind_mps);
        let (air, ambient) = self.env.air_and_ambient_at(r);
        let ambient = self.rocket.needs_ambient().then_some(ambient);
        let thrust = match gimbal {
            None => self.rocket.thrust_wrench_at(&ms, ambient),
            Some((dp, dy, x)) => self.rocket.thrust_wrench_gimballed(&ms, ambient, dp, dy, x),
        };
        let (aero, _mach) = self.rocket.aero_wrench(&v_air_body, omega_b, &air, &ms);
        let jet = self.rocket.jet_damping_moment(&ms, omega_b);
        Loads {
            ms,
            thrust,
            aero,
            jet,
        }
    }

    /// The planar 3-DOF equations (Radulescu 2016 §3; [`FlightModel::Planar`]) on the same
    /// state: the body turns about its y axis only (the normal to the vertical plane of fire,
    /// for an attitude of azimuth and pitch), so roll φ, the roll rate p and the yaw rate r_N
    /// stay zero, and the translation keeps to the plane:
    ///   m v̇ = Π [R_b (F_x, 0, F_z) + m g],  J_yy q̇ = M_y,  q̇_N = ½ q_N ⊗ (0, 0, q, 0)
    /// with Π the projection onto the plane (it removes the out-of-plane part of gravity off
    /// the plane's centre line, zero for one rocket on the plane of fire). Thrust, air forces
    /// and moments are the 6-DOF model's, of which the out-of-plane parts are zero for the
    /// in-plane inputs the problem check admits (`model = "3dof"`).
    fn planar(
        &self,
        t: f64,
        y: &FlightState,
        gimbal: Option<(f64, f64, f64)>,
    ) -> (FlightState, Sensed) {
        let r = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let rb = n_rotation(y);
        let q_rate = y[12];
        let omega_b = Vector3::new(0.0, q_rate, 0.0);
        // Pitch only: the plane has no yaw.
        let Loads {
            ms,
            thrust,
            aero,
            jet,
        } = self.loads(
            t,
            &r,
            &v,
            &rb,
            &omega_b,
            gimbal.map(|(dp, _, x)| (dp, 0.0, x)),
        );
        let force_body = Vector3::new(
            thrust.force.x + aero.force.x,
            0.0,
            thrust.force.z + aero.force.z,
        );
        let normal = rb.column(1).into_owned();
        // The same operations as the 6-DOF equations' (a 1/m and a 1/J_yy multiplied), so
        // that the two agree to the last bit on the plane.
        let mut accel = rb * (force_body * (1.0 / ms.mass)) + self.env.gravity_at(&r);
        accel -= normal * normal.dot(&accel);
        let q_dot = (thrust.moment.y + aero.moment.y + jet.y) * (1.0 / ms.inertia[(1, 1)]);
        let q = Quaternion::new(y[6], y[7], y[8], y[9]);
        let qd = q * Quaternion::new(0.0, 0.0, q_rate, 0.0) * 0.5;
        let mut d = FlightState::zeros();
        d.fixed_rows_mut::<3>(0).copy_from(&v);
        d.fixed_rows_mut::<3>(3).copy_from(&accel);
        d[6] = qd.w;
        d[7] = qd.i;
        d[8] = qd.j;
        d[9] = qd.k;
        d[12] = q_dot;
        (
            d,
            Sensed {
                specific_force: force_body / ms.mass,
                angular_accel: Vector3::new(0.0, q_dot, 0.0),
                cg_from_nose_m: ms.cg_from_nose,
            },
        )
    }

    #[inline]
    pub fn derivative(&self, t: f64, y: &FlightState) -> FlightState {
        if let Some(cds) = self.parachute_drag_area_m2 {
            return self.under_canopy(t, y, cds);
        }
        if self.model == FlightModel::Planar {
            return self.planar(t, y, None).0;
        }
        self.six_dof(t, y, None).0
    }

    /// The derivative with the nozzle gimballed by `gimbal` = (δ_p, δ_y, gimbal station from
    /// the nose) ([`Rocket::thrust_wrench_gimballed`]), and the specific force (thrust and air
    /// forces over mass) and angular acceleration, body axes, that an accelerometer and a
    /// rate gyro on the body see.
    pub fn gimballed(
        &self,
        t: f64,
        y: &FlightState,
        gimbal: (f64, f64, f64),
    ) -> (FlightState, Sensed) {
        match self.model {
            FlightModel::Planar => self.planar(t, y, Some(gimbal)),
            FlightModel::SixDof => self.six_dof(t, y, Some(gimbal)),
        }
    }

    #[inline(always)]
    fn six_dof(
        &self,
        t: f64,
        y: &FlightState,
        gimbal: Option<(f64, f64, f64)>,
    ) -> (FlightState, Sensed) {
        let r = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let rn = n_rotation(y);
        let rx = roll(y[10]);
        let rb = rn * rx;
        let omega_n = Vector3::new(y[11], y[12], y[13]);
        let omega_b = rx.transpose() * omega_n;
        let Loads {
            ms,
            thrust,
            aero,
            jet,
        } = self.loads(t, &r, &v, &rb, &omega_b, gimbal);
        let force_body = thrust.force + aero.force;
        let moment_b = thrust.moment + aero.moment + jet;
        let mut accel = rb * (force_body * (1.0 / ms.mass)) + self.env.gravity_at(&r);
        // A rotating earth: Coriolis and centrifugal accelerations of the frame E.
        if let Some(a) = self.env.frame_acceleration(&r, &v) {
            accel += a;
        }
        let moment_n = rx * moment_b;
        let frame_rate = Vector3::new(0.0, omega_n.y, omega_n.z);
        let jb = ms.inertia;
        let symmetric =
            jb[(0, 1)] == 0.0 && jb[(0, 2)] == 0.0 && jb[(1, 2)] == 0.0 && jb[(1, 1)] == jb[(2, 2)];
        let omega_dot = if symmetric {
            // J_N = J_b for a body of revolution; J̇_N = 0.
            let h = Vector3::new(
                jb[(0, 0)] * omega_n.x,
                jb[(1, 1)] * omega_n.y,
                jb[(2, 2)] * omega_n.z,
            );
            let rhs = moment_n - frame_rate.cross(&h);
            let inv_t = 1.0 / jb[(1, 1)];
            Vector3::new(rhs.x / jb[(0, 0)], rhs.y * inv_t, rhs.z * inv_t)
        } else {
            // An unbalanced rocket (products of inertia): Euler's equations in the body frame,
            // J_b ω̇_b = M_b − ω_b × (J_b ω_b) (J_b constant in the body frame, as the N-frame
            // form takes it), then ω_n = R_x ω_b gives ω̇_n = R_x ω̇_b + p e_x × ω_n with
            // p = ω_n,x the roll rate of the body relative to N. The same equations as
            // J_N ω̇_N + J̇_N ω_N + ω_frame × (J_N ω_N) = M_N with J_N = R_x J_b R_xᵀ, without
            // forming J_N and J̇_N on every call; J_b⁻¹ is cached after burnout.
            let inv = if t > self.coast.0 {
                self.coast_inverse
            } else {
                jb.try_inverse()
            };
            match inv {
                Some(inv) => {
                    let wb_dot = inv * (moment_b - omega_b.cross(&(jb * omega_b)));
                    rx * wb_dot + omega_n.x * Vector3::new(0.0, -omega_n.z, omega_n.y)
                }
                None => Vector3::repeat(f64::NAN),
            }
        };
        let q = Quaternion::new(y[6], y[7], y[8], y[9]);
        // Ω carries the inertial angular velocity (Euler's equations need it); the attitude is
        // relative to E, which turns at Ω_E: N turns relative to E at ω_N − R_Nᵀ Ω_E.
        let frame_rel = match self.env.earth_rotation_radps {
            None => frame_rate,
            Some(w) => frame_rate - rn.transpose() * w,
        };
        let qd = q * Quaternion::new(0.0, frame_rel.x, frame_rel.y, frame_rel.z) * 0.5;
        let mut d = FlightState::zeros();
        d.fixed_rows_mut::<3>(0).copy_from(&v);
        d.fixed_rows_mut::<3>(3).copy_from(&accel);
        d[6] = qd.w;
        d[7] = qd.i;
        d[8] = qd.j;
        d[9] = qd.k;
        d[10] = omega_n.x;
        d.fixed_rows_mut::<3>(11).copy_from(&omega_dot);
        (
            d,
            Sensed {
                specific_force: force_body / ms.mass,
                angular_accel: rx.transpose() * omega_dot,
                cg_from_nose_m: ms.cg_from_nose,
            },
        )
    }
}

impl OdeSystem<N_FLIGHT> for FreeFlight<'_> {
    #[inline]
    fn rhs(&self, t: f64, y: &FlightState) -> Result<FlightState, RhsError> {
        Ok(self.derivative(t, y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rotation from the unnormalised quaternion is nalgebra's rotation of the normalised
    /// one.
    #[test]
    fn n_rotation_is_the_normalised_quaternions_rotation() {
        let mut y = FlightState::zeros();
        for (i, q) in [
            [0.9, 0.1, -0.3, 0.2],
            [1.0001, 0.0, 0.0, 0.0],
            [-0.2, 0.7, 0.5, -0.4],
        ]
        .iter()
        .enumerate()
        {
            y[6] = q[0];
            y[7] = q[1];
            y[8] = q[2];
            y[9] = q[3];
            let expect = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
                .to_rotation_matrix()
                .into_inner();
            let got = n_rotation(&y);
            assert!(
                (got - expect).norm() < 4e-16,
                "case {i}: {got} against {expect}"
            );
        }
    }
}
