//! JSON values to Python objects and back (dicts, lists, str, int, float, bool, None).

use pyo3::exceptions::{PyOverflowError, PyRecursionError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyList, PyModule};
use serde_json::Value;

use crate::errors::bad;

/// A JSON value as the Python object `json.loads` would give.
pub(crate) fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(f)) => f.into_pyobject(py)?.into_any(),
            (None, None) => n.to_string().into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// From Python data to JSON text: `json.dumps`, and where it refuses, a walk that turns numpy
/// scalars and arrays (anything with `.item()` of shape `()`, or `.tolist()`) into plain values
/// and refuses numbers JSON cannot hold (NaN, ±inf) with the path of the field that holds one.
const PLAIN: &std::ffi::CStr = cr#"
import json, math

def _plain(o, path):
    if o is None or isinstance(o, (bool, str, int)):
        return o
    if isinstance(o, float):
        if math.isfinite(o):
            return o
        raise ValueError(f"{path}: {o} is not a number (JSON holds only finite numbers)")
    if isinstance(o, dict):
        out = {}
        for k, v in o.items():
            if isinstance(k, bool) or not isinstance(k, (str, int)):
                raise TypeError(f"{path}: the key {k!r} is not a string")
            out[str(k)] = _plain(v, f"{path}.{k}")
        return out
    if isinstance(o, (list, tuple)):
        return [_plain(v, f"{path}[{i}]") for i, v in enumerate(o)]
    item = getattr(o, "item", None)
    if callable(item) and getattr(o, "shape", None) == ():
        return _plain(item(), path)
    tolist = getattr(o, "tolist", None)
    if callable(tolist):
        return _plain(tolist(), path)
    raise TypeError(f"{path}: {type(o).__name__} is not JSON data")

def dumps(o, path):
    # Plain data at the C encoder's speed; the walk only for what it refuses (numpy values,
    # NaN, other types), to convert them or to say where they are.
    try:
        return json.dumps(o, allow_nan=False)
    except (TypeError, ValueError):
        return json.dumps(_plain(o, path), allow_nan=False)
"#;

static PLAIN_MODULE: PyOnceLock<Py<PyModule>> = PyOnceLock::new();

/// A Python object (dicts, lists, str, numbers, bool, None, numpy scalars and arrays) as JSON;
/// what cannot be JSON is bad input naming `what` and the field. An exception that is not about
/// the data (`KeyboardInterrupt`, `MemoryError`, …) is raised as it is.
pub(crate) fn from_py(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Value> {
    let py = obj.py();
    let module = PLAIN_MODULE.get_or_try_init(py, || {
        PyModule::from_code(py, PLAIN, c"prefsched_plain.py", c"prefsched._plain")
            .map(Bound::unbind)
    })?;
    let text: String = match module.bind(py).call_method1("dumps", (obj, what)) {
        Ok(t) => t.extract()?,
        Err(e) if e.is_instance_of::<PyRecursionError>(py) => {
            return Err(bad(format!(
                "{what}: not JSON data: nested too deeply, or it holds itself"
            )))
        }
        Err(e)
            if e.is_instance_of::<PyTypeError>(py)
                || e.is_instance_of::<PyValueError>(py)
                || e.is_instance_of::<PyOverflowError>(py) =>
        {
            // The walk's own errors begin with the field's path; another (from a method of
            // the object itself) gets the argument's name.
            let msg = e.value(py).to_string();
            return Err(bad(if msg.starts_with(what) {
                msg
            } else {
                format!("{what}: not JSON data: {msg}")
            }));
        }
        Err(e) => return Err(e),
    };
    serde_json::from_str(&text).map_err(|e| bad(format!("{what}: not JSON data: {e}")))
}
