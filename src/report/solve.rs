//! `launchopt solve` outputs: solve.json and a Markdown report with SVG figures, all written
//! atomically into the output directory.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::atomic;
use super::plot::{svg, Chart, Series};
use super::ReportError;
use crate::analysis::history::{deviation_history, launcher_history};
use crate::analysis::ideal::IdealLaunch;
use crate::analysis::measure::Dispersion;
use crate::analysis::montecarlo::MonteCarloResult;
use crate::optimize::slices::Slice;
use crate::optimize::solve::SolveResult;
use crate::problem::AngleUnit;
use crate::sim::{Attitude, Round, Simulator};
use crate::study::buildsheet::sig;
use crate::study::objective::{DesignDetails, Reference, SalvoOutcome, ScenarioObjective};
use crate::study::solve::{SolveReport, VariableReport};

type Objective = ScenarioObjective;
type Result_ = SolveResult<DesignDetails>;

#[derive(Serialize)]
struct SolveJson<'a> {
    problem: &'a str,
    objective: &'a str,
    robust: &'a str,
    result: &'a Result_,
    #[serde(skip_serializing_if = "Option::is_none")]
    ideal_launch: Option<&'a IdealLaunch>,
    slices: &'a [Slice],
    #[serde(skip_serializing_if = "Option::is_none")]
    montecarlo: Option<&'a MonteCarloResult>,
    /// The optimum on an independent sample set (the next seed).
    #[serde(skip_serializing_if = "Option::is_none")]
    out_of_sample: Option<&'a MonteCarloResult>,
    /// The one-rocket proxy beside the Monte Carlo answer.
    #[serde(skip_serializing_if = "Option::is_none")]
    proxy: Option<&'a crate::study::solve::ProxyComparison>,
    basis: &'a str,
    /// Whether the best design beats the rigid launcher (its ratio below 1).
    beats_rigid: bool,
    /// The rigid reference the ratio is taken to.
    reference: &'a Reference,
    /// Per variable: bound, tolerance band, favourable band.
    variables: &'a [VariableReport],
    #[serde(skip_serializing_if = "Option::is_none")]
    build_sheet: Option<&'a crate::study::buildsheet::BuildSheet>,
    /// The perfect rocket from the optimum's launcher against the rigid one (one round).
    #[serde(skip_serializing_if = "Option::is_none")]
    nominal_jump: Option<&'a crate::analysis::deviation::Deviation>,
    /// Each plane's RMS over the imperfection direction: [optimum, rigid reference].
    #[serde(skip_serializing_if = "Option::is_none")]
    plane_rms: Option<&'a [crate::analysis::direction::PlaneRms; 2]>,
}

pub fn to_json(
    name: &str,
    obj: &Objective,
    report: &SolveReport,
    warnings: &[String],
) -> Result<String, ReportError> {
    let j = SolveJson {
        problem: name,
        objective: obj.spec().objective.name(),
        robust: obj.spec().robust.name(),
        result: &report.result,
        ideal_launch: report.ideal_launch.as_ref(),
        slices: &report.slices,
        montecarlo: report.montecarlo.as_ref(),
        out_of_sample: report.out_of_sample.as_ref(),
        proxy: report.proxy.as_ref(),
        basis: obj.spec().basis.name(),
        beats_rigid: report.beats_rigid(),
        reference: obj.reference(),
        variables: &report.variables,
        build_sheet: report.build_sheet.as_ref(),
        nominal_jump: report.nominal_jump.as_ref(),
        plane_rms: report.plane_rms.as_ref(),
    };
    super::json_with_warnings(&j, warnings)
}

fn is_pattern(obj: &Objective) -> bool {
    matches!(obj.spec().objective, Dispersion::Pattern(_))
}

