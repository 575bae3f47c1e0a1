//! Monte Carlo output set: `samples.csv` (one row per round of every sample: its draws, the
//! compliant and rigid end points, the state at the last contact), `montecarlo.json` (the
//! statistics with their intervals, the run's identity) and `montecarlo.md` with SVG figures —
//! the impact scatter of both launchers with their ellipses and CEP circles, the convergence of
//! CEP and σ with the sample count, and the range and deflection histograms. Every byte is a
//! function of the sample records, so one process and merged shards write the same files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use serde::Serialize;

use super::plot::{self, Band, Chart, Series};
use super::{csv_text, ReportError};
use crate::analysis::montecarlo::draw::{
    launch_columns, launch_values, round_values, ROUND_COLUMNS,
};
use crate::analysis::montecarlo::Budget;
use crate::analysis::montecarlo::{
    Interval, LauncherPattern, MonteCarloResult, Outcome, SampleRecord, Sides,
};
use crate::model::dispersion::{DispersionSpec, Estimator, Sampling, WindTolerance};
use crate::numerics::distribution::Distribution;

/// The JSON document.
#[derive(Serialize)]
struct Json<'a> {
    format: &'static str,
    #[serde(flatten)]
    result: &'a MonteCarloResult,
}

/// What a run of an already rigid launcher does instead of comparing it with itself.
pub const ALREADY_RIGID: &str = "its rigid reference is the same flight, flown once (every ratio is 1 by construction); compare it with another design by `--versus KEY=VALUE`";

