//! GPU helpers shared by the test binaries.

use tuvcast::{Accel, Method, RayCasterOptions, Renderer};

/// A headless renderer for `method` that uploads scenes with `accel`. GPU tests fail, not
/// skip, where no adapter exists.
pub fn renderer(method: Method, accel: Accel) -> Renderer {
    Renderer::new(RayCasterOptions::default().with_method(method))
        .unwrap_or_else(|e| {
            panic!("cannot create the renderer (GPU tests fail, not skip, without an adapter): {e}")
        })
        .with_upload_options(tuvcast::UploadOptions::with_accel(accel))
}
