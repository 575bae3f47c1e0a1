//! `launchopt solve`: optimise the launcher over the problem's `[design]` section.

use std::path::Path;

use super::progress::Progress;

use super::{parse_sets, warnings_of, Failure};
use crate::analysis::direction::Robust;
use crate::analysis::measure::Dispersion;
use crate::optimize::SolveObserver;
use crate::problem::AngleUnit;
use crate::report::solve::{band_text, write_all};
use crate::study::buildsheet::sig;
use crate::study::objective::ScenarioObjective;
use crate::study::solve::{objective, solve, SolveReport, GAIN_KEPT};
use crate::study::Study;

/// A constraint value g above this (relative to its limit) is violated.
const INFEASIBLE: f64 = 1e-6;

struct SolveProgress {
    progress: Progress,
}

impl SolveObserver for SolveProgress {
    fn evaluated(&self, count: usize, best: f64) {
        self.progress
            .at(count as u64, Some(format!("best ratio {best:.4}")));
    }
    fn stage(&self, name: &str) {
        self.progress.bar().set_prefix(name.to_string());
    }
    fn batch_progress(&self, done: usize, batch: usize) {
        self.progress
            .note(format!("{done}/{batch} designs of this batch"));
    }
}

pub fn run(
    problem: &Path,
    out: Option<&Path>,
    seed: Option<u64>,
    sets: &[String],
) -> Result<(), Failure> {
    let mut sets = parse_sets(sets)?;
    if let Some(seed) = seed {
        let v = i64::try_from(seed)
            .map_err(|_| Failure::input(format!("--seed {seed}: at most {}", i64::MAX)))?;
        sets.push(("design.seed".into(), toml::Value::Integer(v)));
    }
    super::check_output_paths(problem, &[], &[("--out", out)])?;
    let study = Study::load(problem, &sets)?;
    super::warn(&study);
    let name = study.name().to_string();
    let objective = objective(&study)?;

    // Ctrl-C stops the search cleanly; the best design so far is reported and written.
    let stop = super::stop_flag();
    let progress = SolveProgress {
        progress: Progress::new(
            "solve",
            "evaluations",
            None,
            "{prefix:>28} {spinner} {pos} evaluations  {msg}  {elapsed_precise}",
        ),
    };
    let report = solve(&objective, &progress, &stop, true)?;
    if !report.result.interrupted {
        if let Ok(sim) = objective.simulator_at(&report.result.best.x) {
            super::warn_sag(&sim, "the optimum");
        }
    }
    progress.progress.finish_and_clear();
    let result = &report.result;

    let au = study.problem.report.angle_unit;
    // Results first, then the terminal: a terminal that cannot be written loses nothing.
    if let Some(dir) = out {
        let mut warnings = warnings_of(&study);
        warnings.extend(
            report
                .ideal_launch_error
                .as_ref()
                .map(|e| format!("ideal launch conditions not computed: {e}")),
        );
        let files = write_all(dir, &name, &objective, &report, au, &warnings)?;
        println!(
            "\nwrote {} files to {}: {}",
            files.len(),
            dir.display(),
            files.join(", ")
        );
    }
    print_summary(&name, &objective, &report, au);
    if let Some(e) = &report.ideal_launch_error {
        eprintln!("warning: ideal launch conditions not computed: {e}");
    }
    if let Some(il) = &report.ideal_launch {
        print_ideal_launch(il, au);
    }
    if result.interrupted {
        return Err(Failure {
            code: 130,
            message:
                "interrupted: the best design found so far is reported (and written with --out)"
                    .into(),
        });
    }
    // No design meets the constraints: the least-violating one was reported (and written);
    // say so and exit 3 (README, "Exit codes").
    let violated: Vec<String> = result
        .constraint_names
        .iter()
        .zip(&result.best.constraints)
        .filter(|(_, g)| **g > INFEASIBLE)
        .map(|(n, g)| format!("{n} (g = {g:+.4})"))
        .collect();
    if !violated.is_empty() {
        return Err(Failure {
            code: 3,
            message: format!(
                "no design meets the constraints: the least-violating design found is reported, and violates {}",
                violated.join(", ")
            ),
        });
    }
    Ok(())
}