/// Write solve.json, solve.md and the figures into `dir` (created if needed).
pub fn write_all(
    dir: &Path,
    name: &str,
    obj: &Objective,
    report: &SolveReport,
    au: AngleUnit,
    warnings: &[String],
) -> Result<Vec<String>, ReportError> {
    let r = &report.result;
    let ideal = report.ideal_launch.as_ref();
    let slices = &report.slices;
    let mut written = Vec::new();
    let json = to_json(name, obj, report, warnings)?;
    let mut md = String::new();
    let spec = obj.spec();
    let _ = writeln!(
        md,
        "# launchopt solve — {name}{}\n",
        if r.interrupted { " (INTERRUPTED)" } else { "" }
    );
    if r.interrupted {
        let _ = writeln!(
            md,
            "**Interrupted**: the result is the best found before the stop.\n"
        );
    }
    if let Dispersion::MonteCarlo(_) = spec.objective {
        let _ = writeln!(md, "Objective: Monte Carlo `{}` ratio to the rigid launcher, over samples 0 … {} of `[dispersion]` (the same samples for every design and both launchers); {} evaluations (seed {}).\n", spec.objective.name(), spec.montecarlo_samples.saturating_sub(1), r.evaluations, spec.search.seed);
    } else if is_pattern(obj) {
        let _ = writeln!(md, "Objective: `{}` ratio to the same salvo on the rigid launcher (σ over every rocket of every ripple); {} evaluations (seed {}).\n", spec.objective.name(), r.evaluations, spec.search.seed);
    } else {
        let _ = writeln!(md, "Objective: `{}` ratio to the rigid launcher (robust over the imperfection direction: {}); {} evaluations (seed {}).\n", spec.objective.name(), spec.robust.name(), r.evaluations, spec.search.seed);
    }
    let basis = match spec.basis {
        crate::problem::DesignBasis::RigidReference => {
            "the rigid reference: the rigid launcher of the problem as written, flown once"
        }
        crate::problem::DesignBasis::OwnRigid => "each design's own rigid launcher",
    };
    let _ = writeln!(
        md,
        "Ratios are to {basis} (`design.basis = \"{}\"`).\n",
        spec.basis.name()
    );
    optimum_table(&mut md, report, &spec.variables, &r.best.x);
    let (k, unit) = au.show(spec.objective.unit());
    let _ = writeln!(
        md,
        "\n`{}` {} {unit} at the optimum, {} {unit} on the rigid reference: ratio {:.4}.\n",
        spec.objective.name(),
        sig(k * r.best.details.measure, 5),
        sig(k * r.best.details.rigid_measure, 5),
        r.best.value
    );
    if let Some(text) = report.no_gain_text() {
        let _ = writeln!(md, "**{text}**\n");
    }
    planes_section(&mut md, obj, report, au);
    if let Some(b) = &report.build_sheet {
        let _ = writeln!(
            md,
            "## Build sheet\n\n{} significant figures (every digit in solve.json).\n\n| item | value |\n|---|---|",
            crate::study::buildsheet::SIGNIFICANT_FIGURES
        );
        for (item, value) in b.rows(au) {
            let _ = writeln!(md, "| {item} | {value} |");
        }
        let _ = writeln!(md);
    }
    if let Some(o) = &r.best.details.salvo {
        salvo_table(&mut md, o);
    }
    montecarlo_sections(&mut md, obj, report);
    let _ = writeln!(md, "## Every distinct local optimum\n\n| # | design | ratio | max violation | start | evaluations |\n|---|---|---|---|---|---|");
    for (i, o) in r.optima.iter().enumerate() {
        let _ = writeln!(
            md,
            "| {} | {:?} | {:.4} | {:.3} | {:?} | {} |",
            i + 1,
            o.x,
            o.ratio,
            o.max_violation,
            o.start,
            o.evaluations
        );
    }
    let _ = writeln!(md, "\n## Constraints at the optimum\n");
    if r.constraint_names.is_empty() {
        let _ = writeln!(md, "No constraints.\n");
    } else {
        let _ = writeln!(
            md,
            "| constraint | value | limit | g (≤ 0 satisfied; 0 = active) |\n|---|---|---|---|"
        );
        let text = r
            .best
            .details
            .derived
            .map_or_else(Vec::new, |d| d.constraint_text(&obj.spec().constraints, au));
        for (i, (n, g)) in r
            .constraint_names
            .iter()
            .zip(&r.best.constraints)
            .enumerate()
        {
            let (v, l) = text.get(i).cloned().unwrap_or_default();
            let _ = writeln!(md, "| {n} | {v} | {l} | {g:+.4} |");
        }
        if let Some(d) = &r.best.details.derived {
            let _ = writeln!(md, "\nThe values are {}.", d.basis_text());
            let (a, l) = (au.per_rad(), au.label());
            let _ = writeln!(md, "\nDerived: max launcher deflection {} {l}, max launcher rate {} {l}/s, EOG speed {:.2} m/s, max tip-off angle {} {l}, max stiffness {} N·m/rad. SQP polish used: {}.\n", sig(a * d.max_launcher_deflection_rad, 4), sig(a * d.max_launcher_rate_radps, 4), d.eog_speed_mps, sig(a * d.max_tipoff_angle_rad, 4), sig(d.max_stiffness_nm_per_rad, 4), r.sqp_used);
        }
    }
    let _ = writeln!(
        md,
        "## Sensitivities at the optimum\n\nRatio change for a step of ±2% of each range (or one grid step); at a minimum both are ≥ 0 and their size ranks how sharply the design is tuned in each variable. The central-difference slope is also given (at a kink-shaped minimum of a norm it measures asymmetry, not steepness).\n\n| variable | Δratio (+) | Δratio (−) | ∂ratio/∂x | × range |\n|---|---|---|---|---|"
    );
    for s in &r.sensitivities {
        let _ = writeln!(
            md,
            "| `{}` | {:+.4} | {:+.4} | {} | {:+.4} |",
            s.key,
            s.ratio_change_up,
            s.ratio_change_down,
            signed_sig(s.d_ratio_dx),
            s.d_ratio_per_range
        );
    }
    if let Some(il) = ideal {
        let (k, l) = (au.per_rad(), au.label());
        let a = |x: f64| signed_sig(k * x);
        let _ = writeln!(md, "\n## Ideal launch conditions (Cochran 1980 §2.4)\n\nRocket-only deviation to null: Δψ_w {}, Δγ {} {l}. Smallest EOG state change that nulls it (clarabel QP on the linearised free-flight map), beside what this launcher delivers:\n", a(il.rigid_deviation[0]), a(il.rigid_deviation[1]));
        let _ = write!(md, "| input |");
        for s in &il.solutions {
            let _ = write!(md, " ideal ({}) |", s.allowed);
        }
        let _ = writeln!(md, " delivered |");
        let _ = writeln!(md, "|---|{}---|", "---|".repeat(il.solutions.len()));
        for (name, cells) in ideal_rows(il, au) {
            let _ = writeln!(md, "| {name} | {} |", cells.join(" | "));
        }
        let _ = writeln!(
            md,
            "\nWith the delivered change the map predicts Δψ_w {}, Δγ {} {l} (simulated {}, {}).\n",
            a(il.predicted[0]),
            a(il.predicted[1]),
            a(il.simulated[0]),
            a(il.simulated[1])
        );
    }

    // Figures.
    let conv = Chart {
        title: "Convergence: best objective so far".into(),
        x_label: "evaluation".into(),
        y_label: "best penalised ratio".into(),
        series: vec![Series {
            name: "best so far".into(),
            points: r
                .history
                .iter()
                .enumerate()
                .map(|(i, v)| ((i + 1) as f64, *v))
                .collect(),
        }],
        hlines: vec![("rigid = 1".into(), 1.0)],
        vlines: vec![],
        bands: Vec::new(),
        markers: Vec::new(),
        pair_markers: false,
    };
    let mut files: Vec<(String, String)> = vec![("convergence.svg".to_string(), svg(&conv)?)];
    let _ = writeln!(md, "## Figures\n\n![convergence](convergence.svg)\n");
    for (i, s) in slices.iter().enumerate() {
        let file = format!("slice_{i}.svg");
        let c = Chart {
            title: format!(
                "Ratio to the rigid reference along the {}, through the optimum",
                super::plot::key_label(&s.key)
            ),
            x_label: super::plot::key_label(&s.key),
            y_label: format!("{} / rigid reference", spec.objective.name()),
            series: vec![Series {
                name: format!("{} ratio (others at the optimum)", spec.objective.name()),
                points: s.points.clone(),
            }],
            hlines: vec![("rigid = 1".into(), 1.0)],
            vlines: vec![("optimum".into(), r.best.x[i])],
            bands: Vec::new(),
            markers: Vec::new(),
            pair_markers: false,
        };
        files.push((file.clone(), svg(&c)?));
        let _ = writeln!(md, "![objective along {}]({file})\n", s.key);
    }
    if let Some(m) = &report.montecarlo {
        // The optimum's Monte Carlo output set, as `launchopt montecarlo` writes it.
        let id = &m.identity;
        for (f, bytes) in super::montecarlo::files(
            m,
            &id.dispersion,
            &report.montecarlo_records,
            &id.description,
        )? {
            let text = String::from_utf8_lossy(&bytes).into_owned();
            files.push((format!("montecarlo/{f}"), text));
        }
        let _ = writeln!(md, "![impact pattern at the optimum](montecarlo/scatter.svg)\n\nThe optimum's Monte Carlo report: [montecarlo/montecarlo.md](montecarlo/montecarlo.md) (samples, draws, histograms, convergence).\n");
    } else if is_pattern(obj) {
        salvo_figures(obj, r, &mut md, &mut files, au)?;
    } else {
        flight_figures(obj, r, &mut md, &mut files, au)?;
    }
    files.push(("solve.json".to_string(), json));
    files.push(("solve.md".to_string(), md));
    // Everything is computed before anything is written: a failure above leaves the directory
    // as it was. Figures of an earlier run that this run does not produce are removed so the
    // directory never mixes two runs.
    let mut created = atomic::create_dirs(dir).map_err(|e| ReportError::io(dir, e))?;
    let sub = dir.join("montecarlo");
    if report.montecarlo.is_some() {
        created.extend(atomic::create_dirs(&sub).map_err(|e| ReportError::io(&sub, e))?);
    } else if sub.join("montecarlo.json").is_file() {
        // An earlier Monte Carlo solve's output set: this run has none, so the directory
        // must not mix the two.
        let _ = std::fs::remove_dir_all(&sub);
    }
    if let Ok(entries) = std::fs::read_dir(dir) {
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            let ours = name.starts_with("slice_") && name.ends_with(".svg")
                || [
                    "launcher.svg",
                    "deviations.svg",
                    "salvo_pitch.svg",
                    "salvo_yaw.svg",
                ]
                .contains(&name.as_str());
            if ours && !files.iter().any(|(f, _)| *f == name) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
    let set: Vec<(std::path::PathBuf, Vec<u8>)> = files
        .iter()
        .map(|(name, text)| (dir.join(name), text.clone().into_bytes()))
        .collect();
    if let Err(e) = atomic::write_set(&set) {
        atomic::remove_created(&created);
        return Err(e);
    }
    written.extend(files.iter().map(|(name, _)| name.clone()));
    Ok(written)
}

/// The Monte Carlo statistics of the optimum beside its rigid reference, with 95 % bootstrap
/// intervals, in metres and mrad at the nominal range.
/// A Monte Carlo objective's sections: the optimum's pattern and error budget, the one-rocket
/// proxy beside it, and the out-of-sample check.
fn montecarlo_sections(md: &mut String, obj: &Objective, report: &SolveReport) {
    if let Some(m) = &report.montecarlo {
        let _ = writeln!(md, "### Monte Carlo at the optimum\n");
        montecarlo_table(md, m);
        if let Some(b) = &m.budget {
            md.push_str(
                &super::montecarlo::budget_markdown(b, &m.identity.sides())
                    .replace("## Error budget", "### Error budget at the optimum"),
            );
        }
    }
    let proxy = proxy_lines(report, obj.spec().variables.first().map(|v| v.key.as_str()));
    if !proxy.is_empty() {
        let _ = writeln!(md, "### The one-rocket proxy beside the impact pattern\n");
        for line in proxy {
            let _ = writeln!(md, "{line}\n");
        }
    }
    if let Some(m) = &report.out_of_sample {
        let _ = writeln!(
            md,
            "### Out-of-sample check\n\nThe optimum was chosen on samples 0 … {} of seed {}; the same design scored on the independent sample set of seed {}:\n",
            m.identity.samples.saturating_sub(1),
            report
                .montecarlo
                .as_ref()
                .map_or(m.identity.seed, |x| x.identity.seed),
            m.identity.seed
        );
        montecarlo_table(md, m);
        for line in straddles_one(m) {
            let _ = writeln!(md, "{line}\n");
        }
    }
}

/// The one-rocket proxy beside the impact pattern, and what the error budget says of the gap.
pub fn proxy_lines(report: &SolveReport, variable: Option<&str>) -> Vec<String> {
    let (Some(p), Some(m)) = (&report.proxy, &report.montecarlo) else {
        return Vec::new();
    };
    let mut out = vec![format!(
        "The one-rocket proxy (direction-robust angular deviation of one rocket with a {:.1} mrad thrust misalignment and nothing else, at this launch): ratio {:.3} at this design.",
        1e3 * p.misalignment_rad,
        p.ratio_at_optimum
    )];
    if let (Some(x), Some(r), Some(v)) = (p.proxy_optimum_x, p.proxy_optimum_ratio, variable) {
        out.push(format!(
            "Optimised on the proxy alone ({} points over the range of {v}), the answer would be {} with a proxy ratio of {r:.3}.",
            crate::study::solve::PROXY_SWEEP,
            crate::study::buildsheet::sig(x, 4)
        ));
    }
    if let Some(b) = &m.budget {
        const OWN: [&str; 5] = [
            "thrust_misalignment_rad",
            "thrust_offset_m",
            "dynamic_imbalance_rad",
            "cg_offset_m",
            crate::analysis::montecarlo::budget::CROSS_ROW,
        ];
        let (mut c, mut g) = ([0.0; 2], [0.0; 2]);
        for row in b.rows.iter().filter(|r| OWN.contains(&r.source.as_str())) {
            for k in 0..2 {
                c[k] += row.compliant_var_m2[k];
                g[k] += row.rigid_var_m2[k];
            }
        }
        let ratio = |k: usize| {
            if g[k] > 0.0 {
                (c[k].max(0.0) / g[k]).sqrt()
            } else {
                f64::NAN
            }
        };
        let share = |k: usize| 100.0 * g[k] / b.rigid_total_m2[k].max(f64::MIN_POSITIVE);
        let per: Vec<String> = b
            .rows
            .iter()
            .filter(|r| OWN[..4].contains(&r.source.as_str()) && r.rigid_var_m2[1] > 0.0)
            .map(|r| {
                format!(
                    "{} ×{:.3} ({:.1} % of the rigid σ² deflection)",
                    r.source,
                    (r.compliant_var_m2[1].max(0.0) / r.rigid_var_m2[1]).sqrt(),
                    100.0 * r.rigid_var_m2[1] / b.rigid_total_m2[1].max(f64::MIN_POSITIVE)
                )
            })
            .collect();
        if !per.is_empty() {
            out.push(format!(
                "Per imperfection, this launcher scales the deflection σ by: {}. The proxy rocket carries a thrust misalignment only; the lot's deflection is set by whichever imperfection dominates it, and a launcher tuned for one can amplify another.",
                per.join(", ")
            ));
        }
        out.push(format!(
            "Why the impact pattern's ratio is nearer 1: the launcher acts on the rocket's own imperfections (thrust misalignment, thrust-line offset, dynamic imbalance, CG offset), whose σ it scales by {:.3} in deflection and {:.3} in range (from the error budget); on the rigid launcher they hold {:.1} % of σ² deflection and {:.1} % of σ² range. The rest — impulse, drag, laying, wind, the launcher's own tolerances — the launcher cannot correct, and it dominates range.",
            ratio(1),
            ratio(0),
            share(1),
            share(0)
        ));
    }
    out
}

/// A sentence for each compliant/rigid ratio whose interval includes 1.
pub fn straddles_one(m: &MonteCarloResult) -> Vec<String> {
    let r = &m.ratio;
    [
        ("CEP about the MPI", &r.cep),
        ("CEP about the aim", &r.cep_aim),
        ("σ range", &r.sigma_range),
        ("σ deflection", &r.sigma_deflection),
    ]
    .iter()
    .filter_map(|(name, i)| {
        i.filter(|i| i.low <= 1.0 && 1.0 <= i.high).map(|i| {
            format!(
                "The {name} ratio's interval [{:.3}, {:.3}] includes 1: on these samples the design is not distinguishable from the rigid launcher in that statistic.",
                i.low, i.high
            )
        })
    })
    .collect()
}

fn montecarlo_table(md: &mut String, m: &MonteCarloResult) {
    let id = &m.identity;
    let _ = writeln!(
        md,
        "{} samples of seed {} ({} flown, {} failed), end {}, nominal range {:.1} m. {}\n",
        m.samples_done,
        id.seed,
        m.samples_flown,
        m.failures.len(),
        id.end,
        id.nominal.range_m,
        super::montecarlo::estimator_text(m)
    );
    let _ = writeln!(
        md,
        "| statistic | optimum | rigid reference | ratio (paired) |\n|---|---|---|---|"
    );
    let iv = |i: &crate::analysis::montecarlo::Interval, unit: &str| {
        format!("{:.2} {unit} [{:.2}, {:.2}]", i.value, i.low, i.high)
    };
    let ratio = |i: &Option<crate::analysis::montecarlo::Interval>| match i {
        Some(i) => format!("{:.3} [{:.3}, {:.3}]", i.value, i.low, i.high),
        None => "—".to_string(),
    };
    let (c, g) = (&m.compliant, &m.rigid);
    for (name, a, b, q) in [
        (
            "CEP about the MPI",
            &c.intervals.cep,
            &g.intervals.cep,
            &m.ratio.cep,
        ),
        (
            "CEP about the aim",
            &c.intervals.cep_aim,
            &g.intervals.cep_aim,
            &m.ratio.cep_aim,
        ),
        (
            "σ range",
            &c.intervals.sigma_range,
            &g.intervals.sigma_range,
            &m.ratio.sigma_range,
        ),
        (
            "σ deflection",
            &c.intervals.sigma_deflection,
            &g.intervals.sigma_deflection,
            &m.ratio.sigma_deflection,
        ),
    ] {
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} |",
            iv(a, "m"),
            iv(b, "m"),
            ratio(q)
        );
    }
    let _ = writeln!(
        md,
        "| 1σ ellipse area | {} | {} | {} |",
        iv(&c.intervals.ellipse_area, "m²"),
        iv(&g.intervals.ellipse_area, "m²"),
        ratio(&m.ratio.ellipse_area)
    );
    let _ = writeln!(
        md,
        "| CEP as an angle | {:.3} mrad ({:.2} mil) | {:.3} mrad ({:.2} mil) | |",
        c.cep.mrad, c.cep.mil, g.cep.mrad, g.cep.mil
    );
    let _ = writeln!(
        md,
        "| MPI bias from nominal (range, deflection) | {:+.2}, {:+.2} m | {:+.2}, {:+.2} m | |\n",
        c.stats.bias_m[0], c.stats.bias_m[1], g.stats.bias_m[0], g.stats.bias_m[1]
    );
}

