//! Sweep output: JSON and CSV, and the favourable bands of a response.

use serde::Serialize;

use crate::analysis::sweep::Sweep;

pub fn to_json(s: &Sweep) -> Result<String, String> {
    serde_json::to_string_pretty(s).map_err(|e| format!("cannot serialise the sweep: {e}"))
}

pub fn to_csv(s: &Sweep) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let robust = s.points.iter().any(|p| p.rms.is_some());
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
    w.write_record(&header).map_err(|e| e.to_string())?;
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
        w.write_record(&row).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// A run of consecutive sweep points with ratio < 1 (the launcher helps), with its minimum.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Band {
    pub from: f64,
    pub to: f64,
    pub best_value: f64,
    pub best_ratio: f64,
}

/// Favourable bands (ratio < 1) of a sweep, in order.
pub fn favourable_bands(s: &Sweep) -> Vec<Band> {
    let mut bands = Vec::new();
    let mut cur: Option<Band> = None;
    for p in &s.points {
        if p.ratio < 1.0 {
            match cur.as_mut() {
                Some(b) => {
                    b.to = p.value;
                    if p.ratio < b.best_ratio {
                        b.best_ratio = p.ratio;
                        b.best_value = p.value;
                    }
                }
                None => {
                    cur = Some(Band {
                        from: p.value,
                        to: p.value,
                        best_value: p.value,
                        best_ratio: p.ratio,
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
