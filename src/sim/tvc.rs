//! The thrust-vector control law along a flight (Radulescu 2016 §4–5, §9) and the free flight
//! with the controller in the loop.
//!
//! The regulator drives the error from the nominal trajectory to zero: the nominal flight (the
//! rocket without imperfections, the gimbal centred) gives the reference attitude and rates;
//! along it the pitch plant is linearised at the design times ([`PitchPoint`]: Z_α = −q̄ S C_Nα,
//! M_α = (x_cp − x_cg) Z_α, M_q = q̄ S d² C_mq / 2U, T, ε = x_gimbal − x_cg, J_yy, U, g, θ), and
//! each design point gets its LQR gain K (u = −K x, x = (α, Δθ, Δq)); the gains are held
//! ("frozen", at the nominal flight's largest q̄ in the window) or interpolated between the
//! design times ("scheduled"). The yaw plane uses the same gains with (−β, Δψ, Δr): the rocket
//! is axisymmetric, and the pitch plane's gravity term a₁₂ = −g sin θ / U (−0.017 1/s at the
//! seed's max q) is its only difference.
//!
//! Sensors: a rate gyro (the body rates), the attitude (an inertial platform), the gimbal's
//! position, and the nose accelerometer for the angle of attack. The accelerometer at a
//! distance l_s ahead of the centre of mass reads the specific force
//!   a_z = (Z_α α + T δ)/m − l_s q̇ = c_α α + c_q q + c_δ δ,
//!   c_α = Z_α/m − l_s M_α/J,  c_q = −l_s M_q/J,  c_δ = T/m − l_s T ε/J,
//! which the controller inverts for α with the design point's coefficients (the seed's output
//! feedback, appendix code `C = [1 0; −M_q x_n/J  Z_α/m − M_α x_n/J]`, `D = T(x_n ε/J − 1/m)`).
//! Where |c_α| is small against a quarter of |Z_α/m| (the sensor near the normal force's centre
//! of percussion: on the Aerobee at 2.2 m, around 12 s and 25 s) the reading says little about
//! α: the inverse is regularised, c_α/(c_α² + f²) with f = ¼ |Z_α/m|, so the estimate fades to
//! zero there instead of being amplified.
//! The servo is first order with rate and angle limits ([`Tvc::servo_rate`]).

use nalgebra::{Matrix3, SVector, Vector3};

use super::free_flight::{self, FlightState, FreeFlight, N_FLIGHT};
use super::record::Sample;
use super::SimError;
use crate::model::aero::Aerodynamics;
use crate::model::environment::Environment;
use crate::model::pitch_control::PitchPoint;
use crate::model::rocket::Rocket;
use crate::model::tvc::{GainSchedule, Tvc};
use crate::numerics::frames::{rot_x, rot_y, rot_z};
use crate::numerics::table::Table1;
use crate::numerics::{ode::OdeSystem, ode::RhsError};

/// The free-flight state with the two gimbal angles (δ_p, δ_y) appended.
pub const N_CONTROLLED: usize = N_FLIGHT + 2;
pub type ControlledState = SVector<f64, N_CONTROLLED>;

/// One design point of the law.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignPoint {
    pub t_s: f64,
    /// The nominal flight's dynamic pressure there, Pa.
    pub dynamic_pressure_pa: f64,
    pub plant: PitchPoint,
    /// K = (K_α, K_θ, K_q).
    pub gain: [f64; 3],
    /// The closed-loop poles (real, imaginary), 1/s.
    pub poles: Vec<(f64, f64)>,
    /// The accelerometer's (c_α, c_q, c_δ) and the floor of |c_α| for the α estimate.
    pub sensor: [f64; 4],
}

/// The control law of one rocket along its nominal flight.
#[derive(Clone, Debug, PartialEq)]
pub struct TvcLaw {
    pub tvc: Tvc,
    /// The reference attitude (3-2-1 Euler angles) and body rates q, r of the nominal flight.
    reference: [Table1; 5],
    /// The gains and the accelerometer's coefficients (c_α, c_q, c_δ, and the floor of |c_α|
    /// below which α is not estimated) against time.
    gains: [Table1; 3],
    sensor: [Table1; 4],
    pub design: Vec<DesignPoint>,
}

