//! The exit-code contract every esail binary keeps, so that a script or CI job reads any of
//! them the same way (README "Exit codes", docs/reliability.md):
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success (a run that passed, a check that held, a clean Stop) |
//! | 1 | a failed run, assertion or check; an error while running |
//! | 2 | bad input or usage: an argument, a sail, law or scenario file (clap's usage errors exit 2 too) |
//! | 130 | interrupted by SIGINT or SIGTERM |
//!
//! A binary marks the errors its user can fix with [`BadInput`] (`.context(BadInput)` or
//! [`BadInputExt::bad_input`]) and ends with [`finish`].

use crate::runtime::termination_requested;
use std::fmt;
use std::process::ExitCode;

/// Success.
pub const SUCCESS: u8 = 0;
/// A failed run, assertion or check, or an error while running.
pub const FAILED: u8 = 1;
/// Bad input or usage.
pub const BAD_INPUT: u8 = 2;
/// Interrupted by SIGINT or SIGTERM (128 + SIGINT, as shells report Ctrl-C).
pub const INTERRUPTED: u8 = 130;

/// Marks an error as caused by the user's input: [`finish`] exits [`BAD_INPUT`] for it.
/// Attached as an `anyhow` context, it reads `invalid input: ` before the error.
#[derive(Debug, Clone, Copy)]
pub struct BadInput;

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("invalid input")
    }
}

/// `result.bad_input()`: the error, if any, marked [`BadInput`].
pub trait BadInputExt<T> {
    /// Marks the error as bad input.
    fn bad_input(self) -> anyhow::Result<T>;
}

impl<T, E: Into<anyhow::Error>> BadInputExt<T> for Result<T, E> {
    fn bad_input(self) -> anyhow::Result<T> {
        self.map_err(|e| e.into().context(BadInput))
    }
}

/// The exit code of an outcome: [`BAD_INPUT`] for an error marked [`BadInput`],
/// [`INTERRUPTED`] once SIGINT/SIGTERM arrived (with [`crate::runtime::install_termination_handler`]),
/// else [`FAILED`] for an error and [`SUCCESS`] for none.
pub fn code_of<T>(outcome: &anyhow::Result<T>) -> u8 {
    match outcome {
        Err(e) if e.downcast_ref::<BadInput>().is_some() => BAD_INPUT,
        _ if termination_requested() => INTERRUPTED,
        Err(_) => FAILED,
        Ok(_) => SUCCESS,
    }
}

/// Ends `program`: prints its error as `program: error: ...` (with its causes) and returns the
/// exit code of [`code_of`].
pub fn finish(program: &str, outcome: anyhow::Result<()>) -> ExitCode {
    if let Err(e) = &outcome {
        eprintln!("{program}: error: {e:#}");
    }
    ExitCode::from(code_of(&outcome))
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    #[test]
    fn bad_input_is_found_under_further_context_and_plain_errors_fail() {
        let bad: anyhow::Result<()> = Err(anyhow::anyhow!("main-tethers = 1"))
            .bad_input()
            .context("sail file x.toml");
        assert_eq!(code_of(&bad), BAD_INPUT);
        let text = format!("{:#}", bad.unwrap_err());
        assert_eq!(text, "sail file x.toml: invalid input: main-tethers = 1");
        let failed: anyhow::Result<()> = Err(anyhow::anyhow!("no space left"));
        assert_eq!(code_of(&failed), FAILED);
        assert_eq!(code_of(&anyhow::Ok(())), SUCCESS);
    }
}
