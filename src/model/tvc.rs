//! Thrust-vector pitch and yaw control: the nozzle gimbal, its servo, the sensors and the
//! design choices of the regulator (Radulescu 2016 §4–5 and §9). The gains themselves come
//! from the flight (`sim::tvc`): the plant is linearised along the nominal trajectory.

/// How the regulator's gains follow the flight.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GainSchedule {
    /// One LQR design at the nominal flight's largest dynamic pressure inside the feedback
    /// window, held throughout (the seed's "frozen" design at max q, §9).
    Frozen,
    /// An LQR design at every schedule time along the nominal flight, interpolated between.
    Scheduled,
}

/// The thrust-vector controller of a rocket.
#[derive(Clone, Debug, PartialEq)]
pub struct Tvc {
    /// The nozzle's gimbal point, m aft of the nose; the thrust acts there (Radulescu 2016
    /// §4: ε = x_gimbal − x_cg is the control moment arm).
    pub gimbal_from_nose_m: f64,
    /// The nose accelerometer's station, m aft of the nose (appendix code: 2.2 m).
    pub accelerometer_from_nose_m: f64,
    /// First-order gimbal servo δ̇ = (δ_c − δ)/τ, within the rate and angle limits.
    pub servo_time_constant_s: f64,
    pub max_angle_rad: f64,
    pub max_rate_radps: f64,
    /// The feedback window (seed: 5 s to 50 s); the gimbal is centred outside it.
    pub on_s: f64,
    pub off_s: f64,
    /// LQR weights on (α, θ, q) and on δ (seed: diag(0.01, 0.1, 0.1), 1).
    pub q_weights: [f64; 3],
    pub r_weight: f64,
    pub schedule: GainSchedule,
    /// Spacing of the schedule's design points, s.
    pub schedule_step_s: f64,
}

impl Tvc {
    /// The servo's gimbal rate for command `command` at angle `angle`: the command is held
    /// within ±max angle, the first-order rate within ±max rate (a rate-limited first-order
    /// actuator; the seed's servo pole, §9).
    #[inline]
    pub fn servo_rate(&self, command: f64, angle: f64) -> f64 {
        let c = command.clamp(-self.max_angle_rad, self.max_angle_rad);
        ((c - angle) / self.servo_time_constant_s).clamp(-self.max_rate_radps, self.max_rate_radps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_servo_is_first_order_within_its_limits() {
        let t = Tvc {
            gimbal_from_nose_m: 7.5,
            accelerometer_from_nose_m: 2.2,
            servo_time_constant_s: 0.05,
            max_angle_rad: 0.1,
            max_rate_radps: 1.0,
            on_s: 5.0,
            off_s: 50.0,
            q_weights: [0.01, 0.1, 0.1],
            r_weight: 1.0,
            schedule: GainSchedule::Scheduled,
            schedule_step_s: 1.0,
        };
        assert!((t.servo_rate(0.01, 0.0) - 0.2).abs() < 1e-12);
        assert_eq!(t.servo_rate(0.5, 0.0), 1.0, "rate limit");
        assert!((t.servo_rate(0.5, 0.09) - 0.2).abs() < 1e-12, "angle limit");
        assert_eq!(t.servo_rate(-0.5, 0.0), -1.0);
    }
}
