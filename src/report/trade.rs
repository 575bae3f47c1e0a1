//! Trade-study output: `trade.csv` (every design), `trade.json`, `trade.md`, the heat map of the
//! ratio to the rigid reference with the favourable region outlined, and the Pareto fronts of
//! dispersion against launcher stiffness and against maximum launcher deflection (SVG + CSV).

use plotters::prelude::*;

use super::plot::{self, tick_format, Chart, Series};
use super::{csv_text, ReportError};
use crate::problem::AngleUnit;
use crate::study::buildsheet::sig;
use crate::study::trade::{Trade, TradePoint};

fn num(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map(|v| format!("{v:e}"))
        .unwrap_or_default()
}

/// Every design: the two variables, the objective (absolute and as a ratio), every deviation
/// measure, the deviation, the derived quantities and the constraint values. An absent value is
/// an empty field.
pub fn to_csv(t: &Trade) -> Result<String, ReportError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let measure_names: Vec<&str> = t
        .points
        .iter()
        .find(|p| !p.measures.is_empty())
        .map(|p| p.measures.iter().map(|(n, _)| *n).collect())
        .unwrap_or_default();
    let unit = t.objective.unit();
    let mut header = vec![
        t.x.key.clone(),
        t.y.key.clone(),
        format!("{}_{unit}", t.objective.name()),
        "ratio".into(),
        "feasible".into(),
    ];
    let single = t.points.iter().any(|p| p.deviation.is_some());
    if single {
        header.extend(
            measure_names
                .iter()
                .map(|n| format!("{n}_at_file_direction")),
        );
        header.extend(
            [
                "d_psi_w_rad",
                "d_gamma_rad",
                "d_x_m",
                "d_y_m",
                "d_z_m",
                "max_launcher_deflection_rad",
                "max_launcher_rate_radps",
                "eog_speed_mps",
                "max_tipoff_angle_rad",
            ]
            .map(String::from),
        );
    }
    header.extend(
        [
            "stiffness_nm_per_rad",
            "lowest_mode_loaded_hz",
            "lowest_mode_empty_hz",
            "static_sag_rad",
        ]
        .map(String::from),
    );
    header.extend(t.constraint_names.iter().map(|n| format!("g_{n}")));
    header.push("failure".into());
    w.write_record(&header)?;
    for p in &t.points {
        let mut row = vec![
            num(Some(p.x)),
            num(Some(p.y)),
            num(p.measure),
            num(p.ratio),
            p.feasible.to_string(),
        ];
        if single {
            for n in &measure_names {
                row.push(num(p
                    .measures
                    .iter()
                    .find(|(m, _)| m == n)
                    .map(|(_, v)| *v)));
            }
            let d = p.deviation.as_ref();
            row.push(num(d.map(|d| d.d_psi_w_rad)));
            row.push(num(d.map(|d| d.d_gamma_rad)));
            row.push(num(d.map(|d| d.d_x_m)));
            row.push(num(d.map(|d| d.d_y_m)));
            row.push(num(d.map(|d| d.d_z_m)));
            let g = p.derived.as_ref();
            row.push(num(g.map(|g| g.max_launcher_deflection_rad)));
            row.push(num(g.map(|g| g.max_launcher_rate_radps)));
            row.push(num(g.map(|g| g.eog_speed_mps)));
            row.push(num(g.map(|g| g.max_tipoff_angle_rad)));
        }
        row.push(num(p.stiffness_nm_per_rad));
        row.push(num(p.lowest_mode_loaded_hz));
        row.push(num(p.lowest_mode_empty_hz));
        row.push(num(p.static_sag_rad));
        for k in 0..t.constraint_names.len() {
            row.push(num(p.constraints.get(k).copied()));
        }
        row.push(p.failure.clone().unwrap_or_default());
        w.write_record(&row)?;
    }
    csv_text(w)
}

/// The designs of a Pareto front, in order of the second quantity.
pub fn pareto_csv(t: &Trade, front: &[usize], second: &str) -> Result<String, ReportError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        t.x.key.as_str(),
        t.y.key.as_str(),
        &format!("{}_{}", t.objective.name(), t.objective.unit()),
        "ratio",
        second,
    ])?;
    for &i in front {
        let p = &t.points[i];
        w.write_record([
            num(Some(p.x)),
            num(Some(p.y)),
            num(p.measure),
            num(p.ratio),
            num(second_value(p, second)),
        ])?;
    }
    csv_text(w)
}

