//! [`FrameStack`]: the results of many views rendered in one call
//! ([`Renderer::render_many`](crate::Renderer::render_many)), stacked view after view.

use crate::frame::Frame;

/// `views` images of `width × height` each, stacked: every array of [`FrameStack::all`] is
/// `views × height × width` (× 2 for `uv`) in C order, view `k`'s pixel `(col, row)` at
/// `(k * height + row) * width + col`. `all` is a [`Frame`] of width `width` and height
/// `views × height` (the views one above the other), so whatever reads a frame reads the stack.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameStack {
    pub views: u32,
    /// The height of one view (`all.height / views`).
    pub height: u32,
    /// Every view's arrays, one after the other (see the type's docs).
    pub all: Frame,
}

impl FrameStack {
    /// Stacks `frames`, which must all have one size (`None` if they do not, or are none).
    pub fn of(frames: &[Frame]) -> Option<FrameStack> {
        let first = frames.first()?;
        let (w, h) = (first.width, first.height);
        if frames.iter().any(|f| (f.width, f.height) != (w, h)) {
            return None;
        }
        let cat = |get: &dyn Fn(&Frame) -> &[f32]| -> Vec<f32> {
            frames.iter().flat_map(|f| get(f).iter().copied()).collect()
        };
        let all = Frame {
            width: w,
            height: h * frames.len() as u32,
            t: cat(&|f| &f.t),
            z: cat(&|f| &f.z),
            uv: frames.iter().flat_map(|f| f.uv.iter().copied()).collect(),
            ids: frames.iter().flat_map(|f| f.ids.iter().copied()).collect(),
        };
        Some(FrameStack {
            views: frames.len() as u32,
            height: h,
            all,
        })
    }

    pub fn width(&self) -> u32 {
        self.all.width
    }

    /// Pixels of one view.
    pub fn view_pixels(&self) -> usize {
        self.all.width as usize * self.height as usize
    }

    /// View `k` as its own [`Frame`] (a copy of its part of the arrays).
    pub fn view(&self, k: u32) -> Frame {
        let n = self.view_pixels();
        let r = k as usize * n..(k as usize + 1) * n;
        Frame {
            width: self.all.width,
            height: self.height,
            t: self.all.t[r.clone()].to_vec(),
            z: self.all.z[r.clone()].to_vec(),
            uv: self.all.uv[r.clone()].to_vec(),
            ids: self.all.ids[r].to_vec(),
        }
    }

    /// Every view as its own [`Frame`].
    pub fn frames(&self) -> Vec<Frame> {
        (0..self.views).map(|k| self.view(k)).collect()
    }
}
