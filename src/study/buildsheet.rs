//! The build sheet of a design: what a launcher shop needs to build the optimum — per joint the
//! spring and damper (K = I (2πf)², C = 2ζ√(K I): docs/design.md §3.7), the launcher's natural
//! frequencies loaded and empty (the generalised eigenvalues of its linearised chain,
//! `sim::modes`), its inertia about the pivot loaded and empty, the rail (guidance and tip-off
//! travel, twist per revolution for the chosen spin), the pivot location and the firing
//! interval.

use std::f64::consts::PI;

use serde::Serialize;

use crate::model::launcher::Property;
use crate::problem::AngleUnit;
use crate::sim::{SimError, Simulator, Summary};

/// Significant figures the build sheet is printed with (the JSON keeps every digit).
pub const SIGNIFICANT_FIGURES: usize = 4;

/// One sprung launcher joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointSheet {
    pub name: &'static str,
    pub stiffness_nm_per_rad: f64,
    pub damping_nms_per_rad: f64,
    /// The stiffnesses over which ≥ 90 % of the optimum's gain over rigid is kept (from a
    /// frequency variable's tolerance band), N·m/rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_band_nm_per_rad: Option<[f64; 2]>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BuildSheet {
    /// Every free, sprung launcher joint.
    pub joints: Vec<JointSheet>,
    /// Launcher natural frequencies with every tube loaded, and empty, Hz (ascending).
    pub modes_loaded_hz: Vec<f64>,
    pub modes_empty_hz: Vec<f64>,
    /// Launcher inertias about its joints, loaded and empty (kg·m²).
    pub inertia_loaded: Vec<Property>,
    pub inertia_empty: Vec<Property>,
    pub guidance_length_m: f64,
    pub tipoff_length_m: f64,
    /// Rail length per revolution of the helix (signed: the handedness of the lead), m; `None`
    /// for a straight rail.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub twist_m_per_rev: Option<f64>,
    /// CG of the rocket at ignition aft of the pivot (pivot launcher), m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pivot_to_cg_m: Option<f64>,
    /// Time between ignitions (several rounds), s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub firing_interval_s: Option<f64>,
    /// The launcher's largest deflection and rate during the contact phases over the
    /// imperfection turned to every direction (one round), for sizing stops and dampers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub envelope: Option<Envelope>,
    /// The launcher's static sag under the rockets' weight at ignition, rad
    /// ([`crate::sim::Simulator::static_sag_rad`]; `None` when it cannot be solved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub static_sag_rad: Option<f64>,
}

/// The worst case over the imperfection direction (the file's imperfection turned by β), or
/// with a Monte Carlo objective a percentile of the drawn lot's rounds beside their largest.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Envelope {
    pub max_launcher_deflection_rad: f64,
    pub max_launcher_rate_radps: f64,
    /// Directions flown, evenly spaced over 360° (0 for a drawn lot).
    pub directions: usize,
    /// The drawn lot's percentile the two values above are (a Monte Carlo objective).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lot: Option<LotEnvelope>,
}

/// The launcher's loads over a drawn lot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LotEnvelope {
    pub percentile: f64,
    pub rounds: usize,
    /// The largest of the lot.
    pub largest_launcher_deflection_rad: f64,
    pub largest_launcher_rate_radps: f64,
}

impl Envelope {
    /// The loads of a drawn lot's rounds: percentile `p` and the largest.
    pub fn of_lot(rounds: &[crate::analysis::montecarlo::run::EogRecord], p: f64) -> Envelope {
        use crate::analysis::montecarlo::stats::quantile;
        let col = |f: fn(&crate::analysis::montecarlo::run::EogRecord) -> f64| -> Vec<f64> {
            rounds.iter().map(f).collect()
        };
        let (mut a, mut r) = (
            col(|x| x.max_launcher_angle_rad),
            col(|x| x.max_launcher_rate_radps),
        );
        let largest = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        Envelope {
            lot: Some(LotEnvelope {
                percentile: p,
                rounds: rounds.len(),
                largest_launcher_deflection_rad: largest(&a),
                largest_launcher_rate_radps: largest(&r),
            }),
            max_launcher_deflection_rad: quantile(&mut a, p / 100.0),
            max_launcher_rate_radps: quantile(&mut r, p / 100.0),
            directions: 0,
        }
    }
}

