//! Trajectory output: JSON (summary + samples) and CSV (one row per sample).

use std::collections::BTreeSet;

use super::{csv_text, ReportError};
use crate::sim::Trajectory;

pub fn to_json(tr: &Trajectory, warnings: &[String]) -> Result<String, ReportError> {
    super::json_with_warnings(tr, warnings)
}

pub fn to_csv(tr: &Trajectory) -> Result<String, ReportError> {
    let extra: BTreeSet<String> = tr
        .samples
        .iter()
        .flat_map(|s| s.launcher.keys().cloned())
        .collect();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = [
        "t_s",
        "phase",
        "x_m",
        "y_m",
        "z_m",
        "vx_mps",
        "vy_mps",
        "vz_mps",
        "speed_mps",
        "psi_rad",
        "theta_rad",
        "phi_rad",
        "p_radps",
        "q_radps",
        "r_radps",
        "mass_kg",
        "alpha_total_rad",
        "mach",
        "dynamic_pressure_pa",
        "travel_m",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend(extra.iter().cloned());
    w.write_record(&header)?;
    for s in &tr.samples {
        let mut row = vec![format!("{:e}", s.t_s), s.phase.name().replace(' ', "_")];
        for v in [
            s.x_m,
            s.y_m,
            s.z_m,
            s.vx_mps,
            s.vy_mps,
            s.vz_mps,
            s.speed_mps,
            s.psi_rad,
            s.theta_rad,
            s.phi_rad,
            s.p_radps,
            s.q_radps,
            s.r_radps,
            s.mass_kg,
            s.alpha_total_rad,
            s.mach,
            s.dynamic_pressure_pa,
        ] {
            row.push(format!("{v:e}"));
        }
        row.push(s.travel_m.map(|v| format!("{v:e}")).unwrap_or_default());
        for k in &extra {
            row.push(
                s.launcher
                    .get(k)
                    .map(|v| format!("{v:e}"))
                    .unwrap_or_default(),
            );
        }
        w.write_record(&row)?;
    }
    csv_text(w)
}
