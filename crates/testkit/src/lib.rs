//! Test support for the prefsched workspace (a dev-dependency only, never published):
//!
//! - the fixtures under the workspace's `data/` folder ([`data_dir`], [`data`], [`read_json`]),
//!   the case study ([`case_study`], [`case_study_path`]), the benchmark instances
//!   ([`instance`]) and the tiny instance ([`TINY_JSON`], [`tiny`]);
//! - the backends, constructed the way every test constructs them ([`cpsat`], [`pumpkin`]):
//!   CP-SAT never skips, a missing library fails the test;
//! - [`per_backend!`]: one `#[test]` per backend, so a failure names its backend;
//! - [`http`]: a small blocking HTTP client for the web UI's tests;
//! - [`llm`]: a fake chat-completions endpoint replaying `data/llm-recordings/`.
#![forbid(unsafe_code)]

pub mod http;
pub mod llm;
pub mod random;

use std::path::{Path, PathBuf};

use prefsched_cp::{cpsat::CpSat, pumpkin::Pumpkin};
use prefsched_model::{load_problem, parse_problem, Problem};

pub use prefsched_cp::Backend;

/// The workspace root (the folder with the top-level `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .parent()
        .and_then(Path::parent)
        .expect("crates/testkit sits two levels below the workspace root")
        .to_path_buf()
}

/// The workspace's `data/` folder: every fixture the tests and benches read.
pub fn data_dir() -> PathBuf {
    workspace_root().join("data")
}

/// `rel` inside `data/`, e.g. `data("instances/t50-low-s1.json")`.
pub fn data(rel: &str) -> PathBuf {
    data_dir().join(rel)
}

/// The JSON file `rel` inside `data/`, parsed.
pub fn read_json(rel: &str) -> serde_json::Value {
    let path = data(rel);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `data/case-study.json`: the paper's case study (4 robots, 1 human, 44 tasks; the bundled
/// copy of `prefsched_session` is this file).
pub fn case_study_path() -> PathBuf {
    data("case-study.json")
}

/// The case study as a problem.
pub fn case_study() -> Problem {
    load(&case_study_path())
}

/// The benchmark instance `data/instances/{name}.json` (e.g. `t50-low-s1`); `case-study`
/// gives the case study.
pub fn instance(name: &str) -> Problem {
    if name == "case-study" {
        return case_study();
    }
    load(&data(&format!("instances/{name}.json")))
}

/// Load an instance file, panicking with its problems.
pub fn load(path: &Path) -> Problem {
    load_problem(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `data/tiny.json`: a human and two robots, colours a/b, a `check` flag on the human's
/// tasks, two chains in parallel and one free task.
pub const TINY_JSON: &str = include_str!("../../../data/tiny.json");

/// The tiny instance as a problem.
pub fn tiny() -> Problem {
    parse_problem(TINY_JSON, "tiny.json").unwrap_or_else(|e| panic!("{e}"))
}

/// CP-SAT. It must be available in tests: a missing library fails the test, never skips it.
pub fn cpsat() -> CpSat {
    CpSat::load().unwrap_or_else(|e| panic!("{e}"))
}

/// Pumpkin.
pub fn pumpkin() -> Pumpkin {
    Pumpkin
}

/// One `#[test]` per backend. Each
///
/// ```no_run
/// use prefsched_testkit::per_backend;
///
/// per_backend! {
///     /// Doc comments and attributes go on each generated test.
///     fn names_itself(backend) {
///         assert!(["cpsat", "pumpkin"].contains(&backend.name()));
///     }
/// }
/// # fn main() {}
/// ```
///
/// becomes a module `names_itself` with the tests `cpsat` and `pumpkin`, so a failure
/// names its backend (e.g. `optimal::case_study_optimum_is_217::cpsat`). In the body `backend` is a
/// `&dyn Backend` (its methods, such as `name()`, are in scope) and everything of the test
/// file is visible. The CP-SAT test fails when the library is missing.
#[macro_export]
macro_rules! per_backend {
    ($($(#[$meta:meta])* fn $name:ident($backend:ident) $body:block)*) => {
        $(
            mod $name {
                mod body {
                    #[allow(unused_imports)]
                    use super::super::*;
                    #[allow(unused_imports)]
                    use $crate::Backend as _;

                    pub(super) fn __per_backend_body($backend: &dyn $crate::Backend) $body
                }

                $(#[$meta])*
                #[test]
                fn cpsat() {
                    body::__per_backend_body(&$crate::cpsat());
                }

                $(#[$meta])*
                #[test]
                fn pumpkin() {
                    body::__per_backend_body(&$crate::pumpkin());
                }
            }
        )*
    };
}
