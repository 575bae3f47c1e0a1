//! Radulescu 2016 (seed 002) reproduction study: the two-stage Aerobee 150A against NASA's
//! trajectory points.
//!
//! `cargo run --release --example aerobee150a_study` writes `reports/aerobee150a.md` and its SVG
//! figures in `reports/aerobee150a/`. Every computed number is computed here from
//! `problems/aerobee150a_{88,80,70}deg.toml`; the NASA points are read from
//! `tests/data/aerobee150a_nasa.toml` (the appendix code's `actual_*` vectors), and the few
//! published scalars (Table 1, §9's design point) are typed in beside their source.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use launchopt::analysis::montecarlo::{Bootstrap, Interval, MonteCarlo, MonteCarloResult};
use launchopt::model::pitch_control::PitchPoint;
use launchopt::problem::ProblemDoc;
use launchopt::report::atomic;
use launchopt::report::montecarlo::scatter_svg;
use launchopt::report::plot::{svg, Chart, Series};
use launchopt::sim::Simulator;
use launchopt::sim::Summary;
use nalgebra::Vector3;

const P88: &str = "problems/aerobee150a_88deg.toml";
const P80: &str = "problems/aerobee150a_80deg.toml";
const P70: &str = "problems/aerobee150a_70deg.toml";
const NASA: &str = "tests/data/aerobee150a_nasa.toml";
const TVC: &str = "problems/aerobee150a_tvc.toml";
const MC: &str = "problems/aerobee150a_85deg_montecarlo.toml";
const MC_TVC: &str = "problems/aerobee150a_85deg_montecarlo_tvc.toml";
/// The variant of `MC_TVC` without the controller.
const VERSUS: &str = "rocket.tvc.enabled=false";
const OUT_DIR: &str = "reports/aerobee150a";
const G0: f64 = 9.80665;
/// Payload masses of the seed's three NASA acceleration curves (100, 200, 300 lb), kg.
const LB: f64 = 0.453_592_37;

type Res<T> = Result<T, String>;

/// One flight's history on the sphere.
struct Flight {
    summary: Summary,
    t: Vec<f64>,
    altitude_m: Vec<f64>,
    range_m: Vec<f64>,
    /// Specific force (what an accelerometer reads: thrust and air forces over mass), g.
    accel_g: Vec<(f64, f64)>,
    /// The largest dynamic pressure on the way up (Pa) and its time.
    ascent_max_q: (f64, f64),
}

fn fly(path: &str, edits: &[(&str, f64)]) -> Res<Flight> {
    let mut d = ProblemDoc::load(Path::new(path)).map_err(|e| e.to_string())?;
    // Samples at least every 0.25 s, for the histories and the acceleration.
    d.set("integrator.h_max_s", 0.25)
        .map_err(|e| e.to_string())?;
    for (k, v) in edits {
        d.set(k, *v).map_err(|e| e.to_string())?;
    }
    let p = d.validate().map_err(|e| e.to_string())?;
    let env = p.scenario.env.clone();
    let sim = Simulator::new(p.scenario)
        .map_err(|e| e.to_string())?
        .nominal();
    let tr = sim.run(true).map_err(|e| e.to_string())?;
    let mut f = Flight {
        summary: tr.summary.clone(),
        t: Vec::new(),
        altitude_m: Vec::new(),
        range_m: Vec::new(),
        accel_g: Vec::new(),
        ascent_max_q: (0.0, 0.0),
    };
    let apogee_t = tr.summary.flight.apogee.map_or(f64::INFINITY, |a| a.t_s);
    for s in tr.samples.iter().filter(|s| s.t_s <= apogee_t) {
        if s.dynamic_pressure_pa > f.ascent_max_q.0 {
            f.ascent_max_q = (s.dynamic_pressure_pa, s.t_s);
        }
    }
    let mut last: Option<(f64, Vector3<f64>, Vector3<f64>)> = None;
    for s in &tr.samples {
        let r = Vector3::new(s.x_m, s.y_m, s.z_m);
        let v = Vector3::new(s.vx_mps, s.vy_mps, s.vz_mps);
        f.t.push(s.t_s);
        f.altitude_m.push(env.altitude(&r));
        f.range_m.push(env.ground_range(&r).unwrap_or(s.x_m));
        if let Some((t0, r0, v0)) = last {
            let dt = s.t_s - t0;
            if dt > 1e-6 {
                let g = env.gravity_at(&(0.5 * (r + r0)));
                let a = (v - v0) / dt - g;
                f.accel_g.push((0.5 * (s.t_s + t0), a.norm() / G0));
            }
        }
        last = Some((s.t_s, r, v));
    }
    Ok(f)
}

