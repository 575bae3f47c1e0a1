//! Problem-file errors: which field, and what is wrong with it.

use std::fmt;
use std::path::Path;

/// A problem-file error: always an input error (exit code 2). The model and numerics errors
/// found while validating are turned into one of these, naming the dotted field at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProblemError {
    /// A field's value (or its absence) is wrong.
    #[error("{field}: {message}")]
    Field { field: String, message: String },
    /// The file as a whole: unreadable, not TOML, a `base` cycle.
    #[error("{message}")]
    File { message: String },
    /// Several errors of one file, each in its own table, reported together (one per line).
    #[error("{} errors in the problem:\n  {}", errors.len(), errors.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n  "))]
    Many { errors: Vec<ProblemError> },
}

impl ProblemError {
    /// An error of the dotted field `field` (the whole file when empty).
    pub fn field(field: &str, message: impl Into<String>) -> Self {
        if field.is_empty() {
            ProblemError::File {
                message: message.into(),
            }
        } else {
            ProblemError::Field {
                field: field.to_string(),
                message: message.into(),
            }
        }
    }

    pub fn file(path: &Path, message: impl fmt::Display) -> Self {
        ProblemError::File {
            message: format!("{}: {message}", path.display()),
        }
    }

    /// The dotted field at fault (empty for the file as a whole).
    /// Of several errors, the first one's.
    pub fn field_name(&self) -> &str {
        match self {
            ProblemError::Field { field, .. } => field,
            ProblemError::File { .. } => "",
            ProblemError::Many { errors } => errors.first().map_or("", |e| e.field_name()),
        }
    }

    /// What is wrong, without the field (of several errors, the first one's).
    pub fn message(&self) -> &str {
        match self {
            ProblemError::Field { message, .. } | ProblemError::File { message } => message,
            ProblemError::Many { errors } => errors.first().map_or("", |e| e.message()),
        }
    }

    /// Every error this one stands for (itself, or each of several).
    pub fn errors(&self) -> Vec<&ProblemError> {
        match self {
            ProblemError::Many { errors } => errors.iter().collect(),
            e => vec![e],
        }
    }

    /// The same errors, each passed through `f` (several stay several).
    pub fn map_each(self, f: &mut impl FnMut(ProblemError) -> ProblemError) -> Self {
        match self {
            ProblemError::Many { errors } => ProblemError::Many {
                errors: errors.into_iter().map(|e| e.map_each(f)).collect(),
            },
            e => f(e),
        }
    }

    /// The same error with `(note)` appended to its message (to each, of several).
    pub fn with_note(self, note: &str) -> Self {
        self.map_each(&mut |mut e| {
            if let ProblemError::Field { message, .. } | ProblemError::File { message } = &mut e {
                *message = format!("{message} ({note})");
            }
            e
        })
    }
}

/// The errors of one file, collected table by table so that all of them are reported together
/// (a table whose inputs failed is not checked: its errors would only repeat theirs).
#[derive(Default)]
pub(crate) struct Errors(Vec<ProblemError>);

impl Errors {
    /// The value of `r`, or `None` with its error kept.
    pub(crate) fn take<T>(&mut self, r: R<T>) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(e) => {
                self.push(e);
                None
            }
        }
    }

    pub(crate) fn push(&mut self, e: ProblemError) {
        match e {
            ProblemError::Many { errors } => self.0.extend(errors),
            e => self.0.push(e),
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// `value` when no error was kept; else the error (one, or several together).
    pub(crate) fn finish<T>(mut self, value: Option<T>) -> R<T> {
        // One error per field: the first says what is wrong with it (a moved key is also an
        // unknown one in its old table).
        let mut seen: Vec<String> = Vec::new();
        self.0.retain(|e| {
            let f = e.field_name();
            if f.is_empty() || !seen.iter().any(|s| s == f) {
                seen.push(f.to_string());
                true
            } else {
                false
            }
        });
        match (self.0.len(), value) {
            (0, Some(v)) => Ok(v),
            (0, None) => Err(ProblemError::File {
                message: "internal: a table failed without an error".into(),
            }),
            (1, _) => Err(self.0.remove(0)),
            _ => Err(ProblemError::Many { errors: self.0 }),
        }
    }
}

impl ProblemError {
    /// Always the input's fault.
    pub fn kind(&self) -> crate::numerics::ErrorKind {
        crate::numerics::ErrorKind::Input
    }
}

pub(crate) type R<T> = Result<T, ProblemError>;
