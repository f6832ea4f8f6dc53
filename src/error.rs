//! Errors of the library, split by what the user can do about them ([`Error`]), and the exit
//! codes of the binary, which come from the error's kind ([`Error::exit_code`]).
//!
//! - [`InputError`]: bad input (a mission file, a `--set`, a plan or sweep file): where the
//!   value came from, the key, the value and the rule it breaks. Exit code 2.
//! - [`Infeasible`]: the input is well formed but asks for what cannot be reached (an outage
//!   target below what the planner reaches, a zone WoJ cannot harvest in): the key, the value
//!   and the smallest (or largest) value that can be reached. Exit code 2.
//! - [`SolverFailure`]: a planner or solver ended without a usable result: the scheme, the
//!   block and the status. Exit code 1.
//! - I/O and foreign failures (files, encoders, recorders), with the path or action they
//!   concern. Exit code 1.
//!
//! [`Context`] adds what was being done to any of them, as `anyhow`'s `context` does, and the
//! exit code stays the one of the innermost error.

use std::path::PathBuf;

/// A value that breaks a rule of the input format.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct InputError {
    /// Where the value came from: a file path, `--set section.key=VALUE`, or `<embedded paper mission>`.
    pub origin: String,
    /// The key, dotted (`geometry.altitude`), or a description (`(TOML syntax)`).
    pub key: String,
    /// The offending value as the user wrote it (or `(missing)`).
    pub value: String,
    /// The rule it breaks, in words.
    pub rule: String,
}

impl InputError {
    pub fn new(
        origin: impl Into<String>,
        key: impl Into<String>,
        value: impl Into<String>,
        rule: impl Into<String>,
    ) -> Self {
        // An empty part would make the message unreadable: say so instead.
        let shown = |s: String| {
            if s.trim().is_empty() {
                "(empty)".to_string()
            } else {
                s
            }
        };
        InputError {
            origin: shown(origin.into()),
            key: shown(key.into()),
            value: shown(value.into()),
            rule: shown(rule.into()),
        }
    }
}

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.origin, self.rule)
        } else {
            write!(
                f,
                "{}: {} = {}: {}",
                self.origin, self.key, self.value, self.rule
            )
        }
    }
}

impl InputError {
    /// An input file (`what`: "mission file", "plan file", ...) that cannot be read, with the
    /// nearest file name beside it when it does not exist (`missions/papr.toml` ->
    /// `did you mean missions/paper.toml?`).
    pub fn unreadable(path: &std::path::Path, what: &str, e: &std::io::Error) -> InputError {
        let mut rule = format!("cannot read this {what}: {e}");
        if e.kind() == std::io::ErrorKind::NotFound {
            if let Some(near) = nearest_sibling(path) {
                rule.push_str(&format!("; did you mean {}?", near.display()));
            }
        }
        InputError {
            origin: path.display().to_string(),
            key: String::new(),
            value: String::new(),
            rule,
        }
    }
}

/// The largest normalised similarity of two names below which no suggestion is made.
const SUGGESTION_SIMILARITY_MIN: f64 = 0.7;

/// The name among `known` nearest to `name` (Jaro-Winkler similarity at least
/// [`SUGGESTION_SIMILARITY_MIN`]), for "did you mean" hints.
pub(crate) fn nearest_name<'k>(
    name: &str,
    known: impl IntoIterator<Item = &'k str>,
) -> Option<&'k str> {
    known
        .into_iter()
        .filter(|k| *k != name)
        .map(|k| (strsim::jaro_winkler(name, k), k))
        .filter(|(s, _)| *s >= SUGGESTION_SIMILARITY_MIN)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, k)| k)
}

/// The file beside `path` whose name is nearest to its name.
fn nearest_sibling(path: &std::path::Path) -> Option<PathBuf> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.file_name()?.to_str()?;
    let names: Vec<String> = std::fs::read_dir(&dir)
        .ok()?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .collect();
    let near = nearest_name(name, names.iter().map(String::as_str))?;
    Some(match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(near),
        _ => PathBuf::from(near),
    })
}

/// A well-formed mission or target that cannot be reached.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{at}")]
pub struct Infeasible {
    /// Where, which key, its value and why it cannot be reached, in words.
    pub at: InputError,
    /// The nearest value of the key that can be reached (the smallest target, the largest
    /// zone), where the planner knows it.
    pub reachable: Option<f64>,
}

/// A planner or solver that ended without a usable result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{scheme}: {block}: {status}")]
pub struct SolverFailure {
    /// The scheme planned (`FUJ`, `GJT`, `WoJ`).
    pub scheme: String,
    /// The method or block that failed (`Algorithm 1's start`, `eh-aware's starts`).
    pub block: String,
    /// What happened, in words, with the solver's status where there is one.
    pub status: String,
}

