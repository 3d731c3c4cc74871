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

/// `depth.png` samples (Luma16): nearest hit 65535, farthest [`DEPTH_PREVIEW_FAR`], linear in
/// `t` between; misses (and hits with a non-finite `t`) 0.
pub fn depth_preview(frame: &Frame) -> Vec<u16> {
    let hit_t = |i: usize| -> Option<f32> {
        let t = frame.t[i];
        (frame.ids[i] != MISS_ID && t.is_finite()).then_some(t)
    };
    let n = frame.pixel_count();
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for t in (0..n).filter_map(hit_t) {
        lo = lo.min(t);
        hi = hi.max(t);
    }
    let range = f64::from(hi) - f64::from(lo);
    let far = f64::from(DEPTH_PREVIEW_FAR);
    (0..n)
        .map(|i| match hit_t(i) {
            None => 0,
            Some(_) if range <= 0.0 || !range.is_finite() => u16::MAX,
            Some(t) => {
                let s = (f64::from(hi) - f64::from(t)) / range; // 1 = nearest
                (far + s * (65535.0 - far)).round().clamp(1.0, 65535.0) as u16
            }
        })
        .collect()
}

/// `bary.png` samples (Rgb16, interleaved): `R = 1−u−v`, `G = u`, `B = v`; misses black.
pub fn bary_preview(frame: &Frame) -> Vec<u16> {
    let q = |x: f32| -> u16 {
        if x.is_nan() {
            0
        } else {
            (f64::from(x).clamp(0.0, 1.0) * 65535.0).round() as u16
        }
    };
    let mut out = Vec::with_capacity(frame.pixel_count() * 3);
    for (i, &[u, v]) in frame.uv.iter().enumerate().take(frame.pixel_count()) {
        if frame.ids[i] == MISS_ID {
            out.extend_from_slice(&[0, 0, 0]);
        } else {
            out.extend_from_slice(&[q(1.0 - u - v), q(u), q(v)]);
        }
    }
    out
}

/// Rgb16 samples (interleaved) of an id image: [`id_colour`] per id, [`MISS_ID`] black. What
/// `ids.png` draws of the triangle ids and `instance.png` of the instance ids.
pub fn id_preview(ids: &[u32]) -> Vec<u16> {
    let mut out = Vec::with_capacity(ids.len() * 3);
    for &id in ids {
        if id == MISS_ID {
            out.extend_from_slice(&[0, 0, 0]);
        } else {
            out.extend_from_slice(&id_colour(id));
        }
    }
    out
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
