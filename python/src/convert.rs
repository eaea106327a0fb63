//! Arguments from Python (numbers and array-likes, checked) and results to Python (numpy
//! arrays, dictionaries).

use crate::error::{Error, Result};
use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::Path;

/// Accepts a finite number, naming it in the error.
pub fn finite(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(format!("invalid {name} {v:?}: must be a finite number")))
    }
}

/// A 1-D array-like (or a single number) of finite numbers.
pub fn list(obj: &Bound<'_, PyAny>, name: &str) -> Result<Vec<f64>> {
    let v = match obj.extract::<f64>() {
        Ok(x) => vec![x],
        Err(_) => {
            let a = obj
                .extract::<PyArrayLike1<'_, f64, AllowTypeChange>>()
                .map_err(|_| Error::invalid(format!("invalid {name}: expected a number or a 1-D array of numbers")))?;
            a.as_array().to_vec()
        }
    };
    if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
        return Err(Error::invalid(format!(
            "invalid {name}: every value must be a finite number, got {bad:?}"
        )));
    }
    Ok(v)
}

/// An optional 1-D array-like, as [`list`].
pub fn optional_list(obj: Option<&Bound<'_, PyAny>>, name: &str) -> Result<Option<Vec<f64>>> {
    match obj {
        Some(o) if !o.is_none() => Ok(Some(list(o, name)?)),
        _ => Ok(None),
    }
}

/// Exactly `N` numbers, naming the argument and the robot's size in the error.
pub fn exactly<const N: usize>(v: &[f64], name: &str, what: &str) -> Result<[f64; N]> {
    v.try_into().map_err(|_| {
        Error::invalid(format!(
            "invalid {name}: {what}, so {name} takes {N} number{}, got {}",
            if N == 1 { "" } else { "s" },
            v.len()
        ))
    })
}

/// The largest file read (robot files, gait files).
const MAX_FILE: u64 = 1 << 20;

/// The text of a robot file, read in bounded memory.
pub fn read_text(path: &Path) -> Result<String> {
    use std::io::Read;
    let name = path.display();
    if path.is_dir() {
        return Err(Error::file(format!("cannot read robot file {name}: it is a folder")));
    }
    let f = std::fs::File::open(path).map_err(|e| Error::file(format!("cannot read robot file {name}: {e}")))?;
    let mut bytes = Vec::new();
    f.take(MAX_FILE + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::file(format!("cannot read robot file {name}: {e}")))?;
    if bytes.len() as u64 > MAX_FILE {
        return Err(Error::file(format!(
            "cannot read robot file {name}: larger than {MAX_FILE} bytes"
        )));
    }
    String::from_utf8(bytes).map_err(|_| Error::file(format!("cannot read robot file {name}: not UTF-8 text")))
}

/// A 1-D float64 array.
pub fn array1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// A 2-D float64 array of `rows` rows from row-major data (`data.len() == rows * cols`).
pub fn array2<'py>(py: Python<'py>, rows: usize, cols: usize, data: Vec<f64>) -> Result<Bound<'py, PyArray2<f64>>> {
    Array2::from_shape_vec((rows, cols), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| Error::new(crate::error::Kind::Other, format!("internal shape error: {e}")))
}

/// A 3-D float64 array from row-major data.
pub fn array3<'py>(py: Python<'py>, shape: [usize; 3], data: Vec<f64>) -> Result<Bound<'py, PyArray3<f64>>> {
    Array3::from_shape_vec((shape[0], shape[1], shape[2]), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| Error::new(crate::error::Kind::Other, format!("internal shape error: {e}")))
}

/// A 2-D array of fixed-size rows.
pub fn rows<'py, const C: usize>(py: Python<'py>, rows: &[[f64; C]]) -> Result<Bound<'py, PyArray2<f64>>> {
    array2(py, rows.len(), C, rows.iter().flatten().copied().collect())
}

/// A 1-D array, or `None`.
pub fn optional_array<'py>(py: Python<'py>, v: Option<[f64; 3]>) -> Option<Bound<'py, PyArray1<f64>>> {
    v.map(|v| array1(py, v.to_vec()))
}

/// A new dictionary with string keys.
pub fn dict(py: Python<'_>) -> Bound<'_, PyDict> {
    PyDict::new(py)
}

/// Converts a JSON value (of the library's serialised results) to Python objects.
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt;
    Ok(match v {
        serde_json::Value::Null => py.None().into_bound(py),
        serde_json::Value::Bool(b) => b.into_bound_py_any(py)?,
        serde_json::Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => u.into_bound_py_any(py)?,
            (_, Some(i), _) => i.into_bound_py_any(py)?,
            (_, _, f) => f.unwrap_or(f64::NAN).into_bound_py_any(py)?,
        },
        serde_json::Value::String(s) => s.into_bound_py_any(py)?,
        serde_json::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any()
        }
        serde_json::Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}
