//! Bad problem files and bad command lines: the real binary must exit with code 2, name the
//! offending field (and, for a range error, the value and the allowed range), never panic, and
//! write no output at all.
//!
//! Every bad file is the bundled Cochran 1980 problem with one or two line edits. An edit whose
//! anchor is not found (or is ambiguous) fails the test, so a typo here can never silently turn
//! a case into a run of the good file.
//!
//! `BAD_INPUT_SHOW=1 cargo test --release --test bad_input -- --nocapture` prints every case's
//! exit code and message.

use std::path::PathBuf;
use std::process::Output;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use assert_cmd::Command;

const GOOD: &str = include_str!("../problems/cochran1980_nontipoff.toml");

/// One line edit. The anchor must match the start of exactly one line (leading whitespace
/// ignored), so comments that mention a key never match.
#[derive(Clone, Copy, Debug)]
enum Edit {
    /// Replace the whole line that starts with the anchor.
    Replace(&'static str, &'static str),
    /// Delete the line that starts with the anchor.
    Delete(&'static str),
    /// Insert a new line after the line that starts with the anchor.
    InsertAfter(&'static str, &'static str),
}

use Edit::{Delete, InsertAfter, Replace};

/// Index of the one line that starts with `anchor`, or why there is not exactly one.
fn find_line(lines: &[String], anchor: &str) -> Result<usize, String> {
    let hits: Vec<usize> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| l.trim_start().starts_with(anchor))
        .map(|(i, _)| i)
        .collect();
    match hits.as_slice() {
        [i] => Ok(*i),
        [] => Err(format!(
            "edit anchor {anchor:?} matches no line of the problem file"
        )),
        many => Err(format!(
            "edit anchor {anchor:?} matches {} lines (1-based: {:?}); make it unique",
            many.len(),
            many.iter().map(|i| i + 1).collect::<Vec<_>>()
        )),
    }
}

/// Apply edits in order to `text`; an anchor that is missing or ambiguous, or an edit that
/// changes nothing, is an error.
fn try_apply(text: &str, edits: &[Edit]) -> Result<String, String> {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for e in edits {
        match *e {
            Replace(anchor, new) => {
                let i = find_line(&lines, anchor)?;
                if lines[i] == new {
                    return Err(format!("edit {e:?} does not change the line"));
                }
                lines[i] = new.to_string();
            }
            Delete(anchor) => {
                let i = find_line(&lines, anchor)?;
                lines.remove(i);
            }
            InsertAfter(anchor, new) => {
                let i = find_line(&lines, anchor)?;
                lines.insert(i + 1, new.to_string());
            }
        }
    }
    let out = lines.join("\n") + "\n";
    if out.trim() == text.trim() {
        return Err(format!("edits {edits:?} left the file unchanged"));
    }
    Ok(out)
}

/// [`try_apply`], failing the test loudly on a bad edit.
fn apply(text: &str, edits: &[Edit]) -> String {
    try_apply(text, edits).unwrap_or_else(|e| panic!("{e}"))
}

/// 1-based line number of the line starting with `anchor` in the good file.
fn line_of(anchor: &str) -> usize {
    let lines: Vec<String> = GOOD.lines().map(str::to_string).collect();
    find_line(&lines, anchor).unwrap_or_else(|e| panic!("{e}")) + 1
}

/// What the problem path on the command line is.
#[derive(Clone, Copy, Debug)]
enum Input {
    /// The good file with these edits.
    Edited(&'static [Edit]),
    /// The good file unchanged (the error comes from the arguments).
    Good,
    /// A path that does not exist.
    Missing,
}

struct Case {
    name: &'static str,
    input: Input,
    /// Extra arguments after the problem path.
    args: &'static [&'static str],
    /// Substrings stderr must contain (field, value, range, ...).
    expect: Vec<String>,
}

fn case(name: &'static str, edits: &'static [Edit], expect: &[&str]) -> Case {
    Case {
        name,
        input: Input::Edited(edits),
        args: &[],
        expect: expect.iter().map(|s| s.to_string()).collect(),
    }
}

