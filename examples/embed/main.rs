//! Embedding tuvcast in an application's own wgpu frame, headless.
//!
//! The application owns the device, rasterises its own content with its own render pipeline
//! and depth buffer, records tuvcast's compute pass into the **same** command encoder, and
//! composites: tuvcast's `r32float` depth (read with `textureLoad`: it is not filterable) is
//! shown as a depth shade where tuvcast hit, over the application's raster elsewhere.
//!
//! ```text
//! WGPU_ADAPTER_NAME=llvmpipe cargo run --example embed -- [scene.glb] [out.png] [WxH]
//! ```
//!
//! The frame's code is `support::run_embed` (examples/embed/support.rs), a file of its own so
//! that tests/embed.rs can pull it in and check it; docs/embedding.md walks through it.

mod support;

use std::path::PathBuf;

use support::{run_embed, scene_camera};
use tuvcast::io;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene_path = PathBuf::from(args.first().map_or("assets/default.glb", |s| s.as_str()));
    let out = PathBuf::from(args.get(1).map_or("embed.png", |s| s.as_str()));
    let (w, h) = match args.get(2) {
        Some(s) => {
            let (w, h) = s.split_once('x').ok_or("size must be WxH")?;
            (w.parse()?, h.parse()?)
        }
        None => (320, 240),
    };

    // The application's device (any wgpu device works; this one honours WGPU_ADAPTER_NAME).
    let ctx = tuvcast::GpuContext::new()?;
    println!("adapter: {}", ctx.adapter_name());
    let scene = tuvcast::load(&scene_path, &Default::default())?;
    let camera = scene_camera(&scene, w, h)?;

    let frame = run_embed(&ctx.device, &ctx.queue, &scene, &camera)?;
    let png = io::encode_png_rgb8(frame.width, frame.height, &frame.composite_rgb())?;
    io::write_atomic(&out, |f| f.write_all(&png))?;
    let hits = frame.depth.iter().filter(|t| t.is_finite()).count();
    println!(
        "wrote {} ({}x{}, {hits} pixels hit by tuvcast)",
        out.display(),
        frame.width,
        frame.height
    );
    Ok(())
}