/// Directions of the build sheet's envelope (30° apart).
pub const ENVELOPE_DIRECTIONS: usize = 12;

/// Fly the design with its imperfection turned through `n` directions (and the nominal rocket)
/// and keep the largest launcher deflection and rate while the rocket is on it.
pub fn envelope(sim: &Simulator, n: usize) -> Result<Envelope, SimError> {
    let mut e = Envelope {
        max_launcher_deflection_rad: 0.0,
        max_launcher_rate_radps: 0.0,
        directions: n,
        lot: None,
    };
    for f in envelope_flights(sim, n)? {
        let c = f.contact;
        e.max_launcher_deflection_rad = e.max_launcher_deflection_rad.max(c.max_launcher_angle_rad);
        e.max_launcher_rate_radps = e.max_launcher_rate_radps.max(c.max_launcher_rate_radps);
    }
    Ok(e)
}

/// The flights of [`envelope`]: the nominal rocket, then the imperfection turned to each of `n`
/// directions (k·2π/n, k = 0 … n − 1). The design constraints on single-flight quantities are
/// evaluated on these flights too, so that a limit the user sets holds for the hardware the
/// build sheet sizes.
pub fn envelope_flights(sim: &Simulator, n: usize) -> Result<Vec<Summary>, SimError> {
    crate::analysis::direction::turned_flights(sim, n)
}

impl BuildSheet {
    /// The build sheet of the simulator's scenario (its rail resolved); `pivot_to_cg_m` is the
    /// problem's key when it has one.
    pub fn of(sim: &Simulator, pivot_to_cg_m: Option<f64>) -> Result<BuildSheet, SimError> {
        let s = sim.scenario();
        let n = s.rounds.tubes.len();
        let (loaded, empty) = (vec![true; n], vec![false; n]);
        let joints = sim
            .launcher_chain(&loaded)
            .joints
            .iter()
            .filter(|j| j.free && j.stiffness > 0.0)
            .map(|j| JointSheet {
                name: j.name,
                stiffness_nm_per_rad: j.stiffness,
                damping_nms_per_rad: j.damping,
                stiffness_band_nm_per_rad: None,
            })
            .collect();
        let lead = sim.rail().lead_rad_per_m;
        Ok(BuildSheet {
            joints,
            modes_loaded_hz: sim.modes_hz(&loaded)?,
            modes_empty_hz: sim.modes_hz(&empty)?,
            inertia_loaded: sim.launcher_properties(&loaded),
            inertia_empty: sim.launcher_properties(&empty),
            guidance_length_m: s.rail.guidance_length_m,
            tipoff_length_m: s.rail.tipoff_length_m,
            twist_m_per_rev: (lead != 0.0).then(|| 2.0 * PI / lead),
            pivot_to_cg_m,
            firing_interval_s: (s.rounds.total() > 1).then_some(s.rounds.interval_s),
            envelope: None,
            static_sag_rad: sim.static_sag_rad().ok(),
        })
    }

