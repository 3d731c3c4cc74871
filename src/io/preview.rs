//! The pictures of a frame in its PNG previews: how depth, barycentrics and ids (triangle and
//! instance ids) become colours.
//! Previews are for people; the npy and EXR files are the data.

use crate::frame::{Frame, MISS_ID};

/// Grey level of the farthest hit in `depth.png` (the nearest is 65535, misses are 0).
pub const DEPTH_PREVIEW_FAR: u16 = 8192;

/// The stable preview colour of an id (a triangle id in `ids.png`, an instance id in
/// `instance.png`; 16-bit RGB). A hash of the id, never
/// black and never dark (each channel is at least 16384), so misses (black) stand out.
pub fn id_colour(id: u32) -> [u16; 3] {
    // SplitMix64 finaliser: cheap, stable, and neighbouring ids get unrelated colours.
    let mut x = u64::from(id).wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 31;
    let ch = |k: u32| -> u16 {
        let h = ((x >> (16 * k)) & 0xFFFF) as u32;
        (16384 + h * 49151 / 65535) as u16
    };
    [ch(0), ch(1), ch(2)]
}

/// The hit range `[min t, max t]` of a frame, which `depth.png` spreads over its grey levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthRange {
    lo: f32,
    hi: f32,
}

impl DepthRange {
    /// The range of `frame`'s hits (those with a finite `t`).
    pub fn of(frame: &Frame) -> DepthRange {
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for t in (0..frame.pixel_count()).filter_map(|i| hit_t(frame, i)) {
            lo = lo.min(t);
            hi = hi.max(t);
        }
        DepthRange { lo, hi }
    }

    /// Pixel `i`'s `depth.png` sample: nearest hit 65535, farthest [`DEPTH_PREVIEW_FAR`],
    /// linear in `t` between; a miss (or a hit with a non-finite `t`) 0.
    pub fn sample(&self, frame: &Frame, i: usize) -> [u16; 1] {
        let range = f64::from(self.hi) - f64::from(self.lo);
        let far = f64::from(DEPTH_PREVIEW_FAR);
        [match hit_t(frame, i) {
            None => 0,
            Some(_) if range <= 0.0 || !range.is_finite() => u16::MAX,
            Some(t) => {
                let s = (f64::from(self.hi) - f64::from(t)) / range; // 1 = nearest
                (far + s * (65535.0 - far)).round().clamp(1.0, 65535.0) as u16
            }
        }]
    }
}

fn hit_t(frame: &Frame, i: usize) -> Option<f32> {
    let t = frame.t[i];
    (frame.ids[i] != MISS_ID && t.is_finite()).then_some(t)
}

/// Pixel `i`'s `bary.png` sample (Rgb16): `R = 1−u−v`, `G = u`, `B = v`; a miss black.
pub fn bary_sample(frame: &Frame, i: usize) -> [u16; 3] {
    let q = |x: f32| -> u16 {
        if x.is_nan() {
            0
        } else {
            (f64::from(x).clamp(0.0, 1.0) * 65535.0).round() as u16
        }
    };
    if frame.ids[i] == MISS_ID {
        return [0, 0, 0];
    }
    let [u, v] = frame.uv[i];
    [q(1.0 - u - v), q(u), q(v)]
}

/// An id's preview sample (Rgb16): [`id_colour`], [`MISS_ID`] black.
pub fn id_sample(id: u32) -> [u16; 3] {
    if id == MISS_ID {
        [0, 0, 0]
    } else {
        id_colour(id)
    }
}

/// The rows of a `width`-pixel-wide preview whose pixel `i` (row-major) is `pixel(i)`, as
/// [`crate::io::png::write_png16`] asks for them: one row's samples at a time, so that no
/// image-sized buffer is drawn.
pub fn preview_rows<const C: usize>(
    width: usize,
    pixel: impl Fn(usize) -> [u16; C],
) -> impl FnMut(usize, &mut [u16]) {
    move |y, row| {
        for (x, px) in row.chunks_exact_mut(C).enumerate() {
            px.copy_from_slice(&pixel(y * width + x));
        }
    }
}

/// Every pixel's samples, interleaved (the whole preview in memory, for callers that want it).
fn collect<const C: usize>(n: usize, pixel: impl Fn(usize) -> [u16; C]) -> Vec<u16> {
    (0..n).flat_map(pixel).collect()
}

/// `depth.png` samples (Luma16), see [`DepthRange::sample`].
pub fn depth_preview(frame: &Frame) -> Vec<u16> {
    let r = DepthRange::of(frame);
    collect(frame.pixel_count(), |i| r.sample(frame, i))
}

/// `bary.png` samples (Rgb16, interleaved), see [`bary_sample`].
pub fn bary_preview(frame: &Frame) -> Vec<u16> {
    collect(frame.pixel_count(), |i| bary_sample(frame, i))
}

/// Rgb16 samples (interleaved) of an id image: [`id_colour`] per id, [`MISS_ID`] black. What
/// `ids.png` draws of the triangle ids and `instance.png` of the instance ids.
pub fn id_preview(ids: &[u32]) -> Vec<u16> {
    collect(ids.len(), |i| id_sample(ids[i]))
}

/// `ids.png` samples (Rgb16, interleaved): [`id_colour`] per hit, misses black.
pub fn ids_preview(frame: &Frame) -> Vec<u16> {
    id_preview(&frame.ids)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn id_colours_are_stable_and_never_dark() {
        assert_eq!(id_colour(0), id_colour(0));
        assert_ne!(id_colour(0), id_colour(1));
        for id in [0, 1, 2, 1000, u32::MAX - 1] {
            assert!(id_colour(id).iter().all(|&c| c >= 16384));
        }
    }

    #[test]
    fn depth_preview_single_depth_and_all_miss() {
        let mut f = Frame::empty(2, 1);
        assert_eq!(depth_preview(&f), vec![0, 0]);
        f.t[1] = 3.0;
        f.ids[1] = 0;
        assert_eq!(depth_preview(&f), vec![0, 65535]);
    }
}
