//! What a flight leaves behind: the summary of a round's trajectory (detent release, end of
//! guidance, burnout, the end point), the recorded samples, the launch conditions at end of
//! guidance, the attitude relative to the aim axis, and the recorder that collects them while
//! the integrators run.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use super::chain::{Chain, ChainState, RocketPose, MAX_JOINTS};
use super::free_flight::{self, FlightState};
use super::rail::ResolvedRail;
use super::Phase;
use crate::model::environment::Environment;
use crate::model::rocket::Rocket;
use crate::numerics::frames::euler_321;

/// Summary of the state at end of guidance (last contact).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct EogSummary {
    pub t_s: f64,
    pub speed_mps: f64,
    pub spin_hz: f64,
    /// Roll angle of the rocket relative to the launcher, in [0, 2π).
    pub roll_rad: f64,
    pub travel_m: f64,
    /// Launcher joint angles and rates by joint name (rad, rad/s).
    pub launcher_rad: BTreeMap<String, f64>,
    pub launcher_rate_radps: BTreeMap<String, f64>,
    /// Rocket 3-2-1 Euler angles (ψ, θ, φ) and body rates (p, q, r).
    pub euler_rad: [f64; 3],
    pub body_rate_radps: [f64; 3],
    pub position_m: [f64; 3],
    pub velocity_mps: [f64; 3],
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PointSummary {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub vx_mps: f64,
    pub vy_mps: f64,
    pub vz_mps: f64,
    pub speed_mps: f64,
    /// Flight-path angles: tan ψ_w = ẏ/ẋ, sin γ = −ż/V (Cochran 1980 eqs. A-15a, A-15b).
    pub psi_w_rad: f64,
    pub gamma_rad: f64,
    pub euler_rad: [f64; 3],
    pub body_rate_radps: [f64; 3],
    pub mass_kg: f64,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RailSummary {
    /// Helical-rail lead k (rad of roll per m of travel) and roll at zero travel φ₀.
    pub lead_rad_per_m: f64,
    pub roll_at_start_rad: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub twist_m_per_rev: Option<f64>,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    pub detent_release_s: f64,
    /// Start of tip-off (forward support leaves), when there is tip-off.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tipoff_start_s: Option<f64>,
    pub eog: EogSummary,
    /// Motor burnout time (the end of the thrust table), s.
    pub burnout_time_s: f64,
    /// State at burnout when it happens in free flight; otherwise the state at the nearest
    /// recorded instant, named by `burnout_state_at` ("burnout", "end_of_guidance" when the
    /// motor burns out on the launcher, "end" when the flight ends first).
    pub burnout: PointSummary,
    pub burnout_state_at: &'static str,
    pub end: PointSummary,
    /// Distance of the centre of mass at the end along the launch azimuth (downrange), m.
    pub range_along_azimuth_m: f64,
    /// Horizontal distance of the centre of mass at the end from the launch point (the pivot
    /// O), in any direction, m.
    pub distance_from_launch_m: f64,
    /// On a spherical ground (`environment.ground = "sphere"`): the great-circle distance from
    /// the launch point to the foot of the end point, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground_range_m: Option<f64>,
    /// When the recovery parachute opened (`rocket.parachute`), if it did before the end, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parachute_open_s: Option<f64>,
    /// At impact (end.condition = "impact"): its time, speed and angle below the horizontal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impact: Option<ImpactSummary>,
    /// Extremes of the free flight.
    pub flight: FlightExtremes,
    pub rail: RailSummary,
    pub steps: usize,
    pub rhs_evals: usize,
    /// Largest launcher excursions during the contact phases (at the integrator's accepted steps).
    pub contact: ContactExtremes,
}

/// The impact point's time, speed and angle.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct ImpactSummary {
    pub t_s: f64,
    pub speed_mps: f64,
    /// Angle of the velocity below the horizontal (−γ of the end point), rad.
    pub angle_rad: f64,
}

/// Extremes of the free flight, from the integrator's accepted steps. The apogee is the highest
/// top of the height, each located between the two steps where the vertical velocity changes
/// sign, on the cubic Hermite interpolant of the height and its rate (fourth-order accurate in
/// the step); absent when the rocket never stops climbing (or never climbs) in free flight. The
/// highest point (`max_altitude_m`) may be the start of free flight, above every top.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct FlightExtremes {
    /// Highest point above the ground plane over the free flight (its start when the rocket
    /// only descends), m, and when.
    pub max_altitude_m: f64,
    pub max_altitude_t_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub apogee: Option<Apogee>,
    pub max_speed_mps: f64,
    pub max_speed_t_s: f64,
    /// Largest Mach number (air-relative speed over the local speed of sound).
    pub max_mach: f64,
    pub max_mach_t_s: f64,
    /// Largest dynamic pressure ½ρV² (air-relative), Pa.
    pub max_dynamic_pressure_pa: f64,
    pub max_dynamic_pressure_t_s: f64,
}

