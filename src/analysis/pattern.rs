//! Statistics of a pattern of rounds (a salvo) in the report's terms (Christensen & Richardson 1977 §VI): the spread
//! (maximum minus minimum over every rocket of every ripple — "the total amplitude of the
//! dispersion", which the report calls a "3σ" value) and its 1σ half-amplitude estimate spread/6, beside the sample
//! standard deviation; for the impact pattern, the same in range and deflection.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::sim::firing::property_map;
use crate::sim::{Attitude, Round, SimError, Simulator};

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    pub mean: f64,
    /// Maximum minus minimum.
    pub spread: f64,
    /// The report's 1σ half-amplitude estimate, spread / 6.
    pub one_sigma_estimate: f64,
    /// Sample standard deviation.
    pub std_dev: f64,
}

impl Spread {
    pub fn of(v: &[f64]) -> Spread {
        let n = v.len().max(1) as f64;
        let mean = v.iter().sum::<f64>() / n;
        let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = v.iter().copied().fold(f64::INFINITY, f64::min);
        let spread = if v.is_empty() { 0.0 } else { max - min };
        let var = if v.len() > 1 {
            v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        Spread {
            mean,
            spread,
            one_sigma_estimate: spread / 6.0,
            std_dev: var.sqrt(),
        }
    }
}

/// Statistics of the tube-exit motion (θ, ψ, θ̇, ψ̇), rad and rad/s.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MotionStats {
    pub theta: Spread,
    pub psi: Spread,
    pub theta_rate: Spread,
    pub psi_rate: Spread,
}

impl MotionStats {
    pub fn of(a: &[Attitude]) -> MotionStats {
        let col = |f: fn(&Attitude) -> f64| Spread::of(&a.iter().map(f).collect::<Vec<_>>());
        MotionStats {
            theta: col(|x| x.theta_rad),
            psi: col(|x| x.psi_rad),
            theta_rate: col(|x| x.theta_rate_radps),
            psi_rate: col(|x| x.psi_rate_radps),
        }
    }
}

/// Impact pattern: range along the launch azimuth and deflection across it, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImpactStats {
    pub range: Spread,
    pub deflection: Spread,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PatternStats {
    pub rockets: usize,
    /// The measured motion (relaxation bias stripped when the salvo says so).
    pub measured: MotionStats,
    /// The raw tube-exit motion.
    pub raw: MotionStats,
    /// The reproducible part: the measured motion of the same ripple fired with perfect
    /// rockets (relaxation, exhaust impingement and the nominal rockets' own reactions). It is
    /// the same in every ripple, so a per-tube aim offset (boresight) could remove it — the
    /// report's remark that the exhaust "forcing function is reproducible" (§I h).
    pub deterministic: MotionStats,
    /// What remains once the reproducible part is removed rocket by rocket: measured minus the
    /// perfect-rocket ripple's value at the same firing.
    pub random: MotionStats,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impact: Option<ImpactStats>,
}