/// `s` with its first letter upper-case.
fn upper_first(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

/// A number as CSV writes it (shortest round-trip form).
fn f(x: f64) -> String {
    format!("{x}")
}

/// The CSV columns of the end points and the JSON keys are named after the run's sides
/// (`compliant_range_m`, `rigid_range_m`; with `--versus`, `base_range_m`,
/// `variant_range_m`), so a reader cannot take a variant for the rigid reference.
pub fn samples_csv(
    spec: &DispersionSpec,
    records: &[SampleRecord],
    sides: &Sides,
) -> Result<String, ReportError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = vec!["sample".into(), "round".into(), "status".into()];
    header.extend(launch_columns(spec));
    header.extend(ROUND_COLUMNS.iter().map(|s| s.to_string()));
    for side in [sides.a, sides.b] {
        header.push(format!("{side}_range_m"));
        header.push(format!("{side}_deflection_m"));
    }
    header.extend(
        [
            "eog_t_s",
            "eog_theta_rad",
            "eog_psi_rad",
            "eog_theta_rate_radps",
            "eog_psi_rate_radps",
            "eog_speed_mps",
            "eog_spin_hz",
            "max_launcher_angle_rad",
            "max_launcher_rate_radps",
            "max_tipoff_angle_rad",
            "failure",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    w.write_record(&header)?;
    for rec in records {
        let launch: Vec<String> = launch_values(&rec.draw).into_iter().map(f).collect();
        match &rec.outcome {
            Outcome::Flown { rounds } => {
                for (j, (o, d)) in rounds.iter().zip(&rec.draw.rounds).enumerate() {
                    let mut row = vec![rec.index.to_string(), j.to_string(), "flown".into()];
                    row.extend(launch.iter().cloned());
                    row.extend(round_values(d).into_iter().map(f));
                    row.extend(
                        [
                            o.compliant_m[0],
                            o.compliant_m[1],
                            o.rigid_m[0],
                            o.rigid_m[1],
                            o.eog.t_s,
                            o.eog.theta_rad,
                            o.eog.psi_rad,
                            o.eog.theta_rate_radps,
                            o.eog.psi_rate_radps,
                            o.eog.speed_mps,
                            o.eog.spin_hz,
                            o.eog.max_launcher_angle_rad,
                            o.eog.max_launcher_rate_radps,
                            o.eog.max_tipoff_angle_rad,
                        ]
                        .into_iter()
                        .map(f),
                    );
                    row.push(String::new());
                    w.write_record(&row)?;
                }
            }
            Outcome::Failed { launcher, reason } => {
                for (j, d) in rec.draw.rounds.iter().enumerate() {
                    let mut row = vec![rec.index.to_string(), j.to_string(), "failed".into()];
                    row.extend(launch.iter().cloned());
                    row.extend(round_values(d).into_iter().map(f));
                    row.extend(std::iter::repeat_n(String::new(), 14));
                    row.push(format!("{launcher}: {reason}"));
                    w.write_record(&row)?;
                }
            }
        }
    }
    csv_text(w)
}

pub fn to_json(result: &MonteCarloResult) -> Result<String, ReportError> {
    let json = Json {
        format: "launchopt-montecarlo/1",
        result,
    };
    if result.identity.versus.is_none() {
        return super::json_with_warnings(&json, &result.identity.warnings);
    }
    // A --versus run: every key naming a side is renamed after it ("compliant" → "base",
    // "rigid" → "variant"), as the failures' launcher names already are.
    let mut v = serde_json::to_value(&json).map_err(|e| ReportError::Plot(e.to_string()))?;
    rename_sides(&mut v);
    super::json_with_warnings(&v, &result.identity.warnings)
}

/// Rename the side words in every object key of `v`, recursively.
fn rename_sides(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(o) => {
            let old = std::mem::take(o);
            for (k, mut x) in old {
                rename_sides(&mut x);
                let k = k.replace("compliant", "base").replace("rigid", "variant");
                o.insert(k, x);
            }
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(rename_sides),
        _ => {}
    }
}

/// A distribution in words.
pub fn describe(d: &Distribution) -> String {
    match *d {
        Distribution::Normal { sigma } => format!("normal, σ = {sigma}"),
        Distribution::Uniform { low, high } => format!("uniform on [{low}, {high}]"),
        Distribution::TruncatedNormal { sigma, low, high } => {
            format!("normal σ = {sigma}, truncated to [{low}, {high}]")
        }
        Distribution::Rayleigh { sigma } => format!("Rayleigh magnitude, σ = {sigma} per axis"),
        Distribution::HalfNormal { sigma } => format!("half-normal magnitude, σ = {sigma}"),
    }
}

/// The `[dispersion]` items as table rows (item, distribution).
pub fn spec_rows(spec: &DispersionSpec) -> Vec<(String, String)> {
    let mut v = Vec::new();
    let mut add = |name: &str, d: &Option<Distribution>, note: &str| {
        if let Some(d) = d {
            v.push((name.to_string(), format!("{}{note}", describe(d))));
        }
    };
    add(
        "thrust misalignment, rad",
        &spec.thrust_misalignment_rad,
        "; direction uniform",
    );
    add(
        "thrust-line offset, m",
        &spec.thrust_offset_m,
        "; direction uniform",
    );
    add(
        "dynamic imbalance, rad",
        &spec.dynamic_imbalance_rad,
        "; direction uniform",
    );
    add(
        "lateral CG offset, m",
        &spec.cg_offset_m,
        "; direction uniform",
    );
    add("total impulse scale − 1", &spec.impulse_scale, "");
    add("burn time scale − 1", &spec.burn_time_scale, "");
    add("drag scale − 1", &spec.drag_scale, "");
    add("normal-force scale − 1", &spec.normal_force_scale, "");
    add("elevation error, rad", &spec.elevation_error_rad, "");
    add("azimuth error, rad", &spec.azimuth_error_rad, "");
    add(
        "launcher frequency scale − 1",
        &spec.launcher_frequency_scale,
        "",
    );
    add(
        "launcher damping scale − 1",
        &spec.launcher_damping_scale,
        "",
    );
    match &spec.wind {
        Some(WindTolerance::PerAxis {
            x_mps,
            y_mps,
            z_mps,
        }) => {
            add("wind x, m/s", x_mps, "");
            add("wind y, m/s", y_mps, "");
            add("wind z, m/s", z_mps, "");
        }
        Some(WindTolerance::UniformDirection { speed_mps }) => add(
            "wind speed, m/s",
            &Some(*speed_mps),
            "; horizontal, direction uniform",
        ),
        None => {}
    }
    if spec.roll_at_ignition_uniform {
        v.push((
            "roll orientation at ignition".to_string(),
            "uniform on [0, 2π)".to_string(),
        ));
    }
    for k in &spec.keys {
        v.push((
            format!("`{}` (nominal {})", k.key, k.nominal),
            format!("nominal + {}", describe(&k.distribution)),
        ));
    }
    v
}

fn iv(i: &Interval, scale: f64, digits: usize) -> String {
    format!(
        "{:.d$} [{:.d$}, {:.d$}]",
        i.value * scale,
        i.low * scale,
        i.high * scale,
        d = digits
    )
}

fn opt_iv(i: &Option<Interval>, sides: &Sides) -> String {
    i.as_ref()
        .map_or_else(|| format!("— ({} value zero)", sides.b), |i| iv(i, 1.0, 3))
}

fn pattern_rows(md: &mut String, c: &LauncherPattern, r: &LauncherPattern, sides: &Sides) {
    let row = |md: &mut String, name: &str, a: String, b: String| {
        let _ = writeln!(md, "| {name} | {a} | {b} |");
    };
    let (cs, rs) = (&c.stats, &r.stats);
    row(md, "rounds", cs.n.to_string(), rs.n.to_string());
    row(
        md,
        "nominal point (perfect rockets): range, deflection, m",
        format!("{:.1}, {:.2}", cs.nominal_m[0], cs.nominal_m[1]),
        format!("{:.1}, {:.2}", rs.nominal_m[0], rs.nominal_m[1]),
    );
    let (jr, jd) = (
        cs.nominal_m[0] - rs.nominal_m[0],
        cs.nominal_m[1] - rs.nominal_m[1],
    );
    let range = rs.nominal_m[0]
        .hypot(rs.nominal_m[1])
        .max(f64::MIN_POSITIVE);
    let (jump, zero) = if sides.a == "compliant" {
        (
            "launcher mean jump (nominal − rigid nominal): range, deflection",
            "0 (the aim point)",
        )
    } else {
        (
            "nominal point, base − variant: range, deflection",
            "0 (the reference)",
        )
    };
    row(
        md,
        jump,
        format!(
            "{jr:+.2} m, {jd:+.2} m ({:+.3}, {:+.3} mrad)",
            1e3 * jr / range,
            1e3 * jd / range
        ),
        zero.to_string(),
    );
    row(
        md,
        "MPI bias from nominal: range, deflection, m",
        format!("{:+.2}, {:+.2}", cs.bias_m[0], cs.bias_m[1]),
        format!("{:+.2}, {:+.2}", rs.bias_m[0], rs.bias_m[1]),
    );
    let mp = |s: f64, a: &crate::analysis::montecarlo::Angular| {
        format!("{s:.2} m ({:.3} mrad, {:.3} mil)", a.mrad, a.mil)
    };
    row(
        md,
        "σ range",
        mp(cs.sigma_range_m, &c.sigma_range),
        mp(rs.sigma_range_m, &r.sigma_range),
    );
    row(
        md,
        "σ deflection",
        mp(cs.sigma_deflection_m, &c.sigma_deflection),
        mp(rs.sigma_deflection_m, &r.sigma_deflection),
    );
    row(
        md,
        "σ range, 95 % interval, m",
        iv(&c.intervals.sigma_range, 1.0, 2),
        iv(&r.intervals.sigma_range, 1.0, 2),
    );
    row(
        md,
        "σ deflection, 95 % interval, m",
        iv(&c.intervals.sigma_deflection, 1.0, 2),
        iv(&r.intervals.sigma_deflection, 1.0, 2),
    );
    row(
        md,
        "correlation range–deflection",
        format!("{:+.3}", cs.correlation),
        format!("{:+.3}", rs.correlation),
    );
    row(
        md,
        "probable error, range (0.6745 σ)",
        mp(cs.pe_range_m, &c.pe_range),
        mp(rs.pe_range_m, &r.pe_range),
    );
    row(
        md,
        "probable error, deflection",
        mp(cs.pe_deflection_m, &c.pe_deflection),
        mp(rs.pe_deflection_m, &r.pe_deflection),
    );
    row(
        md,
        "CEP about the MPI",
        mp(cs.cep_m, &c.cep),
        mp(rs.cep_m, &r.cep),
    );
    row(
        md,
        "CEP about the MPI, 95 % interval, m",
        iv(&c.intervals.cep, 1.0, 2),
        iv(&r.intervals.cep, 1.0, 2),
    );
    row(
        md,
        if sides.a == "compliant" {
            "CEP about the aim point (the rigid nominal: includes the mean jump)"
        } else {
            "CEP about the aim point (each side's own rigid nominal: includes its mean jump)"
        },
        mp(cs.cep_aim_m, &c.cep_aim),
        mp(rs.cep_aim_m, &r.cep_aim),
    );
    row(
        md,
        "90 % circle about the MPI, m",
        format!("{:.2}", cs.r90_m),
        format!("{:.2}", rs.r90_m),
    );
    row(
        md,
        "1σ ellipse: semi-axes, m; major axis from range, deg",
        format!(
            "{:.2} × {:.2}; {:+.1}",
            cs.ellipse.semi_major_m,
            cs.ellipse.semi_minor_m,
            cs.ellipse.orientation_rad.to_degrees()
        ),
        format!(
            "{:.2} × {:.2}; {:+.1}",
            rs.ellipse.semi_major_m,
            rs.ellipse.semi_minor_m,
            rs.ellipse.orientation_rad.to_degrees()
        ),
    );
    row(
        md,
        "1σ ellipse area, m² (2σ: ×4, 3σ: ×9)",
        format!("{:.1}", cs.ellipse.area_m2),
        format!("{:.1}", rs.ellipse.area_m2),
    );
}

/// How the run's statistics were estimated, in one sentence.
pub fn estimator_text(result: &MonteCarloResult) -> String {
    let id = &result.identity;
    let spec = &id.dispersion;
    let sampling = match spec.sampling {
        Sampling::Random => "independent pseudo-random draws".to_string(),
        Sampling::Sobol { scrambles } => format!(
            "randomised quasi-Monte Carlo: {scrambles} independently Owen-scrambled Sobol' sequences"
        ),
    };
    let intervals = match spec.sampling {
        Sampling::Random => format!(
            "{:.0} % paired percentile bootstrap intervals ({} replicates)",
            100.0 * id.bootstrap.level,
            id.bootstrap.replicates
        ),
        Sampling::Sobol { scrambles } => format!(
            "{:.0} % Student-t intervals over the {scrambles} scrambles' estimates",
            100.0 * id.bootstrap.level
        ),
    };
    let estimator = match (spec.estimator, &id.linear) {
        (Estimator::ControlVariate, Some(l)) => format!(
            "control variate: each statistic of the flown pattern corrected by the linear surrogate's error on the same draws, stat(y) − (stat(ŷ) − stat_ref(ŷ)), β = 1; the surrogate is the central-difference linear map over {} inputs ({} + {} flights), its σ's and ellipse exact, its CEPs and R90 from {} reference points",
            l.inputs.len(),
            l.compliant.flights,
            if l.rigid_is_compliant {
                0
            } else {
                l.rigid.flights
            },
            l.reference_points
        ),
        _ => "plain: the statistics of the flown pattern".to_string(),
    };
    format!("Estimator {estimator}. Sampling: {sampling}. Intervals: {intervals}.")
}

/// The error budget as table rows: source, then per launcher the share of σ² range and of σ²
/// deflection (m² and %), then the compliant/rigid ratio of the source's σ in deflection.
pub fn budget_rows(b: &Budget) -> Vec<[String; 7]> {
    let pct = |v: f64, t: f64| {
        if t > 0.0 {
            format!("{:.1} %", 100.0 * v / t)
        } else {
            "—".into()
        }
    };
    let cell = |v: f64, t: f64| format!("{:.1} m² ({})", v, pct(v, t));
    let mut rows: Vec<[String; 7]> = b
        .rows
        .iter()
        .map(|r| {
            // A ratio only where the source holds at least 0.1 % of either launcher's σ².
            let ratio = |c: f64, g: f64, tc: f64, tg: f64| {
                if g > 0.0 && c >= 0.0 && (c >= 1e-3 * tc || g >= 1e-3 * tg) {
                    format!("{:.3}", (c / g).sqrt())
                } else {
                    "—".into()
                }
            };
            let axis = |k: usize| {
                [
                    cell(r.compliant_var_m2[k], b.compliant_total_m2[k]),
                    cell(r.rigid_var_m2[k], b.rigid_total_m2[k]),
                    ratio(
                        r.compliant_var_m2[k],
                        r.rigid_var_m2[k],
                        b.compliant_total_m2[k],
                        b.rigid_total_m2[k],
                    ),
                ]
            };
            let ([a0, a1, a2], [d0, d1, d2]) = (axis(0), axis(1));
            [r.source.clone(), a0, a1, a2, d0, d1, d2]
        })
        .collect();
    rows.push([
        "total (σ²)".into(),
        format!("{:.1} m²", b.compliant_total_m2[0]),
        format!("{:.1} m²", b.rigid_total_m2[0]),
        format!(
            "{:.3}",
            (b.compliant_total_m2[0] / b.rigid_total_m2[0].max(f64::MIN_POSITIVE)).sqrt()
        ),
        format!("{:.1} m²", b.compliant_total_m2[1]),
        format!("{:.1} m²", b.rigid_total_m2[1]),
        format!(
            "{:.3}",
            (b.compliant_total_m2[1] / b.rigid_total_m2[1].max(f64::MIN_POSITIVE)).sqrt()
        ),
    ]);
    rows
}

/// The budget as a markdown section.
pub fn budget_markdown(b: &Budget, sides: &Sides) -> String {
    let what = if sides.a == "compliant" {
        "the source's σ on the compliant launcher over the rigid one: what the launcher does to that source"
    } else {
        "the source's σ on the base problem over the variant: what the change does to that source"
    };
    let (a, c) = (sides.a, sides.b);
    let mut md = format!(
        "## Error budget

Each dispersion source's share of σ² in range and in deflection, from the linear map (its inputs' block of the exact input covariance through the central-difference Jacobian, averaged over a sample's rounds); the non-linear remainder is the run's σ² minus the linear rows. The ratio columns are {what}.

| source | σ² range, {a} | σ² range, {c} | ratio | σ² deflection, {a} | σ² deflection, {c} | ratio |
|---|---|---|---|---|---|---|
",
    );
    for r in budget_rows(b) {
        let _ = writeln!(md, "| {} |", r.join(" | "));
    }
    if !b.no_effect.is_empty() {
        let _ = writeln!(
            md,
            "
Sources with no effect on either launcher (a zero column of the Jacobian): {}.",
            b.no_effect.join(", ")
        );
    }
    md.push('\n');
    md
}

pub fn markdown(result: &MonteCarloResult, spec: &DispersionSpec, description: &str) -> String {
    let id = &result.identity;
    let sides = id.sides();
    let mut md = String::new();
    let title = if result.interrupted {
        format!("# launchopt montecarlo — {} (interrupted)\n", id.problem)
    } else {
        format!("# launchopt montecarlo — {}\n", id.problem)
    };
    let _ = writeln!(md, "{title}");
    if !description.is_empty() {
        let _ = writeln!(md, "{description}\n");
    }
    let _ = writeln!(
        md,
        "{} samples of {} asked for ({} flown on both sides, {} failed), {} round(s) per sample, end condition `{}`; seed {}; problem hash `{}`. {}\n",
        result.samples_done,
        id.samples,
        result.samples_flown,
        result.failures.len(),
        id.rounds_per_sample,
        id.end,
        id.seed,
        id.problem_hash,
        match &id.versus {
            None if id.rigid_is_compliant => format!("The problem's launcher is already rigid: {ALREADY_RIGID}."),
            None => "Every sample is flown on the problem's launcher and on its rigid reference (every launcher joint locked) with the same draws.".to_string(),
            Some(v) => format!(
                "Every sample is flown on the problem and on the variant `{}` (problem hash `{}`) with the same draws (common random numbers); every ratio is base / variant.",
                v.overrides.join("`, `"),
                v.problem_hash
            ),
        }
    );
    if result.interrupted {
        let _ = writeln!(
            md,
            "**Interrupted**: the statistics are those of the samples flown before the stop.\n"
        );
    }
    if result.too_many_failures {
        let _ = writeln!(
            md,
            "**More than {:.1} % of the samples failed** (`dispersion.max_failure_fraction`): the statistics describe only the rockets that flew.\n",
            100.0 * id.max_failure_fraction
        );
    }
    let _ = writeln!(
        md,
        "## Drawn tolerances\n\n| item | distribution |\n|---|---|"
    );
    for (a, b) in spec_rows(spec) {
        let _ = writeln!(md, "| {a} | {b} |");
    }
    let _ = writeln!(
        md,
        "\nRange is along the launch azimuth from the launcher, deflection across it (positive to the right); angles are metres over the nominal range {:.1} m{} (NATO mils: 6400 per circle). {}\n",
        id.nominal.range_m,
        id.nominal
            .reference_range_m
            .map_or(String::new(), |v| format!(", the variant's over its own {v:.1} m")),
        estimator_text(result)
    );
    let _ = writeln!(
        md,
        "## Impact pattern\n\n| | {} | {} |\n|---|---|---|",
        sides.a_long, sides.b_long
    );
    pattern_rows(&mut md, &result.compliant, &result.rigid, &sides);
    let r = &result.ratio;
    let _ = writeln!(
        md,
        "\n## {} / {}\n\nPaired over the same rockets (common random numbers), with 95 % intervals:\n\n| statistic | ratio [interval] |\n|---|---|",
        upper_first(sides.a),
        sides.b
    );
    let o = |i: &Option<Interval>| opt_iv(i, &sides);
    let _ = writeln!(md, "| CEP about the MPI | {} |", o(&r.cep));
    let _ = writeln!(md, "| CEP about the aim point | {} |", o(&r.cep_aim));
    let _ = writeln!(md, "| σ range | {} |", o(&r.sigma_range));
    let _ = writeln!(md, "| σ deflection | {} |", o(&r.sigma_deflection));
    let _ = writeln!(md, "| 1σ ellipse area | {} |", o(&r.ellipse_area));
    let _ = writeln!(
        md,
        "| CEP about the MPI, unpaired interval (as if the two sides had flown different rockets) | {} |",
        o(&r.cep_unpaired)
    );
    if let Some(f) = &result.flown {
        let _ = writeln!(
            md,
            "\nThe flown patterns' own statistics, before the control variate's correction: {a} CEP {:.2} m, σ range {:.2} m, σ deflection {:.2} m; {b} CEP {:.2} m, σ range {:.2} m, σ deflection {:.2} m; the surrogate on the same draws: {a} CEP {:.2} m, σ deflection {:.2} m; {b} CEP {:.2} m, σ deflection {:.2} m.",
            f.compliant.cep_m,
            f.compliant.sigma_range_m,
            f.compliant.sigma_deflection_m,
            f.rigid.cep_m,
            f.rigid.sigma_range_m,
            f.rigid.sigma_deflection_m,
            f.compliant_surrogate.cep_m,
            f.compliant_surrogate.sigma_deflection_m,
            f.rigid_surrogate.cep_m,
            f.rigid_surrogate.sigma_deflection_m,
            a = sides.a,
            b = sides.b
        );
    }
    if let Some(b) = &result.budget {
        let _ = writeln!(md);
        md.push_str(&budget_markdown(b, &sides));
    }
    let _ = writeln!(
        md,
        "\n## Figures\n\n![Impact scatter](scatter.svg)\n\n![CEP and σ against sample count](convergence.svg)\n\n![Range histogram](range_histogram.svg)\n\n![Deflection histogram](deflection_histogram.svg)\n"
    );
    if !result.failures.is_empty() {
        let _ = writeln!(
            md,
            "## Failed samples\n\n| sample | side | reason |\n|---|---|---|"
        );
        for fl in result.failures.iter().take(50) {
            let _ = writeln!(
                md,
                "| {} | {} | {} |",
                fl.index,
                fl.launcher,
                fl.reason.replace('|', "\\|")
            );
        }
        if result.failures.len() > 50 {
            let _ = writeln!(
                md,
                "\n… and {} more (all in montecarlo.json and samples.csv).",
                result.failures.len() - 50
            );
        }
    }
    md
}

/// Points plotted per launcher in the scatter (the statistics use all of them).
const SCATTER_MAX: usize = 2000;

fn ellipse_points(
    centre: [f64; 2],
    e: &crate::analysis::montecarlo::stats::Ellipse,
    k: f64,
) -> Vec<(f64, f64)> {
    let (s, c) = e.orientation_rad.sin_cos();
    (0..=120)
        .map(|i| {
            let t = i as f64 / 120.0 * std::f64::consts::TAU;
            let (a, b) = (k * e.semi_major_m * t.cos(), k * e.semi_minor_m * t.sin());
            // (range, deflection) = centre + R(orientation) (a, b); plotted as (deflection, range).
            let r = centre[0] + c * a - s * b;
            let d = centre[1] + s * a + c * b;
            (d, r)
        })
        .collect()
}

fn circle_points(centre: [f64; 2], radius: f64) -> Vec<(f64, f64)> {
    (0..=120)
        .map(|i| {
            let t = i as f64 / 120.0 * std::f64::consts::TAU;
            (centre[1] + radius * t.sin(), centre[0] + radius * t.cos())
        })
        .collect()
}

/// A scatter overlay: name, colour, points, dashed.
type Curve = (String, RGBColor, Vec<(f64, f64)>, bool);

type DrawResult =
    Result<(), DrawingAreaErrorKind<<SVGBackend<'static> as DrawingBackend>::ErrorType>>;

/// The impact scatter: deflection across, range up, each launcher's rounds about its own
/// nominal (aim) point — the point its firing table would aim at.
pub fn scatter_svg(
    result: &MonteCarloResult,
    records: &[SampleRecord],
) -> Result<String, ReportError> {
    let (c, r) = crate::analysis::montecarlo::end_points(records);
    let nominal = result.identity.nominal;
    let rel_to = |o: [f64; 2]| move |p: &[f64; 2]| [p[0] - o[0], p[1] - o[1]];
    let (rel_c, rel_r) = (rel_to(nominal.compliant_m), rel_to(nominal.rigid_m));
    let cp: Vec<[f64; 2]> = c.iter().take(SCATTER_MAX).map(rel_c).collect();
    let rp: Vec<[f64; 2]> = r.iter().take(SCATTER_MAX).map(rel_r).collect();
    let cs = &result.compliant.stats;
    let rs = &result.rigid.stats;
    let sides = result.identity.sides();
    let c_mpi = rel_c(&cs.mpi_m);
    let r_mpi = rel_r(&rs.mpi_m);
    let mut curves: Vec<Curve> = Vec::new();
    let blue = RGBColor(31, 119, 180);
    let orange = RGBColor(255, 127, 14);
    for (k, name) in [(1.0, "1σ"), (2.0, "2σ"), (3.0, "3σ")] {
        curves.push((
            format!("{} {name} ellipse", sides.a),
            blue,
            ellipse_points(c_mpi, &cs.ellipse, k),
            false,
        ));
        curves.push((
            format!("{} {name} ellipse", sides.b),
            orange,
            ellipse_points(r_mpi, &rs.ellipse, k),
            false,
        ));
    }
    curves.push((
        format!("{} CEP circle", sides.a),
        blue,
        circle_points(c_mpi, cs.cep_m),
        true,
    ));
    curves.push((
        format!("{} CEP circle", sides.b),
        orange,
        circle_points(r_mpi, rs.cep_m),
        true,
    ));
    let all = cp
        .iter()
        .chain(rp.iter())
        .map(|p| (p[1], p[0]))
        .chain(curves.iter().flat_map(|c| c.2.iter().copied()))
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return Err(ReportError::Plot("impact scatter: no points".into()));
    }
    // Equal scales on both axes so the ellipses keep their shape.
    let half = 0.55 * (x1 - x0).max(y1 - y0).max(1e-6);
    let (xc, yc) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (x0, x1, y0, y1) = (xc - half, xc + half, yc - half, yc + half);
    let mut buf = String::new();
    let title = format!(
        "Impacts about each side's nominal point ({} of {} rounds shown)",
        cp.len(),
        c.len()
    );
    {
        let root = SVGBackend::with_string(&mut buf, (760, 760)).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            let mut ctx = ChartBuilder::on(&root)
                .caption(title.as_str(), ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            let (fx, fy) = (plot::tick_format(x0, x1), plot::tick_format(y0, y1));
            ctx.configure_mesh()
                .x_label_formatter(&fx)
                .y_label_formatter(&fy)
                .x_desc("deflection from the nominal point, m (right positive)")
                .y_desc("range from the nominal point, m")
                .light_line_style(RGBColor(235, 235, 235))
                .bold_line_style(RGBColor(200, 200, 200))
                .draw()?;
            ctx.draw_series(
                rp.iter()
                    .map(|p| Circle::new((p[1], p[0]), 2, orange.mix(0.5).filled())),
            )?
            .label(sides.b_long.as_str())
            .legend(move |(x, y)| Circle::new((x + 9, y), 4, orange.filled()));
            ctx.draw_series(
                cp.iter()
                    .map(|p| Circle::new((p[1], p[0]), 2, blue.mix(0.5).filled())),
            )?
            .label(sides.a_long.as_str())
            .legend(move |(x, y)| Circle::new((x + 9, y), 4, blue.filled()));
            for (i, (name, color, pts, dashed)) in curves.iter().enumerate() {
                let width = if i < 2 { 2 } else { 1 };
                let style = color.stroke_width(width);
                if *dashed {
                    // The key's swatch dashed as the circle is drawn (6 on, 4 off).
                    ctx.draw_series(DashedLineSeries::new(pts.clone(), 6, 4, style))?
                        .label(name.as_str())
                        .legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(0, 0), (6, 0)], style)
                                + PathElement::new(vec![(10, 0), (16, 0)], style)
                        });
                } else if i < 2 {
                    ctx.draw_series(LineSeries::new(pts.clone(), style))?
                        .label(format!("{name} (2σ, 3σ thinner)"))
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
                } else {
                    ctx.draw_series(LineSeries::new(pts.clone(), style))?;
                }
            }
            ctx.draw_series(std::iter::once(Cross::new(
                (0.0, 0.0),
                8,
                BLACK.stroke_width(2),
            )))?
            .label("nominal (aim) point")
            .legend(|(x, y)| Cross::new((x + 9, y), 5, BLACK.stroke_width(2)));
            ctx.configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()?;
            root.present()?;
            Ok(())
        };
        draw().map_err(|e| ReportError::Plot(format!("impact scatter: {e}")))?;
    }
    Ok(buf)
}