/// Tube-exit statistics of a salvo design beside the rigid launcher (mrad, mrad/s).
fn salvo_table(md: &mut String, o: &SalvoOutcome) {
    let _ = writeln!(md, "Tube-exit dispersion of the optimum (all rockets of all ripples; spread = max − min, the report's \"3σ\" total amplitude, whose 1σ half-amplitude estimate is spread/6; reproducible = the same ripple with perfect rockets, random = measured minus it):\n\n| quantity | spread | σ | reproducible spread | random spread | rigid launcher spread |\n|---|---|---|---|---|---|");
    for (name, m, d, x, g, unit) in [
        (
            "θ",
            &o.measured.theta,
            &o.deterministic.theta,
            &o.random.theta,
            &o.rigid.theta,
            "mrad",
        ),
        (
            "ψ",
            &o.measured.psi,
            &o.deterministic.psi,
            &o.random.psi,
            &o.rigid.psi,
            "mrad",
        ),
        (
            "θ̇",
            &o.measured.theta_rate,
            &o.deterministic.theta_rate,
            &o.random.theta_rate,
            &o.rigid.theta_rate,
            "mrad/s",
        ),
        (
            "ψ̇",
            &o.measured.psi_rate,
            &o.deterministic.psi_rate,
            &o.random.psi_rate,
            &o.rigid.psi_rate,
            "mrad/s",
        ),
    ] {
        let _ = writeln!(
            md,
            "| {name} ({unit}) | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            1e3 * m.spread,
            1e3 * m.std_dev,
            1e3 * d.spread,
            1e3 * x.spread,
            1e3 * g.spread
        );
    }
    let _ = writeln!(
        md,
        "\nLauncher modes {:.3?} Hz loaded → {:.3?} Hz after the ripple.\n",
        o.modes_loaded_hz, o.modes_after_hz
    );
}

