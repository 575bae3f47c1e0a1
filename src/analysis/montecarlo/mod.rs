//! Monte Carlo dispersion at the end condition (impact, a range or a time): a lot of rockets,
//! each with its own drawn tolerances, flown from the problem's launcher and from its rigid
//! reference with the same draws (common random numbers), and the statistics of both patterns
//! with seeded bootstrap intervals (docs/design.md §1.6).
//!
//! - [`draw`]: the draws of sample i, a pure function of (seed, i);
//! - [`run`]: flying the samples ([`MonteCarlo`]);
//! - [`stats`]: MPI, σ, probable errors, CEP, ellipses;
//! - [`bootstrap`]: percentile intervals, paired for ratios;
//! - [`shard`]: a run split over processes and merged.
//!
//! The result ([`MonteCarloResult`]) is a pure function of the sample records, so one process,
//! any thread count, or shards merged give the same bytes.

pub mod bootstrap;
pub mod budget;
pub mod draw;
pub mod estimate;
pub mod fixed;
pub mod inputs;
pub mod linear;
pub mod run;
pub mod shard;
pub mod stats;

use serde::{Deserialize, Serialize};

use crate::model::dispersion::{DispersionSpec, Estimator, Sampling};
use estimate::{Paired, Surrogate};

pub use bootstrap::{Bootstrap, Interval};
pub use budget::Budget;
pub use draw::SampleDraw;
pub use fixed::{FixedPatterns, FixedStats, Side};
pub use linear::{LinearModel, ReferenceInputs};
pub use run::{MonteCarlo, Nominal, Outcome, RoundOutcome, SampleRecord};
pub use stats::{PatternStats, Statistic, RAD_PER_MIL};

/// What identifies a run: shards of one run share it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunIdentity {
    pub problem: String,
    pub problem_hash: String,
    pub seed: u64,
    /// Samples the run asked for.
    pub samples: usize,
    pub rounds_per_sample: usize,
    pub end: String,
    pub max_failure_fraction: f64,
    pub nominal: Nominal,
    pub bootstrap: Bootstrap,
    /// What was drawn.
    pub dispersion: DispersionSpec,
    /// The problem's description (for the report).
    pub description: String,
    /// The problem's warnings (doubtful-but-legal input), carried into every output.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The linear map of the end point over the drawn inputs (the error budget's, and the
    /// control variate's surrogate), both launchers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear: Option<LinearModel>,
    /// The problem's launcher is already rigid: its rigid reference is the same flight, flown
    /// once (every ratio is 1 by construction).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub rigid_is_compliant: bool,
    /// The run compares the problem with a variant (`--versus`), flown in place of the rigid
    /// twin: every "rigid" quantity of the records is the variant's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub versus: Option<Versus>,
    /// The unit the terminal shows angles in (`report.angle_unit`).
    #[serde(default)]
    pub angle_unit: crate::problem::AngleUnit,
}

/// The variant of a `--versus` run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Versus {
    /// The overrides that make the variant from the problem, "KEY=VALUE" as given.
    pub overrides: Vec<String>,
    /// The variant problem's hash.
    pub problem_hash: String,
}

/// What the two sides of a run are called: the compliant launcher and its rigid reference, or
/// the base problem and its `--versus` variant.
#[derive(Clone, Debug, PartialEq)]
pub struct Sides {
    /// Short names ("compliant", "rigid"; "base", "variant").
    pub a: &'static str,
    pub b: &'static str,
    /// Names for a table's head or a figure's legend.
    pub a_long: String,
    pub b_long: String,
}

impl RunIdentity {
    /// The names of the run's two sides.
    pub fn sides(&self) -> Sides {
        match &self.versus {
            None => Sides {
                a: "compliant",
                b: "rigid",
                a_long: "compliant launcher".into(),
                b_long: "rigid reference".into(),
            },
            Some(v) => Sides {
                a: "base",
                b: "variant",
                a_long: "base (the problem as given)".into(),
                b_long: format!("variant ({})", v.overrides.join(", ")),
            },
        }
    }
}

/// A statistic in angular form: metres over the nominal range.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Angular {
    pub mrad: f64,
    pub mil: f64,
}

impl Angular {
    pub fn of(m: f64, range_m: f64) -> Angular {
        let rad = if range_m > 0.0 { m / range_m } else { 0.0 };
        Angular {
            mrad: 1e3 * rad,
            mil: rad / RAD_PER_MIL,
        }
    }
}

/// One launcher's pattern: the statistics, their angular forms and intervals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LauncherPattern {
    pub stats: PatternStats,
    pub sigma_range: Angular,
    pub sigma_deflection: Angular,
    pub pe_range: Angular,
    pub pe_deflection: Angular,
    pub cep: Angular,
    pub cep_aim: Angular,
    pub intervals: StatIntervals,
}

/// Bootstrap intervals of the statistics (metres; m² for the area).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StatIntervals {
    pub cep: Interval,
    pub cep_aim: Interval,
    pub sigma_range: Interval,
    pub sigma_deflection: Interval,
    pub ellipse_area: Interval,
}