impl PatternStats {
    /// `nominal`: the rockets of one ripple fired with perfect rockets, indexed by firing.
    pub fn of(rockets: &[&Round], nominal: &[Round], azimuth_rad: f64) -> PatternStats {
        let measured: Vec<Attitude> = rockets.iter().map(|r| r.measured).collect();
        let random: Vec<Attitude> = rockets
            .iter()
            .filter_map(|r| {
                let n = nominal.iter().find(|n| n.firing == r.firing)?.measured;
                Some(Attitude {
                    theta_rad: r.measured.theta_rad - n.theta_rad,
                    psi_rad: r.measured.psi_rad - n.psi_rad,
                    theta_rate_radps: r.measured.theta_rate_radps - n.theta_rate_radps,
                    psi_rate_radps: r.measured.psi_rate_radps - n.psi_rate_radps,
                })
            })
            .collect();
        let deterministic: Vec<Attitude> = nominal.iter().map(|r| r.measured).collect();
        let raw: Vec<Attitude> = rockets.iter().map(|r| r.at_exit).collect();
        let (s, c) = azimuth_rad.sin_cos();
        let impacts: Vec<[f64; 2]> = rockets.iter().filter_map(|r| r.impact_m).collect();
        let impact = (!impacts.is_empty() && impacts.len() == rockets.len()).then(|| ImpactStats {
            range: Spread::of(
                &impacts
                    .iter()
                    .map(|p| c * p[0] + s * p[1])
                    .collect::<Vec<_>>(),
            ),
            deflection: Spread::of(
                &impacts
                    .iter()
                    .map(|p| -s * p[0] + c * p[1])
                    .collect::<Vec<_>>(),
            ),
        });
        PatternStats {
            rockets: rockets.len(),
            measured: MotionStats::of(&measured),
            raw: MotionStats::of(&raw),
            deterministic: MotionStats::of(&deterministic),
            random: MotionStats::of(&random),
            impact,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_and_sigma() {
        let s = Spread::of(&[1.0, 3.0, 2.0, 6.0]);
        assert_eq!(s.spread, 5.0);
        assert_eq!(s.mean, 3.0);
        assert!((s.one_sigma_estimate - 5.0 / 6.0).abs() < 1e-15);
        // Sample variance (4 + 0 + 1 + 9)/3.
        assert!((s.std_dev - (14.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }
}

/// A fired scenario with its statistics and the launcher's modes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FiringReport {
    pub name: String,
    pub firing_interval_s: f64,
    pub ripples: usize,
    pub stats: PatternStats,
    /// Coupled launcher natural frequencies, loaded and after the last firing, Hz.
    pub modes_loaded_hz: Vec<f64>,
    pub modes_after_hz: Vec<f64>,
    /// Launcher quantities loaded and after the last departure (`<name>_loaded_<unit>`,
    /// `<name>_after_<unit>`: the pod frequency on a fixed base of a vehicle launcher, …).
    #[serde(flatten)]
    pub launcher_loaded: BTreeMap<String, f64>,
    #[serde(flatten)]
    pub launcher_after: BTreeMap<String, f64>,
    /// Firing intervals in [0.25, 3.5] s that are a whole number of periods of a launcher mode
    /// of the ripple (n / f for f between the loaded and emptied modes): where the next rocket
    /// meets the residual motion of the last in phase (§VI, Figs. 24–25).
    pub resonant_intervals_s: Vec<ResonantInterval>,
    pub rockets: Vec<Round>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ResonantInterval {
    /// The interval range n/f_after … n/f_loaded, s.
    pub from_s: f64,
    pub to_s: f64,
    pub mode: usize,
    pub periods: usize,
}

/// Candidate resonant intervals: n periods of mode k, over the ripple's frequency range.
pub fn resonant_intervals(loaded: &[f64], after: &[f64]) -> Vec<ResonantInterval> {
    let mut v = Vec::new();
    for (k, (&a, &b)) in loaded.iter().zip(after).enumerate() {
        let (lo, hi) = (a.min(b), a.max(b));
        if lo <= 0.0 {
            continue;
        }
        for n in 1..=40usize {
            let (from, to) = (n as f64 / hi, n as f64 / lo);
            if from > 3.5 {
                break;
            }
            if to >= 0.25 {
                v.push(ResonantInterval {
                    from_s: from,
                    to_s: to,
                    mode: k,
                    periods: n,
                });
            }
        }
    }
    v.sort_by(|a, b| a.from_s.total_cmp(&b.from_s));
    v
}

/// Fire every ripple of the scenario and summarise the pattern.
pub fn fire(name: &str, sim: &Simulator) -> Result<FiringReport, SimError> {
    let s = sim.scenario();
    let rockets: Vec<Round> = sim
        .fire(false)?
        .ripples
        .into_iter()
        .flat_map(|r| r.rounds)
        .collect();
    let refs: Vec<&Round> = rockets.iter().collect();
    let nominal = sim.nominal().ripple(0, false)?.rounds;
    let stats = PatternStats::of(&refs, &nominal, s.launch.azimuth_rad);
    let all = vec![true; s.rounds.tubes.len()];
    let mut after = all.clone();
    for &t in &s.rounds.order {
        after[t] = false;
    }
    let modes_loaded_hz = sim.modes_hz(&all)?;
    let modes_after_hz = sim.modes_hz(&after)?;
    Ok(FiringReport {
        name: name.to_string(),
        firing_interval_s: s.rounds.interval_s,
        ripples: s.rounds.ripples,
        stats,
        resonant_intervals_s: resonant_intervals(&modes_loaded_hz, &modes_after_hz),
        modes_loaded_hz,
        modes_after_hz,
        launcher_loaded: property_map(&sim.launcher_properties(&all), "loaded"),
        launcher_after: property_map(&sim.launcher_properties(&after), "after"),
        rockets,
    })
}
