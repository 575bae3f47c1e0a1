//! The whole problem file as serde structs: units in the key names, unknown keys rejected,
//! every kind a serde enum. The launcher table is chosen by `launcher.kind` (default "pivot")
//! before the document is read, so that a schema error inside it still names its dotted field.

use serde::de::DeserializeOwned;
use serde::Deserialize;

use super::error::{Errors, ProblemError};
use super::tables::dispersion::RawDispersion;
use super::tables::environment::RawEnvironment;
use super::tables::flight::{RawEnd, RawLaunch};
use super::tables::integrator::RawIntegrator;
use super::tables::launcher::{LauncherKind, RawLauncher, RawPivot, RawVehicle};
use super::tables::rail::RawRail;
use super::tables::rocket::{RawImperfections, RawRocket};
use super::tables::rounds::{RawSalvo, RawTubes};
use super::tables::sections::{RawAnalysis, RawDesign, RawReport};
use crate::model::flight_model::FlightModel;

/// The top-level keys of a problem file (each table read on its own, so that errors in
/// several tables are reported together).
const TOP_KEYS: [&str; 17] = [
    "name",
    "description",
    "model",
    "rocket",
    "imperfections",
    "launcher",
    "rail",
    "tubes",
    "salvo",
    "environment",
    "launch",
    "end",
    "integrator",
    "analysis",
    "design",
    "dispersion",
    "report",
];

/// `model`: "6dof" (the default) or "3dof" (planar).
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
enum RawModel {
    #[serde(rename = "6dof")]
    SixDof,
    #[serde(rename = "3dof")]
    ThreeDof,
}

impl From<RawModel> for FlightModel {
    fn from(m: RawModel) -> FlightModel {
        match m {
            RawModel::SixDof => FlightModel::SixDof,
            RawModel::ThreeDof => FlightModel::Planar,
        }
    }
}

/// A problem file as written.
#[derive(Debug, Clone)]
pub struct RawProblem {
    pub name: Option<String>,
    pub description: Option<String>,
    /// `model`: the free-flight equations.
    pub model: FlightModel,
    pub rocket: RawRocket,
    pub imperfections: RawImperfections,
    pub kind: LauncherKind,
    pub launcher: RawLauncher,
    pub rail: RawRail,
    pub tubes: Option<RawTubes>,
    pub salvo: Option<RawSalvo>,
    pub environment: RawEnvironment,
    pub launch: RawLaunch,
    pub end: RawEnd,
    pub integrator: RawIntegrator,
    pub analysis: RawAnalysis,
    pub design: Option<RawDesign>,
    pub dispersion: Option<RawDispersion>,
    pub report: RawReport,
}

/// Keys that moved when the single-rocket and salvo schemas became one: (old key, new key).
const MOVED: [(&str, &str); 12] = [
    ("launcher.detent_force_n", "rail.detent_force_n"),
    ("launcher.guidance_length_m", "rail.guidance_length_m"),
    ("launcher.spin_at_eog_hz", "rail.spin_at_eog_hz"),
    ("launcher.twist_m_per_rev", "rail.twist_m_per_rev"),
    ("launcher.roll_at_eog_rad", "rail.roll_at_eog_rad"),
    ("launcher.tipoff_length_m", "rail.tipoff_length_m"),
    (
        "launcher.tipoff_pivot_from_nose_m",
        "rail.tipoff_pivot_from_nose_m",
    ),
    ("launcher.elevation_deg", "launch.elevation_deg"),
    ("launcher.azimuth_deg", "launch.azimuth_deg"),
    ("rail.spin_at_launch_hz", "rail.spin_at_eog_hz"),
    ("salvo.fly_to_impact", "end.condition = \"impact\""),
    ("salvo.max_flight_time_s", "end.max_time_s"),
];

fn has_key(doc: &toml::Table, dotted: &str) -> bool {
    let mut t = doc;
    let parts: Vec<&str> = dotted.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        match t.get(*p) {
            Some(toml::Value::Table(next)) => t = next,
            _ => return false,
        }
    }
    t.contains_key(parts[parts.len() - 1])
}

/// A schema error naming the dotted field.
pub(crate) fn path_error(
    e: serde_path_to_error::Error<toml::de::Error>,
    source: &str,
    prefix: &str,
) -> ProblemError {
    let path = e.path().to_string();
    let inner = e.into_inner();
    let msg = allowed_hint(&unknown_variant(inner.message()));
    let mut field = match (path.as_str(), prefix) {
        (".", p) => p.to_string(),
        (p, "") => p.to_string(),
        (p, pre) if p.starts_with('[') => format!("{pre}{p}"),
        (p, pre) => format!("{pre}.{p}"),
    };
    // For a missing field serde reports the enclosing table; name the field itself.
    if let Some(name) = msg
        .strip_prefix("missing field `")
        .and_then(|rest| rest.split_once('`'))
        .map(|(name, _)| name)
    {
        field = if field.is_empty() {
            name.to_string()
        } else {
            format!("{field}.{name}")
        };
    }
    ProblemError::field(&field, format!("{source}: {msg}"))
}