fn print_summary(name: &str, obj: &ScenarioObjective, report: &SolveReport, au: AngleUnit) {
    let r = &report.result;
    let spec = obj.spec();
    let basis = match spec.basis {
        crate::problem::DesignBasis::RigidReference => {
            "the rigid reference (the problem as written, launcher locked)"
        }
        crate::problem::DesignBasis::OwnRigid => "each design's own rigid launcher",
    };
    let how = match spec.objective {
        Dispersion::MonteCarlo(_) => format!(
            "over Monte Carlo samples 0 … {} of [dispersion]",
            spec.montecarlo_samples.saturating_sub(1)
        ),
        Dispersion::Pattern(_) => "over every round of every ripple".to_string(),
        Dispersion::Deviation(_) if spec.robust == Robust::None => {
            "at the file's imperfection direction".to_string()
        }
        Dispersion::Deviation(_) => format!(
            "RMS over the imperfection direction: {}",
            spec.robust.name()
        ),
    };
    println!(
        "{name}: minimise {} ({how}); ratio to {basis}; {} evaluations",
        spec.objective.name(),
        r.evaluations
    );
    println!("  {}", conditions(obj, au));
    println!("  optimum:");
    for (i, (v, x)) in spec.variables.iter().zip(&r.best.x).enumerate() {
        println!(
            "    {:<40} {:>12}   [{}, {}]",
            v.key,
            sig(*x, 6),
            v.min,
            v.max
        );
        if let Some(vr) = report.variables.get(i) {
            print_bands(vr, report);
        }
    }
    println!(
        "    {} {}   rigid reference {}   ratio {:.4}",
        spec.objective.name(),
        with_unit(r.best.details.measure, unit(spec.objective), au),
        with_unit(r.best.details.rigid_measure, unit(spec.objective), au),
        r.best.value
    );
    if let Some(text) = report.no_gain_text() {
        println!("    {text}");
    }
    if let Some(m) = &report.montecarlo {
        let i = match spec.objective {
            Dispersion::MonteCarlo(s) => m.ratio_interval(s),
            _ => None,
        };
        if let Some(i) = i.filter(|i| i.low <= 1.0 && 1.0 <= i.high) {
            println!(
                "    warning: the 95 % interval of the ratio [{:.3}, {:.3}] includes 1: with {} samples this design is not distinguishable from the rigid launcher (raise design.montecarlo.n)",
                i.low, i.high, spec.montecarlo_samples
            );
        }
    }
    print_both_planes(obj, report, au);
    if let Some(o) = &r.best.details.salvo {
        println!("  tube exit at the optimum     spread     σ    (rigid launcher spread)");
        for (label, m, g, si) in [
            ("pitch θ", &o.measured.theta, &o.rigid.theta, "rad"),
            ("yaw ψ", &o.measured.psi, &o.rigid.psi, "rad"),
            (
                "pitch rate θ̇",
                &o.measured.theta_rate,
                &o.rigid.theta_rate,
                "rad/s",
            ),
            (
                "yaw rate ψ̇",
                &o.measured.psi_rate,
                &o.rigid.psi_rate,
                "rad/s",
            ),
        ] {
            let (k, unit) = au.show(si);
            println!(
                "    {label:<16} {:>10.3} {:>8.3}   ({:.3})  {unit}",
                k * m.spread,
                k * m.std_dev,
                k * g.spread
            );
        }
        println!(
            "    launcher modes {:.3?} Hz loaded -> {:.3?} Hz after the ripple",
            o.modes_loaded_hz, o.modes_after_hz
        );
    }
    if let Some(m) = &report.montecarlo {
        println!(
            "  Monte Carlo at the optimum (the fixed sample set flown again, every record kept):"
        );
        super::montecarlo::print_summary(m);
        for line in crate::report::solve::proxy_lines(
            report,
            spec.variables.first().map(|v| v.key.as_str()),
        ) {
            println!("  {line}");
        }
        if let Some(o) = &report.out_of_sample {
            println!(
                "  out-of-sample check: the same optimum on the independent samples of seed {}:",
                o.identity.seed
            );
            super::montecarlo::print_summary(o);
            for line in crate::report::solve::straddles_one(o) {
                println!("  {line}");
            }
        }
    } else if let Some(m) = &r.best.details.montecarlo {
        println!(
            "  Monte Carlo at the best design: CEP {:.2} m (rigid {:.2} m), σ range {:.2} m (rigid {:.2}), σ deflection {:.2} m (rigid {:.2}); {} samples",
            m.compliant.cep_m, m.rigid.cep_m, m.compliant.sigma_range_m, m.rigid.sigma_range_m,
            m.compliant.sigma_deflection_m, m.rigid.sigma_deflection_m, m.samples
        );
    }
    if let Some(j) = &report.nominal_jump {
        let a = |x: f64| format!("{:+}", sig(au.per_rad() * x, 4));
        let lengths =
            crate::report::solve::jump_lengths(j, obj.base_scenario().end.on_the_ground());
        println!(
            "  launcher jump (the perfect rocket, this launcher vs the rigid one): Δψ_w {} {l}, Δγ {} {l}; {lengths} — a bias the aim corrects, not dispersion",
            a(j.d_psi_w_rad),
            a(j.d_gamma_rad),
            l = au.label()
        );
    }
    if let Some(b) = &report.build_sheet {
        println!(
            "  build sheet ({} significant figures):",
            crate::study::buildsheet::SIGNIFICANT_FIGURES
        );
        for (item, value) in b.rows(au) {
            println!("    {item:<40} {value}");
        }
    }
    println!(
        "  distinct local optima (a basin not refined — 0 evaluations — is its best sample point):"
    );
    println!(
        "    {:>3} {:>10} {:>12} {:>12}  design",
        "#", "ratio", "violation", "evaluations"
    );
    for (i, o) in r.optima.iter().enumerate() {
        let x: Vec<String> = o.x.iter().map(|v| sig(*v, 5)).collect();
        println!(
            "    {:>3} {:>10.4} {:>12} {:>12}  [{}]",
            i + 1,
            o.ratio,
            if o.max_violation > 0.0 {
                format!("{:.3e}", o.max_violation)
            } else {
                "0".to_string()
            },
            o.evaluations,
            x.join(", ")
        );
    }
    print_constraints(obj, report, au);
    if !r.sensitivities.is_empty() {
        println!("  sensitivities at the optimum (ratio change for ±2% of each range, up / down):");
        for s in &r.sensitivities {
            println!(
                "    {:<40} {:+.4} / {:+.4}",
                s.key, s.ratio_change_up, s.ratio_change_down
            );
        }
    }
}