pub fn convergence_chart(result: &MonteCarloResult) -> Chart {
    let conv = &result.convergence;
    let sides = result.identity.sides();
    let band =
        |name: &str,
         series: usize,
         g: fn(&crate::analysis::montecarlo::ConvergencePoint) -> Interval| Band {
            name: name.to_string(),
            series,
            points: conv
                .iter()
                .map(|c| {
                    let i = g(c);
                    (c.n as f64, i.low, i.high)
                })
                .collect(),
        };
    let line =
        |name: &str, g: fn(&crate::analysis::montecarlo::ConvergencePoint) -> Interval| Series {
            name: name.to_string(),
            points: conv.iter().map(|c| (c.n as f64, g(c).value)).collect(),
        };
    Chart {
        title: format!(
            "CEP and σ against the number of rounds flown ({})",
            sides.a_long
        ),
        x_label: "rounds flown".into(),
        y_label: "CEP and σ (m)".into(),
        series: vec![
            line("CEP", |c| c.cep_m),
            line("σ range", |c| c.sigma_range_m),
            line("σ deflection", |c| c.sigma_deflection_m),
        ],
        hlines: vec![(
            format!("CEP, {} (all rounds)", sides.b_long),
            result.rigid.stats.cep_m,
        )],
        vlines: Vec::new(),
        bands: vec![
            band("CEP 95 % interval", 0, |c| c.cep_m),
            band("σ range 95 % interval", 1, |c| c.sigma_range_m),
            band("σ deflection 95 % interval", 2, |c| c.sigma_deflection_m),
        ],
        markers: Vec::new(),
        pair_markers: false,
    }
}

