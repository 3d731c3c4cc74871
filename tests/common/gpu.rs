//! GPU helpers shared by the test binaries.

use tuvcast::lab::count::Ray32;
use tuvcast::{Accel, Camera, Method, RayCasterOptions, Renderer};

/// A headless renderer for `method` that uploads scenes with `accel`. GPU tests fail, not
/// skip, where no adapter exists.
pub fn renderer(method: Method, accel: Accel) -> Renderer {
    Renderer::new(RayCasterOptions::default().with_method(method))
        .unwrap_or_else(|e| {
            panic!("cannot create the renderer (GPU tests fail, not skip, without an adapter): {e}")
        })
        .with_upload_options(tuvcast::UploadOptions::with_accel(accel))
}

/// Every pixel's ray of `cam` in f32, row by row: the rays the count pass and the CPU mirrors
/// take for a per-pixel comparison with a render.
pub fn pixel_rays32(cam: &Camera) -> Vec<Ray32> {
    (0..cam.height())
        .flat_map(|row| (0..cam.width()).map(move |col| (col, row)))
        .map(|(col, row)| {
            let r = cam.pixel_ray(col, row);
            Ray32 {
                orig: r.origin.as_vec3(),
                dir: r.dir.as_vec3(),
            }
        })
        .collect()
}
