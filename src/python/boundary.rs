//! The boundary of `neckgym._core`: Python dicts as JSON values and back. A config, reset
//! options or an env state is read into a [`serde_json::Value`] ([`mapping_from_python`]) and
//! then by the typed path every JSON input takes ([`crate::json::from_value_checked`]), so an
//! error names the user's key path and bound and never a position in text; what Rust returns is
//! built as `json.loads` would build it ([`to_python`]).

use crate::env::config::EnvConfig;
use crate::env::ResetOptions;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple, PyType};
use pyo3::IntoPyObjectExt;
use serde::de::{DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::Value;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Deepest nesting read from Python: a config is two levels deep and a state four, and a list
/// that holds itself would otherwise never end.
const MAX_DEPTH: usize = 32;

/// The exception for a value of a Python type no config, option or state takes (an `object()`,
/// a set, a complex number): a TypeError, and a ValueError as every other refused input is.
static VALUE_TYPE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// neckgym._core.ValueTypeError, made once.
pub(super) fn value_type_error_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    VALUE_TYPE_ERROR
        .get_or_try_init(py, || {
            let bases = PyTuple::new(
                py,
                [py.get_type::<PyTypeError>(), py.get_type::<PyValueError>()],
            )?;
            let namespace = PyDict::new(py);
            namespace.set_item("__module__", "neckgym._core")?;
            namespace.set_item(
                "__doc__",
                "A value of a Python type no config, reset option or state takes; also a ValueError.",
            )?;
            let class = py
                .get_type::<PyType>()
                .call1(("ValueTypeError", bases, namespace))?;
            Ok::<_, PyErr>(class.cast_into::<PyType>()?.unbind())
        })
        .map(|t| t.bind(py))
}

/// Why a Python value has no JSON value, its key path first.
enum Refusal {
    /// Of a type JSON has no place for: a [`VALUE_TYPE_ERROR`].
    Type(String),
    /// A value JSON cannot hold (a non-finite number): a ValueError.
    Value(String),
}

/// One step of a key path: a mapping's key or a list's index.
enum Step {
    Key(String),
    Index(usize),
}