/// serde's type errors with what is allowed: a count is a whole number, an untagged choice
/// lists its forms.
fn allowed_hint(msg: &str) -> String {
    const UNTAGGED: [(&str, &str); 3] = [
        (
            "untagged enum RawStrip",
            "allowed: true or \"static\", \"linear\", false or \"none\"",
        ),
        (
            "untagged enum RawOrder",
            "allowed: \"report\", or a list of tube numbers",
        ),
        (
            "untagged enum RawCoefficient",
            "allowed: one number, or a list of numbers, one per Mach breakpoint",
        ),
    ];
    if let Some((_, allowed)) = UNTAGGED.iter().find(|(name, _)| msg.contains(name)) {
        return format!("{msg} ({allowed})");
    }
    for (expected, allowed) in [
        ("expected u64", "allowed: a whole number ≥ 0"),
        ("expected u32", "allowed: a whole number ≥ 0"),
        ("expected usize", "allowed: a whole number ≥ 0"),
        ("expected i64", "allowed: a whole number"),
        ("expected f64", "allowed: a number"),
        ("expected a boolean", "allowed: true or false"),
    ] {
        if msg.contains(expected) {
            return format!("{msg} ({allowed})");
        }
    }
    msg.to_string()
}

/// serde's "unknown variant `x`, expected `a` or `b`" in the project's words:
/// "'x' is not allowed (allowed: "a", "b")".
fn unknown_variant(msg: &str) -> String {
    let Some(rest) = msg.strip_prefix("unknown variant `") else {
        return msg.to_string();
    };
    let Some((name, expected)) = rest.split_once("`, expected ") else {
        return msg.to_string();
    };
    let allowed: Vec<String> = expected
        .trim_start_matches("one of ")
        .split(['`'])
        .map(str::trim)
        .filter(|s| !s.is_empty() && *s != "," && *s != "or")
        .map(|s| format!("\"{s}\""))
        .collect();
    format!("'{name}' is not allowed (allowed: {})", allowed.join(", "))
}

fn read<T: DeserializeOwned>(
    value: toml::Value,
    source: &str,
    at: &str,
) -> Result<T, ProblemError> {
    serde_path_to_error::deserialize(value).map_err(|e| path_error(e, source, at))
}

/// The top-level table `key`: `Ok(None)` when the file does not give it.
fn section<T: DeserializeOwned>(
    doc: &toml::Table,
    key: &str,
    source: &str,
) -> Result<Option<T>, ProblemError> {
    doc.get(key)
        .map(|v| read::<T>(v.clone(), source, key).map_err(|e| with_variants::<T>(e, v, key)))
        .transpose()
}

/// A value of the wrong type where the schema wants one of several names (an enum) says
/// which names: the table is read again with a name no enum has at that field, and serde's
/// "unknown variant" answer lists them.
fn with_variants<T: DeserializeOwned>(
    e: ProblemError,
    value: &toml::Value,
    key: &str,
) -> ProblemError {
    if !e.message().contains("invalid type") {
        return e;
    }
    let field = e.field_name().to_string();
    let Some(rel) = field.strip_prefix(&format!("{key}.")) else {
        return e;
    };
    if rel.contains('[') {
        return e;
    }
    let mut probe = value.clone();
    let mut t = &mut probe;
    let parts: Vec<&str> = rel.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        match t.get_mut(*p) {
            Some(next) => t = next,
            None => return e,
        }
    }
    let Some(table) = t.as_table_mut() else {
        return e;
    };
    table.insert(
        parts[parts.len() - 1].to_string(),
        toml::Value::String("\u{1}".into()),
    );
    match serde_path_to_error::deserialize::<_, T>(probe) {
        Err(p) if p.path().to_string() == rel => {
            let m = unknown_variant(p.inner().message());
            match m.split_once("(allowed: ") {
                Some((_, allowed)) => {
                    e.with_note(&format!("allowed: {}", allowed.trim_end_matches(')')))
                }
                None => e,
            }
        }
        _ => e,
    }
}

/// A table the file must give.
fn required<T: DeserializeOwned>(
    doc: &toml::Table,
    key: &str,
    source: &str,
) -> Result<T, ProblemError> {
    section(doc, key, source)?.ok_or_else(|| {
        ProblemError::field(
            key,
            format!("{source}: missing field `{key}` (the [{key}] table is required)"),
        )
    })
}

