//! The exception classes and the one mapping from the crates' errors to them: what the CLI
//! reports with exit code 2 is `BadInput` (with the CLI's message), a CP-SAT library that
//! cannot be loaded when it was asked for is `SolverUnavailable`, anything else `Error`.

use prefsched_cp::CpError;
use prefsched_plan::PlanError;
use prefsched_session::SessionError;
use pyo3::exceptions::PyException;
use pyo3::{create_exception, PyErr};

create_exception!(
    prefsched,
    Error,
    PyException,
    "Base class of prefsched's errors: a solve that found no schedule, a solver failure."
);
create_exception!(
    prefsched,
    BadInput,
    Error,
    "What was given is wrong: an invalid instance, a sentence with no preference in it, bad \
     plans or arguments. The message names the file or field and what is wrong, as the CLI's."
);
create_exception!(
    prefsched,
    SolverUnavailable,
    Error,
    "The solver asked for cannot be used here (the OR-Tools CP-SAT library did not load)."
);

/// Bad input with this message.
pub(crate) fn bad(msg: impl Into<String>) -> PyErr {
    BadInput::new_err(msg.into())
}

/// Any other failure with this message.
pub(crate) fn failure(msg: impl Into<String>) -> PyErr {
    Error::new_err(msg.into())
}

/// A backend error: the library not loading is `SolverUnavailable`.
pub(crate) fn cp(e: CpError) -> PyErr {
    match e {
        CpError::Library(_) => SolverUnavailable::new_err(e.to_string()),
        // Numbers of the instance too large for the backend's integers: the input's doing.
        CpError::Overflow { .. } => bad(format!(
            "{e}: use smaller time units, or backend=\"cpsat\" (64-bit)"
        )),
        other => failure(other.to_string()),
    }
}

/// A planning error: preferences that do not fit the run are bad input (as the CLI's `planned`).
pub(crate) fn plan(e: PlanError, what: &str) -> PyErr {
    match e {
        PlanError::Terms(t) => bad(t.to_string()),
        PlanError::Cp(c) => cp(c),
        other => failure(format!("{what}: {other}")),
    }
}

/// A session error, classified as the terminal session does.
pub(crate) fn session(e: SessionError) -> PyErr {
    if e.is_bad_input() {
        return bad(e.to_string());
    }
    match e {
        SessionError::Backend(c) => cp(c),
        SessionError::Plan(p) => plan(p, "round"),
        other => failure(other.to_string()),
    }
}