/// Per-firing tube-exit attitude of ripple 0 at the optimum and at the file's design.
fn salvo_figures(
    obj: &Objective,
    r: &Result_,
    md: &mut String,
    files: &mut Vec<(String, String)>,
    au: AngleUnit,
) -> Result<(), ReportError> {
    let optimum = obj.simulator_at(&r.best.x)?;
    // The file as written (a variable the file leaves at its default keeps the default).
    let original = Simulator::new(obj.doc().validate()?.scenario)?;
    let fired = |sim: &Simulator| sim.ripple(0, false).map(|rp| rp.rounds);
    let (a, b) = (fired(&optimum)?, fired(&original)?);
    for (file, title, pick) in [
        (
            "salvo_pitch.svg",
            "Tube-exit pitch attitude θ per firing (ripple 0)",
            (|x: &Attitude| x.theta_rad) as fn(&Attitude) -> f64,
        ),
        (
            "salvo_yaw.svg",
            "Tube-exit yaw attitude ψ per firing (ripple 0)",
            |x: &Attitude| x.psi_rad,
        ),
    ] {
        let series = |name: &str, v: &[Round]| Series {
            name: name.into(),
            points: v
                .iter()
                .map(|f| (f.firing as f64 + 1.0, au.per_rad() * pick(&f.measured)))
                .collect(),
        };
        let c = Chart {
            title: title.into(),
            x_label: "firing".into(),
            y_label: au.label().into(),
            series: vec![
                series(&format!("optimum {:?}", r.best.x), &a),
                series("problem file", &b),
            ],
            hlines: vec![],
            vlines: vec![],
            bands: Vec::new(),
            markers: Vec::new(),
            pair_markers: false,
        };
        files.push((file.to_string(), svg(&c)?));
        let _ = writeln!(md, "![{title}]({file})\n");
    }
    Ok(())
}