/// A variable's bound warning and bands (tolerance, favourable), with their notes.
fn print_bands(vr: &crate::study::solve::VariableReport, report: &SolveReport) {
    if let Some(b) = vr.on_bound {
        println!("      warning: on the {b} bound of the range searched — a better design may lie beyond it");
    }
    let iv = |k: usize| vr.band_intervals.map(|b| b[k]);
    match (&vr.tolerance_band, vr.tolerance_limit) {
        (Some(t), Some(limit)) => {
            println!(
                "      tolerance band (≥ {:.0} % of the gain over rigid kept: ratio ≤ {limit:.4}) {}{}",
                100.0 * GAIN_KEPT,
                band_text(t, iv(0)),
                bound_note(t.at_min, t.at_max)
            );
            // A band narrower than ±1 % of the value cannot be built to.
            let half = 0.5 * (t.high - t.low);
            let limited = t.low_at_constraint || t.high_at_constraint;
            if limited && vr.value != 0.0 && half < 0.01 * vr.value.abs() {
                println!(
                    "      warning: the optimum sits on a design limit — its tolerance band is ±{} % of the value, one end set by the limit; build toward the band's other end to keep a margin on the limit",
                    sig(100.0 * half / vr.value.abs(), 2)
                );
            } else if vr.value != 0.0 && half < 0.01 * vr.value.abs() {
                println!(
                    "      warning: a knife-edge optimum — its tolerance band is ±{} % of the value: a sharp null that hardware tolerances will miss; read the slice (solve.md) for the ratio a design near it gets",
                    sig(100.0 * half / vr.value.abs(), 2)
                );
            }
        }
        _ if report.slices.is_empty() => {}
        (_, None) => println!("      tolerance band: none (no gain over rigid to keep)"),
        (None, Some(_)) => {
            println!("      tolerance band: only at the optimum (a knife-edge)")
        }
    }
    if let Some(f) = &vr.favourable_band {
        println!(
            "      favourable band (ratio ≤ 1) {}{}",
            band_text(f, iv(1)),
            bound_note(f.at_min, f.at_max)
        );
    }
}