/// The top of the trajectory: vertical velocity zero.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Apogee {
    pub t_s: f64,
    pub altitude_m: f64,
}

/// Air data of a body at one instant: total angle of attack (between the body axis and the
/// air-relative velocity), Mach number and dynamic pressure.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AirData {
    pub alpha_total_rad: f64,
    pub mach: f64,
    pub dynamic_pressure_pa: f64,
    pub altitude_m: f64,
}

/// Air data at earth-frame position `r`, velocity `v`, attitude `rot` (body → E): the
/// air-relative velocity V_a = v − wind in body axes, total angle of attack
/// α_t = acos(u_a / |V_a|) between it and the body axis x_b, Mach |V_a| / a and dynamic pressure
/// q = ½ρ|V_a|² — the quantities of the aerodynamic model (Duncan eqs. 30–32; Cochran 1980
/// App. A, eqs., which use the same V_a).
pub fn air_data(
    env: &Environment,
    r: &Vector3<f64>,
    v: &Vector3<f64>,
    rot: &Matrix3<f64>,
) -> AirData {
    let air = env.air_at(r);
    let v_air = v - env.wind_mps;
    let speed = v_air.norm();
    let axial = (rot.transpose() * v_air).x;
    AirData {
        alpha_total_rad: if speed > 0.0 {
            (axial / speed).clamp(-1.0, 1.0).acos()
        } else {
            0.0
        },
        mach: speed / air.speed_of_sound_mps,
        dynamic_pressure_pa: 0.5 * air.density_kgm3 * speed * speed,
        altitude_m: env.altitude(r),
    }
}

/// Largest excursions while the rocket is on the launcher (design constraints).
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct ContactExtremes {
    /// Largest |launcher joint angle| over all launcher axes, rad.
    pub max_launcher_angle_rad: f64,
    /// Largest |launcher joint rate|, rad/s.
    pub max_launcher_rate_radps: f64,
    /// Largest tilt of the rocket about its aft support during tip-off, rad.
    pub max_tipoff_angle_rad: f64,
}

/// One recorded point of the trajectory.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Sample {
    pub t_s: f64,
    pub phase: Phase,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub vx_mps: f64,
    pub vy_mps: f64,
    pub vz_mps: f64,
    pub speed_mps: f64,
    pub psi_rad: f64,
    pub theta_rad: f64,
    pub phi_rad: f64,
    pub p_radps: f64,
    pub q_radps: f64,
    pub r_radps: f64,
    pub mass_kg: f64,
    /// Total angle of attack (body axis to air-relative velocity), rad; Mach number; dynamic
    /// pressure ½ρV², Pa.
    pub alpha_total_rad: f64,
    pub mach: f64,
    pub dynamic_pressure_pa: f64,
    /// Rail travel (contact phases only), m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub travel_m: Option<f64>,
    /// Launcher joint angles (rad) and rates (rad/s) during contact, keyed `<joint>_rad` and
    /// `<joint>_rate_radps`; absent in free flight.
    #[serde(flatten)]
    pub launcher: BTreeMap<String, f64>,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Trajectory {
    pub summary: Summary,
    pub samples: Vec<Sample>,
}

/// The rocket's state at end of guidance: centre of mass, velocity, attitude (body → E) and
/// angular velocity (E components).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct EogState {
    pub t: f64,
    pub cm: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub rot: Matrix3<f64>,
    pub omega: Vector3<f64>,
}

/// The state of the centre of mass, the flight-path angles and the attitude at one instant of
/// free flight.
pub fn point_summary(rocket: &Rocket, t: f64, y: &FlightState) -> PointSummary {
    let v = free_flight::view(y);
    let rot = v.rot;
    let speed = v.v.norm();
    PointSummary {
        t_s: t,
        x_m: v.r.x,
        y_m: v.r.y,
        z_m: v.r.z,
        vx_mps: v.v.x,
        vy_mps: v.v.y,
        vz_mps: v.v.z,
        speed_mps: speed,
        psi_w_rad: v.v.y.atan2(v.v.x),
        gamma_rad: if speed > 0.0 {
            (-v.v.z / speed).clamp(-1.0, 1.0).asin()
        } else {
            0.0
        },
        euler_rad: euler_321(&rot),
        body_rate_radps: [v.omega_body.x, v.omega_body.y, v.omega_body.z],
        mass_kg: rocket.mass_state(t).mass,
    }
}

