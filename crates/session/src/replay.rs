//! Replay: run every stored round again and compare what it finds with what was stored.

use prefsched_cp::Backend;

use crate::{compute_round, RoundEvent, SessionError, SessionId, Shown, Store};

/// How one round compared.
#[derive(Clone, Debug, PartialEq)]
pub struct RoundReplay {
    /// The round.
    pub index: usize,
    /// Why it was not compared (a wall-clock limit, a stopped round, another backend).
    pub skipped: Option<String>,
    /// Π_all, Π_b and the shown plans are the same as stored.
    pub identical: bool,
    /// |Π_all| stored and found again.
    pub plans: (usize, usize),
    /// The first difference, in words.
    pub difference: Option<String>,
}

/// The result of [`replay`].
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayReport {
    /// One entry per stored round.
    pub rounds: Vec<RoundReplay>,
}

impl ReplayReport {
    /// Every round compared and identical.
    pub fn identical(&self) -> bool {
        self.rounds
            .iter()
            .all(|r| r.skipped.is_none() && r.identical)
    }
}

/// Re-run every round of session `id` with its stored settings and preferences on
/// `backend`, and compare the plans with the stored ones (same seed and deterministic limits
/// → same plans). Nothing is written. Rounds run under a wall-clock limit, with several
/// workers, that were stopped, or that ran on another backend are skipped, with the reason.
pub fn replay(
    store: &Store,
    id: SessionId,
    backend: &dyn Backend,
    progress: &mut dyn FnMut(usize, RoundEvent),
) -> Result<ReplayReport, SessionError> {
    let session = store.load(id)?;
    let mut rounds = Vec::new();
    for stored in session.rounds() {
        let skip = if !stored.settings.is_deterministic() {
            Some("wall-clock limits or several workers: not reproducible".to_string())
        } else if stored.stopped {
            Some("the round was stopped early".to_string())
        } else if stored.backend != backend.name() {
            Some(format!(
                "it ran on {}, not {}",
                stored.backend,
                backend.name()
            ))
        } else {
            None
        };
        if skip.is_some() {
            rounds.push(RoundReplay {
                index: stored.index,
                skipped: skip,
                identical: false,
                plans: (stored.plans.len(), 0),
                difference: None,
            });
            continue;
        }
        let again = compute_round(
            session.problem(),
            &stored.settings,
            &stored.preferences,
            stored.index,
            backend,
            None,
            &stored.carry,
            &mut |ev| progress(stored.index, ev),
        )?;
        let difference = if again.plans != stored.plans {
            let first = again
                .plans
                .iter()
                .zip(&stored.plans)
                .position(|(a, b)| a != b)
                .unwrap_or(again.plans.len().min(stored.plans.len()));
            Some(format!(
                "Π_all differs from plan {first} on ({} plans stored, {} now)",
                stored.plans.len(),
                again.plans.len()
            ))
        } else if again.best != stored.best {
            Some(format!(
                "Π_b differs: {:?} stored, {:?} now",
                stored.best, again.best
            ))
        } else if again
            .shown
            .iter()
            .map(Shown::key)
            .ne(stored.shown.iter().map(Shown::key))
        {
            let a: Vec<usize> = stored.shown.iter().map(|s| s.plan).collect();
            let b: Vec<usize> = again.shown.iter().map(|s| s.plan).collect();
            Some(format!("shown plans differ: {a:?} stored, {b:?} now"))
        } else {
            None
        };
        rounds.push(RoundReplay {
            index: stored.index,
            skipped: None,
            identical: difference.is_none(),
            plans: (stored.plans.len(), again.plans.len()),
            difference,
        });
    }
    Ok(ReplayReport { rounds })
}
