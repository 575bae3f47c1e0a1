//! Problem files: the TOML schema (unknown keys rejected, every kind a serde enum), `base =`
//! overlays, dotted-key setting, and validation into a [`Scenario`] — one table at a time
//! (`tables`), every error naming the dotted field, the value and the allowed range. Units are
//! converted here and only here (degrees → radians).
//!
//! A problem is kept as a TOML document so that a sweep or the optimiser can set any numeric
//! key by its dotted name ([`ProblemDoc::with`]) and re-validate.

mod check;
pub mod error;
mod planar;
pub(crate) mod schema;
pub(crate) mod tables;
pub mod warnings;

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::model::dispersion::{DispersionSpec, KeyTolerance};
use crate::model::launcher::LauncherModel;
use crate::model::rounds::Tube;
use crate::model::scenario::Scenario;
use check::{check, closed};
pub use error::ProblemError;
use error::{Errors, R};
use schema::RawProblem;
use tables::dispersion::{key_distribution, key_tolerance, RawKey};
use tables::launcher::RawLauncher;
pub use tables::sections::{
    AnalysisSection, AngleUnit, DesignBasis, DesignSection, DesignVariable, RawConstraints,
    RawReport as ReportSection, DEFAULT_CONSTRAINT_PERCENTILE,
};

/// A parsed, not yet validated problem document.
#[derive(Clone, Debug)]
pub struct ProblemDoc {
    value: toml::Table,
    /// Directory of the problem file (relative paths such as `eng_file` resolve against it).
    base_dir: PathBuf,
    source: String,
    /// The files this document was read from besides its own: its `base` chain.
    bases: Vec<PathBuf>,
    /// The dotted keys the problem file itself writes (not inherited from a base).
    own_keys: Vec<String>,
}

/// A validated problem: the scenario, and the analysis and design sections.
#[derive(Clone, Debug)]
pub struct Problem {
    pub name: String,
    pub description: String,
    pub scenario: Scenario,
    pub analysis: AnalysisSection,
    /// The `[design]` section, when the problem is to be solved.
    pub design: Option<DesignSection>,
    /// The `[dispersion]` section, when the problem has tolerances to draw (Monte Carlo).
    pub dispersion: Option<DispersionSpec>,
    /// How reports show results (`[report]`).
    pub report: ReportSection,
    /// Doubtful-but-legal input, each naming its dotted field (`problem::warnings`).
    pub warnings: Vec<String>,
}

impl ProblemDoc {
    /// Load a problem file. A top-level `base = "other.toml"` (relative to this file) loads that
    /// problem first and overlays this file's tables on it, key by key — a variation of a
    /// bundled problem needs only the keys it changes.
    pub fn load(path: &Path) -> Result<ProblemDoc, ProblemError> {
        Self::load_chain(path, &mut Vec::new())
    }

    /// Every file the run reads besides the problem file itself: the `base` chain and a
    /// thrust `.eng` file (outputs must not overwrite any of them).
    pub fn inputs(&self) -> Vec<PathBuf> {
        let mut v = self.bases.clone();
        if let Some(toml::Value::String(f)) = self.get_value("rocket.thrust.eng_file") {
            v.push(self.base_dir.join(f));
        }
        // Each stage's motor file too.
        if let Some(toml::Value::Array(stages)) = self.get_value("rocket.stages") {
            for st in stages {
                if let Some(toml::Value::String(f)) =
                    st.get("thrust").and_then(|t| t.get("eng_file"))
                {
                    v.push(self.base_dir.join(f));
                }
            }
        }
        v
    }