fn interp(samples: &[(f64, f64)], t: f64) -> f64 {
    if samples.len() < 2 {
        return samples.first().map_or(0.0, |s| s.1);
    }
    let i = samples
        .partition_point(|s| s.0 <= t)
        .clamp(1, samples.len() - 1);
    let (a, b) = (samples[i - 1], samples[i]);
    let w = ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0);
    a.1 + w * (b.1 - a.1)
}

fn table(name: &str, pts: Vec<(f64, f64)>) -> Result<Table1, SimError> {
    let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
    Table1::new(name, x, y).map_err(|e| SimError::Input {
        key: "rocket.tvc",
        message: e.to_string(),
    })
}

impl TvcLaw {
    /// The law for `rocket` (its [`Tvc`]) from the samples of its nominal flight.
    pub fn from_nominal(
        rocket: &Rocket,
        tvc: &Tvc,
        env: &Environment,
        samples: &[Sample],
    ) -> Result<TvcLaw, SimError> {
        let mut flight: Vec<&Sample> = Vec::new();
        for s in samples {
            if flight.last().is_none_or(|l| s.t_s > l.t_s) {
                flight.push(s);
            }
        }
        let col = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
            flight.iter().map(|s| (s.t_s, f(s))).collect()
        };
        // Unwrap the Euler angles so that interpolation never crosses a ±π jump.
        let unwrap = |mut v: Vec<(f64, f64)>| {
            for i in 1..v.len() {
                let d = v[i].1 - v[i - 1].1;
                let k = (d / std::f64::consts::TAU).round();
                v[i].1 -= k * std::f64::consts::TAU;
            }
            v
        };
        let psi = unwrap(col(&|s| s.psi_rad));
        let theta = col(&|s| s.theta_rad);
        let phi = unwrap(col(&|s| s.phi_rad));
        let q_ref = col(&|s| s.q_radps);
        let r_ref = col(&|s| s.r_radps);
        let speed = col(&|s| s.speed_mps);
        let mach = col(&|s| s.mach);
        let qbar = col(&|s| s.dynamic_pressure_pa);
        let pos: Vec<(f64, Vector3<f64>)> = flight
            .iter()
            .map(|s| (s.t_s, Vector3::new(s.x_m, s.y_m, s.z_m)))
            .collect();
        let t_end = flight.last().map_or(0.0, |s| s.t_s);
        let on = tvc.on_s;
        let off = tvc.off_s.min(t_end);
        let design_times: Vec<f64> = match tvc.schedule {
            GainSchedule::Frozen => {
                let best = qbar
                    .iter()
                    .filter(|p| p.0 >= on && p.0 <= off)
                    .fold((on, f64::MIN), |a, p| if p.1 > a.1 { *p } else { a });
                vec![best.0]
            }
            GainSchedule::Scheduled => {
                let n = ((off - on) / tvc.schedule_step_s).ceil().max(1.0) as usize;
                let mut v: Vec<f64> = (0..=n)
                    .map(|k| (on + k as f64 * tvc.schedule_step_s).min(off))
                    .collect();
                // The last step may land on `off` by rounding: one design per time.
                v.dedup_by(|b, a| *b <= *a);
                v
            }
        };
        let mut design = Vec::new();
        for &t in &design_times {
            let ms = rocket.mass_state(t);
            let u = interp(&speed, t);
            let m_no = interp(&mach, t);
            let q = interp(&qbar, t);
            let r = Vector3::new(
                interp(&pos.iter().map(|p| (p.0, p.1.x)).collect::<Vec<_>>(), t),
                interp(&pos.iter().map(|p| (p.0, p.1.y)).collect::<Vec<_>>(), t),
                interp(&pos.iter().map(|p| (p.0, p.1.z)).collect::<Vec<_>>(), t),
            );
            let (_, ambient) = env.air_and_ambient_at(&r);
            let thrust = rocket.thrust_at(&ms, rocket.needs_ambient().then_some(ambient));
            let Aerodynamics::Tabulated(aero) = rocket.aero_at(t);
            let c = aero.coefficients(m_no);
            let s_ref = aero.reference_area_m2;
            let d_ref = aero.reference_length_m;
            let z_alpha = -q * s_ref * c.normal_slope;
            let plant = PitchPoint {
                z_alpha_n_per_rad: z_alpha,
                m_alpha_nm_per_rad: (c.cp_from_nose - ms.cg_from_nose) * z_alpha,
                m_q_nms_per_rad: if u > 0.0 {
                    q * s_ref * d_ref * d_ref * c.pitch_damping / (2.0 * u)
                } else {
                    0.0
                },
                mass_kg: ms.mass,
                speed_mps: u.max(1.0),
                gravity_mps2: env.gravity_at(&r).norm(),
                theta_rad: interp(&theta, t),
                thrust_n: thrust,
                gimbal_arm_m: tvc.gimbal_from_nose_m - ms.cg_from_nose,
                inertia_pitch_kgm2: ms.inertia[(1, 1)],
            };
            let lqr = plant
                .lqr(tvc.q_weights, tvc.r_weight)
                .map_err(|e| {
                    if thrust > 0.0 {
                        SimError::Input {
                            key: "rocket.tvc.q_weights",
                            message: format!(
                                "no stabilising regulator at t = {t} s of the nominal flight (thrust {thrust} N): {e}; other weights (rocket.tvc.q_weights, rocket.tvc.r_weight) may give one"
                            ),
                        }
                    } else {
                        SimError::Input {
                            key: "rocket.tvc.off_s",
                            message: format!(
                                "the nominal flight has no thrust to steer with at t = {t} s: the feedback window (rocket.tvc.on_s, rocket.tvc.off_s) must lie within the burn"
                            ),
                        }
                    }
                })?;
            let l_s = ms.cg_from_nose - tvc.accelerometer_from_nose_m;
            let j = plant.inertia_pitch_kgm2;
            // Where the accelerometer sits near the centre of percussion of the normal force,
            // its reading hardly depends on α (c_α passes through zero as the CG and CP move):
            // below a quarter of the normal force's own Z_α/m the estimate is not used.
            let sensor = [
                z_alpha / ms.mass - l_s * plant.m_alpha_nm_per_rad / j,
                -l_s * plant.m_q_nms_per_rad / j,
                thrust / ms.mass - l_s * thrust * plant.gimbal_arm_m / j,
                0.25 * (z_alpha / ms.mass).abs(),
            ];
            design.push(DesignPoint {
                t_s: t,
                dynamic_pressure_pa: q,
                plant,
                gain: [lqr.k[(0, 0)], lqr.k[(0, 1)], lqr.k[(0, 2)]],
                poles: lqr.poles.iter().map(|p| (p.re, p.im)).collect(),
                sensor,
            });
        }
        let by = |f: &dyn Fn(&DesignPoint) -> f64, name: &str| {
            table(name, design.iter().map(|d| (d.t_s, f(d))).collect())
        };
        Ok(TvcLaw {
            tvc: tvc.clone(),
            reference: [
                table("tvc reference psi", psi)?,
                table("tvc reference theta", theta)?,
                table("tvc reference phi", phi)?,
                table("tvc reference q", q_ref)?,
                table("tvc reference r", r_ref)?,
            ],
            gains: [
                by(&|d| d.gain[0], "tvc gain alpha")?,
                by(&|d| d.gain[1], "tvc gain theta")?,
                by(&|d| d.gain[2], "tvc gain q")?,
            ],
            sensor: [
                by(&|d| d.sensor[0], "tvc sensor alpha")?,
                by(&|d| d.sensor[1], "tvc sensor q")?,
                by(&|d| d.sensor[2], "tvc sensor delta")?,
                by(&|d| d.sensor[3], "tvc sensor floor")?,
            ],
            design,
        })
    }

    /// The gimbal commands (δ_p, δ_y) at time t for the free-flight state `y`, its specific
    /// force `f_body` and angular acceleration `wdot_body` (body axes), and the gimbal angles.
    pub fn command(
        &self,
        t: f64,
        y: &FlightState,
        f_body: &Vector3<f64>,
        wdot_body: &Vector3<f64>,
        cg_from_nose_m: f64,
        gimbal: (f64, f64),
    ) -> (f64, f64) {
        let v = free_flight::view(y);
        let [psi, theta, phi, q_ref, r_ref] = &self.reference;
        let r_ref_mat: Matrix3<f64> =
            (rot_z(psi.eval(t)) * rot_y(theta.eval(t)) * rot_x(phi.eval(t))).into_inner();
        let e = r_ref_mat.transpose() * v.rot;
        let e_pitch = 0.5 * (e[(0, 2)] - e[(2, 0)]);
        let e_yaw = 0.5 * (e[(1, 0)] - e[(0, 1)]);
        let w = v.omega_body;
        // The accelerometer, l_s ahead of the centre of mass.
        let r_s = Vector3::new(
            cg_from_nose_m - self.tvc.accelerometer_from_nose_m,
            0.0,
            0.0,
        );
        let a = f_body + wdot_body.cross(&r_s) + w.cross(&w.cross(&r_s));
        let [c_a, c_q, c_d, floor] = [
            self.sensor[0].eval(t),
            self.sensor[1].eval(t),
            self.sensor[2].eval(t),
            self.sensor[3].eval(t),
        ];
        // A regularised inverse c_α / (c_α² + floor²): 1/c_α where the reading sees α well,
        // falling smoothly to zero where c_α passes through zero.
        let inv = c_a / (c_a * c_a + floor * floor).max(1e-300);
        let (alpha_p, alpha_y) = (
            (a.z - c_q * w.y - c_d * gimbal.0) * inv,
            (-a.y - c_q * w.z - c_d * gimbal.1) * inv,
        );
        let k = [
            self.gains[0].eval(t),
            self.gains[1].eval(t),
            self.gains[2].eval(t),
        ];
        (
            -(k[0] * alpha_p + k[1] * e_pitch + k[2] * (w.y - q_ref.eval(t))),
            -(k[0] * alpha_y + k[1] * e_yaw + k[2] * (w.z - r_ref.eval(t))),
        )
    }
}