fn second_value(p: &TradePoint, second: &str) -> Option<f64> {
    match second {
        STIFFNESS => p.stiffness_nm_per_rad,
        _ => p.derived.map(|d| d.max_launcher_deflection_rad),
    }
}

const STIFFNESS: &str = "stiffness_nm_per_rad";
const DEFLECTION: &str = "max_launcher_deflection_rad";

/// A Pareto chart: every feasible design as a marker, the front as a line through its designs,
/// the rigid reference as a dashed line.
pub fn pareto_chart(t: &Trade, front: &[usize], second: &str, au: AngleUnit) -> Chart {
    let (scale, unit) = au.show(t.objective.unit());
    let (xs, x_label) = match second {
        STIFFNESS => (1e-3, "stiffest launcher joint, kN·m/rad".to_string()),
        _ => (
            au.per_rad(),
            format!("largest launcher deflection, {}", au.label()),
        ),
    };
    let at = |p: &TradePoint| Some((second_value(p, second)? * xs, p.measure? * scale));
    // Every design beyond the front's last point (the least dispersion) is dominated by it:
    // the chart stops a little past it, so the front is not squeezed against the axis.
    let reach = front
        .iter()
        .filter_map(|&i| second_value(&t.points[i], second))
        .fold(0.0, f64::max)
        * 1.25;
    Chart {
        title: format!(
            "{}: {} against {}",
            t.problem,
            t.objective.name(),
            if second == STIFFNESS {
                "launcher stiffness"
            } else {
                "launcher deflection"
            }
        ),
        x_label,
        y_label: format!("{} ({unit})", t.objective.name()),
        series: vec![Series {
            name: "Pareto front (no design is better in both)".into(),
            points: front.iter().filter_map(|&i| at(&t.points[i])).collect(),
        }],
        markers: vec![Series {
            name: "feasible designs of the grid (up to 1.25 × the front's reach)".into(),
            points: t
                .points
                .iter()
                .filter(|p| p.feasible)
                .filter(|p| second_value(p, second).is_some_and(|q| q <= reach))
                .filter_map(at)
                .collect(),
        }],
        hlines: vec![("rigid reference".into(), t.reference.measure * scale)],
        ..Chart::default()
    }
}

/// Colour of a ratio: white at 1, blue below (better than the rigid reference), red above, on a
/// log₂ scale saturating at 1/16 and 16.
fn ratio_colour(r: f64) -> RGBColor {
    let t = (r.log2() / RATIO_SPAN).clamp(-1.0, 1.0);
    let (target, f) = if t < 0.0 {
        ((31.0, 119.0, 180.0), -t)
    } else {
        ((214.0, 39.0, 40.0), t)
    };
    let mix = |c: f64| (255.0 + (c - 255.0) * f).round() as u8;
    RGBColor(mix(target.0), mix(target.1), mix(target.2))
}

/// log₂ of the ratio at which the colour saturates.
const RATIO_SPAN: f64 = 4.0;

/// Cell edges of a grid axis: midpoints between values, half a spacing beyond the ends.
fn edges(v: &[f64]) -> Vec<f64> {
    match v.len() {
        0 => Vec::new(),
        1 => {
            let h = if v[0] != 0.0 { 0.05 * v[0].abs() } else { 0.5 };
            vec![v[0] - h, v[0] + h]
        }
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(v[0] - 0.5 * (v[1] - v[0]));
            e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
            e
        }
    }
}

/// The heat map of the ratio over the grid, the favourable region (ratio < 1) outlined, the best
/// design marked, and a colour bar.
pub fn heatmap_svg(t: &Trade) -> Result<String, ReportError> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (plot::WIDTH, plot::HEIGHT + KEY_HEIGHT))
            .into_drawing_area();
        draw_heatmap(&root, t).map_err(|e| ReportError::Plot(format!("trade heat map: {e}")))?;
        root.present()
            .map_err(|e| ReportError::Plot(format!("trade heat map: {e}")))?;
    }
    Ok(buf)
}

/// The strip under the heat map that holds its key (off the data), px.
const KEY_HEIGHT: u32 = 50;

type DrawResult =
    Result<(), DrawingAreaErrorKind<<SVGBackend<'static> as DrawingBackend>::ErrorType>>;

