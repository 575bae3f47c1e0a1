//! A small line-chart writer for the engineering reports (time histories, sweeps): SVG via
//! `plotters`, text emitted as SVG `<text>` (no font rasterisation needed).

use std::path::Path;

use plotters::prelude::*;

use super::ReportError;

/// One curve of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// A line chart: data series plus labelled reference lines.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Horizontal reference lines (e.g. the rigid-launcher value), labelled in the legend.
    pub hlines: Vec<(String, f64)>,
    /// Vertical reference lines (e.g. a published band centre).
    pub vlines: Vec<(String, f64)>,
    /// Shaded intervals (x, low, high), each in the colour of the data series it belongs to.
    pub bands: Vec<Band>,
    /// Point series drawn as markers without lines (published data, every evaluated design).
    pub markers: Vec<Series>,
    /// Marker series k takes the colour of line series k (published data beside the computed
    /// curve of the same quantity); otherwise markers continue the palette after the lines.
    pub pair_markers: bool,
}

/// A shaded interval around a data series (a confidence band).
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    pub name: String,
    /// Index of the series whose colour it takes.
    pub series: usize,
    pub points: Vec<(f64, f64, f64)>,
}

/// Chart size in pixels.
pub const WIDTH: u32 = 800;
pub const HEIGHT: u32 = 500;

/// Data-series colours (the "tab10" palette), cycled.
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Reference-line colours (drawn dashed), cycled.
const REFERENCE: [RGBColor; 4] = [
    RGBColor(0, 0, 0),
    RGBColor(127, 127, 127),
    RGBColor(128, 0, 0),
    RGBColor(0, 0, 128),
];

/// Fraction of the data span added on each side of an axis.
const PAD: f64 = 0.05;

/// Padded axis range over finite values; `None` when there are none.
fn axis_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return None;
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        PAD * span
    } else if lo != 0.0 {
        // A constant series: a band of ±5% of its value.
        PAD * lo.abs()
    } else {
        1.0
    };
    let (a, b) = (lo - pad, hi + pad);
    if a.is_finite() && b.is_finite() && a < b {
        Some((a, b))
    } else {
        None
    }
}

/// Tick-label formatter for an axis spanning `[lo, hi]`: as many decimals as the tick spacing
/// needs (plotters puts about ten ticks on an axis: 5, not 5.000; 0.25, not 0.250), scientific
/// notation at very small or very large scales, and never a "−0".
pub(crate) fn tick_format(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let m = lo.abs().max(hi.abs());
    let sci = m > 0.0 && !(1e-3..1e6).contains(&m);
    let step = ((hi - lo).abs() / 10.0).max(f64::MIN_POSITIVE);
    // Nice steps are 1, 2 or 5 × 10^k: one more decimal than 10^k when the step is below 1.
    let decimals = (-(step.log10().floor())).max(0.0) as usize;
    let decimals = decimals.min(9);
    move |v: &f64| {
        let v = if v.abs() < step * 1e-6 { 0.0 } else { *v };
        if sci {
            // Shortest mantissa (up to 3 decimals) that represents the tick.
            (0..=3)
                .map(|d| format!("{v:.d$e}"))
                .find(|t| t.parse::<f64>().is_ok_and(|x| (x - v).abs() <= step * 1e-6))
                .unwrap_or_else(|| format!("{v:.3e}"))
        } else {
            // The decimals of the spacing, more if the tick itself needs them (a 0.25 step).
            (decimals..=decimals + 3)
                .map(|d| format!("{v:.d$}"))
                .find(|t| t.parse::<f64>().is_ok_and(|x| (x - v).abs() <= step * 1e-6))
                .unwrap_or_else(|| format!("{v:.prec$}", prec = decimals + 3))
        }
    }
}

