//! `model = "3dof"`: the planar free flight needs inputs that keep the rocket in its vertical
//! plane of fire; any that would push it out is refused, naming its key (a planar model that
//! dropped them would give a silent wrong answer).

use super::error::{Errors, ProblemError, R};
use super::schema::RawProblem;
use super::tables::launcher::{PivotAxisName, RawLauncher, VehicleAxisName};

const WHY: &str =
    "model = \"3dof\" flies in the vertical plane of fire: set it to 0, or use model = \"6dof\"";

/// Every out-of-plane input of a planar problem, reported together.
pub(crate) fn check(p: &RawProblem) -> R<()> {
    let mut errs = Errors::default();
    let im = &p.imperfections;
    for (key, v) in [
        (
            "imperfections.thrust_misalignment_z_rad",
            im.thrust_misalignment_z_rad,
        ),
        ("imperfections.thrust_offset_y_m", im.thrust_offset_y_m),
        ("imperfections.mass_offset_y_m", im.mass_offset_y_m),
        ("imperfections.imbalance_mu2_rad", im.imbalance_mu2_rad),
        ("imperfections.imbalance_mu3_rad", im.imbalance_mu3_rad),
    ] {
        if v != 0.0 {
            errs.push(ProblemError::field(key, format!("is {v}: {WHY}")));
        }
    }
    // The wind across the plane of fire (azimuth ψ from the x axis): w · (−sin ψ, cos ψ, 0).
    let w = p.environment.wind_mps;
    let psi = p.launch.azimuth_deg.to_radians();
    let across = -w[0] * psi.sin() + w[1] * psi.cos();
    if across.abs() > 1e-9 * w[0].hypot(w[1]).max(1.0) {
        errs.push(ProblemError::field(
            "environment.wind_mps",
            format!(
                "has {across} m/s across the plane of fire (launch.azimuth_deg = {}): {WHY}; a wind along the azimuth, or none, stays in the plane",
                p.launch.azimuth_deg
            ),
        ));
    }
    if p.environment.earth_rotation {
        errs.push(ProblemError::field(
            "environment.earth_rotation",
            "is true: the Coriolis acceleration leaves the plane of fire; model = \"3dof\" needs a non-rotating earth (or use model = \"6dof\")",
        ));
    }
    for (key, v) in [
        ("rail.spin_at_eog_hz", p.rail.spin_at_eog_hz),
        ("rail.twist_m_per_rev", p.rail.twist_m_per_rev),
    ] {
        if let Some(v) = v.filter(|v| *v != 0.0) {
            errs.push(ProblemError::field(
                key,
                format!("is {v}: a spinning rocket precesses out of the plane; model = \"3dof\" flies without spin (or use model = \"6dof\")"),
            ));
        }
    }
    if p.rail.roll_at_eog_rad != 0.0 {
        errs.push(ProblemError::field(
            "rail.roll_at_eog_rad",
            format!(
                "is {}: model = \"3dof\" turns the body about its y axis, which a roll at end of guidance takes out of the plane; set it to 0, or use model = \"6dof\"",
                p.rail.roll_at_eog_rad
            ),
        ));
    }
    let yaw = match &p.launcher {
        RawLauncher::Pivot(l) => l.free_axes.contains(&PivotAxisName::Yaw),
        RawLauncher::Vehicle(l) => l.free_axes.contains(&VehicleAxisName::Yaw),
    };
    if yaw {
        errs.push(ProblemError::field(
            "launcher.free_axes",
            format!("includes \"yaw\": {WHY} (remove \"yaw\")"),
        ));
    }
    for (key, present) in [
        ("dispersion", p.dispersion.is_some()),
        ("salvo", p.salvo.is_some()),
        ("tubes", p.tubes.is_some()),
    ] {
        if present {
            errs.push(ProblemError::field(
                key,
                "is given: its draws, launcher motion and neighbours push rockets out of the plane; model = \"3dof\" flies one rocket in its plane of fire (use model = \"6dof\")",
            ));
        }
    }
    errs.finish(Some(()))
}
