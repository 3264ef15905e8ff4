//! Long calls run off the GIL on a worker thread; the calling thread watches for Ctrl-C
//! (Python's pending signals) and, on one, sets the solve's stop token: the solve then ends
//! early and keeps the best found so far, as in the CLI. A panic on the worker becomes
//! `prefsched.Error`, never a Rust panic in Python.

use std::time::Duration;

use prefsched_cp::StopToken;
use pyo3::prelude::*;

use crate::errors::failure;

/// Stack of the worker thread (the CLI runs on the main thread's 8 MiB; deep models need it).
const STACK: usize = 64 << 20;
/// How often the caller looks for a pending signal.
const POLL: Duration = Duration::from_millis(50);

/// What the work returned, and whether Ctrl-C (or another signal handler raising) stopped it;
/// the signal's exception is kept so the caller can raise it when nothing was found.
pub(crate) struct Interrupted<T> {
    pub(crate) value: T,
    pub(crate) signal: Option<PyErr>,
}

/// Run `work` on a worker thread without the GIL; a pending signal stops `stop`.
pub(crate) fn run<T: Send>(
    py: Python<'_>,
    stop: &StopToken,
    work: impl FnOnce() -> T + Send,
) -> PyResult<Interrupted<T>> {
    let (joined, signal) = py.detach(|| {
        std::thread::scope(|s| {
            // The worker wakes the caller when it is done, so a short call returns at once
            // rather than at the next poll.
            let caller = std::thread::current();
            let handle = std::thread::Builder::new()
                .name("prefsched-solve".into())
                .stack_size(STACK)
                .spawn_scoped(s, move || {
                    let out = work();
                    caller.unpark();
                    out
                });
            let handle = match handle {
                Ok(h) => h,
                Err(e) => return (Err(format!("cannot start the solver thread: {e}")), None),
            };
            let mut signal = None;
            while !handle.is_finished() {
                std::thread::park_timeout(POLL);
                if signal.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        stop.stop();
                        signal = Some(e);
                    }
                }
            }
            let joined = handle.join().map_err(|panic| {
                let what = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "unknown panic".into());
                format!("internal error (please report it): {what}")
            });
            (joined, signal)
        })
    });
    match joined {
        Ok(value) => Ok(Interrupted { value, signal }),
        Err(msg) => Err(failure(msg)),
    }
}