/// Linear interpolation of y(x) on increasing x, `None` outside.
fn interp(x: f64, xs: &[f64], ys: &[f64]) -> Option<f64> {
    if xs.is_empty() || x < xs[0] || x > xs[xs.len() - 1] {
        return None;
    }
    let i = xs.partition_point(|&v| v <= x).clamp(1, xs.len() - 1);
    let w = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
    Some(ys[i - 1] + w * (ys[i] - ys[i - 1]))
}

struct Nasa(toml::Table);

impl Nasa {
    fn load() -> Res<Nasa> {
        let text = std::fs::read_to_string(NASA).map_err(|e| format!("{NASA}: {e}"))?;
        Ok(Nasa(
            toml::from_str(&text).map_err(|e| format!("{NASA}: {e}"))?,
        ))
    }
    fn pair(&self, table: &str, x: &str, y: &str) -> Res<Vec<(f64, f64)>> {
        let col = |k: &str| -> Res<Vec<f64>> {
            self.0
                .get(table)
                .and_then(|t| t.get(k))
                .and_then(|v| v.as_array())
                .ok_or_else(|| format!("{NASA}: no {table}.{k}"))?
                .iter()
                .map(|v| {
                    v.as_float()
                        .or_else(|| v.as_integer().map(|i| i as f64))
                        .ok_or_else(|| format!("{NASA}: {table}.{k} holds a non-number"))
                })
                .collect()
        };
        Ok(col(x)?.into_iter().zip(col(y)?).collect())
    }
}

fn pct(got: f64, want: f64) -> String {
    format!("{:+.1} %", 100.0 * (got - want) / want)
}

struct Out {
    md: String,
    files: Vec<(PathBuf, Vec<u8>)>,
}

impl Out {
    fn figure(&mut self, file: &str, caption: &str, c: &Chart) -> Res<()> {
        self.files.push((
            Path::new(OUT_DIR).join(file),
            svg(c).map_err(|e| e.to_string())?.into_bytes(),
        ));
        let _ = writeln!(self.md, "![{caption}](aerobee150a/{file})\n");
        Ok(())
    }
}

