//! Solves off the request threads: a bounded pool of blocking workers and the table of rounds
//! now running (their progress and their stop tokens).
//!
//! A request that starts a round only registers it and returns; the round runs on tokio's
//! blocking pool once one of `workers` permits is free, so a long solve never holds an async
//! worker and at most `workers` solves compete for the cores. Other sessions' pages, their
//! preference edits and their own queued rounds stay responsive meanwhile.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

use prefsched_cp::StopToken;
use serde::Serialize;
use tokio::sync::Semaphore;

/// What a running (or queued) round has done so far.
#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub struct RoundProgress {
    /// Whether the round is still queued or running.
    pub running: bool,
    /// Whether it waits for a free worker.
    pub queued: bool,
    /// Steps finished: the seed solve, each diverse round, the selection.
    pub done: usize,
    /// Steps in all.
    pub steps: usize,
    /// One line for people: "round 2 of 4", "waiting for a free solver".
    pub message: String,
    /// Whether a cancel was requested.
    pub cancelled: bool,
}

impl RoundProgress {
    fn idle() -> RoundProgress {
        RoundProgress {
            running: false,
            queued: false,
            done: 0,
            steps: 0,
            message: "no round is running".into(),
            cancelled: false,
        }
    }
}

struct Running {
    progress: RoundProgress,
    stop: StopToken,
}

/// The worker pool and the running rounds, keyed by session id.
#[derive(Clone)]
pub(crate) struct Jobs {
    permits: Arc<Semaphore>,
    running: Arc<Mutex<HashMap<i64, Running>>>,
    /// The last failure of a session's round, shown once on its page.
    failures: Arc<Mutex<HashMap<i64, String>>>,
    /// Per session: why its hard preferences cannot hold (shown beside them until the next
    /// round or preference change).
    conflicts: Arc<Mutex<HashMap<i64, String>>>,
    /// Per session: the last "what each preference costs" answer (round, plan, lines).
    whys: Arc<Mutex<HashMap<i64, WhyAnswer>>>,
}

/// What each preference costs one plan, in words.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct WhyAnswer {
    /// The round.
    pub(crate) round: usize,
    /// The plan (index into the round's plans).
    pub(crate) plan: usize,
    /// One line per preference in force.
    pub(crate) lines: Vec<String>,
}

/// Handle given to a round's blocking closure to report progress.
#[derive(Clone)]
pub(crate) struct Reporter {
    session: i64,
    running: Arc<Mutex<HashMap<i64, Running>>>,
}

impl Reporter {
    /// Record that `done` of `steps` steps are finished.
    pub(crate) fn report(&self, done: usize, steps: usize, message: String) {
        let mut map = self.running.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(r) = map.get_mut(&self.session) {
            r.progress.queued = false;
            r.progress.done = done;
            r.progress.steps = steps;
            r.progress.message = message;
        }
    }
}

impl Jobs {
    /// A pool running at most `workers` solves at once (at least one).
    pub(crate) fn new(workers: usize) -> Jobs {
        Jobs {
            permits: Arc::new(Semaphore::new(workers.max(1))),
            running: Arc::default(),
            failures: Arc::default(),
            conflicts: Arc::default(),
            whys: Arc::default(),
        }
    }

    /// Register a round of `session`; `None` if one is already queued or running.
    pub(crate) fn register(&self, session: i64, steps: usize) -> Option<(StopToken, Reporter)> {
        let mut map = self.running.lock().unwrap_or_else(PoisonError::into_inner);
        if map.contains_key(&session) {
            return None;
        }
        let stop = StopToken::new();
        map.insert(
            session,
            Running {
                progress: RoundProgress {
                    running: true,
                    queued: true,
                    done: 0,
                    steps,
                    message: "waiting for a free solver".into(),
                    cancelled: false,
                },
                stop: stop.clone(),
            },
        );
        Some((
            stop,
            Reporter {
                session,
                running: self.running.clone(),
            },
        ))
    }

    /// Run `work` on the blocking pool once a permit is free, then forget the round of
    /// `session`; a failure (an `Err`, or a panic in `work`) is kept for [`Jobs::take_failure`].
    pub(crate) fn spawn<F>(&self, session: i64, work: F)
    where
        F: FnOnce() -> Result<(), String> + Send + 'static,
    {
        let jobs = self.clone();
        tokio::spawn(async move {
            let outcome = match jobs.permits.clone().acquire_owned().await {
                Ok(permit) => {
                    let joined = tokio::task::spawn_blocking(work).await;
                    drop(permit);
                    match joined {
                        Ok(r) => r,
                        Err(e) => Err(format!("the round stopped unexpectedly: {e}")),
                    }
                }
                Err(_) => Err("the server is shutting down".into()),
            };
            if let Err(msg) = outcome {
                jobs.failures
                    .lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .insert(session, msg);
            }
            jobs.running
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .remove(&session);
        });
    }

    /// The progress of `session`'s round (not running when there is none).
    pub(crate) fn progress(&self, session: i64) -> RoundProgress {
        let map = self.running.lock().unwrap_or_else(PoisonError::into_inner);
        map.get(&session)
            .map_or_else(RoundProgress::idle, |r| r.progress.clone())
    }

