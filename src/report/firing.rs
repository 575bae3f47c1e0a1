//! Output of a fired scenario: the single round's trajectory (JSON summary + samples, CSV
//! samples), or for a pattern of rounds the firing report (JSON) and one CSV row per round.

use super::{csv_text, trajectory, ReportError};
use crate::analysis::pattern::FiringReport;
use crate::sim::Trajectory;

/// What `simulate` shows of a scenario: one round's flight, or the pattern of many.
pub enum FiringView {
    Single(Box<Trajectory>),
    Pattern(Box<FiringReport>),
}

pub fn to_json(v: &FiringView, warnings: &[String]) -> Result<String, ReportError> {
    match v {
        FiringView::Single(t) => trajectory::to_json(t, warnings),
        FiringView::Pattern(r) => super::json_with_warnings(r.as_ref(), warnings),
    }
}

pub fn to_csv(v: &FiringView) -> Result<String, ReportError> {
    match v {
        FiringView::Single(t) => trajectory::to_csv(t),
        FiringView::Pattern(r) => pattern_csv(r),
    }
}

fn pattern_csv(r: &FiringReport) -> Result<String, ReportError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let extra: Vec<String> = r
        .rockets
        .first()
        .map(|f| f.launcher_after.keys().cloned().collect())
        .unwrap_or_default();
    let mut header: Vec<String> = [
        "ripple",
        "firing",
        "tube",
        "ignition_s",
        "exit_after_ignition_s",
        "exit_speed_mps",
        "theta_rad",
        "psi_rad",
        "theta_rate_radps",
        "psi_rate_radps",
        "bias_theta_rad",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend(extra.iter().cloned());
    header.push("impact_x_m".into());
    header.push("impact_y_m".into());
    w.write_record(&header)?;
    for f in &r.rockets {
        let (ix, iy) = f.impact_m.map_or((String::new(), String::new()), |p| {
            (p[0].to_string(), p[1].to_string())
        });
        let mut row = vec![
            f.ripple.to_string(),
            f.firing.to_string(),
            f.tube.to_string(),
            f.ignition_s.to_string(),
            f.exit_after_ignition_s.to_string(),
            f.exit_speed_mps.to_string(),
            f.measured.theta_rad.to_string(),
            f.measured.psi_rad.to_string(),
            f.measured.theta_rate_radps.to_string(),
            f.measured.psi_rate_radps.to_string(),
            f.relaxation_bias_rad[0].to_string(),
        ];
        for k in &extra {
            row.push(
                f.launcher_after
                    .get(k)
                    .map(|v| v.to_string())
                    .unwrap_or_default(),
            );
        }
        row.push(ix);
        row.push(iy);
        w.write_record(&row)?;
    }
    csv_text(w)
}