fn finite(p: &(f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

/// Render `chart` as SVG text (800×500). Non-finite points are skipped; a chart without any
/// finite data point is an error.
pub fn svg(chart: &Chart) -> Result<String, ReportError> {
    let pts = || {
        chart
            .series
            .iter()
            .chain(chart.markers.iter())
            .flat_map(|s| s.points.iter())
            .filter(|p| finite(p))
    };
    if pts().next().is_none() {
        return Err(ReportError::Plot(format!(
            "chart '{}': no finite data points to plot",
            chart.title
        )));
    }
    let ref_x = chart.vlines.iter().map(|(_, x)| *x).chain(
        chart
            .bands
            .iter()
            .flat_map(|b| b.points.iter().map(|p| p.0)),
    );
    let ref_y = chart.hlines.iter().map(|(_, y)| *y).chain(
        chart
            .bands
            .iter()
            .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2])),
    );
    let (x0, x1) = axis_range(pts().map(|p| p.0).chain(ref_x))
        .ok_or_else(|| ReportError::Plot(format!("chart '{}': no usable x range", chart.title)))?;
    let (y0, y1) = axis_range(pts().map(|p| p.1).chain(ref_y))
        .ok_or_else(|| ReportError::Plot(format!("chart '{}': no usable y range", chart.title)))?;
    let (legend, y1) = legend_place(chart, (x0, x1), (y0, y1));

    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (WIDTH, HEIGHT)).into_drawing_area();
        draw(&root, chart, (x0, x1), (y0, y1), legend)
            .map_err(|e| ReportError::Plot(format!("chart '{}': {e}", chart.title)))?;
        root.present()
            .map_err(|e| ReportError::Plot(format!("chart '{}': {e}", chart.title)))?;
    }
    Ok(buf)
}

type DrawResult =
    Result<(), DrawingAreaErrorKind<<SVGBackend<'static> as DrawingBackend>::ErrorType>>;

fn draw(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    chart: &Chart,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    legend: SeriesLabelPosition,
) -> DrawResult {
    root.fill(&WHITE)?;
    let mut ctx = ChartBuilder::on(root)
        .caption(&chart.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(85)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let fx = tick_format(x0, x1);
    let fy = tick_format(y0, y1);
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(200, 200, 200))
        .draw()?;

    // Reference lines first, thin and translucent: a curve lying on one stays visible.
    let refs = chart
        .hlines
        .iter()
        .map(|(name, y)| (name, vec![(x0, *y), (x1, *y)]))
        .chain(
            chart
                .vlines
                .iter()
                .map(|(name, x)| (name, vec![(*x, y0), (*x, y1)])),
        );
    for (i, (name, line)) in refs.enumerate() {
        let color = REFERENCE[i % REFERENCE.len()];
        let style = color.mix(0.7).stroke_width(1);
        ctx.draw_series(DashedLineSeries::new(line, 8, 5, style))?
            .label(name.as_str())
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (7, 0)], style)
                    + PathElement::new(vec![(11, 0), (18, 0)], style)
            });
    }

    for b in &chart.bands {
        let color = PALETTE[b.series % PALETTE.len()];
        let mut poly: Vec<(f64, f64)> = b
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite() && p.2.is_finite())
            .map(|p| (p.0, p.1))
            .collect();
        poly.extend(
            b.points
                .iter()
                .rev()
                .filter(|p| p.0.is_finite() && p.1.is_finite() && p.2.is_finite())
                .map(|p| (p.0, p.2)),
        );
        ctx.draw_series(std::iter::once(Polygon::new(poly, color.mix(0.2).filled())))?
            .label(b.name.as_str())
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 18, y + 5)], color.mix(0.2).filled())
            });
    }
    // Markers under the lines: a curve through scattered data stays visible.
    for (k, s) in chart.markers.iter().enumerate() {
        let slot = if chart.pair_markers {
            k
        } else {
            chart.series.len() + k
        };
        let color = PALETTE[slot % PALETTE.len()];
        let data: Vec<(f64, f64)> = s.points.iter().copied().filter(finite).collect();
        ctx.draw_series(
            data.into_iter()
                .map(move |p| Circle::new(p, 3, color.mix(0.8).filled())),
        )?
        .label(s.name.as_str())
        .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
    }

    for (i, s) in chart.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let style = color.stroke_width(2);
        let data: Vec<(f64, f64)> = s.points.iter().copied().filter(finite).collect();
        ctx.draw_series(LineSeries::new(data, style))?
            .label(s.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
            });
    }

    ctx.configure_series_labels()
        .position(legend)
        .background_style(WHITE)
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    Ok(())
}

