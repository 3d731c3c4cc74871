//! `tuvcast._tuvcast`: the compiled half of the Python package `tuvcast` (its Python half,
//! `python/tuvcast/`, holds Open3D's overloads, the docs and the type stubs). A scene
//! ([`scene::NativeScene`]) holds the geometry, its device and its upload; each query is a
//! file under [`queries`]; arrays come in and go out through [`arrays`].

mod arrays;
mod camera;
mod errors;
mod geometry_ids;
mod options;
mod queries;
mod scene;

use pyo3::prelude::*;

#[pymodule]
fn _tuvcast(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scene::NativeScene>()?;
    m.add_class::<camera::Camera>()?;
    m.add_function(wrap_pyfunction!(camera::rays_from_matrices, m)?)?;
    m.add_function(wrap_pyfunction!(camera::rays_from_fov, m)?)?;
    m.add("GpuError", m.py().get_type::<errors::GpuError>())?;
    m.add("INVALID_ID", tuvcast::MISS_ID)?;
    let methods: Vec<&str> = tuvcast::Method::ALL.iter().map(|m| m.name()).collect();
    m.add("METHODS", methods)?;
    Ok(())
}