/// A histogram as a step line, `bins` bins over the common span of both samples.
fn histogram(values: &[f64], lo: f64, hi: f64, bins: usize) -> Vec<(f64, f64)> {
    let w = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for v in values {
        let k = (((v - lo) / w).floor() as isize).clamp(0, bins as isize - 1) as usize;
        counts[k] += 1;
    }
    let mut pts = vec![(lo, 0.0)];
    for (k, c) in counts.iter().enumerate() {
        let a = lo + k as f64 * w;
        pts.push((a, *c as f64));
        pts.push((a + w, *c as f64));
    }
    pts.push((hi, 0.0));
    pts
}

pub fn histogram_chart(result: &MonteCarloResult, records: &[SampleRecord], axis: usize) -> Chart {
    let (c, r) = crate::analysis::montecarlo::end_points(records);
    let nominal = result.identity.nominal;
    let cv: Vec<f64> = c
        .iter()
        .map(|p| p[axis] - nominal.compliant_m[axis])
        .collect();
    let rv: Vec<f64> = r.iter().map(|p| p[axis] - nominal.rigid_m[axis]).collect();
    let lo = cv.iter().chain(&rv).copied().fold(f64::INFINITY, f64::min);
    let hi = cv
        .iter()
        .chain(&rv)
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 1.0, lo + 1.0)
    };
    let bins = ((c.len() as f64).sqrt() as usize).clamp(10, 60);
    let what = if axis == 0 { "range" } else { "deflection" };
    let sides = result.identity.sides();
    Chart {
        title: format!(
            "{} of the impacts from each side's nominal point",
            if axis == 0 { "Range" } else { "Deflection" }
        ),
        x_label: format!("{what}, m"),
        y_label: "rounds per bin".into(),
        series: vec![
            Series {
                name: sides.a_long.clone(),
                points: histogram(&cv, lo, hi, bins),
            },
            Series {
                name: sides.b_long.clone(),
                points: histogram(&rv, lo, hi, bins),
            },
        ],
        hlines: Vec::new(),
        vlines: Vec::new(),
        bands: Vec::new(),
        markers: Vec::new(),
        pair_markers: false,
    }
}

