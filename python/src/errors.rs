//! The library's errors as Python exceptions, with the library's own messages (the whole
//! chain, as the CLI prints it: [`tuvcast::error::report`]).
//!
//! What a caller passed wrong is a `ValueError` (bad shapes, dtypes, non-finite values, a
//! file whose content is not a usable glTF); a file that cannot be read is the `OSError` its
//! OS error names (`FileNotFoundError`, `PermissionError`, `IsADirectoryError`); what the GPU
//! or its driver refused is `tuvcast.GpuError`, a `RuntimeError`.

use pyo3::exceptions::{
    PyFileNotFoundError, PyIsADirectoryError, PyOSError, PyPermissionError, PyRuntimeError,
    PyValueError,
};
use pyo3::PyErr;
use tuvcast::Error;

pyo3::create_exception!(
    _tuvcast,
    GpuError,
    PyRuntimeError,
    "The GPU, its driver or its limits refused the work: no adapter, no device, a scene or \
     image past the device's limits, a missing feature, or an error the device reported."
);

/// A `ValueError` with `msg`.
pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// The Python exception for a library error.
pub fn to_py(err: Error) -> PyErr {
    let msg = tuvcast::error::report(&err);
    match &err {
        Error::Io { source, .. } => match source.kind() {
            std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
            std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(msg),
            // The loader reports a directory as an `Other` error with this text.
            _ if msg.contains("is a directory") => PyIsADirectoryError::new_err(msg),
            _ => PyOSError::new_err(msg),
        },
        Error::Output { .. } => PyOSError::new_err(msg),
        Error::NoAdapter(_)
        | Error::RequestDevice(_)
        | Error::DeviceLimit(_)
        | Error::MissingFeature(_)
        | Error::Gpu(_) => GpuError::new_err(msg),
        // Invalid arguments, glTF content, limits, a scene index that does not exist.
        _ => PyValueError::new_err(msg),
    }
}