/// Compliant / rigid ratios with paired intervals, and the unpaired interval of the CEP ratio
/// for comparison. A ratio whose rigid statistic is zero does not exist and is omitted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ratios {
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub cep: Option<Interval>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub cep_aim: Option<Interval>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub sigma_range: Option<Interval>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub sigma_deflection: Option<Interval>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub ellipse_area: Option<Interval>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub cep_unpaired: Option<Interval>,
}

/// A sample that could not fly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailureRecord {
    pub index: usize,
    pub launcher: String,
    pub reason: String,
    pub draw: SampleDraw,
}

/// The CEP and σ after the first n samples (the convergence figure).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConvergencePoint {
    pub n: usize,
    pub cep_m: Interval,
    pub sigma_range_m: Interval,
    pub sigma_deflection_m: Interval,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub cep_ratio: Option<Interval>,
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloResult {
    #[serde(flatten)]
    pub identity: RunIdentity,
    /// Samples with a result (flown or failed).
    pub samples_done: usize,
    /// Samples flown on both launchers; the statistics are over their rounds.
    pub samples_flown: usize,
    pub rounds_flown: usize,
    pub interrupted: bool,
    pub failures: Vec<FailureRecord>,
    /// More than `max_failure_fraction` of the samples failed.
    pub too_many_failures: bool,
    pub compliant: LauncherPattern,
    pub rigid: LauncherPattern,
    pub ratio: Ratios,
    pub convergence: Vec<ConvergencePoint>,
    /// The flown patterns' plain statistics, when the estimates above are corrected by the
    /// control variate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flown: Option<FlownStats>,
    /// Each dispersion source's share of σ² (when the run has its linear map).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<Budget>,
}

/// The plain statistics of the flown patterns (beside the control-variate estimates).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlownStats {
    pub compliant: PatternStats,
    pub rigid: PatternStats,
    /// The surrogate's statistics on the same draws.
    pub compliant_surrogate: PatternStats,
    pub rigid_surrogate: PatternStats,
}

/// The end points of the flown samples, in sample order: (compliant, rigid).
pub fn end_points(records: &[SampleRecord]) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let mut c = Vec::new();
    let mut r = Vec::new();
    for rec in records {
        if let Outcome::Flown { rounds } = &rec.outcome {
            for x in rounds {
                c.push(x.compliant_m);
                r.push(x.rigid_m);
            }
        }
    }
    (c, r)
}

fn pattern(stats: PatternStats, range_m: f64, iv: &[Interval; 5]) -> LauncherPattern {
    let a = |m| Angular::of(m, range_m);
    LauncherPattern {
        sigma_range: a(stats.sigma_range_m),
        sigma_deflection: a(stats.sigma_deflection_m),
        pe_range: a(stats.pe_range_m),
        pe_deflection: a(stats.pe_deflection_m),
        cep: a(stats.cep_m),
        cep_aim: a(stats.cep_aim_m),
        intervals: StatIntervals {
            cep: iv[0],
            cep_aim: iv[1],
            sigma_range: iv[2],
            sigma_deflection: iv[3],
            ellipse_area: iv[4],
        },
        stats,
    }
}

/// Sample counts of the convergence figure: 25, 50, 100, … up to n (and n itself).
fn convergence_counts(n: usize) -> Vec<usize> {
    let mut v = Vec::new();
    let mut k = 25;
    while k < n {
        v.push(k);
        k *= 2;
    }
    if n >= 2 {
        v.push(n);
    }
    v
}

/// The surrogate end points of the flown samples, in sample order: (compliant, rigid).
pub fn surrogate_points(
    l: &LinearModel,
    records: &[SampleRecord],
) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let mut c = Vec::new();
    let mut r = Vec::new();
    for rec in records {
        if let Outcome::Flown { rounds } = &rec.outcome {
            let (pc, pr) = l.predict(&l.inputs.values(&rec.draw));
            c.extend(pc.into_iter().take(rounds.len()));
            r.extend(pr.into_iter().take(rounds.len()));
        }
    }
    (c, r)
}

/// The paired interval of the CEP ratio over the flown samples of `records`.
pub fn cep_ratio(records: &[SampleRecord], nominal: &Nominal, b: &Bootstrap) -> Option<Interval> {
    let (c, r) = end_points(records);
    Paired {
        compliant: &c,
        rigid: &r,
        aims: nominal.aims(),
        surrogate: None,
        scrambles: None,
        cluster: b.cluster,
    }
    .intervals(b)
    .ratio[0]
}

impl MonteCarloResult {
    /// The paired interval of the compliant / rigid ratio of `stat`.
    pub fn ratio_interval(&self, stat: Statistic) -> Option<Interval> {
        let r = &self.ratio;
        match stat {
            Statistic::Cep => r.cep,
            Statistic::CepAim => r.cep_aim,
            Statistic::SigmaRange => r.sigma_range,
            Statistic::SigmaDeflection => r.sigma_deflection,
            Statistic::EllipseArea => r.ellipse_area,
        }
    }

