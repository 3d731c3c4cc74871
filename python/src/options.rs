//! The `method=` and `accel=` arguments: the CLI's names ([`Method::from_name`],
//! [`Accel::from_name`]), `None` for the scene's default.

use pyo3::PyResult;
use tuvcast::{Accel, Method};

use crate::errors::value_error;

/// What a query runs with: the intersection method and the acceleration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Choice {
    pub method: Method,
    pub accel: Accel,
}

impl Choice {
    /// `self` with the given names replacing its fields.
    pub fn with_names(self, method: Option<&str>, accel: Option<&str>) -> PyResult<Choice> {
        Ok(Choice {
            method: method.map_or(Ok(self.method), parse_method)?,
            accel: accel.map_or(Ok(self.accel), parse_accel)?,
        })
    }
}

pub fn parse_method(s: &str) -> PyResult<Method> {
    Method::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        value_error(format!("unknown method {s:?}: one of {}", names.join(", ")))
    })
}

pub fn parse_accel(s: &str) -> PyResult<Accel> {
    Accel::from_name(s).ok_or_else(|| {
        value_error(format!(
            "unknown accel {s:?}: one of none, bvh (or flat), two-level, auto"
        ))
    })
}
