//! Per-pixel results read back from the GPU (or made by the CPU reference).

/// Triangle id of a pixel whose ray hits nothing.
pub const MISS_ID: u32 = u32::MAX;

/// One rendered image set. Every array is row-major with rows top-down: pixel `(col, row)` is
/// element `row * width + col`.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// Distance along the unit ray direction; `+inf` on a miss.
    pub t: Vec<f32>,
    /// Camera-space depth along the optical axis; `+inf` on a miss.
    pub z: Vec<f32>,
    /// Barycentrics `(u, v)` with `P = (1−u−v)·A + u·B + v·C`; `(0, 0)` on a miss.
    pub uv: Vec<[f32; 2]>,
    /// Triangle id into [`crate::Scene::geometry`]; [`MISS_ID`] on a miss.
    pub ids: Vec<u32>,
}

impl Frame {
    /// An all-miss frame.
    pub fn empty(width: u32, height: u32) -> Frame {
        let n = width as usize * height as usize;
        Frame {
            width,
            height,
            t: vec![f32::INFINITY; n],
            z: vec![f32::INFINITY; n],
            uv: vec![[0.0; 2]; n],
            ids: vec![MISS_ID; n],
        }
    }
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }
    /// 1 where the pixel's ray hit a triangle, else 0.
    pub fn mask(&self) -> Vec<u8> {
        self.ids.iter().map(|&i| u8::from(i != MISS_ID)).collect()
    }
    pub fn hit_count(&self) -> usize {
        self.ids.iter().filter(|&&i| i != MISS_ID).count()
    }
}
