//! The library's option enums from and to their names: the kebab-case names of their serde
//! form, the same words as the configuration's (`"plane-stress"`, `"anderson"`).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// The variant of `T` called `value`; `what` names the argument in the ValueError, which
/// lists the names allowed.
pub(crate) fn choice<T: DeserializeOwned>(what: &str, value: &str) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(value.to_string()))
        .map_err(|e| PyValueError::new_err(format!("`{what}`: {e}")))
}

/// The name of `value`, a unit variant of a kebab-case serde enum.
pub(crate) fn name_of<T: Serialize>(value: &T) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        other => format!("{other:?}"),
    }
}