/// A table with defaults for every key.
fn defaulted<T: DeserializeOwned + Default>(
    doc: &toml::Table,
    key: &str,
    source: &str,
) -> Result<T, ProblemError> {
    Ok(section(doc, key, source)?.unwrap_or_default())
}

/// Read a problem document: every table on its own, and the errors of all of them together.
pub fn deserialize(doc: &toml::Table, source: &str) -> Result<RawProblem, ProblemError> {
    let mut errs = Errors::default();
    for (old, new) in MOVED {
        if has_key(doc, old) {
            errs.push(ProblemError::field(
                old,
                format!("{source}: this key is now {new} (one schema for every launcher: the rail keys are in [rail], the aim in [launch], the end of each flight in [end])"),
            ));
        }
    }
    for k in doc.keys() {
        if !TOP_KEYS.contains(&k.as_str()) {
            let expected: Vec<String> = TOP_KEYS.iter().map(|t| format!("`{t}`")).collect();
            errs.push(ProblemError::field(
                k,
                format!(
                    "{source}: unknown field `{k}`, expected one of {}",
                    expected.join(", ")
                ),
            ));
        }
    }
    let mut launcher_table = doc.get("launcher").cloned();
    let kind = match launcher_table.as_mut() {
        Some(toml::Value::Table(l)) => match l.remove("kind") {
            Some(k) => {
                #[derive(Deserialize)]
                struct Kind {
                    kind: LauncherKind,
                }
                let mut t = toml::Table::new();
                t.insert("kind".to_string(), k);
                let t = toml::Value::Table(t);
                errs.take(
                    read::<Kind>(t.clone(), source, "launcher")
                        .map_err(|e| with_variants::<Kind>(e, &t, "launcher")),
                )
                .map(|k| k.kind)
            }
            None => Some(LauncherKind::Pivot),
        },
        _ => Some(LauncherKind::Pivot),
    };
    let launcher = match (kind, launcher_table) {
        (None, _) => None,
        (Some(_), None) => errs.take(Err(ProblemError::field(
            "launcher",
            format!("{source}: missing field `launcher` (the [launcher] table is required)"),
        ))),
        (Some(LauncherKind::Pivot), Some(v)) => errs
            .take(
                read::<RawPivot>(v.clone(), source, "launcher")
                    .map_err(|e| with_variants::<RawPivot>(e, &v, "launcher")),
            )
            .map(RawLauncher::Pivot),
        (Some(LauncherKind::Vehicle), Some(v)) => errs
            .take(
                read::<RawVehicle>(v.clone(), source, "launcher")
                    .map_err(|e| with_variants::<RawVehicle>(e, &v, "launcher")),
            )
            .map(RawLauncher::Vehicle),
    };
    let name = errs.take(section::<String>(doc, "name", source));
    let description = errs.take(section::<String>(doc, "description", source));
    let model = errs.take(
        section::<RawModel>(doc, "model", source)
            .map(|m| m.map_or(FlightModel::SixDof, FlightModel::from)),
    );
    let rocket = errs.take(required::<RawRocket>(doc, "rocket", source));
    let imperfections = errs.take(defaulted::<RawImperfections>(doc, "imperfections", source));
    let rail = errs.take(required::<RawRail>(doc, "rail", source));
    let tubes = errs.take(section::<RawTubes>(doc, "tubes", source));
    let salvo = errs.take(section::<RawSalvo>(doc, "salvo", source));
    let environment = errs.take(defaulted::<RawEnvironment>(doc, "environment", source));
    let launch = errs.take(required::<RawLaunch>(doc, "launch", source));
    let end = errs.take(required::<RawEnd>(doc, "end", source));
    let integrator = errs.take(defaulted::<RawIntegrator>(doc, "integrator", source));
    let analysis = errs.take(defaulted::<RawAnalysis>(doc, "analysis", source));
    let design = errs.take(section::<RawDesign>(doc, "design", source));
    let dispersion = errs.take(section::<RawDispersion>(doc, "dispersion", source));
    let report = errs.take(defaulted::<RawReport>(doc, "report", source));
    if !errs.is_empty() {
        return errs.finish(None);
    }
    let all = (|| {
        Some(RawProblem {
            name: name?,
            description: description?,
            model: model?,
            rocket: rocket?,
            imperfections: imperfections?,
            kind: kind?,
            launcher: launcher?,
            rail: rail?,
            tubes: tubes?,
            salvo: salvo?,
            environment: environment?,
            launch: launch?,
            end: end?,
            integrator: integrator?,
            analysis: analysis?,
            design: design?,
            dispersion: dispersion?,
            report: report?,
        })
    })();
    errs.finish(all)
}
