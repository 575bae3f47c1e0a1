//! Sweep output: JSON and CSV, and the favourable bands of a response.

use serde::Serialize;

use super::{csv_text, ReportError};
use crate::analysis::sweep::{DeviationSweep, PatternSweep, Sweep};

pub fn to_json(s: &Sweep, warnings: &[String]) -> Result<String, ReportError> {
    super::json_with_warnings(s, warnings)
}

pub fn to_csv(s: &Sweep) -> Result<String, ReportError> {
    match s {
        Sweep::Deviation(d) => deviation_csv(d),
        Sweep::Pattern(p) => pattern_csv(p),
    }
}

fn deviation_csv(s: &DeviationSweep) -> Result<String, ReportError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let robust = s.points.iter().any(|p| p.rms.is_some());
    let ground = s.points.iter().any(|p| p.d_range_m.is_some());
    let mut header = vec![
        s.param.clone(),
        "d_psi_w_rad".into(),
        "d_gamma_rad".into(),
        "d_x_m".into(),
        "d_y_m".into(),
        "d_z_m".into(),
        "ratio".into(),
    ];
    if robust {
        header.push("rms".into());
        header.push("rigid_rms".into());
    }
    if ground {
        header.push("d_range_m".into());
        header.push("d_deflection_m".into());
    }
    header.push("static_sag_rad".into());
    w.write_record(&header)?;
    for p in &s.points {
        let mut row: Vec<String> = [
            p.value,
            p.d_psi_w_rad,
            p.d_gamma_rad,
            p.d_x_m,
            p.d_y_m,
            p.d_z_m,
            p.ratio,
        ]
        .iter()
        .map(|v| format!("{v:e}"))
        .collect();
        if robust {
            row.push(p.rms.map(|v| format!("{v:e}")).unwrap_or_default());
            row.push(p.rigid_rms.map(|v| format!("{v:e}")).unwrap_or_default());
        }
        if ground {
            row.push(p.d_range_m.map(|v| format!("{v:e}")).unwrap_or_default());
            row.push(
                p.d_deflection_m
                    .map(|v| format!("{v:e}"))
                    .unwrap_or_default(),
            );
        }
        row.push(format!("{:e}", p.static_sag_rad));
        w.write_record(&row)?;
    }
    csv_text(w)
}

fn pattern_csv(s: &PatternSweep) -> Result<String, ReportError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        s.param.as_str(),
        "theta_spread_rad",
        "psi_spread_rad",
        "theta_rate_spread_radps",
        "psi_rate_spread_radps",
        "ratio",
        "static_sag_rad",
    ])?;
    for p in &s.points {
        let m = &p.stats.measured;
        w.write_record([
            p.value.to_string(),
            m.theta.spread.to_string(),
            m.psi.spread.to_string(),
            m.theta_rate.spread.to_string(),
            m.psi_rate.spread.to_string(),
            p.ratio.to_string(),
            p.static_sag_rad.to_string(),
        ])?;
    }
    csv_text(w)
}

/// A run of consecutive sweep points with ratio < 1 (the launcher helps), with its minimum.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Band {
    pub from: f64,
    pub to: f64,
    pub best_value: f64,
    pub best_ratio: f64,
}

/// A sweep's (value, ratio) points.
pub trait Ratios {
    fn ratios(&self) -> Vec<(f64, f64)>;
}

impl Ratios for DeviationSweep {
    fn ratios(&self) -> Vec<(f64, f64)> {
        self.points.iter().map(|p| (p.value, p.ratio)).collect()
    }
}

impl Ratios for PatternSweep {
    fn ratios(&self) -> Vec<(f64, f64)> {
        self.points.iter().map(|p| (p.value, p.ratio)).collect()
    }
}

impl Ratios for Sweep {
    fn ratios(&self) -> Vec<(f64, f64)> {
        match self {
            Sweep::Deviation(d) => d.ratios(),
            Sweep::Pattern(p) => p.ratios(),
        }
    }
}

/// Favourable bands (ratio < 1) of a sweep, in order.
pub fn favourable_bands(s: &impl Ratios) -> Vec<Band> {
    let points = s.ratios();
    let mut bands = Vec::new();
    let mut cur: Option<Band> = None;
    for (value, ratio) in points {
        if ratio < 1.0 {
            match cur.as_mut() {
                Some(b) => {
                    b.to = value;
                    if ratio < b.best_ratio {
                        b.best_ratio = ratio;
                        b.best_value = value;
                    }
                }
                None => {
                    cur = Some(Band {
                        from: value,
                        to: value,
                        best_value: value,
                        best_ratio: ratio,
                    })
                }
            }
        } else if let Some(b) = cur.take() {
            bands.push(b);
        }
    }
    if let Some(b) = cur {
        bands.push(b);
    }
    bands
}
