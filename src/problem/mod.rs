//! Problem files: the TOML schema (unknown keys rejected), conversion of units at the edge, and
//! validation into a typed [`System`]. Every error names the field, the value and the allowed
//! range.
//!
//! A problem is kept as a TOML document so that a sweep or the optimizer can set any numeric
//! key by its dotted name ([`ProblemDoc::with`]) and re-validate.

pub(crate) mod raw;
pub mod salvo;
mod validate;

use std::path::{Path, PathBuf};

use crate::model::system::System;

pub use validate::ProblemError;

/// A parsed, not yet validated problem document.
#[derive(Clone, Debug)]
pub struct ProblemDoc {
    value: toml::Table,
    /// Directory of the problem file (relative paths such as `eng_file` resolve against it).
    base_dir: PathBuf,
    source: String,
}

/// A validated problem.
#[derive(Clone, Debug)]
pub struct Problem {
    pub name: String,
    pub description: String,
    pub system: System,
    pub analysis: AnalysisSettings,
    /// The `[design]` section, when the problem is to be solved.
    pub design: Option<crate::optimize::design::DesignSpec>,
}

/// A validated salvo problem.
#[derive(Clone, Debug)]
pub struct SalvoProblem {
    pub name: String,
    pub description: String,
    pub salvo: crate::model::salvo::Salvo,
    pub design: Option<crate::optimize::design::DesignSpec>,
}

/// How deviations are summarised (problem table `[analysis]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalysisSettings {
    pub measure: crate::analysis::deviation::Measure,
    pub robust: Robust,
    pub directions: usize,
}

/// Robustness over the imperfection direction (see `analysis::direction`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Robust {
    None,
    Shortcut,
    Sampled,
}

impl ProblemDoc {
    /// Load a problem file. A top-level `base = "other.toml"` (relative to this file) loads that
    /// problem first and overlays this file's tables on it, key by key — a variation of a
    /// bundled problem needs only the keys it changes.
    pub fn load(path: &Path) -> Result<ProblemDoc, ProblemError> {
        Self::load_depth(path, 0)
    }

    fn load_depth(path: &Path, depth: usize) -> Result<ProblemDoc, ProblemError> {
        let text = std::fs::read_to_string(path)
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
        if depth >= 8 {
            return Err(ProblemError::field(
                "base",
                format!(
                    "{}: more than 8 nested base files (a cycle?)",
                    path.display()
                ),
            ));
        }
        let mut merged = Self::load_depth(&base_dir.join(&base), depth + 1).map_err(|e| {
            ProblemError::field("base", format!("{}: base '{base}': {e}", path.display()))
        })?;
        overlay(&mut merged.value, doc.value);
        merged.source = doc.source;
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
            ProblemError {
                field: String::new(),
                message: format!("{source}: not valid TOML{at}: {what}"),
            }
        })?;
        Ok(ProblemDoc {
            value,
            base_dir: base_dir.to_path_buf(),
            source: source.to_string(),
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
        for p in &parts[..parts.len() - 1] {
            table = match table.get_mut(*p) {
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
        for p in &parts[..parts.len() - 1] {
            table = match table.get_mut(*p) {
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
        Ok(())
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
        let raw = raw::deserialize(&self.value, &self.source)?;
        validate::build(raw, &self.base_dir)
    }

    /// A salvo problem (multiple launcher) has a `[salvo]` table.
    pub fn is_salvo(&self) -> bool {
        self.value.contains_key("salvo")
    }

    pub fn validate_salvo(&self) -> Result<SalvoProblem, ProblemError> {
        let v = toml::Value::Table(self.value.clone());
        let raw: salvo::RawSalvoProblem =
            serde_path_to_error::deserialize(v).map_err(|e| raw::path_error(e, &self.source))?;
        let design = match &raw.design {
            Some(d) => Some(crate::optimize::design::DesignSpec::from_raw(d, true)?),
            None => None,
        };
        let (name, description, salvo) = salvo::build(raw, &self.base_dir)?;
        Ok(SalvoProblem {
            name,
            description,
            salvo,
            design,
        })
    }

    pub fn source(&self) -> &str {
        &self.source
    }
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