/// Every error the library returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Infeasible(#[from] Infeasible),
    #[error(transparent)]
    Solver(#[from] SolverFailure),
    /// A file that could not be read, written, created or moved.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A failure of another crate (an encoder, a recorder, the operating system) or of an
    /// internal invariant, in words.
    #[error("{0}")]
    Other(String),
    /// `source`, while doing `context`.
    #[error("{context}: {source}")]
    Context {
        context: String,
        #[source]
        source: Box<Error>,
    },
}

/// The library's result.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An error from a message.
    pub fn other(message: impl std::fmt::Display) -> Error {
        Error::Other(message.to_string())
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// This error, while doing `context`.
    pub fn context(self, context: impl std::fmt::Display) -> Error {
        Error::Context {
            context: context.to_string(),
            source: Box::new(self),
        }
    }

    /// The error itself, below every [`Error::Context`] layer.
    pub fn innermost(&self) -> &Error {
        match self {
            Error::Context { source, .. } => source.innermost(),
            e => e,
        }
    }

    /// The input error, if that is what this is (below any context).
    pub fn input(&self) -> Option<&InputError> {
        match self.innermost() {
            Error::Input(e) => Some(e),
            Error::Infeasible(e) => Some(&e.at),
            _ => None,
        }
    }

    /// The binary's exit code for this error: [`exit_code::BAD_INPUT`] for bad input and for
    /// what cannot be reached, else `exit_code::FAILURE`.
    pub fn exit_code(&self) -> i32 {
        match self.innermost() {
            Error::Input(_) | Error::Infeasible(_) => exit_code::BAD_INPUT,
            _ => exit_code::FAILURE,
        }
    }
}

/// Foreign errors that become [`Error::Other`] with their own message (the action they
/// concern is added with [`Context`] where they occur).
macro_rules! foreign_errors {
    ($($t:ty),* $(,)?) => {
        $(impl From<$t> for Error {
            fn from(e: $t) -> Error {
                Error::Other(e.to_string())
            }
        })*
    };
}

foreign_errors!(
    std::io::Error,
    std::fmt::Error,
    serde_json::Error,
    csv::Error,
    toml::de::Error,
    toml::ser::Error,
    mcap::McapError,
    prost::EncodeError,
    png::EncodingError,
    std::string::FromUtf8Error,
);

#[cfg(feature = "rerun")]
foreign_errors!(
    rerun::RecordingStreamError,
    rerun::SerializationError,
    rerun::external::re_log_encoding::EncodeError,
);

impl<W> From<csv::IntoInnerError<W>> for Error {
    fn from(e: csv::IntoInnerError<W>) -> Error {
        Error::Other(e.error().to_string())
    }
}

/// Adds what was being done to an error, as `anyhow::Context` does.
pub trait Context<T> {
    /// The error, while doing `context`.
    fn context(self, context: impl std::fmt::Display) -> Result<T>;
    /// The error, while doing `f()` (evaluated only on error).
    fn with_context<C: std::fmt::Display>(self, f: impl FnOnce() -> C) -> Result<T>;
}

impl<T, E: Into<Error>> Context<T> for std::result::Result<T, E> {
    fn context(self, context: impl std::fmt::Display) -> Result<T> {
        self.map_err(|e| Error::Context {
            context: context.to_string(),
            source: Box::new(e.into()),
        })
    }

    fn with_context<C: std::fmt::Display>(self, f: impl FnOnce() -> C) -> Result<T> {
        self.map_err(|e| Error::Context {
            context: f().to_string(),
            source: Box::new(e.into()),
        })
    }
}

impl<T> Context<T> for Option<T> {
    fn context(self, context: impl std::fmt::Display) -> Result<T> {
        self.ok_or_else(|| Error::Other(context.to_string()))
    }

    fn with_context<C: std::fmt::Display>(self, f: impl FnOnce() -> C) -> Result<T> {
        self.ok_or_else(|| Error::Other(f().to_string()))
    }
}

/// Return early with an [`Error::Other`] built from a format string.
#[macro_export]
macro_rules! bail {
    ($($arg:tt)*) => {
        return Err($crate::error::Error::Other(format!($($arg)*)))
    };
}

/// Return early with an [`Error::Other`] built from a format string unless `cond` holds.
#[macro_export]
macro_rules! ensure {
    ($cond:expr, $($arg:tt)*) => {
        if !$cond {
            $crate::bail!($($arg)*);
        }
    };
}

/// Exit codes of the `uavsim` binary (documented in the README).
pub mod exit_code {
    /// Success.
    pub const OK: i32 = 0;
    /// Anything else: a solver failure that leaves no usable plan, an I/O error, ...
    pub(crate) const FAILURE: i32 = 1;
    /// Bad input or usage, or a target that cannot be reached: the message names the file,
    /// the key, the value and the rule.
    pub const BAD_INPUT: i32 = 2;
}