/// Roll angle wrapped into [0, 2π).
fn wrap_2pi(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w >= 2.0 * PI {
        0.0
    } else {
        w
    }
}

/// The end-of-guidance summary of a round whose contact phases ended in chain state `y`, with
/// the rocket's pose there.
pub fn eog_summary(
    chain: &Chain,
    rail: &ResolvedRail,
    t: f64,
    y: &ChainState,
    pose: &RocketPose,
) -> EogSummary {
    let omega_body = pose.rot.transpose() * pose.omega;
    let mut angles = BTreeMap::new();
    let mut rates = BTreeMap::new();
    for j in 0..chain.screw {
        angles.insert(chain.joints[j].name.to_string(), y[j]);
        rates.insert(chain.joints[j].name.to_string(), y[MAX_JOINTS + j]);
    }
    let v = pose.velocity;
    EogSummary {
        t_s: t,
        speed_mps: v.norm(),
        spin_hz: omega_body.x / (2.0 * PI),
        roll_rad: wrap_2pi(rail.roll_at_start_rad + rail.lead_rad_per_m * y[chain.screw]),
        travel_m: y[chain.screw],
        launcher_rad: angles,
        launcher_rate_radps: rates,
        euler_rad: euler_321(&pose.rot),
        body_rate_radps: [omega_body.x, omega_body.y, omega_body.z],
        position_m: [pose.cm.x, pose.cm.y, pose.cm.z],
        velocity_mps: [v.x, v.y, v.z],
    }
}

/// Attitude and rate of a rocket relative to the aim axis (the loaded tube axis at rest):
/// pitch θ (nose up +) and yaw ψ (towards +y), small-angle components of the body axis, and
/// the matching angular-rate components (Christensen & Richardson 1977 §VI: "angular
/// deviations and rates from the intended initial aim axis").
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Attitude {
    pub theta_rad: f64,
    pub psi_rad: f64,
    pub theta_rate_radps: f64,
    pub psi_rate_radps: f64,
}

impl Attitude {
    /// θ = atan2(−b_z, b_x) and ψ = atan2(b_y, b_x) of the body axis b in the aim frame, and
    /// their time derivatives from ḃ = ω × b. (The rates are those of the axis direction: the
    /// spin about the axis itself does not enter, as it would through raw angular-velocity
    /// components of a tilted spinning body.)
    pub fn relative_to(
        aim: &Matrix3<f64>,
        rot: &Matrix3<f64>,
        omega_earth: &Vector3<f64>,
    ) -> Attitude {
        let b = aim.transpose() * rot.column(0);
        let w = aim.transpose() * omega_earth;
        let bd = w.cross(&b);
        Attitude {
            theta_rad: (-b.z).atan2(b.x),
            psi_rad: b.y.atan2(b.x),
            theta_rate_radps: (-bd.z * b.x + b.z * bd.x) / (b.x * b.x + b.z * b.z),
            psi_rate_radps: (bd.y * b.x - b.y * bd.x) / (b.x * b.x + b.y * b.y),
        }
    }
}

/// Collects samples when asked to; otherwise does nothing (sweeps fly thousands of trajectories).
pub(crate) struct Recorder {
    on: bool,
    pub(crate) samples: Vec<Sample>,
    pub(crate) extremes: ContactExtremes,
    pub(crate) flight: FlightExtremes,
    /// The previous accepted free-flight step: time, height above the ground, its rate.
    last: Option<(f64, f64, f64)>,
}

