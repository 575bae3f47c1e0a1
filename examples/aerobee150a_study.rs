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

use launchopt::model::pitch_control::PitchPoint;
use launchopt::problem::ProblemDoc;
use launchopt::report::atomic;
use launchopt::report::plot::{svg, Chart, Series};
use launchopt::sim::Simulator;
use launchopt::sim::Summary;
use nalgebra::Vector3;

const P88: &str = "problems/aerobee150a_88deg.toml";
const P80: &str = "problems/aerobee150a_80deg.toml";
const P70: &str = "problems/aerobee150a_70deg.toml";
const NASA: &str = "tests/data/aerobee150a_nasa.toml";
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
        "## Altitude at NASA's ranges\n\nEach NASA point's altitude against the computed altitude at the same ground range (\"—\": past the computed impact). The descending branch is where the angles part: at 88° the range of the whole flight is set by a turn of a few degrees during the burn (the computed flight-path angle at burnout is {:.2}°; a vacuum arc from there reaches NASA's 68.5 km if it is about 0.9° lower), so a range 11 % short puts the descending branch kilometres away in altitude at the same range.\n",
        s88.burnout.gamma_rad.to_degrees().abs()
    );
    for (deg, f) in &flights {
        let pts = nasa.pair(&format!("altitude_range_{deg}deg"), "range_m", "altitude_m")?;
        let _ = writeln!(
            md,
            "**{deg}°**\n\n| range (km) | NASA altitude (km) | computed (km) | difference |\n|---|---|---|---|"
        );
        for (r, h) in pts {
            match interp(r, &f.range_m, &f.altitude_m) {
                Some(got) if h > 1_000.0 => {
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
            if *h > 1_000.0 {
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