    /// The sheet as (item, value with unit) rows, to `SIGNIFICANT_FIGURES` figures.
    pub fn rows(&self, au: AngleUnit) -> Vec<(String, String)> {
        let g = |x: f64| sig(x, SIGNIFICANT_FIGURES);
        let list = |v: &[f64]| v.iter().map(|&x| g(x)).collect::<Vec<_>>().join(", ");
        let mut rows = Vec::new();
        for j in &self.joints {
            let short = j.name.strip_prefix("launcher_").unwrap_or(j.name);
            let axis = short.replace('_', " ");
            rows.push((
                format!("{axis} spring K"),
                match j.stiffness_band_nm_per_rad {
                    Some([lo, hi]) => format!(
                        "{} N·m/rad ({} … {} keeps ≥ 90 % of the optimum's gain over rigid, ζ held)",
                        g(j.stiffness_nm_per_rad),
                        g(lo),
                        g(hi)
                    ),
                    None => format!("{} N·m/rad", g(j.stiffness_nm_per_rad)),
                },
            ));
            rows.push((
                format!("{axis} damper C"),
                format!("{} N·m·s/rad", g(j.damping_nms_per_rad)),
            ));
            // ζ = C / (2 √(K I)) with the loaded inertia about this axis (docs/design.md §3.7),
            // where the launcher reports one.
            let inertia = self
                .inertia_loaded
                .iter()
                .find(|p| p.name == format!("{short}_inertia"))
                .map(|p| p.value);
            if let Some(i) = inertia.filter(|i| *i > 0.0) {
                let zeta = j.damping_nms_per_rad / (2.0 * (j.stiffness_nm_per_rad * i).sqrt());
                rows.push((format!("{axis} damping ratio ζ (loaded)"), g(zeta)));
            }
        }
        rows.push((
            "natural frequencies, loaded".into(),
            format!("{} Hz", list(&self.modes_loaded_hz)),
        ));
        rows.push((
            "natural frequencies, empty".into(),
            format!("{} Hz", list(&self.modes_empty_hz)),
        ));
        for (label, props) in [
            ("loaded", &self.inertia_loaded),
            ("empty", &self.inertia_empty),
        ] {
            for p in props.iter() {
                rows.push((
                    format!("{} ({label})", p.name.replace('_', " ")),
                    format!("{} {}", g(p.value), unit_text(p.unit)),
                ));
            }
        }
        if let Some(d) = self.pivot_to_cg_m {
            rows.push(("rocket CG aft of the pivot".into(), format!("{} m", g(d))));
        }
        rows.push((
            "guidance length".into(),
            format!("{} m", g(self.guidance_length_m)),
        ));
        if self.tipoff_length_m > 0.0 {
            rows.push((
                "tip-off travel".into(),
                format!("{} m", g(self.tipoff_length_m)),
            ));
        }
        rows.push((
            "rail twist".into(),
            match self.twist_m_per_rev {
                Some(t) => format!(
                    "{} m per revolution (solved for this problem's spin at EOG and launch)",
                    g(t)
                ),
                None => "straight".into(),
            },
        ));
        if let Some(t) = self.firing_interval_s {
            rows.push(("firing interval".into(), format!("{} s", g(t))));
        }
        if let Some(sag) = self.static_sag_rad {
            rows.push((
                "static sag under the rockets' weight".into(),
                format!(
                    "{} {} (set the laying for it{})",
                    g(au.per_rad() * sag),
                    au.label(),
                    if sag > crate::sim::SAG_WARNING_RAD {
                        "; above the 50 mrad of a small-angle launcher: stiffen it"
                    } else {
                        ""
                    }
                ),
            ));
        }
        rows.extend(self.envelope_rows(au));
        rows
    }

    /// The launcher's loads for sizing the stops and dampers: the worst of the envelope's
    /// directions, or a drawn lot's percentile beside its largest.
    fn envelope_rows(&self, au: AngleUnit) -> Vec<(String, String)> {
        let g = |x: f64| sig(x, SIGNIFICANT_FIGURES);
        let a = |x: f64| g(au.per_rad() * x);
        let mut rows = Vec::new();
        match (&self.envelope, self.envelope.and_then(|e| e.lot)) {
            (Some(e), None) => {
                rows.push((
                "max launcher deflection".into(),
                format!(
                    "{} {} (worst of {} imperfection directions and the nominal rocket: size the stops for it)",
                    a(e.max_launcher_deflection_rad),
                    au.label(),
                    e.directions
                ),
            ));
                rows.push((
                    "max launcher rate".into(),
                    format!(
                        "{} {}/s (same flights: size the dampers for it)",
                        a(e.max_launcher_rate_radps),
                        au.label()
                    ),
                ));
            }
            (Some(e), Some(l)) => {
                rows.push((
                "max launcher deflection".into(),
                format!(
                    "{} {} ({} percentile of the {} drawn rounds; the largest {} {}: size the stops for it)",
                    a(e.max_launcher_deflection_rad),
                    au.label(),
                    ordinal(l.percentile),
                    l.rounds,
                    a(l.largest_launcher_deflection_rad),
                    au.label()
                ),
            ));
                rows.push((
                    "max launcher rate".into(),
                    format!(
                        "{} {}/s ({} percentile; the largest {} {}/s: size the dampers for it)",
                        a(e.max_launcher_rate_radps),
                        au.label(),
                        ordinal(l.percentile),
                        a(l.largest_launcher_rate_radps),
                        au.label()
                    ),
                ));
            }
            _ => {}
        }
        rows
    }
}