/// A range error: stderr must name the field, the value and "allowed range".
fn range(name: &'static str, edits: &'static [Edit], field: &str, value: &str) -> Case {
    case(
        name,
        edits,
        &[field, &format!("value {value} "), "allowed range"],
    )
}

fn args_case(name: &'static str, args: &'static [&'static str], expect: &[&str]) -> Case {
    Case {
        name,
        input: Input::Good,
        args,
        expect: expect.iter().map(|s| s.to_string()).collect(),
    }
}

/// Run `launchopt simulate <problem> --out <dir>/out.json --csv <dir>/out.csv <args>` in a
/// fresh temporary directory; returns the output and the directory's entries (name, size in
/// bytes) afterwards, sorted by name.
fn run(problem_text: Option<&str>, missing: bool, args: &[&str]) -> (Output, Vec<(String, u64)>) {
    let dir = tempfile::tempdir().expect("temp dir");
    let problem: PathBuf = if missing {
        dir.path().join("does_not_exist.toml")
    } else {
        let p = dir.path().join("problem.toml");
        std::fs::write(&p, problem_text.unwrap_or(GOOD)).expect("write problem");
        p
    };
    let out_json = dir.path().join("out.json");
    let out_csv = dir.path().join("out.csv");
    let output = Command::cargo_bin("launchopt")
        .expect("binary")
        .arg("simulate")
        .arg(&problem)
        .arg("--out")
        .arg(&out_json)
        .arg("--csv")
        .arg(&out_csv)
        .args(args)
        .output()
        .expect("run launchopt");
    let mut entries: Vec<(String, u64)> = std::fs::read_dir(dir.path())
        .expect("read temp dir")
        .map(|e| {
            let e = e.expect("dir entry");
            let len = e.metadata().expect("metadata").len();
            (e.file_name().to_string_lossy().into_owned(), len)
        })
        .collect();
    entries.sort();
    (output, entries)
}

/// Check one bad case; returns a description of every failed expectation.
fn check_case(c: &Case) -> Vec<String> {
    let text = match c.input {
        Input::Edited(edits) => Some(apply(GOOD, edits)),
        _ => None,
    };
    let (output, entries) = run(text.as_deref(), matches!(c.input, Input::Missing), c.args);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let stdout = String::from_utf8_lossy(&output.stdout);
    if std::env::var_os("BAD_INPUT_SHOW").is_some() {
        eprintln!(
            "[{}] exit {:?}: {}",
            c.name,
            output.status.code(),
            stderr.trim_end()
        );
    }
    let mut bad = Vec::new();
    if output.status.code() != Some(2) {
        bad.push(format!("exit code {:?}, expected 2", output.status.code()));
    }
    if stderr.contains("panicked") {
        bad.push("stderr reports a panic".into());
    }
    for want in &c.expect {
        if !stderr.contains(want.as_str()) {
            bad.push(format!("stderr lacks {want:?}"));
        }
    }
    let leftovers: Vec<_> = entries
        .iter()
        .filter(|(name, _)| name != "problem.toml")
        .collect();
    if !leftovers.is_empty() {
        bad.push(format!("partial output left behind: {leftovers:?}"));
    }
    if stdout.contains("wrote ") {
        bad.push("stdout claims a file was written".into());
    }
    if bad.is_empty() {
        return bad;
    }
    vec![format!(
        "case `{}`:\n    - {}\n    stderr: {}\n    stdout: {}",
        c.name,
        bad.join("\n    - "),
        stderr.trim_end(),
        stdout.trim_end()
    )]
}

fn cases() -> Vec<Case> {
    let mut v = vec![
        // ---- several errors in one file: all reported together ----
        case(
            "range errors in four tables",
            &[
                Replace("mass_ignition_kg =", "mass_ignition_kg = -3.0"),
                Replace("elevation_deg =", "elevation_deg = 400.0"),
                Replace("rtol =", "rtol = -1.0"),
                Replace("time_s  =", "time_s  = [0.0, 0.05, 0.05]"),
            ],
            &[
                "4 errors in the problem",
                "rocket.mass_ignition_kg: value -3 ",
                "launch.elevation_deg: value 400 ",
                "integrator.rtol: value -1 ",
                "rocket.thrust.force_n: has 12 entries but rocket.thrust.time_s has 3",
            ],
        ),
        case(
            "schema errors in three tables",
            &[
                Replace("mass_ignition_kg =", "mass_ignition_kg = \"heavy\""),
                Replace("elevation_deg =", "elevation_deg = true"),
                InsertAfter("rtol =", "bogus_tol = 1.0"),
            ],
            &[
                "3 errors in the problem",
                "rocket.mass_ignition_kg",
                "launch.elevation_deg",
                "integrator.bogus_tol",
            ],
        ),
        // ---- schema: missing, unknown and mistyped keys (serde) ----
        case(
            "missing required field",
            &[Delete("mass_burnout_kg =")],
            &["rocket.mass_burnout_kg", "missing field"],
        ),
        case(
            "missing required field in a top-level table",
            &[Delete("elevation_deg =")],
            &["launch.elevation_deg", "missing field"],
        ),
        case(
            "misspelt sub-table name",
            &[Replace("[rocket.aero]", "[rocket.aerodynamics]")],
            &["rocket.aerodynamics", "unknown field"],
        ),
        case(
            "unknown top-level key",
            &[InsertAfter("description =", "bogus = 1")],
            &["bogus", "unknown field"],
        ),
        case(
            "unknown key inside a table",
            &[InsertAfter("[rocket]", "masss_kg = 1.0")],
            &["rocket.masss_kg", "unknown field"],
        ),
        case(
            "unknown key inside a nested table",
            &[InsertAfter("[rocket.thrust]", "scal = 2.0")],
            &["rocket.thrust.scal", "unknown field"],
        ),
        case(
            "unknown table",
            &[InsertAfter("atol =", "[optimiser]")],
            &["optimiser", "unknown field"],
        ),
        case(
            "string where a number belongs",
            &[Replace("time_s = 2.9", "time_s = \"2.9\"")],
            &["end.time_s", "invalid type"],
        ),
        case(
            "number where a string belongs",
            &[Replace("kind = \"pivot\"", "kind = 3")],
            &["launcher.kind", "invalid type"],
        ),
        case(
            "string inside a numeric array",
            &[Replace(
                "time_s  = [",
                "time_s  = [0.0, \"0.05\", 0.0647, 0.0794, 0.09, 0.0912, 0.1147, 0.14, 0.7014, 0.9585, 0.9944, 1.1]",
            )],
            &["rocket.thrust.time_s[1]", "invalid type"],
        ),
        case(
            "wind vector of the wrong length",
            &[Replace("wind_mps =", "wind_mps = [0.0, 0.0]")],
            &["environment.wind_mps", "length 3"],
        ),
        case(
            "negative integer step count",
            &[InsertAfter("atol =", "max_steps = -5")],
            &["integrator.max_steps", "-5"],
        ),
        // ---- rocket ----
        range(
            "negative mass",
            &[Replace("mass_ignition_kg =", "mass_ignition_kg = -113.35")],
            "rocket.mass_ignition_kg",
            "-113.35",
        ),
        range(
            "zero mass",
            &[Replace("mass_ignition_kg =", "mass_ignition_kg = 0.0")],
            "rocket.mass_ignition_kg",
            "0",
        ),
        range(
            "burnout mass above ignition mass",
            &[Replace("mass_burnout_kg =", "mass_burnout_kg = 200.0")],
            "rocket.mass_burnout_kg",
            "200",
        ),
        range(
            "zero inertia",
            &[Replace(
                "inertia_transverse_burnout_kgm2 =",
                "inertia_transverse_burnout_kgm2 = 0.0",
            )],
            "rocket.inertia_transverse_burnout_kgm2",
            "0",
        ),
        range(
            "negative inertia",
            &[Replace(
                "inertia_axial_ignition_kgm2 =",
                "inertia_axial_ignition_kgm2 = -0.41",
            )],
            "rocket.inertia_axial_ignition_kgm2",
            "-0.41",
        ),
        range(
            "axial inertia above twice the transverse",
            &[Replace(
                "inertia_axial_burnout_kgm2 =",
                "inertia_axial_burnout_kgm2 = 100.0",
            )],
            "rocket.inertia_axial_burnout_kgm2",
            "100",
        ),
        range(
            "NaN mass",
            &[Replace("mass_ignition_kg =", "mass_ignition_kg = nan")],
            "rocket.mass_ignition_kg",
            "NaN",
        ),
        range(
            "infinite reference area",
            &[Replace("reference_area_m2 =", "reference_area_m2 = inf")],
            "rocket.aero.reference_area_m2",
            "inf",
        ),
        range(
            "negative infinite roll damping",
            &[Replace("roll_damping_clp =", "roll_damping_clp = -inf")],
            "rocket.aero.roll_damping_clp",
            "-inf",
        ),
        range(
            "zero body length",
            &[Replace("length_m =", "length_m = 0.0")],
            "rocket.length_m",
            "0",
        ),
        range(
            "CG aft of the body",
            &[Replace(
                "cg_ignition_from_nose_m =",
                "cg_ignition_from_nose_m = 4.0",
            )],
            "rocket.cg_ignition_from_nose_m",
            "4",
        ),
        range(
            "CG forward of the nose",
            &[Replace(
                "cg_burnout_from_nose_m =",
                "cg_burnout_from_nose_m = -0.5",
            )],
            "rocket.cg_burnout_from_nose_m",
            "-0.5",
        ),
        range(
            "thrust point forward of the CG",
            &[Replace(
                "thrust_point_from_nose_m =",
                "thrust_point_from_nose_m = 0.5",
            )],
            "rocket.thrust_point_from_nose_m",
            "0.5",
        ),
        range(
            "thrust misalignment too large",
            &[Replace(
                "thrust_misalignment_y_rad =",
                "thrust_misalignment_y_rad = 1.0",
            )],
            "imperfections.thrust_misalignment_y_rad",
            "1",
        ),
        // ---- aerodynamic tables ----
        case(
            "Mach table not increasing",
            &[Replace(
                "mach = [",
                "mach = [0.0, 0.4, 0.4, 0.8, 0.9, 1.0, 1.1, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6, 3.2]",
            )],
            &["rocket.aero.mach", "strictly increasing"],
        ),
        case(
            "axial Mach table inverted",
            &[Replace(
                "axial_mach = [",
                "axial_mach = [4.00, 3.50, 3.00, 2.50, 2.00, 1.50, 1.28, 1.20, 1.10, 1.00, 0.95, 0.90, 0.80, 0.0]",
            )],
            &["rocket.aero.axial_mach", "strictly increasing"],
        ),
        case(
            "negative Mach number",
            &[Replace(
                "mach = [",
                "mach = [-0.1, 0.4, 0.6, 0.8, 0.9, 1.0, 1.1, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6, 3.2]",
            )],
            &["rocket.aero.mach", "-0.1", "≥ 0"],
        ),
        case(
            "Mach table and coefficient lengths differ",
            &[Replace(
                "normal_force_slope_per_rad = [",
                "normal_force_slope_per_rad = [4.41, 4.24, 4.12, 3.95, 3.80, 3.58, 3.84, 4.07, 4.41, 4.61, 4.70, 4.76, 4.71, 4.67, 4.54]",
            )],
            &[
                "rocket.aero.normal_force_slope_per_rad",
                "rocket.aero.mach",
                "lengths must match",
            ],
        ),
        case(
            "axial table and coefficient lengths differ",
            &[Replace(
                "axial_force_coeff = [",
                "axial_force_coeff = [0.425, 0.328]",
            )],
            &["rocket.aero.axial_force_coeff", "lengths must match"],
        ),
        case(
            "NaN in a coefficient table",
            &[Replace(
                "pitch_damping_cmq = [",
                "pitch_damping_cmq = [-1460.0, nan, -1610.0, -1730.0, -1780.0, -1780.0, -1730.0, -1660.0, -1560.0, -1460.0, -1380.0, -1300.0, -1230.0, -1170.0, -1120.0, -1010.0]",
            )],
            &["rocket.aero.pitch_damping_cmq", "NaN", "finite"],
        ),
        range(
            "centre of pressure far outside the body",
            &[Replace(
                "cp_from_nose_m = [",
                "cp_from_nose_m = [10.0, 1.722, 1.628, 1.457, 1.408, 1.384, 1.378, 1.378, 1.423, 1.469, 1.512, 1.533, 1.548, 1.533, 1.487, 1.298]",
            )],
            "rocket.aero.cp_from_nose_m[0]",
            "10",
        ),
        // ---- thrust ----
        case(
            "thrust times not increasing",
            &[Replace(
                "time_s  = [",
                "time_s  = [0.0, 0.05, 0.04, 0.0794, 0.09, 0.0912, 0.1147, 0.14, 0.7014, 0.9585, 0.9944, 1.1]",
            )],
            &["rocket.thrust.time_s", "strictly increasing"],
        ),
        case(
            "negative thrust",
            &[Replace(
                "force_n = [",
                "force_n = [0.0, 0.0, 6674.0, -67664.0, 75000.0, 70500.0, 69430.0, 69430.0, 122040.0, 116630.0, 2670.0, 0.0]",
            )],
            &["rocket.thrust.force_n", "-67664", "≥ 0"],
        ),
        case(
            "negative thrust times",
            &[Replace(
                "time_s  = [",
                "time_s  = [-0.1, 0.05, 0.0647, 0.0794, 0.09, 0.0912, 0.1147, 0.14, 0.7014, 0.9585, 0.9944, 1.1]",
            )],
            &["rocket.thrust.time_s", "-0.1", "≥ 0"],
        ),
        case(
            "thrust table lengths differ",
            &[Replace("force_n = [", "force_n = [0.0, 100.0, 0.0]")],
            &["rocket.thrust.force_n", "lengths must match"],
        ),
        case(
            "no thrust at all",
            &[Replace(
                "force_n = [",
                "force_n = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
            )],
            &["rocket.thrust.force_n", "total impulse"],
        ),
        case(
            "thrust force table missing",
            &[Delete("force_n = [")],
            &["rocket.thrust.force_n", "missing"],
        ),
        case(
            "thrust table and eng file both given",
            &[InsertAfter("[rocket.thrust]", "eng_file = \"motor.eng\"")],
            &["rocket.thrust.eng_file", "not both"],
        ),
        range(
            "zero thrust scale",
            &[InsertAfter("[rocket.thrust]", "scale = 0.0")],
            "rocket.thrust.scale",
            "0",
        ),
        // ---- launcher ----
        range(
            "zero frequency with a free axis",
            &[Replace("frequency_hz =", "frequency_hz = 0.0")],
            "launcher.frequency_hz",
            "0",
        ),
        range(
            "negative per-axis frequency",
            &[InsertAfter("frequency_hz =", "frequency_yaw_hz = -36.0")],
            "launcher.frequency_yaw_hz",
            "-36",
        ),
        case(
            "missing frequency with a free axis",
            &[Delete("frequency_hz =")],
            &[
                "launcher.frequency_pitch_hz",
                "missing",
                "launcher.frequency_hz",
            ],
        ),
        range(
            "negative damping ratio",
            &[Replace("damping_ratio =", "damping_ratio = -0.1")],
            "launcher.damping_ratio",
            "-0.1",
        ),
        range(
            "NaN damping ratio on a locked launcher",
            &[
                Replace("free_axes =", "free_axes = []"),
                Replace("damping_ratio =", "damping_ratio = nan"),
            ],
            "launcher.damping_ratio",
            "NaN",
        ),
        range(
            "NaN shared inertia overridden on both axes",
            &[
                Replace("inertia_kgm2 =", "inertia_kgm2 = nan"),
                InsertAfter("inertia_roll_kgm2 =", "inertia_pitch_kgm2 = 50.0"),
                InsertAfter("inertia_roll_kgm2 =", "inertia_yaw_kgm2 = 50.0"),
            ],
            "launcher.inertia_kgm2",
            "NaN",
        ),
        case(
            "missing launcher inertia",
            &[Delete("inertia_kgm2 =")],
            &["launcher.inertia_pitch_kgm2", "missing"],
        ),
        range(
            "zero launcher mass",
            &[Replace("mass_kg =", "mass_kg = 0.0")],
            "launcher.mass_kg",
            "0",
        ),
        range(
            "zero guidance length",
            &[Replace("guidance_length_m =", "guidance_length_m = 0.0")],
            "rail.guidance_length_m",
            "0",
        ),
        range(
            "negative guidance length",
            &[Replace("guidance_length_m =", "guidance_length_m = -1.219")],
            "rail.guidance_length_m",
            "-1.219",
        ),
        case(
            "unknown free axis name",
            &[Replace("free_axes =", "free_axes = [\"pitch\", \"roll\"]")],
            &["launcher.free_axes", "'roll'", "allowed", "\"yaw\""],
        ),
        case(
            "duplicate free axis",
            &[Replace("free_axes =", "free_axes = [\"yaw\", \"yaw\"]")],
            &["launcher.free_axes", "'yaw'", "twice"],
        ),
        case(
            "unknown launcher kind",
            &[Replace("kind = \"pivot\"", "kind = \"tower\"")],
            &["launcher.kind", "'tower'", "allowed", "\"pivot\""],
        ),
        case(
            "tip-off length without tip-off pivot",
            &[InsertAfter("guidance_length_m =", "tipoff_length_m = 0.3")],
            &["rail.tipoff_pivot_from_nose_m", "missing", "rail.tipoff_length_m"],
        ),
        range(
            "tip-off pivot outside the body",
            &[
                InsertAfter("guidance_length_m =", "tipoff_length_m = 0.3"),
                InsertAfter("guidance_length_m =", "tipoff_pivot_from_nose_m = 9.0"),
            ],
            "rail.tipoff_pivot_from_nose_m",
            "9",
        ),
        range(
            "negative tip-off length",
            &[InsertAfter("guidance_length_m =", "tipoff_length_m = -0.3")],
            "rail.tipoff_length_m",
            "-0.3",
        ),
        case(
            "both spin_at_eog_hz and twist_m_per_rev",
            &[InsertAfter("spin_at_eog_hz =", "twist_m_per_rev = 2.7")],
            &["rail.twist_m_per_rev", "rail.spin_at_eog_hz", "not both"],
        ),
        case(
            "zero rail twist",
            &[Replace("spin_at_eog_hz =", "twist_m_per_rev = 0.0")],
            &["rail.twist_m_per_rev", "value 0", "not allowed"],
        ),
        range(
            "negative detent force",
            &[Replace("detent_force_n =", "detent_force_n = -1.0")],
            "rail.detent_force_n",
            "-1",
        ),
        case(
            "detent force above the peak thrust (found at simulation time)",
            &[Replace("detent_force_n =", "detent_force_n = 200000.0")],
            &["rail.detent_force_n", "200000", "peak thrust"],
        ),
        case(
            "detent force above the peak thrust on a straight rail",
            &[
                Replace("detent_force_n =", "detent_force_n = 200000.0"),
                Delete("spin_at_eog_hz ="),
            ],
            &["rail.detent_force_n", "200000", "peak thrust"],
        ),
        case(
            "spin at EOG no rail twist can give (found at simulation time)",
            &[Replace("spin_at_eog_hz =", "spin_at_eog_hz = 1000.0")],
            &["rail.spin_at_eog_hz", "1000 Hz"],
        ),
        // ---- environment, launch, end, integrator ----
        case(
            "unknown atmosphere",
            &[Replace("atmosphere =", "atmosphere = \"standard\"")],
            &[
                "environment.atmosphere",
                "'standard'",
                "allowed",
                "\"constant\"",
                "\"us1976\"",
            ],
        ),
        range(
            "zero density",
            &[Replace("density_kgm3 =", "density_kgm3 = 0.0")],
            "environment.density_kgm3",
            "0",
        ),
        range(
            "NaN temperature ignored by the standard atmosphere",
            &[
                Replace("atmosphere =", "atmosphere = \"us1976\""),
                Replace("temperature_k =", "temperature_k = nan"),
            ],
            "environment.temperature_k",
            "NaN",
        ),
        range(
            "NaN wind component",
            &[Replace("wind_mps =", "wind_mps = [0.0, nan, 0.0]")],
            "environment.wind_mps[1]",
            "NaN",
        ),
        case(
            "unknown gravity model",
            &[Replace("gravity =", "gravity = \"round\"")],
            &["environment.gravity", "'round'", "allowed", "\"flat\""],
        ),
        range(
            "elevation above 90 degrees",
            &[Replace("elevation_deg =", "elevation_deg = 95.0")],
            "launch.elevation_deg",
            "95",
        ),
        range(
            "elevation below -90 degrees",
            &[Replace("elevation_deg =", "elevation_deg = -91.0")],
            "launch.elevation_deg",
            "-91",
        ),
        range(
            "azimuth out of range",
            &[Replace("azimuth_deg =", "azimuth_deg = 400.0")],
            "launch.azimuth_deg",
            "400",
        ),
        case(
            "unknown end condition",
            &[Replace("condition =", "condition = \"apogee\"")],
            &["end.condition", "'apogee'", "allowed", "\"impact\""],
        ),
        range(
            "zero end time",
            &[Replace("time_s = 2.9", "time_s = 0.0")],
            "end.time_s",
            "0",
        ),
        range(
            "negative end time",
            &[Replace("time_s = 2.9", "time_s = -2.9")],
            "end.time_s",
            "-2.9",
        ),
        range(
            "end time beyond max_time_s",
            &[Replace("time_s = 2.9", "time_s = 700.0")],
            "end.time_s",
            "700",
        ),
        case(
            "end time missing for a time condition",
            &[Delete("time_s = 2.9")],
            &["end.time_s", "missing"],
        ),
        range(
            "NaN range ignored by a time condition",
            &[InsertAfter("time_s = 2.9", "range_m = nan")],
            "end.range_m",
            "NaN",
        ),
        case(
            "unknown integrator method",
            &[Replace("method =", "method = \"euler\"")],
            &["integrator.method", "'euler'", "allowed", "\"dopri5\""],
        ),
        case(
            "rk4 without a step",
            &[Replace("method =", "method = \"rk4\"")],
            &["integrator.rk4_step_s", "missing"],
        ),
        range(
            "rtol too large",
            &[Replace("rtol =", "rtol = 0.5")],
            "integrator.rtol",
            "0.5",
        ),
        range(
            "rtol zero",
            &[Replace("rtol =", "rtol = 0.0")],
            "integrator.rtol",
            "0",
        ),
        range(
            "negative atol",
            &[Replace("atol =", "atol = -1e-9")],
            "integrator.atol",
            "-1e-9",
        ),
        range(
            "zero max steps",
            &[InsertAfter("atol =", "max_steps = 0")],
            "integrator.max_steps",
            "0",
        ),
        // ---- command line ----
        Case {
            name: "nonexistent problem file",
            input: Input::Missing,
            args: &[],
            expect: vec!["does_not_exist.toml".into(), "cannot read".into()],
        },
        args_case(
            "--set an unknown key inside a table",
            &["--set", "rocket.masss_kg=1"],
            &["rocket.masss_kg", "unknown field"],
        ),
        args_case(
            "--set a key in an unknown table",
            &["--set", "rockett.mass_ignition_kg=1"],
            &["rockett.mass_ignition_kg", "no table 'rockett'"],
        ),
        args_case(
            "--set a non-number",
            &["--set", "rocket.mass_ignition_kg=heavy"],
            &["rocket.mass_ignition_kg", "heavy", "invalid type"],
        ),
        args_case(
            "--set without '='",
            &["--set", "rocket.mass_ignition_kg"],
            &["rocket.mass_ignition_kg", "KEY=VALUE"],
        ),
        args_case(
            "--set an empty key",
            &["--set", "=1"],
            &["not a dotted key"],
        ),
        args_case(
            "--set a string key",
            &["--set", "launcher.kind=1"],
            &["launcher.kind", "allowed: \"pivot\", \"vehicle\""],
        ),
        args_case(
            "--set an array key",
            &["--set", "launcher.free_axes=1"],
            &["launcher.free_axes", "expected a sequence"],
        ),
        args_case(
            "--set a table",
            &["--set", "rocket.thrust=1"],
            &["rocket.thrust", "is a table, not a number"],
        ),
        args_case(
            "--set NaN",
            &["--set", "rocket.mass_ignition_kg=nan"],
            &["rocket.mass_ignition_kg", "value NaN ", "allowed range"],
        ),
        args_case(
            "--set out of range",
            &["--set", "launch.elevation_deg=120"],
            &["launch.elevation_deg", "value 120 ", "allowed range"],
        ),
        args_case(
            "unknown command-line flag",
            &["--sett", "launch.elevation_deg=1"],
            &["--sett"],
        ),
    ];
    // TOML syntax errors: the message gives the file and the line of the error.
    v.push(Case {
        name: "duplicate key",
        input: Input::Edited(&[InsertAfter(
            "mass_ignition_kg =",
            "mass_ignition_kg = 100.0",
        )]),
        args: &[],
        expect: vec![
            "problem.toml".into(),
            "not valid TOML".into(),
            "duplicate key `mass_ignition_kg`".into(),
            format!("line {}", line_of("mass_ignition_kg =") + 1),
        ],
    });
    let line = line_of("mass_kg =");
    v.push(Case {
        name: "invalid TOML syntax",
        input: Input::Edited(&[Replace("mass_kg =", "mass_kg = = 146.0")]),
        args: &[],
        expect: vec![
            "problem.toml".into(),
            "not valid TOML".into(),
            format!("line {line}"),
        ],
    });
    v
}

#[test]
fn edit_helper_fails_loudly_on_a_bad_anchor() {
    let e = try_apply(GOOD, &[Replace("no_such_key =", "x = 1")]).unwrap_err();
    assert!(e.contains("matches no line"), "{e}");
    let e = try_apply(GOOD, &[Delete("time_s")]).unwrap_err();
    assert!(e.contains("matches 2 lines"), "{e}");
    let current = GOOD
        .lines()
        .find(|l| l.starts_with("rtol ="))
        .expect("the good file sets rtol");
    let e = try_apply(GOOD, &[Replace("rtol =", current)]).unwrap_err();
    assert!(e.contains("does not change"), "{e}");
    let ok = try_apply(GOOD, &[Replace("rtol =", "rtol = 1e-5")]).unwrap();
    assert!(ok.contains("\nrtol = 1e-5\n") && !ok.contains(&format!("\n{current}\n")));
}

#[test]
fn good_file_exits_0_and_writes_both_outputs() {
    let (output, entries) = run(None, false, &[]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "stderr: {stderr}");
    let names: Vec<&str> = entries.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["out.csv", "out.json", "problem.toml"],
        "{entries:?}"
    );
    for (name, len) in &entries {
        assert!(*len > 0, "{name} is empty");
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("wrote "), "stdout: {stdout}");
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
}

#[test]
fn bad_inputs_exit_2_name_the_field_and_write_nothing() {
    let cases = cases();
    assert!(cases.len() >= 25);
    // Every edit must apply (and change the file) before any binary runs.
    for c in &cases {
        if let Input::Edited(edits) = c.input {
            apply(GOOD, edits);
        }
    }
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    let workers = std::thread::available_parallelism().map_or(4, |n| n.get().min(8));
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(c) = cases.get(i) else { break };
                let f = check_case(c);
                failures.lock().unwrap().extend(f);
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    assert!(
        failures.is_empty(),
        "{} of {} bad-input cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
