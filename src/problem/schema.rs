//! The whole problem file as serde structs: units in the key names, unknown keys rejected,
//! every kind a serde enum. The launcher table is chosen by `launcher.kind` (default "pivot")
//! before the document is read, so that a schema error inside it still names its dotted field.

use serde::de::DeserializeOwned;
use serde::Deserialize;

use super::error::ProblemError;
use super::tables::dispersion::RawDispersion;
use super::tables::environment::RawEnvironment;
use super::tables::flight::{RawEnd, RawLaunch};
use super::tables::integrator::RawIntegrator;
use super::tables::launcher::{LauncherKind, RawLauncher, RawPivot, RawVehicle};
use super::tables::rail::RawRail;
use super::tables::rocket::{RawImperfections, RawRocket};
use super::tables::rounds::{RawSalvo, RawTubes};
use super::tables::sections::{RawAnalysis, RawDesign, RawReport};

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct RawDocument<L> {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    rocket: RawRocket,
    #[serde(default)]
    imperfections: RawImperfections,
    launcher: L,
    rail: RawRail,
    #[serde(default)]
    tubes: Option<RawTubes>,
    #[serde(default)]
    salvo: Option<RawSalvo>,
    #[serde(default)]
    environment: RawEnvironment,
    launch: RawLaunch,
    end: RawEnd,
    #[serde(default)]
    integrator: RawIntegrator,
    #[serde(default)]
    analysis: RawAnalysis,
    #[serde(default)]
    design: Option<RawDesign>,
    #[serde(default)]
    dispersion: Option<RawDispersion>,
    #[serde(default)]
    report: RawReport,
}

/// A problem file as written.
#[derive(Debug, Clone)]
pub struct RawProblem {
    pub name: Option<String>,
    pub description: Option<String>,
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

impl<L> RawDocument<L> {
    fn into_problem(
        self,
        kind: LauncherKind,
        launcher: impl FnOnce(L) -> RawLauncher,
    ) -> RawProblem {
        RawProblem {
            name: self.name,
            description: self.description,
            rocket: self.rocket,
            imperfections: self.imperfections,
            kind,
            launcher: launcher(self.launcher),
            rail: self.rail,
            tubes: self.tubes,
            salvo: self.salvo,
            environment: self.environment,
            launch: self.launch,
            end: self.end,
            integrator: self.integrator,
            analysis: self.analysis,
            design: self.design,
            dispersion: self.dispersion,
            report: self.report,
        }
    }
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
) -> ProblemError {
    let path = e.path().to_string();
    let inner = e.into_inner();
    let msg = unknown_variant(inner.message());
    let mut field = if path == "." { String::new() } else { path };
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

fn read<T: DeserializeOwned>(value: toml::Value, source: &str) -> Result<T, ProblemError> {
    serde_path_to_error::deserialize(value).map_err(|e| path_error(e, source))
}

/// Read a problem document.
pub fn deserialize(doc: &toml::Table, source: &str) -> Result<RawProblem, ProblemError> {
    for (old, new) in MOVED {
        if has_key(doc, old) {
            return Err(ProblemError::field(
                old,
                format!("{source}: this key is now {new} (one schema for every launcher: the rail keys are in [rail], the aim in [launch], the end of each flight in [end])"),
            ));
        }
    }
    let mut doc = doc.clone();
    let kind = match doc.get_mut("launcher") {
        Some(toml::Value::Table(l)) => match l.remove("kind") {
            Some(k) => {
                let mut t = toml::Table::new();
                t.insert("kind".to_string(), k);
                #[derive(Deserialize)]
                struct Kind {
                    kind: LauncherKind,
                }
                let mut wrapper = toml::Table::new();
                wrapper.insert("launcher".to_string(), toml::Value::Table(t));
                #[derive(Deserialize)]
                struct Wrapper {
                    launcher: Kind,
                }
                read::<Wrapper>(toml::Value::Table(wrapper), source)?
                    .launcher
                    .kind
            }
            None => LauncherKind::Pivot,
        },
        _ => LauncherKind::Pivot,
    };
    let value = toml::Value::Table(doc);
    Ok(match kind {
        LauncherKind::Pivot => {
            read::<RawDocument<RawPivot>>(value, source)?.into_problem(kind, RawLauncher::Pivot)
        }
        LauncherKind::Vehicle => {
            read::<RawDocument<RawVehicle>>(value, source)?.into_problem(kind, RawLauncher::Vehicle)
        }
    })
}