/// A percentile as an ordinal: 99 → "99th", 92.5 → "92.5th", 51 → "51st".
pub fn ordinal(p: f64) -> String {
    // Rounded to 1e-6: 100 − 99.9 prints as 0.1, not 0.09999999999999432.
    let p = (p * 1e6).round() / 1e6;
    let s = format!("{p}");
    let suffix = if p.fract() != 0.0 {
        "th"
    } else {
        match (p as u64 % 100, p as u64 % 10) {
            (11..=13, _) => "th",
            (_, 1) => "st",
            (_, 2) => "nd",
            (_, 3) => "rd",
            _ => "th",
        }
    };
    format!("{s}{suffix}")
}

/// `x` to `n` significant figures (plain from 1e-3 to below 1e7, scientific otherwise).
pub fn sig(x: f64, n: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if !(-3..7).contains(&e) {
        return format!("{x:.prec$e}", prec = n.saturating_sub(1));
    }
    let decimals = n as i32 - 1 - e;
    if decimals >= 0 {
        format!("{x:.prec$}", prec = decimals as usize)
    } else {
        // More integer digits than figures: round them (227536 → 227500).
        let unit = 10f64.powi(-decimals);
        format!("{:.0}", (x / unit).round() * unit)
    }
}

/// A launcher property's unit as a reader writes it: its key suffix ("kgm2", "hz") in the
/// report's notation; an unknown one as it is.
fn unit_text(unit: &str) -> &str {
    match unit {
        "kgm2" => "kg·m²",
        "hz" => "Hz",
        "m" => "m",
        "rad" => "rad",
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::{ordinal, sig, unit_text};

    #[test]
    fn ordinals() {
        assert_eq!(ordinal(99.0), "99th");
        assert_eq!(ordinal(92.5), "92.5th");
        assert_eq!(ordinal(51.0), "51st");
        assert_eq!(ordinal(62.0), "62nd");
        assert_eq!(ordinal(73.0), "73rd");
        assert_eq!(ordinal(100.0), "100th");
        assert_eq!(ordinal(111.0), "111th");
        assert_eq!(ordinal(100.0 - 99.9), "0.1th");
    }

    #[test]
    fn significant_figures() {
        assert_eq!(sig(12345.678, 4), "12350");
        assert_eq!(sig(227536.0, 4), "227500");
        assert_eq!(sig(4.082824, 4), "4.083");
        assert_eq!(sig(0.0123456, 4), "0.01235");
        assert_eq!(sig(2.0e7, 4), "2.000e7");
        assert_eq!(sig(1774.4, 4), "1774");
        assert_eq!(sig(-1.5e-5, 3), "-1.50e-5");
    }

    /// The vehicle launcher's pod frequency printed "3.700 kg·m²" (issue 22, item 5): a
    /// property's line carries its own unit.
    #[test]
    fn a_property_line_carries_its_own_unit() {
        assert_eq!(unit_text("hz"), "Hz");
        assert_eq!(unit_text("kgm2"), "kg·m²");
        assert_eq!(unit_text("n_m_per_rad"), "n_m_per_rad");
    }
}