/// A key path as the Rust errors write it (`scenario_weights[2]`, `a.b`), with `: ` after it.
fn at(path: &[Step]) -> String {
    let mut s = String::new();
    for step in path {
        match step {
            Step::Key(k) if s.is_empty() => s.push_str(k),
            Step::Key(k) => s.extend([".", k.as_str()]),
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    if s.is_empty() {
        s
    } else {
        s + ": "
    }
}

/// `obj`'s type and (at most 40 characters of) its repr, for an error message.
fn described(obj: &Bound<'_, PyAny>) -> String {
    let name = obj
        .get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string());
    let repr = obj.repr().map_or_else(|_| String::new(), |r| r.to_string());
    let repr: String = match repr.char_indices().nth(40) {
        Some((cut, _)) => format!("{}…", &repr[..cut]),
        None => repr,
    };
    format!("{name} {repr}")
}

/// A finite float as a JSON number; NaN and ±inf, which JSON has none for, refused.
fn finite(x: f64, path: &[Step]) -> Result<Value, Refusal> {
    serde_json::Number::from_f64(x)
        .map(Value::Number)
        .ok_or_else(|| {
            let x = match x {
                x if x.is_nan() => "nan".to_string(),
                x if x > 0.0 => "inf".to_string(),
                _ => "-inf".to_string(),
            };
            Refusal::Value(format!("{}must be a finite number, got {x}", at(path)))
        })
}

/// Whether `obj` is a NumPy scalar or array (NumPy not importable: it is neither).
fn is_numpy(obj: &Bound<'_, PyAny>) -> bool {
    static TYPES: PyOnceLock<Py<PyTuple>> = PyOnceLock::new();
    let py = obj.py();
    let types = TYPES.get_or_try_init(py, || {
        let numpy = py.import("numpy")?;
        let types = PyTuple::new(py, [numpy.getattr("generic")?, numpy.getattr("ndarray")?])?;
        Ok::<_, PyErr>(types.unbind())
    });
    types.is_ok_and(|t| obj.is_instance(t.bind(py).as_any()).unwrap_or(false))
}

/// `obj` as a JSON value: a dict with string keys an object, a list or tuple an array, a bool
/// (before int, which it is too), an int (as i64 or u64, past them a float as JSON text reads
/// it), a finite float, a str, None; a NumPy scalar or array as the Python value `.tolist()`
/// gives, and any other object by its `__index__` (an int) or `__float__`. `path` is where
/// `obj` sits, for the errors.
fn value_from_python(
    obj: &Bound<'_, PyAny>,
    path: &mut Vec<Step>,
    depth: usize,
) -> Result<Value, Refusal> {
    let python_error = |path: &[Step], e: PyErr| Refusal::Value(format!("{}{e}", at(path)));
    if depth > MAX_DEPTH {
        return Err(Refusal::Value(format!(
            "{}nested more than {MAX_DEPTH} levels deep",
            at(path)
        )));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(i.into());
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(u.into());
        }
        return match obj.extract::<f64>() {
            Ok(x) => finite(x, path),
            Err(_) => Err(Refusal::Value(format!(
                "{}must be a finite number, got an integer of {} digits",
                at(path),
                obj.str()
                    .map_or(0, |s| s.to_string().trim_start_matches('-').len())
            ))),
        };
    }
    if let Ok(x) = obj.cast::<PyFloat>() {
        return finite(x.value(), path);
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return s
            .to_str()
            .map(|s| Value::String(s.to_owned()))
            .map_err(|e| python_error(path, e));
    }
    if let Ok(dict) = obj.cast::<PyDict>() {
        let mut map = serde_json::Map::with_capacity(dict.len());
        for (key, item) in dict.iter() {
            let Ok(key) = key.cast::<PyString>() else {
                return Err(Refusal::Type(format!(
                    "{}keys must be strings, got {}",
                    at(path),
                    described(&key)
                )));
            };
            let key = key.to_str().map_err(|e| python_error(path, e))?.to_owned();
            path.push(Step::Key(key.clone()));
            let value = value_from_python(&item, path, depth + 1)?;
            path.pop();
            map.insert(key, value);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in obj
            .try_iter()
            .map_err(|e| python_error(path, e))?
            .enumerate()
        {
            let item = item.map_err(|e| python_error(path, e))?;
            path.push(Step::Index(i));
            items.push(value_from_python(&item, path, depth + 1)?);
            path.pop();
        }
        return Ok(Value::Array(items));
    }
    // NumPy's values (np.int64 is no int, np.float32 no float, np.bool_ no bool) as Python's
    if is_numpy(obj) {
        let plain = obj
            .call_method0("tolist")
            .map_err(|e| python_error(path, e))?;
        return value_from_python(&plain, path, depth + 1);
    }
    let has = |name: &str| obj.hasattr(name).unwrap_or(false);
    if has("__index__") {
        let index = obj
            .call_method0("__index__")
            .map_err(|e| python_error(path, e))?;
        if index.is_instance_of::<PyInt>() {
            return value_from_python(&index, path, depth + 1);
        }
    } else if has("__float__") {
        let x = obj.extract::<f64>().map_err(|e| python_error(path, e))?;
        return finite(x, path);
    }
    Err(Refusal::Type(format!(
        "{}expected a number, string, bool, list, dict or None, got {}",
        at(path),
        described(obj)
    )))
}

/// A dict `obj` as a JSON object, any error `invalid {what}: <key path>: …`.
pub(super) fn mapping_from_python(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Value> {
    if !obj.is_instance_of::<PyDict>() {
        let e = format!(
            "invalid {what}: expected a dict of keys to values, got {}",
            described(obj)
        );
        return Err(PyErr::from_type(
            value_type_error_type(obj.py())?.clone(),
            e,
        ));
    }
    value_from_python(obj, &mut Vec::new(), 0).map_err(|refusal| match refusal {
        Refusal::Value(e) => value_error(format!("invalid {what}: {e}")),
        Refusal::Type(e) => match value_type_error_type(obj.py()) {
            Ok(t) => PyErr::from_type(t.clone(), format!("invalid {what}: {e}")),
            Err(e) => e,
        },
    })
}

/// The env config of a dict (None: the defaults).
pub(super) fn config_from(config: Option<&Bound<'_, PyAny>>) -> PyResult<EnvConfig> {
    let value = match config {
        Some(c) => mapping_from_python(c, "env config")?,
        None => Value::Object(Default::default()),
    };
    crate::json::from_value_checked(value, "env config", EnvConfig::validate).map_err(value_error)
}

/// The reset options of a dict (None: none).
pub(super) fn reset_options_from(options: Option<&Bound<'_, PyAny>>) -> PyResult<ResetOptions> {
    match options {
        Some(o) => {
            let value = mapping_from_python(o, "reset options")?;
            crate::json::from_value_checked(value, "reset options", ResetOptions::validate)
                .map_err(value_error)
        }
        None => Ok(ResetOptions::default()),
    }
}

/// Builds from a JSON document (by any serde deserialiser) what `json.loads` builds: dicts in
/// the document's order, ints and floats as written.
struct PythonSeed<'py>(Python<'py>);

impl<'de, 'py> DeserializeSeed<'de> for PythonSeed<'py> {
    type Value = Bound<'py, PyAny>;

    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de, 'py> Visitor<'de> for PythonSeed<'py> {
    type Value = Bound<'py, PyAny>;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Self::Value, E> {
        Ok(PyBool::new(self.0, v).to_owned().into_any())
    }
    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
        v.into_bound_py_any(self.0).map_err(E::custom)
    }
    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
        v.into_bound_py_any(self.0).map_err(E::custom)
    }
    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
        Ok(PyFloat::new(self.0, v).into_any())
    }
    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Ok(PyString::new(self.0, v).into_any())
    }
    fn visit_unit<E: serde::de::Error>(self) -> Result<Self::Value, E> {
        Ok(self.0.None().into_bound(self.0))
    }
    fn visit_none<E: serde::de::Error>(self) -> Result<Self::Value, E> {
        self.visit_unit()
    }
    fn visit_some<D: serde::Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        self.deserialize(d)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let list = PyList::empty(self.0);
        while let Some(item) = seq.next_element_seed(PythonSeed(self.0))? {
            list.append(item).map_err(serde::de::Error::custom)?;
        }
        Ok(list.into_any())
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let dict = PyDict::new(self.0);
        while let Some(key) = map.next_key::<String>()? {
            let value = map.next_value_seed(PythonSeed(self.0))?;
            dict.set_item(key, value)
                .map_err(serde::de::Error::custom)?;
        }
        Ok(dict.into_any())
    }
}

