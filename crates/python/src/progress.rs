//! A `progress` callable given by the caller of a long run: called with a dict per event
//! from the worker thread (taking the GIL for the call). What it raises is not swallowed: the
//! first exception stops the run (its stop token), and the caller re-raises it once the run
//! has ended — except `KeyboardInterrupt`, which counts as Ctrl-C (the run returns what it
//! found so far, as for Ctrl-C pressed anywhere else).

use std::sync::Mutex;

use prefsched_cp::StopToken;
use pyo3::exceptions::{PyKeyboardInterrupt, PyTypeError};
use pyo3::prelude::*;
use serde_json::Value;

use crate::convert::to_py;
use crate::interrupt::Interrupted;

/// The callable (if any), the run's stop token and the first exception it raised.
pub(crate) struct Progress<'a> {
    callback: Option<&'a Py<PyAny>>,
    stop: &'a StopToken,
    raised: Mutex<Option<PyErr>>,
}

impl<'a> Progress<'a> {
    /// A reporter for `callback`; a `progress` that cannot be called is a `TypeError` at once.
    pub(crate) fn new(
        py: Python<'_>,
        callback: Option<&'a Py<PyAny>>,
        stop: &'a StopToken,
    ) -> PyResult<Self> {
        if let Some(cb) = callback {
            if !cb.bind(py).is_callable() {
                let ty = cb.bind(py).get_type().name()?.to_string();
                return Err(PyTypeError::new_err(format!(
                    "progress must be callable (a function of one dict), got {ty}"
                )));
            }
        }
        Ok(Progress {
            callback,
            stop,
            raised: Mutex::new(None),
        })
    }

    /// Call the callable with `event` (nothing once it has raised).
    pub(crate) fn tell(&self, event: Value) {
        let Some(cb) = self.callback else { return };
        let Ok(mut raised) = self.raised.lock() else {
            return;
        };
        if raised.is_some() {
            return;
        }
        let result = Python::attach(|py| {
            let ev = to_py(py, &event)?;
            cb.call1(py, (ev,)).map(|_| ())
        });
        if let Err(e) = result {
            self.stop.stop();
            *raised = Some(e);
        }
    }

    /// Settle a finished run: a `KeyboardInterrupt` from the callable becomes the run's signal
    /// (when no other came), any other exception is returned for the caller to raise.
    pub(crate) fn settle<T>(self, py: Python<'_>, run: &mut Interrupted<T>) -> PyResult<()> {
        let raised = self.raised.into_inner().ok().flatten();
        match raised {
            Some(e) if e.is_instance_of::<PyKeyboardInterrupt>(py) => {
                if run.signal.is_none() {
                    run.signal = Some(e);
                }
                Ok(())
            }
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}
