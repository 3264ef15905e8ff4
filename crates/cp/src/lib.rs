//! A small solver-neutral constraint programming model and the backends that solve it.
//!
//! The model is built first, as plain data, and then handed to a [`Backend`]:
//!
//! ```
//! use prefsched_cp::{Model, LinearExpr, SolveParams, Status, Backend, pumpkin::Pumpkin};
//!
//! let mut m = Model::new();
//! let x = m.new_int(0, 10, "x");
//! let y = m.new_int(0, 10, "y");
//! m.add_linear(LinearExpr::from(x) + y, 7, 7); // x + y = 7
//! m.add_linear(LinearExpr::from(x) - y, 1, i64::MAX); // x ≥ y + 1
//! m.minimize(LinearExpr::from(x));
//! let r = Pumpkin.solve(&m, &SolveParams::default()).unwrap();
//! assert_eq!(r.status, Status::Optimal);
//! assert_eq!(r.value(x), 4);
//! ```
//!
//! Two backends implement [`Backend`]: [`cpsat::CpSat`] (OR-Tools CP-SAT through its C API,
//! loaded at run time) and [`pumpkin::Pumpkin`] (pure Rust, always available). A backend that
//! cannot express something returns [`CpError::Unsupported`]; it never drops a constraint.
#![deny(missing_docs)]
#![deny(unsafe_code)]

mod backend;
#[allow(
    unsafe_code,
    reason = "the CP-SAT C API: every unsafe block of the crate is in this module"
)]
pub mod cpsat;
mod error;
mod expr;
mod model;
mod params;
pub mod portfolio;
pub mod pumpkin;

pub use backend::{backend_for, solve_backend_for, Backend, BackendChoice, Capabilities};
pub use error::CpError;
pub use expr::LinearExpr;
pub use model::{
    eval, BoolVar, Constraint, DecisionStrategy, IntVar, Interval, Lit, Model, VarInfo,
    VarSelection,
};
pub use params::{all_cores, SolveParams, SolveResult, Status, StopToken};
