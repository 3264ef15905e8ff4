//! The backend trait, what a backend can do, and the choice between CP-SAT and Pumpkin.

use crate::{cpsat, pumpkin, CpError, Model, SolveParams, SolveResult};

/// What a backend can do beyond the common model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Capabilities {
    /// Uses more than one worker when asked.
    pub parallel: bool,
    /// Reports a best bound for unfinished optimisations.
    pub best_bound: bool,
    /// Has a deterministic limit that is reproducible across machines.
    pub deterministic_limit: bool,
}

/// A solver that takes a [`Model`] and returns a [`SolveResult`].
pub trait Backend: Send + Sync {
    /// Short name ("cpsat", "pumpkin").
    fn name(&self) -> &'static str;
    /// What it can do.
    fn capabilities(&self) -> Capabilities;
    /// Solve the model.
    fn solve(&self, model: &Model, params: &SolveParams) -> Result<SolveResult, CpError>;
}

/// Which backend to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// CP-SAT when its library loads, else Pumpkin.
    Auto,
    /// OR-Tools CP-SAT.
    CpSat,
    /// Pumpkin.
    Pumpkin,
    /// CP-SAT and Pumpkin racing ([`crate::portfolio`]).
    Portfolio,
}

impl BackendChoice {
    /// The name `from_str` reads.
    pub fn as_str(self) -> &'static str {
        match self {
            BackendChoice::Auto => "auto",
            BackendChoice::CpSat => "cpsat",
            BackendChoice::Pumpkin => "pumpkin",
            BackendChoice::Portfolio => "portfolio",
        }
    }
}

impl std::str::FromStr for BackendChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(BackendChoice::Auto),
            "cpsat" | "cp-sat" => Ok(BackendChoice::CpSat),
            "pumpkin" => Ok(BackendChoice::Pumpkin),
            "portfolio" => Ok(BackendChoice::Portfolio),
            _ => Err(format!(
                "unknown backend {s:?}: expected auto, cpsat, pumpkin or portfolio"
            )),
        }
    }
}

/// The backend for a choice, and for `Auto` why it was picked (a line for stderr). `Auto` is
/// CP-SAT here (rounds, sessions and the web run deterministic solves, where a race's winner
/// would depend on timing); [`solve_backend_for`] is the one for a single optimisation.
pub fn backend_for(choice: BackendChoice) -> Result<(Box<dyn Backend>, Option<String>), CpError> {
    match choice {
        BackendChoice::Portfolio => Ok((
            Box::new(crate::portfolio::Portfolio::new(cpsat::CpSat::load()?)),
            None,
        )),
        BackendChoice::CpSat => Ok((Box::new(cpsat::CpSat::load()?), None)),
        BackendChoice::Pumpkin => Ok((Box::new(pumpkin::Pumpkin), None)),
        BackendChoice::Auto => match cpsat::CpSat::load() {
            Ok(b) => Ok((
                Box::new(b),
                Some("backend: cpsat (OR-Tools CP-SAT library loaded)".into()),
            )),
            Err(e) => Ok((
                Box::new(pumpkin::Pumpkin),
                Some(format!("backend: pumpkin (CP-SAT unavailable: {e})")),
            )),
        },
    }
}

/// The backend for one optimisation (`prefsched solve`, Python's `Problem.solve`): `Auto` is
/// the portfolio of CP-SAT and Pumpkin when CP-SAT loads (it races only with two or more
/// workers and a wall-clock limit, see [`crate::portfolio`]), else Pumpkin; the other choices
/// as [`backend_for`].
pub fn solve_backend_for(
    choice: BackendChoice,
) -> Result<(Box<dyn Backend>, Option<String>), CpError> {
    match choice {
        BackendChoice::Auto => match cpsat::CpSat::load() {
            Ok(b) => Ok((
                Box::new(crate::portfolio::Portfolio::new(b)),
                Some("backend: portfolio (with two or more workers CP-SAT and Pumpkin race, the first proof wins; with one, CP-SAT alone)".into()),
            )),
            Err(e) => Ok((
                Box::new(pumpkin::Pumpkin),
                Some(format!("backend: pumpkin (CP-SAT unavailable: {e})")),
            )),
        },
        other => backend_for(other),
    }
}
