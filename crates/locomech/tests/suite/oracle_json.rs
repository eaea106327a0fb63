//! Reading the reference data the SymPy oracles in `tests/oracle/` wrote: numbers, vectors and
//! flattened matrices of a JSON document, its named cases, and the relative error the tests
//! compare them by.

use serde_json::Value;

pub fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

pub fn array<const N: usize>(v: &Value) -> [f64; N] {
    nums(v).try_into().unwrap()
}

/// The rows of a JSON matrix, flattened.
pub fn flat(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().flat_map(nums).collect()
}

/// `max |got − want| / max |want|`.
pub fn rel_err(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let dev = got.iter().zip(want).fold(0.0f64, |m, (g, w)| m.max((g - w).abs()));
    if scale == 0.0 { dev } else { dev / scale }
}

/// The oracle's case called `name`.
pub fn case<'a>(data: &'a Value, name: &str) -> &'a Value {
    data["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("the oracle has no case {name}"))
}