/// The free flight with the controller in the loop: the flight state and the gimbal angles.
pub struct ControlledFlight<'a> {
    pub flight: &'a FreeFlight<'a>,
    pub law: &'a TvcLaw,
    pub rocket: &'a Rocket,
    /// A planar flight steers in pitch only.
    pub planar: bool,
}

/// The flight part of a controlled state.
#[inline]
pub fn flight_part(y: &ControlledState) -> FlightState {
    y.fixed_rows::<N_FLIGHT>(0).into_owned()
}

/// A controlled state from a flight state and the gimbal angles.
pub fn with_gimbal(y: &FlightState, gimbal: (f64, f64)) -> ControlledState {
    let mut out = ControlledState::zeros();
    out.fixed_rows_mut::<N_FLIGHT>(0).copy_from(y);
    out[N_FLIGHT] = gimbal.0;
    out[N_FLIGHT + 1] = gimbal.1;
    out
}

impl OdeSystem<N_CONTROLLED> for ControlledFlight<'_> {
    fn rhs(&self, t: f64, y: &ControlledState) -> Result<ControlledState, RhsError> {
        let yf = flight_part(y);
        let gimbal = (y[N_FLIGHT], if self.planar { 0.0 } else { y[N_FLIGHT + 1] });
        let x_g = self.law.tvc.gimbal_from_nose_m;
        let (d, sensed) = self.flight.gimballed(t, &yf, (gimbal.0, gimbal.1, x_g));
        let (cmd_p, cmd_y) = self.law.command(
            t,
            &yf,
            &sensed.specific_force,
            &sensed.angular_accel,
            sensed.cg_from_nose_m,
            gimbal,
        );
        let tvc = &self.law.tvc;
        let mut out = with_gimbal(&d, (0.0, 0.0));
        out[N_FLIGHT] = tvc.servo_rate(cmd_p, gimbal.0);
        out[N_FLIGHT + 1] = if self.planar {
            0.0
        } else {
            tvc.servo_rate(cmd_y, gimbal.1)
        };
        Ok(out)
    }
}