    /// Ask `session`'s round to stop (it keeps what it found). False when none runs.
    pub(crate) fn cancel(&self, session: i64) -> bool {
        let mut map = self.running.lock().unwrap_or_else(PoisonError::into_inner);
        match map.get_mut(&session) {
            Some(r) => {
                r.stop.stop();
                r.progress.cancelled = true;
                r.progress.message = "cancelling: keeping the plans found so far".into();
                true
            }
            None => false,
        }
    }

    /// The failure of `session`'s last round, if not shown yet (it stays).
    pub(crate) fn peek_failure(&self, session: i64) -> Option<String> {
        self.failures
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .get(&session)
            .cloned()
    }

    /// Record (or, with `None`, clear) why `session`'s hard preferences cannot hold.
    pub(crate) fn set_conflict(&self, session: i64, conflict: Option<String>) {
        let mut map = self
            .conflicts
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        match conflict {
            Some(c) => map.insert(session, c),
            None => map.remove(&session),
        };
    }

    /// Why `session`'s hard preferences cannot hold, if a round found they cannot.
    pub(crate) fn conflict(&self, session: i64) -> Option<String> {
        self.conflicts
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .get(&session)
            .cloned()
    }

    /// Keep the last "what each preference costs" answer of `session`.
    pub(crate) fn set_why(&self, session: i64, answer: WhyAnswer) {
        self.whys
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .insert(session, answer);
    }

    /// The last "what each preference costs" answer of `session`.
    pub(crate) fn why(&self, session: i64) -> Option<WhyAnswer> {
        self.whys
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .get(&session)
            .cloned()
    }

    /// Run `work` on the blocking pool under one of the pool's permits (so it competes for
    /// the cores like a round) and wait for it.
    pub(crate) async fn run_blocking<T, F>(&self, work: F) -> Result<T, String>
    where
        T: Send + 'static,
        F: FnOnce() -> Result<T, String> + Send + 'static,
    {
        let permit = self
            .permits
            .clone()
            .acquire_owned()
            .await
            .map_err(|_| "the server is shutting down".to_string())?;
        let joined = tokio::task::spawn_blocking(work).await;
        drop(permit);
        joined.map_err(|e| format!("the re-solve stopped unexpectedly: {e}"))?
    }

    /// The failure of `session`'s last round, once.
    pub(crate) fn take_failure(&self, session: i64) -> Option<String> {
        self.failures
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .remove(&session)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    async fn wait_idle(jobs: &Jobs, session: i64) {
        let t = Instant::now();
        while jobs.progress(session).running {
            assert!(t.elapsed() < Duration::from_secs(10), "round never ended");
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn one_round_per_session_and_failures_are_kept_once() {
        let jobs = Jobs::new(1);
        let (_stop, reporter) = jobs.register(1, 3).expect("first round registers");
        assert!(
            jobs.register(1, 3).is_none(),
            "second round of the same session"
        );
        assert!(jobs.progress(1).queued);
        jobs.spawn(1, move || {
            reporter.report(2, 3, "round 2 of 3".into());
            Err("solver unavailable".into())
        });
        wait_idle(&jobs, 1).await;
        assert_eq!(jobs.take_failure(1).as_deref(), Some("solver unavailable"));
        assert_eq!(jobs.take_failure(1), None);
        assert!(jobs.register(1, 3).is_some(), "a new round after the end");
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn cancel_reaches_the_blocking_work() {
        let jobs = Jobs::new(2);
        let (stop, _) = jobs.register(7, 1).unwrap();
        jobs.spawn(7, move || {
            let t = Instant::now();
            while !stop.is_stopped() {
                if t.elapsed() > Duration::from_secs(10) {
                    return Err("never cancelled".into());
                }
                std::thread::sleep(Duration::from_millis(2));
            }
            Ok(())
        });
        assert!(jobs.cancel(7));
        wait_idle(&jobs, 7).await;
        assert_eq!(jobs.take_failure(7), None);
        assert!(!jobs.cancel(7));
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_panicking_round_is_a_failure_not_a_lost_server() {
        let jobs = Jobs::new(1);
        jobs.register(3, 1).unwrap();
        jobs.spawn(3, || panic!("boom"));
        wait_idle(&jobs, 3).await;
        let msg = jobs.take_failure(3).unwrap();
        assert!(msg.contains("stopped unexpectedly"), "{msg}");
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn the_pool_bounds_concurrent_solves() {
        let jobs = Jobs::new(2);
        let live = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let peak = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        for s in 0..6 {
            jobs.register(s, 1).unwrap();
            let (live, peak) = (live.clone(), peak.clone());
            jobs.spawn(s, move || {
                use std::sync::atomic::Ordering::SeqCst;
                let n = live.fetch_add(1, SeqCst) + 1;
                peak.fetch_max(n, SeqCst);
                std::thread::sleep(Duration::from_millis(30));
                live.fetch_sub(1, SeqCst);
                Ok(())
            });
        }
        for s in 0..6 {
            wait_idle(&jobs, s).await;
        }
        assert_eq!(peak.load(std::sync::atomic::Ordering::SeqCst), 2);
    }
}