fn km(points: impl Iterator<Item = (f64, f64)>, sx: f64, sy: f64) -> Vec<(f64, f64)> {
    points.map(|(x, y)| (x * sx, y * sy)).collect()
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Res<()> {
    let nasa = Nasa::load()?;
    let ballistic = [("rocket.parachute.delay_s", 1e4)];
    let angles = [(88, P88), (80, P80), (70, P70)];
    let mut flights = Vec::new();
    for (deg, p) in angles {
        flights.push((deg, fly(p, &ballistic)?));
    }
    let recovery = fly(P88, &[])?;
    let mut out = Out {
        md: String::new(),
        files: Vec::new(),
    };
    let md = &mut out.md;
    let _ = writeln!(
        md,
        "# Radulescu 2016 — Aerobee 150A: computed vs NASA\n\n\
         Generated by `cargo run --release --example aerobee150a_study` from \
         `problems/aerobee150a_88deg.toml` and its 80° and 70° overlays (every reconstructed \
         number is commented there; docs/design.md §5.4). NASA's points are the appendix code's \
         `actual_*` vectors (`tests/data/aerobee150a_nasa.toml`). The flights are 6-DOF, two \
         stages, US 1976 air, inverse-square gravity over a spherical non-rotating earth, a rigid \
         43 m tower; NASA's are 2-DOF point-mass trajectories over a spherical non-rotating earth \
         in the 1959 ARDC atmosphere (seed §5). The NASA trajectories have no parachute, so the \
         comparisons fly without it (`--set rocket.parachute.delay_s=10000`); the recovery \
         flight is shown apart. Checked in `tests/aerobee150a.rs`.\n"
    );

    // Summary table.
    let (_, f88) = &flights[0];
    let s88 = &f88.summary;
    let ap = |s: &Summary| s.flight.apogee.map(|a| (a.t_s, a.altitude_m));
    let nasa_alt = nasa.pair("altitude_time_88deg", "time_s", "altitude_m")?;
    let (t_top, h_top) = nasa_alt
        .iter()
        .copied()
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let _ = writeln!(md, "## Apogee, range and times\n");
    let _ = writeln!(
        md,
        "| quantity | computed | NASA / seed | difference |\n|---|---|---|---|"
    );
    let (ta, ha) = ap(s88).ok_or("88°: no apogee")?;
    let _ = writeln!(
        md,
        "| 88°: apogee altitude (km) | {:.2} | {:.2} (actual_alt) | {} |",
        ha / 1e3,
        h_top / 1e3,
        pct(ha, h_top)
    );
    let _ = writeln!(
        md,
        "| 88°: apogee time (s) | {:.1} | {:.1} (actual_alt_time) | {} |",
        ta,
        t_top,
        pct(ta, t_top)
    );
    for (deg, f) in &flights {
        let pts = nasa.pair(&format!("altitude_range_{deg}deg"), "range_m", "altitude_m")?;
        let top = pts
            .iter()
            .copied()
            .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        let (_, h) = ap(&f.summary).ok_or("no apogee")?;
        let last = pts.last().copied().unwrap_or((0.0, 0.0));
        let range = f.summary.ground_range_m.unwrap_or(0.0);
        let _ = writeln!(
            md,
            "| {deg}°: apogee altitude (km) | {:.2} | {:.2} (actual_alt_{deg}d) | {} |",
            h / 1e3,
            top.1 / 1e3,
            pct(h, top.1)
        );
        let _ = writeln!(
            md,
            "| {deg}°: range at impact (km) | {:.2} | {:.2} (actual_range_{deg}d, last) | {} |",
            range / 1e3,
            last.0 / 1e3,
            pct(range, last.0)
        );
    }
    let impact88 = s88.impact.as_ref().map(|i| i.t_s).unwrap_or(f64::NAN);
    let (nasa_t_end, _) = nasa_alt.last().copied().unwrap_or((0.0, 0.0));
    let _ = writeln!(
        md,
        "| 88°: time at impact, no parachute (s) | {impact88:.1} | {nasa_t_end:.1} at 1.09 km (actual_alt_time, last) | |"
    );
    let _ = writeln!(
        md,
        "| 88°: burnout (s, km, m/s) | {:.2}, {:.2}, {:.0} | 51.5 s powered duration (Table 1) | |",
        s88.burnout.t_s,
        recovery_altitude(f88, s88.burnout.t_s) / 1e3,
        s88.burnout.speed_mps
    );
    let _ = writeln!(
        md,
        "| 88°: largest dynamic pressure on the way up (kPa at s) | {:.2} at {:.1} | 81.764 at 22 (§9 design point) | {} |",
        f88.ascent_max_q.0 / 1e3,
        f88.ascent_max_q.1,
        pct(f88.ascent_max_q.0, 81_764.0)
    );
    let peak_acc = f88
        .accel_g
        .iter()
        .copied()
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let _ = writeln!(
        md,
        "| 88°: largest acceleration (g at s) | {:.2} at {:.1} | 11 (Table 1, \"Max Acceleration\") | {} |",
        peak_acc.1,
        peak_acc.0,
        pct(peak_acc.1, 11.0)
    );
    let rec_end = recovery.summary.end.t_s;
    let _ = writeln!(
        md,
        "| 88°, with the parachute: opens / lands (s) | {:.1} / {:.1} | (Fig. 31's recovery tail, no number) | |\n",
        recovery.summary.parachute_open_s.unwrap_or(f64::NAN),
        rec_end
    );

    // Altitude vs range, point by point.
    let _ = writeln!(
        md,
        "## Altitude at NASA's ranges\n\nEach NASA point's altitude against the computed altitude at the same ground range (\"—\": past the computed impact; no difference is given below 5 % of the apogee, where NASA's digitised points carry the plot's origin offset — its first points sit at 0.58–1.76 km of range with almost no altitude, which no launch at 70–88° reaches). The descending branch is where the angles part: at 88° the range of the whole flight is set by a turn of a few degrees during the burn (the computed flight-path angle at burnout is {:.2}°; a vacuum arc from there reaches NASA's 68.5 km if it is about 0.9° lower), so a range 11 % short puts the descending branch kilometres away in altitude at the same range.\n",
        s88.burnout.gamma_rad.to_degrees().abs()
    );
    for (deg, f) in &flights {
        let pts = nasa.pair(&format!("altitude_range_{deg}deg"), "range_m", "altitude_m")?;
        let top_alt = pts.iter().map(|p| p.1).fold(0.0, f64::max);
        let _ = writeln!(
            md,
            "**{deg}°**\n\n| range (km) | NASA altitude (km) | computed (km) | difference |\n|---|---|---|---|"
        );
        for (r, h) in pts {
            match interp(r, &f.range_m, &f.altitude_m) {
                Some(got) if h > 0.05 * top_alt => {
                    let _ = writeln!(
                        md,
                        "| {:.2} | {:.2} | {:.2} | {} |",
                        r / 1e3,
                        h / 1e3,
                        got / 1e3,
                        pct(got, h)
                    );
                }
                Some(got) => {
                    let _ = writeln!(
                        md,
                        "| {:.2} | {:.2} | {:.2} | |",
                        r / 1e3,
                        h / 1e3,
                        got / 1e3
                    );
                }
                None => {
                    let _ = writeln!(md, "| {:.2} | {:.2} | — | |", r / 1e3, h / 1e3);
                }
            }
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(
        md,
        "**88°, altitude against time**\n\n| time (s) | NASA altitude (km) | computed (km) | difference |\n|---|---|---|---|"
    );
    for (t, h) in &nasa_alt {
        if let Some(got) = interp(*t, &f88.t, &f88.altitude_m) {
            if *h > 0.05 * h_top {
                let _ = writeln!(
                    md,
                    "| {t:.1} | {:.2} | {:.2} | {} |",
                    h / 1e3,
                    got / 1e3,
                    pct(got, *h)
                );
            }
        }
    }
    let _ = writeln!(md);

    // What the reconstructions move.
    let _ = writeln!(
        md,
        "## What the reconstructions move\n\nThe seed's digitised booster curve delivers {:.1} kN·s, where Table 1's 18 600 lbf for 2.5 s and its 178 s specific impulse on 118.8 kg both give 207 kN·s; its sustainer curve delivers {:.1} kN·s at sea level against Table 1's 928.3 kN·s. The problem flies the curves as the seed's code does; these rows fly the alternatives (apogee km / range at impact km, difference from NASA's):\n\n| variant | 88° | 80° | 70° |\n|---|---|---|---|",
        booster_impulse(P88, 0)? / 1e3,
        booster_impulse(P88, 1)? / 1e3
    );
    let variants: [(&str, Vec<(&str, f64)>); 4] = [
        ("as bundled (the seed's curves)", vec![]),
        (
            "booster at Table 1's 206.8 kN·s (×0.8769)",
            vec![("rocket.stages[0].thrust.scale", 0.8769)],
        ),
        (
            "both motors at Table 1's impulses (×0.8769, ×0.9625)",
            vec![
                ("rocket.stages[0].thrust.scale", 0.8769),
                ("rocket.stages[1].thrust.scale", 0.9625),
            ],
        ),
        (
            "a 10 m tower instead of 43 m",
            vec![("rail.guidance_length_m", 10.0)],
        ),
    ];
    for (name, edits) in variants {
        let mut row = format!("| {name} |");
        for (deg, p) in angles {
            let mut e = edits.clone();
            e.push(("rocket.parachute.delay_s", 1e4));
            let f = fly(p, &e)?;
            let pts = nasa.pair(&format!("altitude_range_{deg}deg"), "range_m", "altitude_m")?;
            let top = pts.iter().map(|p| p.1).fold(0.0, f64::max);
            let last = pts.last().map_or(0.0, |p| p.0);
            let (_, h) = ap(&f.summary).ok_or("no apogee")?;
            let range = f.summary.ground_range_m.unwrap_or(0.0);
            let _ = write!(
                row,
                " {:.1} ({}) / {:.1} ({}) |",
                h / 1e3,
                pct(h, top),
                range / 1e3,
                pct(range, last)
            );
        }
        let _ = writeln!(md, "{row}");
    }
    let _ = writeln!(md);

    // Figures.
    let mut c = Chart {
        title: "Aerobee 150A: altitude vs range".into(),
        x_label: "ground range (km)".into(),
        y_label: "altitude (km)".into(),
        pair_markers: true,
        ..Chart::default()
    };
    for (deg, f) in &flights {
        c.series.push(Series {
            name: format!("{deg}°, computed"),
            points: km(
                f.range_m.iter().copied().zip(f.altitude_m.iter().copied()),
                1e-3,
                1e-3,
            ),
        });
        c.markers.push(Series {
            name: format!("{deg}°, NASA"),
            points: km(
                nasa.pair(&format!("altitude_range_{deg}deg"), "range_m", "altitude_m")?
                    .into_iter(),
                1e-3,
                1e-3,
            ),
        });
    }
    out.figure(
        "altitude_range.svg",
        "Altitude vs range at 88°, 80° and 70°, NASA's points as markers",
        &c,
    )?;
    let c = Chart {
        title: "Aerobee 150A at 88°: altitude vs time".into(),
        x_label: "time (s)".into(),
        y_label: "altitude (km)".into(),
        series: vec![
            Series {
                name: "computed, no parachute".into(),
                points: km(
                    f88.t.iter().copied().zip(f88.altitude_m.iter().copied()),
                    1.0,
                    1e-3,
                ),
            },
            Series {
                name: "computed, parachute at apogee".into(),
                points: km(
                    recovery
                        .t
                        .iter()
                        .copied()
                        .zip(recovery.altitude_m.iter().copied()),
                    1.0,
                    1e-3,
                ),
            },
        ],
        markers: vec![Series {
            name: "NASA".into(),
            points: km(nasa_alt.iter().copied(), 1.0, 1e-3),
        }],
        pair_markers: true,
        ..Chart::default()
    };
    out.figure(
        "altitude_time.svg",
        "Altitude vs time at 88°, with and without the recovery parachute",
        &c,
    )?;
    // Acceleration for the three payloads.
    let mut c = Chart {
        title: "Aerobee 150A at 88°: acceleration during the burn".into(),
        x_label: "time (s)".into(),
        y_label: "specific force (g)".into(),
        pair_markers: true,
        ..Chart::default()
    };
    let mut acc_rows = Vec::new();
    for lb in [100.0, 200.0, 300.0] {
        let dm = (lb - 200.0) * LB;
        let f = if lb == 200.0 {
            fly(P88, &ballistic)?
        } else {
            fly(
                P88,
                &[
                    ("rocket.parachute.delay_s", 1e4),
                    ("rocket.mass_ignition_kg", 980.37 + dm),
                    ("rocket.mass_burnout_kg", 230.0 + dm),
                ],
            )?
        };
        let pts = nasa.pair(
            &format!("acceleration_{lb:.0}lb"),
            "time_s",
            "acceleration_g",
        )?;
        let burn: Vec<(f64, f64)> = f.accel_g.iter().copied().filter(|p| p.0 <= 55.0).collect();
        let (ts, gs): (Vec<f64>, Vec<f64>) = burn.iter().copied().unzip();
        let end_pt = pts.last().copied().unwrap_or((0.0, 0.0));
        let got_end = interp(end_pt.0, &ts, &gs).unwrap_or(f64::NAN);
        acc_rows.push((lb, end_pt, got_end));
        c.series.push(Series {
            name: format!("{lb:.0} lb, computed"),
            points: burn,
        });
        c.markers.push(Series {
            name: format!("{lb:.0} lb, NASA"),
            points: pts,
        });
    }
    out.figure(
        "acceleration.svg",
        "Acceleration (specific force) vs time for the 100, 200 and 300 lb payloads, NASA's points as markers",
        &c,
    )?;
    let md = &mut out.md;
    let _ = writeln!(
        md,
        "Acceleration at NASA's last point of the burn (the payload changes the ignition and burnout masses only; the mass-property tables are the nominal payload's):\n\n| payload | time (s) | NASA (g) | computed (g) | difference |\n|---|---|---|---|---|"
    );
    for (lb, (t, want), got) in acc_rows {
        let _ = writeln!(
            md,
            "| {lb:.0} lb | {t:.1} | {want:.2} | {got:.2} | {} |",
            pct(got, want)
        );
    }
    let _ = writeln!(md);

    // Controller.
    let r_e = 6_378_137.0;
    let h = 8446.0;
    let point = PitchPoint {
        z_alpha_n_per_rad: -3195.31,
        m_alpha_nm_per_rad: 10028.87,
        m_q_nms_per_rad: -42.92,
        mass_kg: 520.38,
        speed_mps: 573.0,
        gravity_mps2: G0 * (r_e / (r_e + h)) * (r_e / (r_e + h)),
        theta_rad: 86.35f64.to_radians(),
        thrust_n: 21584.51,
        gimbal_arm_m: 3.01,
        inertia_pitch_kgm2: 1849.74,
    };
    let l = point
        .lqr([0.01, 0.1, 0.1], 1.0)
        .map_err(|e| e.to_string())?;
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut open: Vec<f64> = point.open_loop_poles().iter().map(|p| p.re).collect();
    open.sort_by(f64::total_cmp);
    let mut closed: Vec<f64> = l.poles.iter().map(|p| p.re).collect();
    closed.sort_by(f64::total_cmp);
    let _ = writeln!(
        md,
        "## Pitch controller at the design point (§9)\n\nThe seed's max-q design point (q̄ 81 764 Pa at 22 s, 573 m/s, 520.38 kg, Z_α −3195.31 N/rad, M_α 10 028.87 N·m/rad, M_q −42.92 N·m·s/rad, ε 3.01 m), Q = diag(0.01, 0.1, 0.1), R = 1; the Riccati equation by the matrix sign function (docs/design.md §5.3).\n\n| | computed | seed 002 |\n|---|---|---|\n| open-loop poles (1/s) | {} | −2.35, 0.017, 2.30 |\n| K | {} | 0.1644, 0.3551, 0.3592 |\n| closed-loop poles (1/s) | {} | −11.5458, −1.1141, −0.0208 |\n",
        fmt(&open),
        fmt(&[l.k[(0, 0)], l.k[(0, 1)], l.k[(0, 2)]]),
        fmt(&closed)
    );
    let k = [l.k[(0, 0)], l.k[(0, 1)], l.k[(0, 2)]];
    let tau = 1.0 / 21.75;
    let db = |g: Option<f64>| {
        g.map_or("none".to_string(), |g| {
            format!("{:+.1} dB", 20.0 * g.log10())
        })
    };
    let (lo, hi) = point.gain_margins(&k, tau);
    let (lo0, hi0) = point.gain_margins(&k, 1e-4);
    let pm = |t: f64| {
        point
            .phase_margin(&k, t)
            .map_or("no crossover".to_string(), |(pm, w)| {
                format!("{pm:.1}° at {w:.2} rad/s")
            })
    };
    let step = point.step_response(&k, tau, 0.001, 300.0);
    let m = step_metrics(&step);
    let _ = writeln!(
        md,
        "Margins and step response of the regulated loop, the servo's pole at the seed's 21.75 1/s (τ = 46 ms; an ideal servo beside it):\n\n| | with the servo | ideal servo |\n|---|---|---|\n| gain margins (down, up) | {}, {} | {}, {} |\n| phase margin | {} | {} |\n\nStep of the pitch reference: θ rises 10→90 % of its final {:.4} in {:.3} s, overshoots by {:.1} %, and stays within 2 % after {:.2} s (the slow closed-loop pole, −0.021 1/s, is the flight-path mode the weights leave almost free: Q weighs θ at 0.1).\n",
        db(lo),
        db(hi),
        db(lo0),
        db(hi0),
        pm(tau),
        pm(1e-4),
        m.0,
        m.1,
        m.2,
        m.3
    );
    out.figure(
        "step_response.svg",
        "Step response of the pitch loop at the seed's design point, with the servo",
        &Chart {
            title: "Pitch loop at max q: unit step of the pitch reference".into(),
            x_label: "time (s)".into(),
            y_label: "θ (per unit step)".into(),
            series: vec![Series {
                name: "θ".into(),
                points: step
                    .iter()
                    .copied()
                    .step_by(50)
                    .filter(|p| p.0 <= 60.0)
                    .collect(),
            }],
            ..Chart::default()
        },
    )?;
    controller_in_the_loop(&mut out)?;
    montecarlo(&mut out)?;
    let dir = Path::new(OUT_DIR);
    let created = atomic::create_dirs(dir).map_err(|e| e.to_string())?;
    out.files
        .push((PathBuf::from("reports/aerobee150a.md"), out.md.into_bytes()));
    if let Err(e) = atomic::write_set(&out.files) {
        atomic::remove_created(&created);
        return Err(e.to_string());
    }
    println!(
        "wrote reports/aerobee150a.md and {} figures in {OUT_DIR}/",
        out.files.len() - 1
    );
    Ok(())
}

/// (final value, 10–90 % rise time, overshoot %, 2 % settling time) of a step response.
fn step_metrics(r: &[(f64, f64)]) -> (f64, f64, f64, f64) {
    let fin = r.last().map_or(0.0, |p| p.1);
    let when = |f: f64| r.iter().find(|p| p.1 >= f * fin).map_or(f64::NAN, |p| p.0);
    let peak = r.iter().map(|p| p.1).fold(f64::MIN, f64::max);
    let settle = r
        .iter()
        .rev()
        .find(|p| (p.1 - fin).abs() > 0.02 * fin.abs())
        .map_or(0.0, |p| p.0);
    (
        fin,
        when(0.9) - when(0.1),
        100.0 * (peak - fin) / fin,
        settle,
    )
}

/// This program's law along the nominal 88° flight, and what it does to a misaligned rocket.
fn controller_in_the_loop(out: &mut Out) -> Res<()> {
    let load = |edits: &[(&str, f64)], path: &str| -> Res<Simulator> {
        let mut d = ProblemDoc::load(Path::new(path)).map_err(|e| e.to_string())?;
        for (k, v) in edits {
            d.set(k, *v).map_err(|e| e.to_string())?;
        }
        Simulator::new(d.validate().map_err(|e| e.to_string())?.scenario).map_err(|e| e.to_string())
    };
    let sim = load(&[], TVC)?;
    let law = sim.tvc_law().ok_or("no law")?;
    let md = &mut out.md;
    let _ = writeln!(
        md,
        "## The controller in the loop (`problems/aerobee150a_tvc.toml`)\n\nThis program's plant along its own nominal 88° flight (`sim::tvc`): Z_α = −q̄ S C_Nα from the problem's aerodynamics, M_α = (x_cp − x_cg) Z_α — negative, the finned rocket is statically stable, where the seed's M_α uses the CP station from the nose and comes out positive (unstable) — and the same weights. Every fifth design point of the schedule (one a second, 5–50 s):\n\n| t (s) | q̄ (kPa) | U (m/s) | Z_α (N/rad) | M_α (N·m/rad) | K | closed-loop poles (1/s) |\n|---|---|---|---|---|---|---|"
    );
    for d in law.design.iter().step_by(5) {
        let p = &d.plant;
        let poles: Vec<String> = d
            .poles
            .iter()
            .map(|(re, im)| {
                if im.abs() > 1e-9 {
                    format!("{re:.3}{im:+.3}i")
                } else {
                    format!("{re:.3}")
                }
            })
            .collect();
        let _ = writeln!(
            md,
            "| {:.0} | {:.1} | {:.0} | {:.0} | {:.0} | {:.4}, {:.4}, {:.4} | {} |",
            d.t_s,
            d.dynamic_pressure_pa / 1e3,
            p.speed_mps,
            p.z_alpha_n_per_rad,
            p.m_alpha_nm_per_rad,
            d.gain[0],
            d.gain[1],
            d.gain[2],
            poles.join(", ")
        );
    }
    let nominal = load(&[], P88)?
        .run(false)
        .map_err(|e| e.to_string())?
        .summary;
    let bent = [
        ("imperfections.thrust_misalignment_y_rad", 0.001),
        ("imperfections.thrust_misalignment_z_rad", 0.001),
    ];
    let free = load(&bent, P88)?
        .run(false)
        .map_err(|e| e.to_string())?
        .summary;
    let held = load(&bent, TVC)?
        .run(false)
        .map_err(|e| e.to_string())?
        .summary;
    let held_nominal = sim.run(false).map_err(|e| e.to_string())?.summary;
    let miss = |s: &Summary| (s.end.x_m - nominal.end.x_m).hypot(s.end.y_m - nominal.end.y_m);
    let _ = writeln!(
        md,
        "\nWith 1 mrad of thrust misalignment in both planes the uncontrolled rocket lands {:.1} km from the nominal impact point, the controlled one {:.2} km (apogee {:.1} and {:.1} km against {:.1} km); without imperfections the regulator moves the impact by {:.1} m (it trims the nominal flight's small angle of attack).\n",
        miss(&free) / 1e3,
        miss(&held) / 1e3,
        free.flight.apogee.map_or(f64::NAN, |a| a.altitude_m) / 1e3,
        held.flight.apogee.map_or(f64::NAN, |a| a.altitude_m) / 1e3,
        nominal.flight.apogee.map_or(f64::NAN, |a| a.altitude_m) / 1e3,
        miss(&held_nominal)
    );
    Ok(())
}

/// One Monte Carlo's burnout flight-path angle, heading and speed, sample by sample.
struct McSide {
    gamma_deg: Vec<f64>,
    heading_deg: Vec<f64>,
    speed: Vec<f64>,
}

fn mc_side(path: &str) -> Res<McSide> {
    let doc = ProblemDoc::load(Path::new(path)).map_err(|e| e.to_string())?;
    let mc = MonteCarlo::new(&doc).map_err(|e| e.to_string())?;
    let n = mc.spec().samples;
    let mut side = McSide {
        gamma_deg: Vec::new(),
        heading_deg: Vec::new(),
        speed: Vec::new(),
    };
    for i in 0..n {
        let draw = mc.draw(i);
        let s = mc
            .simulator(&draw)
            .and_then(|s| s.run(false).map_err(Into::into))
            .map_err(|e| format!("{path}: sample {i}: {e}"))?
            .summary;
        side.gamma_deg.push(s.burnout.gamma_rad.to_degrees());
        side.heading_deg.push(s.burnout.psi_w_rad.to_degrees());
        side.speed.push(s.burnout.speed_mps);
    }
    Ok(side)
}

fn sigma(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn montecarlo(out: &mut Out) -> Res<()> {
    let free = mc_side(MC)?;
    let held = mc_side(MC_TVC)?;
    let n = free.speed.len();
    let md = &mut out.md;
    let _ = writeln!(
        md,
        "## Dispersion at 85°, with and without the controller\n\nTable 1 quotes the vehicle's dispersion at 85°: pitch and yaw flight-path angle ±2°, velocity ±1 %. `problems/aerobee150a_85deg_montecarlo.toml` reads them as 3σ bounds at burnout and draws laying errors in elevation and azimuth and the lot's total impulse to give them; `…_tvc.toml` is the same rocket with the regulator. Both land with the parachute (opened at apogee).\n\n| | seed, Table 1 | without control (3σ) | with control (3σ) |\n|---|---|---|---|\n| burnout flight-path angle (°) | ±2 | ±{:.2} | ±{:.2} |\n| burnout heading (°) | ±2 | ±{:.2} | ±{:.2} |\n| burnout speed (%) | ±1 | ±{:.2} | ±{:.2} |\n",
        3.0 * sigma(&free.gamma_deg),
        3.0 * sigma(&held.gamma_deg),
        3.0 * sigma(&free.heading_deg),
        3.0 * sigma(&held.heading_deg),
        300.0 * sigma(&free.speed) / mean(&free.speed),
        300.0 * sigma(&held.speed) / mean(&held.speed),
    );
    // The impact pattern: one run of the controlled problem against its variant without the
    // controller, the same draws on both (what `launchopt montecarlo ... --versus` does).
    let doc = ProblemDoc::load(Path::new(MC_TVC)).map_err(|e| e.to_string())?;
    let mut off = doc.clone();
    off.set_toml("rocket.tvc.enabled", toml::Value::Boolean(false))
        .map_err(|e| e.to_string())?;
    let mc = MonteCarlo::versus(&doc, &off, vec![VERSUS.to_string()]).map_err(|e| e.to_string())?;
    let records = mc.run(0..n, &std::sync::atomic::AtomicBool::new(false), &|| {});
    let result = MonteCarloResult::of(mc.identity(n, Bootstrap::default()), &records, false);
    if result.samples_flown != n {
        return Err(format!(
            "{} of {n} samples failed",
            n - result.samples_flown
        ));
    }
    let (c, v) = (&result.compliant, &result.rigid);
    let km = |i: &Interval| {
        format!(
            "{:.3} [{:.3}, {:.3}]",
            i.value / 1e3,
            i.low / 1e3,
            i.high / 1e3
        )
    };
    let ratio = |i: &Option<Interval>| {
        i.map_or("—".to_string(), |i| {
            format!("{:.3} [{:.3}, {:.3}]", i.value, i.low, i.high)
        })
    };
    let _ = writeln!(
        md,
        "Impact, from one run that flies each of the {n} draws with and without the controller (common random numbers): `launchopt montecarlo {MC_TVC} --versus {VERSUS}`. Range is along the launch azimuth in the tangent plane, cross range across it; 95 % bootstrap intervals, the ratio's paired:\n\n| | without control | with control | with / without |\n|---|---|---|---|\n| mean range (km) | {:.2} | {:.2} | |\n| σ range (km) | {} | {} | {} |\n| σ cross range (km) | {} | {} | {} |\n| CEP about the mean point (km) | {} | {} | {} |\n| CEP about the aim (km) | {} | {} | {} |\n\nThe regulator pulls the laying errors' attitude back to the nominal flight's from 5 s on, so most of the flight-path error never builds up; what is left in range is mostly the impulse's, which attitude control cannot take out. The burnout figures come from each sample's burnout state, computed here (`examples/aerobee150a_study.rs`, `mc_side`).\n",
        v.stats.mpi_m[0] / 1e3,
        c.stats.mpi_m[0] / 1e3,
        km(&v.intervals.sigma_range),
        km(&c.intervals.sigma_range),
        ratio(&result.ratio.sigma_range),
        km(&v.intervals.sigma_deflection),
        km(&c.intervals.sigma_deflection),
        ratio(&result.ratio.sigma_deflection),
        km(&v.intervals.cep),
        km(&c.intervals.cep),
        ratio(&result.ratio.cep),
        km(&v.intervals.cep_aim),
        km(&c.intervals.cep_aim),
        ratio(&result.ratio.cep_aim),
    );
    // The pattern on equal axes, each side about its own nominal point, with its ellipses and
    // CEP circle: the Monte Carlo report's own scatter.
    let file = "dispersion_85deg.svg";
    out.files.push((
        Path::new(OUT_DIR).join(file),
        scatter_svg(&result, &records)
            .map_err(|e| e.to_string())?
            .into_bytes(),
    ));
    let _ = writeln!(
        out.md,
        "![Impact points at 85° with the thrust-vector controller (base) and without it (variant), the same draws, equal scales](aerobee150a/{file})\n"
    );
    Ok(())
}

/// The table impulse of stage `i` of the problem at `path`, N·s.
fn booster_impulse(path: &str, i: usize) -> Res<f64> {
    let p = ProblemDoc::load(Path::new(path))
        .and_then(|d| d.validate())
        .map_err(|e| e.to_string())?;
    p.scenario
        .rocket
        .staging
        .as_ref()
        .and_then(|s| s.stages.get(i))
        .map(|s| s.thrust.total_impulse())
        .ok_or_else(|| format!("{path}: no stage {i}"))
}

fn recovery_altitude(f: &Flight, t: f64) -> f64 {
    interp(t, &f.t, &f.altitude_m).unwrap_or(f64::NAN)
}