fn draw_heatmap(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    t: &Trade,
) -> DrawResult {
    root.fill(&WHITE)?;
    let (main, bar) = root.split_horizontally(plot::WIDTH - 110);
    let (main, key) = main.split_vertically(plot::HEIGHT);
    let (ex, ey) = (edges(&t.x.values), edges(&t.y.values));
    let (x0, x1) = (ex[0], ex[ex.len() - 1]);
    let (y0, y1) = (ey[0], ey[ey.len() - 1]);
    let mut ctx = ChartBuilder::on(&main)
        .caption(
            format!("{}: {} / rigid reference", t.problem, t.objective.name()),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let (fx, fy) = (tick_format(x0, x1), tick_format(y0, y1));
    ctx.configure_mesh()
        .disable_mesh()
        .x_desc(super::plot::key_label(&t.x.key))
        .y_desc(super::plot::key_label(&t.y.key))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .draw()?;
    let nx = t.nx();
    let ny = t.y.values.len();
    let favourable = |i: usize, j: usize| {
        let p = t.at(i, j);
        p.feasible && p.ratio.is_some_and(|r| r < 1.0)
    };
    ctx.draw_series((0..ny).flat_map(|j| {
        let (ex, ey) = (&ex, &ey);
        (0..nx).map(move |i| {
            let p = t.at(i, j);
            let colour = match p.ratio {
                None => RGBColor(160, 160, 160),
                // Infeasible (a constraint violated): the ratio's colour washed out.
                Some(r) if !p.feasible => {
                    let RGBColor(a, b, c) = ratio_colour(r);
                    let wash = |x: u8| ((x as u16 + 2 * 220) / 3) as u8;
                    RGBColor(wash(a), wash(b), wash(c))
                }
                Some(r) => ratio_colour(r),
            };
            Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], colour.filled())
        })
    }))?;
    // The outline: every cell edge between a favourable cell and an unfavourable one (or the
    // grid's border).
    let mut segments = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            if !favourable(i, j) {
                continue;
            }
            if i == 0 || !favourable(i - 1, j) {
                segments.push([(ex[i], ey[j]), (ex[i], ey[j + 1])]);
            }
            if i + 1 == nx || !favourable(i + 1, j) {
                segments.push([(ex[i + 1], ey[j]), (ex[i + 1], ey[j + 1])]);
            }
            if j == 0 || !favourable(i, j - 1) {
                segments.push([(ex[i], ey[j]), (ex[i + 1], ey[j])]);
            }
            if j + 1 == ny || !favourable(i, j + 1) {
                segments.push([(ex[i], ey[j + 1]), (ex[i + 1], ey[j + 1])]);
            }
        }
    }
    let outline = BLACK.stroke_width(2);
    ctx.draw_series(
        segments
            .into_iter()
            .map(|s| PathElement::new(s.to_vec(), outline)),
    )?;
    if let Some(b) = t.best {
        let p = &t.points[b];
        ctx.draw_series(std::iter::once(Cross::new(
            (p.x, p.y),
            7,
            BLACK.stroke_width(3),
        )))?;
    }
    // The key, under the chart (off the data): the outline, the failed cells' grey, the best.
    let font = ("sans-serif", 13).into_font();
    let (row1, row2) = (12, 34);
    key.draw(&PathElement::new(vec![(90, row1), (108, row1)], outline))?;
    key.draw(&Text::new(
        "favourable region (ratio < 1)",
        (114, row1 - 7),
        font.clone(),
    ))?;
    if t.failed() > 0 {
        key.draw(&Rectangle::new(
            [(330, row1 - 6), (342, row1 + 6)],
            RGBColor(160, 160, 160).filled(),
        ))?;
        key.draw(&Text::new(
            format!(
                "could not be flown ({} designs; trade.csv gives each one's reason)",
                t.failed()
            ),
            (348, row1 - 7),
            font.clone(),
        ))?;
    }
    if let Some(b) = t.best {
        let p = &t.points[b];
        key.draw(&Cross::new((99, row2), 5, BLACK.stroke_width(2)))?;
        key.draw(&Text::new(
            format!(
                "best design: {} ratio {}",
                fmt_xy(t, p),
                p.ratio.map_or("—".into(), |r| sig(r, 3))
            ),
            (114, row2 - 7),
            font,
        ))?;
    }

    // Colour bar: the ratio on a log₂ axis.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(45)
        .margin_bottom(57 + KEY_HEIGHT as i32)
        .margin_right(10)
        .y_label_area_size(45)
        .caption("ratio", ("sans-serif", 14))
        .build_cartesian_2d(0.0..1.0, -RATIO_SPAN..RATIO_SPAN)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(5)
        .y_label_style(("sans-serif", 13))
        .y_label_formatter(&|v: &f64| {
            let r = 2f64.powf(*v);
            if r >= 1.0 {
                format!("{}", r.round())
            } else {
                format!("{}", (r * 100.0).round() / 100.0)
            }
        })
        .draw()?;
    let steps = 80;
    cb.draw_series((0..steps).map(|k| {
        let a = -RATIO_SPAN + 2.0 * RATIO_SPAN * k as f64 / steps as f64;
        let b = a + 2.0 * RATIO_SPAN / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            ratio_colour(2f64.powf(0.5 * (a + b))).filled(),
        )
    }))?;
    Ok(())
}