/// The plot area in pixels (the chart less its margins, caption and label areas).
const PLOT_W: f64 = WIDTH as f64 - 2.0 * 12.0 - 85.0;
const PLOT_H: f64 = HEIGHT as f64 - 2.0 * 12.0 - 45.0 - 30.0;

/// Where the legend goes so that it covers no data: the upper corner its box covers the fewest
/// points of (every curve sampled between its points too, the bands' edges, the reference
/// lines; a vertical reference line may pass under the box), upper right first; if both upper corners cover data, the y axis is extended upward by
/// the box's height so that the legend sits above every curve. Returns the corner and the top
/// of the y axis.
fn legend_place(
    chart: &Chart,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> (SeriesLabelPosition, f64) {
    let names: Vec<&str> = chart
        .hlines
        .iter()
        .map(|h| h.0.as_str())
        .chain(chart.vlines.iter().map(|v| v.0.as_str()))
        .chain(chart.bands.iter().map(|b| b.name.as_str()))
        .chain(chart.markers.iter().map(|m| m.name.as_str()))
        .chain(chart.series.iter().map(|s| s.name.as_str()))
        .collect();
    if names.is_empty() {
        return (SeriesLabelPosition::UpperRight, y1);
    }
    // plotters' legend: a row of ~20 px per entry, the swatch, the text at ~7.5 px a character.
    let chars = names.iter().map(|n| n.chars().count()).max().unwrap_or(0) as f64;
    let (w, h) = (
        ((48.0 + 7.5 * chars) / PLOT_W).min(1.0),
        ((12.0 + 20.0 * names.len() as f64) / PLOT_H).min(0.9),
    );
    // Every drawn point in unit coordinates of the plot area.
    let (sx, sy) = (
        (x1 - x0).max(f64::MIN_POSITIVE),
        (y1 - y0).max(f64::MIN_POSITIVE),
    );
    let unit = |p: (f64, f64)| ((p.0 - x0) / sx, (p.1 - y0) / sy);
    let mut points: Vec<(f64, f64)> = Vec::new();
    let mut curve = |pts: &[(f64, f64)]| {
        let pts: Vec<(f64, f64)> = pts.iter().copied().filter(finite).map(unit).collect();
        for seg in pts.windows(2) {
            for k in 0..16 {
                let t = k as f64 / 16.0;
                points.push((
                    seg[0].0 + t * (seg[1].0 - seg[0].0),
                    seg[0].1 + t * (seg[1].1 - seg[0].1),
                ));
            }
        }
        points.extend(pts.last().copied());
    };
    for s in &chart.series {
        curve(&s.points);
    }
    for b in &chart.bands {
        curve(&b.points.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>());
        curve(&b.points.iter().map(|p| (p.0, p.2)).collect::<Vec<_>>());
    }
    for (_, y) in &chart.hlines {
        curve(&[(x0, *y), (x1, *y)]);
    }
    let mut markers: Vec<(f64, f64)> = chart
        .markers
        .iter()
        .flat_map(|m| m.points.iter().copied().filter(finite).map(unit))
        .collect();
    points.append(&mut markers);
    let covered = |left: bool| {
        points
            .iter()
            .filter(|p| {
                let inside_x = if left { p.0 <= w } else { p.0 >= 1.0 - w };
                inside_x && p.1 >= 1.0 - h
            })
            .count()
    };
    let (right, left) = (covered(false), covered(true));
    let corner = if left < right {
        SeriesLabelPosition::UpperLeft
    } else {
        SeriesLabelPosition::UpperRight
    };
    if right.min(left) == 0 {
        return (corner, y1);
    }
    // Headroom: the data then fills the lower 1 − h of the plot (a vertical line is redrawn to
    // the new top, under the legend's white box).
    (corner, y0 + sy / (1.0 - h))
}

/// Render `chart` and write it to `path` atomically (temp file + rename).
pub fn write_svg(path: &Path, chart: &Chart) -> Result<(), ReportError> {
    let text = svg(chart)?;
    crate::report::atomic::write(path, text.as_bytes()).map_err(|e| ReportError::io(path, e))
}

#[cfg(test)]
mod tests {
    #[test]
    fn tick_labels_have_the_decimals_the_spacing_needs() {
        let f = super::tick_format(0.0, 50.0);
        assert_eq!(f(&5.0), "5");
        assert_eq!(f(&-0.0), "0");
        let f = super::tick_format(0.0, 1.0);
        assert_eq!(f(&0.2), "0.2");
        assert_eq!(f(&0.25), "0.25");
        let f = super::tick_format(-2.0, 2.0);
        assert_eq!(f(&-1e-17), "0.0");
        let f = super::tick_format(0.0, 3e-5);
        assert_eq!(f(&2e-5), "2e-5");
    }

    use super::*;

    fn chart() -> Chart {
        Chart {
            title: "Launcher pitch deviation".into(),
            x_label: "t (s)".into(),
            y_label: "d theta (rad)".into(),
            series: vec![
                Series {
                    name: "compliant".into(),
                    points: (0..50)
                        .map(|i| {
                            let t = i as f64 * 0.01;
                            (t, 1e-3 * (20.0 * t).sin())
                        })
                        .collect(),
                },
                Series {
                    name: "stiff".into(),
                    points: vec![(0.0, 0.0), (0.25, 5e-4), (0.5, 2e-4)],
                },
            ],
            hlines: vec![("rigid launcher".into(), 8e-4)],
            vlines: vec![("band centre".into(), 0.3)],
            bands: Vec::new(),
            markers: Vec::new(),
            pair_markers: false,
        }
    }

    #[test]
    fn contains_title_and_names() {
        let s = svg(&chart()).unwrap();
        assert!(s.starts_with("<svg"), "{}", &s[..80.min(s.len())]);
        assert!(s.contains("width=\"800\"") && s.contains("height=\"500\""));
        for name in [
            "Launcher pitch deviation",
            "compliant",
            "stiff",
            "rigid launcher",
            "band centre",
            "t (s)",
            "d theta (rad)",
        ] {
            assert!(s.contains(name), "missing {name}");
        }
        // A ±1e-3 axis: decimals of the tick spacing (0.0005), not 0.000500 or 5.000e-4.
        assert!(s.contains("0.0005") || s.contains("0.0010"), "ticks");
        assert!(!s.contains("e-4"));
    }

    #[test]
    fn nan_points_are_skipped() {
        let mut c = chart();
        c.series[1].points.insert(1, (f64::NAN, 1.0));
        c.series[1].points.push((0.6, f64::INFINITY));
        let s = svg(&c).unwrap();
        assert!(!s.contains("NaN") && !s.contains("inf"));
        // Same ranges as without the bad points: the axes are unchanged.
        assert_eq!(s, svg(&chart()).unwrap());
    }

    #[test]
    fn empty_chart_is_an_error() {
        let c = Chart {
            title: "empty".into(),
            ..Chart::default()
        };
        assert!(svg(&c).is_err());
        let nan_only = Chart {
            series: vec![Series {
                name: "bad".into(),
                points: vec![(f64::NAN, 0.0), (1.0, f64::NAN)],
            }],
            ..c
        };
        assert!(svg(&nan_only).is_err());
    }

    #[test]
    fn constant_series_and_formatting() {
        let c = Chart {
            title: "constant".into(),
            series: vec![Series {
                name: "zero".into(),
                points: vec![(0.0, 0.0), (1.0, 0.0)],
            }],
            ..Chart::default()
        };
        assert!(svg(&c).is_ok());
        assert_eq!(axis_range([2.0, 2.0].into_iter()), Some((1.9, 2.1)));
        assert_eq!(axis_range([0.0].into_iter()), Some((-1.0, 1.0)));
        let (a, b) = axis_range([0.0, 10.0, f64::NAN].into_iter()).unwrap();
        assert!((a + 0.5).abs() < 1e-12 && (b - 10.5).abs() < 1e-12);
        assert_eq!(tick_format(0.0, 1.0)(&0.5), "0.5");
        assert_eq!(tick_format(0.0, 8e-4)(&5e-4), "5e-4");
        assert_eq!(tick_format(0.0, 2e5)(&1.5e5), "150000");
        assert_eq!(tick_format(0.0, 2e7)(&1.5e7), "1.5e7");
    }

    #[test]
    fn writes_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.svg");
        write_svg(&path, &chart()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("compliant"));
    }
}

