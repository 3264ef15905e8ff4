//! Errors of model building and solving.

/// Errors of model building and solving (outcomes such as infeasible are [`Status`](crate::Status) values).
#[derive(Debug, thiserror::Error)]
pub enum CpError {
    /// The backend cannot express a construct of the model.
    #[error("the {backend} backend does not support {what}")]
    Unsupported {
        /// Backend name.
        backend: &'static str,
        /// What it cannot do.
        what: String,
    },
    /// A value does not fit the backend's integer range.
    #[error(
        "the {backend} backend works with 32-bit integers, but {what} does not fit in that range"
    )]
    Overflow {
        /// Backend name.
        backend: &'static str,
        /// The value that does not fit.
        what: String,
    },
    /// The model is malformed (a bug in the caller).
    #[error("invalid model: {0}")]
    InvalidModel(String),
    /// The backend returned an assignment that violates the model (a solver or lowering bug).
    #[error("the {backend} backend returned a wrong solution: {detail}")]
    WrongSolution {
        /// Backend name.
        backend: &'static str,
        /// The violated constraint.
        detail: String,
    },
    /// The CP-SAT library could not be found or loaded.
    #[error("{0}")]
    Library(String),
}