fn fmt_xy(t: &Trade, p: &TradePoint) -> String {
    format!(
        "{} = {}, {} = {}",
        leaf(&t.x.key),
        sig(p.x, 4),
        leaf(&t.y.key),
        sig(p.y, 4)
    )
}

fn leaf(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

/// Runs of consecutive favourable x values (ratio < 1) along one row of the grid.
fn row_bands(t: &Trade, j: usize) -> Vec<(usize, usize)> {
    let mut bands = Vec::new();
    let mut start = None;
    for i in 0..t.nx() {
        let p = t.at(i, j);
        let fav = p.feasible && p.ratio.is_some_and(|r| r < 1.0);
        match (fav, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                bands.push((s, i - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        bands.push((s, t.nx() - 1));
    }
    bands
}

/// The report: what was traded, the reference, the best design, per row of the grid the best x
/// and the favourable band along x (with the loaded launcher's lowest mode there), the fronts.
pub fn markdown(t: &Trade, command: &str, au: AngleUnit) -> String {
    let (scale, unit) = au.show(t.objective.unit());
    let v = |x: Option<f64>| x.map_or("—".to_string(), |x| sig(x * scale, 4));
    let r = |x: Option<f64>| x.map_or("—".to_string(), |x| sig(x, 3));
    let hz = |x: Option<f64>| x.map_or("—".to_string(), |x| sig(x, 3));
    let mut s = String::new();
    s.push_str(&format!(
        "# Trade study{}: {} × {}\n\n",
        if t.interrupted { " (INTERRUPTED)" } else { "" },
        t.x.key,
        t.y.key
    ));
    s.push_str(&format!(
        "Problem `{}`. Regenerate with\n\n```\n{command}\n```\n\n",
        t.problem
    ));
    s.push_str(&format!(
        "- grid: {} = {} … {} ({} values) × {} = {} … {} ({} values), {} designs\n",
        t.x.key,
        sig(t.x.values[0], 4),
        sig(t.x.values[t.nx() - 1], 4),
        t.nx(),
        t.y.key,
        sig(t.y.values[0], 4),
        sig(t.y.values[t.y.values.len() - 1], 4),
        t.y.values.len(),
        t.points.len()
    ));
    s.push_str(&format!(
        "- objective: `{}` ({unit}), robust over the imperfection direction: {}; ratio to {}\n",
        t.objective.name(),
        t.robust.name(),
        match t.basis {
            crate::problem::DesignBasis::RigidReference =>
                "the fixed rigid reference (the problem as written, launcher locked)",
            crate::problem::DesignBasis::OwnRigid => "each design's own rigid launcher",
        }
    ));
    s.push_str(&format!(
        "- rigid reference: {} {unit}\n",
        v(Some(t.reference.measure))
    ));
    let (failed, favourable) = (t.failed(), t.favourable());
    s.push_str(&format!(
        "- favourable designs (ratio < 1): {favourable} of {}; failed: {failed}; infeasible: {}\n",
        t.points.len(),
        t.points
            .iter()
            .filter(|p| p.failure.is_none() && !p.feasible)
            .count()
    ));
    if t.interrupted {
        s.push_str("- **interrupted**: the designs not flown are marked \"interrupted\"\n");
    }
    if let Some(b) = t.best {
        let p = &t.points[b];
        s.push_str(&format!(
            "\n**Best design of the grid**: {}: {} {unit}, ratio {}{}.\n",
            fmt_xy(t, p),
            v(p.measure),
            r(p.ratio),
            if p.feasible {
                ""
            } else {
                " — no design of the grid meets the constraints; this one is the least objective"
            }
        ));
        if let Some(d) = &p.deviation {
            let (a, l) = (au.per_rad(), au.label());
            s.push_str(&format!(
                "At the file's imperfection direction: Δψ_w {} {l}, Δγ {} {l} (rigid reference {} / {} {l}); ΔY {} m, ΔZ {} m.\n",
                sig(d.d_psi_w_rad * a, 4),
                sig(d.d_gamma_rad * a, 4),
                t.reference.deviation.map_or("—".into(), |d| sig(d.d_psi_w_rad * a, 4)),
                t.reference.deviation.map_or("—".into(), |d| sig(d.d_gamma_rad * a, 4)),
                sig(d.d_y_m, 4),
                sig(d.d_z_m, 4),
            ));
        }
    }
    s.push_str("\n![heat map](heatmap.svg)\n\n");
    s.push_str(&format!(
        "## Along {} for each {}\n\nThe favourable band is the run of grid values with ratio < 1; \"loaded mode\" is the launcher's lowest natural frequency with the rocket in place (at ignition), at the band's ends and at the row's best design.\n\n",
        leaf(&t.x.key),
        leaf(&t.y.key)
    ));
    s.push_str(&format!(
        "| {} | best {} | {} ({unit}) | ratio | loaded mode at best (Hz) | favourable band(s) of {} | loaded mode over the band (Hz) |\n|---|---|---|---|---|---|---|\n",
        leaf(&t.y.key),
        leaf(&t.x.key),
        t.objective.name(),
        leaf(&t.x.key),
    ));
    for (j, &yv) in t.y.values.iter().enumerate() {
        let best = (0..t.nx())
            .filter(|&i| t.at(i, j).feasible)
            .filter_map(|i| t.at(i, j).ratio.map(|r| (i, r)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let bands = row_bands(t, j);
        let band_text = |f: &dyn Fn(usize) -> String| {
            if bands.is_empty() {
                "none".to_string()
            } else {
                bands
                    .iter()
                    .map(|&(a, b)| {
                        let edge = match (a == 0, b + 1 == t.nx()) {
                            (true, true) => " (the whole grid)",
                            (true, false) => " (from the grid's edge)",
                            (false, true) => " (to the grid's edge)",
                            _ => "",
                        };
                        format!("{} … {}{edge}", f(a), f(b))
                    })
                    .collect::<Vec<_>>()
                    .join("; ")
            }
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            sig(yv, 4),
            best.map_or("—".into(), |(i, _)| sig(t.x.values[i], 4)),
            best.map_or("—".into(), |(i, _)| v(t.at(i, j).measure)),
            best.map_or("—".into(), |(_, q)| r(Some(q))),
            best.map_or("—".into(), |(i, _)| hz(t.at(i, j).lowest_mode_loaded_hz)),
            band_text(&|i| sig(t.x.values[i], 4)),
            band_text(&|i| hz(t.at(i, j).lowest_mode_loaded_hz)),
        ));
    }
    s.push_str(&reading(t));
    for (title, front, second, file) in [
        (
            "stiffness",
            &t.pareto_stiffness,
            STIFFNESS,
            "pareto_stiffness",
        ),
        (
            "maximum launcher deflection",
            &t.pareto_deflection,
            DEFLECTION,
            "pareto_deflection",
        ),
    ] {
        if front.is_empty() {
            continue;
        }
        s.push_str(&format!(
            "\n## Pareto front: {} against {title}\n\nNo design of the grid is better in both ({} designs; [{file}.csv]({file}.csv)).\n\n![{file}]({file}.svg)\n\n",
            t.objective.name(),
            front.len()
        ));
        s.push_str(&format!(
            "| {} | {} | {} ({unit}) | ratio | {} |\n|---|---|---|---|---|\n",
            leaf(&t.x.key),
            leaf(&t.y.key),
            t.objective.name(),
            if second == STIFFNESS {
                "stiffness (N·m/rad)".to_string()
            } else {
                format!("max deflection ({})", au.label())
            }
        ));
        for &i in front.iter() {
            let p = &t.points[i];
            let q = second_value(p, second).map(|q| {
                if second == STIFFNESS {
                    q
                } else {
                    q * au.per_rad()
                }
            });
            let soft = p
                .static_sag_rad
                .is_some_and(|g| g > crate::sim::SAG_WARNING_RAD);
            s.push_str(&format!(
                "| {} | {} | {} | {} | {}{} |\n",
                sig(p.x, 4),
                sig(p.y, 4),
                v(p.measure),
                r(p.ratio),
                q.map_or("—".into(), |q| sig(q, 4)),
                if soft { " (soft*)" } else { "" }
            ));
        }
        if front.iter().any(|&i| {
            t.points[i]
                .static_sag_rad
                .is_some_and(|g| g > crate::sim::SAG_WARNING_RAD)
        }) {
            s.push_str(&format!(
                "\n(soft*): the launcher sags more than {:.0} mrad under the rockets' weight at ignition — the rocket starts visibly off its laid elevation and the launcher's linear, small-angle model is stretched; read such a design as a warning, not an answer.\n",
                1e3 * crate::sim::SAG_WARNING_RAD
            ));
        }
    }
    s.push_str("\nEvery design: [trade.csv](trade.csv) (and [trade.json](trade.json)).\n");
    s
}

/// What the rows say together: how far the best x moves across the rows that have a favourable
/// band, beside how far the loaded launcher's lowest mode at those optima moves. When x is a
/// launcher frequency and y an inertia, this is the test of which frequency — the launcher's own
/// or the loaded launcher's — sets the optimum.
fn reading(t: &Trade) -> String {
    // Only a launcher frequency as x makes the comparison with the loaded frequency meaningful.
    if !t.x.key.ends_with("frequency_hz") || t.x.values.iter().any(|&v| v <= 0.0) {
        return String::new();
    }
    let optima: Vec<(f64, f64, Option<f64>)> = (0..t.y.values.len())
        .filter_map(|j| {
            let (i, r) = (0..t.nx())
                .filter(|&i| t.at(i, j).feasible)
                .filter_map(|i| t.at(i, j).ratio.map(|r| (i, r)))
                .min_by(|a, b| a.1.total_cmp(&b.1))?;
            (r < 1.0).then(|| {
                (
                    t.y.values[j],
                    t.x.values[i],
                    t.at(i, j).lowest_mode_loaded_hz,
                )
            })
        })
        .collect();
    if optima.len() < 2 {
        return String::new();
    }
    let span = |v: &mut dyn Iterator<Item = f64>| {
        v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        })
    };
    let (xa, xb) = span(&mut optima.iter().map(|o| o.1));
    let (ya, yb) = span(&mut optima.iter().map(|o| o.0));
    let mut s = format!(
        "\n**Reading.** Over the {} values of {} from {} to {} whose row has a favourable band, the best {} moves over {} … {} (max/min {})",
        optima.len(),
        leaf(&t.y.key),
        sig(ya, 4),
        sig(yb, 4),
        leaf(&t.x.key),
        sig(xa, 4),
        sig(xb, 4),
        sig(xb / xa, 3)
    );
    if optima.iter().all(|o| o.2.is_some()) {
        let (ma, mb) = span(&mut optima.iter().filter_map(|o| o.2));
        s.push_str(&format!(
            ", while the loaded launcher's lowest natural frequency at those optima stays within {} … {} Hz (max/min {}).",
            sig(ma, 3),
            sig(mb, 3),
            sig(mb / ma, 3)
        ));
        if mb / ma < xb / xa {
            s.push_str(&format!(
                " The optimum is set by the loaded launcher's frequency more closely than by {}.",
                leaf(&t.x.key)
            ));
        }
    } else {
        s.push('.');
    }
    s.push('\n');
    s
}

/// Every file of the output set, by name.
pub fn files(
    t: &Trade,
    command: &str,
    au: AngleUnit,
    warnings: &[String],
) -> Result<Vec<(String, Vec<u8>)>, ReportError> {
    let mut v = vec![
        ("trade.csv".to_string(), to_csv(t)?.into_bytes()),
        (
            "trade.json".to_string(),
            super::json_with_warnings(t, warnings)?.into_bytes(),
        ),
        (
            "trade.md".to_string(),
            markdown(t, command, au).into_bytes(),
        ),
        ("heatmap.svg".to_string(), heatmap_svg(t)?.into_bytes()),
    ];
    for (front, second, name) in [
        (&t.pareto_stiffness, STIFFNESS, "pareto_stiffness"),
        (&t.pareto_deflection, DEFLECTION, "pareto_deflection"),
    ] {
        if front.is_empty() {
            continue;
        }
        v.push((
            format!("{name}.csv"),
            pareto_csv(t, front, second)?.into_bytes(),
        ));
        v.push((
            format!("{name}.svg"),
            plot::svg(&pareto_chart(t, front, second, au))?.into_bytes(),
        ));
    }
    Ok(v)
}