/// Launcher response at the optimum vs rigid, and the flight-path deviation histories.
fn flight_figures(
    obj: &Objective,
    r: &Result_,
    md: &mut String,
    files: &mut Vec<(String, String)>,
    au: AngleUnit,
) -> Result<(), ReportError> {
    let sim = obj.simulator_at(&r.best.x)?;
    let a = au.per_rad();
    let scaled = |v: Vec<(f64, f64)>| v.into_iter().map(|(t, x)| (t, a * x)).collect();
    let p = sim.run(true)?;
    let n = sim.nominal().run(true)?;
    let rp = sim.rigid().run(true)?;
    let rn = sim.rigid().nominal().run(true)?;
    let mut ls = Vec::new();
    for key in p.summary.eog.launcher_rad.keys() {
        ls.push(Series {
            name: format!("{key} (optimum)"),
            points: scaled(launcher_history(&p, &format!("{key}_rad"))),
        });
        ls.push(Series {
            name: format!("{key} (rigid)"),
            points: scaled(launcher_history(&rp, &format!("{key}_rad"))),
        });
    }
    if ls.iter().any(|s| !s.points.is_empty()) {
        let c = Chart {
            title: "Launcher angles during detent and guidance".into(),
            x_label: "t (s)".into(),
            y_label: format!("angle ({})", au.label()),
            series: ls,
            hlines: vec![],
            vlines: vec![],
            bands: Vec::new(),
            markers: Vec::new(),
            pair_markers: false,
        };
        files.push(("launcher.svg".to_string(), svg(&c)?));
        let _ = writeln!(md, "![launcher response](launcher.svg)\n");
    }
    let h = deviation_history(&p, &n);
    let hr = deviation_history(&rp, &rn);
    let c = Chart {
        title: "Flight-path angle deviations, optimum vs rigid launcher".into(),
        x_label: "t (s)".into(),
        y_label: format!("deviation ({})", au.label()),
        series: vec![
            Series {
                name: "Δψ_w optimum".into(),
                points: h
                    .t_s
                    .iter()
                    .copied()
                    .zip(h.d_psi_w_rad.iter().map(|x| a * x))
                    .collect(),
            },
            Series {
                name: "Δγ optimum".into(),
                points: h
                    .t_s
                    .iter()
                    .copied()
                    .zip(h.d_gamma_rad.iter().map(|x| a * x))
                    .collect(),
            },
            Series {
                name: "Δψ_w rigid".into(),
                points: hr
                    .t_s
                    .iter()
                    .copied()
                    .zip(hr.d_psi_w_rad.iter().map(|x| a * x))
                    .collect(),
            },
            Series {
                name: "Δγ rigid".into(),
                points: hr
                    .t_s
                    .iter()
                    .copied()
                    .zip(hr.d_gamma_rad.iter().map(|x| a * x))
                    .collect(),
            },
        ],
        hlines: vec![],
        vlines: vec![],
        bands: Vec::new(),
        markers: Vec::new(),
        pair_markers: false,
    };
    files.push(("deviations.svg".to_string(), svg(&c)?));
    let _ = writeln!(md, "![flight-path deviations](deviations.svg)\n");
    Ok(())
}