    /// Load `path` and its `base` chain; `chain` holds the files above it (a file that bases
    /// on one of them is a cycle, reported once with the whole chain).
    fn load_chain(path: &Path, chain: &mut Vec<PathBuf>) -> Result<ProblemDoc, ProblemError> {
        let depth = chain.len();
        // A problem file is a few kilobytes; more than 16 MB is refused.
        let text = read_limited(path)
            .map_err(|e| ProblemError::file(path, format!("cannot read the problem file: {e}")))?;
        let base_dir = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        let mut doc = ProblemDoc::parse(&text, &base_dir, &path.display().to_string())?;
        let base = match doc.value.remove("base") {
            None => return Ok(doc),
            Some(toml::Value::String(b)) => b,
            Some(other) => {
                return Err(ProblemError::field(
                    "base",
                    format!(
                        "{}: is a {}, not a file name",
                        path.display(),
                        other.type_str()
                    ),
                ))
            }
        };
        let me = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        let next = base_dir.join(&base);
        let next_id = next.canonicalize().unwrap_or_else(|_| next.clone());
        chain.push(me);
        if chain.contains(&next_id) {
            let names: Vec<String> = chain
                .iter()
                .chain(std::iter::once(&next_id))
                .map(|p| p.display().to_string())
                .collect();
            return Err(ProblemError::field(
                "base",
                format!("the base files form a cycle: {}", names.join(" → ")),
            ));
        }
        if depth >= 8 {
            return Err(ProblemError::field(
                "base",
                format!(
                    "{}: more than 8 nested base files (allowed: at most 8)",
                    path.display()
                ),
            ));
        }
        let mut merged = match Self::load_chain(&next, chain) {
            Ok(m) => m,
            // An error further down the chain already says where it is.
            Err(e) if depth > 0 || e.field_name() == "base" => return Err(e),
            Err(e) => {
                return Err(ProblemError::field(
                    "base",
                    format!("{}: base '{base}': {e}", path.display()),
                ))
            }
        };
        overlay(&mut merged.value, doc.value);
        merged.source = doc.source;
        merged.own_keys = doc.own_keys;
        merged.bases.push(next);
        Ok(merged)
    }