/// An axis label for a problem key: its words and its unit as a reader writes them, e.g.
/// `launcher.frequency_hz` → "launcher frequency (Hz)", `launcher.inertia_kgm2` → "launcher
/// inertia (kg·m²)" (issue 22 item 9: a figure's axis names the quantity and its unit, not the
/// key). A key without a known unit suffix keeps its words only.
pub fn key_label(key: &str) -> String {
    const UNITS: [(&str, &str); 14] = [
        ("_nms_per_rad", "N·m·s/rad"),
        ("_nm_per_rad", "N·m/rad"),
        ("_m_per_rev", "m per revolution"),
        ("_kgm2", "kg·m²"),
        ("_radps", "rad/s"),
        ("_mps", "m/s"),
        ("_hz", "Hz"),
        ("_rad", "rad"),
        ("_deg", "°"),
        ("_kg", "kg"),
        ("_m2", "m²"),
        ("_m", "m"),
        ("_s", "s"),
        ("_n", "N"),
    ];
    let words = |t: &str| t.replace(['.', '_'], " ");
    for (suffix, unit) in UNITS {
        if let Some(stem) = key.strip_suffix(suffix) {
            return format!("{} ({unit})", words(stem));
        }
    }
    words(key)
}

#[cfg(test)]
mod key_label_tests {
    use super::key_label;

