//! The elicitation loop (step 4 of the method): a person sees a few schedules, says what they
//! want, the system turns each sentence into a preference, runs the next round with the
//! preferences in force, and the person finally picks a schedule. Everything is persisted in
//! SQLite, so a session survives a restart and can be replayed round by round.
//!
//! ```no_run
//! use prefsched_session::{Settings, Store};
//! use prefsched_prefs::OfflineTranslator;
//! let store = Store::open("sessions.db".as_ref())?;
//! let mut s = store.create(&prefsched_session::case_study(), Settings::default(), "demo")?;
//! let (backend, _) = prefsched_cp::backend_for(s.settings().backend)?;
//! s.run_round(backend.as_ref(), None, &mut |_| {})?;
//! let pending = s.say("Finish the red assembly as early as possible", &OfflineTranslator, "offline")?;
//! println!("{}", pending.summary());
//! s.confirm(pending.utterance, None, None)?;
//! s.run_round(backend.as_ref(), None, &mut |_| {})?;
//! let round = &s.rounds()[1];
//! let best = round.shown[round.representative().unwrap()].plan;
//! s.pick(1, best)?;
//! println!("{}", s.export_json());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! - [`Store`]: the database (a file or in memory); [`Store::create`], [`Store::load`],
//!   [`Store::list`]. Cheap to clone and safe to share between threads: every operation takes
//!   a connection of its own for one transaction, so no lock is held while a round solves.
//! - [`Session`]: one person's loop; every change is one transaction, applied in memory only
//!   once it is committed.
//! - [`compute_round`]: Algorithm 1 with the preferences in force, then selection; what a
//!   round is, without storage (the bench and [`replay`] use it too).
//! - [`replay`]: re-run every stored round and compare the plans.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

mod aim;
mod casestudy;
mod export;
mod load;
mod notes;
mod records;
mod replay;
mod round;
mod session;
mod settings;
mod showing;
mod store;
mod tradeoff;
mod why;

use std::fmt;
use std::str::FromStr;

pub use aim::Aimed;
pub use casestudy::{case_study, case_study_latent, CASE_STUDY_JSON, CASE_STUDY_SENTENCES};
pub use records::{Event, Pending, PreferenceEntry, Stated, Utterance, Verdict};
pub use replay::{replay, ReplayReport, RoundReplay};
pub use round::{
    compute_round, plan_costs, Carry, InForce, Round, RoundEvent, Shown, SolveSummary,
};
pub use session::{check_weight, Session};
pub use settings::Settings;
pub use showing::{admissible, choose_to_show, Showing};
pub use store::{Choice, SessionInfo, Store, SCHEMA_VERSION};
pub use tradeoff::{all_kept, trade_offs, TradeOff, TradeOffLine};
pub use why::{hard_conflict, why, Why};

/// The id of a stored session.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SessionId(pub i64);

impl SessionError {
    /// Whether the error is in what was given (an unknown session, a bad instance, setting,
    /// sentence, preference, round or plan, a file that is no session database or is too
    /// new): what the CLI exits 2 for and Python raises as `BadInput`.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            SessionError::UnknownSession(_)
                | SessionError::BadInstance(_)
                | SessionError::BadSettings(_)
                | SessionError::BadInput(_)
                | SessionError::NotUnderstood(_)
                | SessionError::Preference(_)
                | SessionError::Corrupt(_)
                | SessionError::SchemaTooNew { .. }
        )
    }
}

impl fmt::Display for SessionId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl FromStr for SessionId {
    type Err = SessionError;
    fn from_str(s: &str) -> Result<Self, SessionError> {
        s.trim()
            .parse::<i64>()
            .ok()
            .filter(|&n| n > 0)
            .map(SessionId)
            .ok_or_else(|| SessionError::BadInput(format!("{s:?} is not a session id")))
    }
}

/// A load error as a session reports it: "invalid instance: …", unless the error says so
/// itself ("f.json: invalid instance: …", not twice).
fn instance_message(e: &prefsched_model::LoadError) -> String {
    match e {
        prefsched_model::LoadError::Invalid { .. } => e.to_string(),
        _ => format!("invalid instance: {e}"),
    }
}

/// Everything that can go wrong with a session.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// No session has this id.
    #[error("no session {0} in this database")]
    UnknownSession(SessionId),
    /// The instance is not valid (malformed JSON, bad content).
    #[error("{}", instance_message(.0))]
    BadInstance(#[from] prefsched_model::LoadError),
    /// A setting out of range.
    #[error("bad setting: {0}")]
    BadSettings(String),
    /// Other bad input: an unknown utterance, preference, round or plan, a bad weight.
    #[error("{0}")]
    BadInput(String),
    /// The sentence did not become a preference (it is recorded as not understood).
    #[error(transparent)]
    NotUnderstood(#[from] prefsched_prefs::TranslateError),
    /// A preference does not fit the problem.
    #[error(transparent)]
    Preference(#[from] prefsched_prefs::PrefError),
    /// Someone else changed the session in a way that conflicts with this change (a round of
    /// the same number was stored meanwhile, an utterance was already answered).
    #[error("session {id} changed meanwhile: {what}; reload it")]
    Conflict {
        /// The session.
        id: SessionId,
        /// What conflicts.
        what: String,
    },
    /// The round was stopped before the solver found any plan (nothing was stored).
    #[error("the round was stopped before any plan was found; nothing was stored")]
    StoppedBeforeAnyPlan,
    /// The solver failed or found no plan.
    #[error(transparent)]
    Plan(#[from] prefsched_plan::PlanError),
    /// The backend could not be set up.
    #[error(transparent)]
    Backend(#[from] prefsched_cp::CpError),
    /// Selection of the plans to show failed.
    #[error(transparent)]
    Select(#[from] prefsched_select::SelectError),
    /// The file is not a prefsched session database, or it is damaged.
    #[error("{0}")]
    Corrupt(String),
    /// The database was written by a newer prefsched.
    #[error("the database has schema version {found}; this prefsched knows up to {known}")]
    SchemaTooNew {
        /// The database's `user_version`.
        found: i64,
        /// The newest schema this build knows.
        known: i64,
    },
    /// Any other database error (I/O, locking that outlasted the busy time-out).
    #[error("database error: {0}")]
    Database(rusqlite::Error),
}

impl From<rusqlite::Error> for SessionError {
    fn from(e: rusqlite::Error) -> Self {
        use rusqlite::ErrorCode;
        match &e {
            rusqlite::Error::SqliteFailure(f, _)
                if matches!(f.code, ErrorCode::NotADatabase | ErrorCode::DatabaseCorrupt) =>
            {
                SessionError::Corrupt(format!(
                    "not a prefsched session database, or a damaged one: {e}"
                ))
            }
            _ => SessionError::Database(e),
        }
    }
}

/// Seconds since the Unix epoch.
pub(crate) fn now() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() as i64)
}