/// Every file of the output set, by name.
pub fn files(
    result: &MonteCarloResult,
    spec: &DispersionSpec,
    records: &[SampleRecord],
    description: &str,
) -> Result<Vec<(String, Vec<u8>)>, ReportError> {
    let mut v = vec![
        (
            "samples.csv".to_string(),
            samples_csv(spec, records, &result.identity.sides())?.into_bytes(),
        ),
        ("montecarlo.json".to_string(), to_json(result)?.into_bytes()),
        (
            "montecarlo.md".to_string(),
            markdown(result, spec, description).into_bytes(),
        ),
    ];
    if result.rounds_flown >= 2 {
        v.push((
            "scatter.svg".into(),
            scatter_svg(result, records)?.into_bytes(),
        ));
        v.push((
            "convergence.svg".into(),
            plot::svg(&convergence_chart(result))?.into_bytes(),
        ));
        v.push((
            "range_histogram.svg".into(),
            plot::svg(&histogram_chart(result, records, 0))?.into_bytes(),
        ));
        v.push((
            "deflection_histogram.svg".into(),
            plot::svg(&histogram_chart(result, records, 1))?.into_bytes(),
        ));
    }
    Ok(v)
}

/// Write the output set into `dir` (created if needed): every file staged before any is
/// renamed into place. Returns the paths written.
pub fn write_dir(dir: &Path, files: Vec<(String, Vec<u8>)>) -> Result<Vec<PathBuf>, ReportError> {
    let created = super::atomic::create_dirs(dir).map_err(|e| ReportError::io(dir, e))?;
    let set: Vec<(PathBuf, Vec<u8>)> = files.into_iter().map(|(n, b)| (dir.join(n), b)).collect();
    if let Err(e) = super::atomic::write_set(&set) {
        super::atomic::remove_created(&created);
        return Err(e);
    }
    Ok(set.into_iter().map(|(p, _)| p).collect())
}