/// The time in [t0, t1] where the cubic Hermite interpolant of a height h (with rates ḣ0 ≥ 0 ≥
/// ḣ1 at the ends) has zero rate, and the height there. The interpolant is the standard
/// two-point cubic Hermite form h(s) = H00 h0 + H10 Δt ḣ0 + H01 h1 + H11 Δt ḣ1 with
/// H00 = 2s³ − 3s² + 1, H10 = s³ − 2s² + s, H01 = −2s³ + 3s², H11 = s³ − s² (Hairer, Nørsett &
/// Wanner, *Solving ODEs I*, §II.6, the dense output of order 3 from end values and slopes);
/// exact for a vacuum coast, where h is quadratic in t.
fn hermite_top(t0: f64, h0: f64, d0: f64, t1: f64, h1: f64, d1: f64) -> (f64, f64) {
    let dt = t1 - t0;
    if dt <= 0.0 {
        return (t1, h1);
    }
    // h(s) = H00 h0 + H10 dt d0 + H01 h1 + H11 dt d1, s ∈ [0, 1]; h'(s)/dt is quadratic in s:
    // a s² + b s + c with the coefficients below.
    let (m0, m1) = (dt * d0, dt * d1);
    let a = 6.0 * h0 + 3.0 * m0 - 6.0 * h1 + 3.0 * m1;
    let b = -6.0 * h0 - 4.0 * m0 + 6.0 * h1 - 2.0 * m1;
    let c = m0;
    let root = if a.abs() < 1e-12 * (b.abs() + c.abs()).max(f64::MIN_POSITIVE) {
        if b != 0.0 {
            -c / b
        } else {
            0.0
        }
    } else {
        let disc = (b * b - 4.0 * a * c).max(0.0).sqrt();
        let r1 = (-b - disc) / (2.0 * a);
        let r2 = (-b + disc) / (2.0 * a);
        if (0.0..=1.0).contains(&r1) {
            r1
        } else {
            r2
        }
    };
    let s = root.clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    let h = (2.0 * s3 - 3.0 * s2 + 1.0) * h0
        + (s3 - 2.0 * s2 + s) * m0
        + (-2.0 * s3 + 3.0 * s2) * h1
        + (s3 - s2) * m1;
    (t0 + s * dt, h)
}

impl Recorder {
    pub(crate) fn new(on: bool) -> Self {
        Recorder {
            on,
            samples: Vec::new(),
            extremes: ContactExtremes::default(),
            flight: FlightExtremes::default(),
            last: None,
        }
    }

    /// Keep the free flight's extremes (every run: the summary reports them).
    fn track(&mut self, t: f64, air: &AirData, speed: f64, climb: f64) {
        let f = &mut self.flight;
        let h = air.altitude_m;
        match self.last {
            None => {
                *f = FlightExtremes {
                    max_altitude_m: h,
                    max_altitude_t_s: t,
                    apogee: None,
                    max_speed_mps: speed,
                    max_speed_t_s: t,
                    max_mach: air.mach,
                    max_mach_t_s: t,
                    max_dynamic_pressure_pa: air.dynamic_pressure_pa,
                    max_dynamic_pressure_t_s: t,
                }
            }
            Some((t0, h0, d0)) => {
                if h > f.max_altitude_m {
                    (f.max_altitude_m, f.max_altitude_t_s) = (h, t);
                }
                // Every local top of the height; the apogee is the highest (a rocket fired
                // level can dip and then lift to a small local top below its start).
                let (ta, ha) = if d0 > 0.0 && climb <= 0.0 {
                    hermite_top(t0, h0, d0, t, h, climb)
                } else {
                    (t, f64::NEG_INFINITY)
                };
                if ha > f.apogee.map_or(f64::NEG_INFINITY, |a| a.altitude_m) {
                    f.apogee = Some(Apogee {
                        t_s: ta,
                        altitude_m: ha,
                    });
                    if ha > f.max_altitude_m {
                        (f.max_altitude_m, f.max_altitude_t_s) = (ha, ta);
                    }
                }
                if speed > f.max_speed_mps {
                    (f.max_speed_mps, f.max_speed_t_s) = (speed, t);
                }
                if air.mach > f.max_mach {
                    (f.max_mach, f.max_mach_t_s) = (air.mach, t);
                }
                if air.dynamic_pressure_pa > f.max_dynamic_pressure_pa {
                    (f.max_dynamic_pressure_pa, f.max_dynamic_pressure_t_s) =
                        (air.dynamic_pressure_pa, t);
                }
            }
        }
        self.last = Some((t, h, climb));
    }

