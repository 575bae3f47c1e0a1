//! Christensen & Richardson 1977 (TL-77-3) reproduction study: the multiple rocket launcher.
//!
//! `cargo run --release --example mrl1977_study` writes `reports/mrl1977.md` and its SVG figures
//! in `reports/mrl1977/`. Every computed number in the report is computed here; only the
//! published values of Tables C-1…C-15 they are compared with are typed in (non-tip-off rows,
//! as θ, ψ in mil and θ̇, ψ̇ in mil/s; 1 mil = 1 mrad here).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use launchopt::analysis::pattern::{fire, FiringReport as SalvoReport};
use launchopt::problem::ProblemDoc;
use launchopt::report::atomic;
use launchopt::report::plot::{svg, Chart, Series};
use launchopt::sim::Simulator;
use rayon::prelude::*;

const P6: &str = "problems/mrl1977_6in.toml";
const P8: &str = "problems/mrl1977_8p5in.toml";
const OUT_DIR: &str = "reports/mrl1977";
const FT: f64 = 0.3048;

type Res<T> = Result<T, String>;

/// Published non-tip-off row: (θ, ψ, θ̇, ψ̇).
type Pub = [f64; 4];

/// One of Tables C-1…C-15 (non-tip-off rows): which problem, which key is varied, the edits
/// common to every row, and the published values by row.
struct Table {
    id: &'static str,
    title: &'static str,
    problem: &'static str,
    x_label: &'static str,
    /// Problem edits common to every row.
    common: Vec<(&'static str, f64)>,
    /// Row value and published values; `edits(x)` gives the row's own edits.
    rows: Vec<(f64, Pub)>,
    edits: fn(f64) -> Vec<(&'static str, f64)>,
}

fn one(key: &'static str) -> impl Fn(f64) -> Vec<(&'static str, f64)> {
    move |x| vec![(key, x)]
}

fn tables() -> Vec<Table> {
    vec![
        Table {
            id: "C-1",
            title: "6-in., spin rate at launch",
            problem: P6,
            x_label: "spin rate at launch (rps)",
            common: vec![],
            rows: vec![
                (0.0, [5.2, 3.6, 244.0, 200.0]),
                (3.0, [4.0, 3.7, 180.0, 240.0]),
                (6.0, [4.5, 3.3, 214.0, 210.0]),
                (9.0, [4.6, 3.6, 222.0, 180.0]),
                (12.0, [3.4, 3.7, 142.0, 200.0]),
                (15.0, [4.0, 3.5, 164.0, 120.0]),
            ],
            edits: |x| one("rail.spin_at_eog_hz")(x),
        },
        Table {
            id: "C-1 tip-off",
            title: "6-in., spin rate at launch, tip-off launch (geometry reconstructed: problems/mrl1977_6in_tipoff.toml)",
            problem: "problems/mrl1977_6in_tipoff.toml",
            x_label: "spin rate at launch (rps)",
            common: vec![],
            rows: vec![
                (0.0, [2.1, 2.7, 90.0, 140.0]),
                (3.0, [2.1, 2.9, 76.0, 154.0]),
                (6.0, [1.7, 3.9, 102.0, 160.0]),
                (9.0, [4.2, 4.0, 226.0, 228.0]),
                (12.0, [5.4, 9.2, 174.0, 540.0]),
                (15.0, [4.9, 10.0, 436.0, 380.0]),
            ],
            edits: |x| one("rail.spin_at_eog_hz")(x),
        },
        Table {
            id: "C-2",
            title: "6-in., vehicle pitch frequency about the pivot",
            problem: P6,
            x_label: "vehicle pitch frequency f_nB (Hz)",
            common: vec![],
            rows: vec![
                (1.0, [13.6, 3.36, 230.0, 185.0]),
                (2.0, [6.8, 3.48, 187.0, 132.0]),
                (2.75, [4.6, 3.6, 222.0, 180.0]),
                (3.5, [4.63, 3.54, 217.0, 180.0]),
                (5.0, [4.6, 3.5, 222.0, 183.0]),
            ],
            edits: |x| one("launcher.vehicle_pitch_frequency_hz")(x),
        },
        Table {
            id: "C-3",
            title: "6-in., system yaw natural frequency",
            problem: P6,
            x_label: "system yaw frequency f_ny (Hz)",
            common: vec![],
            rows: vec![
                (1.0, [4.6, 11.0, 234.0, 330.0]),
                (2.0, [4.6, 5.3, 228.0, 205.0]),
                (3.0, [4.6, 4.1, 232.0, 191.0]),
                (4.0, [4.6, 3.7, 230.0, 181.0]),
                (5.0, [4.6, 4.0, 240.0, 180.0]),
                (6.0, [4.6, 3.7, 241.0, 178.0]),
            ],
            edits: |x| one("launcher.yaw_frequency_hz")(x),
        },
        Table {
            id: "C-4",
            title: "6-in., launcher (pod) pitch natural frequency, loaded",
            problem: P6,
            x_label: "pod pitch frequency f_nL loaded (Hz)",
            common: vec![],
            rows: vec![
                (1.5, [7.6, 3.6, 275.0, 184.0]),
                (2.5, [5.9, 3.6, 245.0, 185.0]),
                (3.7, [5.2, 3.6, 242.0, 180.0]),
                (5.0, [5.0, 3.6, 242.0, 180.0]),
            ],
            edits: |x| one("launcher.pod_frequency_loaded_hz")(x),
        },
        Table {
            id: "C-5",
            title: "6-in., mass offset and thrust misalignment (r₁ and r₂ scaled together)",
            problem: P6,
            x_label: "r₁ and r₂, % of nominal",
            common: vec![],
            rows: vec![
                (0.0, [1.4, 0.77, 75.0, 15.0]),
                (30.0, [2.3, 1.63, 72.0, 64.0]),
                (60.0, [3.5, 2.3, 138.0, 114.0]),
                (80.0, [4.3, 3.0, 176.0, 152.0]),
                (100.0, [4.9, 3.3, 207.0, 150.0]),
            ],
            edits: |x| {
                vec![
                    (
                        "salvo.imperfections.mass_offset_max_m",
                        0.0027432 * x / 100.0,
                    ),
                    ("salvo.imperfections.thrust_offset_m", 0.003048 * x / 100.0),
                ]
            },
        },
        Table {
            id: "C-6",
            title: "6-in., firing interval",
            problem: P6,
            x_label: "firing interval (s)",
            common: vec![],
            rows: vec![
                (0.3, [6.0, 4.20, 227.0, 180.0]),
                (0.5, [5.2, 3.50, 220.0, 180.0]),
                (0.7, [4.8, 2.96, 230.0, 180.0]),
                (1.0, [5.2, 2.87, 229.0, 180.0]),
                (1.5, [7.7, 2.90, 230.0, 180.0]),
                (2.0, [4.5, 2.84, 220.0, 180.0]),
                (2.5, [6.0, 2.85, 221.0, 180.0]),
                (3.0, [6.3, 2.82, 225.0, 180.0]),
            ],
            edits: |x| one("salvo.firing_interval_s")(x),
        },
        Table {
            id: "C-7",
            title: "8.5-in., spin rate at launch",
            problem: P8,
            x_label: "spin rate at launch (rps)",
            common: vec![],
            rows: vec![
                (0.0, [6.2, 3.7, 262.0, 202.0]),
                (3.0, [5.1, 5.0, 195.0, 251.0]),
                (6.0, [6.7, 9.8, 227.0, 228.0]),
                (9.0, [7.7, 3.5, 228.0, 181.0]),
                (12.0, [5.2, 4.3, 153.0, 193.0]),
                (15.0, [5.4, 2.8, 170.0, 87.0]),
            ],
            edits: |x| one("rail.spin_at_eog_hz")(x),
        },
        Table {
            id: "C-7 tip-off",
            title: "8.5-in., spin rate at launch, tip-off launch (geometry reconstructed: problems/mrl1977_8p5in_tipoff.toml)",
            problem: "problems/mrl1977_8p5in_tipoff.toml",
            x_label: "spin rate at launch (rps)",
            common: vec![],
            rows: vec![
                (0.0, [3.4, 1.18, 72.0, 46.0]),
                (3.0, [3.8, 1.60, 87.0, 80.0]),
                (6.0, [4.1, 4.9, 92.0, 131.0]),
                (9.0, [5.4, 2.45, 154.0, 148.0]),
                (12.0, [4.5, 7.2, 105.0, 333.0]),
                (15.0, [7.0, 8.1, 304.0, 188.0]),
            ],
            edits: |x| one("rail.spin_at_eog_hz")(x),
        },
        Table {
            id: "C-8",
            title: "8.5-in., vehicle pitch frequency about the pivot",
            problem: P8,
            x_label: "vehicle pitch frequency f_nB (Hz)",
            common: vec![],
            // The ψ̇ column is printed "18" in the OCR for every row; 181 (the nominal value of
            // C-7, C-9) is a reconstruction, flagged in the report.
            rows: vec![
                (1.0, [25.5, 3.5, 370.0, 181.0]),
                (2.0, [5.8, 3.5, 195.0, 181.0]),
                (2.75, [6.7, 3.5, 205.0, 181.0]),
                (3.5, [6.3, 3.5, 195.0, 181.0]),
                (5.0, [7.2, 3.5, 205.0, 181.0]),
            ],
            edits: |x| one("launcher.vehicle_pitch_frequency_hz")(x),
        },
        Table {
            id: "C-9",
            title: "8.5-in., launcher (pod) pitch natural frequency, loaded",
            problem: P8,
            x_label: "pod pitch frequency f_nL loaded (Hz)",
            common: vec![],
            rows: vec![
                (1.5, [10.8, 3.5, 210.0, 181.0]),
                (2.5, [6.4, 3.5, 270.0, 181.0]),
                (3.5, [6.4, 3.5, 180.0, 181.0]),
                (5.0, [6.8, 3.5, 185.0, 181.0]),
            ],
            edits: |x| one("launcher.pod_frequency_loaded_hz")(x),
        },
        Table {
            id: "C-10",
            title: "8.5-in., exhaust impingement profiles A–D (peak 5000, 5500, 10,500, 21,000 lb)",
            problem: P8,
            x_label: "impingement scale on profile A (A = 1, B = 1.1, C = 2.1, D = 4.2)",
            common: vec![],
            rows: vec![
                (1.0, [5.0, 3.65, 195.0, 178.0]),
                (1.1, [4.6, 3.45, 212.0, 180.0]),
                (2.1, [6.4, 3.60, 211.0, 180.0]),
                (4.2, [11.7, 3.20, 180.0, 190.0]),
            ],
            edits: |x| one("salvo.impingement.scale")(x),
        },
        Table {
            id: "C-11",
            title: "8.5-in., guidance length (profile D)",
            problem: P8,
            x_label: "guidance length (ft)",
            common: vec![("salvo.impingement.scale", 4.2)],
            rows: vec![
                (2.0, [16.4, 7.5, 233.0, 166.0]),
                (3.0, [12.3, 5.5, 245.0, 188.0]),
                (4.0, [11.6, 4.6, 220.0, 190.0]),
                (5.0, [10.2, 4.0, 178.0, 190.0]),
                (6.0, [9.5, 3.2, 131.0, 179.0]),
            ],
            edits: |x| vec![("rail.guidance_length_m", x * FT)],
        },
    ]
}

/// Tables C-12…C-15 (8.5-in., profile D): the salvo rows versus misalignment (r₁, r₂ in ft as
/// printed) at one spin rate, and the "Rocket Only" 2Φ, 2Φ̇ rows (rigid launcher).
struct MisalignmentTable {
    id: &'static str,
    spin_rps: f64,
    /// ((r₁ + r₂)/7 ft in mil, r₁ ft, r₂ ft, published salvo row, published rocket-only 2Φ, 2Φ̇).
    rows: Vec<(f64, f64, f64, Pub, [f64; 2])>,
}

fn misalignment_tables() -> Vec<MisalignmentTable> {
    let r = [
        (0.0, 0.0, 0.0),
        (0.86, 0.0033, 0.0028),
        (1.72, 0.0065, 0.0055),
        (2.57, 0.0098, 0.0083),
        (3.43, 0.0130, 0.011),
    ];
    let build = |id, spin_rps, salvo: [Pub; 5], only: [[f64; 2]; 5]| MisalignmentTable {
        id,
        spin_rps,
        rows: r
            .iter()
            .zip(salvo.iter().zip(only.iter()))
            .map(|(&(m, r1, r2), (s, o))| (m, r1, r2, *s, *o))
            .collect(),
    };
    vec![
        build(
            "C-12",
            0.0,
            [
                [8.3, 0.50, 34.8, 5.8],
                [9.3, 1.40, 89.0, 48.0],
                [10.0, 2.27, 152.0, 94.0],
                [11.4, 3.06, 213.0, 138.0],
                [11.0, 3.82, 178.0, 180.0],
            ],
            [
                [0.0, 0.0],
                [1.72, 88.8],
                [3.45, 177.6],
                [5.15, 265.4],
                [6.88, 354.2],
            ],
        ),
        build(
            "C-13",
            3.0,
            [
                [8.4, 0.53, 35.0, 5.75],
                [9.1, 1.48, 67.0, 67.0],
                [9.4, 2.85, 109.0, 128.0],
                [10.4, 3.93, 137.0, 190.0],
                [10.6, 4.00, 190.0, 255.0],
            ],
            [
                [0.0, 0.0],
                [1.7, 86.8],
                [3.4, 173.7],
                [5.1, 259.5],
                [6.8, 346.3],
            ],
        ),
        build(
            "C-14",
            6.0,
            [
                [8.4, 0.55, 26.0, 5.5],
                [9.0, 1.07, 85.0, 41.0],
                [10.4, 2.40, 136.0, 90.0],
                [11.3, 3.66, 193.0, 153.0],
                [12.1, 4.40, 250.0, 192.0],
            ],
            [
                [0.0, 0.0],
                [1.62, 81.1],
                [3.25, 162.2],
                [4.85, 242.3],
                [6.48, 323.4],
            ],
        ),
        build(
            "C-15",
            9.0,
            [
                [8.3, 0.50, 35.0, 5.6],
                [9.2, 1.12, 73.0, 49.0],
                [10.5, 1.82, 116.0, 94.0],
                [9.7, 2.82, 154.0, 139.0],
                [12.9, 3.60, 199.0, 186.0],
            ],
            [
                [0.0, 0.0],
                [1.51, 72.0],
                [3.01, 144.0],
                [4.50, 215.0],
                [6.00, 287.0],
            ],
        ),
    ]
}

fn load(path: &str) -> Res<ProblemDoc> {
    ProblemDoc::load(Path::new(path)).map_err(|e| e.to_string())
}

fn with(doc: &ProblemDoc, edits: &[(&str, f64)]) -> Res<ProblemDoc> {
    let mut d = doc.clone();
    for (k, v) in edits {
        d.set(k, *v).map_err(|e| format!("{k} = {v}: {e}"))?;
    }
    Ok(d)
}

fn fire_doc(doc: &ProblemDoc, rigid: bool) -> Res<SalvoReport> {
    let p = doc.validate().map_err(|e| e.to_string())?;
    let salvo = if rigid {
        p.scenario.rigid()
    } else {
        p.scenario
    };
    let sim = Simulator::new(salvo).map_err(|e| e.to_string())?;
    fire(&p.name, &sim).map_err(|e| e.to_string())
}

/// Measured spreads (θ, ψ in mrad; θ̇, ψ̇ in mrad/s).
fn spreads(r: &SalvoReport) -> [f64; 4] {
    let m = &r.stats.measured;
    [
        1e3 * m.theta.spread,
        1e3 * m.psi.spread,
        1e3 * m.theta_rate.spread,
        1e3 * m.psi_rate.spread,
    ]
}

fn random_theta(r: &SalvoReport) -> f64 {
    1e3 * r.stats.random.theta.spread
}

fn series(name: &str, points: Vec<(f64, f64)>) -> Series {
    Series {
        name: name.into(),
        points,
    }
}

struct Out {
    md: String,
    files: Vec<(PathBuf, Vec<u8>)>,
}

impl Out {
    fn figure(&mut self, file: &str, c: &Chart, caption: &str) -> Res<()> {
        self.files.push((
            Path::new(OUT_DIR).join(file),
            svg(c).map_err(|e| e.to_string())?.into_bytes(),
        ));
        let _ = writeln!(self.md, "![{caption}](mrl1977/{file})\n");
        Ok(())
    }
}

/// A computed-vs-published table and its two figures (attitudes, rates).
fn table_section(out: &mut Out, t: &Table, computed: &[SalvoReport]) -> Res<()> {
    let _ = writeln!(out.md, "### Table {} — {}\n", t.id, t.title);
    let _ = writeln!(
        out.md,
        "| {} | θ pub | θ | ψ pub | ψ | θ̇ pub | θ̇ | ψ̇ pub | ψ̇ | θ random |\n|---|---|---|---|---|---|---|---|---|---|",
        t.x_label
    );
    for ((x, p), r) in t.rows.iter().zip(computed) {
        let c = spreads(r);
        let _ = writeln!(
            out.md,
            "| {x} | {} | {:.2} | {} | {:.2} | {} | {:.0} | {} | {:.0} | {:.2} |",
            p[0],
            c[0],
            p[1],
            c[1],
            p[2],
            c[2],
            p[3],
            c[3],
            random_theta(r)
        );
    }
    if t.id == "C-8" {
        let _ = writeln!(out.md, "\nThe published ψ̇ column of C-8 reads \"18\" in every row of the OCR; 181 is a reconstruction (the nominal ψ̇ of C-7 and C-9).");
    }
    let _ = writeln!(out.md);
    let pts = |k: usize, computed_side: bool| -> Vec<(f64, f64)> {
        t.rows
            .iter()
            .zip(computed)
            .map(|((x, p), r)| (*x, if computed_side { spreads(r)[k] } else { p[k] }))
            .collect()
    };
    let tag: String =
        t.id.to_lowercase()
            .chars()
            .filter(|c| c.is_ascii_alphanumeric())
            .collect();
    let att = Chart {
        title: format!("Table {}: attitude spreads at tube exit", t.id),
        x_label: t.x_label.into(),
        y_label: "spread (mrad)".into(),
        series: vec![
            series("θ computed", pts(0, true)),
            series("ψ computed", pts(1, true)),
        ],
        hlines: vec![],
        vlines: vec![],
        bands: Vec::new(),
        markers: vec![
            series("θ published", pts(0, false)),
            series("ψ published", pts(1, false)),
        ],
        pair_markers: true,
    };
    out.figure(
        &format!("{tag}_attitude.svg"),
        &att,
        &format!("Table {} attitude spreads, computed vs published", t.id),
    )?;
    let rate = Chart {
        title: format!("Table {}: rate spreads at tube exit", t.id),
        x_label: t.x_label.into(),
        y_label: "spread (mrad/s)".into(),
        series: vec![
            series("θ̇ computed", pts(2, true)),
            series("ψ̇ computed", pts(3, true)),
        ],
        hlines: vec![],
        vlines: vec![],
        bands: Vec::new(),
        markers: vec![
            series("θ̇ published", pts(2, false)),
            series("ψ̇ published", pts(3, false)),
        ],
        pair_markers: true,
    };
    out.figure(
        &format!("{tag}_rate.svg"),
        &rate,
        &format!("Table {} rate spreads, computed vs published", t.id),
    )
}

/// A reading of the damaged source: edits to the 6-in. and the 8.5-in. problems.
struct Variant {
    name: &'static str,
    why: &'static str,
    six: Vec<(&'static str, toml::Value)>,
    eight: Vec<(&'static str, toml::Value)>,
}

fn tv(x: f64) -> toml::Value {
    toml::Value::Float(x)
}

fn vec3(v: [f64; 3]) -> toml::Value {
    toml::Value::Array(v.iter().map(|x| tv(*x)).collect())
}

fn apply(doc: &ProblemDoc, edits: &[(&str, toml::Value)]) -> Res<ProblemDoc> {
    let mut d = doc.clone();
    for (k, v) in edits {
        d.set_value(k, v.clone()).map_err(|e| format!("{k}: {e}"))?;
    }
    Ok(d)
}

/// The quantities that separate the readings: the 6-in. nominal θ, the C-2 ratio of θ at a
/// 1 Hz vehicle to θ at the nominal 2.75 Hz, the 8.5-in. nominal θ, and the launcher-only θ
/// of Tables C-12…C-15 (perfect rockets, profile D, bias not stripped).
fn variants_section(out: &mut Out, d6: &ProblemDoc, d8: &ProblemDoc) -> Res<()> {
    let couple = toml::Value::String("pod_couple".into());
    let variants = [
        Variant {
            name: "bundled",
            why: "trunnion a₁ behind and b₁ above the pitch centre (eqs. A-2, A-5, A-6, P62); F_E along the tube at the departed tube, reaction through the trunnion",
            six: vec![],
            eight: vec![],
        },
        Variant {
            name: "pod couple",
            why: "the same geometry; only the moment of F_E about the trunnion acts (eq. A-1's M_E), the vehicle sees it through the elevation spring",
            six: vec![("salvo.impingement.load", couple.clone())],
            eight: vec![("salvo.impingement.load", couple)],
        },
        Variant {
            name: "trunnion in pod axes",
            why: "(a₁, b₁) read as pod-axis components: the trunnion ahead of and 4.95 ft above the pitch centre (inconsistent with A-5/A-6, kept for comparison)",
            six: vec![("launcher.trunnion_m", vec3([1.0776, 0.0, -1.5087]))],
            eight: vec![("launcher.trunnion_m", vec3([0.8082, 0.0, -1.7781]))],
        },
        Variant {
            name: "no impingement",
            why: "F_E = 0: relaxation and the rockets' own reactions only",
            six: vec![("salvo.impingement.scale", tv(0.0))],
            eight: vec![("salvo.impingement.scale", tv(0.0))],
        },
    ];
    // Each reading with the exact (static) relaxation strip and with a straight-line strip.
    let strips = ["static", "linear"];
    let mut jobs: Vec<(ProblemDoc, bool)> = Vec::new();
    for (v, strip) in variants
        .iter()
        .flat_map(|v| strips.iter().map(move |s| (v, *s)))
    {
        let mode = [(
            "salvo.strip_relaxation_bias",
            toml::Value::String(strip.into()),
        )];
        let six = apply(&apply(d6, &v.six)?, &mode)?;
        let eight = apply(&apply(d8, &v.eight)?, &mode)?;
        jobs.push((six.clone(), false));
        jobs.push((
            apply(&six, &[("launcher.vehicle_pitch_frequency_hz", tv(1.0))])?,
            false,
        ));
        jobs.push((eight.clone(), false));
        let mut c12 = apply(
            &eight,
            &[
                (
                    "salvo.impingement.scale",
                    tv(if v.name == "no impingement" { 0.0 } else { 4.2 }),
                ),
                ("salvo.strip_relaxation_bias", toml::Value::Boolean(false)),
                ("rail.spin_at_eog_hz", tv(0.0)),
            ],
        )?;
        c12.set_value("salvo.ripples", toml::Value::Integer(1))
            .map_err(|e| e.to_string())?;
        jobs.push((c12, true));
    }
    let runs: Vec<f64> = jobs
        .par_iter()
        .map(|(d, perfect)| {
            let p = d.validate().map_err(|e| e.to_string())?;
            let salvo = if *perfect {
                p.scenario.nominal()
            } else {
                p.scenario
            };
            let sim = Simulator::new(salvo).map_err(|e| e.to_string())?;
            let r = fire(&p.name, &sim).map_err(|e| e.to_string())?;
            Ok(1e3 * r.stats.measured.theta.spread)
        })
        .collect::<Res<_>>()?;
    let md = &mut out.md;
    let _ = writeln!(md, "## Reconciliation: how the exhaust loads the launcher, and how the bias was stripped\n\nThe launcher's geometry is decoded from Table 2 and App. A (see the problem files); how F_E enters the vehicle equation (A-2) is not legible, and §VI says only that the relaxation bias, which had a \"direction and slope\", was stripped. Each reading below changes only those; θ spreads in mrad. \"static\" subtracts each tube's exact rest-attitude change, \"linear\" a least-squares straight line in the firing number per ripple (`salvo.strip_relaxation_bias`). The C-12 column is unstripped by definition (§VI).\n\n| reading | strip | 6-in. nominal θ (pub 4.6) | 6-in. θ at f_nB = 1 Hz (pub 13.6) | C-2 ratio 1 Hz / 2.75 Hz (pub 2.96) | 8.5-in. nominal θ (pub 7.7 C-7, 5.0 C-10) | C-12 launcher-only θ (pub 8.3) | what it is |\n|---|---|---|---|---|---|---|---|");
    for (k, r) in runs.chunks(4).enumerate() {
        let v = &variants[k / strips.len()];
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {} |",
            v.name,
            strips[k % strips.len()],
            r[0],
            r[1],
            r[1] / r[0],
            r[2],
            r[3],
            v.why
        );
    }
    let _ = writeln!(md, "\nNo reading reproduces every published number. The readings with impingement put the coupled vehicle-pitch mode (≈ 1.8 → 2.4 Hz, the value the report's own two-body equations give with Tables 2–3) into resonance with the 6-in. 2 Hz firing rate, so the 6-in. nominal θ is 2–5× the published one. Without impingement the 6-in. nominal level is matched, and with the straight-line strip the C-2 shape appears (a soft vehicle's relaxation is far from linear in the firing number, and a line leaves that residual, ∝ 1/K_B; `tests/mrl1977.rs` pins the mechanism) — but the launcher-only intercept of C-12 and the profile dependence of C-10 then vanish. The bundled reading (force, static strip) is the one the decoded equations support (P62 multiplies F_E by the arm of a tube-parallel force about the pitch centre); the published intercept lies between it and the pod-couple reading.\n");
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Res<()> {
    let d6 = load(P6)?;
    let d8 = load(P8)?;
    let mut out = Out {
        md: String::new(),
        files: Vec::new(),
    };
    let md = &mut out.md;
    let _ = writeln!(
        md,
        "# Christensen & Richardson 1977 — multiple rocket launcher: computed vs published\n"
    );
    let _ = writeln!(md, "Generated by `cargo run --release --example mrl1977_study` from `{P6}` and `{P8}` (every reconstructed number is commented there); figures are SVG in `reports/mrl1977/`. Spreads are maximum − minimum over every rocket of every ripple at tube exit (the report's \"total amplitude\", which it calls a \"3σ\" value; its 1σ half-amplitude is spread/6), with the relaxation bias stripped, in mrad (= mil here) and mrad/s. Published values are the non-tip-off rows of Tables C-1…C-15. \"θ random\" is the θ spread once the reproducible part (the same ripple fired with perfect rockets: relaxation, impingement and the nominal rockets' reactions, which a per-tube boresight could remove) is subtracted rocket by rocket. The trends are pinned in `tests/mrl1977.rs`.\n");

    // Nominal conditions.
    let nominal: Vec<(&str, ProblemDoc, bool)> = vec![
        ("6-in., computed", d6.clone(), false),
        ("6-in., computed, rigid launcher", d6.clone(), true),
        (
            "6-in., computed, no impingement",
            with(&d6, &[("salvo.impingement.scale", 0.0)])?,
            false,
        ),
        ("8.5-in., computed", d8.clone(), false),
        ("8.5-in., computed, rigid launcher", d8.clone(), true),
        (
            "8.5-in., computed, no impingement",
            with(&d8, &[("salvo.impingement.scale", 0.0)])?,
            false,
        ),
    ];
    let nominal_runs: Vec<SalvoReport> = nominal
        .par_iter()
        .map(|(_, d, rigid)| fire_doc(d, *rigid))
        .collect::<Res<_>>()?;
    let _ = writeln!(md, "## Nominal conditions (QE 45°, 9 rps, profile A, f_nB 2.75 Hz, f_ny 5 Hz)\n\n| system | θ | ψ | θ̇ | ψ̇ | θ reproducible | θ random | launcher modes, loaded → empty (Hz) |\n|---|---|---|---|---|---|---|---|");
    let _ = writeln!(
        md,
        "| 6-in., published (C-1) | 4.6 | 3.6 | 222 | 180 | | | |"
    );
    for (i, ((name, _, _), r)) in nominal.iter().zip(&nominal_runs).enumerate() {
        if i == 3 {
            let _ = writeln!(
                md,
                "| 8.5-in., published (C-7) | 7.7 | 3.5 | 228 | 181 | | | |"
            );
        }
        let c = spreads(r);
        let _ = writeln!(
            md,
            "| {name} | {:.2} | {:.2} | {:.0} | {:.0} | {:.2} | {:.2} | {:.2?} → {:.2?} |",
            c[0],
            c[1],
            c[2],
            c[3],
            1e3 * r.stats.deterministic.theta.spread,
            random_theta(r),
            r.modes_loaded_hz,
            r.modes_after_hz
        );
    }
    let _ = writeln!(md);

    // Per-firing pitch attitude and pod frequency of the nominal 6-in. ripple.
    let r6 = &nominal_runs[0];
    let ripple0: Vec<_> = r6.rockets.iter().filter(|f| f.ripple == 0).collect();
    let (perfect, rigid) = {
        let p = d6.validate().map_err(|e| e.to_string())?;
        let sim = Simulator::new(p.scenario).map_err(|e| e.to_string())?;
        let perfect = sim
            .nominal()
            .ripple(0, false)
            .map_err(|e| e.to_string())?
            .rounds;
        // The same ripple's rockets (the same per-round draws) from the launcher locked.
        let rigid = sim
            .rigid()
            .ripple(0, false)
            .map_err(|e| e.to_string())?
            .rounds;
        (perfect, rigid)
    };
    let c = Chart {
        title: "6-in. nominal: tube-exit pitch attitude per firing (ripple 0)".into(),
        x_label: "firing order in the ripple (1 = first rocket)".into(),
        y_label: "tube-exit pitch attitude θ (mrad)".into(),
        series: vec![
            series(
                "measured (the compliant launcher)",
                ripple0
                    .iter()
                    .map(|f| (f.firing as f64 + 1.0, 1e3 * f.measured.theta_rad))
                    .collect(),
            ),
            series(
                "perfect rockets (reproducible part)",
                perfect
                    .iter()
                    .map(|f| (f.firing as f64 + 1.0, 1e3 * f.measured.theta_rad))
                    .collect(),
            ),
            series(
                "the same rockets, launcher locked (rigid)",
                rigid
                    .iter()
                    .map(|f| (f.firing as f64 + 1.0, 1e3 * f.measured.theta_rad))
                    .collect(),
            ),
        ],
        hlines: vec![],
        vlines: vec![],
        bands: Vec::new(),
        markers: Vec::new(),
        pair_markers: false,
    };
    out.figure(
        "nominal_6in_theta_per_firing.svg",
        &c,
        "6-in. nominal ripple: θ per firing, and its reproducible part",
    )?;
    let c = Chart {
        title: "6-in.: pod pitch frequency after each departure".into(),
        x_label: "rockets fired".into(),
        y_label: "pod frequency on a fixed base (Hz)".into(),
        series: vec![series(
            "√(K / I_pod)",
            std::iter::once((0.0, r6.launcher_loaded["pod_frequency_loaded_hz"]))
                .chain(ripple0.iter().map(|f| {
                    (
                        f.firing as f64 + 1.0,
                        f.launcher_after["pod_frequency_after_hz"],
                    )
                }))
                .collect(),
        )],
        hlines: vec![
            ("Table 2 loaded 3.7 Hz".into(), 3.7),
            ("Table 2 empty 8 Hz".into(), 8.0),
        ],
        vlines: vec![],
        bands: Vec::new(),
        markers: Vec::new(),
        pair_markers: false,
    };
    out.figure(
        "pod_frequency_6in.svg",
        &c,
        "6-in.: pod frequency 3.7 Hz loaded → 8.0 Hz empty (Table 2 inertias 14,000 → 3000 slug·ft²)",
    )?;
    let md = &mut out.md;
    let _ = writeln!(md, "The reproducible part is the slow drift of θ over the ripple: the coupled vehicle-pitch mode ({:.2} Hz loaded → {:.2} Hz empty) passes through the 2 Hz firing rate as the pod empties, and each rocket's exhaust pulse meets the motion left by the earlier ones nearly in phase.\n", r6.modes_loaded_hz[0], r6.modes_after_hz[0]);

    // Tables C-1 … C-11.
    let _ = writeln!(md, "## Tables C-1 … C-11\n\nNon-tip-off rows, and the tip-off rows of C-1 and C-7 (spin) with a reconstructed tip-off geometry: the report's tip-off equations are not in the OCR; the forward support leaves at the guidance length and the rocket pivots about its aft support, at the nozzle, until that support reaches the muzzle. §VI: \"the tipoff launcher provides the smallest errors at low spin rates\".\n");
    let ts = tables();
    let jobs: Vec<(usize, ProblemDoc)> = ts
        .iter()
        .enumerate()
        .flat_map(|(i, t)| {
            let base = load(t.problem);
            t.rows
                .iter()
                .map(move |(x, _)| {
                    let mut e = t.common.clone();
                    e.extend((t.edits)(*x));
                    base.clone().and_then(|b| with(&b, &e)).map(|d| (i, d))
                })
                .collect::<Vec<_>>()
        })
        .collect::<Res<_>>()?;
    let runs: Vec<SalvoReport> = jobs
        .par_iter()
        .map(|(_, d)| fire_doc(d, false))
        .collect::<Res<_>>()?;
    let mut k = 0;
    for t in &ts {
        let n = t.rows.len();
        table_section(&mut out, t, &runs[k..k + n])?;
        k += n;
        if t.id == "C-6" {
            let r = &runs[k - n];
            let w: Vec<String> = r
                .resonant_intervals_s
                .iter()
                .filter(|w| w.periods <= 2)
                .map(|w| {
                    format!(
                        "mode {} × {}: {:.2}–{:.2} s",
                        w.mode, w.periods, w.from_s, w.to_s
                    )
                })
                .collect();
            let _ = writeln!(out.md, "Resonant intervals the report's mechanism predicts from the computed modes (one or two periods of a mode over the ripple's frequency range): {}.\n", w.join("; "));
        }
    }

    // Tables C-12 … C-15.
    let _ = writeln!(out.md, "## Tables C-12 … C-15 — 8.5-in., misalignment at 0, 3, 6, 9 rps (profile D)\n\nSalvo rows: r₁ uniform in ±r₁ and r₂ fixed, in a uniformly random plane (the report's generator, §V), with the printed r₁ and r₂, and — as §VI says of Figs. 28–35 — the relaxation bias *not* stripped. The 0-mil row is the launcher alone (relaxation and profile-D impingement, perfect rockets): the intercept the report measured at 8.3–8.4 mil in θ and 0.5 mil in ψ. Rocket-only rows: the rigid launcher, one rocket with r₁ and r₂ in one plane, 2Φ and 2Φ̇ at tube exit; they are pinned within 1 % by `tests/mrl1977.rs`.\n");
    let mts = misalignment_tables();
    let d8r = &d8;
    let mjobs: Vec<ProblemDoc> = mts
        .iter()
        .flat_map(|t| {
            t.rows.iter().map(move |&(_, r1, r2, _, _)| {
                with(
                    d8r,
                    &[
                        ("salvo.impingement.scale", 4.2),
                        ("rail.spin_at_eog_hz", t.spin_rps),
                        ("salvo.imperfections.mass_offset_max_m", r1 * FT),
                        ("salvo.imperfections.thrust_offset_m", r2 * FT),
                    ],
                )
                .and_then(|mut d| {
                    d.set_value("salvo.strip_relaxation_bias", toml::Value::Boolean(false))
                        .map_err(|e| e.to_string())?;
                    Ok(d)
                })
            })
        })
        .collect::<Res<_>>()?;
    let mruns: Vec<SalvoReport> = mjobs
        .par_iter()
        .map(|d| fire_doc(d, false))
        .collect::<Res<_>>()?;
    let mut k = 0;
    for t in &mts {
        let md = &mut out.md;
        let _ = writeln!(md, "### Table {} — {} rps\n\n| (r₁ + r₂)/7 ft (mil) | θ pub | θ | ψ pub | ψ | θ̇ pub | θ̇ | ψ̇ pub | ψ̇ | rocket only 2Φ pub |\n|---|---|---|---|---|---|---|---|---|---|", t.id, t.spin_rps);
        for (row, r) in t.rows.iter().zip(&mruns[k..k + t.rows.len()]) {
            let c = spreads(r);
            let p = row.3;
            let _ = writeln!(
                md,
                "| {} | {} | {:.2} | {} | {:.2} | {} | {:.0} | {} | {:.0} | {} |",
                row.0, p[0], c[0], p[1], c[1], p[2], c[2], p[3], c[3], row.4[0]
            );
        }
        let _ = writeln!(md);
        let pts = |i: usize, comp: bool| -> Vec<(f64, f64)> {
            t.rows
                .iter()
                .zip(&mruns[k..k + t.rows.len()])
                .map(|(row, r)| (row.0, if comp { spreads(r)[i] } else { row.3[i] }))
                .collect()
        };
        let c = Chart {
            title: format!(
                "Table {}: attitude spreads vs misalignment, {} rps",
                t.id, t.spin_rps
            ),
            x_label: "(r₁ + r₂)/d (mil)".into(),
            y_label: "spread (mrad)".into(),
            series: vec![
                series("θ computed", pts(0, true)),
                series("ψ computed", pts(1, true)),
            ],
            hlines: vec![],
            vlines: vec![],
            bands: Vec::new(),
            markers: vec![
                series("θ published", pts(0, false)),
                series("ψ published", pts(1, false)),
                series(
                    "rocket only 2Φ published",
                    t.rows.iter().map(|r| (r.0, r.4[0])).collect(),
                ),
            ],
            pair_markers: true,
        };
        let tag = t.id.to_lowercase().replace('-', "");
        out.figure(
            &format!("{tag}_attitude.svg"),
            &c,
            &format!("Table {} attitude spreads, computed vs published", t.id),
        )?;
        k += t.rows.len();
    }

    variants_section(&mut out, &d6, &d8)?;

    let md = &mut out.md;
    let _ = writeln!(md, "## Reading the comparison\n");
    let psi = |i: usize| spreads(&nominal_runs[i])[1];
    let _ = writeln!(md, "- **Reproduced:** the Rocket Only rows (within 1 %, `tests/mrl1977.rs`); the pod frequency rise 3.7 → 8.0 Hz; the yaw-plane trends (C-3 falling with the yaw frequency, C-5 linear in the misalignment with a launcher-only intercept, C-11 falling with the guidance length); θ growing with the impingement profile (C-10) and with a softer pod (C-4, C-9); the 8.5-in. nominal θ (1 s interval, away from the vehicle resonance); ψ̇ flat in the firing interval (C-6; the published ψ is flat from 0.7 s on and higher at 0.3–0.5 s, the computed ψ within 15 % everywhere); with the reconstructed tip-off geometry, the tip-off launcher's smaller yaw errors at low spin and larger ones at high spin (C-1, C-7 tip-off rows; the 8.5-in. tip-off ψ within 15 % of the published row at 0, 3 and 15 rps).");
    let _ = writeln!(md, "- **Not reproduced:** the 6-in. nominal θ (≈ 4.6–5.2 published) and hence the C-2 trend (only a 1 Hz vehicle gives a large θ): the coupled vehicle-pitch mode crosses the 2 Hz firing rate during the 6-in. ripple and the exhaust pulses build a reproducible θ drift (the `θ random` column, the measured spread with that drift removed rocket by rocket, stays at the published level). The launcher-only intercept of C-12…C-15 is bracketed by the two readings of the exhaust load, not matched. The nominal yaw spreads are {:.0} % (6-in.) and {:.0} % (8.5-in.) above the published ones, and the rigid launcher's are {:.0} % and {:.0} % above, so the excess is not the launcher's: it points at the imperfection statistics (the analog's single noise generator, the number of ripples superimposed).", 100.0 * (psi(0) / 3.6 - 1.0), 100.0 * (psi(3) / 3.5 - 1.0), 100.0 * (psi(1) / 3.6 - 1.0), 100.0 * (psi(4) / 3.5 - 1.0));
    let _ = writeln!(md, "- **Published data quality:** the report's own nominal row differs between tables (θ 4.6 in C-1/C-2/C-3, 5.2 in C-4/C-6; 8.5-in. θ 7.7 in C-7, 6.7 in C-8, 6.4 in C-9, 5.0 in C-10), an analog-computer run-to-run scatter of ±15–25 % that bounds how closely any single row can be matched.");

    out.files.push((
        PathBuf::from("reports/mrl1977.md"),
        out.md.clone().into_bytes(),
    ));
    std::fs::create_dir_all(OUT_DIR).map_err(|e| e.to_string())?;
    atomic::write_set(&out.files).map_err(|e| e.to_string())?;
    println!(
        "wrote reports/mrl1977.md and {} figures in {OUT_DIR}/",
        out.files.len() - 1
    );
    Ok(())
}