/// Both planes at the file's imperfection direction and each plane's RMS over the direction,
/// optimum | rigid reference (a one-rocket objective).
fn print_both_planes(obj: &ScenarioObjective, report: &SolveReport, au: AngleUnit) {
    let r = &report.result;
    if let Some(d) = &r.best.details.deviation {
        let g = obj.reference().deviation.unwrap_or_default();
        let ground = obj.base_scenario().end.on_the_ground();
        let range = g.nominal_range_m;
        println!(
            "    both planes at the file's imperfection direction (optimum | rigid reference):"
        );
        let plane = |d: &crate::analysis::deviation::Deviation| {
            [
                d.d_psi_w_rad,
                d.d_gamma_rad,
                if ground { d.d_range_m } else { d.d_y_m },
                if ground { d.d_deflection_m } else { d.d_z_m },
            ]
        };
        print_planes(plane(d), plane(&g), ground, range, au, "+");
        if let Some([o, rr]) = &report.plane_rms {
            println!(
                "    each plane's RMS over {} imperfection directions (optimum | rigid reference):",
                o.directions
            );
            let plane = |p: &crate::analysis::direction::PlaneRms| {
                [
                    p.psi_w_rad,
                    p.gamma_rad,
                    if ground { p.range_m } else { p.y_m },
                    if ground { p.deflection_m } else { p.z_m },
                ]
            };
            print_planes(plane(o), plane(rr), ground, range, au, "");
        }
    }
}

/// The constraints at the optimum: g, the value against its limit, what the values are over.
fn print_constraints(obj: &ScenarioObjective, report: &SolveReport, au: AngleUnit) {
    let r = &report.result;
    if !r.constraint_names.is_empty() {
        println!("  constraints at the optimum (g ≤ 0; 0 = active):");
        let derived = r.best.details.derived;
        let text =
            derived.map_or_else(Vec::new, |d| d.constraint_text(&obj.spec().constraints, au));
        for (i, (n, g)) in r
            .constraint_names
            .iter()
            .zip(&r.best.constraints)
            .enumerate()
        {
            let state = if *g > INFEASIBLE {
                "VIOLATED"
            } else if *g > -1e-2 {
                "active"
            } else {
                ""
            };
            let values = text
                .get(i)
                .map_or(String::new(), |(v, l)| format!("{v} (limit {l})"));
            println!("    {n:<32} {g:+.4} {values} {state}");
        }
        if let Some(d) = derived {
            println!("    values: {}", d.basis_text());
        }
        println!("    SQP polish used: {}", r.sqp_used);
    }
}

/// Two lines of a deviation in both planes, optimum | rigid: the angles (Δψ_w, Δγ) and the
/// lengths — range and deflection misses with their angle from the launcher on the ground,
/// ΔY and ΔZ in the air. `sign` is "+" for signed values, "" for magnitudes (an RMS).
fn print_planes(d: [f64; 4], g: [f64; 4], ground: bool, range: f64, au: AngleUnit, sign: &str) {
    let l = au.label();
    // Two decimals, with the sign for signed values.
    let num = |x: f64| {
        if sign.is_empty() {
            format!("{x:.2}")
        } else {
            format!("{x:+.2}")
        }
    };
    let a = |x: f64| num(au.per_rad() * x);
    println!(
        "      yaw Δψ_w {} | {} {l}    pitch Δγ {} | {} {l}",
        a(d[0]),
        a(g[0]),
        a(d[1]),
        a(g[1])
    );
    let len = |m: f64| {
        if ground && range > 0.0 {
            format!("{} m ({} {l})", num(m), a(m / range))
        } else {
            format!("{} m", num(m))
        }
    };
    let (first, second) = if ground {
        ("range miss", "deflection miss")
    } else {
        ("cross-range ΔY", "vertical ΔZ")
    };
    println!(
        "      {first} {} | {}    {second} {} | {}",
        len(d[2]),
        len(g[2]),
        len(d[3]),
        len(g[3])
    );
}