    pub(crate) fn contact(
        &mut self,
        rocket: &Rocket,
        env: &Environment,
        chain: &Chain,
        phase: Phase,
        t: f64,
        y: &ChainState,
    ) {
        // Extremes are kept on every run (design constraints use them); samples only on request.
        let n_launcher = chain.screw;
        let tip = [chain.screw + 1, chain.screw + 2];
        let x = &mut self.extremes;
        for j in 0..n_launcher {
            x.max_launcher_angle_rad = x.max_launcher_angle_rad.max(y[j].abs());
            x.max_launcher_rate_radps = x.max_launcher_rate_radps.max(y[MAX_JOINTS + j].abs());
        }
        if phase == Phase::TipOff {
            let tilt = y[tip[0]].hypot(y[tip[1]]);
            x.max_tipoff_angle_rad = x.max_tipoff_angle_rad.max(tilt);
        }
        if !self.on {
            return;
        }
        let kin = chain.kinematics(y);
        let ms = rocket.mass_state(t);
        let pose = chain.rocket_pose(&kin, rocket, ms.cg_from_nose);
        let wb = pose.rot.transpose() * pose.omega;
        let e = euler_321(&pose.rot);
        let ad = air_data(env, &pose.cm, &pose.velocity, &pose.rot);
        let mut launcher = BTreeMap::new();
        for j in 0..n_launcher {
            let name = chain.joints[j].name;
            launcher.insert(format!("{name}_rad"), y[j]);
            launcher.insert(format!("{name}_rate_radps"), y[MAX_JOINTS + j]);
        }
        if phase == Phase::TipOff {
            for &j in &tip {
                let name = chain.joints[j].name;
                launcher.insert(format!("{name}_rad"), y[j]);
            }
        }
        self.samples.push(Sample {
            t_s: t,
            phase,
            x_m: pose.cm.x,
            y_m: pose.cm.y,
            z_m: pose.cm.z,
            vx_mps: pose.velocity.x,
            vy_mps: pose.velocity.y,
            vz_mps: pose.velocity.z,
            speed_mps: pose.velocity.norm(),
            psi_rad: e[0],
            theta_rad: e[1],
            phi_rad: e[2],
            p_radps: wb.x,
            q_radps: wb.y,
            r_radps: wb.z,
            mass_kg: ms.mass,
            alpha_total_rad: ad.alpha_total_rad,
            mach: ad.mach,
            dynamic_pressure_pa: ad.dynamic_pressure_pa,
            travel_m: Some(y[chain.screw]),
            launcher,
        });
    }

    pub(crate) fn flight(&mut self, rocket: &Rocket, env: &Environment, t: f64, y: &FlightState) {
        // The extremes need position and velocity only (no attitude): cheap on every step.
        let r = Vector3::new(y[0], y[1], y[2]);
        let vel = Vector3::new(y[3], y[4], y[5]);
        let air = env.air_at(&r);
        let v_air = (vel - env.wind_mps).norm();
        let extremes = AirData {
            alpha_total_rad: 0.0,
            mach: v_air / air.speed_of_sound_mps,
            dynamic_pressure_pa: 0.5 * air.density_kgm3 * v_air * v_air,
            altitude_m: env.altitude(&r),
        };
        // Height rate: z is down over a plane; over a sphere, the velocity along the local up.
        self.track(t, &extremes, vel.norm(), env.climb_rate(&r, &vel));
        if !self.on {
            return;
        }
        let v = free_flight::view(y);
        let ad = air_data(env, &v.r, &v.v, &v.rot);
        let p = point_summary(rocket, t, y);
        self.samples.push(Sample {
            t_s: t,
            phase: Phase::FreeFlight,
            x_m: p.x_m,
            y_m: p.y_m,
            z_m: p.z_m,
            vx_mps: p.vx_mps,
            vy_mps: p.vy_mps,
            vz_mps: p.vz_mps,
            speed_mps: p.speed_mps,
            psi_rad: p.euler_rad[0],
            theta_rad: p.euler_rad[1],
            phi_rad: p.euler_rad[2],
            p_radps: p.body_rate_radps[0],
            q_radps: p.body_rate_radps[1],
            r_radps: p.body_rate_radps[2],
            mass_kg: p.mass_kg,
            alpha_total_rad: ad.alpha_total_rad,
            mach: ad.mach,
            dynamic_pressure_pa: ad.dynamic_pressure_pa,
            travel_m: None,
            launcher: BTreeMap::new(),
        });
    }
}

#[cfg(test)]
mod air_and_apogee_tests {
    use super::*;
    use crate::model::atmosphere::Atmosphere;
    use crate::model::gravity::Gravity;

    fn env(wind: [f64; 3]) -> Environment {
        Environment {
            atmosphere: Atmosphere::Constant {
                density_kgm3: 1.2,
                temperature_k: 288.15,
            },
            wind_mps: Vector3::from(wind),
            gravity: Gravity::Flat { g: 9.80665 },
            pivot_height_m: 5.0,
            ground: Default::default(),
            earth_rotation_radps: None,
        }
    }

