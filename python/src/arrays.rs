//! numpy in and out. Inputs are read in place: a C-contiguous array of the right dtype is
//! borrowed read-only (`PyReadonlyArray`) and read as a slice, with no copy; any other layout
//! (a transposed or strided view) is read in logical order into one buffer. Outputs are Rust
//! vectors moved into numpy arrays (`PyArray::from_owned_array`), never copied.
//!
//! Every check says which argument is wrong and how: shape, dtype, non-finite values. They
//! raise `ValueError`, so that no input can reach the library in a form it would refuse with a
//! panic.

use std::borrow::Cow;

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{Element, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::value_error;

/// `obj` as a numpy array: itself, or `numpy.asarray(obj)` for anything else (a list, an
/// object with `__array__` such as an Open3D tensor's `.numpy()`).
fn as_ndarray<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyUntypedArray>> {
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        return Ok(a.clone());
    }
    let np = obj.py().import("numpy")?;
    let a = np.call_method1("asarray", (obj,))?;
    Ok(a.cast::<PyUntypedArray>()?.clone())
}

fn dtype_name(a: &Bound<'_, PyUntypedArray>) -> String {
    a.dtype()
        .str()
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// The array's elements as `T` in C order: borrowed where the array is C-contiguous.
fn read<'py, T: Element + Copy, R>(
    a: &Bound<'py, PyArrayDyn<T>>,
    f: impl FnOnce(&[T]) -> PyResult<R>,
) -> PyResult<R> {
    let ro = a.try_readonly()?;
    // `as_slice` also takes Fortran order (memory order), so ask for C order first.
    let data: Cow<'_, [T]> = match ro.as_slice() {
        Ok(s) if a.is_c_contiguous() => Cow::Borrowed(s),
        _ => Cow::Owned(ro.as_array().iter().copied().collect()),
    };
    f(&data)
}

/// The shape of `a` and its last dimension, checked to be one of `last`.
fn split_shape(
    a: &Bound<'_, PyUntypedArray>,
    name: &str,
    last: &[usize],
    what: &str,
) -> PyResult<(Vec<usize>, usize)> {
    let shape = a.shape().to_vec();
    match shape.split_last() {
        Some((&c, lead)) if !lead.is_empty() && last.contains(&c) => Ok((lead.to_vec(), c)),
        _ => Err(value_error(format!(
            "{name} must have shape {what}, got {shape:?}"
        ))),
    }
}

/// A float32 array of shape `(..., C)` with `C` one of `last` (at least two dimensions, as
/// Open3D asks), passed to `f` as (leading shape, C, C-order data).
pub fn with_f32_rows<R>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    last: &[usize],
    what: &str,
    f: impl FnOnce(&[usize], usize, &[f32]) -> PyResult<R>,
) -> PyResult<R> {
    let a = as_ndarray(obj)?;
    let (lead, cols) = split_shape(&a, name, last, what)?;
    let Ok(typed) = a.cast::<PyArrayDyn<f32>>() else {
        return Err(value_error(format!(
            "{name} must be float32, got {} (convert with .astype(numpy.float32))",
            dtype_name(&a)
        )));
    };
    read(typed, |data| f(&lead, cols, data))
}

/// An `(N, 3)` index array of uint32, int32 or int64, as u32 triples, each index checked to
/// be in `0..vertex_count`.
pub fn triangles(
    obj: &Bound<'_, PyAny>,
    name: &str,
    vertex_count: usize,
) -> PyResult<Vec<[u32; 3]>> {
    let a = as_ndarray(obj)?;
    if a.ndim() != 2 || a.shape()[1] != 3 {
        return Err(value_error(format!(
            "{name} must have shape (M, 3), got {:?}",
            a.shape()
        )));
    }
    let check = |i: usize, v: i64| -> PyResult<u32> {
        if v < 0 || v as u64 >= vertex_count as u64 {
            return Err(value_error(format!(
                "{name}: triangle {} has index {v}, outside 0..{vertex_count} (the vertex count)",
                i / 3
            )));
        }
        Ok(v as u32)
    };
    let triples = |flat: Vec<u32>| flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    if let Ok(t) = a.cast::<PyArrayDyn<u32>>() {
        return read(t, |d| {
            let v: PyResult<Vec<u32>> = d
                .iter()
                .enumerate()
                .map(|(i, &x)| check(i, x as i64))
                .collect();
            Ok(triples(v?))
        });
    }
    if let Ok(t) = a.cast::<PyArrayDyn<i32>>() {
        return read(t, |d| {
            let v: PyResult<Vec<u32>> = d
                .iter()
                .enumerate()
                .map(|(i, &x)| check(i, x as i64))
                .collect();
            Ok(triples(v?))
        });
    }
    if let Ok(t) = a.cast::<PyArrayDyn<i64>>() {
        return read(t, |d| {
            let v: PyResult<Vec<u32>> = d.iter().enumerate().map(|(i, &x)| check(i, x)).collect();
            Ok(triples(v?))
        });
    }
    Err(value_error(format!(
        "{name} must be uint32, int32 or int64, got {}",
        dtype_name(&a)
    )))
}

/// A small float64 matrix or vector (camera parameters) of exactly `shape`, from any real
/// dtype or a nested list.
pub fn f64_fixed(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let np = obj.py().import("numpy")?;
    let a = np
        .call_method1("asarray", (obj, "float64"))
        .map_err(|e| value_error(format!("{name}: not an array of numbers ({e})")))?;
    let a = a.cast::<PyArrayDyn<f64>>()?;
    if a.shape() != shape {
        return Err(value_error(format!(
            "{name} must have shape {shape:?}, got {:?}",
            a.shape()
        )));
    }
    let v = read(a, |d| Ok(d.to_vec()))?;
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(value_error(format!(
            "{name} must be finite, element {i} is {}",
            v[i]
        )));
    }
    Ok(v)
}

/// `data` moved into a numpy array of `shape` (no copy).
pub fn to_numpy<'py, T: Element>(
    py: Python<'py>,
    shape: Vec<usize>,
    data: Vec<T>,
) -> Bound<'py, PyArrayDyn<T>> {
    let arr = ArrayD::from_shape_vec(IxDyn(&shape), data)
        .expect("the caller sizes the data for the shape");
    PyArrayDyn::from_owned_array(py, arr)
}

/// `lead` with `tail` appended (an output's shape: the input's leading shape, then its own).
pub fn shape_with(lead: &[usize], tail: &[usize]) -> Vec<usize> {
    lead.iter().chain(tail).copied().collect()
}