/// The ideal launch conditions' table (`report::solve::ideal_rows`).
fn print_ideal_launch(il: &crate::analysis::ideal::IdealLaunch, au: AngleUnit) {
    use crate::report::solve::{ideal_rows, signed_sig};
    let (k, l) = (au.per_rad(), au.label());
    println!(
        "\n  ideal launch conditions (smallest EOG change nulling Δψ_w = {}, Δγ = {} {l}):",
        signed_sig(k * il.rigid_deviation[0]),
        signed_sig(k * il.rigid_deviation[1])
    );
    print!("  {:>18}", "");
    for s in &il.solutions {
        print!(" {:>16}", s.allowed);
    }
    println!(" {:>16}", "delivered");
    for (name, cells) in ideal_rows(il, au) {
        print!("  {name:>18}");
        for c in cells {
            print!(" {c:>16}");
        }
        println!();
    }
}

fn bound_note(at_min: bool, at_max: bool) -> &'static str {
    match (at_min, at_max) {
        (true, true) => " (the whole range searched)",
        (true, false) => " (from the min bound)",
        (false, true) => " (to the max bound)",
        (false, false) => "",
    }
}

fn unit(d: Dispersion) -> &'static str {
    d.unit()
}

/// A measure in the unit a designer reads: angles in the problem's `report.angle_unit`.
fn with_unit(v: f64, unit: &str, au: AngleUnit) -> String {
    let (k, u) = au.show(unit);
    format!("{} {u}", sig(k * v, 4))
}

/// The conditions behind the numbers: the end condition, the launch, the imperfection.
fn conditions(obj: &ScenarioObjective, au: AngleUnit) -> String {
    use crate::model::scenario::EndCondition;
    let s = obj.base_scenario();
    let end = match s.end {
        EndCondition::Impact => "at impact".to_string(),
        EndCondition::Range { x_m } => format!("at {} m downrange", sig(x_m, 4)),
        EndCondition::Time { t_s } => format!("at t = {} s after ignition", sig(t_s, 4)),
        EndCondition::TubeExit => "at tube exit".to_string(),
    };
    let im = &s.rocket.imperfection;
    let mut parts = Vec::new();
    if im.alpha_y != 0.0 || im.alpha_z != 0.0 {
        parts.push(format!(
            "thrust misalignment {} {}",
            sig(au.per_rad() * im.alpha_y.hypot(im.alpha_z), 3),
            au.label()
        ));
    }
    if im.offset_y != 0.0 || im.offset_z != 0.0 {
        parts.push(format!(
            "thrust offset {} mm",
            sig(1e3 * im.offset_y.hypot(im.offset_z), 3)
        ));
    }
    if im.mu2 != 0.0 || im.mu3 != 0.0 {
        parts.push(format!(
            "dynamic imbalance {} {}",
            sig(au.per_rad() * im.mu2.hypot(im.mu3), 3),
            au.label()
        ));
    }
    let imperfection = match obj.spec().objective {
        Dispersion::MonteCarlo(_) => "imperfections drawn from [dispersion]".to_string(),
        _ if parts.is_empty() => "no deterministic imperfection".to_string(),
        _ => format!("the file's imperfection: {}", parts.join(", ")),
    };
    format!(
        "deviations {end}, QE {}°, {imperfection}",
        sig(s.launch.elevation_rad.to_degrees(), 4)
    )
}