    #[test]
    fn a_key_reads_as_its_quantity_and_unit() {
        assert_eq!(
            key_label("launcher.frequency_hz"),
            "launcher frequency (Hz)"
        );
        assert_eq!(
            key_label("launcher.inertia_kgm2"),
            "launcher inertia (kg·m²)"
        );
        assert_eq!(
            key_label("rail.guidance_length_m"),
            "rail guidance length (m)"
        );
        assert_eq!(key_label("salvo.interval_s"), "salvo interval (s)");
        assert_eq!(
            key_label("launcher.stiffness_nm_per_rad"),
            "launcher stiffness (N·m/rad)"
        );
        assert_eq!(
            key_label("launcher.damping_ratio"),
            "launcher damping ratio"
        );
    }

    /// Issue 22 item 9: the legend covers no data. A curve rising to the upper right puts it
    /// upper left; curves across the whole top raise the y axis so that the box sits above
    /// every curve (checked on the sampled segments, as they are drawn).
    #[test]
    fn the_legend_is_placed_off_the_data() {
        use super::{legend_place, Chart, Series, PLOT_H};
        use plotters::prelude::SeriesLabelPosition;
        let line = |name: &str, pts: Vec<(f64, f64)>| Series {
            name: name.into(),
            points: pts,
        };
        let rising = Chart {
            series: vec![line(
                "rising",
                (0..=10).map(|i| (i as f64, (i * i) as f64)).collect(),
            )],
            ..Chart::default()
        };
        let (pos, top) = legend_place(&rising, (0.0, 10.0), (0.0, 100.0));
        assert!(matches!(pos, SeriesLabelPosition::UpperLeft));
        assert_eq!(top, 100.0);
        // Two points only, far apart: the segment between them crosses both upper corners.
        let flat = Chart {
            series: vec![line("flat near the top", vec![(0.0, 95.0), (10.0, 95.0)])],
            hlines: vec![("reference".into(), 5.0)],
            ..Chart::default()
        };
        let (_, top) = legend_place(&flat, (0.0, 10.0), (0.0, 100.0));
        assert!(top > 100.0, "{top}");
        // On the raised axis the box (2 entries) lies above the curve.
        let h = (12.0 + 2.0 * 20.0) / PLOT_H;
        assert!((95.0 - 0.0) / (top - 0.0) < 1.0 - h, "{top}");
        let (_, again) = legend_place(&flat, (0.0, 10.0), (0.0, top));
        assert_eq!(again, top, "the raised axis leaves the corner free");
    }
}