    pub fn parse(text: &str, base_dir: &Path, source: &str) -> Result<ProblemDoc, ProblemError> {
        let value: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let at = match e.span() {
                Some(span) => {
                    let mut end = span.start.min(text.len());
                    while !text.is_char_boundary(end) {
                        end -= 1;
                    }
                    let before = &text[..end];
                    let line = before.matches('\n').count() + 1;
                    let column = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
                    format!(" at line {line}, column {column}")
                }
                None => String::new(),
            };
            let what = e.message().trim().replace('\n', "; ");
            ProblemError::File {
                message: format!("{source}: not valid TOML{at}: {what}"),
            }
        })?;
        let own_keys = dotted_keys(&value, "");
        Ok(ProblemDoc {
            value,
            base_dir: base_dir.to_path_buf(),
            source: source.to_string(),
            bases: Vec::new(),
            own_keys,
        })
    }

    /// Set a numeric key by its dotted name (e.g. `launcher.frequency_hz`), creating it in an
    /// existing table if absent (the schema then decides whether it is allowed).
    pub fn set(&mut self, key: &str, x: f64) -> Result<(), ProblemError> {
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(ProblemError::field(
                key,
                format!("'{key}' is not a dotted key"),
            ));
        }
        let mut table = &mut self.value;
        for (i, p) in parts[..parts.len() - 1].iter().enumerate() {
            if table.get(*p).is_none() && optional_table(&parts[..=i]) {
                table.insert(p.to_string(), toml::Value::Table(toml::Table::new()));
            }
            table = match descend(table, p) {
                Some(toml::Value::Table(t)) => t,
                Some(_) => {
                    return Err(ProblemError::field(key, format!("'{p}' is not a table")));
                }
                None => {
                    return Err(ProblemError::field(
                        key,
                        format!("no table '{p}' in the problem"),
                    ))
                }
            };
        }
        let leaf = parts[parts.len() - 1];
        match table.get(leaf) {
            // A count stays an integer when the new value is whole.
            Some(toml::Value::Integer(_)) if x.fract() == 0.0 && x.abs() < 9.0e15 => {
                table.insert(leaf.to_string(), toml::Value::Integer(x as i64));
                Ok(())
            }
            None | Some(toml::Value::Float(_)) | Some(toml::Value::Integer(_)) => {
                table.insert(leaf.to_string(), toml::Value::Float(x));
                Ok(())
            }
            Some(other) => {
                let kind = other.type_str();
                let article = if kind.starts_with(['a', 'e', 'i', 'o', 'u']) {
                    "an"
                } else {
                    "a"
                };
                Err(ProblemError::field(
                    key,
                    format!("is {article} {kind}, not a number"),
                ))
            }
        }
    }

    /// Set any key (string, array, table) by its dotted name — for studies that switch a
    /// modelling option such as `launcher.frequency_basis`. The schema decides on validation.
    pub fn set_value(&mut self, key: &str, value: toml::Value) -> Result<(), ProblemError> {
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(ProblemError::field(
                key,
                format!("'{key}' is not a dotted key"),
            ));
        }
        let mut table = &mut self.value;
        for (i, p) in parts[..parts.len() - 1].iter().enumerate() {
            if table.get(*p).is_none() && optional_table(&parts[..=i]) {
                table.insert(p.to_string(), toml::Value::Table(toml::Table::new()));
            }
            table = match descend(table, p) {
                Some(toml::Value::Table(t)) => t,
                _ => {
                    return Err(ProblemError::field(
                        key,
                        format!("no table '{p}' in the problem"),
                    ))
                }
            };
        }
        table.insert(parts[parts.len() - 1].to_string(), value);
        if !self.own_keys.iter().any(|k| k == key) {
            self.own_keys.push(key.to_string());
        }
        Ok(())
    }

    /// Set a key to any TOML value (`--set KEY=VALUE`): numbers as [`ProblemDoc::set`] (a
    /// count stays an integer, a float key stays a float), anything else as
    /// [`ProblemDoc::set_value`]. The schema decides on validation.
    pub fn set_toml(&mut self, key: &str, value: toml::Value) -> Result<(), ProblemError> {
        let over_array = matches!(self.get_value(key), Some(toml::Value::Array(_)));
        // A number over a name (an enum key): set as given, for the schema to say which names
        // the key takes.
        if matches!(self.get_value(key), Some(toml::Value::String(_)))
            && matches!(value, toml::Value::Float(_) | toml::Value::Integer(_))
        {
            return self.set_value(key, value);
        }
        match value {
            // One number in place of a table (a coefficient constant over Mach): the schema
            // decides whether the key takes either form.
            v @ (toml::Value::Float(_) | toml::Value::Integer(_)) if over_array => {
                self.set_value(key, v)
            }
            toml::Value::Float(x) => self.set(key, x),
            toml::Value::Integer(i) => {
                let is_float = matches!(self.get_value(key), Some(toml::Value::Float(_)));
                if is_float {
                    self.set(key, i as f64)
                } else {
                    // Reject non-table parents the same way `set` does.
                    self.set(key, i as f64)?;
                    self.set_value(key, toml::Value::Integer(i))
                }
            }
            other => self.set_value(key, other),
        }
    }

    /// The value of a key as written (after any `base` overlay).
    pub fn get_value(&self, key: &str) -> Option<&toml::Value> {
        let parts: Vec<&str> = key.split('.').collect();
        let mut table = &self.value;
        for p in &parts[..parts.len().saturating_sub(1)] {
            table = table.get(*p)?.as_table()?;
        }
        table.get(*parts.last()?)
    }

    /// Remove a key (so that its default applies); absent keys are fine.
    pub fn remove(&mut self, key: &str) {
        let parts: Vec<&str> = key.split('.').collect();
        let mut table = &mut self.value;
        for p in &parts[..parts.len() - 1] {
            table = match table.get_mut(*p) {
                Some(toml::Value::Table(t)) => t,
                _ => return,
            };
        }
        table.remove(parts[parts.len() - 1]);
    }

    /// A copy with one numeric key changed.
    pub fn with(&self, key: &str, x: f64) -> Result<ProblemDoc, ProblemError> {
        let mut d = self.clone();
        d.set(key, x)?;
        Ok(d)
    }

    /// Read a numeric key (after defaults are not applied: only what the file says).
    pub fn get(&self, key: &str) -> Option<f64> {
        let mut v: Option<&toml::Value> = None;
        let mut table = &self.value;
        for (i, p) in key.split('.').enumerate() {
            let next = table.get(p)?;
            if i + 1 == key.split('.').count() {
                v = Some(next);
            } else {
                table = next.as_table()?;
            }
        }
        match v? {
            toml::Value::Float(f) => Some(*f),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        }
    }

    pub fn validate(&self) -> Result<Problem, ProblemError> {
        let raw = schema::deserialize(&self.value, &self.source)?;
        let (mut problem, keys) = build(raw, &self.base_dir)?;
        problem
            .warnings
            .extend(warnings::ignored_keys(&problem.scenario, &self.own_keys));
        if let Some(spec) = problem.dispersion.as_mut() {
            spec.keys = self.key_tolerances(&keys)?;
        }
        Ok(problem)
    }

    /// The generic keys of `[dispersion]`: each must be a number set in the file, not a count,
    /// and every value its distribution can draw must be one the problem accepts — checked by
    /// validating the problem at both ends of the draw's support (an unbounded normal is
    /// probed at ±1e300: a key with an allowed range needs a bounded distribution).
    fn key_tolerances(&self, keys: &[RawKey]) -> Result<Vec<KeyTolerance>, ProblemError> {
        let mut probe = self.clone();
        probe.value.remove("dispersion");
        let mut out: Vec<KeyTolerance> = Vec::with_capacity(keys.len());
        for (i, k) in keys.iter().enumerate() {
            let field = format!("dispersion.key[{i}].key");
            let d = key_distribution(i, k)?;
            let top = k.key.split('.').next().unwrap_or("");
            if matches!(
                top,
                "dispersion" | "design" | "analysis" | "report" | "name" | "description"
            ) {
                return Err(ProblemError::field(
                    &field,
                    format!(
                        "'{}' is not a physical input of the scenario and cannot be drawn",
                        k.key
                    ),
                ));
            }
            if out.iter().any(|t| t.key == k.key) {
                return Err(ProblemError::field(
                    &field,
                    format!("'{}' is drawn twice (each key at most once)", k.key),
                ));
            }
            let nominal = match self.get_value(&k.key) {
                Some(toml::Value::Float(x)) => *x,
                Some(toml::Value::Integer(_)) => {
                    return Err(ProblemError::field(
                        &field,
                        format!("'{}' is a count (an integer) and cannot be drawn from a continuous distribution", k.key),
                    ))
                }
                Some(other) => {
                    return Err(ProblemError::field(
                        &field,
                        format!("'{}' is a {}, not a number", k.key, other.type_str()),
                    ))
                }
                None => {
                    return Err(ProblemError::field(
                        &field,
                        format!("'{}' is not set in the problem (a key drawn about its nominal value must be given in the file)", k.key),
                    ))
                }
            };
            let (lo, hi) = d.support();
            for (end, dv) in [("lower", lo), ("upper", hi)] {
                let dv = dv.clamp(-1e300, 1e300);
                let v = nominal + dv;
                probe.with(&k.key, v)?.validate().map_err(|e| {
                    let unbounded = if dv.abs() >= 1e300 {
                        " — a normal draw is unbounded: use distribution = \"truncated_normal\" (or uniform) with low and high inside the allowed range"
                    } else {
                        ""
                    };
                    ProblemError::field(
                        &format!("dispersion.key[{i}]"),
                        format!(
                            "{} = {} (nominal) {} draw {} = {}: the problem rejects it ({e}){unbounded}",
                            k.key,
                            check::num(nominal),
                            if dv < 0.0 { "−" } else { "+" },
                            if dv.abs() >= 1e300 { "∞".to_string() } else { check::num(dv.abs()) },
                            end_value(v, dv),
                        ) + &format!(" [{end} end of the draw's support]"),
                    )
                })?;
            }
            out.push(key_tolerance(&k.key, nominal, d));
        }
        Ok(out)
    }

    pub fn source(&self) -> &str {
        &self.source
    }

    /// SHA-256 (hex) of the document as it will be validated — after `base` overlays and
    /// `--set` — in canonical TOML form (keys sorted), with the program version: two runs with
    /// the same hash fly the same scenario. Files the document names (an `.eng` motor) enter
    /// by name only.
    pub fn hash(&self) -> String {
        use sha2::{Digest, Sha256};
        let text = toml::to_string(&self.value).unwrap_or_default();
        let mut h = Sha256::new();
        h.update(env!("CARGO_PKG_VERSION").as_bytes());
        h.update([0u8]);
        h.update(text.as_bytes());
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// The largest problem file read, bytes.
pub const MAX_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// A text file of at most [`MAX_FILE_BYTES`], read without trusting its reported size (a
/// device such as /dev/zero reports none and never ends).
pub(crate) fn read_limited(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let f = std::fs::File::open(path)?;
    if f.metadata()?.is_dir() {
        return Err(std::io::Error::other("it is a directory"));
    }
    let mut bytes = Vec::new();
    f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(std::io::Error::other(format!(
            "it is larger than {MAX_FILE_BYTES} bytes (the most a problem or motor file may be)"
        )));
    }
    String::from_utf8(bytes).map_err(|_| std::io::Error::other("it is not UTF-8 text"))
}