/// The optimum's table in solve.md: each variable's value, bounds and bands, with what the
/// bands mean and the on-bound warning.
fn optimum_table(
    md: &mut String,
    report: &SolveReport,
    variables: &[crate::optimize::Variable],
    best_x: &[f64],
) {
    let _ = writeln!(
        md,
        "## Optimum\n\n| variable | value | bounds | tolerance band ({}) | favourable band (ratio ≤ 1) |\n|---|---|---|---|---|",
        tolerance_heading(report)
    );
    let band =
        |b: &Option<crate::optimize::slices::Band>, iv: Option<[Option<[f64; 2]>; 2]>| match b {
            Some(b) => format!(
                "{}{}{}",
                band_text(b, iv),
                if b.at_min { " (from min)" } else { "" },
                if b.at_max { " (to max)" } else { "" }
            ),
            None => "—".to_string(),
        };
    for (i, (v, x)) in variables.iter().zip(best_x).enumerate() {
        let vr = report.variables.get(i);
        let bound = match vr.and_then(|r| r.on_bound) {
            Some(b) => format!(" **on the {b} bound**"),
            None => String::new(),
        };
        let _ = writeln!(
            md,
            "| `{}` | {:.6}{bound} | [{}, {}] | {} | {} |",
            v.key,
            x,
            v.min,
            v.max,
            vr.map_or("—".into(), |r| band(
                &r.tolerance_band,
                r.band_intervals.map(|b| b[0])
            )),
            vr.map_or("—".into(), |r| band(
                &r.favourable_band,
                r.band_intervals.map(|b| b[1])
            ))
        );
    }
    let _ = writeln!(
        md,
        "\nThe tolerance band holds the designs that keep at least {:.0} % of the optimum's gain over the rigid reference; each band's ends are located by bisection to {} % of the variable's range, the others held at the optimum; a design that violates a constraint is outside every band.{}",
        100.0 * crate::study::solve::GAIN_KEPT,
        100.0 * crate::study::solve::BAND_RESOLUTION,
        if report.variables.iter().any(|v| v.band_intervals.is_some()) {
            " In brackets: the 95 % interval of each end, from the ratio's interval at the optimum and the ratio's slope across the end."
        } else {
            ""
        }
    );
    if report.variables.iter().any(|v| v.on_bound.is_some()) {
        let _ = writeln!(md, "\n**Warning**: the optimum lies on a bound of the range searched; a better design may lie beyond it.");
    }
}