    /// Body along x_E: a velocity 10 m/s down (z) at 100 m/s forward has α_t = atan(0.1); a
    /// head wind adds to the air speed; a body turned backwards sees α_t = π − atan(0.1).
    #[test]
    fn air_data_from_the_air_relative_velocity() {
        let e = env([0.0; 3]);
        let (r, v) = (
            Vector3::new(0.0, 0.0, -20.0),
            Vector3::new(100.0, 0.0, 10.0),
        );
        let a = air_data(&e, &r, &v, &Matrix3::identity());
        assert!((a.alpha_total_rad - 0.1f64.atan()).abs() < 1e-12);
        let speed2 = 100.0f64 * 100.0 + 10.0 * 10.0;
        assert!((a.dynamic_pressure_pa - 0.6 * speed2).abs() < 1e-9);
        assert!((a.mach - speed2.sqrt() / (1.4f64 * 287.052_87 * 288.15).sqrt()).abs() < 1e-12);
        assert_eq!(a.altitude_m, 25.0);
        let back = Matrix3::from_diagonal(&Vector3::new(-1.0, -1.0, 1.0));
        let b = air_data(&e, &r, &v, &back);
        assert!((b.alpha_total_rad - (std::f64::consts::PI - 0.1f64.atan())).abs() < 1e-12);
        let w = air_data(&env([-20.0, 0.0, 0.0]), &r, &v, &Matrix3::identity());
        assert!((w.dynamic_pressure_pa - 0.6 * (120.0f64 * 120.0 + 100.0)).abs() < 1e-9);
    }

    /// On a parabola h = h_a − ½g(t − t_a)² the interpolant is exact: the top is found from
    /// any bracketing pair of points, also when the top is near an end.
    #[test]
    fn hermite_top_is_exact_on_a_parabola() {
        let (ta, ha, g) = (3.7, 1234.5, 9.80665);
        let h = |t: f64| ha - 0.5 * g * (t - ta) * (t - ta);
        let d = |t: f64| -g * (t - ta);
        for (t0, t1) in [(3.0, 4.0), (3.69, 5.0), (1.0, 3.71), (3.7, 3.8)] {
            let (t, top) = hermite_top(t0, h(t0), d(t0), t1, h(t1), d(t1));
            assert!((t - ta).abs() < 1e-9, "{t0}..{t1}: {t}");
            assert!((top - ha).abs() < 1e-7, "{t0}..{t1}: {top}");
        }
    }

    /// Issue 22 item 11: the apogee is the highest top of the height, not the first, and a
    /// flight that starts above every top keeps its start as the highest point (a level shot
    /// dips, then lifts to a small top below its start).
    #[test]
    fn the_apogee_is_the_highest_top_and_the_start_can_be_higher() {
        let at = |h: f64| AirData {
            alpha_total_rad: 0.0,
            mach: 0.5,
            dynamic_pressure_pa: 1.0,
            altitude_m: h,
        };
        // Heights and climb rates at accepted steps: a small top near 1.0 m, a dip, a higher
        // top near 5.0 m, then down.
        let mut r = Recorder::new(false);
        for (t, h, d) in [
            (0.0, 0.0, 2.0),
            (0.5, 1.0, 0.0 - 1e-3),
            (1.0, 0.5, -1.0),
            (1.5, 0.0, 4.0),
            (2.0, 4.9, 1.0),
            (2.5, 4.9, -1.0),
            (3.0, 3.0, -5.0),
        ] {
            r.track(t, &at(h), 100.0, d);
        }
        let a = r.flight.apogee.unwrap();
        assert!(a.altitude_m > 4.9 && (2.0..2.5).contains(&a.t_s), "{a:?}");
        assert_eq!(r.flight.max_altitude_m, a.altitude_m);
        // Level, then down, then a small top below the start.
        let mut r = Recorder::new(false);
        for (t, h, d) in [
            (0.0, 0.0, -0.1),
            (0.5, -0.3, -0.5),
            (1.0, -0.4, 0.2),
            (1.5, -0.34, -0.1),
            (2.0, -1.0, -2.0),
        ] {
            r.track(t, &at(h), 100.0, d);
        }
        let a = r.flight.apogee.unwrap();
        assert!(a.altitude_m < 0.0, "{a:?}");
        assert_eq!(
            (r.flight.max_altitude_m, r.flight.max_altitude_t_s),
            (0.0, 0.0)
        );
    }
}