/// The Python value of the JSON document `text`, as `json.loads(text)` gives it.
pub(super) fn json_to_python<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    let mut de = serde_json::Deserializer::from_str(text);
    PythonSeed(py)
        .deserialize(&mut de)
        .and_then(|obj| de.end().map(|()| obj))
        .map_err(|e| PyRuntimeError::new_err(format!("cannot build the Python value: {e}")))
}

/// `value` as Python objects, as serde_json writes it (NaN as None) and `json.loads` reads it:
/// a struct's dict in its fields' order, which a `serde_json::Value` (its keys sorted) loses.
pub(super) fn to_python<'py, T: serde::Serialize + ?Sized>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise: {e}")))?;
    json_to_python(py, &text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;
    use std::ffi::CStr;

    /// The JSON value of the Python expression `expr`, or the refusal's message.
    fn read(expr: &CStr) -> Result<Value, String> {
        Python::initialize();
        Python::attach(|py| {
            let obj = py.eval(expr, None, None).expect("the expression evaluates");
            value_from_python(&obj, &mut Vec::new(), 0).map_err(|r| match r {
                Refusal::Type(e) => format!("type: {e}"),
                Refusal::Value(e) => format!("value: {e}"),
            })
        })
    }

    #[test]
    fn python_values_read_as_the_json_values_they_mean() {
        let value = read(
            c"{'a': [1, -2, 2.5, True, False, None, 'x', (3, 4)], 'b': {'c': 2**64 - 1, 'd': 2**70}}",
        );
        let want = json!({"a": [1, -2, 2.5, true, false, null, "x", [3, 4]],
                          "b": {"c": u64::MAX, "d": 2f64.powi(70)}});
        assert_eq!(value, Ok(want));
        // a bool is an int in Python: it stays a bool
        assert_eq!(read(c"True"), Ok(Value::Bool(true)));
        assert!(read(c"1").unwrap().is_i64() && read(c"1.0").unwrap().is_f64());
        // __index__ is an int, __float__ a float (Decimal), a float subclass a float
        let objects = c"(type('I', (), {'__index__': lambda self: 7})(), __import__('decimal').Decimal('0.5'))";
        assert_eq!(read(objects), Ok(json!([7, 0.5])));
    }

    #[test]
    fn a_refusal_names_the_key_path_and_what_was_there() {
        let cases: [(&CStr, &str); 8] = [
            (
                c"{'a': {'b': [1.0, float('nan')]}}",
                "value: a.b[1]: must be a finite number, got nan",
            ),
            (
                c"{'x': -float('inf')}",
                "value: x: must be a finite number, got -inf",
            ),
            (
                c"{'x': 10**400}",
                "value: x: must be a finite number, got an integer of 401 digits",
            ),
            (
                c"{'s': [object()]}",
                "type: s[0]: expected a number, string, bool, list, dict or None, got object <object object at",
            ),
            (
                c"{'s': {1, 2}}",
                "type: s: expected a number, string, bool, list, dict or None, got set {1, 2}",
            ),
            (c"{'w': 1j}", "type: w: expected a number, string, bool, list, dict or None, got complex 1j"),
            (c"{'m': {1: 2}}", "type: m: keys must be strings, got int 1"),
            (
                c"(lambda l: (l.append(l), {'l': l})[1])([])",
                "value: l[0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0]: nested more than 32 levels deep",
            ),
        ];
        for (expr, says) in cases {
            let e = read(expr).expect_err("refused");
            assert!(e.starts_with(says), "{e}");
        }
    }

    #[test]
    fn a_bad_config_or_option_raises_naming_its_field_as_a_value_error() {
        Python::initialize();
        Python::attach(|py| {
            let error = |expr: &CStr, options: bool| {
                let obj = py.eval(expr, None, None).unwrap();
                let e = if options {
                    reset_options_from(Some(&obj)).unwrap_err()
                } else {
                    config_from(Some(&obj)).map(|_| ()).unwrap_err()
                };
                assert!(e.is_instance_of::<PyValueError>(py), "{e}");
                (e.is_instance_of::<PyTypeError>(py), e.value(py).to_string())
            };
            let nan = error(c"{'onset_shift_ms': float('nan')}", true);
            assert_eq!(
                nan,
                (
                    false,
                    "invalid reset options: onset_shift_ms: must be a finite number, got nan"
                        .into()
                )
            );
            let bound = error(c"{'sensor_noise': 2}", false);
            assert_eq!(
                bound.1,
                "invalid env config: sensor_noise: must lie in [0, 1] (normalised units), got 2"
            );
            let object = error(c"{'scenarios': [object()]}", false);
            assert!(
                object.0
                    && object
                        .1
                        .starts_with("invalid env config: scenarios[0]: expected")
            );
            let not_a_dict = error(c"[('task', 'protect')]", false);
            assert!(
                not_a_dict.0
                    && not_a_dict
                        .1
                        .starts_with("invalid env config: expected a dict")
            );
            let task = error(c"{'task': 3}", false);
            assert!(
                task.1.ends_with("expected the name of a choice (a string)"),
                "{}",
                task.1
            );
            let config = py
                .eval(c"{'task': 'protect', 'duration_ms': 50}", None, None)
                .unwrap();
            let config = config_from(Some(&config)).unwrap();
            assert_eq!(config.task, crate::env::config::Task::Protect);
            assert_eq!(config.duration_ms, Some(50.0));
            assert_eq!(config_from(None).unwrap(), EnvConfig::default());
        });
    }

    #[test]
    fn rust_values_become_what_json_loads_gives_in_field_order() {
        Python::initialize();
        Python::attach(|py| {
            let loads = py.import("json").unwrap().getattr("loads").unwrap();
            let config = EnvConfig::default();
            let ours = to_python(py, &config).unwrap();
            let theirs = loads.call1((config.to_json(),)).unwrap();
            assert!(ours.eq(&theirs).unwrap());
            let keys = |d: &Bound<'_, PyAny>| -> Vec<String> {
                d.cast::<PyDict>().unwrap().keys().extract().unwrap()
            };
            assert_eq!(keys(&ours), keys(&theirs)); // a struct's fields in order
            assert_eq!(keys(&ours)[..2], ["scenarios", "scenario_order"]);
            // ints stay ints and floats floats, NaN is None, as serde_json writes them
            let text = r#"{"z": [1, 1.0, -3, 18446744073709551615, null, true, "é\n"], "a": {}}"#;
            let ours = json_to_python(py, text).unwrap();
            assert!(ours.eq(loads.call1((text,)).unwrap()).unwrap());
            assert_eq!(keys(&ours), ["z", "a"]);
            let z = ours.get_item("z").unwrap();
            assert!(z.get_item(1).unwrap().is_instance_of::<PyFloat>());
            assert!(z.get_item(0).unwrap().is_exact_instance_of::<PyInt>());
            assert!(to_python(py, &[f64::NAN])
                .unwrap()
                .get_item(0)
                .unwrap()
                .is_none());
            // any deserialiser drives it: a Value too, its keys sorted
            let from_value = PythonSeed(py)
                .deserialize(json!({"b": [1], "a": 2.5}))
                .unwrap();
            assert_eq!(keys(&from_value), ["a", "b"]);
            // and a dict read back gives the value it came from
            let value = json!({"a": [1, 2.5, null, {"b": false}], "c": "x"});
            let obj = to_python(py, &value).unwrap();
            assert_eq!(mapping_from_python(&obj, "test").unwrap(), value);
        });
    }
}
