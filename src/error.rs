//! Errors a user can act on: bad input (exit 2) and run-time failures (exit 1).
//!
//! Input errors carry the user's coordinates: the file, the line and column when known, the
//! YAML path (`deck.apertures.width_mm`), the offending value and what was expected.

use std::fmt;
use std::path::{Path, PathBuf};

/// A problem with something the user gave us: a scene, a pipeline, a data file, a flag.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    pub file: PathBuf,
    /// 1-based line and column of the offending node, when the input format has them.
    pub location: Option<(u64, u64)>,
    /// Dotted YAML path, `feed.classes[2].mass_percent`; empty for the document itself.
    pub yaml_path: String,
    /// The offending value as written (or as resolved), when there is one.
    pub value: Option<String>,
    /// What was expected, or what is wrong, in words a user of the field understands.
    pub message: String,
}

impl InputError {
    pub fn new(file: &Path, yaml_path: impl Into<String>, message: impl Into<String>) -> Self {
        InputError {
            file: file.to_path_buf(),
            location: None,
            yaml_path: yaml_path.into(),
            value: None,
            message: message.into(),
        }
    }

    pub fn with_value(mut self, value: impl fmt::Display) -> Self {
        self.value = Some(value.to_string());
        self
    }

    pub fn at(mut self, location: Option<(u64, u64)>) -> Self {
        if location.is_some() {
            self.location = location;
        }
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((line, column)) = self.location {
            write!(f, ":{line}:{column}")?;
        }
        write!(f, ": ")?;
        if !self.yaml_path.is_empty() {
            write!(f, "{}", self.yaml_path)?;
            if let Some(value) = &self.value {
                write!(f, " = {value}")?;
            }
            write!(f, ": ")?;
        } else if let Some(value) = &self.value {
            write!(f, "{value}: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for InputError {}

/// Every failure the binary reports, mapped to the contract's exit codes.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: exit code 2.
    #[error("{0}")]
    Input(#[from] InputError),
    /// Several input problems found in one pass (all reported, exit code 2).
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Inputs(Vec<InputError>),
    /// Input that is well formed but cannot be run as asked (an unstable time step): exit 2.
    #[error("{0}")]
    Refused(String),
    /// A failure while running: exit code 1.
    #[error("{0}")]
    Run(String),
    /// Stopped by a signal (SIGINT, SIGTERM) after a clean stop: exit code 128 + the signal.
    #[error("{message}")]
    Interrupted { signal: i32, message: String },
    #[error("{context}: {source}")]
    Io {
        context: String,
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input(_) | Error::Inputs(_) | Error::Refused(_) => 2,
            Error::Run(_) | Error::Io { .. } => 1,
            Error::Interrupted { signal, .. } => 128 + signal,
        }
    }

    pub fn io(context: impl Into<String>, source: std::io::Error) -> Self {
        Error::Io { context: context.into(), source }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