/// The tolerance band's heading: its ratio limit, or why there is none.
pub fn tolerance_heading(report: &SolveReport) -> String {
    match report.variables.iter().find_map(|v| v.tolerance_limit) {
        Some(l) => format!(
            "≥ {:.0} % of the gain kept: ratio ≤ {l:.4}",
            100.0 * crate::study::solve::GAIN_KEPT
        ),
        None => "none: no gain over rigid to keep".into(),
    }
}

/// Both planes at the file's imperfection direction, and each plane's RMS over the direction,
/// at the optimum and on the rigid reference; the launcher jump. On the ground (an impact or
/// range end) the lengths are the range and deflection misses, with their angles from the
/// launcher; in the air ΔY and ΔZ.
fn planes_section(md: &mut String, obj: &ScenarioObjective, report: &SolveReport, au: AngleUnit) {
    use crate::analysis::deviation::Deviation;
    let ground = obj.base_scenario().end.on_the_ground();
    let (a, l) = (au.per_rad(), au.label());
    let reference = obj.reference().deviation;
    let range = reference.map_or(0.0, |g| g.nominal_range_m);
    let ang = |m: f64| {
        if range > 0.0 {
            format!(" ({:+.3} {l})", a * m / range)
        } else {
            String::new()
        }
    };
    let lengths = |d: &Deviation| {
        if ground {
            format!(
                "{:+.2}{} | {:+.2}{}",
                d.d_range_m,
                ang(d.d_range_m),
                d.d_deflection_m,
                ang(d.d_deflection_m)
            )
        } else {
            format!("{:+.3} | {:+.3}", d.d_y_m, d.d_z_m)
        }
    };
    let heads = if ground {
        "range miss, m | deflection miss, m"
    } else {
        "ΔY, m | ΔZ, m"
    };
    if let Some(d) = &report.result.best.details.deviation {
        let _ = writeln!(md, "Both planes at the file's imperfection direction, and each plane's RMS over the imperfection direction:

| | Δψ_w, {l} | Δγ, {l} | {heads} |
|---|---|---|---|---|");
        let row = |md: &mut String, name: &str, d: &Deviation| {
            let _ = writeln!(
                md,
                "| {name} | {:+.4} | {:+.4} | {} |",
                a * d.d_psi_w_rad,
                a * d.d_gamma_rad,
                lengths(d)
            );
        };
        row(md, "optimum", d);
        if let Some(g) = &reference {
            row(md, "rigid reference", g);
        }
        if let Some(p) = &report.plane_rms {
            for (name, q) in [("optimum", &p[0]), ("rigid reference", &p[1])] {
                let (x, y) = if ground {
                    (q.range_m, q.deflection_m)
                } else {
                    (q.y_m, q.z_m)
                };
                let _ = writeln!(
                    md,
                    "| {name}, RMS over {} directions | {:.4} | {:.4} | {x:.2} | {y:.2} |",
                    q.directions,
                    a * q.psi_w_rad,
                    a * q.gamma_rad
                );
            }
        }
        let _ = writeln!(md);
    }
    if let Some(j) = &report.nominal_jump {
        let len = jump_lengths(j, ground);
        let _ = writeln!(
            md,
            "**Launcher jump** (the perfect rocket from this launcher against the same rocket from the rigid one): Δψ_w {:+.4} {l}, Δγ {:+.4} {l}, {len}. A bias the aim (the sights) corrects, not dispersion.
",
            a * j.d_psi_w_rad,
            a * j.d_gamma_rad,
        );
    }
}

/// `x` to 4 significant figures with its sign ("0" for zero).
pub fn signed_sig(x: f64) -> String {
    let s = sig(x + 0.0, 4);
    if s.starts_with('-') || x == 0.0 {
        s
    } else {
        format!("+{s}")
    }
}

/// The ideal launch conditions' rows: each input named with its unit (the angles and rates in
/// `au`, the velocities in m/s), then each solution's change and what the launcher delivers,
/// to 4 significant figures.
pub fn ideal_rows(il: &IdealLaunch, au: AngleUnit) -> Vec<(String, Vec<String>)> {
    let (k, l) = (au.per_rad(), au.label());
    let rows = [
        (format!("pitch, {l}"), k),
        (format!("yaw, {l}"), k),
        (format!("pitch rate, {l}/s"), k),
        (format!("yaw rate, {l}/s"), k),
        ("v_y, m/s".to_string(), 1.0),
        ("v_z, m/s".to_string(), 1.0),
    ];
    rows.into_iter()
        .enumerate()
        .map(|(i, (name, scale))| {
            let mut cells: Vec<String> = il
                .solutions
                .iter()
                .map(|s| {
                    s.delta
                        .map_or("infeasible".into(), |d| signed_sig(scale * d[i]))
                })
                .collect();
            cells.push(signed_sig(scale * il.delivered[i]));
            (name, cells)
        })
        .collect()
}

/// The launcher jump's lengths: range and deflection on the ground, ΔY and ΔZ in the air, in
/// fixed decimals (a 1e-11 m zero prints as 0.000 m).
pub fn jump_lengths(j: &crate::analysis::deviation::Deviation, ground: bool) -> String {
    if ground {
        format!(
            "range {:+.3} m, deflection {:+.3} m",
            j.d_range_m + 0.0,
            j.d_deflection_m + 0.0
        )
    } else {
        format!("ΔY {:+.3} m, ΔZ {:+.3} m", j.d_y_m + 0.0, j.d_z_m + 0.0)
    }
}

/// "low … high" of a band to 4 significant figures, with each end's interval in brackets when
/// given ([`crate::study::solve::VariableReport::band_intervals`]) and a note on an end that a
/// constraint sets.
pub fn band_text(b: &crate::optimize::slices::Band, iv: Option<[Option<[f64; 2]>; 2]>) -> String {
    let end = |x: f64, i: Option<[f64; 2]>, limited: bool| {
        let v = match i {
            Some([lo, hi]) => format!("{} [{}, {}]", sig(x, 4), sig(lo, 4), sig(hi, 4)),
            None => sig(x, 4),
        };
        if limited {
            format!("{v} (a design constraint's limit)")
        } else {
            v
        }
    };
    let [il, ih] = iv.unwrap_or([None, None]);
    format!(
        "{} … {}",
        end(b.low, il, b.low_at_constraint),
        end(b.high, ih, b.high_at_constraint)
    )
}