    /// The statistics of `records` (the samples done, in index order from 0).
    pub fn of(
        identity: RunIdentity,
        records: &[SampleRecord],
        interrupted: bool,
    ) -> MonteCarloResult {
        let b = identity.bootstrap;
        let nominal = identity.nominal;
        let (c, r) = end_points(records);
        let failures: Vec<FailureRecord> = records
            .iter()
            .filter_map(|rec| match &rec.outcome {
                Outcome::Failed { launcher, reason } => Some(FailureRecord {
                    index: rec.index,
                    launcher: launcher.clone(),
                    reason: reason.clone(),
                    draw: rec.draw.clone(),
                }),
                Outcome::Flown { .. } => None,
            })
            .collect();
        let done = records.len();
        let too_many_failures =
            done > 0 && failures.len() as f64 > identity.max_failure_fraction * done as f64;
        // Both launchers are laid on the same aim: the rigid reference's nominal point (the
        // nominal arguments of a bootstrap serve the CEP about the aim only); a variant on its
        // own rigid nominal point.
        let aims = nominal.aims();
        let aim = aims[0];
        let spec = &identity.dispersion;
        let cv = spec.estimator == Estimator::ControlVariate;
        let linear = identity.linear.as_ref();
        let (ch, rh) = match (cv, linear) {
            (true, Some(l)) => surrogate_points(l, records),
            _ => (Vec::new(), Vec::new()),
        };
        let flown_samples: Vec<usize> = records
            .iter()
            .filter(|r| matches!(r.outcome, Outcome::Flown { .. }))
            .map(|r| r.index)
            .collect();
        let scrambles = match spec.sampling {
            Sampling::Random => None,
            Sampling::Sobol { scrambles } => Some(scrambles),
        };
        let paired = |k: usize| Paired {
            compliant: &c[..k],
            rigid: &r[..k],
            aims,
            surrogate: match (cv, linear) {
                (true, Some(l)) => Some(Surrogate {
                    compliant: &ch[..k],
                    rigid: &rh[..k],
                    compliant_reference: &l.compliant_reference,
                    rigid_reference: &l.rigid_reference,
                }),
                _ => None,
            },
            scrambles: scrambles.map(|count| {
                let cl = b.cluster.max(1);
                (
                    flown_samples[..k / cl].iter().map(|i| i % count).collect(),
                    count,
                )
            }),
            cluster: b.cluster,
        };
        let all = paired(c.len()).intervals(&b);
        // The convergence figure: intervals after the first k rounds flown (fewer replicates:
        // a figure, not a result).
        let fig = Bootstrap {
            replicates: b.replicates.min(200),
            ..b
        };
        // Counted in samples (whole clusters of rounds), reported in rounds.
        let cluster = b.cluster.max(1);
        let convergence = convergence_counts(c.len() / cluster)
            .into_iter()
            .map(|k| k * cluster)
            .map(|k| {
                let p = paired(k).intervals(&fig);
                ConvergencePoint {
                    n: k,
                    cep_m: p.a[0],
                    sigma_range_m: p.a[2],
                    sigma_deflection_m: p.a[3],
                    cep_ratio: p.ratio[0],
                }
            })
            .collect();
        let plain_c = PatternStats::of(&c, nominal.compliant_m, aim);
        let plain_r = PatternStats::of(&r, nominal.rigid_m, aims[1]);
        let (stats_c, stats_r, flown) = match (cv, linear) {
            (true, Some(l)) => {
                let hc = PatternStats::of(&ch, nominal.compliant_m, aim);
                let hr = PatternStats::of(&rh, nominal.rigid_m, aims[1]);
                (
                    estimate::corrected(&plain_c, &hc, &l.compliant_reference),
                    estimate::corrected(&plain_r, &hr, &l.rigid_reference),
                    Some(FlownStats {
                        compliant: plain_c,
                        rigid: plain_r,
                        compliant_surrogate: hc,
                        rigid_surrogate: hr,
                    }),
                )
            }
            _ => (plain_c, plain_r, None),
        };
        // The printed statistics are the estimator's, the values the intervals are about.
        let stats_c = estimate::with_estimates(stats_c, all.a.map(|i| i.value));
        let stats_r = estimate::with_estimates(stats_r, all.b.map(|i| i.value));
        let budget = linear.filter(|_| !c.is_empty()).map(|l| {
            Budget::of(
                &l.inputs,
                &l.compliant,
                &l.rigid,
                [stats_c.sigma_range_m, stats_c.sigma_deflection_m],
                [stats_r.sigma_range_m, stats_r.sigma_deflection_m],
            )
        });
        MonteCarloResult {
            samples_done: done,
            samples_flown: done - failures.len(),
            rounds_flown: c.len(),
            interrupted,
            too_many_failures,
            compliant: pattern(stats_c, nominal.ranges()[0], &all.a),
            rigid: pattern(stats_r, nominal.ranges()[1], &all.b),
            flown,
            budget,
            ratio: Ratios {
                cep: all.ratio[0],
                cep_aim: all.ratio[1],
                sigma_range: all.ratio[2],
                sigma_deflection: all.ratio[3],
                ellipse_area: all.ratio[4],
                cep_unpaired: all.cep_ratio_unpaired,
            },
            convergence,
            failures,
            identity,
        }
    }
}
