//! The linearised free-flight map: final deviations as a linear function of the launch
//! conditions (the rocket's state at EOG), by central finite differences.
//!
//! Cochran 1980 §2.4: the launcher acts on the flight only through the EOG state, and of that
//! state the attitude and the transverse angular rate matter (transverse velocity and CM
//! position much less). With the map J, a compliant launcher's deviation splits into
//!   d_compliant ≈ d_rigid + J · (s_compliant − s_rigid),
//! "rocket-only deviation" plus "launcher contribution", and the launcher contribution splits
//! further into aim change (attitude) and rate terms — the two mechanisms of §4.

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::Serialize;

use super::deviation::Deviation;
use crate::numerics::frames::launch_frame;
use crate::sim::{EogState, PointSummary, SimError, Simulator};

/// The launch-condition coordinates, in the unloaded launch frame L0 (x along the launch axis).
pub const INPUTS: [&str; 6] = [
    "pitch_rad",
    "yaw_rad",
    "pitch_rate_radps",
    "yaw_rate_radps",
    "v_y_mps",
    "v_z_mps",
];
/// The deviation components the map predicts.
pub const OUTPUTS: [&str; 5] = ["d_x_m", "d_y_m", "d_z_m", "d_psi_w_rad", "d_gamma_rad"];

/// Finite-difference steps per input (small against the launcher's EOG contributions, large
/// against the integrator's noise).
const STEPS: [f64; 6] = [1e-5, 1e-5, 1e-4, 1e-4, 1e-3, 1e-3];

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LaunchMap {
    pub inputs: [&'static str; 6],
    pub outputs: [&'static str; 5],
    /// ∂(output i)/∂(input j).
    pub jacobian: [[f64; 6]; 5],
    /// The reference launch conditions (EOG of the rigid launcher).
    #[serde(skip)]
    pub reference: EogState,
}

fn as_vec(d: &Deviation) -> [f64; 5] {
    [d.d_x_m, d.d_y_m, d.d_z_m, d.d_psi_w_rad, d.d_gamma_rad]
}

/// The EOG state perturbed by `delta` (coordinates of [`INPUTS`]).
///
/// - pitch/yaw: an *aim change* — the whole launch state (attitude, velocity and angular
///   velocity, so the spin stays on the rocket's axis) turned by small rotations about y_L0
///   (pitch, nose up positive) and z_L0 (yaw). Turning the attitude alone would tip the 14 Hz
///   spin vector off the axis, i.e. add a transverse rate of p·δ, and mix the two mechanisms.
/// - pitch/yaw rate: transverse angular velocity added about y_L0, z_L0.
/// - v_y, v_z: transverse velocity added along y_L0, z_L0 (an angle of attack at EOG).
pub fn perturb(eog: &EogState, l0: &Matrix3<f64>, delta: &[f64; 6]) -> EogState {
    let ey = l0 * Vector3::y();
    let ez = l0 * Vector3::z();
    // docs/design.md §3: positive pitch raises the nose; in a z-down frame that is a positive
    // rotation about +y, positive yaw a positive rotation about +z.
    let rot = Rotation3::from_scaled_axis(ey * delta[0] + ez * delta[1]).into_inner();
    EogState {
        t: eog.t,
        cm: eog.cm,
        velocity: rot * eog.velocity + ey * delta[4] + ez * delta[5],
        rot: rot * eog.rot,
        omega: rot * eog.omega + ey * delta[2] + ez * delta[3],
    }
}

/// Launch-condition coordinates of `s` relative to `reference` (the inverse of [`perturb`]).
pub fn difference(s: &EogState, reference: &EogState, l0: &Matrix3<f64>) -> [f64; 6] {
    let ey = l0 * Vector3::y();
    let ez = l0 * Vector3::z();
    let turn = Rotation3::from_matrix_unchecked(s.rot * reference.rot.transpose());
    let dr = turn.scaled_axis();
    let dw = s.omega - turn * reference.omega;
    let dv = s.velocity - turn * reference.velocity;
    [
        dr.dot(&ey),
        dr.dot(&ez),
        dw.dot(&ey),
        dw.dot(&ez),
        dv.dot(&ey),
        dv.dot(&ez),
    ]
}

/// Build the map for `sim`'s rocket about the rigid launcher's launch conditions.
pub fn launch_map(sim: &Simulator) -> Result<LaunchMap, SimError> {
    let rigid = sim.rigid();
    let reference = rigid.eog_state()?;
    let l0 = launch_frame(
        sim.scenario().launch.elevation_rad,
        sim.scenario().launch.azimuth_rad,
    );
    let nominal = sim.nominal().rigid().run(false)?.summary.end;
    let dev = |p: &PointSummary| {
        as_vec(&Deviation::between(
            p,
            &nominal,
            sim.scenario().launch.azimuth_rad,
        ))
    };
    let mut jacobian = [[0.0; 6]; 5];
    for j in 0..6 {
        let mut d = [0.0; 6];
        d[j] = STEPS[j];
        let plus = dev(&rigid.fly_from_eog(&perturb(&reference, &l0, &d))?);
        d[j] = -STEPS[j];
        let minus = dev(&rigid.fly_from_eog(&perturb(&reference, &l0, &d))?);
        for i in 0..5 {
            jacobian[i][j] = (plus[i] - minus[i]) / (2.0 * STEPS[j]);
        }
    }
    Ok(LaunchMap {
        inputs: INPUTS,
        outputs: OUTPUTS,
        jacobian,
        reference,
    })
}

/// A compliant launcher's deviation explained through the map.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Explanation {
    /// Launch conditions of the compliant launcher relative to the rigid one, imperfect rocket
    /// minus the same for the nominal rocket (the part the imperfection causes).
    pub eog_change: [f64; 6],
    /// Rigid-launcher ("rocket-only") deviation.
    pub rigid: [f64; 5],
    /// J · Δs, and its aim-change (attitude) and rate parts.
    pub launcher: [f64; 5],
    pub launcher_aim: [f64; 5],
    pub launcher_rate: [f64; 5],
    /// rigid + launcher (the linear prediction) and the simulated compliant deviation.
    pub predicted: [f64; 5],
    pub simulated: [f64; 5],
}

pub fn explain(sim: &Simulator, map: &LaunchMap) -> Result<Explanation, SimError> {
    let l0 = launch_frame(
        sim.scenario().launch.elevation_rad,
        sim.scenario().launch.azimuth_rad,
    );
    // The deviation is perturbed − nominal on the same launcher, and the launcher moves under
    // the nominal rocket too (gravity, thrust build-up); that common motion cancels. So the
    // launch-condition change that matters is the launcher's *imperfection-induced* one:
    //   d_compliant ≈ d_rigid + J·[(s_cp − s_rp) − (s_cn − s_rn)].
    let cp = sim.eog_state()?;
    let cn = sim.nominal().eog_state()?;
    let rn = sim.nominal().rigid().eog_state()?;
    let dp = difference(&cp, &map.reference, &l0);
    let dn = difference(&cn, &rn, &l0);
    let mut ds = [0.0; 6];
    for j in 0..6 {
        ds[j] = dp[j] - dn[j];
    }
    let rigid = as_vec(&super::deviation::deviation(&sim.rigid())?);
    let simulated = as_vec(&super::deviation::deviation(sim)?);
    let part = |cols: &[usize]| {
        let mut out = [0.0; 5];
        for (i, o) in out.iter_mut().enumerate() {
            *o = cols.iter().map(|&j| map.jacobian[i][j] * ds[j]).sum();
        }
        out
    };
    let launcher = part(&[0, 1, 2, 3, 4, 5]);
    let mut predicted = [0.0; 5];
    for i in 0..5 {
        predicted[i] = rigid[i] + launcher[i];
    }
    Ok(Explanation {
        eog_change: ds,
        rigid,
        launcher,
        launcher_aim: part(&[0, 1]),
        launcher_rate: part(&[2, 3]),
        predicted,
        simulated,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perturb_and_difference_are_inverse() {
        let l0 = launch_frame(0.3, 0.1);
        let eog = EogState {
            t: 0.1,
            cm: Vector3::zeros(),
            velocity: l0 * Vector3::new(40.0, 0.0, 0.0),
            rot: l0,
            omega: l0 * Vector3::new(88.0, 0.0, 0.0),
        };
        let d = [1e-4, -2e-4, 3e-3, -1e-3, 0.01, -0.02];
        let back = difference(&perturb(&eog, &l0, &d), &eog, &l0);
        for j in 0..6 {
            assert!(
                (back[j] - d[j]).abs() < 1e-9 * d[j].abs().max(1e-6),
                "{j}: {} vs {}",
                back[j],
                d[j]
            );
        }
        // Positive pitch raises the nose: the axis gains a −z (upward) component.
        let up = perturb(&eog, &l0, &[1e-3, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let axis = up.rot * Vector3::x();
        let axis0 = eog.rot * Vector3::x();
        assert!(axis.z < axis0.z);
        // An aim change keeps the spin on the axis and the velocity along it.
        let spin_axis = up.omega.normalize();
        assert!((spin_axis - axis).norm() < 1e-12);
        assert!((up.velocity.normalize() - axis).norm() < 1e-12);
    }
}
