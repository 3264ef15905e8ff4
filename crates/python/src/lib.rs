//! The native module `prefsched._prefsched` behind the Python package `prefsched`
//! (python/prefsched/): the same crates as the CLI, no reimplementation and no subprocess.
//!
//! - `problem.rs`: `Problem` (load, properties, `solve`, `diverse`, `select`).
//! - `schedule.rs`: `Schedule` and `PlanSet`.
//! - `preference.rs`: `Preference`, `translate` and the `prefer=[…]` lists.
//! - `session.rs`: `Session`, the elicitation loop over a SQLite file.
//! - `errors.rs`: the exception classes and the one mapping from each crate's errors to them.
//! - `interrupt.rs`: long calls off the GIL, stopped by Ctrl-C with the best so far kept.
//! - `convert.rs`: JSON values to and from Python objects.
//!
//! Every schedule handed to Python passed the independent checker inside the crates it came
//! from; no Rust panic reaches Python (a panic in a solve becomes `prefsched.Error`).

mod convert;
mod errors;
mod interrupt;
mod preference;
mod problem;
mod progress;
mod schedule;
mod session;

use pyo3::prelude::*;

/// The native part of the `prefsched` package (import `prefsched`, not this module).
#[pymodule]
fn _prefsched(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<errors::Error>())?;
    m.add("BadInput", py.get_type::<errors::BadInput>())?;
    m.add(
        "SolverUnavailable",
        py.get_type::<errors::SolverUnavailable>(),
    )?;
    m.add_class::<problem::PyProblem>()?;
    m.add_class::<schedule::PySchedule>()?;
    m.add_class::<schedule::PyPlanSet>()?;
    m.add_class::<preference::PyPreference>()?;
    m.add_class::<session::PySession>()?;
    m.add_function(wrap_pyfunction!(preference::translate, m)?)?;
    m.add_function(wrap_pyfunction!(problem::cpsat_library, m)?)?;
    m.add("ORTOOLS_VERSION", prefsched_cp::cpsat::VERSION)?;
    m.add("ORTOOLS_LIB_ENV", prefsched_cp::cpsat::LIB_ENV)?;
    Ok(())
}