/// Tables a problem may leave out, which `--set` creates when it sets one of their keys (a
/// misspelt table is still an error).
const OPTIONAL_TABLES: [&str; 12] = [
    "report",
    "rocket.parachute",
    "rocket.mass_history",
    "rocket.tvc",
    "analysis",
    "imperfections",
    "integrator",
    "environment",
    "design.montecarlo",
    "design.constraints",
    "salvo.imperfections",
    "salvo.impingement",
];

/// The value under `p` in `table`: a key, or `name[i]`, entry i of an array of tables (e.g.
/// `rocket.stages[1].propellant_kg`).
fn descend<'a>(table: &'a mut toml::Table, p: &str) -> Option<&'a mut toml::Value> {
    if let Some((name, rest)) = p.split_once('[') {
        let i: usize = rest.strip_suffix(']')?.parse().ok()?;
        match table.get_mut(name)? {
            toml::Value::Array(a) => a.get_mut(i),
            _ => None,
        }
    } else {
        table.get_mut(p)
    }
}

/// Whether the dotted path `parts` names an optional table.
fn optional_table(parts: &[&str]) -> bool {
    OPTIONAL_TABLES.contains(&parts.join(".").as_str())
}

/// `s` with every control character written as its escape (`\u{1b}`, `\r`, `\n`).
fn printable(s: &str) -> String {
    s.chars()
        .map(|c| {
            // Control characters, and the invisible ones that reorder or break a line
            // (bidirectional overrides, line separators, zero-width marks).
            if c.is_control()
                || matches!(c, '\u{200b}'..='\u{200f}' | '\u{2028}'..='\u{202e}' | '\u{2060}'..='\u{2069}' | '\u{feff}')
            {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// Every dotted key of a table (tables of tables flattened; arrays are leaves).
fn dotted_keys(t: &toml::Table, prefix: &str) -> Vec<String> {
    let mut v = Vec::new();
    for (k, val) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match val {
            toml::Value::Table(sub) => v.extend(dotted_keys(sub, &key)),
            _ => v.push(key),
        }
    }
    v
}

/// Overlay `top` on `base`: tables merge recursively, every other value replaces.
fn overlay(base: &mut toml::Table, top: toml::Table) {
    for (k, v) in top {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t)) => overlay(b, t),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

impl Problem {
    pub fn load(path: &Path) -> Result<Problem, ProblemError> {
        ProblemDoc::load(path)?.validate()
    }
}

/// A probed value as written in a message.
fn end_value(v: f64, dv: f64) -> String {
    if dv.abs() >= 1e300 {
        if dv < 0.0 {
            "−∞".to_string()
        } else {
            "∞".to_string()
        }
    } else {
        check::num(v)
    }
}

/// Validate every table into the scenario (and `[dispersion]` but for its generic keys,
/// returned for [`ProblemDoc::validate`] to check against the document).
fn build(p: RawProblem, base_dir: &Path) -> Result<(Problem, Vec<RawKey>), ProblemError> {
    // Every table is checked, and the errors of all of them reported together; a table whose
    // inputs failed is skipped (its errors would only repeat theirs).
    let mut errs = Errors::default();
    if p.model == crate::model::flight_model::FlightModel::Planar {
        errs.take(planar::check(&p));
    }
    let imperfection = errs.take(tables::rocket::imperfection(&p.imperfections));
    let rocket = errs.take(tables::rocket::build(
        p.rocket,
        imperfection.unwrap_or_default(),
        base_dir,
    ));
    let launch = errs.take(tables::flight::launch(&p.launch, p.kind));
    let rail = rocket
        .as_ref()
        .and_then(|r| errs.take(tables::rail::build(&p.rail, r)));
    let env = errs.take(tables::environment::build(p.environment));
    let end = errs.take(tables::flight::end(&p.end));
    let integrator = errs.take(tables::integrator::build(p.integrator));
    let analysis = errs.take(tables::sections::analysis(&p.analysis));
    let design = errs.take(p.design.as_ref().map(tables::sections::design).transpose());
    let dispersion = errs.take(match &p.dispersion {
        Some(d) => tables::dispersion::build(d).map(|(spec, keys)| (Some(spec), keys)),
        None => Ok((None, Vec::new())),
    });
    if let (Some(launch), Some(env)) = (&launch, &env) {
        errs.take(ground_start(launch, env, &p.end));
    }
    let placed = match (&rocket, &rail) {
        (Some(rocket), Some(rail)) => errs.take(place_rounds(
            &p.launcher,
            p.tubes.as_ref(),
            p.salvo.as_ref(),
            rocket,
            rail,
        )),
        _ => None,
    };
    let launcher = match (&rocket, &launch, &placed) {
        (Some(rocket), Some(launch), Some((rounds, first_cg_from_pivot))) => {
            let nominal = rocket.without_imperfections();
            let carried: Vec<_> = rounds
                .tubes
                .iter()
                .map(|t| t.carried_rocket(&nominal))
                .collect();
            errs.take(match &p.launcher {
                RawLauncher::Pivot(l) => tables::launcher::pivot(l, rocket, *first_cg_from_pivot)
                    .map(LauncherModel::Pivot),
                RawLauncher::Vehicle(l) => {
                    tables::launcher::vehicle(l, launch.elevation_rad, &carried)
                        .map(LauncherModel::Vehicle)
                }
            })
        }
        _ => None,
    };
    let all = (|| {
        Some((
            rocket?,
            launch?,
            rail?,
            env?,
            end?,
            integrator?,
            analysis?,
            design?,
            dispersion?,
            placed?,
            launcher?,
        ))
    })();
    let (
        rocket,
        launch,
        rail,
        env,
        (end, max_time_s),
        integrator,
        analysis,
        design,
        (dispersion, keys),
        (rounds, _),
        launcher,
    ) = errs.finish(all)?;
    let mut problem = Problem {
        // Untrusted text reaches terminals and reports: control characters (an escape
        // sequence, a carriage return) are shown escaped, never sent raw.
        name: printable(&p.name.unwrap_or_else(|| "unnamed".to_string())),
        description: printable(&p.description.unwrap_or_default()),
        scenario: Scenario {
            rocket,
            start_in_equilibrium: p.launcher.start_in_equilibrium(),
            launcher,
            rounds,
            env,
            launch,
            rail,
            end,
            max_time_s,
            integrator,
            model: p.model,
        },
        analysis,
        design,
        dispersion,
        report: p.report,
        warnings: Vec::new(),
    };
    problem.warnings = warnings::warnings(&problem.scenario);
    Ok((problem, keys))
}

/// The rocket must start above the ground plane and not into it.
fn ground_start(
    launch: &crate::model::launch::Launch,
    env: &crate::model::environment::Environment,
    end: &tables::flight::RawEnd,
) -> R<()> {
    if launch.elevation_rad < 0.0 && env.pivot_height_m == 0.0 {
        return Err(ProblemError::field(
            "launch.elevation_deg",
            format!(
                "value {} is below the horizon with the pivot on the ground (environment.pivot_height_m = 0): the rocket would fly into the ground (allowed: ≥ 0, or raise the pivot)",
                check::num((launch.elevation_rad.to_degrees() * 1e9).round() / 1e9)
            ),
        ));
    }
    if matches!(end.condition, tables::flight::EndKind::Impact)
        && launch.elevation_rad <= 0.0
        && env.pivot_height_m == 0.0
    {
        return Err(ProblemError::field(
            "launch.elevation_deg",
            "0 with the pivot on the ground and end.condition = \"impact\": the rocket starts on the ground plane and never rises above it (give an elevation above 0 or environment.pivot_height_m > 0)",
        ));
    }
    Ok(())
}

/// The tubes (one on the launch axis for a pivot launcher without `[tubes]`) and the rounds
/// fired from them; with the distance of the first round's CG from the pivot.
fn place_rounds(
    launcher: &RawLauncher,
    raw_tubes: Option<&tables::rounds::RawTubes>,
    salvo: Option<&tables::rounds::RawSalvo>,
    rocket: &crate::model::rocket::Rocket,
    rail: &crate::model::rail::Rail,
) -> R<(crate::model::rounds::Rounds, f64)> {
    let travel = rail.total_travel_m();
    let (tubes, exit, first_cg_from_pivot) = match (launcher, raw_tubes) {
        (RawLauncher::Pivot(l), None) => {
            let d = l.pivot_to_cg_m.ok_or_else(|| {
                ProblemError::field(
                    "launcher.pivot_to_cg_m",
                    "missing: the rocket's centre of mass aft of the pivot (or give a [tubes] table)",
                )
            })?;
            let d = check("launcher.pivot_to_cg_m", d, closed(-1000.0, 1000.0))?;
            // The nose on the launch axis at ignition: the CG is pivot_to_cg aft of O.
            let start = Vector3::new(-d + rocket.cg_from_nose_m.ignition, 0.0, 0.0);
            let tube = Tube {
                breech_m: start - Vector3::new(rocket.length_m, 0.0, 0.0),
                rail_start_m: start,
            };
            (vec![tube], None, d)
        }
        (RawLauncher::Pivot(l), Some(t)) => {
            if l.pivot_to_cg_m.is_some() {
                return Err(ProblemError::field(
                    "launcher.pivot_to_cg_m",
                    "give either launcher.pivot_to_cg_m (one tube on the launch axis) or a [tubes] table, not both",
                ));
            }
            let (tubes, exit) = tables::rounds::tubes(t, rocket, travel)?;
            let d = tubes[0].carried_rocket(rocket).cm_m.norm();
            (tubes, exit, d)
        }
        (RawLauncher::Vehicle(_), None) => return Err(ProblemError::field(
            "tubes",
            "missing: a vehicle launcher needs a [tubes] table (where its rounds sit in the pod)",
        )),
        (RawLauncher::Vehicle(_), Some(t)) => {
            let (tubes, exit) = tables::rounds::tubes(t, rocket, travel)?;
            (tubes, exit, 0.0)
        }
    };
    let pattern = raw_tubes.map(|t| (t.row_heights_m.len(), t.column_offsets_m.as_slice()));
    let rounds = tables::rounds::rounds(tubes, pattern, exit, salvo)?;
    Ok((rounds, first_cg_from_pivot))
}
