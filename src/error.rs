//! Errors of the library, split by what the user can do about them.
//!
//! [`InputError`] is bad input (a mission file, a `--set`, a plan file): it names where the
//! value came from, the key, the value and the rule it breaks, and maps to exit code 2.
//! Everything else is an [`anyhow::Error`] with context and maps to exit code 1.

/// A value that breaks a rule of the input format.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: {key} = {value}: {rule}")]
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

/// Exit codes of the `uavsim` binary (documented in the README).
pub mod exit_code {
    /// Success.
    pub const OK: i32 = 0;
    /// Anything else: a solver failure that leaves no usable plan, an I/O error, ...
    pub const FAILURE: i32 = 1;
    /// Bad input or usage: the message names the file, the key, the value and the rule.
    pub const BAD_INPUT: i32 = 2;
}

/// The exit code for an error: [`exit_code::BAD_INPUT`] when an [`InputError`] is anywhere in
/// its chain, else [`exit_code::FAILURE`].
pub fn exit_code_for(err: &anyhow::Error) -> i32 {
    if err
        .chain()
        .any(|e| e.downcast_ref::<InputError>().is_some())
    {
        exit_code::BAD_INPUT
    } else {
        exit_code::FAILURE
    }
}
